"""Concrete robot models: the desktop arm ([DesktopArm]), the Panda ([PandaHandover]), the parallel SCARA ([ParallelScara]).

Every model speaks one interface, the Robotics Toolbox's names: ``fkine`` (batch on a leading
axis), ``ikine`` returning an :class:`~labkit.kinematics.IKResult` whose ``success`` is verified
by FK, ``jacob0``, ``qlim`` (2, n), ``qz``/``qr`` joint vectors and ``n``. The two robots labkit
drives on steppers add what the runtime (:class:`labkit.hardware.Robot`) needs to drive motors:
``motor_count``, ``task_axes``, ``floor_z``, ``joints_from_motors``/``motors_from_joints``,
``tool_position``, ``motor_ikine`` and ``check_motors``. ``tests/test_robot_interface.py`` holds
all three to it.
"""

from labkit.errors import InputError
from labkit.robots.desktop_arm import DESKTOP_ARM, DesktopArm, desktop_arm
from labkit.robots.panda import PANDA_FLANGE, PANDA_MDH, panda
from labkit.robots.scara import ParallelScara

__all__ = ["DESKTOP_ARM", "DesktopArm", "desktop_arm", "PANDA_FLANGE", "PANDA_MDH", "panda", "ParallelScara",
           "MODELS", "robot_model"]

#: the models a robot config's ``[robot] model`` may name, and how each is built
MODELS = {"desktop_arm": desktop_arm, "parallel_scara": ParallelScara, "panda": panda}


def robot_model(name):
    """The kinematic model called ``name`` in :data:`MODELS` (a robot config's ``[robot] model``).

    Parameters
    ----------
    name : str
        ``"desktop_arm"``, ``"parallel_scara"`` or ``"panda"``.

    Returns
    -------
    DesktopArm, ParallelScara or Chain
        A new model with the paper's dimensions.

    Raises
    ------
    InputError
        If ``name`` is not a key of :data:`MODELS`.

    Examples
    --------
    >>> from labkit.robots import robot_model
    >>> robot_model("parallel_scara").n
    2
    >>> robot_model("scara")
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: no robot model 'scara'; allowed: desktop_arm, parallel_scara, panda
    """
    if name not in MODELS:
        raise InputError(f"no robot model {name!r}; allowed: {', '.join(MODELS)}")
    return MODELS[name]()
