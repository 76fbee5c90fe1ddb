"""Solution notebook -> student notebook (``labkit assign``), as nbgrader does it.

:func:`make_exercise` applies, cell by cell and in the same order, what
nbgrader 0.9's ``generate_assignment`` applies (its ``LockCells``,
``ClearSolutions``, ``ClearOutput``, ``ComputeChecksums``,
``ClearHiddenTests``, ``ClearMarkScheme``, ``ComputeChecksums``
preprocessors), so the output can be read by nbgrader and matches its
release version cell for cell:

- a solution region becomes ``# YOUR CODE HERE`` / ``raise NotImplementedError()``
  at the indentation of its ``BEGIN SOLUTION`` line; an answer cell without
  a region is replaced whole (markdown: ``YOUR ANSWER HERE``);
- hidden test regions and mark-scheme regions are removed;
- test cells are locked (``editable``/``deletable`` false), answer cells are
  made undeletable;
- outputs and execution counts are cleared (and the ``collapsed``/``scrolled``
  metadata that go with them);
- ``metadata.nbgrader`` is kept, plus the ``checksum`` and ``cell_type`` that
  nbgrader's autograder uses to tell an untouched answer from an edited one.

Before all that, as nbgrader's ``InstantiateTests`` does first, a test cell's
``### AUTOTEST`` directives become hashed checks computed by running the
solution (:mod:`labkit.grading.autotest`); no directive ever reaches an
exercise. Format problems stop assign; labkit's own authoring rules, which
nbgrader's format does not have, only warn (:mod:`labkit.grading.rules`).
"""

import ast
import copy
import filecmp
import hashlib
import os
import shutil

from labkit.errors import NotebookError
from labkit.grading import autotest
from labkit.grading import core
from labkit.grading import notebook as nbk
from labkit.grading.core import replace_regions
from labkit.grading.directives import has_directives
from labkit.grading.headings import question_headings, question_label
from labkit.grading.results import atomic_write
from labkit.grading.rules import check_lab
from labkit.grading.scopes import _Binder, _python, cell_names

__all__ = ["CODE_STUB", "TEXT_STUB", "RUN_ALL_TAG", "checksum", "exercise_cell", "exercise_cells", "make_exercise",
           "assign", "planned_files", "check_assign"]

CODE_STUB = "# YOUR CODE HERE\nraise NotImplementedError()"
TEXT_STUB = "YOUR ANSWER HERE"
#: Jupyter's cell tag for "an error here does not stop Run All" (JupyterLab, Notebook, nbclient, nbconvert)
RUN_ALL_TAG = "raises-exception"


def checksum(cell):
    """nbgrader's ``utils.compute_checksum`` of a cell (md5 hex digest)."""
    m = hashlib.md5()
    m.update(cell.source.encode("utf-8"))
    m.update(cell.cell_type.encode("utf-8"))
    m.update(str(core.is_grade(cell)).encode("utf-8"))
    m.update(str(core.is_solution(cell)).encode("utf-8"))
    m.update(str(core.is_locked(cell)).encode("utf-8"))
    m.update(core.grade_id(cell).encode("utf-8"))
    if core.is_grade(cell):
        m.update(str(float(core.nbgrader_meta(cell)["points"])).encode("utf-8"))
    return m.hexdigest()


def _code_stub(question=None):
    """The code that stands for a solution: nbgrader's stub, or one whose error names ``question``.

    ``_code_stub()`` is nbgrader's ``# YOUR CODE HERE`` / ``raise NotImplementedError()``;
    ``_code_stub("Q2 · The geometric IK")`` raises ``NotImplementedError('not answered yet: Q2 ·
    The geometric IK')``, so a cell that calls the unwritten answer says which question it waits for.
    """
    if question is None:
        return CODE_STUB
    return f"# YOUR CODE HERE\nraise NotImplementedError({'not answered yet: ' + question!r})"


def exercise_cell(cell, question=None):
    """The student version of one solution cell (a new cell; ``cell`` is untouched).

    Parameters
    ----------
    cell : nbformat.NotebookNode
        A solution cell.
    question : str, optional
        The question the cell answers, as the student reads it (``"Q2 · The geometric IK"``):
        its code stub then raises ``NotImplementedError('not answered yet: Q2 · ...')``.
        Default: nbgrader's bare stub (:data:`CODE_STUB`).

    Returns
    -------
    cell : nbformat.NotebookNode
        The exercise cell, as nbgrader's ``generate_assignment`` writes it (with ``question``,
        the stub's message aside).

    Raises
    ------
    NotebookError
        If a code cell still holds an ``### AUTOTEST`` directive: :func:`make_exercise`
        (or :func:`labkit.grading.autotest.instantiate`) turns them into checks first.

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell
    >>> from labkit.grading.assign import exercise_cell
    >>> cell = new_code_cell("def double(x):\\n    ### BEGIN SOLUTION\\n    return 2 * x\\n    ### END SOLUTION",
    ...                      metadata={"nbgrader": {"schema_version": 3, "grade_id": "double", "solution": True}})
    >>> print(exercise_cell(cell).source)
    def double(x):
        # YOUR CODE HERE
        raise NotImplementedError()
    >>> print(exercise_cell(cell, "Q1 · Doubling").source)
    def double(x):
        # YOUR CODE HERE
        raise NotImplementedError('not answered yet: Q1 · Doubling')
    """
    if cell.get("cell_type") == "code" and has_directives(cell.get("source", "")):
        raise NotebookError(f"cell {core.grade_id(cell) or cell.get('id')!r} still holds ### AUTOTEST directives; "
                            "labkit.grading.autotest.instantiate (which make_exercise runs) turns them into checks")
    cell = copy.deepcopy(cell)
    meta = cell.setdefault("metadata", {})
    sol, grd = core.is_solution(cell), core.is_grade(cell)
    # LockCells (defaults: lock solution, grade and read-only cells)
    if sol:
        meta["deletable"] = False
    elif grd or core.is_locked(cell):
        meta["deletable"] = False
        meta["editable"] = False
    # ClearSolutions
    stub = _code_stub(question) if cell.cell_type == "code" else TEXT_STUB
    cell.source, replaced = replace_regions(cell.source, core.BEGIN_SOLUTION, core.END_SOLUTION, stub.split("\n"))
    if sol and not replaced:
        cell.source = stub
    # ClearOutput
    if cell.cell_type == "code":
        cell.outputs = []
        cell.execution_count = None
        meta.pop("collapsed", None)
        meta.pop("scrolled", None)
    # ClearHiddenTests, ClearMarkScheme
    cell.source, _ = replace_regions(cell.source, core.BEGIN_HIDDEN, core.END_HIDDEN)
    cell.source, _ = replace_regions(cell.source, core.BEGIN_MARK_SCHEME, core.END_MARK_SCHEME)
    # ComputeChecksums
    if grd or sol or core.is_locked(cell):
        meta["nbgrader"]["checksum"] = checksum(cell)
        meta["nbgrader"]["cell_type"] = cell.cell_type
    return cell


def _may_raise(cells):
    """Which code cells can stop Run All in an exercise: answers, tests, and the cells that use them.

    An answer cell and a test cell may always raise (a stub, a failed check). A lab cell may when it
    reads a name such a cell binds (the solution's bindings: an unwritten answer binds nothing, or a
    stub that raises) before binding it itself, and its own names are then in doubt too; a lab cell
    that binds a name anew clears it.
    """
    doubtful, out = set(), []
    for cell in cells:
        if cell.cell_type != "code":
            out.append(False)
            continue
        binds = cell_names(cell.source)[0]
        raises = core.is_solution(cell) or core.is_test(cell) or _reads_first(cell.source, doubtful)
        if raises:
            doubtful |= binds
        else:
            doubtful -= binds
        out.append(raises)
    return out


def _reads_first(source, names):
    """Whether a cell reads one of ``names`` before its own top level binds it anew, statement by statement."""
    try:
        tree = ast.parse(_python(source))
    except (SyntaxError, ValueError):
        return False
    names = set(names)
    for stmt in tree.body:
        if any(isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load) and n.id in names for n in ast.walk(stmt)):
            return True
        binder = _Binder()
        binder.visit(stmt)
        names -= binder.bound
    return False


def exercise_cells(nb, run_all=True):
    """The student version of each cell of solution ``nb`` (whose AUTOTEST directives are instantiated).

    With ``run_all`` (labkit's default) two things are added to nbgrader's release so that Run All
    reaches the end of a fresh exercise: each code stub raises ``NotImplementedError('not answered
    yet: Q2 · The geometric IK')``, naming the question above it as the student reads it
    (:func:`labkit.grading.headings.question_label`), and each code cell that may raise before the
    student has answered (answers, tests and the lab cells that use their names) carries Jupyter's
    ``raises-exception`` tag (:data:`RUN_ALL_TAG`), so that Run All in JupyterLab, the classic
    Notebook and nbclient goes on past its error. Neither changes what is graded: an unanswered
    question still scores 0.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The solution notebook, with no ``### AUTOTEST`` directive left.
    run_all : bool, optional
        False: each cell exactly as nbgrader's ``generate_assignment`` writes it.

    Returns
    -------
    cells : list of nbformat.NotebookNode
        New cells, one per cell of ``nb``; ``nb`` is not changed.

    Raises
    ------
    NotebookError
        As :func:`exercise_cell` does.

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook
    >>> from labkit.grading.assign import exercise_cells
    >>> ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}
    >>> nb = new_notebook(cells=[
    ...     new_markdown_cell("## 1. Doubling (1 point)", metadata=ng("q1", locked=True)),
    ...     new_code_cell("def double(x):\\n    ### BEGIN SOLUTION\\n    return 2 * x\\n    ### END SOLUTION",
    ...                   metadata=ng("double", solution=True)),
    ...     new_code_cell("assert double(3) == 6", metadata=ng("double-test", grade=True, points=1)),
    ...     new_code_cell("print(double(21))", metadata=ng("demo", locked=True)),
    ...     new_code_cell("print('independent of the answers')", metadata=ng("other", locked=True))])
    >>> cells = exercise_cells(nb)
    >>> print(cells[1].source.split("\\n")[-1])
        raise NotImplementedError('not answered yet: Q1 · Doubling')
    >>> [c.metadata.get("tags", []) for c in cells[1:]]
    [['raises-exception'], ['raises-exception'], ['raises-exception'], []]
    >>> print(exercise_cells(nb, run_all=False)[1].source.split("\\n")[-1])
        raise NotImplementedError()
    """
    if not run_all:
        return [exercise_cell(c) for c in nb.cells]
    headings = question_headings(nb.cells)
    out = []
    for cell, heading, raises in zip(nb.cells, headings, _may_raise(nb.cells)):
        question = question_label(heading) if heading else core.grade_id(cell) or f"cell {len(out)}"
        ex = exercise_cell(cell, question)
        if raises:
            tags = ex.metadata.setdefault("tags", [])
            if RUN_ALL_TAG not in tags:
                tags.append(RUN_ALL_TAG)
        out.append(ex)
    return out


def make_exercise(nb, path="notebook", run_all=True):
    """The student notebook for solution notebook ``nb`` (a new notebook; ``nb`` is not changed).

    Each cell becomes :func:`exercise_cell` of it, as the module docstring lists, after the
    solution ran in a kernel for the ``### AUTOTEST`` checks
    (:func:`labkit.grading.autotest.instantiate`).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The solution notebook.
    path : str, optional
        How the error message names the notebook (default ``"notebook"``); for a lab with
        AUTOTEST directives, its file (the solution runs beside its data files, and
        ``autotests.yml`` is looked for from there).
    run_all : bool, optional
        True (default): stubs that name their question and ``raises-exception`` tags, so that Run
        All reaches the end of the fresh exercise (see :func:`exercise_cells`). False: byte for
        byte what nbgrader's ``generate_assignment`` releases.

    Returns
    -------
    exercise : nbformat.NotebookNode
        Cell for cell what nbgrader's ``generate_assignment`` writes (with ``run_all``, the two
        additions aside).

    Raises
    ------
    NotebookError
        If ``nb`` has a format problem (see :func:`labkit.grading.rules.check_lab`; the
        message lists every one), or the solution fails where an AUTOTEST value is computed.

    Warns
    -----
    AuthoringWarning
        Once for each of labkit's own authoring rules ``nb`` breaks (nbgrader's format allows them).

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> from labkit.grading import make_exercise
    >>> ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}
    >>> nb = new_notebook(metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
    >>> nb.cells = [
    ...     new_code_cell("def double(x):\\n    ### BEGIN SOLUTION\\n    return 2 * x\\n    ### END SOLUTION",
    ...                   metadata=ng("double", solution=True)),
    ...     new_code_cell("assert double(3) == 6\\n### BEGIN HIDDEN TESTS\\nassert double(-1) == -2\\n"
    ...                   "### END HIDDEN TESTS", metadata=ng("double-test", grade=True, points=1))]
    >>> ex = make_exercise(nb, "lab01.ipynb")
    >>> print(ex.cells[0].source)
    def double(x):
        # YOUR CODE HERE
        raise NotImplementedError('not answered yet: double')
    >>> print(ex.cells[1].source)
    assert double(3) == 6
    >>> ex.cells[1].metadata.editable, "BEGIN SOLUTION" in nb.cells[0].source
    (False, True)
    """
    check_lab(nb, path, "assign")  # format problems stop here; authoring rules only warn
    nb = autotest.instantiate(nb, path)  # a copy when it has directives
    out = copy.deepcopy(nb)
    out.cells = exercise_cells(nb, run_all)
    out.metadata.pop("celltoolbar", None)
    return out


def _skip(name):
    return name.startswith(".") or name in ("__pycache__",)


def planned_files(solutions_dir, run_all=True):
    """``{relative path: bytes}`` that ``labkit assign`` writes for ``solutions_dir``.

    Notebooks become exercises; every other file (data) is copied as is;
    hidden files and folders (``.gitkeep``, ``.ipynb_checkpoints``) are skipped.

    Parameters
    ----------
    solutions_dir : str or path-like
        The folder of solution notebooks and their data files.
    run_all : bool, optional
        As :func:`make_exercise` takes it (default True; False: nbgrader's release byte for byte).

    Returns
    -------
    plan : dict
        ``{relative path: content}`` in path order, with ``/`` as separator:
        for a notebook, the exercise's bytes; for any other file, the path of
        the source file to copy.

    Raises
    ------
    NotebookError
        If ``solutions_dir`` is not a folder, or a notebook in it is unreadable
        or breaks the lab format.

    Examples
    --------
    >>> import os
    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> from labkit.grading import planned_files, write_notebook
    >>> ng = {"nbgrader": {"schema_version": 3, "grade_id": "sum-test", "grade": True, "points": 1}}
    >>> nb = new_notebook(cells=[new_code_cell("assert 1 + 1 == 2", metadata=ng)],
    ...                   metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
    >>> write_notebook(nb, "solutions/lab01.ipynb")
    >>> with open("solutions/points.csv", "w") as f:
    ...     _ = f.write("x,y\\n1,2\\n")
    >>> plan = planned_files("solutions")
    >>> sorted(plan)
    ['lab01.ipynb', 'points.csv']
    >>> type(plan["lab01.ipynb"]).__name__, plan["points.csv"] == os.path.join("solutions", "points.csv")
    ('bytes', True)
    """
    if not os.path.isdir(solutions_dir):
        raise NotebookError(f"{solutions_dir}: not a folder (labkit assign SOLUTIONS_DIR EXERCISES_DIR)")
    plan = {}
    for root, dirs, files in os.walk(solutions_dir):
        dirs[:] = sorted(d for d in dirs if not _skip(d))
        for name in sorted(files):
            if _skip(name):
                continue
            src = os.path.join(root, name)
            rel = os.path.relpath(src, solutions_dir).replace(os.sep, "/")
            if name.endswith(".ipynb"):
                plan[rel] = nbk.notebook_bytes(make_exercise(nbk.read_notebook(src), src, run_all))
            else:
                plan[rel] = src  # copied, compared by content
    return plan


def _existing(exercises_dir):
    found = set()
    for root, dirs, files in os.walk(exercises_dir):
        dirs[:] = [d for d in dirs if not _skip(d)]
        found |= {os.path.relpath(os.path.join(root, f), exercises_dir).replace(os.sep, "/")
                  for f in files if not _skip(f)}
    return found


def check_assign(solutions_dir, exercises_dir, run_all=True):
    """Differences between ``exercises_dir`` and what assign would write.

    What ``labkit assign --check`` (and CI) runs to catch exercises that drifted
    from their solutions.

    Parameters
    ----------
    solutions_dir : str or path-like
        The folder of solution notebooks (see :func:`planned_files`).
    exercises_dir : str or path-like
        The folder of student notebooks to compare; it need not exist.
    run_all : bool, optional
        As :func:`make_exercise` takes it (default True).

    Returns
    -------
    drift : list of str
        One line per file: ``missing``, ``differs`` or ``stale`` (in
        ``exercises_dir`` with no source in ``solutions_dir``). Empty if in sync.

    Raises
    ------
    NotebookError
        As :func:`planned_files` does.

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> from labkit.grading import check_assign, write_notebook
    >>> from labkit.grading.assign import assign
    >>> ng = {"nbgrader": {"schema_version": 3, "grade_id": "sum-test", "grade": True, "points": 1}}
    >>> nb = new_notebook(cells=[new_code_cell("assert 1 + 1 == 2", metadata=ng)],
    ...                   metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
    >>> write_notebook(nb, "solutions/lab01.ipynb")
    >>> check_assign("solutions", "exercises")
    ['missing: exercises/lab01.ipynb']
    >>> assign("solutions", "exercises")
    ['exercises/lab01.ipynb']
    >>> check_assign("solutions", "exercises")
    []
    """
    plan = planned_files(solutions_dir, run_all)
    drift = []
    for rel, content in plan.items():
        dst = os.path.join(exercises_dir, rel)
        if not os.path.isfile(dst):
            drift.append(f"missing: {dst}")
        elif isinstance(content, bytes):
            with open(dst, "rb") as f:
                if f.read() != content:
                    drift.append(f"differs: {dst}")
        elif not filecmp.cmp(content, dst, shallow=False):
            drift.append(f"differs: {dst}")
    if os.path.isdir(exercises_dir):
        for rel in sorted(_existing(exercises_dir) - set(plan)):
            drift.append(f"stale: {os.path.join(exercises_dir, rel)} (no source in {solutions_dir})")
    return drift


def assign(solutions_dir, exercises_dir, prune=False, run_all=True):
    """Write the student version of every lab in ``solutions_dir`` into ``exercises_dir``.

    Unchanged files are not rewritten. With ``prune=True`` files in
    ``exercises_dir`` that have no source are deleted (hidden files are kept).
    ``run_all=False`` writes nbgrader's release byte for byte (see :func:`make_exercise`).

    Returns
    -------
    written : list of str
        The files written (or deleted, with ``prune``).
    """
    plan = planned_files(solutions_dir, run_all)
    written = []
    for rel, content in plan.items():
        dst = os.path.join(exercises_dir, rel)
        os.makedirs(os.path.dirname(dst) or ".", exist_ok=True)
        if isinstance(content, bytes):
            if os.path.isfile(dst):
                with open(dst, "rb") as f:
                    if f.read() == content:
                        continue
            atomic_write(dst, content)
        else:
            if os.path.isfile(dst) and filecmp.cmp(content, dst, shallow=False):
                continue
            shutil.copyfile(content, dst)
        written.append(dst)
    if prune and os.path.isdir(exercises_dir):
        for rel in sorted(_existing(exercises_dir) - set(plan)):
            os.remove(os.path.join(exercises_dir, rel))
            written.append(os.path.join(exercises_dir, rel) + " (deleted)")
    return written
