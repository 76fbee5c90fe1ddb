"""Concrete robot models: the desktop arm ([DesktopArm]), the Panda ([PandaHandover]), the parallel SCARA ([ParallelScara])."""

from labkit.robots.desktop_arm import DESKTOP_ARM, DesktopArm, desktop_arm
from labkit.robots.panda import PANDA_FLANGE, PANDA_MDH, panda
from labkit.robots.scara import ParallelScara

__all__ = ["DESKTOP_ARM", "DesktopArm", "desktop_arm", "PANDA_FLANGE", "PANDA_MDH", "panda", "ParallelScara"]
