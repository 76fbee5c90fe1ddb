"""What a robot on the mock pins did, read back from its pin timeline alone.

The recording mock (:class:`~labkit.hardware.pins.TimelineFactory`) keeps every level change of every
pin. Counting the STEP pulses a driver received (its DIR level latched at each rising edge; coil phases
for a ULN2003) gives each motor's position at any time, independent of what the program meant to do:
:func:`joints_at` at given times, :func:`pulse_path` sampled for an animation, :func:`gripper_events`
for when the gripper switched.
"""

import numpy as np

from labkit.errors import InputError

__all__ = ["joints_at", "pulse_path", "gripper_events"]


def _timeline(robot, since, what):
    tl = robot.timeline
    if tl is None:
        raise InputError(f"{what} decodes the pin timeline of the mock pins; this robot runs on real pins")
    return tl.since(int(since))


def joints_at(robot, times, since=0):
    """Model joints (N, n) rad, passive ones too, at clock times ``times`` (N,) s, counted from the STEP pulses
    since mark ``since``.

    A pulse at exactly a time counts as not yet taken; pulses before ``since`` are in the starting
    position. A robot on real pins has no timeline (:class:`~labkit.errors.InputError`).

    Parameters
    ----------
    robot : labkit.hardware.Robot
        A robot on the mock pins.
    times : array_like, shape (N,)
        Times on the robot's clock, s.
    since : int
        A :meth:`~labkit.hardware.timeline.Timeline.mark`.

    Returns
    -------
    ndarray, shape (N, n)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.hardware import load_robot
    >>> from labkit.hardware.replay import joints_at
    >>> robot = load_robot("parallel_scara", backend="mock")
    >>> start, t0 = robot.timeline.mark(), robot.clock.now()
    >>> _ = robot.move_to(0.02, 0.10)
    >>> q = joints_at(robot, [t0, robot.clock.now() + 1.0], since=start)
    >>> bool(np.allclose(q[0], robot.home_q, atol=1e-3)), bool(np.allclose(q[1], robot.q))
    (True, True)
    >>> robot.close()
    """
    part = _timeline(robot, since, "joints_at")
    ts = np.asarray(times, dtype=float).reshape(-1)
    if not np.isfinite(ts).all():
        raise InputError(f"times must be finite seconds; got {np.asarray(times).tolist()}")
    cols = []
    for j, st in zip(robot.config["joints"], robot.joints):
        if j["driver"] == "a4988":
            tp, sg = part.step_dir_sequence(j["step_pin"], j["dir_pin"], invert=j["invert"])
        else:
            tp, sg = part.coil_steps(j["pins"], j["mode"])
            sg = -sg if j["invert"] else sg
        done = np.concatenate([[0], np.cumsum(sg)])[np.searchsorted(tp, ts, side="left")]
        start = st.position_steps - int(np.sum(sg))       # the count now, less what these pulses did
        cols.append(st.steps_to_angle(start + done))
    return robot.full_q(np.column_stack(cols)) if cols else np.zeros((len(ts), 0))


def pulse_path(robot, dt=0.1, since=0):
    """What the robot did since mark ``since``, from the mock pins: ``(t, q)`` every ``dt`` s for
    :meth:`labkit.viz.Viewer.animate`.

    ``t`` (N,) counts seconds from the first pin event after ``since``; ``q`` (N, n) are
    :func:`joints_at`'s; the last sample is where the robot is now.

    Parameters
    ----------
    robot : labkit.hardware.Robot
        A robot on the mock pins.
    dt : float
        Sample time, s (> 0).
    since : int
        Timeline mark to start from.

    Returns
    -------
    t, q : ndarray

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.hardware import load_robot, pulse_path
    >>> arm = load_robot("desktop_arm", backend="mock")
    >>> _ = arm.move_joints(np.radians([30, 40, 60]))
    >>> t, q = pulse_path(arm, dt=0.05)
    >>> q.shape[1], bool(np.allclose(np.degrees(q[-1, :3]), [30, 40, 60], atol=0.1))
    (4, True)
    >>> arm.close()
    """
    dt = float(dt)
    if not (np.isfinite(dt) and dt > 0):
        raise InputError(f"dt must be a positive sample time in seconds; got {dt!r}")
    part = _timeline(robot, since, "pulse_path")
    if len(part) == 0:
        return np.zeros(1), robot.full_q()[None, :]
    t0, t1 = part.t[0], part.t[-1]
    ts = t0 + dt * np.arange(int(np.floor((t1 - t0) / dt)) + 2)
    ts[-1] = max(ts[-1], t1) + 1e-9                          # after the last pulse: where the robot is now
    return ts - t0, joints_at(robot, ts, since)


def gripper_events(robot, since=0):
    """When the electromagnet switched since mark ``since``, from its pin: ``(t s, on)`` in time order.

    Parameters
    ----------
    robot : labkit.hardware.Robot
        A robot on the mock pins with a ``[gripper]`` of type ``magnet``.
    since : int
        Timeline mark to start from.

    Returns
    -------
    list of (float, bool)

    Examples
    --------
    >>> from labkit.hardware import load_robot
    >>> from labkit.hardware.replay import gripper_events
    >>> robot = load_robot("parallel_scara", backend="mock")
    >>> robot.pick(0.0, 0.10); robot.place()
    >>> [on for _, on in gripper_events(robot)]
    [True, False]
    >>> robot.close()
    """
    g = robot.config["gripper"]
    if g is None or g["type"] != "magnet":
        raise InputError(f"{robot.name}: gripper_events reads an electromagnet's pin; this robot's gripper is "
                         f"{'none' if g is None else g['type']}")
    part = _timeline(robot, since, "gripper_events")
    t, level = part.changes(g["pin"])
    on, out = part._initial(g["pin"]) >= 0.5, []
    for a, b in zip(t, level):                   # a pin written again at its level is no switch
        if (b >= 0.5) != on:
            on = not on
            out.append((float(a), on))
    return out
