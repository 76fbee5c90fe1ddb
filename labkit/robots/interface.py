"""What a robot model is, as :class:`typing.Protocol` s: every model, the serial arms, the stepper-driven ones.

The papers' robots share the Robotics Toolbox's names, but ``fkine`` of an arm is a 4x4 pose and of
the planar SCARA an (x, y) point, so the interface splits where the meaning does:
:class:`RobotModel` is what every model has in its task space, :class:`ArmModel` adds a serial
arm's poses and (6, n) Jacobian, :class:`SteppedModel` what :class:`labkit.hardware.Robot` needs to
drive motors. ``isinstance(model, SteppedModel)`` asks whether a model *can* do something (by its
members' names), never which robot it is; ``tests/test_robot_interface.py`` holds every entry of
:data:`labkit.robots.MODELS` to the shapes and meanings written here.
"""

from typing import Optional, Protocol, runtime_checkable

import numpy as np

from labkit.kinematics import IKResult

__all__ = ["RobotModel", "ArmModel", "SteppedModel"]


@runtime_checkable
class RobotModel(Protocol):
    """Every labkit robot model: joints, limits, and the tool in task space.

    Parameters
    ----------
    *args, **kwargs
        None: a protocol is a type to check against, not one to build.

    Attributes
    ----------
    name : str
        Shown in messages (``"desktop arm"``, ``"parallel SCARA"``).
    model_key : str or None
        Its key in :data:`labkit.robots.MODELS`, where the views find how to draw it; None for a
        serial chain that no entry names (it is drawn as a chain).
    n : int
        Number of joints.
    qlim : ndarray, shape (2, n)
        Lower and upper joint limits, rad.
    qz, qr : ndarray, shape (n,)
        The all-zero and the ready configuration, rad.
    task_axes : tuple of str
        The base-frame coordinates the tool moves in, ``("x", "y", "z")`` or the SCARA's ``("x", "y")``.

    Examples
    --------
    >>> from labkit.robots import RobotModel, robot_model
    >>> sc = robot_model("parallel_scara")
    >>> isinstance(sc, RobotModel), sc.task_axes
    (True, ('x', 'y'))
    >>> res = sc.ikine_point(sc.tool_position(sc.qr))       # the same IKResult as every model's
    >>> bool(res.success)
    True
    """

    name: str
    model_key: Optional[str]
    n: int
    qlim: np.ndarray
    qz: np.ndarray
    qr: np.ndarray
    task_axes: tuple

    def tool_position(self, q) -> np.ndarray:
        """Tool position (..., len(task_axes)) m for joint values q (..., n) rad."""

    def ikine_point(self, p) -> IKResult:
        """Joint values putting the tool at point(s) p (len(task_axes),) or (N, len(task_axes)) m;
        ``success`` verified by :meth:`tool_position` and ``qlim``, never assumed."""


@runtime_checkable
class ArmModel(RobotModel, Protocol):
    """A serial arm: a :class:`RobotModel` whose tool has a full pose.

    Parameters
    ----------
    *args, **kwargs
        None: a protocol is a type to check against, not one to build.

    Attributes
    ----------
    base, tool : ndarray, shape (4, 4)
        World-to-base and flange-to-tool transforms.

    Examples
    --------
    >>> from labkit.robots import ArmModel, robot_model
    >>> [isinstance(robot_model(k), ArmModel) for k in ("desktop_arm", "panda", "parallel_scara")]
    [True, True, False]
    >>> arm = robot_model("panda")
    >>> arm.fkine(arm.qr).shape, arm.jacob0(arm.qr).shape
    ((4, 4), (6, 7))
    """

    base: np.ndarray
    tool: np.ndarray

    def fkine(self, q) -> np.ndarray:
        """Tool pose (..., 4, 4) for joint values (..., n)."""

    def ikine(self, T, q0=None, **kwargs) -> IKResult:
        """Joint values for tool pose(s) T (4, 4) or (N, 4, 4), starting from q0."""

    def jacob0(self, q) -> np.ndarray:
        """Geometric Jacobian (..., 6, n) in the base frame: rows vx, vy, vz, wx, wy, wz."""


@runtime_checkable
class SteppedModel(RobotModel, Protocol):
    """A :class:`RobotModel` that :class:`labkit.hardware.Robot` drives on stepper motors.

    Some joints may be passive (the desktop arm's gripper link follows its motors, [DesktopArm] eq 15):
    motors and model joints are converted both ways.

    Parameters
    ----------
    *args, **kwargs
        None: a protocol is a type to check against, not one to build.

    Attributes
    ----------
    motor_count : int
        Number of motors (the first ``motor_count`` joints are driven).
    floor_z : float or None
        Height the tool never goes below, metres (None: the tool moves in a plane).

    Examples
    --------
    >>> from labkit.robots import SteppedModel, robot_model
    >>> arm = robot_model("desktop_arm")
    >>> isinstance(arm, SteppedModel), arm.motor_count, arm.n, isinstance(robot_model("panda"), SteppedModel)
    (True, 3, 4, False)
    """

    motor_count: int
    floor_z: Optional[float]

    def joints_from_motors(self, qm) -> np.ndarray:
        """Model joints (..., n) from motor angles (..., motor_count), rad."""

    def motors_from_joints(self, q) -> np.ndarray:
        """Motor angles (..., motor_count) from model joints (..., n), rad."""

    def motor_ikine(self, p) -> np.ndarray:
        """Motor angles (motor_count,) rad for a tool position (len(task_axes),) m; raises when unreachable."""

    def check_motors(self, qm) -> np.ndarray:
        """The model joints (n,) for motor angles (motor_count,); raises what the mechanism cannot take."""
