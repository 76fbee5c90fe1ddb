"""The lab format's pure core: nbgrader's delimiters, its cell predicates, one region scanner.

Nothing here imports beyond the standard library and :mod:`labkit.errors`,
so every part of grading (the feedback page, the hand-grading sheet, the
checker's source rewrite) can read a cell without loading nbformat. A cell
is any mapping with ``metadata`` and ``source`` (an ``nbformat`` node or a
plain dict).

Regions are found the way nbgrader finds them (``ClearSolutions``,
``ClearHiddenTests``, ``ClearMarkScheme``): a line that *contains* the
delimiter text starts or ends one, and the delimiter lines themselves are
not part of it. :func:`regions` is the one scanner; :func:`marker_problems`
reports what it would refuse, and the helpers below it cut, keep or
replace what it found.
"""

import re
import textwrap

from labkit.errors import NotebookError

__all__ = [
    "BEGIN_SOLUTION", "END_SOLUTION", "BEGIN_HIDDEN", "END_HIDDEN", "BEGIN_MARK_SCHEME", "END_MARK_SCHEME",
    "nbgrader_meta", "is_grade", "is_solution", "is_task", "is_locked", "is_test", "is_manual", "grade_id",
    "points", "cell_number", "regions", "marker_problems", "has_marker", "region_texts", "replace_regions",
]

BEGIN_SOLUTION, END_SOLUTION = "BEGIN SOLUTION", "END SOLUTION"
BEGIN_HIDDEN, END_HIDDEN = "BEGIN HIDDEN TESTS", "END HIDDEN TESTS"
BEGIN_MARK_SCHEME, END_MARK_SCHEME = "BEGIN MARK SCHEME", "END MARK SCHEME"


# ------------------------------------------------------------------ cell metadata

def nbgrader_meta(cell):
    """The cell's ``metadata.nbgrader`` dict (empty if none, or if it is not a dict)."""
    meta = cell.get("metadata", {}).get("nbgrader", {})
    return meta if isinstance(meta, dict) else {}


def is_grade(cell):
    """True when ``cell`` carries points (nbgrader ``grade``: an autograded test or a manual answer)."""
    return bool(nbgrader_meta(cell).get("grade", False))


def is_solution(cell):
    """True when ``cell`` is an answer cell (nbgrader ``solution``)."""
    return bool(nbgrader_meta(cell).get("solution", False))


def is_task(cell):
    """True when ``cell`` is a manually graded task (nbgrader ``task``)."""
    return bool(nbgrader_meta(cell).get("task", False))


def is_locked(cell):
    """nbgrader's ``utils.is_locked``: test cells are always locked, answer cells never."""
    meta = nbgrader_meta(cell)
    if not meta or is_solution(cell):
        return False
    return True if is_grade(cell) else bool(meta.get("locked", False))


def is_test(cell):
    """An autograded test cell: ``grade=True, solution=False`` (a code cell)."""
    return is_grade(cell) and not is_solution(cell)


def is_manual(cell):
    """A manually graded answer: ``grade=True, solution=True`` (a person reads it)."""
    return is_grade(cell) and is_solution(cell)


def grade_id(cell):
    """The nbgrader ``grade_id`` of ``cell``, or None."""
    return nbgrader_meta(cell).get("grade_id")


def points(cell):
    """The cell's points as a float (0 if it has none or they are not a number)."""
    try:
        return float(nbgrader_meta(cell).get("points", 0) or 0)
    except (TypeError, ValueError):
        return 0.0


def cell_number(index):
    """The number a person reads for the cell at 0-based ``index``: JupyterLab counts from 1.

    Every message that names a cell (``labkit validate``, ``check``, ``grade``'s notes) uses it.

    Examples
    --------
    >>> from labkit.grading.core import cell_number
    >>> cell_number(0)                             # the notebook's first cell
    1
    """
    return index + 1


# ------------------------------------------------------------------------ regions

def _scan(lines, begin, end):
    """``(spans, problems)``: each region's (begin line, end line) indices, and what is wrong (1-based lines)."""
    spans, problems, start = [], [], None
    for n, line in enumerate(lines):
        if begin in line:
            if start is not None:
                problems.append(f"'{begin}' on line {n + 1} is nested inside the region opened on line {start + 1}")
            start = n
        elif end in line:
            if start is None:
                problems.append(f"'{end}' on line {n + 1} has no matching '{begin}'")
            else:
                spans.append((start, n))
            start = None
    if start is not None:
        problems.append(f"'{begin}' on line {start + 1} is never closed by '{end}'")
    return spans, problems


def regions(source, begin, end):
    """The regions between ``begin`` and ``end`` marker lines: a list of ``(first, last)`` line indices.

    ``first`` is the index (0-based, in ``source.split("\\n")``) of the begin
    line, ``last`` of its end line; the region's own lines lie between them.

    Raises
    ------
    NotebookError
        Naming the line, for a nested begin, an end with no begin, or a begin never closed
        (:func:`marker_problems` lists them all without raising).

    Examples
    --------
    >>> from labkit.grading.core import regions, BEGIN_SOLUTION, END_SOLUTION
    >>> src = "def f():\\n    ### BEGIN SOLUTION\\n    return 1\\n    ### END SOLUTION"
    >>> regions(src, BEGIN_SOLUTION, END_SOLUTION)
    [(1, 3)]
    >>> regions("### BEGIN SOLUTION\\nx = 1", BEGIN_SOLUTION, END_SOLUTION)
    Traceback (most recent call last):
    ...
    labkit.errors.NotebookError: 'BEGIN SOLUTION' on line 1 is never closed by 'END SOLUTION'
    """
    spans, problems = _scan(source.split("\n"), begin, end)
    if problems:
        raise NotebookError(problems[0])
    return spans


def marker_problems(source, begin, end):
    """Messages (1-based lines) for unbalanced or nested ``begin``/``end`` marker lines in ``source``.

    Examples
    --------
    >>> from labkit.grading.core import marker_problems
    >>> marker_problems("x = 1\\n### END HIDDEN TESTS", "BEGIN HIDDEN TESTS", "END HIDDEN TESTS")
    ["'END HIDDEN TESTS' on line 2 has no matching 'BEGIN HIDDEN TESTS'"]
    """
    return _scan(source.split("\n"), begin, end)[1]


def has_marker(source, begin):
    """True when a line of ``source`` contains the marker ``begin`` (e.g. ``### BEGIN SOLUTION``)."""
    return any(begin in line for line in source.split("\n"))


def region_texts(source, begin, end):
    """The text of each region, dedented and without its blank first and last lines.

    Examples
    --------
    >>> from labkit.grading.core import region_texts, BEGIN_HIDDEN, END_HIDDEN
    >>> region_texts("assert f(0) == 0\\n### BEGIN HIDDEN TESTS\\nassert f(1) == 1\\n### END HIDDEN TESTS",
    ...              BEGIN_HIDDEN, END_HIDDEN)
    ['assert f(1) == 1']
    """
    lines = source.split("\n")
    return [textwrap.dedent("\n".join(lines[a + 1:b])).strip("\n") for a, b in regions(source, begin, end)]


def replace_regions(source, begin, end, stub_lines=None):
    """``source`` with each region and its marker lines dropped, or replaced by ``stub_lines``.

    The stub takes the begin line's indentation. Returns ``(text, found)``,
    ``found`` telling whether there was a region.

    Examples
    --------
    >>> from labkit.grading.core import replace_regions, BEGIN_SOLUTION, END_SOLUTION
    >>> src = "def f():\\n    ### BEGIN SOLUTION\\n    return 1\\n    ### END SOLUTION"
    >>> text, found = replace_regions(src, BEGIN_SOLUTION, END_SOLUTION, ["raise NotImplementedError()"])
    >>> print(text)
    def f():
        raise NotImplementedError()
    """
    lines = source.split("\n")
    spans = regions(source, begin, end)
    out, at = [], 0
    for a, b in spans:
        out += lines[at:a]
        if stub_lines is not None:
            indent = re.match(r"\s*", lines[a]).group(0)
            out += [indent + s for s in stub_lines]
        at = b + 1
    out += lines[at:]
    return "\n".join(out), bool(spans)
