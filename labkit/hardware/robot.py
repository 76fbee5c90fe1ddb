"""The robot runtime: kinematic model + steppers + gripper + safety, from a TOML config.

``load_robot("desktop_arm")`` gives a :class:`Robot` on the pin
backend of :func:`~labkit.hardware.pins.choose_backend` (the recording mock off
a Pi). Positions are metres, joint angles radians. Every move is planned and
checked whole (IK, soft limits) before the first pulse, and any exception
during a move releases coils, drivers and gripper before it propagates.

``close()``, ``with robot:``, interpreter exit, an exception escaping a move,
SIGTERM/SIGHUP and the e-stop drive every output to its safe level
(:mod:`labkit.hardware.safety`, :mod:`labkit.hardware.estop`).
"""

import math

import numpy as np

from labkit.errors import (ConfigError, EStopError, HardwareError, InputError, JointLimitError, LabkitError,
                           UnreachableError)
from labkit.action_xml import read_actions
from labkit.hardware.clock import FakeClock, MonotonicClock
from labkit.hardware.config import load_config
from labkit.hardware.configs import is_robot_name, robot_config
from labkit.hardware.drivers import A4988, ULN2003
from labkit.hardware.estop import EStop
from labkit.hardware.gripper import Electromagnet, ServoClaw
from labkit.hardware.motion import execute, plan_move
from labkit.hardware.pins import PinBank, TimelineFactory, choose_backend, make_factory
from labkit.hardware.safety import Safety, guard_signals, pin_kinds, signals_deferred, unguard_signals
from labkit.hardware.stepper import Stepper
from labkit.robots import robot_model

__all__ = ["Robot", "load_robot"]


def load_robot(path, backend=None, clock=None, dry_run=False, factory=None):
    """Build a :class:`Robot`, standing at the config's home pose, from a TOML config (:mod:`labkit.hardware.config`).

    There are no homing switches: the real robot must be at home when it is loaded. Close it
    (:meth:`Robot.close`, or ``with``). In the main thread this installs labkit's SIGTERM and SIGHUP
    handler (:func:`~labkit.hardware.safety.guard_signals`): it releases every open robot, then calls
    the handler that was there before (or exits with 128 + N); closing the last robot restores them.

    Parameters
    ----------
    path : str or Path
        A shipped config's name (:func:`~labkit.hardware.configs.robot_names`, found from any working
        folder), or the path of your own robot ``.toml``.
    backend : {"mock", "lgpio", ...}, optional
        Pin backend; None chooses (``LABKIT_GPIO``, ``GPIOZERO_PIN_FACTORY``, Pi detection).
    clock : clock, optional
        Default: a :class:`FakeClock` on the mock (moves finish at once, the timeline shows the
        commanded timing), the monotonic clock on real pins.
    dry_run : bool
        Print each move's planned steps per axis instead of driving pins.
    factory : gpiozero pin factory, optional
        Use it instead of making one for ``backend`` (e.g. a
        :class:`~labkit.hardware.pins.TimelineFactory` two robots share); its ``clock``, if any, is the robot's.

    Returns
    -------
    Robot

    Examples
    --------
    >>> from labkit import rounded
    >>> from labkit.hardware import load_robot
    >>> with load_robot("parallel_scara", backend="mock") as robot:      # closed at the end of the block
    ...     _ = robot.move_to(0.0, 0.10)                                  # TCP (x, y), metres
    ...     print(robot.name, rounded(robot.position, 3), len(robot.timeline) > 0)
    parallel SCARA [0.  0.1] True
    >>> load_robot("scara")
    Traceback (most recent call last):
    ...
    labkit.errors.ConfigError: no robot config 'scara'; available: ['desktop_arm', 'parallel_scara'] (or give a path to a .toml)
    """
    if is_robot_name(path):
        path = robot_config(path)
    return Robot(load_config(path), backend=backend, clock=clock, dry_run=dry_run, factory=factory)


class Robot:
    """A configured robot (the module docstring's runtime). Build it with :func:`load_robot`.

    Parameters
    ----------
    config : dict
        A validated config (:func:`~labkit.hardware.config.load_config`).
    backend, clock, dry_run, factory
        As :func:`load_robot`; every move method can override ``dry_run``.

    Attributes
    ----------
    model : DesktopArm or ParallelScara
        The config's kinematic model, driven only through the motor interface every drivable model
        has (:mod:`labkit.robots`).
    joints : list of Stepper
        One per motor, in the config's order, with its steps, soft limits and axis name.
    gripper : Electromagnet, ServoClaw or None
        The config's ``[gripper]``.
    estop : EStop or None
        The e-stop input (:mod:`labkit.hardware.estop`): a trip releases everything and refuses
        every move until :meth:`reset_estop`.
    clock, timeline, bank, safety
        The clock, the mock's pin timeline (None on real pins), the pins and the safe-state bookkeeping.

    Examples
    --------
    >>> from labkit import rounded
    >>> from labkit.hardware import Robot, load_config, robot_config
    >>> robot = Robot(load_config(robot_config("parallel_scara")), backend="mock")
    >>> robot.backend, [s.name for s in robot.joints], robot.gripper.kind
    ('mock', ['left', 'right'], 'magnet')
    >>> rounded(robot.position, 4)          # home_mm = [0, 29.3], to the nearest half-step
    array([0.    , 0.0294])
    >>> robot.close()
    """

    def __init__(self, config, backend=None, clock=None, dry_run=False, factory=None):
        self.config, self.dry_run = config, bool(dry_run)
        self.model = robot_model(config["model"])
        if factory is None:
            backend = backend or choose_backend()[0]
        else:
            backend = "mock" if isinstance(factory, TimelineFactory) else "given"
        if clock is None:
            clock = getattr(factory, "clock", None) or (FakeClock() if backend == "mock" else MonotonicClock())
        self.clock, self.backend = clock, backend
        self.factory = factory if factory is not None else make_factory(backend, clock)
        self.bank = PinBank(self.factory)
        self.closed = False
        self.safety = Safety(on_exit=self.close)
        try:
            self._build()
        except BaseException:
            self.safety.release()
            self.bank.close()
            self.safety.detach()
            raise
        self._last_plan = None
        #: True when this robot's SIGTERM/SIGHUP guard is installed (main thread only)
        self.signals_guarded = guard_signals()

    # -- construction ------------------------------------------------------
    def _build(self):
        cfg, bank = self.config, self.bank
        qlim = np.asarray(self.model.qlim)
        home = self._home_q()
        self.joints = []
        for i, j in enumerate(cfg["joints"]):
            if j["driver"] == "a4988":  # the bank hands out one device per pin, so shared EN/MS pins are shared
                en = bank.output(j["enable_pin"], initial=True) if j.get("enable_pin") is not None else None
                ms = [bank.output(p) for p in j["ms_pins"]] if j.get("ms_pins") else None
                drv = A4988(bank.output(j["step_pin"]), bank.output(j["dir_pin"]), enable=en, ms=ms,
                            microsteps=j["microsteps"], clock=self.clock, pulse_width_s=j["pulse_width_s"],
                            dir_setup_s=j["dir_setup_s"])
                drv.hold = True   # holding torque between moves
            else:
                drv = ULN2003([bank.output(p) for p in j["pins"]], mode=j["mode"], clock=self.clock)
                drv.hold = False  # 64:1 gear holds; coils off between moves (they get hot)
            limits = j["limits"] or (float(qlim[0, i]), float(qlim[1, i]))
            st = Stepper(drv, steps_per_rev=j["steps_per_rev"], gear_ratio=j["gear_ratio"],
                         steps_per_deg=j["steps_per_deg"], limits=limits, position=home[i],
                         invert=j["invert"], name=j["name"])
            st.axis = j["axis"]
            self.safety.add(drv)
            self.joints.append(st)
        g = cfg["gripper"]
        self.gripper = None
        if g is not None:
            if g["type"] == "magnet":
                self.gripper = Electromagnet(bank.output(g["pin"]))
            else:
                servo = bank.servo(g["pin"], min_angle=0, max_angle=180, initial_angle=None,
                                   min_pulse_width=g["min_pulse_s"], max_pulse_width=g["max_pulse_s"])
                self.gripper = ServoClaw(servo, g["open_deg"], g["closed_deg"])
            self.safety.add(self.gripper)
        self.estop = None if cfg["estop_pin"] is None else EStop(bank, cfg["estop_pin"], self._estop_tripped, self.name)

    def _home_q(self):
        cfg = self.config
        if cfg["home_q"] is not None:
            return list(cfg["home_q"])
        if cfg["home_p"] is not None:
            return list(self.ik(*cfg["home_p"]))
        return [0.0] * len(cfg["joints"])

    # -- state ---------------------------------------------------------------
    def __repr__(self):
        return f"<Robot {self.name!r} ({self.backend}), q = {np.round(np.degrees(self.q), 3).tolist()} deg>"

    @property
    def name(self):
        """The config's ``[robot] name`` (e.g. "parallel SCARA"), used in every message."""
        return self.config["name"]

    @property
    def timeline(self):
        """The mock's pin timeline (None on real pins)."""
        return self.bank.timeline

    @property
    def q(self):
        """Current motor joint angles (rad), shape (n_joints,)."""
        return np.array([s.angle for s in self.joints])

    @property
    def home_q(self):
        """Home joint angles (rad), shape (n_joints,)."""
        return np.array(self._home_q())

    def full_q(self, q=None):
        """The model's joint angles (rad) from motor angles ``q`` (default :attr:`q`): (n_joints,) or (N, n_joints) in.

        Out (n,) or (N, n): n = 4 for the desktop arm (its passive joint 4 from [DesktopArm] eq 15), 2 for the SCARA.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit import rounded
        >>> from labkit.hardware import load_robot
        >>> arm = load_robot("desktop_arm", backend="mock")
        >>> rounded(np.degrees(arm.full_q()), 1)     # home (0, 45, 75) deg; joint 4 = 90 - 45 - 75
        array([  0.,  45.,  75., -30.])
        >>> arm.close()
        """
        return self.model.joints_from_motors(self.q if q is None else np.asarray(q, float))

    @property
    def position(self):
        """Tool position from forward kinematics of the tracked joint angles, metres: (3,) or (2,)."""
        return self.model.tool_position(self.full_q())

    @property
    def estop_device(self):
        """The e-stop input (a gpiozero ``DigitalInputDevice``), or None without ``estop_pin``."""
        return None if self.estop is None else self.estop.device

    def estop_pressed(self):
        """True while the e-stop input reads open (high): the mushroom is pressed, or its NC wire is cut or unplugged.

        False without an e-stop. A trip stays latched after the contact closes again: see :meth:`reset_estop`.

        Examples
        --------
        >>> from labkit.hardware import load_robot
        >>> robot = load_robot("parallel_scara", backend="mock")
        >>> robot.estop_pressed()                     # the mock's NC contact is closed
        False
        >>> robot.estop_device.pin.drive_high()       # pressed (or the wire cut): released at once
        >>> robot.estop_pressed(), robot.estop.latched is not None
        (True, True)
        >>> robot.close()
        """
        return self.estop is not None and self.estop.is_open()

    def reset_estop(self):
        """Allow moves again after an e-stop trip, once the contact is closed (the mushroom twisted free).

        True if the e-stop was tripped and is now reset, False if there was nothing to reset (or no
        e-stop). Raises :class:`~labkit.errors.EStopError` while the input still reads open (pressed,
        a cut wire): the trip stays latched.

        Examples
        --------
        >>> from labkit.hardware import load_robot
        >>> robot = load_robot("parallel_scara", backend="mock")
        >>> pin = robot.estop_device.pin
        >>> pin.drive_high(); pin.drive_low()         # pressed and twisted free while idle
        >>> robot.move_to(0.0, 0.10)
        Traceback (most recent call last):
        ...
        labkit.errors.EStopError: parallel SCARA: e-stop tripped (the e-stop input GPIO26 (pin 37) opened: ...
        >>> robot.reset_estop()
        True
        >>> _ = robot.move_to(0.0, 0.10)              # moves again
        >>> robot.close()
        """
        return False if self.estop is None else self.estop.reset()

    def _check_estop(self):
        """Refuse to energise anything while the e-stop is tripped (or its input reads open now)."""
        if self.estop is not None:
            self.estop.check()

    def _estop_tripped(self, reason):
        """The e-stop opened (the pin's callback while idle, or a move's poll): de-energise everything now."""
        self.release()

    def _stop_requested(self):
        """Polled before every tick: a signal that released the robot ends the move; else the e-stop."""
        if self.safety.tripped:
            raise HardwareError(f"{self.name}: {self.safety.tripped} released the drivers mid-move; the move "
                                "stopped (joint positions are the steps the motors took)")
        return self.estop is not None and self.estop.poll()

    def output_states(self):
        """``{bcm: (kind, function, level)}`` of every output pin, read from the pins (after :meth:`close` too).

        ``kind`` as :func:`~labkit.hardware.failsafe.pin_kinds`, ``function`` "output" (driven) or "input"
        (floating unless pulled), ``level`` 0.0/1.0 (a servo's PWM duty in between).

        Examples
        --------
        >>> from labkit.hardware import load_robot
        >>> robot = load_robot("parallel_scara", backend="mock")
        >>> robot.pick(0.0, 0.10)                     # magnet on
        >>> robot.output_states()[12]
        ('magnet', 'output', 1.0)
        >>> robot.close()                             # safe state: magnet off, still driven
        >>> robot.output_states()[12]
        ('magnet', 'output', 0.0)
        """
        states = self.bank.states()
        return {p: (kind, *states[p]) for p, (kind, _) in pin_kinds(self.config).items() if p in states}

    # -- kinematics ----------------------------------------------------------
    def ik(self, x, y, z=None):
        """Motor angles (n_joints,) rad for a tool position in metres (the model's ``motor_ikine``); nothing moves.

        ``z`` is required for the desktop arm and must be None for the planar SCARA.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.hardware import load_robot
        >>> robot = load_robot("parallel_scara", backend="mock")
        >>> np.round(robot.ik(0.0, 0.10), 4)          # (phi_L, phi_R), [ParallelScara] eq 1
        array([2.4398, 0.7018])
        >>> robot.ik(0.0, 0.10, 0.05)
        Traceback (most recent call last):
        ...
        labkit.errors.InputError: parallel SCARA: a tool position is x, y (metres); got x = 0.0, y = 0.1, z = 0.05 (this robot is planar)
        >>> robot.close()
        """
        axes = self.model.task_axes
        p = [v for v in (x, y, z) if v is not None]
        if len(p) != len(axes) or (z is None) != (len(axes) == 2):
            raise InputError(f"{self.name}: a tool position is {', '.join(axes)} (metres); got "
                             f"x = {x}, y = {y}, z = {z}" + (" (this robot is planar)" if len(axes) == 2 else ""))
        try:
            return self.model.motor_ikine(p)
        except LabkitError as exc:
            raise self._refused(exc)

    # -- planning and moving ---------------------------------------------------
    def plan_joints(self, q, label="", rate_hz=None, _solved=False):
        """A checked :class:`~labkit.hardware.motion.MovePlan` to motor angles ``q`` (n_joints,) rad; drives nothing.

        Checked whole: the model's ``check_motors`` (the arm's passive joint 4, the SCARA's loop and
        margins), the floor along the path, each motor's soft limits. ``rate_hz``: the step rate of the
        axis with the most steps (default the config's ``step_rate_hz``); ``label``: the plan table's title.

        Examples
        --------
        >>> from labkit.hardware import load_robot
        >>> robot = load_robot("parallel_scara", backend="mock")
        >>> plan = robot.plan_joints([2.44, 0.70], label="demo")
        >>> plan.deltas, round(plan.duration, 3)          # half-steps per motor; seconds at 500 Hz
        ([-275, 274], 0.548)
        >>> robot.plan_joints([0.0, 0.70])
        Traceback (most recent call last):
        ...
        labkit.errors.JointLimitError: parallel SCARA: motor angles [0.0, 40.107] deg: ...; no step was sent
        >>> robot.close()
        """
        q = np.asarray(q, float).reshape(-1)
        if q.shape != (len(self.joints),) or not np.isfinite(q).all():
            raise InputError(f"{self.name}: need {len(self.joints)} finite joint angles (rad); got {q.tolist()}")
        if not _solved:               # angles from motor_ikine passed the model's checks already
            self._check_model(q)
        self._check_floor(q)
        deltas = []
        for i, (s, qi) in enumerate(zip(self.joints, q)):
            try:
                deltas.append(s.steps_to(qi))
            except JointLimitError as exc:
                exc.joint = i
                raise
        return self._plan(deltas, label, rate_hz)

    def _check_model(self, q):
        """Refuse motor angles the mechanism cannot take (beyond each motor's own soft limits):
        the model's :meth:`check_motors` (the arm's passive joint 4, the SCARA's loop and margins)."""
        try:
            self.model.check_motors(q)
        except LabkitError as exc:
            raise self._refused(exc, f"motor angles {np.round(np.degrees(q), 3).tolist()} deg: ")

    def _refused(self, exc, detail=""):
        """The model's error ``exc``, reworded as this robot's refusal: its name once, then ``detail``."""
        msg = str(exc.args[0]).removeprefix(f"{self.model.name}: ")
        exc.args = (f"{self.name}: {detail}{msg}; no step was sent",)
        return exc

    #: joint-space samples per move checked against the model's floor (moves are straight lines in joint space)
    FLOOR_SAMPLES = 33

    def _check_floor(self, q):
        """Refuse a move whose target, or any point of its path, puts the tool below the model's ``floor_z``.

        A synchronised move steps all joints along one Bresenham line (:mod:`labkit.hardware.motion`), so they
        pass through ``q0 + s (q - q0)``, s in [0, 1]: the tool height is checked at :attr:`FLOOR_SAMPLES` s.
        A model without a floor (``floor_z`` None: the planar SCARA) has nothing to check.
        """
        floor = self.model.floor_z
        if floor is None:
            return
        q = np.asarray(q, float)
        path = self.q + np.linspace(0.0, 1.0, self.FLOOR_SAMPLES)[:, None] * (q - self.q)
        z = self.model.tool_position(self.model.joints_from_motors(path))[:, 2]
        k = len(z) - 1 if z[-1] < floor - 1e-9 else int(np.argmin(z))
        if z[k] < floor - 1e-9:
            where = ("put the tool at" if k == len(z) - 1 else
                     f"pass the tool (at {np.round(np.degrees(path[k]), 2).tolist()} deg on the way) through")
            raise UnreachableError(f"{self.name}: joint angles {np.round(np.degrees(q), 3).tolist()} deg {where} "
                                   f"z = {z[k] * 1000:.1f} mm, below the base plane (z = {floor * 1000:g} mm); "
                                   "no step was sent")

    def _plan(self, deltas, label, rate_hz=None):
        rate = self.config["step_rate_hz"] if rate_hz is None else float(rate_hz)
        if not 0 < rate <= self.config["max_rate_hz"]:
            raise ConfigError(f"{self.name}: step rate {rate} Hz outside (0, {self.config['max_rate_hz']}] Hz")
        return plan_move(self.joints, deltas, rate, self.config["accel"], self.config["start_rate_hz"], label)

    def plan_to(self, x, y, z=None):
        """The checked plan :meth:`move_to` runs to a tool position (metres): IK, limits, the arm's floor.

        Examples
        --------
        >>> from labkit.hardware import load_robot
        >>> arm = load_robot("desktop_arm", backend="mock")
        >>> plan = arm.plan_to(0.30, 0.0, 0.10)
        >>> plan.label, plan.deltas                       # microsteps per motor (base, shoulder, elbow)
        ('to [0.3, 0.0, 0.1] m', [0, 426, 869])
        >>> arm.plan_to(0.30, 0.0, -0.01)
        Traceback (most recent call last):
        ...
        labkit.errors.UnreachableError: desktop arm: target z = -10.0 mm is below the base plane (z = 0 mm); allowed: z >= 0 mm; no step was sent
        >>> arm.close()
        """
        floor = self.model.floor_z
        if floor is not None and z is not None and np.isfinite(z) and z < floor:
            raise UnreachableError(f"{self.name}: target z = {z * 1000:.1f} mm is below the base plane (z = "
                                   f"{floor * 1000:g} mm); allowed: z >= {floor * 1000:g} mm; no step was sent")
        return self.plan_joints(self.ik(x, y, z), _solved=True,
                                label=f"to {np.round([v for v in (x, y, z) if v is not None], 4).tolist()} m")

    def run(self, plan, dry_run=None):
        """Execute a plan of this robot (or print it when dry-running); returns the plan.

        A closed robot raises :class:`~labkit.errors.HardwareError`; a tripped e-stop
        :class:`~labkit.errors.EStopError`, before the move (nothing sent) or during it (no further pulse,
        everything released).

        Examples
        --------
        >>> from labkit import rounded
        >>> from labkit.hardware import load_robot
        >>> robot = load_robot("parallel_scara", backend="mock")
        >>> plan = robot.plan_to(0.0, 0.10)               # check first ...
        >>> _ = robot.run(plan)                           # ... then drive the pins
        >>> rounded(robot.position, 3)
        array([0. , 0.1])
        >>> robot.close()
        """
        self._last_plan = plan
        if self.dry_run if dry_run is None else dry_run:
            print(plan)
            return plan
        if self.closed:
            raise HardwareError(f"{self.name} is closed (its outputs are parked at their safe levels); "
                                "load_robot again to move")
        self._check_estop()
        self.safety.tripped = None
        try:
            execute(plan, self.clock, estop=self._stop_requested)
        except EStopError as exc:
            self.release()
            exc.args = (f"{self.name}: {exc.args[0]} ({self.estop.latched}); the drivers are released. Twist the "
                        "mushroom free, then reset_estop()",)
            raise
        except BaseException:
            self.release()
            raise
        for s in self.joints:
            if not s.driver.hold:
                s.driver.release()
        return plan

    def move_joints(self, q, dry_run=None, rate_hz=None):
        """Move all motors to angles ``q`` (n_joints,) rad: :meth:`plan_joints`, then :meth:`run`.

        They start and stop together (one Bresenham line in steps).

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.hardware import load_robot
        >>> arm = load_robot("desktop_arm", backend="mock")
        >>> _ = arm.move_joints(np.radians([10, 40, 80]))
        >>> arm.degrees()                                  # to the nearest microstep
        [10.009, 40.001, 80.002]
        >>> arm.move_joints(np.radians([0, 40, 110]))
        Traceback (most recent call last):
        ...
        labkit.errors.JointLimitError: elbow: 110.000 deg is outside the soft limits [-20.000, 95.000] deg; no step was sent
        >>> arm.close()
        """
        return self.run(self.plan_joints(q, rate_hz=rate_hz), dry_run)

    def move_to(self, x, y, z=None, dry_run=None):
        """Move the tool to (x, y[, z]) metres in the base frame: :meth:`plan_to`, :meth:`run`.

        ``z`` is the desktop arm's height (None for the planar SCARA). The path is a straight line in
        joint space, not in x, y, z.

        Examples
        --------
        >>> from labkit import rounded
        >>> from labkit.hardware import load_robot
        >>> arm = load_robot("desktop_arm", backend="mock")
        >>> _ = arm.move_to(0.30, 0.0, 0.10)
        >>> rounded(arm.position, 3)                      # FK of the steps taken
        array([0.3, 0. , 0.1])
        >>> arm.move_to(0.60, 0.0, 0.10)
        Traceback (most recent call last):
        ...
        labkit.errors.UnreachableError: desktop arm: ... is out of reach: ...; no step was sent
        >>> arm.close()
        """
        return self.run(self.plan_to(x, y, z), dry_run)

    def jog(self, joint, delta, dry_run=None):
        """Move one joint (index, name or axis: :meth:`joint_index`) by ``delta`` rad; returns the plan that ran.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.hardware import load_robot
        >>> arm = load_robot("desktop_arm", backend="mock")
        >>> _ = arm.jog("base", np.radians(15))
        >>> _ = arm.jog("z", np.radians(-5))                # the elbow, by its axis name
        >>> arm.degrees()
        [15.002, 44.998, 70.002]
        >>> arm.close()
        """
        i = self.joint_index(joint)
        q = self.q
        q[i] += delta
        return self.move_joints(q, dry_run)

    def home(self, dry_run=None):
        """Move to the configured home pose, a plan labelled "home" (no homing switches: the robot must start at home).

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.hardware import load_robot
        >>> robot = load_robot("parallel_scara", backend="mock")
        >>> _ = robot.move_to(0.03, 0.12)
        >>> _ = robot.home()
        >>> bool(np.allclose(robot.q, robot.home_q, atol=0.002))      # back to within a half-step
        True
        >>> robot.close()
        """
        return self.run(self.plan_joints(self.home_q, label="home"), dry_run)

    def wait(self, seconds):
        """Pause ``seconds`` on the robot's clock (the mock's fake clock passes them at once)."""
        self.clock.sleep_until(self.clock.now() + float(seconds))

    def _gripper(self):
        if self.gripper is None:
            raise ConfigError(f"{self.name}: this config has no [gripper]")
        return self.gripper

    def _descend(self, x, y, z, dry_run):
        g = self.config["gripper"]
        if x is None:
            return False
        if len(self.model.task_axes) == 3 and g["approach"]:   # approach from above: a 3-D tool only
            z = self.position[2] if z is None else z
            self.move_to(x, y, z + g["approach"], dry_run)
            self.move_to(x, y, z, dry_run)
            return True
        self.move_to(x, y, z, dry_run)
        return False

    def pick(self, x=None, y=None, z=None, dry_run=None):
        """(Move to (x, y[, z]) m and) grip: claw closes / magnet on ([ParallelScara] magOn), then lift.

        With a target a claw opens first; a 3-D tool comes down from the config's ``approach_mm`` above
        the target and goes back up after gripping (the planar SCARA just moves there; the arm's z None
        keeps the height). The gripper then settles for ``settle_s``. Nothing moves while the e-stop is
        tripped; a config without ``[gripper]`` is a :class:`~labkit.errors.ConfigError`.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.hardware import load_robot
        >>> arm = load_robot("desktop_arm", backend="mock")
        >>> arm.pick(0.28, 0.05, 0.05)                      # claw opens, down, closes, up 30 mm
        >>> arm.gripper.state, np.round(arm.position, 3)
        ('closed', array([0.28, 0.05, 0.08]))
        >>> arm.close()
        """
        self._grip_at("grip", x, y, z, dry_run)

    def place(self, x=None, y=None, z=None, dry_run=None):
        """(Move to (x, y[, z]) m and) let go: claw opens / magnet off ([ParallelScara] magOff); as :meth:`pick`.

        Examples
        --------
        >>> from labkit.hardware import load_robot
        >>> robot = load_robot("parallel_scara", backend="mock")
        >>> robot.pick(0.0, 0.10)                           # magnet on over the part
        >>> robot.place(0.03, 0.12)                         # carried there, magnet off
        >>> robot.gripper.state, [round(float(v), 3) for v in robot.position]
        ('off', [0.03, 0.12])
        >>> robot.close()
        """
        self._grip_at("ungrip", x, y, z, dry_run)

    def _grip_at(self, action, x, y, z, dry_run):
        """pick/place: descend if a target is given, ``grip.grip()``/``grip.ungrip()``, settle, lift back."""
        grip = self._gripper()
        dry = self.dry_run if dry_run is None else dry_run
        if not dry:
            self._check_estop()                 # a claw moves, a magnet holds: nothing while tripped
        if action == "grip" and x is not None and grip.kind == "servo" and not dry:
            grip.ungrip()                       # open the claw before going down onto the part
        lifted = self._descend(x, y, z, dry_run)
        if dry:
            print(f"{self.name}: gripper {action} ({grip.kind})")
            return
        getattr(grip, action)()
        self.wait(self.config["gripper"]["settle_s"])
        if lifted:
            self.move_to(x, y, (z if z is not None else self.position[2]) + self.config["gripper"]["approach"])

    # -- action groups -------------------------------------------------------
    def joint_index(self, key):
        """Index into :attr:`joints` of a joint given as an index, a ``name`` or an ``axis``.

        Examples
        --------
        >>> from labkit.hardware import load_robot
        >>> robot = load_robot("parallel_scara", backend="mock")
        >>> robot.joint_index("right"), robot.joint_index("L"), robot.joint_index(1)
        (1, 0, 1)
        >>> robot.joint_index("z")
        Traceback (most recent call last):
        ...
        labkit.errors.ConfigError: parallel SCARA: no joint 'z'; joints: left (axis L), right (axis R)
        >>> robot.close()
        """
        if isinstance(key, (int, np.integer)) and 0 <= key < len(self.joints):
            return int(key)
        for i, s in enumerate(self.joints):
            if key in (s.name, s.axis):
                return i
        raise ConfigError(f"{self.name}: no joint {key!r}; joints: "
                          + ", ".join(f"{s.name} (axis {s.axis})" for s in self.joints))

    def plan_actions(self, path=None, group=None):
        """``(name, items)``: one group of an XML action file ([DesktopArm] §2.2), checked whole.

        ``path`` defaults to the config's ``action_file``, ``group`` to the file's only one. ``items``
        are ``("steps", [steps per joint])``, ``("gripper", "grip" | "ungrip")`` and ``("wait", seconds)``
        in order (an unsynchronised action becomes one "steps" per motor); every move is checked against
        the soft limits from the current position, in order (:class:`~labkit.errors.JointLimitError`
        names the group and item).

        Examples
        --------
        >>> from labkit.hardware import load_robot
        >>> arm = load_robot("desktop_arm", backend="mock")
        >>> name, items = arm.plan_actions(group="ACT_G0")    # the shipped desktop_arm/actions.xml
        >>> items[:3]
        [('steps', [1024, 2048, 0]), ('gripper', 'grip'), ('wait', 0.5)]
        >>> arm.close()
        """
        path = path or self.config["action_file"]
        if path is None:
            raise ConfigError(f"{self.name}: no action file given and none in the config (robot.action_file)")
        groups = read_actions(path)
        if group is None:
            if len(groups) != 1:
                raise ConfigError(f"{path}: holds groups {list(groups)}; name the one to run")
            group = next(iter(groups))
        if group not in groups:
            raise ConfigError(f"{path}: no group {group!r}; groups: {list(groups)}")
        pos = [s.position_steps for s in self.joints]
        items = []
        for k, item in enumerate(groups[group]):
            if item[0] != "move":
                if item[0] == "gripper":
                    self._gripper()
                items.append(item)
                continue
            moves = [(self.joint_index(axis), steps) for axis, steps in item[1]]
            parts = [moves] if item[2] else [[m] for m in moves]
            for part in parts:
                deltas = [0] * len(self.joints)
                for i, steps in part:
                    deltas[i] += steps
                for i, s in enumerate(self.joints):
                    ang = s.steps_to_angle(pos[i] + deltas[i])
                    try:
                        s.check(ang)
                    except JointLimitError as exc:
                        raise JointLimitError(f"{path}: group {group!r} item {k + 1}: {exc}", joint=i, value=ang,
                                              qlim=s.limits) from None
                    pos[i] += deltas[i]
                items.append(("steps", deltas))
        return group, items

    def run_actions(self, path=None, group=None, dry_run=None):
        """Run one group of :meth:`plan_actions` (its arguments; nothing runs if a move fails its checks); its name.

        With ``dry_run`` each move's plan and gripper action is printed and the positions restored after.

        Examples
        --------
        >>> from labkit.hardware import load_robot
        >>> arm = load_robot("desktop_arm", backend="mock")
        >>> arm.run_actions(group="ACT_G0")            # x, y out; grip; wait; back and z -512 steps; open
        'ACT_G0'
        >>> arm.degrees(), arm.gripper.state           # the elbow ends 512 microsteps lower
        ([0.0, 44.998, 72.0], 'open')
        >>> arm.close()
        """
        name, items = self.plan_actions(path, group)
        dry = self.dry_run if dry_run is None else dry_run
        for item in items:
            if item[0] == "steps":
                if dry:  # plan from the simulated position without moving
                    plan = self._plan(item[1], f"{name}")
                    print(plan)
                    for s, d in zip(self.joints, item[1]):
                        s.position_steps += d
                else:
                    self.run(self._plan(item[1], name))
            elif item[0] == "gripper":
                if dry:
                    print(f"{self.name}: gripper {item[1]}")
                else:
                    self._check_estop()
                    getattr(self.gripper, item[1])()
            elif item[0] == "wait" and not dry:
                self.wait(item[1])
        if dry:  # undo the simulated positions
            for s, d in zip(self.joints, [sum(it[1][i] for it in items if it[0] == "steps")
                                          for i in range(len(self.joints))]):
                s.position_steps -= d
        return name

    # -- safety ------------------------------------------------------------------
    def release(self):
        """De-energise: A4988s disabled (STEP low, DIR held), ULN2003 coils off, magnet off, servo pulses stopped.

        The robot stays usable: the next move enables the drivers again. Does nothing once closed.

        Examples
        --------
        >>> from labkit.hardware import load_robot
        >>> robot = load_robot("parallel_scara", backend="mock")
        >>> robot.pick(0.0, 0.10)
        >>> robot.release()
        >>> robot.gripper.state, robot.closed
        ('off', False)
        >>> robot.close()
        """
        if not self.closed:
            self.safety.release()

    def close(self):
        """Release everything and keep it released: the outputs stay driven at their safe levels. Idempotent.

        The gpiozero devices are closed but their pins parked as outputs
        (:func:`~labkit.hardware.pins.park`), not returned to floating inputs; the e-stop input is closed;
        the SIGTERM/SIGHUP handlers are restored when this is the last open robot.

        Examples
        --------
        >>> from labkit.hardware import load_robot
        >>> robot = load_robot("parallel_scara", backend="mock")
        >>> robot.close()
        >>> sorted({level for _, _, level in robot.output_states().values()})   # every output driven low
        [0.0]
        >>> robot.move_to(0.0, 0.10)
        Traceback (most recent call last):
        ...
        labkit.errors.HardwareError: parallel SCARA is closed (its outputs are parked at their safe levels); load_robot again to move
        """
        if self.closed:
            return
        # a SIGTERM landing half-way through parking would leave the rest to gpiozero's floating close:
        # it releases at once, but its handler (or the exit) runs once every pin is parked
        with signals_deferred():
            try:
                self.safety.release()
            finally:
                try:
                    self.bank.close()
                finally:
                    self.closed = True
                    self.safety.detach()
                    if getattr(self, "signals_guarded", False):
                        self.signals_guarded = False
                        unguard_signals()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close()
        return False

    def degrees(self):
        """:attr:`q` in degrees rounded to 3 decimals, a list for printing.

        Examples
        --------
        >>> from labkit.hardware import load_robot
        >>> arm = load_robot("desktop_arm", backend="mock")
        >>> arm.degrees()                              # home_deg = [0, 45, 75], to the nearest microstep
        [0.0, 44.998, 74.999]
        >>> arm.close()
        """
        return [round(math.degrees(v), 3) for v in self.q]
