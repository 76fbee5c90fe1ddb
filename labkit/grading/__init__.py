"""Lab notebooks: validation, student versions, autograding, feedback.

The public names are loaded on first use, so ``import labkit.grading`` (and
``labkit --help``) does not import nbformat or nbclient. The functions
``assign.assign`` and ``grade.grade`` share their module's name, so they are
not re-exported here: ``from labkit.grading.grade import grade``.
"""

from labkit._lazy import lazy_exports

_WHERE = {
    "labkit.grading.notebook": ["validate_notebook", "validate_paths", "read_notebook", "write_notebook", "Problem"],
    "labkit.grading.assign": ["make_exercise", "check_assign", "planned_files"],
    "labkit.grading.execute": ["Limits", "KernelPool", "run_cells"],
    "labkit.grading.lab": ["Lab", "build_graded", "score_notebook"],
    "labkit.grading.results": ["merge_tables", "atomic_write"],
    "labkit.grading.feedback": ["write_feedback"],
    "labkit.grading.check": ["check_notebook"],
    "labkit.grading.labs": ["copy_labs"],
    "labkit.grading.sandbox": ["find_sandbox", "Sandbox", "SandboxUnavailable"],
    "labkit.grading.submissions": ["collect", "parse_submission", "Submission"],
    "labkit.grading.runner": ["run_graded"],
    "labkit.grading.integrity": ["Guard"],
    "labkit.grading.testing": ["expect_raises"],
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _WHERE)
