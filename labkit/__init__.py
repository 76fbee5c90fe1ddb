"""labkit: Jupyter-first robotics courseware.

``import labkit`` is light on purpose (numpy and the standard library; scipy
is imported where it is used): the robot runtime must fit a Raspberry Pi Zero
2W. Subpackages load what they need when they are imported.

The floors, bottom up (:data:`IMPORT_RULES` is the rule, ``tests/test_architecture.py``
holds every module to it and finds no import circle):

==========  ==========================================================================
floor       packages (each may import the floors below it, and only those named)
==========  ==========================================================================
base        ``errors``, ``_checks`` (one validation module), ``_estimator`` (the learners' base),
            ``_lazy``, ``bibliography``, ``action_xml`` (the robots' XML action-file format: the
            runtime runs it, the skill library writes it),
            ``printing`` (:func:`rounded`: numbers as examples print them, the same on every CPU)
model       ``kinematics``; ``robots`` (the three robots, one interface)
domain      ``motion``, ``vision``, ``learn`` (uses ``vision``'s renderer), ``skills``
runtime     ``hardware`` (drives a ``robots`` model on pins)
maker       ``maker``: printable parts (they read the camera model), wiring drawings, ``labkit doctor``
view        ``viz`` (draws ``robots`` as their registry entry names, ``robots.MODELS``)
scenarios   ``cells``: the sorting cell, pick-and-place, visual servoing, teaching, the teach pendant
apps        ``demo``, ``cli``; ``grading`` stands apart (it imports ``errors`` and ``_lazy`` only)
==========  ==========================================================================
"""

from labkit import errors, kinematics, robots
from labkit.printing import rounded

__version__ = "0.1.0"

__all__ = ["errors", "kinematics", "robots", "rounded", "__version__", "IMPORT_RULES"]

_BASE = {"errors", "_checks", "_estimator", "_lazy", "bibliography", "action_xml", "printing"}
_MODEL = _BASE | {"kinematics", "robots"}
#: which of labkit's packages (and top-level modules) each one may import; ``labkit`` itself
#: (its ``__version__``) anyone may
IMPORT_RULES = {
    "errors": set(),
    "_checks": {"errors"},
    "_estimator": {"errors"},
    "_lazy": set(),
    "bibliography": {"errors"},
    "action_xml": {"errors"},
    "printing": {"errors"},
    "kinematics": _BASE,
    "robots": _BASE | {"kinematics"},
    "motion": _MODEL,
    "vision": _MODEL,
    "learn": _MODEL | {"vision"},
    "skills": _MODEL,
    "hardware": _MODEL,
    "maker": _MODEL | {"vision", "hardware"},
    "viz": _MODEL,
    "cells": _MODEL | {"motion", "vision", "learn", "skills", "hardware", "viz"},
    "grading": {"errors", "_lazy"},
    "demo": _MODEL | {"motion", "vision", "learn", "skills", "hardware", "viz", "cells"},
    "cli": _MODEL | {"motion", "vision", "learn", "skills", "hardware", "maker", "viz", "cells", "grading", "demo"},
    "__main__": {"cli"},
}
