"""Concrete robot models: the desktop arm ([DesktopArm]), the Panda ([PandaHandover]), the parallel SCARA ([ParallelScara]).

Every model is a :class:`RobotModel` (:mod:`.interface`): ``n``, ``qlim`` (2, n), ``qz``/``qr``, the
tool's ``task_axes``, ``tool_position`` and ``ikine_point`` returning an
:class:`~labkit.kinematics.IKResult` whose ``success`` is verified. The arms are also
:class:`ArmModel` s (4x4 ``fkine``, pose ``ikine``, (6, n) ``jacob0``, the Robotics Toolbox's names);
the two robots labkit drives on steppers are :class:`SteppedModel` s, what the runtime
(:class:`labkit.hardware.Robot`) needs. :data:`MODELS` (:mod:`.registry`) builds each by name and
names what the views call to draw it. ``tests/test_robot_interface.py`` holds every entry to it.
"""

from labkit.robots.desktop_arm import DESKTOP_ARM, DesktopArm, desktop_arm
from labkit.robots.interface import ArmModel, RobotModel, SteppedModel
from labkit.robots.panda import PANDA_FLANGE, PANDA_MDH, panda
from labkit.robots.registry import CHAIN_VIEWS, MODELS, ModelEntry, robot_model, views_of
from labkit.robots.scara import ParallelScara

__all__ = ["DESKTOP_ARM", "DesktopArm", "desktop_arm", "PANDA_FLANGE", "PANDA_MDH", "panda", "ParallelScara",
           "RobotModel", "ArmModel", "SteppedModel", "MODELS", "ModelEntry", "CHAIN_VIEWS", "robot_model",
           "views_of"]
