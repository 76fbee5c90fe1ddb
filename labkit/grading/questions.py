"""What a person needs to read a question: its heading, its model answer, a student's answer.

Shared by the manual-grading sheet (:mod:`labkit.grading.manual`) and the
feedback pages (:mod:`labkit.grading.feedback`):

- :func:`question_titles` names every graded cell of a lab by the nearest
  markdown heading above it in the solution and its points:
  ``"## Q3: wrap angles"`` over a 2-point test gives
  ``"Q3 (2 points) · wrap angles"``; a heading without a ``label: topic``
  shape gives ``"Q4 (graded by hand) · 2 points"``; a heading that states
  its points already (``"Q1 (2 points) · double"``, ``"2. FK (2 + 1
  points)"``) is kept as it is; a cell with no heading above it is titled
  by its grade_id.
- :func:`model_answer` is the solution region(s) of an answer cell (the
  whole cell when it has no region), and :func:`mark_scheme` its
  ``BEGIN MARK SCHEME`` regions.
- :func:`student_answers` reads the answers of a submission from the file
  the grade table recorded (``rec["path"]``), the way the grader does: only
  a regular file, through :func:`labkit.grading.submissions.read_regular`
  and :func:`~labkit.grading.submissions.parse_submission`, the answer cell
  found by ``grade_id`` (of several copies, the last one that differs from
  the stub, as :func:`labkit.grading.lab.build_graded` picks it).

The file is read again when the sheet or the feedback is made: a
submission changed since it was graded shows its new text. Nothing here runs
student code.
"""

import re

from labkit.errors import NotebookError
from labkit.grading import core
from labkit.grading import submissions as subm

__all__ = ["question_titles", "title_for", "model_answer", "mark_scheme", "clean_text", "student_answers"]

_HEADING = re.compile(r"^\s{0,3}(#{1,6})\s+(.*?)(?:\s+#+)?\s*$")
_FENCE = re.compile(r"^\s{0,3}(```|~~~)")
_SPLIT = re.compile(r"^(.{1,30}?)(?:\s*:|\s+[-–—]|(?<=\d)\.)\s+(.+)$")
_TAG = re.compile(r"<[^>]*>")
_STATES_POINTS = re.compile(r"\d\s*points?\b", re.I)   # "2 points", "(1 point)", "2 + 1 points"
_CACHE = {}


def _headings(source):
    """The ATX headings of a markdown cell, code fences skipped."""
    fenced = False
    for line in source.split("\n"):
        if _FENCE.match(line):
            fenced = not fenced
            continue
        m = None if fenced else _HEADING.match(line)
        if m:
            text = _TAG.sub("", m.group(2)).replace("`", "").replace("**", "").strip()
            if text:
                yield text


def _points(points):
    return f"{float(points):g} point" + ("" if float(points) == 1 else "s")


def title_for(heading, points, grade_id=None):
    """``"Q3 (2 points) · wrap angles"`` from the heading ``"Q3: wrap angles"`` and 2 points.

    The heading is split at its first ``label: topic``, ``label - topic`` or
    ``Q2. topic``; one of another shape is kept whole:
    ``"Q4 (graded by hand) · 2 points"``. A heading that states points
    itself (``"Q1 (2 points) · double"``, ``"2. The DH transform (2 + 1
    points)"``) is the title as it is: the points are not said twice (the
    cell's own points stand beside the title on the sheet and the feedback
    page). Without a heading, the grade_id stands in for it:
    ``"wrap-hidden · 2 points"``.

    Parameters
    ----------
    heading : str or None
        The question's markdown heading, without its ``#`` marks.
    points : float
        The graded cell's points.
    grade_id : str, optional
        The cell's grade_id, the title where there is no heading.

    Returns
    -------
    title : str
        How the sheet and the feedback page name the question.

    Examples
    --------
    >>> from labkit.grading.questions import title_for
    >>> title_for("Q3: wrap angles", 2)
    'Q3 (2 points) · wrap angles'
    >>> title_for("Q1 (2 points) · double", 2)
    'Q1 (2 points) · double'
    >>> title_for(None, 1, "wrap-hidden")
    'wrap-hidden · 1 point'
    """
    if not heading:
        return f"{grade_id} · {_points(points)}" if grade_id else _points(points)
    if _STATES_POINTS.search(heading):
        return heading
    m = _SPLIT.match(heading)
    if m:
        return f"{m.group(1)} ({_points(points)}) · {m.group(2)}"
    return f"{heading} · {_points(points)}"


def question_titles(lab):
    """``{grade_id: {"heading", "title", "points", "kind"}}`` for every question of ``lab``.

    ``heading`` is the last markdown heading in the cells above the
    question's cell (``None`` if there is none); ``title`` comes from
    :func:`title_for`.
    """
    key = (id(lab), getattr(lab, "sha256", None))
    if key in _CACHE:
        return _CACHE[key]
    last, at = None, []
    for cell in lab.nb.cells:
        at.append(last)
        if cell.cell_type == "markdown":
            for h in _headings(cell.source):
                last = h
    out = {}
    for q in lab.questions:
        heading = at[q.cell]
        out[q.grade_id] = {"heading": heading, "title": title_for(heading, q.points, q.grade_id),
                           "points": q.points, "kind": q.kind}
    if len(_CACHE) > 32:
        _CACHE.clear()
    _CACHE[key] = out
    return out


def model_answer(cell):
    """The solution of an answer cell: its ``BEGIN/END SOLUTION`` regions, or the whole cell.

    A cell without a solution region (a task, or an answer replaced whole) is
    given whole, less its mark-scheme regions (:func:`mark_scheme` has those).
    """
    found = core.region_texts(cell.source, core.BEGIN_SOLUTION, core.END_SOLUTION)
    if found:
        return "\n...\n".join(found)
    return core.replace_regions(cell.source, core.BEGIN_MARK_SCHEME, core.END_MARK_SCHEME)[0].strip("\n")


def mark_scheme(cell):
    """The ``BEGIN/END MARK SCHEME`` regions of a cell, joined ("" if none)."""
    return "\n...\n".join(core.region_texts(cell.source, core.BEGIN_MARK_SCHEME, core.END_MARK_SCHEME))


def clean_text(text, limit=None):
    """Text as an HTML page and a CSV carry it unchanged: LF line ends, no NUL; cut to ``limit``."""
    text = str(text).replace("\r\n", "\n").replace("\r", "\n").replace("\x00", "\ufffd")
    if limit is not None and len(text) > limit:
        text = f"{text[:limit]}\n[... {len(text) - limit} more characters cut; see the submission file]"
    return text


def student_answers(path, grade_ids, stubs=None, max_bytes=None):
    """``{grade_id: source or None}`` for the cells ``grade_ids`` of the submission at ``path``.

    ``None`` means the submission has no cell with that grade_id. ``stubs``
    (``lab.stubs``) picks, of several copies, the last one that differs from
    the stub, as the grader does.

    Raises
    ------
    NotebookError
        If the file cannot be read safely (a link, a FIFO, too large ...)
        or is not a notebook.
    """
    data = subm.read_regular(path, subm.MAX_BYTES if max_bytes is None else max_bytes)
    try:
        nb, _ = subm.parse_submission(data, path)
    except NotebookError:
        raise
    except Exception as exc:  # noqa: BLE001  an odd file is reported, never a crash
        raise NotebookError(f"{path}: cannot be read as a notebook ({type(exc).__name__}: {exc})") from None
    stubs = stubs or {}
    by_id = {}
    for cell in nb.cells:
        gid = core.grade_id(cell)
        if isinstance(gid, str):
            by_id.setdefault(gid, []).append(cell)
    out = {}
    for gid in grade_ids:
        theirs = by_id.get(gid, [])
        if not theirs:
            out[gid] = None
            continue
        answered = [c for c in theirs if c.source != stubs.get(gid)]
        out[gid] = (answered or theirs)[-1].source
    return out
