"""Per-student feedback files (``labkit grade --feedback DIR``).

One self-contained HTML page per student: each question's points, its status
and, for a failed check, the error it raised (``AssertionError: <message>``).
Only the error line is shown, never the traceback: a traceback would print
the hidden tests' source.

Given the lab (``write_feedback(..., lab=lab)``), the page reads like the
lab: each row is titled by the question's heading in the solution and its
points (``Q3 (2 points) · wrap angles``, the grade_id small beside it; a
heading that states its points already, ``Q1 (2 points) · double``, is the
title as it is, so the points are said once; see
:func:`labkit.grading.questions.question_titles`), and a manually graded
question shows the student's own answer (read from ``rec["path"]``) with,
once merged (``labkit grade manual-merge``), the instructor's points and
comment. Without the lab, rows are titled by grade_id as before. The page
loads nothing and runs no script (its Content-Security-Policy forbids both).
"""

import html
import os

from labkit.errors import NotebookError
from labkit.grading import core
from labkit.grading.questions import clean_text, question_titles, student_answers
from labkit.grading.results import atomic_write

__all__ = ["feedback_html", "feedback_name", "write_feedback", "feedback_answers"]

ANSWER_CHARS = 20_000
_PENDING, _HAND = "needs manual grading", "graded by hand"
_CSP = "default-src 'none'; style-src 'unsafe-inline'"
_STYLE = ("body{font-family:sans-serif;max-width:50em;margin:2em auto}"
          "table{border-collapse:collapse;width:100%}td,th{border:1px solid #ccc;padding:.3em .6em;text-align:left;"
          "vertical-align:top}"
          ".passed{background:#e6f4ea}.failed{background:#fce8e6}.partial{background:#fef7e0}"
          ".manual{background:#e8f0fe}.hand{background:#e6f4ea}small.gid{color:#5f6368;font-weight:normal}"
          "pre{white-space:pre-wrap;word-break:break-word;margin:.2em 0;background:#f8f9fa;padding:.4em;"
          "border:1px solid #e0e0e0}.label{color:#5f6368;font-size:.9em}")


def _pts(x):
    return f"{float(x):g}"


def _title(titles, gid):
    t = (titles or {}).get(gid)
    return t.get("title") if isinstance(t, dict) else t


def feedback_html(rec, lab_name, titles=None, answers=None):
    """The HTML text of one student's feedback (``rec``: a grade-table record).

    ``titles`` (``{grade_id: title}``, or :func:`~labkit.grading.questions.question_titles`'s
    dicts) titles the rows; ``answers`` (``{grade_id: text}``) is the
    student's own text of the manually graded questions, shown below them.
    """
    e = html.escape
    rows = []
    order = [g for g in (titles or {}) if g in rec["questions"]]  # the lab's order, when known
    order += [g for g in rec["questions"] if g not in order]
    for gid in order:
        q = rec["questions"][gid]
        css = {"passed": "passed", "partial": "partial", "needs manual grading": "manual",
               _HAND: "hand"}.get(q["status"], "failed")
        title = _title(titles, gid)
        name = f'<b>{e(title)}</b> <small class="gid">{e(gid)}</small>' if title else e(gid)
        message = q.get("message", "")
        if q["status"] == _HAND:
            message = f"comment: {q['comment']}" if q.get("comment") else ""
        rows.append(f'<tr class="{css}"><td>{name}</td><td>{_pts(q["score"])} / {_pts(q["max"])}</td>'
                    f'<td>{e(q["status"])}</td><td>{e(message)}</td></tr>')
        text = (answers or {}).get(gid)
        if text is not None and q["status"] in (_PENDING, _HAND):
            rows.append(f'<tr class="{css}"><td colspan="4"><div class="label">your answer</div>'
                        f"<pre>\n{e(clean_text(text, ANSWER_CHARS))}</pre></td></tr>")
    notes = "".join(f"<li>{e(n)}</li>" for n in rec.get("notes", []))
    if rec.get("integrity"):
        notes = f"<li><b>{e(rec['integrity'])}</b></li>" + notes if rec["integrity"] not in str(rec.get("notes")) \
            else notes
    manual = ""
    if rec.get("needs_manual"):
        manual = (f"<p>{len(rec['needs_manual'])} answer(s) will be graded by a person "
                  f"(up to {_pts(rec['manual_max'])} points in all); they count 0 until then.</p>")
    return (f'<!DOCTYPE html>\n<html><head><meta charset="utf-8">'
            f'<meta http-equiv="Content-Security-Policy" content="{_CSP}">'
            f'<title>{e(lab_name)}: {e(rec["student"])}</title>'
            f"<style>{_STYLE}</style></head><body>\n"
            f"<h1>{e(lab_name)}: feedback for {e(rec['student'])}</h1>\n"
            f"<p><b>Score: {_pts(rec['score'])} / {_pts(rec['max_score'])}</b> ({e(rec['status'])})</p>\n{manual}\n"
            "<table><tr><th>question</th><th>points</th><th>status</th><th>message</th></tr>\n"
            + "\n".join(rows) + "\n</table>\n"
            + (f"<h2>Notes</h2><ul>{notes}</ul>\n" if notes else "")
            + "</body></html>\n")


def feedback_name(student):
    """The file name of a student's page: the id, with anything a file name cannot hold as ``_``."""
    name = "".join(c if c.isprintable() and c not in '/\\:' else "_" for c in str(student))[:200]
    return (name if name.strip(". ") else "_" + name) + ".html"


def feedback_answers(rec, lab):
    """``{grade_id: text}``: the student's answers to the manually graded questions, read from ``rec["path"]``.

    Only answers waiting for a person or graded by hand; ``{}`` when the
    record was not graded or its file cannot be read safely now.
    """
    if rec.get("status") != "graded":
        return {}
    gids = [q.grade_id for q in lab.questions if q.kind == "manual" and not core.is_task(lab.nb.cells[q.cell])
            and rec.get("questions", {}).get(q.grade_id, {}).get("status") in (_PENDING, _HAND)]
    if not gids:
        return {}
    try:
        found = student_answers(rec["path"], gids, lab.stubs)
    except NotebookError:
        return {}
    return {g: t for g, t in found.items() if t is not None}


def write_feedback(rec, folder, lab_name, lab=None, answers=None):
    """Write ``<folder>/<student>.html``; returns its path.

    With ``lab`` (a :class:`labkit.grading.lab.Lab`), rows are titled by
    the lab's headings and manual answers are shown (read with
    :func:`feedback_answers` unless ``answers`` is given).

    Parameters
    ----------
    rec : dict
        One student's record of a grade table (``table["submissions"][student]``):
        ``student``, ``status``, ``score``, ``max_score``, ``questions``
        (``{grade_id: {"score", "max", "status", "message"}}``) and, optionally,
        ``notes``, ``needs_manual``, ``manual_max`` and ``integrity``.
    folder : str or path-like
        Where the page goes; created if needed.
    lab_name : str
        The lab's name, for the page's title (``lab01_frames_dh``).
    lab : Lab, optional
        The solution (:class:`labkit.grading.lab.Lab`): rows titled by its
        headings, manual answers shown.
    answers : dict, optional
        ``{grade_id: text}``, the student's answers to the manually graded
        questions (default: read from ``rec["path"]`` when ``lab`` is given).

    Returns
    -------
    path : str
        The page written: ``folder/<student>.html`` (see :func:`feedback_name`).

    Examples
    --------
    >>> from pathlib import Path
    >>> from labkit.grading import write_feedback
    >>> rec = {"student": "alice", "status": "graded", "score": 2.0, "max_score": 3.0,
    ...        "questions": {
    ...            "double-test": {"score": 2.0, "max": 2.0, "status": "passed", "message": ""},
    ...            "wrap-test": {"score": 0.0, "max": 1.0, "status": "failed",
    ...                          "message": "AssertionError: wrap(4) must lie in [-pi, pi)"}}}
    >>> path = write_feedback(rec, "feedback", "lab01")
    >>> Path(path).name
    'alice.html'
    >>> page = Path(path).read_text(encoding="utf-8")
    >>> "<b>Score: 2 / 3</b> (graded)" in page, "wrap(4) must lie in [-pi, pi)" in page
    (True, True)
    """
    titles = None
    if lab is not None:
        titles = question_titles(lab)
        if answers is None:
            answers = feedback_answers(rec, lab)
    path = os.path.join(folder, feedback_name(rec["student"]))
    atomic_write(path, feedback_html(rec, lab_name, titles, answers))
    return path
