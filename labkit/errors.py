"""labkit's error hierarchy.

Every error labkit raises on purpose derives from :class:`LabkitError`, so a
lab or a robot runtime can catch labkit's own failures in one place. Errors
about bad values also derive from :class:`ValueError`, so code written for
numpy/scipy conventions keeps working.
"""

__all__ = [
    "LabkitError",
    "InputError",
    "UnreachableError",
    "JointLimitError",
    "ConvergenceError",
    "CalibrationError",
    "HardwareError",
    "EStopError",
    "ConfigError",
    "NotebookError",
    "GradingError",
    "AuthoringWarning",
]


class LabkitError(Exception):
    """Base class of every error labkit raises on purpose.

    Examples
    --------
    >>> from labkit.errors import InputError, LabkitError
    >>> from labkit.kinematics import quat_to_matrix
    >>> try:
    ...     quat_to_matrix([0.0, 0.0, 0.0, 0.0])
    ... except LabkitError as exc:
    ...     print(type(exc).__name__, "-", exc)
    InputError - quaternion has zero norm; a rotation needs a non-zero quaternion
    >>> issubclass(InputError, LabkitError)
    True
    """


class InputError(LabkitError, ValueError):
    """An argument has the wrong shape, dtype, or holds NaN/inf.

    Examples
    --------
    The message names the argument and what is allowed:

    >>> from labkit.errors import InputError
    >>> from labkit.kinematics import euler_to_quat
    >>> try:
    ...     euler_to_quat([0.1, 0.2])
    ... except ValueError as exc:
    ...     print(type(exc).__name__, "-", exc)
    InputError - Euler angles must be 3 finite values (shape (3,) or (N, 3)); got shape (2,)
    """


class UnreachableError(LabkitError, ValueError):
    """A target lies outside the robot's reachable workspace.

    Parameters
    ----------
    message : str
        What was out of reach, and the reachable range.
    mask : ndarray of bool, shape (N,), optional
        For a batched call, True for each target that failed; kept as the
        attribute ``mask`` (``None`` when not set).

    Examples
    --------
    >>> from labkit.errors import UnreachableError
    >>> from labkit.robots import desktop_arm
    >>> arm = desktop_arm()
    >>> home = arm.fkine(arm.qr)[:3, 3]             # a reachable point, m
    >>> try:
    ...     arm.ikine_geometric([home, [1.0, 0.0, 0.0]])
    ... except UnreachableError as exc:
    ...     print(exc.mask)
    ...     print(exc)
    [False  True]
    desktop arm: target [1.0, 0.0, 0.0] m is out of reach: wrist distance from shoulder 0.9357 m, ...
    """

    def __init__(self, message, mask=None):
        super().__init__(message)
        self.mask = mask


class JointLimitError(LabkitError, ValueError):
    """A joint value (commanded or needed by a target) is outside its range.

    Each parameter is kept as the attribute of the same name (``None`` when not given).

    Parameters
    ----------
    message : str
        Which joint, its value and its allowed range.
    joint : int, optional
        The 0-based joint index.
    value : float, optional
        The offending value (rad for a revolute joint, m for a prismatic one).
    qlim : (float, float), optional
        The allowed ``(low, high)`` range, in the same units as ``value``.
    mask : ndarray of bool, shape (N,), optional
        For a batched call, True for each target (or configuration) that failed.

    Examples
    --------
    >>> from labkit.errors import JointLimitError
    >>> from labkit.robots import desktop_arm
    >>> try:
    ...     desktop_arm().check_limits([0.0, 1.6, 0.0, 0.0])   # shoulder at 1.6 rad
    ... except JointLimitError as exc:
    ...     print(exc)
    ...     print(exc.joint, exc.value, [round(v, 4) for v in exc.qlim])
    joint 2 of desktop arm is 1.6, outside its range [-0.261799, 1.39626]
    1 1.6 [-0.2618, 1.3963]
    """

    def __init__(self, message, joint=None, value=None, qlim=None, mask=None):
        super().__init__(message)
        self.joint = joint
        self.value = value
        self.qlim = qlim
        self.mask = mask


class ConvergenceError(LabkitError, RuntimeError):
    """An iterative solver did not reach its tolerance, or a simulation diverged.

    Examples
    --------
    A stiffness far too high for a 1 ms step makes the simulated arm blow up:

    >>> from labkit.errors import ConvergenceError
    >>> from labkit.motion import TwoLinkArm, simulate_two_link
    >>> try:
    ...     simulate_two_link(TwoLinkArm(), q0=[0.3, 0.6], x_d=[0.5, 0.2], K=1e9)   # N/m
    ... except ConvergenceError as exc:
    ...     print(exc)
    the simulation diverged at t = 0.003 s (joint rates ...); lower the gains or dt (sqrt(K/m) dt must stay below 2)
    """


class CalibrationError(LabkitError, ValueError):
    """A calibration could not be computed (board not found, too few points...).

    Examples
    --------
    >>> from labkit.errors import CalibrationError
    >>> from labkit.vision import ScaleCalibration
    >>> try:
    ...     ScaleCalibration(scale=-0.0005, v_x=0.0, v_y=0.0, t_y=0.095)   # scale in m per pixel
    ... except CalibrationError as exc:
    ...     print(exc)
    scale must be a positive number of metres per pixel; got -0.0005
    """


class HardwareError(LabkitError, RuntimeError):
    """The GPIO layer or a device refused or failed an operation.

    Examples
    --------
    >>> from labkit.errors import HardwareError
    >>> from labkit.vision import ImageFolder
    >>> try:
    ...     ImageFolder("no_such_folder")
    ... except HardwareError as exc:
    ...     print(exc)
    image folder no_such_folder does not exist...
    """


class EStopError(HardwareError):
    """The e-stop tripped (its NC contact opened: pressed, a cut wire, unplugged): nothing moves until reset.

    A move it stops mid-way releases the drivers and sends no further pulse; a move asked for while
    it is tripped is refused before its first pulse (:mod:`labkit.hardware.estop`).

    Examples
    --------
    A 28BYJ-48 joint on mock pins, its e-stop pressed 0.1 s into a 200-step move at 500 steps/s:

    >>> from labkit.errors import EStopError
    >>> from labkit.hardware import FakeClock, PinBank, Stepper, TimelineFactory, ULN2003, execute, plan_move
    >>> clock = FakeClock()
    >>> bank = PinBank(TimelineFactory(clock))
    >>> joint = Stepper(ULN2003([bank.output(p) for p in (5, 6, 13, 19)], clock=clock))
    >>> try:
    ...     execute(plan_move([joint], [200], 500), clock, estop=lambda: clock.t >= 0.1)
    ... except EStopError as exc:
    ...     print(exc)
    e-stop pressed: move stopped after 49 of 200 ticks
    >>> joint.position_steps                          # what the motor really did
    49
    >>> bank.close()
    """


class ConfigError(LabkitError, ValueError):
    """A robot or lab configuration file is invalid (or cannot be found).

    Examples
    --------
    >>> from labkit.errors import ConfigError
    >>> from labkit.hardware.cli import resolve_robot
    >>> try:
    ...     resolve_robot("no_such_robot")
    ... except ConfigError as exc:
    ...     print(exc)
    no robot config 'no_such_robot'; available: [...] (or give a path to a .toml)
    """


class NotebookError(LabkitError, ValueError):
    """A notebook is malformed or breaks the lab format.

    Examples
    --------
    >>> from labkit.errors import NotebookError
    >>> from labkit.grading import read_notebook
    >>> _ = open("notes.ipynb", "w").write("just text")
    >>> try:
    ...     read_notebook("notes.ipynb")
    ... except NotebookError as exc:
    ...     print(exc)
    notes.ipynb: malformed JSON (line 1, column 1: Expecting value)
    """


class GradingError(LabkitError, RuntimeError):
    """Grading could not proceed (no submissions, wrong lab, ...).

    Examples
    --------
    >>> from labkit.errors import GradingError
    >>> from labkit.grading.gradebook import export_rows
    >>> try:
    ...     export_rows([], "excel")
    ... except GradingError as exc:
    ...     print(exc)
    --format 'excel': use one of canvas, moodle
    """


class AuthoringWarning(UserWarning):
    """A notebook breaks one of labkit's authoring rules that nbgrader's format allows.

    ``labkit validate`` refuses such a lab; ``labkit assign`` and ``labkit
    grade`` warn with this (once per rule and notebook) and go on, so a
    course written for nbgrader assigns and grades as it is (see
    :mod:`labkit.grading.rules`).

    Examples
    --------
    >>> import warnings
    >>> from labkit.errors import AuthoringWarning
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     warnings.warn(AuthoringWarning("p1.ipynb breaks labkit's authoring rule 'kernelspec'"))
    >>> caught[0].category.__name__, issubclass(AuthoringWarning, UserWarning)
    ('AuthoringWarning', True)
    """
