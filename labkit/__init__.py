"""labkit: Jupyter-first robotics courseware.

``import labkit`` is light on purpose (numpy, scipy and the standard library):
the robot runtime must fit a Raspberry Pi Zero 2W. Subpackages load what they
need when they are imported.
"""

from labkit import errors, kinematics, robots

__version__ = "0.1.0"

__all__ = ["errors", "kinematics", "robots", "__version__"]
