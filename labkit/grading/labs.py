"""The tutorials and exercises shipped with labkit (``labkit labs DIR``).

In a wheel they are package data under ``labkit/_labs/`` (hatchling's
``force-include`` maps the repo-root ``notebooks/`` and ``exercises/``
there); in an editable or source checkout the repo-root folders are used.
Solutions and hidden tests are never shipped.
"""

import os
import shutil

from labkit.errors import LabkitError

__all__ = ["FOLDERS", "labs_root", "copy_labs"]

FOLDERS = ("notebooks", "exercises")


def labs_root():
    """The folder holding ``notebooks/`` and ``exercises/`` (package data first)."""
    pkg = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    shipped = os.path.join(pkg, "_labs")
    if os.path.isdir(shipped):
        return shipped
    repo = os.path.dirname(pkg)
    if os.path.isfile(os.path.join(repo, "pyproject.toml")) and any(
            os.path.isdir(os.path.join(repo, f)) for f in FOLDERS):
        return repo
    raise LabkitError("the labs are not installed with this copy of labkit "
                      f"(looked in {shipped} and {repo}); reinstall labkit-robotics")


def copy_labs(dest, overwrite=False):
    """Copy the tutorials and exercises into ``dest``; existing files are kept unless ``overwrite``.

    What ``labkit labs DIR`` runs: ``dest/notebooks/`` gets the tutorials and
    ``dest/exercises/`` the student lab notebooks with their data files
    (never solutions or hidden tests).

    Parameters
    ----------
    dest : str or path-like
        The folder to copy into; created if needed.
    overwrite : bool, optional
        Replace files that already exist (a student's work in them is lost).
        Default False: they are kept as they are.

    Returns
    -------
    copied : list of str
        Destination paths written.
    kept : list of str
        Destination paths that existed and were left alone.

    Raises
    ------
    LabkitError
        If the labs are not installed with this copy of labkit.

    Examples
    --------
    >>> import os
    >>> from labkit.grading import copy_labs
    >>> copied, kept = copy_labs("course")
    >>> sorted(os.listdir("course"))
    ['exercises', 'notebooks']
    >>> os.path.join("course", "exercises", "lab01_frames_dh.ipynb") in copied, kept
    (True, [])
    >>> again, kept = copy_labs("course")   # a second run keeps the student's work
    >>> again, len(kept) == len(copied)
    ([], True)
    """
    root = labs_root()
    copied, kept = [], []
    for folder in FOLDERS:
        src_root = os.path.join(root, folder)
        if not os.path.isdir(src_root):
            continue
        for base, dirs, files in os.walk(src_root):
            dirs[:] = sorted(d for d in dirs if not d.startswith(".") and d != "__pycache__")
            for name in sorted(files):
                if name.startswith("."):
                    continue
                src = os.path.join(base, name)
                dst = os.path.join(dest, folder, os.path.relpath(src, src_root))
                if os.path.exists(dst) and not overwrite:
                    kept.append(dst)
                    continue
                os.makedirs(os.path.dirname(dst), exist_ok=True)
                shutil.copyfile(src, dst)
                copied.append(dst)
    return copied, kept
