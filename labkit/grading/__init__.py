"""Lab notebooks: validation, student versions, autograding, feedback.

The public names are loaded on first use, so ``import labkit.grading`` (and
``labkit --help``) does not import nbformat or nbclient. The functions
``assign.assign`` and ``grade.grade`` share their module's name, so they are
not re-exported here: ``from labkit.grading.grade import grade``.
"""

import importlib

_NAMES = {
    "validate_notebook": "notebook", "validate_paths": "notebook", "read_notebook": "notebook",
    "write_notebook": "notebook", "Problem": "notebook",
    "make_exercise": "assign", "check_assign": "assign", "planned_files": "assign",
    "Limits": "execute", "KernelPool": "execute", "run_cells": "execute",
    "load_lab": "grade", "build_graded": "grade", "score_notebook": "grade",
    "merge_tables": "results", "atomic_write": "results",
    "write_feedback": "feedback", "check_notebook": "check", "copy_labs": "labs",
    "find_sandbox": "sandbox", "Sandbox": "sandbox", "SandboxUnavailable": "sandbox",
    "collect": "submissions", "parse_submission": "submissions", "Submission": "submissions",
    "run_graded": "runner", "Guard": "integrity", "expect_raises": "testing",
}

__all__ = sorted(_NAMES)


def __getattr__(name):
    if name in _NAMES:
        value = getattr(importlib.import_module(f"labkit.grading.{_NAMES[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'labkit.grading' has no attribute {name!r}")


def __dir__():
    return __all__
