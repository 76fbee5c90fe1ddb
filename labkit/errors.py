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
]


class LabkitError(Exception):
    """Base class of every error labkit raises on purpose."""


class InputError(LabkitError, ValueError):
    """An argument has the wrong shape, dtype, or holds NaN/inf."""


class UnreachableError(LabkitError, ValueError):
    """A target lies outside the robot's reachable workspace.

    ``mask`` (when set) marks, for a batched call, which targets failed.
    """

    def __init__(self, message, mask=None):
        super().__init__(message)
        self.mask = mask


class JointLimitError(LabkitError, ValueError):
    """A joint value (commanded or needed by a target) is outside its range.

    ``joint`` is the 0-based joint index, ``value`` the offending value and
    ``qlim`` the allowed ``(low, high)`` range, all in the API's units.
    ``mask`` (when set) marks, for a batched call, which targets failed.
    """

    def __init__(self, message, joint=None, value=None, qlim=None, mask=None):
        super().__init__(message)
        self.joint = joint
        self.value = value
        self.qlim = qlim
        self.mask = mask


class ConvergenceError(LabkitError, RuntimeError):
    """An iterative solver did not reach its tolerance."""


class CalibrationError(LabkitError, ValueError):
    """A calibration could not be computed (board not found, too few points...)."""


class HardwareError(LabkitError, RuntimeError):
    """The GPIO layer or a device refused or failed an operation."""


class EStopError(HardwareError):
    """The e-stop button was pressed: the move stopped and the drivers were released."""


class ConfigError(LabkitError, ValueError):
    """A robot or lab configuration file is invalid."""


class NotebookError(LabkitError, ValueError):
    """A notebook is malformed or breaks the lab format."""


class GradingError(LabkitError, RuntimeError):
    """Grading could not proceed (no submissions, wrong lab, ...)."""
