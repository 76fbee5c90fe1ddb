"""The lab notebook format: nbgrader v3 cell metadata, markers, validation.

A lab is ``solutions/labNN_topic.ipynb``. Its graded cells carry nbgrader's
schema-3 metadata (``metadata.nbgrader``)::

    {"schema_version": 3, "grade": bool, "solution": bool, "locked": bool,
     "task": false, "grade_id": "q1-tests", "points": 2}

- *answer cells* (``solution=True``) hold ``### BEGIN SOLUTION`` /
  ``### END SOLUTION`` regions (or are replaced whole);
- *test cells* (``grade=True, solution=False``) hold asserts, optionally with
  ``### BEGIN HIDDEN TESTS`` / ``### END HIDDEN TESTS`` regions;
- *manually graded answers* have ``grade=True, solution=True``.

The delimiters, the cell predicates and the one region scanner (which finds
markers as nbgrader does) are :mod:`labkit.grading.core`'s, which needs no nbformat.
"""

import ast
import json
import os
import re
import warnings

import nbformat
from nbformat.warnings import DuplicateCellId

from labkit.errors import NotebookError
from labkit.grading.core import (BEGIN_HIDDEN, cell_number, BEGIN_MARK_SCHEME, BEGIN_SOLUTION, END_HIDDEN, END_MARK_SCHEME,
                                 END_SOLUTION, grade_id, has_marker, is_grade, is_manual, is_solution,
                                 is_task, is_test, marker_problems, nbgrader_meta, replace_regions)
from labkit.grading.directives import directive_problems, has_directives
from labkit.grading.results import atomic_write
from labkit.grading.scopes import stranded

# the delimiters and cell predicates are labkit.grading.core's (imported above for this module's use)
__all__ = [
    "Problem", "read_notebook", "write_notebook", "notebook_bytes", "find_notebooks", "validate_notebook", "validate_paths", "notebook_warnings",
]

_CELL_ID = re.compile(r"^[a-zA-Z0-9-_]{1,64}$")


class Problem:
    """One thing wrong with a notebook: where (path, cell index, grade_id) and what.

    :func:`validate_notebook` and :func:`validate_paths` return lists of them;
    ``str()`` (and ``repr()``) gives the one-line form ``labkit validate`` prints,
    which numbers cells from 1, as a person counts them down the notebook in
    JupyterLab (the first cell is ``cell 1``; :func:`cell_number`), while
    ``cell`` stays the 0-based index.

    Parameters
    ----------
    path : str or path-like
        The notebook file (kept as ``str``).
    cell : int or None
        Index of the cell in the notebook (0-based), or None for the notebook as a whole.
    grade_id : str or None
        The cell's nbgrader ``grade_id``, if it has one.
    message : str
        What is wrong, and what is allowed instead.
    rule : str or None, optional
        The name of the labkit authoring rule it breaks (a key of
        :data:`labkit.grading.rules.AUTHORING_RULES`): nbgrader's format allows it,
        ``labkit validate`` does not, ``labkit assign`` and ``labkit grade`` warn and
        go on. None (the default): a format problem that stops them.

    Examples
    --------
    >>> from labkit.grading import Problem
    >>> p = Problem("lab01_frames_dh.ipynb", 4, "fk-tests", "graded cell without 'points'")
    >>> print(p)                                   # index 4 is the notebook's fifth cell
    lab01_frames_dh.ipynb: cell 5 (fk-tests): graded cell without 'points'
    >>> print(Problem("lab01_frames_dh.ipynb", None, None, "no graded cells", rule="graded-cells"))
    lab01_frames_dh.ipynb: no graded cells
    """

    def __init__(self, path, cell, grade_id, message, rule=None):
        self.path, self.cell, self.grade_id, self.message = str(path), cell, grade_id, message
        self.rule = rule

    def __str__(self):
        where = self.path
        if self.cell is not None:
            where += f": cell {cell_number(self.cell)}"
        if self.grade_id:
            where += f" ({self.grade_id})"
        return f"{where}: {self.message}"

    __repr__ = __str__


# --------------------------------------------------------------------------- I/O

def read_notebook(path):
    """Read an ``.ipynb`` file as an nbformat-4 notebook.

    Parameters
    ----------
    path : str or path-like
        The notebook file.

    Returns
    -------
    nb : nbformat.NotebookNode
        The notebook (nbformat 4), every cell with an id.

    Raises
    ------
    NotebookError
        If the file is missing, is not JSON, or is not a Jupyter notebook
        (the message says which, and where the JSON broke).

    Notes
    -----
    Notebooks older than nbformat 4.5 have no cell ids; nbformat would invent
    random ones, so here they get stable ids (``cell-0``, ``cell-1`` ...)
    instead, which keeps ``labkit assign`` byte-for-byte reproducible. A
    notebook that has ids keeps the file's own, duplicates included (nbformat
    would silently rename a duplicate at random; :func:`validate_notebook`
    reports it instead).

    Examples
    --------
    >>> import json
    >>> from labkit.grading import read_notebook
    >>> old = {"nbformat": 4, "nbformat_minor": 2, "metadata": {},
    ...        "cells": [{"cell_type": "code", "source": "x = 1", "metadata": {},
    ...                   "outputs": [], "execution_count": None}]}
    >>> with open("old.ipynb", "w") as f:
    ...     json.dump(old, f)
    >>> nb = read_notebook("old.ipynb")
    >>> nb.cells[0].source, nb.cells[0].id
    ('x = 1', 'cell-0')
    >>> with open("broken.ipynb", "w") as f:
    ...     _ = f.write('{"cells": [')
    >>> read_notebook("broken.ipynb")
    Traceback (most recent call last):
    ...
    labkit.errors.NotebookError: broken.ipynb: malformed JSON (line 1, column 12: Expecting value)
    """
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as exc:
        raise NotebookError(f"{path}: cannot read: {exc.strerror}") from None
    try:
        data = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise NotebookError(f"{path}: not a notebook (not UTF-8 text)") from None
    except json.JSONDecodeError as exc:
        raise NotebookError(f"{path}: malformed JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})") from None
    if not isinstance(data, dict) or "cells" not in data or "nbformat" not in data:
        raise NotebookError(f"{path}: not a Jupyter notebook (a JSON object with 'cells' and 'nbformat' is needed)")
    if data.get("nbformat") != 4:
        raise NotebookError(f"{path}: nbformat {data.get('nbformat')} notebooks are not supported (4 is needed)")
    had_ids = data.get("nbformat_minor", 0) >= 5
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DuplicateCellId)  # kept, and reported by validate_notebook
            nb = nbformat.reads(raw.decode("utf-8"), as_version=4)
    except Exception as exc:
        raise NotebookError(f"{path}: not a valid notebook: {exc}") from None
    if not had_ids:
        for i, cell in enumerate(nb.cells):
            cell["id"] = f"cell-{i}"
    elif isinstance(data["cells"], list) and len(data["cells"]) == len(nb.cells):
        for cell, own in zip(nb.cells, data["cells"]):
            if isinstance(own, dict) and isinstance(own.get("id"), str):
                cell["id"] = own["id"]
    for i, cell in enumerate(nb.cells):
        if "source" not in cell or "cell_type" not in cell:
            raise NotebookError(f"{path}: cell {cell_number(i)} has no source or cell_type")
    return nb


def notebook_bytes(nb):
    """The file content nbformat writes for ``nb`` (sorted keys, indent 1, final newline)."""
    text = nbformat.writes(nb)
    if not text.endswith("\n"):
        text += "\n"
    return text.encode("utf-8")


def write_notebook(nb, path):
    """Write ``nb`` to ``path`` (atomically, byte-for-byte reproducible).

    The bytes are :func:`notebook_bytes` (what nbformat writes, with a final
    newline), so writing the same notebook twice gives the same file.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook (nbformat 4).
    path : str or path-like
        Where to write it; its folder is created if needed.

    Examples
    --------
    >>> from pathlib import Path
    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> from labkit.grading import read_notebook, write_notebook
    >>> nb = new_notebook(cells=[new_code_cell("import numpy as np", id="setup")])
    >>> write_notebook(nb, "labs/lab00.ipynb")
    >>> read_notebook("labs/lab00.ipynb").cells[0].id
    'setup'
    >>> first = Path("labs/lab00.ipynb").read_bytes()
    >>> write_notebook(read_notebook("labs/lab00.ipynb"), "labs/lab00.ipynb")
    >>> Path("labs/lab00.ipynb").read_bytes() == first
    True
    """
    atomic_write(path, notebook_bytes(nb))


def find_notebooks(paths, what="notebook"):
    """Expand files and folders into a sorted list of ``.ipynb`` paths.

    Folders are searched recursively; ``.ipynb_checkpoints`` is skipped.

    Raises
    ------
    NotebookError
        If a path does not exist, or a folder holds no notebook.
    """
    found = []
    for p in paths:
        p = os.fspath(p)
        if os.path.isdir(p):
            inside = []
            for root, dirs, files in os.walk(p):
                dirs[:] = sorted(d for d in dirs if d not in (".ipynb_checkpoints", "__pycache__")
                                 and not d.startswith("."))
                inside += [os.path.join(root, f) for f in files if f.endswith(".ipynb")]
            if not inside:
                raise NotebookError(f"{p}: no .ipynb files in this folder (a {what} or a folder of them is needed)")
            found += inside
        elif os.path.isfile(p):
            found.append(p)
        else:
            raise NotebookError(f"{p}: no such file or folder")
    return sorted(dict.fromkeys(found))


_HEADING = re.compile(r"^ {0,3}#{1,6}(\s|$)")


def text_outside_solution(source):
    """The lines of a markdown answer outside its solution regions, less blank lines and headings.

    Empty when the cell has no solution region (assign then replaces it whole).
    """
    if not has_marker(source, BEGIN_SOLUTION) or marker_problems(source, BEGIN_SOLUTION, END_SOLUTION):
        return []  # no region (replaced whole), or unbalanced markers (reported on their own)
    outside, _ = replace_regions(source, BEGIN_SOLUTION, END_SOLUTION)
    return [line.strip() for line in outside.split("\n") if line.strip() and not _HEADING.match(line)]


def _prompt_problem(nb, i, cell, exercise):
    """Why manually graded answer ``nb.cells[i]`` does not show its question, or None.

    The cell before it must be a markdown cell the student sees as it is: plain, or nbgrader
    read-only, not an answer or a test, not empty, not only a heading. A markdown answer with a solution region
    must hold nothing else but headings (skipped in an exercise, which has no regions).
    """
    prev = nb.cells[i - 1] if i else None
    if prev is None:
        why = "it is the first cell"
    elif prev.get("cell_type") != "markdown":
        why = f"cell {cell_number(i - 1)} before it is a {prev.get('cell_type')} cell, not markdown"
    elif is_solution(prev) or is_grade(prev):
        why = f"cell {cell_number(i - 1)} before it is an answer or test cell ({grade_id(prev)}), not read-only"
    elif not prev.get("source", "").strip():
        why = f"cell {cell_number(i - 1)} before it is empty"
    elif all(_HEADING.match(line) for line in prev.get("source", "").split("\n") if line.strip()):
        heading = prev.get("source", "").strip().split("\n")[0].strip()
        heading = heading if len(heading) <= 60 else heading[:57] + "..."
        why = f"cell {cell_number(i - 1)} before it holds only a heading ({heading!r}), not the question"
    else:
        why = None
    outside = [] if exercise or cell.get("cell_type") != "markdown" else text_outside_solution(cell.get("source", ""))
    if outside:
        line = outside[0] if len(outside[0]) <= 60 else outside[0][:57] + "..."
        why = (why + "; " if why else "") + f"the answer cell holds text outside its solution region ({line!r})"
    if why is None:
        return None
    name = grade_id(cell) or f"in cell {cell_number(i)}"
    return (f"the prompt of manually graded answer {name} must be in a read-only cell before it "
            f"(assign blanks the answer cell): {why}")


# --------------------------------------------------------------------- validation

def validate_notebook(nb, path="notebook", exercise=False, outputs=True):
    """Check a lab notebook against the format; returns a list of :class:`Problem`.

    Checks: a ``kernelspec``; cell ids valid (1-64 letters, digits, ``-``,
    ``_``) and unique; nbgrader metadata of schema 3 with a ``grade_id`` (a
    valid cell id, unique in the notebook) on every nbgrader cell;
    ``points`` (a number >= 0) on every graded cell and on no other cell;
    balanced, non-nested markers, each in the right kind of cell (solution
    regions in answer cells, hidden tests in test cells, as nbgrader's
    ``enforce_metadata`` demands); ``### AUTOTEST`` directives only in test
    cells, each listing Python expressions; no committed outputs or
    execution counts.

    A manually graded answer (``grade`` and ``solution``) is blanked by
    assign, so its question must be in the cell right before it: a markdown
    cell the student sees as it is (plain or read-only, not an answer or a
    test), holding more than a heading (a cell of ``# ...`` lines only
    titles the question without asking it). In a markdown answer with a solution region, anything outside the
    region but headings and blank lines is the question in the wrong place
    (the student types over it).

    With ``exercise=True`` (a generated student notebook) solution and hidden
    test markers are problems wherever they are. With ``outputs=False``
    outputs are tolerated (assign and grade clear them anyway).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook (as :func:`read_notebook` returns it).
    path : str, optional
        How the problems name the notebook (default ``"notebook"``).
    exercise : bool, optional
        Check it as a student notebook (no solution or hidden-test markers
        anywhere, no graded cell needed).
    outputs : bool, optional
        Report committed outputs and execution counts (default True).

    Returns
    -------
    problems : list of Problem
        Empty if the notebook follows the format.

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> from labkit.grading import validate_notebook
    >>> ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}
    >>> nb = new_notebook(metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
    >>> nb.cells = [
    ...     new_code_cell("def double(x):\\n    ### BEGIN SOLUTION\\n    return 2 * x\\n    ### END SOLUTION",
    ...                   metadata=ng("double", solution=True)),
    ...     new_code_cell("assert double(3) == 6", metadata=ng("double-test", grade=True, points=1))]
    >>> validate_notebook(nb, "lab01.ipynb")
    []
    >>> del nb.cells[1].metadata.nbgrader["points"]
    >>> nb.cells[0].source = nb.cells[0].source.replace("### END SOLUTION", "")
    >>> for p in validate_notebook(nb, "lab01.ipynb"):
    ...     print(p)
    lab01.ipynb: cell 1 (double): 'BEGIN SOLUTION' on line 2 is never closed by 'END SOLUTION'
    lab01.ipynb: cell 2 (double-test): graded cell without 'points'
    """
    problems = []

    def add(i, gid, msg, rule=None):
        problems.append(Problem(path, i, gid, msg, rule))

    if not nb.get("metadata", {}).get("kernelspec", {}).get("name"):
        add(None, None, "no kernelspec in the notebook metadata (open it in Jupyter and pick a kernel, "
                        "or add {\"kernelspec\": {\"name\": \"python3\", \"display_name\": \"Python 3\", "
                        "\"language\": \"python\"}})", rule="kernelspec")
    seen, seen_ids = {}, {}
    n_graded = 0
    for i, cell in enumerate(nb.cells):
        raw = cell.get("metadata", {}).get("nbgrader")
        meta = nbgrader_meta(cell)
        gid = meta.get("grade_id")
        src = cell.get("source", "")
        if raw is not None and not isinstance(raw, dict):
            add(i, None, "metadata.nbgrader is not an object")
        cid = cell.get("id")
        if cid is not None:
            if not isinstance(cid, str) or not _CELL_ID.match(cid):
                add(i, gid, f"cell id {cid!r} must be 1-64 letters, digits, '-' or '_'")
            elif cid in seen_ids:
                add(i, gid, f"duplicate cell id {cid!r} (also cell {cell_number(seen_ids[cid])})")
            else:
                seen_ids[cid] = i
        if outputs and cell.get("outputs"):
            add(i, gid, "has committed outputs (clear them: Kernel > Restart & Clear Output)")
        if outputs and cell.get("execution_count") is not None:
            add(i, gid, "has an execution count (clear outputs before committing)")
        if meta:
            if meta.get("schema_version") != 3:
                add(i, gid, f"nbgrader schema_version is {meta.get('schema_version')!r}; 3 is needed")
            if not gid:
                # nbgrader needs one only where grade, solution, locked or task is set
                needed = any(meta.get(k) for k in ("grade", "solution", "locked", "task"))
                add(i, None, "nbgrader cell without a grade_id", rule=None if needed else "grade-id-everywhere")
            elif not isinstance(gid, str) or not _CELL_ID.match(gid):
                add(i, gid, "grade_id must be 1-64 letters, digits, '-' or '_'")
            elif gid in seen:
                add(i, gid, f"duplicate grade_id (also cell {cell_number(seen[gid])})")
            else:
                seen[gid] = i
            for key in ("grade", "solution", "locked"):
                if key in meta and not isinstance(meta[key], bool):
                    add(i, gid, f"nbgrader '{key}' must be true or false, not {meta[key]!r}")
            if is_grade(cell) or is_task(cell):
                n_graded += 1
                pts = meta.get("points")
                if pts is None:
                    add(i, gid, "graded cell without 'points'")
                elif isinstance(pts, bool) or not isinstance(pts, (int, float)) or pts < 0:
                    add(i, gid, f"'points' must be a number >= 0, not {pts!r}")
            elif "points" in meta:
                add(i, gid, "'points' on a cell that is not graded (nbgrader 'grade' is false): "
                            "remove 'points', or make it a graded cell", rule="points-only-on-graded-cells")
            if is_test(cell) and cell.cell_type != "code" and not is_task(cell):
                add(i, gid, "a test cell (grade, not solution) must be a code cell")
            if is_manual(cell) and not is_task(cell):
                msg = _prompt_problem(nb, i, cell, exercise)
                if msg:
                    add(i, gid, msg, rule="prompt-before-answer")
        for begin, end in ((BEGIN_SOLUTION, END_SOLUTION), (BEGIN_HIDDEN, END_HIDDEN),
                           (BEGIN_MARK_SCHEME, END_MARK_SCHEME)):
            for msg in marker_problems(src, begin, end):
                add(i, gid, msg)
        if has_marker(src, BEGIN_SOLUTION):
            if exercise:
                add(i, gid, "solution region in a student notebook (run labkit assign)")
            elif not is_solution(cell):
                add(i, gid, "solution region in a cell that is not an answer cell (nbgrader 'solution': true)")
        if has_marker(src, BEGIN_HIDDEN):
            if exercise:
                add(i, gid, "hidden tests in a student notebook (run labkit assign)")
            elif not is_grade(cell) or is_solution(cell):
                add(i, gid, "hidden tests in a cell that is not a test cell (grade true, solution false)")
        if has_marker(src, BEGIN_MARK_SCHEME) and not is_task(cell):
            add(i, gid, "mark scheme region in a cell that is not a task cell")
        if cell.get("cell_type") == "code" and has_directives(src):
            if exercise:
                add(i, gid, "### AUTOTEST directive in a student notebook (run labkit assign)")
            elif not is_test(cell):
                add(i, gid, "### AUTOTEST directive in a cell that is not a test cell (grade true, solution false)")
            for msg in directive_problems(src):
                add(i, gid, msg)
    if not n_graded and not exercise:
        add(None, None, "no graded cells (nbgrader 'grade': true with 'points')", rule="graded-cells")
    return problems


def _asserts(source):
    """True if the code ``source`` holds an ``assert`` statement (parsed, IPython magics allowed)."""
    # lazy: IPython (a dependency of ipykernel, grading extra) turns magics and !shell lines into Python
    from IPython.core.inputtransformer2 import TransformerManager
    try:
        tree = ast.parse(TransformerManager().transform_cell(source))
    except (SyntaxError, ValueError):
        return False
    return any(isinstance(node, ast.Assert) for node in ast.walk(tree))


def notebook_warnings(nb, path="notebook"):
    """What looks like a mistake in a valid lab notebook: a list of :class:`Problem` (warnings).

    Two checks. A lab or answer cell that reads a name only a test cell
    binds (:func:`labkit.grading.scopes.stranded`). And a code cell that holds an ``assert`` statement (found by
    parsing the cell, not by its text), sits among the tests of an answer
    cell (walking up over code cells without nbgrader metadata and over test
    cells, the first other cell is an answer cell) and has no nbgrader
    metadata. That is a test cell whose metadata was lost: in JupyterLab the
    Property Inspector saves a cell's metadata only when its check mark is
    clicked. Nothing grades such a cell, so its question is silently never
    graded. ``labkit validate`` prints these and still passes.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook (as :func:`read_notebook` returns it).
    path : str, optional
        How the warnings name the notebook (default ``"notebook"``).

    Returns
    -------
    warnings : list of Problem
        Empty if nothing looks wrong.

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> from labkit.grading.notebook import notebook_warnings
    >>> ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}
    >>> nb = new_notebook(cells=[
    ...     new_code_cell("def double(x):\\n    ### BEGIN SOLUTION\\n    return 2 * x\\n    ### END SOLUTION",
    ...                   metadata=ng("double", solution=True)),
    ...     new_code_cell("assert double(3) == 6")])          # the test cell lost its metadata
    >>> for w in notebook_warnings(nb, "lab01.ipynb"):
    ...     print(w)
    lab01.ipynb: cell 2: a code cell with an assert after answer cell 'double' has no nbgrader metadata, ...
    >>> nb.cells[1].source = "print('assert is only a word here')"
    >>> notebook_warnings(nb, "lab01.ipynb")
    []
    """
    found = []
    for i, cell in enumerate(nb.cells):
        if cell.get("cell_type") != "code" or cell.get("metadata", {}).get("nbgrader") is not None:
            continue
        answer = None
        for j in range(i - 1, -1, -1):
            prev = nb.cells[j]
            if prev.get("cell_type") != "code":
                break
            if is_solution(prev):
                answer = grade_id(prev) or f"in cell {cell_number(j)}"
                break
            if prev.get("metadata", {}).get("nbgrader") is not None and not is_test(prev):
                break
        if answer is None or not _asserts(cell.get("source", "")):
            continue
        found.append(Problem(path, i, None, f"a code cell with an assert after answer cell {answer!r} has no "
                             "nbgrader metadata, so it is not a test and nothing grades it (in JupyterLab the "
                             "Property Inspector keeps a cell's metadata only once its check mark is clicked): "
                             "give it the metadata of an autograder test ('grade': true, 'locked': true, "
                             "'points', a 'grade_id'), or take the assert out"))
    solution = any(is_solution(c) and has_marker(c.get("source", ""), BEGIN_SOLUTION) for c in nb.cells)
    for i, name, test in (stranded(nb.cells, _checker_kind) if solution else ()):  # a solution: stubs bind nothing
        found.append(Problem(path, i, grade_id(nb.cells[i]), f"reads {name!r}, which only test cell {cell_number(test)} "
                             f"({grade_id(nb.cells[test]) or 'no grade_id'}) binds: labkit grade runs tests in a "
                             "checker kernel of their own, so the student's kernel never has it; bind it in a "
                             "lab cell"))
    return found


def _checker_kind(cell):
    if is_solution(cell):
        return "answer"
    return "test" if is_test(cell) and (cell.get("metadata", {}).get("labkit", {}) or {}).get("checker") \
        is not False else "lab"


def validate_paths(paths, exercise=False, warnings_list=None):
    """Validate every notebook under ``paths``; returns a list of :class:`Problem`.

    A file that cannot be read as a notebook is one problem (cell ``None``).
    If ``warnings_list`` is a list, the warnings of :func:`notebook_warnings` are
    appended to it (they are not problems: ``labkit validate`` prints them
    and passes).

    Parameters
    ----------
    paths : iterable of str or path-like
        Notebooks, or folders searched recursively for ``.ipynb`` files
        (``.ipynb_checkpoints`` and hidden folders are skipped).
    exercise : bool, optional
        Check them as student notebooks (see :func:`validate_notebook`).
    warnings_list : list, optional
        Receives the warnings (:class:`Problem`) of every notebook.

    Returns
    -------
    problems : list of Problem
        Of every notebook, in path order; empty if all follow the format.

    Raises
    ------
    NotebookError
        If a path does not exist, or a folder holds no notebook.

    Examples
    --------
    >>> import os
    >>> from nbformat.v4 import new_markdown_cell, new_notebook
    >>> from labkit.grading import validate_paths, write_notebook
    >>> os.makedirs("solutions")
    >>> write_notebook(new_notebook(cells=[new_markdown_cell("# Lab 1")]), "solutions/lab01.ipynb")
    >>> with open("solutions/lab02.ipynb", "w") as f:
    ...     _ = f.write("not json")
    >>> for p in validate_paths(["solutions"]):
    ...     print(p)
    solutions/lab01.ipynb: no kernelspec in the notebook metadata (open it in Jupyter and pick a kernel, ...)
    solutions/lab01.ipynb: no graded cells (nbgrader 'grade': true with 'points')
    solutions/lab02.ipynb: malformed JSON (line 1, column 1: Expecting value)
    """
    problems = []
    for path in find_notebooks(paths):
        try:
            nb = read_notebook(path)
        except NotebookError as exc:
            problems.append(Problem(path, None, None, str(exc).split(": ", 1)[-1]))
            continue
        problems += validate_notebook(nb, path, exercise=exercise)
        if warnings_list is not None:
            warnings_list += notebook_warnings(nb, path)
    return problems
