"""A teach pendant in the notebook ([DesktopArm]'s teaching GUI, as ipywidgets): a controller beside the cells.

[DesktopArm] §2's GUI has one scale per motor, actions added one by one into an action group that
is stored (as XML) and replayed, and a "Start Live Teaching" button. Here: one slider per motor
(degrees on screen, radians inside; a :class:`~labkit.robots.SteppedModel`'s passive joints follow
its motors, so the desktop arm's gripper stays level by eq 15; a model without motors gets one per
joint), jog buttons along the model's ``task_axes`` through its IK, "add waypoint", "play", "save
action group" and "start teaching". Every accepted move drives the viewer and the ``drivers``
(callables taking the joint vector, e.g. a mock or real robot).

The pendant uses only the :class:`~labkit.robots.RobotModel` interface (and the arm's and motors'
where a model has them), so any registered model works. The widgets only call plain methods, so
tests drive the pendant without a browser.
"""

import json

import numpy as np

from labkit.errors import InputError, LabkitError
from labkit.action_xml import write_actions
from labkit.printing import rounded
from labkit.robots import ArmModel, SteppedModel
from labkit.viz.viewer import Viewer

__all__ = ["TeachPendant"]


def hardware_driver(hardware):
    """A pendant driver ``drive(q)`` sending the first ``len(hardware.joints)`` joints (rad) to
    ``hardware.move_joints``.

    The desktop arm's fourth joint is passive ([DesktopArm] eq 15), so only its three motors are sent;
    a move the hardware refuses raises and the pendant shows the message.

    Parameters
    ----------
    hardware : Robot
        From :func:`labkit.hardware.load_robot` (mock or real pins).

    Returns
    -------
    callable

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.hardware import load_robot
    >>> from labkit.robots import desktop_arm
    >>> from labkit.cells import TeachPendant, hardware_driver
    >>> hw = load_robot("desktop_arm", backend="mock")
    >>> pendant = TeachPendant(desktop_arm(), q0=hw.full_q(), drivers=[hardware_driver(hw)])
    >>> pendant.jog("x", 0.01)                       # IK, then the three motors step
    True
    >>> bool(np.all(np.abs(hw.q - pendant.q[:3]) <= max(j.resolution for j in hw.joints)))   # to a microstep
    True
    >>> hw.close()
    """
    n_motors = len(hardware.joints)

    def drive(q):
        hardware.move_joints(np.asarray(q, dtype=float)[:n_motors])
    return drive


def _xml_moves(waypoints, hardware):
    """Waypoints (absolute model joint angles) -> XML action items of relative motor steps."""
    items, prev = [], None
    for w in waypoints:
        q = np.asarray(w["q"], dtype=float)[:len(hardware.joints)]
        if prev is not None:
            steps = [(st.axis, st.angle_to_steps(b) - st.angle_to_steps(a))
                     for st, a, b in zip(hardware.joints, prev, q)]
            items.append(("move", [(ax, d) for ax, d in steps if d], True))
        prev = q
    return [it for it in items if it[1]]


class TeachPendant:
    """Sliders, jog buttons and an action group for one robot, driving a viewer.

    Parameters
    ----------
    robot : RobotModel
        Any registered model or a serial chain.
    viewer : Viewer, optional
        Updated on every move (a static viewer when omitted).
    q0 : array_like (n,), optional
        Starting joint values, rad (default the robot's ``qr``).
    step : float
        Jog step, metres.
    drivers : sequence of callables, optional
        Each called with the joint vector (rad) after every accepted move.
    on_teach : callable, optional
        Called by "start teaching" (e.g. to open the camera of [DesktopArm]'s live teaching).

    Examples
    --------
    Teaching the desktop arm without a browser (the widgets call these methods):

    >>> import json
    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.robots import desktop_arm
    >>> from labkit.cells import TeachPendant
    >>> pendant = TeachPendant(desktop_arm())
    >>> pendant.n_sliders, rounded(np.degrees(pendant.q), 1)    # three motors; joint 4 follows
    (3, array([  0.,  45.,  75., -30.]))
    >>> pendant.set_joint(1, np.radians(30)), round(float(np.degrees(pendant.q[3])), 1)   # eq 15
    (True, -15.0)
    >>> pendant.add_waypoint()
    1
    >>> pendant.jog("z", 0.5), pendant.message                 # refused: nothing moves
    (False, 'target (294.5, 0.0, 682.8) mm refused: desktop arm: target ... is out of reach: ...')
    >>> pendant.jog("x", 0.01), pendant.message
    (True, 'jog x +10.0 mm -> target (304.5, 0.0, 182.8) mm')
    >>> pendant.add_waypoint(duration=0.5)
    2
    >>> pendant.play(dt=0.1).shape                             # (frames, joints), animated in the viewer
    (6, 4)
    >>> pendant.save_action_group("pick.json", name="pick")
    'pick.json'
    >>> len(json.load(open("pick.json"))["actions"])
    2
    """

    def __init__(self, robot, viewer=None, q0=None, step=0.01, drivers=(), on_teach=None):
        self.robot = robot
        self.viewer = viewer if viewer is not None else Viewer(live=False)
        self.axes = tuple(robot.task_axes)
        # one scale per motor, as [DesktopArm]'s GUI; passive joints (the desktop arm's gripper link,
        # eq 15) follow the motors through the model's joints_from_motors
        self._stepped = isinstance(robot, SteppedModel)
        self.n = robot.n
        self.n_sliders = robot.motor_count if self._stepped else self.n
        # a tool that can hold any orientation (six joints or more) keeps it while jogging (pose IK from
        # the current joints); with fewer, the position alone is solved (ikine_point)
        self.keep_orientation = isinstance(robot, ArmModel) and robot.n >= 6
        lim = np.asarray(robot.qlim, dtype=float)
        self.qlim = np.where(np.isfinite(lim), lim, np.array([[-np.pi], [np.pi]]))
        if q0 is None:
            q0 = robot.qr
        self.q = self._levelled(np.clip(np.asarray(q0, dtype=float), self.qlim[0], self.qlim[1]))
        self.step = float(step)
        self.drivers = list(drivers)
        self.on_teach = on_teach
        self.waypoints = []
        self.message = ""
        self._widget = None
        self._sliders = []
        self._syncing = False
        self._refresh()

    def _levelled(self, q):
        if self._stepped:
            q = np.asarray(self.robot.joints_from_motors(np.asarray(q, dtype=float)[:self.n_sliders]), float)
        return q

    # -- the pendant's logic (what the buttons call) ------------------------
    def tool_position(self, q=None):
        """Tool position (k,) m along ``task_axes`` for ``q`` (default the current joints)."""
        q = self.q if q is None else np.asarray(q, dtype=float)
        return np.asarray(self.robot.tool_position(q), dtype=float)

    def set_joint(self, j, value):
        """Move joint ``j`` (0-based) to ``value`` rad; True if it moved.

        False, with the reason in :attr:`message`, for a value outside ``qlim``, a passive joint, or a pose
        the model's FK rejects (a SCARA whose arms cannot close).
        """
        lo, hi = self.qlim[:, j]
        if not lo - 1e-9 <= value <= hi + 1e-9:
            return self._refuse(f"joint {j + 1}: {np.degrees(value):.1f} deg is outside "
                                f"[{np.degrees(lo):.1f}, {np.degrees(hi):.1f}] deg")
        if j >= self.n_sliders:
            return self._refuse(f"joint {j + 1} of the {self.robot.name} is passive: it follows the motors "
                                f"(joints 1-{self.n_sliders}); move those instead")
        q = self.q.copy()
        q[j] = value
        q = self._levelled(q)
        for k in range(self.n_sliders, self.n):
            if not self.qlim[0, k] - 1e-9 <= q[k] <= self.qlim[1, k] + 1e-9:
                return self._refuse(f"joint {j + 1} -> {np.degrees(value):.1f} deg would need the passive joint "
                                    f"{k + 1} at {np.degrees(q[k]):.1f} deg, outside "
                                    f"[{np.degrees(self.qlim[0, k]):.1f}, {np.degrees(self.qlim[1, k]):.1f}] deg")
        try:
            self.robot.tool_position(q)        # a closed chain may not close (the SCARA's FK refuses)
        except (ValueError, LabkitError) as exc:
            return self._refuse(str(exc))
        return self._accept(q, f"joint {j + 1} -> {np.degrees(value):.1f} deg")

    def jog(self, axis, step=None):
        """Move the tool ``step`` m (default the pendant's) along ``axis`` through IK; True if it moved.

        False, with the reason in :attr:`message`, when the target is unreachable, needs a joint outside
        its range, or ``axis`` is not one of the model's ``task_axes`` (the SCARA moves in its plane). A
        model with six joints or more keeps the tool's orientation (pose IK from the current joints); one
        with fewer solves the position alone (``ikine_point``: the desktop arm keeps its gripper level).
        """
        if axis not in ("x", "y", "z"):
            raise InputError(f"axis must be 'x', 'y' or 'z'; got {axis!r}")
        if axis not in self.axes:
            return self._refuse(f"the {self.robot.name} moves its tool along {', '.join(self.axes)} only "
                                f"(its task axes, in its plane); jog one of those")
        d = self.step if step is None else float(step)
        p = self.tool_position().copy()
        p[self.axes.index(axis)] += d
        where = f"target ({', '.join(f'{v:.1f}' for v in rounded(p * 1000, 1))}) mm"
        try:
            res = self._ik(p)
        except (ValueError, LabkitError) as exc:
            return self._refuse(f"{where} refused: {exc}")
        if not np.all(res.success):
            return self._refuse(f"{where} refused: {res.reason}")
        return self._accept(np.asarray(res.q, dtype=float).reshape(-1), f"jog {axis} {d * 1000:+.1f} mm -> {where}")

    def _ik(self, p):
        if not self.keep_orientation:
            return self.robot.ikine_point(p)
        T = np.array(self.robot.fkine(self.q), dtype=float)
        T[[("x", "y", "z").index(a) for a in self.axes], 3] = p
        return self.robot.ikine(T, q0=self.q)

    def add_waypoint(self, duration=1.0):
        """Append the current joints as an action lasting ``duration`` s (> 0); returns the number of waypoints."""
        if not duration > 0:
            raise InputError(f"duration must be positive seconds; got {duration!r}")
        self.waypoints.append({"q": self.q.tolist(), "duration": float(duration)})
        self._say(f"waypoint {len(self.waypoints)} added")
        return len(self.waypoints)

    def trajectory(self, dt=0.05):
        """``(t (N,) s, q (N, n) rad)`` through the waypoints, linear in joint space, ``ceil(duration / dt)``
        samples a segment."""
        if not self.waypoints:
            raise LabkitError("no waypoints yet: press 'add waypoint' first")
        qs = [np.asarray(w["q"]) for w in self.waypoints]
        t_out, q_out, t0 = [0.0], [qs[0]], 0.0
        for a, b, w in zip(qs[:-1], qs[1:], self.waypoints[1:]):
            n = max(int(np.ceil(w["duration"] / dt)), 1)
            s = np.arange(1, n + 1) / n
            q_out += list(a + s[:, None] * (b - a))
            t_out += list(t0 + s * w["duration"])
            t0 += w["duration"]
        return np.asarray(t_out), np.asarray(q_out)

    def play(self, dt=0.05):
        """Animate :meth:`trajectory` in the viewer, send each waypoint to the drivers; returns the trajectory's q."""
        _, q = self.trajectory(dt)
        self.viewer.animate(self.robot, q, dt=dt, name="pendant")
        for w in self.waypoints:
            for drive in self.drivers:
                drive(np.asarray(w["q"]))
        self._say(f"playing {len(self.waypoints)} waypoints ({len(q)} frames)")
        return q

    def action_group(self, name="group"):
        """The waypoints as an action group (dict, JSON-ready; angles in rad, durations in s)."""
        return {"format": "labkit-action-group", "version": 1, "name": name,
                "robot": self.robot.name, "units": {"q": "rad", "duration": "s"},
                "actions": [dict(w) for w in self.waypoints]}

    def save_action_group(self, path, name="group", hardware=None):
        """Save the waypoints to ``path``; returns it (None, with a message, when there are none).

        ``*.xml`` writes the hardware runner's XML action file ([DesktopArm] §2.2: per-motor direction and
        steps, one synchronised move per waypoint), which needs ``hardware`` (a
        :func:`labkit.hardware.load_robot` robot) for each motor's steps per radian; any other name writes
        :meth:`action_group` as JSON.
        """
        if not self.waypoints:
            return self._refuse("nothing to save: add waypoints first") or None
        if str(path).lower().endswith(".xml"):
            if hardware is None:
                raise InputError("saving an XML action file needs hardware=load_robot(...) for the motors' steps")

            write_actions(path, {name: _xml_moves(self.waypoints, hardware)}, robot=hardware.config["model"])
        else:
            with open(path, "w", encoding="utf-8") as f:
                json.dump(self.action_group(name), f, indent=2)
        self._say(f"saved {len(self.waypoints)} actions to {path}")
        return path

    def start_teaching(self):
        """Clear the waypoints to start a new action group (and call ``on_teach`` if given)."""
        self.waypoints = []
        if self.on_teach is not None:
            self.on_teach(self)
        self._say("teaching: move the robot and add waypoints")

    # -- internals ------------------------------------------------------------
    def _accept(self, q, msg):
        self.q = np.asarray(q, dtype=float)
        self._refresh()
        for drive in self.drivers:
            drive(self.q.copy())
        self._say(msg)
        return True

    def _refuse(self, msg):
        self._say(msg)
        self._sync_sliders()
        return False

    def _say(self, msg):
        self.message = msg
        if self._widget is not None:
            self._status.value = msg

    def _refresh(self):
        self.viewer.show(self.robot, self.q, name="pendant")
        self._sync_sliders()
        if self._widget is not None and self.viewer._live is None:
            self._view.value = self.viewer.widget_html()

    def _sync_sliders(self):
        self._syncing = True
        try:
            for s, v in zip(self._sliders, self.q):
                s.value = float(np.degrees(v))
        finally:
            self._syncing = False

    # -- widgets --------------------------------------------------------------
    @property
    def widget(self):
        """The ipywidgets box (built on first use): sliders, jog buttons, actions, status, view."""
        if self._widget is None:
            self._build()
        return self._widget

    def _ipython_display_(self):
        from IPython.display import display  # lazy: IPython (Jupyter only)

        display(self.widget)

    def _build(self):
        import ipywidgets as W  # lazy: ipywidgets (viz extra)

        self._sliders = []
        for j in range(self.n_sliders):
            lo, hi = np.degrees(self.qlim[:, j])
            s = W.FloatSlider(value=float(np.degrees(self.q[j])), min=float(lo), max=float(hi), step=0.5,
                              description=f"joint {j + 1} (deg)", continuous_update=False,
                              style={"description_width": "initial"})
            s.observe(self._on_slider(j), names="value")
            self._sliders.append(s)
        self.buttons = {}
        jog = []
        for axis in self.axes:
            for sign in (-1, 1):
                b = W.Button(description=f"{'+' if sign > 0 else '-'}{axis}", layout=W.Layout(width="48px"))
                b.on_click(lambda _b, a=axis, s=sign: self.jog(a, s * self.step))
                self.buttons[f"{'+' if sign > 0 else '-'}{axis}"] = b
                jog.append(b)
        self._step_box = W.BoundedFloatText(value=self.step * 1000, min=0.1, max=100, step=0.5,
                                            description="step (mm)", layout=W.Layout(width="160px"))
        self._step_box.observe(lambda ch: setattr(self, "step", ch["new"] / 1000), names="value")
        self._name_box = W.Text(value="group", description="group", layout=W.Layout(width="200px"))
        actions = {
            "add waypoint": lambda _b: self.add_waypoint(),
            "play": lambda _b: self.play(),
            "save action group": lambda _b: self.save_action_group(f"{self._name_box.value}.json",
                                                                    self._name_box.value),
            "start teaching": lambda _b: self.start_teaching(),
        }
        for label, fn in actions.items():
            b = W.Button(description=label)
            b.on_click(fn)
            self.buttons[label] = b
        self._status = W.Label(value=self.message)
        self._view = W.HTML(value=self.viewer.widget_html())
        self._widget = W.VBox([
            W.VBox(self._sliders),
            W.HBox(jog + [self._step_box]),
            W.HBox([self.buttons[k] for k in actions] + [self._name_box]),
            self._status, self._view,
        ])

    def _on_slider(self, j):
        def handler(change):
            if not self._syncing:
                self.set_joint(j, float(np.radians(change["new"])))
        return handler
