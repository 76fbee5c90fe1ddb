"""Students' self-check (``labkit check NOTEBOOK``): run the visible tests.

The notebook runs as it is (no solution needed) in a fresh kernel, in a
temporary copy of its folder's data files (regular files only, two folder
levels deep, at most 200 MB: a notebook saved in a home folder or Downloads
is refused with a message instead of dragging the tree along), under the
same limits as grading. Each test cell (nbgrader ``grade=True, solution=False``) scores its
points if it runs without an error; answers graded by a person are listed
with their points. Hidden tests are not in the student's notebook, so the
final grade can be lower.
"""

import asyncio
import os
import re

from labkit.errors import NotebookError
from labkit.grading import core
from labkit.grading import notebook as nbk
from labkit.grading.assign import _may_raise
from labkit.grading.execute import Kernel, Limits, cap, run_cells
from labkit.grading.lab import _partial
from labkit.grading.headings import question_headings, question_label

__all__ = ["check_notebook", "format_check"]


#: what ``labkit check`` copies from beside the notebook: a lab's data, not a home folder
CHECK_MAX_DEPTH = 2
CHECK_MAX_BYTES = 200 * 2**20


async def _run(nb, limits, data_dir):
    kernel = await Kernel(limits, data_dir, copy_limits=(CHECK_MAX_DEPTH, CHECK_MAX_BYTES)).start()
    try:
        return await run_cells(kernel, nb, limits)
    finally:
        await kernel.close()


def check_notebook(path, limits=None):
    """Run ``path`` as saved and score its visible tests (as the module docstring says; printed by :func:`format_check`).

    Unlike grading, the kernel runs without the sandbox.

    Parameters
    ----------
    path : str or path-like
        The student's lab notebook; the data files beside it are copied for
        the kernel (see the module docstring for the limits on them).
    limits : Limits, optional
        Time, memory and output limits (default: ``Limits()``, as grading uses).

    Returns
    -------
    rows : list of dict
        One per graded cell, in order: ``grade_id``, ``question`` (the question
        the cell belongs to as the student reads it, ``"Q3 · The slip in eq 11"``
        from the heading ``## 3. The slip in eq 11 (2 points)`` above it; the
        grade_id where there is no heading), ``score``, ``max``,
        ``status`` (``passed``/``partial``/``failed``/``manual``), ``message``
        and, for a failed test, ``printed`` (the end of what it printed); then
        one row with status ``lab cell`` for each of the lab's own (locked)
        cells that failed or timed out, ``needs answer`` for one that failed
        only because it calls an answer still left as a stub
        (``NotImplementedError``, or a ``NameError`` for a name an answer cell
        defines, or one that a cell reading an answer's names binds), and
        ``answer`` for each answer cell of the student's that
        failed: those say whose cell it was.

    Raises
    ------
    NotebookError
        If the file is not a notebook, or has no graded cells (nothing to check).
    GradingError
        If the kernel does not start, or the notebook's folder holds far more
        than a lab's data.

    Examples
    --------
    Running needs a kernel (a second or so to start), so the two lines that
    run it are not run here:

    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> from labkit.grading import Limits, check_notebook, write_notebook
    >>> ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}
    >>> nb = new_notebook(metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
    >>> nb.cells = [
    ...     new_code_cell("def double(x):\\n    return x + 2", metadata=ng("double", solution=True)),
    ...     new_code_cell("assert double(2) == 4", metadata=ng("double-small", grade=True, points=1)),
    ...     new_code_cell("assert double(3) == 6, 'double(3) should be 6'",
    ...                   metadata=ng("double-test", grade=True, points=2))]
    >>> write_notebook(nb, "lab01.ipynb")
    >>> rows = check_notebook("lab01.ipynb", Limits(cell_timeout=10))  # doctest: +SKIP
    >>> [(r["grade_id"], r["score"], r["status"], r["message"]) for r in rows]  # doctest: +SKIP
    [('double-small', 1.0, 'passed', ''), ('double-test', 0.0, 'failed', 'AssertionError: double(3) should be 6')]

    A notebook without graded cells is refused before any kernel starts:

    >>> write_notebook(new_notebook(cells=[new_code_cell("x = 1")]), "scratch.ipynb")
    >>> check_notebook("scratch.ipynb")
    Traceback (most recent call last):
    ...
    labkit.errors.NotebookError: scratch.ipynb: no graded cells (is this a labkit/nbgrader lab notebook?)
    """
    limits = limits or Limits()
    nb = nbk.read_notebook(path)
    graded = [(i, c) for i, c in enumerate(nb.cells) if core.is_grade(c) or core.is_task(c)]
    if not graded:
        raise NotebookError(f"{path}: no graded cells (is this a labkit/nbgrader lab notebook?)")
    results = asyncio.run(_run(nb, limits, os.path.dirname(os.path.abspath(path))))
    headings = question_headings(nb.cells)

    def question(i):
        return question_label(headings[i]) if headings[i] else core.grade_id(nb.cells[i]) or f"cell {core.cell_number(i)}"

    rows = []
    for i, cell in graded:
        row = {"grade_id": core.grade_id(cell) or f"cell {core.cell_number(i)}", "question": question(i), "score": 0.0,
               "max": core.points(cell), "status": "failed", "message": ""}
        if core.is_solution(cell) or core.is_task(cell) or cell.cell_type != "code":
            row.update(status="manual", message="graded by a person")
        else:
            r = results.get(i)
            if r is not None and r.ok:
                row["score"] = _partial(r.outputs, row["max"])
                row["status"] = "passed" if row["score"] == row["max"] else "partial"
            else:
                row["message"] = cap(r.message) if r is not None else "not run"
                row["printed"] = _printed(r)
        rows.append(row)
    waits = _may_raise(nb.cells)  # the lab cells that read an answer's names, or names such cells bind
    for i, cell in enumerate(nb.cells):
        r = results.get(i)
        if cell.cell_type != "code" or r is None or r.ok or r.status == "not-run" or core.is_test(cell):
            continue
        whose = "answer" if core.is_solution(cell) else "lab cell"
        if whose == "lab cell" and r.status == "error" and (
                r.ename == "NotImplementedError"
                or r.ename == "NameError" and (_defined_by_answer(nb, r) or waits[i])):
            whose = "needs answer"  # a demo cell calling a stub the student has not written yet, or reading
            # what a cell that waits on an answer binds
        rows.append({"grade_id": core.grade_id(cell) or f"cell {core.cell_number(i)}", "question": question(i), "score": 0.0,
                     "max": 0.0, "status": whose, "message": cap(r.message), "printed": _printed(r), "cell": i})
    return rows


def _defined_by_answer(nb, result):
    """Whether a NameError names something an answer cell of the student defines (``name 'x' is not defined``)."""
    m = re.search(r"name '(\w+)' is not defined", result.evalue or result.message)
    if not m:
        return False
    pat = re.compile(rf"^\s*(def|class)\s+{m.group(1)}\b|^\s*{m.group(1)}\s*=", re.M)
    return any(core.is_solution(c) and c.cell_type == "code" and pat.search(c.source) for c in nb.cells)


def _printed(result, n=300):
    """The last ``n`` characters a cell printed (stdout and stderr), or ""."""
    text = "".join(o.get("text", "") for o in (result.outputs if result else []) if o.get("output_type") == "stream")
    text = text.strip()
    return text if len(text) <= n else "..." + text[-n:]


def _named(row, dim=False):
    """``"Q3 · The slip in eq 11  [test_arctan_slip]"``: the question, its test id beside it (dimmed)."""
    q, gid = row.get("question") or row["grade_id"], row["grade_id"]
    if q == gid:
        return q, len(q)
    tag = f"[{gid}]"
    return (f"{q}  \x1b[2m{tag}\x1b[0m" if dim else f"{q}  {tag}"), len(q) + 2 + len(tag)


def format_check(rows, path, dim=False):
    """A plain-text table of :func:`check_notebook`'s rows, one line per visible test.

    Each test is named by its question as the student reads it, with its test id beside it.

    Parameters
    ----------
    rows : list of dict
        :func:`check_notebook`'s rows.
    path : str
        The notebook, as the first line names it.
    dim : bool, optional
        Print the test ids dimmed (ANSI), for a terminal (default False: plain text).

    Returns
    -------
    text : str
        The table, the total, and a note for each failed cell that was not a test.

    Examples
    --------
    >>> from labkit.grading.check import format_check
    >>> rows = [{"grade_id": "test_wrist_point", "question": "Q1 · Wrist point and base angle", "score": 0.0,
    ...          "max": 2.0, "status": "failed", "message": "NotImplementedError: not answered yet: Q1"},
    ...         {"grade_id": "test_dls_step", "question": "Q5 · One damped-least-squares step", "score": 2.0,
    ...          "max": 2.0, "status": "passed", "message": ""}]
    >>> print(format_check(rows, "lab02.ipynb"))
    lab02.ipynb: visible tests
    question                                              points  status
    Q1 · Wrist point and base angle  [test_wrist_point]   0 of 2  failed  NotImplementedError: not answered yet: Q1
    Q5 · One damped-least-squares step  [test_dls_step]   2 of 2  passed
    total                                                 2 of 4
    hidden tests run at grading time may award fewer points.
    """
    cells = [r for r in rows if r["status"] in ("lab cell", "answer", "needs answer")]
    rows = [r for r in rows if r not in cells]
    named = [_named(r, dim) for r in rows]
    width = max([len("question")] + [n for _, n in named])
    lines = [f"{path}: visible tests", f"{'question':<{width}}  {'points':>6}  status"]
    for r, (name, n) in zip(rows, named):
        pts = f"{r['score']:g} of {r['max']:g}"
        msg = f"  {r['message']}" if r["message"] and r["status"] != "manual" else ""
        lines.append(f"{name}{' ' * (width - n)}  {pts:>6}  {r['status']}{msg}")
        if r.get("printed"):
            lines += ["      it printed: " + line for line in r["printed"].splitlines()]
    auto = [r for r in rows if r["status"] != "manual"]
    manual = sum(r["max"] for r in rows if r["status"] == "manual")
    total = f"{sum(r['score'] for r in auto):g} of {sum(r['max'] for r in auto):g}"
    lines.append(f"{'total':<{width}}  {total:>6}"
                 + (f"  (+ up to {manual:g} graded by a person)" if manual else ""))
    lines.append("hidden tests run at grading time may award fewer points.")
    for r in cells:
        where = f" ({r['grade_id']}, in {r['question']})" if r.get("question", r["grade_id"]) != r["grade_id"] \
            else f" ({r['grade_id']})"
        if r["status"] == "lab cell":
            lines.append(f"note: the lab's own cell {core.cell_number(r['cell'])}{where}, not one of yours, failed: "
                         f"{r['message']}. The tests after it may fail for that reason; run it again, or tell "
                         "your instructor if it keeps failing.")
        elif r["status"] == "needs answer":
            lines.append(f"note: the lab's cell {r['cell']}{where} uses an answer of yours that is not "
                         f"written yet: {r['message']}")
        else:
            lines.append(f"note: your answer cell {r['grade_id']}"
                         + (f" ({r['question']})" if r.get("question", r["grade_id"]) != r["grade_id"] else "")
                         + f" failed: {r['message']}")
        if r.get("printed"):
            lines += ["      it printed: " + line for line in r["printed"].splitlines()]
    return "\n".join(lines)
