"""Which question a cell belongs to, named as the student reads it: ``"Q3 · The slip in eq 11"``.

A lab's questions are its markdown headings of one level (the *question
level*: the shallowest level below the notebook's title, ``##`` in labkit's
labs); a cell belongs to the last such heading above it. Sub-headings
(``### See your IK in 3-D``) and the headings inside a student's answer are
skipped. The name is the heading as the student reads it, less its points:

- ``## 3. The slip in eq 11 (2 points)`` gives ``"Q3 · The slip in eq 11"``;
- ``## Q1 · The microstep table (2 points)`` gives ``"Q1 · The microstep table"``;
- ``## Q1 (2 points) · eq 4`` gives ``"Q1 · eq 4"``;
- ``## Reflection (2 points)`` gives ``"Reflection"``.

Used by ``labkit assign`` (the stub of an answer says which question is
unanswered) and ``labkit check`` (each visible test is listed by its question).
"""

import re

from labkit.grading import core
from labkit.grading.questions import _headings

__all__ = ["question_label", "question_headings"]

_LEVEL = re.compile(r"^\s{0,3}(#{1,6})\s")
_FENCE = re.compile(r"^\s{0,3}(```|~~~)")
_POINTS = re.compile(r"\s*\([^()]*\bpoints?\b[^()]*\)", re.I)
_NUMBERED = re.compile(r"^(\d+)\s*[.)]\s+(.+)$")
_Q = re.compile(r"^Q\s*(\d+)\b\s*(?:[:.·\-–—]\s*)?(.*)$")


def question_label(heading):
    """The short name of a question from its heading text: ``"Q3 · The slip in eq 11"``.

    Parameters
    ----------
    heading : str
        A heading's text, without its ``#`` marks.

    Returns
    -------
    label : str
        ``"Q<n> · <topic>"`` for a numbered heading (``3. topic``, ``Q3: topic``,
        ``Q3 · topic``), else the heading itself; the points in brackets are
        left out in both cases.

    Examples
    --------
    >>> from labkit.grading.headings import question_label
    >>> question_label("3. The slip in eq 11 (2 points)")
    'Q3 · The slip in eq 11'
    >>> question_label("Q1 (2 points) · eq 4")
    'Q1 · eq 4'
    >>> question_label("Q7 · Reflection (2 points, graded by hand)")
    'Q7 · Reflection'
    >>> question_label("Reflection (2 points)")
    'Reflection'
    """
    text = " ".join(_POINTS.sub("", heading).split())
    m = _NUMBERED.match(text) or _Q.match(text)
    if m:
        topic = m.group(2).strip(" ·:-–—")
        return f"Q{m.group(1)} · {topic}" if topic else f"Q{m.group(1)}"
    return text or heading.strip()


def _levelled(source):
    """``(level, text)`` of each ATX heading of a markdown cell, code fences skipped."""
    fenced, out = False, []
    for line in source.split("\n"):
        if _FENCE.match(line):
            fenced = not fenced
            continue
        m = None if fenced else _LEVEL.match(line)
        if m:
            texts = list(_headings(line))
            if texts:
                out.append((len(m.group(1)), texts[0]))
    return out


def question_headings(cells):
    """The question heading each cell belongs to (``None`` before the first one).

    Parameters
    ----------
    cells : list of nbformat.NotebookNode
        A lab's cells (solution or exercise).

    Returns
    -------
    headings : list of str or None
        One per cell: the text of the last question-level heading above it
        (its own, for a heading cell), or of the last heading of any level
        where the lab has no headings below its title; ``None`` where there
        is none. Headings in answer cells (a student's own text) are skipped.

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell, new_markdown_cell
    >>> from labkit.grading.headings import question_headings, question_label
    >>> cells = [new_markdown_cell("# Lab 01"), new_code_cell("import numpy as np"),
    ...          new_markdown_cell("## 1. Rotations (2 points)"), new_code_cell("R = 1"),
    ...          new_markdown_cell("### See it in 3-D"), new_code_cell("show(R)")]
    >>> [h and question_label(h) for h in question_headings(cells)]
    [None, None, 'Q1 · Rotations', 'Q1 · Rotations', 'Q1 · Rotations', 'Q1 · Rotations']
    """
    found = [[] if c.cell_type != "markdown" or core.is_solution(c) else _levelled(c.source) for c in cells]
    levels = [lvl for hs in found for lvl, _ in hs]
    title = min(levels) if levels and levels.count(min(levels)) == 1 and found and levels[0] == min(levels) \
        else None
    below = [lvl for lvl in levels if lvl != title]
    qlevel = min(below) if below else None
    out, last = [], None
    for hs in found:
        for lvl, text in hs:
            if qlevel is None or lvl <= qlevel and lvl != title:
                last = text
        out.append(last)
    return out
