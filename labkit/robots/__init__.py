"""Concrete robot models: the desktop arm (seed 000), the Panda (seed 001), the parallel SCARA (seed 002)."""

from labkit.robots.desktop_arm import DESKTOP_ARM, DesktopArm, desktop_arm
from labkit.robots.panda import PANDA_FLANGE, PANDA_MDH, panda
from labkit.robots.scara import ParallelScara

__all__ = ["DESKTOP_ARM", "DesktopArm", "desktop_arm", "PANDA_FLANGE", "PANDA_MDH", "panda", "ParallelScara"]
