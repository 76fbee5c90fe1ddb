"""Motion: DMPs (incl. difference-based), impedance and variable-impedance simulation, task sequencing."""

from labkit.motion.dmp import DMP, DMPSequence

__all__ = ["DMP", "DMPSequence"]
