"""Hand grades that survive a regrade: each tied to the hash of the answer it graded.

nbgrader never overwrites a manual grade. labkit keeps the same promise
across a rerun of ``labkit grade`` (``--force`` too, and a changed
submission too):

- when a submission is graded, each hand-graded question's entry records
  ``answer_sha256``: the SHA-256 of the answer as graded (:func:`answer_sha256`:
  the UTF-8 source of the answer cell the graded notebook ran, picked from
  the submission as :func:`labkit.grading.lab.build_graded` picks it; for a
  task, which is graded from the whole notebook, the hash of every answer
  cell);
- ``labkit grade manual-merge`` keeps that hash in the entry it marks
  ``"graded by hand"``;
- when the submission is graded again, :func:`keep_hand_grades` compares the
  old record with the new one, question by question. A hand grade whose
  answer hash is unchanged is kept as it was (points, comment); any other is
  dropped, the question waits for a person again, and the drop is named: in
  the submission's ``notes`` (so in its feedback page), in the table's
  ``hand_grades`` (``{"kept": n, "dropped": [...]}`` of the last run) and
  in what ``labkit grade`` prints.

A hand grade is dropped when its answer changed, when the answer is back
to the untouched stub, when the submission can no longer be graded
(refused, invalid, not of this lab), when the question is no longer graded
by hand or is worth other points (a new version of the solution), and when
the table records no hash for it (a table graded by a labkit older than
this rule). The record's ``score`` and ``needs_manual`` are recomputed
(:func:`recount`), so the CSV written from the table agrees with it.
"""

import hashlib

__all__ = ["PENDING", "GRADED_BY_HAND", "answer_sha256", "recount", "keep_hand_grades", "describe_drop"]

PENDING = "needs manual grading"
GRADED_BY_HAND = "graded by hand"


def _gid(cell):
    return cell.get("metadata", {}).get("nbgrader", {}).get("grade_id")


def _is_answer(cell):
    return bool(cell.get("metadata", {}).get("nbgrader", {}).get("solution"))


def answer_sha256(nb, grade_id):
    """SHA-256 (hex) of the answer a hand grade of ``grade_id`` grades, in the notebook that ran.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The graded notebook (:func:`labkit.grading.lab.build_graded`):
        the solution's cells with the student's answer cells.
    grade_id : str
        A hand-graded question: an answer cell (its source is hashed) or a
        task (graded from the whole notebook: every answer cell, with its
        grade_id, is hashed).

    Returns
    -------
    digest : str
        64 hex digits.

    Examples
    --------
    >>> import hashlib
    >>> from nbformat.v4 import new_markdown_cell, new_notebook
    >>> from labkit.grading.handgrades import answer_sha256
    >>> nb = new_notebook(cells=[new_markdown_cell("Because 2x is linear.", metadata={"nbgrader": {
    ...     "grade_id": "why", "solution": True, "grade": True, "points": 1, "schema_version": 3}})])
    >>> answer_sha256(nb, "why") == hashlib.sha256("Because 2x is linear.".encode()).hexdigest()
    True
    """
    for cell in nb.cells:
        if _gid(cell) == grade_id and _is_answer(cell):
            return hashlib.sha256(cell.source.encode("utf-8")).hexdigest()
    h = hashlib.sha256(b"labkit task\0")
    for cell in nb.cells:
        if _is_answer(cell):
            h.update(str(_gid(cell)).encode("utf-8") + b"\0" + cell.source.encode("utf-8") + b"\0")
    return h.hexdigest()


def recount(rec):
    """Recompute a record's ``score`` and ``needs_manual`` from its ``questions`` (in place).

    Parameters
    ----------
    rec : dict
        A submission's record in the grade table.

    Returns
    -------
    rec : dict
        The same record.

    Examples
    --------
    >>> from labkit.grading.handgrades import recount
    >>> rec = {"score": 0.0, "needs_manual": ["why"], "questions": {
    ...     "q1-tests": {"score": 2.0, "status": "passed"}, "why": {"score": 1.5, "status": "graded by hand"}}}
    >>> recount(rec)["score"], rec["needs_manual"]
    (3.5, [])
    """
    qs = rec.get("questions", {})
    rec["score"] = sum(float(e["score"]) for e in qs.values())
    rec["needs_manual"] = [g for g, e in qs.items() if e.get("status") == PENDING]
    return rec


def _why_dropped(old_entry, new_rec, new_entry):
    if new_rec.get("status") != "graded":
        return f"the submission could not be graded this time ({new_rec.get('status')})"
    if new_entry is None:
        return "it is no longer a question of the lab"
    if new_entry.get("status") == "unanswered":
        return "the answer is the untouched stub now"
    if new_entry.get("status") != PENDING:
        return "it is no longer graded by hand"
    if float(new_entry["max"]) != float(old_entry["max"]):
        return f"the question is worth {float(new_entry['max']):g} points now, {float(old_entry['max']):g} before"
    if not old_entry.get("answer_sha256"):
        return "the grade table records no hash of the answer it graded (graded by an older labkit)"
    if old_entry["answer_sha256"] != new_entry.get("answer_sha256"):
        return "the answer changed since it was graded"
    return None


def keep_hand_grades(old, new):
    """Carry the hand grades of ``old`` (a submission's last record) into ``new`` (its regrade).

    A hand grade is kept when the answer it graded is unchanged (the same
    ``answer_sha256``); any other is dropped and a note added to ``new``
    (see the module docstring). ``new`` is changed in place and recounted.

    Parameters
    ----------
    old : dict or None
        The student's record before this run (None: nothing to keep).
    new : dict
        The record this run made.

    Returns
    -------
    kept : list of str
        The grade_ids whose hand grade was kept.
    dropped : list of dict
        ``{"student", "grade_id", "points", "max", "comment", "why"}`` for
        each hand grade dropped.

    Examples
    --------
    >>> from labkit.grading.handgrades import describe_drop, keep_hand_grades
    >>> def rec(status, digest, score=0.0):
    ...     return {"student": "alice", "status": "graded", "notes": [], "questions": {"why": {
    ...         "score": score, "max": 2.0, "status": status, "message": "", "answer_sha256": digest}}}
    >>> old = rec("graded by hand", "aa11", score=1.5)
    >>> old["questions"]["why"]["comment"] = "say why"
    >>> new = rec("needs manual grading", "aa11")
    >>> keep_hand_grades(old, new), new["score"], new["needs_manual"]
    ((['why'], []), 1.5, [])
    >>> new = rec("needs manual grading", "bb22")        # the answer changed: a person grades it again
    >>> kept, dropped = keep_hand_grades(old, new)
    >>> kept, new["score"], new["needs_manual"]
    ([], 0.0, ['why'])
    >>> print(describe_drop(dropped[0]))
    alice: the hand grade of 'why' (1.5 of 2 points) was dropped: the answer changed since it was graded
    """
    kept, dropped = [], []
    if not old:
        return kept, dropped
    new_qs = new.setdefault("questions", {})
    for gid, entry in old.get("questions", {}).items():
        if entry.get("status") != GRADED_BY_HAND:
            continue
        target = new_qs.get(gid)
        why = _why_dropped(entry, new, target)
        if why is None:
            target.update(score=float(entry["score"]), status=GRADED_BY_HAND,
                          message=entry.get("message") or GRADED_BY_HAND, comment=entry.get("comment", ""))
            kept.append(gid)
            continue
        drop = {"student": new.get("student", old.get("student")), "grade_id": gid, "points": float(entry["score"]),
                "max": float(entry["max"]), "comment": entry.get("comment", ""), "why": why}
        dropped.append(drop)
        new["notes"] = list(new.get("notes", [])) + [
            describe_drop(drop, student=False) + "; it waits for a person again"]
    recount(new)
    return kept, dropped


def describe_drop(drop, student=True):
    """One sentence naming a dropped hand grade (from :func:`keep_hand_grades`).

    Parameters
    ----------
    drop : dict
        One item of ``keep_hand_grades(...)[1]``.
    student : bool
        Begin with the student id (as ``labkit grade`` prints it).

    Returns
    -------
    text : str

    Examples
    --------
    >>> from labkit.grading.handgrades import describe_drop
    >>> drop = {"student": "bob", "grade_id": "why", "points": 2.0, "max": 2.0, "comment": "",
    ...         "why": "the answer changed since it was graded"}
    >>> describe_drop(drop, student=False)
    "the hand grade of 'why' (2 of 2 points) was dropped: the answer changed since it was graded"
    """
    text = (f"the hand grade of {drop['grade_id']!r} ({drop['points']:g} of {drop['max']:g} points) "
            f"was dropped: {drop['why']}")
    return f"{drop['student']}: {text}" if student else text
