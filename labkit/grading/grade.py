"""Autograding (``labkit grade``): restore the tests, run, score.

A submission is never run as the student left it. The notebook that runs is
built from the *solution* (:func:`build_graded`):

- the solution's cells, in the solution's order, with the solution's
  metadata;
- every answer cell (``solution=True``) takes its source from the student's
  cell with the same ``grade_id``; a missing one keeps the exercise stub (so
  its tests fail) and the reason is recorded; if the student duplicated it,
  the last copy that differs from the stub is used;
- every other cell, test cells with their hidden tests included, comes from
  the solution, whatever the student did to it (edited, deleted, moved,
  duplicated, metadata changed); cells the student added are dropped, so no
  code outside the answer cells runs.

nbgrader's ``OverwriteCells`` instead keeps the student's notebook and
overwrites the source of its locked cells; a deleted test cell is then not
graded at all unless ``add_missing_cells`` is on. Rebuilding from the solution
is simpler and leaves nothing to the student but the answers.

Scoring follows nbgrader's ``utils.determine_grade``:

- a test cell scores its points if it runs without an error; if its last
  output is an ``execute_result`` that reads as a number in ``[0, points]``
  that number is the (partial) score;
- answer cells with points (``grade`` and ``solution``) and task cells are
  graded by a person: 0 here, and listed as "needs manual grading" unless the
  answer is still the untouched stub (then 0 with no manual grading, as
  nbgrader does when the checksum is unchanged). Their entries record the
  hash of the answer (``answer_sha256``); a regrade keeps each hand grade
  whose answer is unchanged and names each one it drops
  (:mod:`labkit.grading.handgrades`).

One difference: nbgrader also gives 0 to a test cell that wrote to stderr
(a warning, say); labkit only looks at errors.
"""

import asyncio
import copy
import hashlib
import json
import os
import signal
import time
from dataclasses import dataclass
from importlib import metadata

from labkit.errors import GradingError, NotebookError
from labkit.grading import autotest
from labkit.grading import core
from labkit.grading import notebook as nbk
from labkit.grading import results as res
from labkit.grading import submissions as subm
from labkit.grading.assign import exercise_cell, exercise_cells
from labkit.grading.core import BEGIN_HIDDEN, END_HIDDEN, region_texts
from labkit.grading.execute import KernelPool, Limits, cap
from labkit.grading.feedback import write_feedback
from labkit.grading.handgrades import answer_sha256, keep_hand_grades
from labkit.grading.checked import CheckerKernels, run_checked
from labkit.grading.runner import run_graded
from labkit.grading.rules import check_lab
from labkit.grading.scopes import plan as checker_plan
from labkit.grading.sandbox import data_files, find_sandbox

__all__ = ["Question", "Lab", "build_graded", "score_notebook",
           "grade", "grade_async"]


@dataclass
class Question:
    """A graded cell of the lab: ``kind`` is ``"auto"`` (a test) or ``"manual"``."""

    grade_id: str
    kind: str
    points: float
    cell: int
    answer: str = None  # grade_id of the answer cell this test follows

    def as_dict(self):
        return {"grade_id": self.grade_id, "kind": self.kind, "points": self.points, "answer": self.answer}


class Lab:
    """A solution notebook, ready to grade against.

    Parameters
    ----------
    path : str or path-like
        The solution notebook (``solutions/labNN_topic.ipynb``); its folder
        holds the lab's data files, copied for every kernel.

    Attributes
    ----------
    name : str
        The file's stem.
    questions : list of Question
        One per graded cell, in notebook order.
    max_score, manual_max : float
        All the points, and those a person grades.
    stubs : dict of str to str
        The exercise source of each answer cell, by grade_id.
    sha256 : str
        Of the file.

    Raises
    ------
    NotebookError
        If the file cannot be read, or has a format problem (the message
        lists every one, as :func:`labkit.grading.rules.check_lab`; labkit's
        own authoring rules only warn), or the solution fails where an
        ``### AUTOTEST`` value is computed (such a lab runs its solution once
        here, :func:`labkit.grading.autotest.instantiate`).

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook
    >>> from labkit.grading import Lab, write_notebook
    >>> ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}
    >>> nb = new_notebook(metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
    >>> nb.cells = [
    ...     new_code_cell("def double(x):\\n    ### BEGIN SOLUTION\\n    return 2 * x\\n    ### END SOLUTION",
    ...                   metadata=ng("double", solution=True)),
    ...     new_code_cell("assert double(3) == 6", metadata=ng("double-test", grade=True, points=2)),
    ...     new_markdown_cell("Why is doubling linear?", metadata=ng("why-prompt", locked=True)),
    ...     new_markdown_cell("Because ...", metadata=ng("why", grade=True, solution=True, points=1))]
    >>> write_notebook(nb, "lab01.ipynb")
    >>> lab = Lab("lab01.ipynb")
    >>> lab.name, lab.max_score, lab.manual_max
    ('lab01', 3.0, 1.0)
    >>> [(q.grade_id, q.kind, q.points, q.answer) for q in lab.questions]
    [('double-test', 'auto', 2.0, 'double'), ('why', 'manual', 1.0, None)]
    """

    def __init__(self, path):
        self.path = os.fspath(path)
        self.name = os.path.splitext(os.path.basename(self.path))[0]
        self.data_dir = os.path.dirname(os.path.abspath(self.path))
        try:
            with open(self.path, "rb") as f:
                self.sha256 = hashlib.sha256(f.read()).hexdigest()
        except OSError as exc:
            raise NotebookError(f"{self.path}: cannot read the solution: {exc.strerror}") from None
        self.nb = nbk.read_notebook(self.path)
        check_lab(self.nb, self.path, "grade")  # format problems stop here; authoring rules only warn
        # AUTOTEST directives become the checks assign wrote (hidden ones too), from a run of the solution
        self.autotests = None
        if autotest.needs_instantiating(self.nb):
            self.nb = autotest.instantiate(self.nb, self.path)
            self.autotests = hashlib.sha256("\0".join(c.source for c in self.nb.cells if core.is_test(c)).encode()
                                            ).hexdigest()
        self.stubs = {}   # answer grade_id -> exercise source
        self.bare_stubs = {}  # answer grade_id -> nbgrader's stub (its own release, labkit assign --as-nbgrader)
        self.exercise_sources = {}  # grade_id -> exercise source, every nbgrader cell
        self.questions = []
        answer = None
        student = exercise_cells(self.nb)  # as assign writes them (stubs naming their question)
        for i, cell in enumerate(self.nb.cells):
            gid = core.grade_id(cell)
            if not gid:
                continue
            self.exercise_sources[gid] = student[i].source
            if core.is_solution(cell):
                self.stubs[gid] = self.exercise_sources[gid]
                self.bare_stubs[gid] = exercise_cell(cell).source
                answer = gid
            if core.is_grade(cell) or core.is_task(cell):
                manual = core.is_solution(cell) or core.is_task(cell) or cell.cell_type != "code"
                self.questions.append(Question(gid, "manual" if manual else "auto", core.points(cell), i,
                                               None if core.is_solution(cell) else answer))
        self.max_score = sum(q.points for q in self.questions)
        self.manual_max = sum(q.points for q in self.questions if q.kind == "manual")
        # tests run in a checker kernel unless the lab asks for the old single-kernel mode
        self.checked = (self.nb.metadata.get("labkit", {}) or {}).get("checker", True) is not False
        self.plan = checker_plan(self.nb.cells, _kind) if self.checked else None
        self.hidden_lines = sorted({line.strip() for cell in self.nb.cells if core.is_test(cell)
                                    for text in region_texts(cell.source, BEGIN_HIDDEN, END_HIDDEN)
                                    for line in text.split("\n") if len(line.strip()) >= 6},
                                   key=len, reverse=True)

    def redact(self, text):
        """``text`` with every line of the hidden tests' source replaced by ``[hidden test]``.

        An answer can raise an error that quotes its caller (``inspect.stack()``,
        ``traceback.format_stack()``); the feedback and grade table show messages,
        never hidden-test code.
        """
        for line in self.hidden_lines:
            if line in text:
                text = text.replace(line, "[hidden test]")
        return text


def _kind(cell):
    """What a solution cell is to the checker: ``"answer"``, ``"test"`` or ``"lab"``."""
    if core.is_solution(cell):
        return "answer"
    if core.is_test(cell):
        # a test that hands live objects to an answer (a robot it then inspects) runs beside it
        return "student-test" if (cell.metadata.get("labkit", {}) or {}).get("checker") is False else "test"
    return "lab"


def build_graded(lab, student_nb):
    """The notebook to run for a submission, and notes on what was restored.

    The solution's cells in the solution's order; only the answer cells take
    the student's source (see the module docstring).

    Parameters
    ----------
    lab : Lab
        The solution.
    student_nb : nbformat.NotebookNode
        The submission (as :func:`labkit.grading.submissions.parse_submission` returns it).

    Returns
    -------
    nb : NotebookNode or None
        ``None`` if the submission has no grade_id in common with the lab.
    notes : list of str
        What was restored or chosen (deleted, changed or duplicated cells),
        one sentence each, for the grade table and the feedback.
    missing : set of str
        Answer cells absent from the submission.

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> from labkit.grading import build_graded, Lab, make_exercise, write_notebook
    >>> ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}
    >>> nb = new_notebook(metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
    >>> nb.cells = [
    ...     new_code_cell("def double(x):\\n    ### BEGIN SOLUTION\\n    return 2 * x\\n    ### END SOLUTION",
    ...                   metadata=ng("double", solution=True)),
    ...     new_code_cell("assert double(3) == 6\\n### BEGIN HIDDEN TESTS\\nassert double(-1) == -2\\n"
    ...                   "### END HIDDEN TESTS", metadata=ng("double-test", grade=True, points=2))]
    >>> write_notebook(nb, "lab01.ipynb")
    >>> lab = Lab("lab01.ipynb")
    >>> student = make_exercise(nb)
    >>> student.cells[0].source = "def double(x):\\n    return x + x"
    >>> del student.cells[1]                     # the student deleted the test cell
    >>> graded, notes, missing = build_graded(lab, student)
    >>> print(graded.cells[0].source)
    def double(x):
        return x + x
    >>> print(graded.cells[1].source)            # restored, hidden tests included
    assert double(3) == 6
    ### BEGIN HIDDEN TESTS
    assert double(-1) == -2
    ### END HIDDEN TESTS
    >>> notes, missing
    (["cell 'double-test' was deleted from the submission; it was restored"], set())
    """
    by_id = {}
    for cell in student_nb.cells:
        gid = core.grade_id(cell)
        if isinstance(gid, str):
            by_id.setdefault(gid, []).append(cell)
    if not set(by_id) & set(lab.exercise_sources):
        return None, [], set()
    nb = copy.deepcopy(lab.nb)
    notes, missing = [], set()
    for cell in nb.cells:
        gid = core.grade_id(cell)
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
        if not gid:
            continue
        theirs = by_id.get(gid, [])
        if core.is_solution(cell):
            if not theirs:
                cell.source = lab.stubs[gid]
                missing.add(gid)
                notes.append(f"answer cell {gid!r} is missing from the submission; the empty stub was graded")
                continue
            answered = [c for c in theirs if c.source not in (lab.stubs[gid], lab.bare_stubs[gid])]
            cell.source = (answered or theirs)[-1].source
            if cell.source == lab.bare_stubs[gid]:  # untouched, from nbgrader's release of the lab
                cell.source = lab.stubs[gid]
            if len(theirs) > 1:
                notes.append(f"answer cell {gid!r} appears {len(theirs)} times; the last answered copy was graded")
        elif core.is_test(cell) or core.is_locked(cell):
            if not theirs:
                notes.append(f"cell {gid!r} was deleted from the submission; it was restored")
            elif any(c.source != lab.exercise_sources[gid] for c in theirs):
                notes.append(f"cell {gid!r} was changed in the submission; the original was used")
            elif len(theirs) > 1:
                notes.append(f"cell {gid!r} appears {len(theirs)} times; it was run once")
    return nb, notes, missing


def _partial(outputs, max_points):
    """nbgrader's ``get_partial_grade``: a numeric ``execute_result`` in [0, max] is the score."""
    for out in outputs:
        if out.get("output_type") == "execute_result":
            text = out.get("data", {}).get("text/plain", "")
            if isinstance(text, list):
                if len(text) != 1:
                    return max_points
                text = text[0]
            try:
                value = float(text)
            except (TypeError, ValueError):
                return max_points
            return min(value, max_points) if value >= 0 else max_points
    return max_points


def score_notebook(lab, nb, cell_results, missing=()):
    """Per-question scores of the notebook that ran.

    Parameters
    ----------
    lab : Lab
        The solution.
    nb : nbformat.NotebookNode
        The notebook that ran (from :func:`build_graded`).
    cell_results : dict
        ``{cell index: CellResult}``, as :func:`labkit.grading.runner.run_graded` returns.
    missing : collection of str, optional
        Answer cells absent from the submission (from :func:`build_graded`);
        their tests' messages say so.

    Returns
    -------
    scores : dict
        ``{grade_id: {"score": float, "max": float, "status": str, "message": str}}``,
        one entry per question of the lab; ``status`` is ``passed``, ``partial``, ``failed``,
        ``needs manual grading`` or ``unanswered``. A test scores its points if its cell ran
        without an error, or the number it displayed (nbgrader's partial credit); a manually
        graded answer scores 0 until a person grades it.

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook
    >>> from labkit.grading import build_graded, Lab, make_exercise, score_notebook, write_notebook
    >>> from labkit.grading.execute import CellResult
    >>> ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}
    >>> nb = new_notebook(metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
    >>> nb.cells = [
    ...     new_code_cell("def double(x):\\n    ### BEGIN SOLUTION\\n    return 2 * x\\n    ### END SOLUTION",
    ...                   metadata=ng("double", solution=True)),
    ...     new_code_cell("assert double(3) == 6", metadata=ng("double-test", grade=True, points=2)),
    ...     new_markdown_cell("Why is doubling linear?", metadata=ng("why-prompt", locked=True)),
    ...     new_markdown_cell("Because ...", metadata=ng("why", grade=True, solution=True, points=1))]
    >>> write_notebook(nb, "lab01.ipynb")
    >>> lab = Lab("lab01.ipynb")
    >>> graded, notes, missing = build_graded(lab, make_exercise(nb))
    >>> ran = {0: CellResult(0, "error", ename="NotImplementedError"),
    ...        1: CellResult(1, "error", ename="NameError", evalue="name 'double' is not defined",
    ...                      message="NameError: name 'double' is not defined")}
    >>> for gid, entry in score_notebook(lab, graded, ran, missing).items():
    ...     print(gid, entry["score"], "of", entry["max"], entry["status"], "-", entry["message"])
    double-test 0.0 of 2.0 failed - NameError: name 'double' is not defined
    why 0.0 of 1.0 unanswered - the answer is still the stub
    >>> ran[1] = CellResult(1, "ok")
    >>> score_notebook(lab, graded, ran)["double-test"]["status"]
    'passed'
    """
    scores = {}
    answer_cells = {core.grade_id(c): i for i, c in enumerate(nb.cells) if core.is_solution(c)}
    for q in lab.questions:
        cell = nb.cells[q.cell]
        entry = {"score": 0.0, "max": q.points, "status": "failed", "message": ""}
        if q.kind == "manual":
            if q.grade_id in missing or (q.grade_id in lab.stubs and cell.source == lab.stubs[q.grade_id]):
                entry.update(status="unanswered", message="the answer is still the stub")
            else:
                entry.update(status="needs manual grading", message=f"graded by a person (up to {q.points:g} points)")
            entry["answer_sha256"] = answer_sha256(nb, q.grade_id)  # what a hand grade of it is tied to
        else:
            r = cell_results.get(q.cell)
            if r is not None and r.ok:
                got = _partial(r.outputs, q.points)
                entry.update(score=got, status="passed" if got == q.points else "partial")
            else:
                msg = r.message if r is not None else "not run"
                if r is not None and r.status == "error" and not r.evalue:
                    msg = {"AssertionError": "AssertionError (a check failed; it has no message)",
                           "NotImplementedError": "NotImplementedError (is the answer still the stub?)"}.get(
                        r.ename, r.ename)
                if q.answer in missing:
                    msg += f" (answer cell {q.answer!r} is missing from the submission)"
                elif q.answer in answer_cells:
                    a = cell_results.get(answer_cells[q.answer])
                    if a is not None and a.status in ("timeout", "dead", "output-limit"):
                        msg += f" (answer cell {q.answer!r}: {a.message})"
                entry["message"] = msg
        scores[q.grade_id] = entry
    return scores


def _record(lab, sid, path, sha, status, questions, notes, **extra):
    questions = questions or {q.grade_id: {"score": 0.0, "max": q.points, "status": "failed",
                                           "message": notes[0] if notes else ""} for q in lab.questions}
    rec = {
        "student": sid, "path": os.path.abspath(os.fspath(path)), "sha256": sha, "status": status,
        "score": sum(e["score"] for e in questions.values()),
        "max_score": lab.max_score, "manual_max": lab.manual_max,
        "needs_manual": [g for g, e in questions.items() if e["status"] == "needs manual grading"],
        "questions": questions, "notes": notes,
    }
    rec.update(extra)
    return rec


def data_files_hash(lab, exclude=()):
    """SHA-256 over the lab's data files (names and contents), the ones :func:`copy_data_files` copies."""
    h = hashlib.sha256()
    for path, rel, _ in data_files(lab.data_dir, exclude):
        h.update(rel.encode() + b"\0")
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    return h.hexdigest()


def _submission_hash(lab, data, limits, context):
    """What a cached grade depends on: solution, limits, labkit, data files, sandbox, the submission."""
    h = hashlib.sha256()
    h.update(lab.sha256.encode())
    h.update(json.dumps(limits.key() + [context]).encode())
    h.update(data if data is not None else b"<unreadable>")
    return h.hexdigest()


def _clean_message(lab, text):
    return cap(lab.redact(str(text)))


async def _grade_one(lab, item, pool, limits, guard=True, should_stop=None, checked=True, kept=None):
    """Grade one prepared submission; returns its record."""
    sid, path, sha, nb, notes, missing = item
    t0 = time.perf_counter()
    if checked and lab.plan is not None:
        cell_results, info = await run_checked(pool, nb, lab.plan, limits, guard=guard, should_stop=should_stop,
                                               kept=kept)
        notes = notes + [_clean_message(lab, n) for n in info["checker_notes"]]
    else:
        cell_results, info = await run_graded(pool, nb, limits, guard=guard, should_stop=should_stop)
    t_run = time.perf_counter()
    for r in cell_results.values():
        r.message, r.evalue = _clean_message(lab, r.message), _clean_message(lab, r.evalue)
    answers = {}
    for i, cell in enumerate(nb.cells):
        r = cell_results.get(i)
        if core.is_solution(cell) and r is not None and not r.ok:
            answers[core.grade_id(cell)] = r.message
            notes = notes + [f"answer cell {core.grade_id(cell)!r}: {r.message}"]
    for i, cell in enumerate(nb.cells):  # the lab's own cells should never fail: the grading environment does
        r = cell_results.get(i)
        if r is not None and r.status == "error" and not core.is_solution(cell) and not core.is_test(cell):
            notes = notes + [f"the lab's own cell {core.cell_number(i)} ({core.grade_id(cell) or 'no grade_id'}) failed: {r.message} "
                             "(is every package the lab needs installed where labkit grade runs?)"]
    if info["restarts"]:
        notes = notes + [f"the kernel was lost {info['restarts']} time(s); each time a fresh one re-ran the "
                         "earlier cells and grading went on"]
    scores = score_notebook(lab, nb, cell_results, missing)
    extra = {}
    if info["integrity"]:
        extra["integrity"] = "integrity: " + _clean_message(lab, info["integrity"])
        notes = notes + [extra["integrity"] + " (test cells from then on earned nothing; "
                         "an instructor should look at this submission)"]
    return _record(lab, sid, path, sha, "graded", scores, notes, answers=answers, restarts=info["restarts"],
                   timing={"kernel_start": info["kernel_start"],
                           "cells": sum(r.seconds for r in cell_results.values()), "total": t_run - t0},
                   **extra)


def _prepare(lab, sub, sha):
    """Parse and check one submission; returns ``(item or None, record or None)``."""
    if sub.problem:
        return None, _record(lab, sub.student, sub.path, sha, "refused", None, [_clean_message(lab, sub.problem)])
    try:
        student, parse_notes = subm.parse_submission(sub.data, sub.path)
        nb, notes, missing = build_graded(lab, student)
    except NotebookError as exc:
        return None, _record(lab, sub.student, sub.path, sha, "invalid", None, [_clean_message(lab, exc)])
    except Exception as exc:  # noqa: BLE001  one odd file must never stop the class
        return None, _record(lab, sub.student, sub.path, sha, "invalid", None,
                             [_clean_message(lab, f"{sub.path}: cannot be read as a notebook "
                                                  f"({type(exc).__name__}: {exc})")])
    if nb is None:
        msg = (f"{sub.path}: not a submission of {lab.name} (no grade_id in common with the solution; "
               f"expected ids such as {', '.join(list(lab.exercise_sources)[:4])})")
        return None, _record(lab, sub.student, sub.path, sha, "wrong lab", None, [msg])
    return (sub.student, sub.path, sha, nb, parse_notes + notes, missing), None


class Interrupted(GradingError):
    """Grading was stopped (Ctrl-C, SIGTERM); what was finished is saved, nothing in flight is."""


async def grade_async(lab, subs, table, limits, jobs=1, force=False, on_record=None, progress=None,
                      sandbox=None, exclude=(), context="", checker=True, previous=None):
    """Grade the :class:`~labkit.grading.submissions.Submission` list ``subs`` into ``table``.

    A record that replaces an older one (of ``table``, or of ``previous``: the
    table of an earlier version of the solution) keeps the older one's hand
    grades whose answers are unchanged (:func:`labkit.grading.handgrades.keep_hand_grades`);
    ``table["hand_grades"]`` says how many were kept and names each one dropped.
    """
    todo, skipped = [], 0
    for sub in subs:
        sha = _submission_hash(lab, sub.data, limits, context)
        old = table["submissions"].get(sub.student)
        if not force and old is not None and old.get("sha256") == sha and sub.problem is None:
            skipped += 1
            continue
        todo.append((sub, sha))
    if progress is not None:
        progress.reset(total=len(todo))
    hand = table["hand_grades"] = {"kept": 0, "dropped": []}

    def done(rec):
        kept, dropped = keep_hand_grades((previous or table)["submissions"].get(rec["student"]), rec)
        hand["kept"] += len(kept)
        hand["dropped"] += dropped
        table["submissions"][rec["student"]] = rec
        if on_record:
            on_record(rec)
        if progress is not None:
            progress.update(1)
    runnable = []
    for sub, sha in todo:
        item, rec = _prepare(lab, sub, sha)
        if rec is not None:
            done(rec)
        else:
            runnable.append(item)
    checked = checker and lab.plan is not None
    # a checked submission takes a fresh student kernel and a checker, which the next submission reuses
    needed = len(runnable) + (min(jobs, len(runnable)) if checked else 0)
    pool = KernelPool((2 if checked else 1) * jobs, limits, data_dir=lab.data_dir, needed=needed, sandbox=sandbox,
                      exclude=exclude)
    kept = CheckerKernels(limits) if checked else None
    stop = []
    loop = asyncio.get_running_loop()
    main = asyncio.current_task()

    def interrupt(signum):
        if not stop:
            stop.append(signal.Signals(signum).name)
            main.cancel()

    async def worker():
        while runnable and not stop:
            item = runnable.pop(0)
            rec = await _grade_one(lab, item, pool, limits, guard=True, should_stop=lambda: bool(stop),
                                   checked=checked, kept=kept)
            if not stop:  # a result finished while stopping could be cut short: never cache it
                done(rec)

    installed = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        try:
            loop.add_signal_handler(signum, interrupt, signum)
            installed.append(signum)
        except (NotImplementedError, RuntimeError, ValueError):
            pass
    try:
        await asyncio.gather(*(worker() for _ in range(max(1, min(jobs, len(runnable))))))
    except asyncio.CancelledError:
        if not stop:
            raise
    finally:
        for signum in installed:
            loop.remove_signal_handler(signum)
        await asyncio.shield(pool.close())
        if kept is not None:
            await asyncio.shield(kept.close())
    if stop:
        raise Interrupted(f"grading stopped by {stop[0]}: {len(table['submissions'])} graded submission(s) "
                          f"are saved; the {len(runnable)} not yet started and those in flight were not "
                          "graded (run the same command again to go on)")
    return {"graded": len(todo), "skipped": skipped}


def _version():
    """labkit's installed version (it keys the grade cache), without importing labkit's library."""
    try:
        return metadata.version("labkit-robotics")
    except metadata.PackageNotFoundError:  # run from a source tree that was never installed
        return "source"


def grade(solution, submissions, out=None, jobs=1, shard=None, force=False, limits=None,
          feedback=None, progress=False, sandbox=True, max_bytes=subm.MAX_BYTES, checker=True):
    """Grade submissions of one lab; the API behind ``labkit grade``.

    Parameters
    ----------
    solution : path
        The solution notebook (``solutions/labNN_topic.ipynb``).
    submissions : list of paths
        Notebooks, or folders of them (student ids: :mod:`labkit.grading.submissions`).
    out : path, optional
        ``grades.csv`` (or ``.json``); both files are written, side by side,
        atomically after every submission. A rerun skips submissions whose
        content (and the solution, its data files, labkit's version, the
        limits and the sandbox mode) are unchanged, unless ``force``. A table
        of another lab is never overwritten; one of an earlier version of this
        solution only with ``force``.
    jobs : int
        Kernels running at once.
    shard : (k, n), optional
        Grade only the k-th of n round-robin slices of the sorted paths.
    force : bool
        Regrade the given submissions even if unchanged (other rows are kept).
    limits : Limits, optional
    feedback : path, optional
        Folder for one HTML feedback file per student.
    progress : bool
        Show a tqdm bar (it switches itself off when stderr is not a terminal).
    sandbox : bool
        Run every kernel in the bubblewrap sandbox (:mod:`labkit.grading.sandbox`);
        without bubblewrap, grading refuses to start unless this is False.
    max_bytes : int
        Largest submission file read; bigger ones are refused.
    checker : bool
        Run the test cells in a checker kernel of their own
        (:mod:`labkit.grading.checker`), the default; False runs them in the
        student's kernel, as nbgrader does (``--no-checker``). A lab whose
        notebook metadata says ``"labkit": {"checker": false}`` always runs
        that way.

    Returns
    -------
    table : dict
        The grade table (see :mod:`labkit.grading.results`), with
        ``table["run"] = {"graded": n, "skipped": m}`` and
        ``table["hand_grades"] = {"kept": k, "dropped": [...]}``: the hand
        grades this run kept, and each one it dropped
        (:mod:`labkit.grading.handgrades`; also noted in that submission's
        record).
        ``table["processes"]`` says how a kernel's processes were bounded
        (:mod:`labkit.grading.processes`); ``table["warnings"]`` holds this
        run's warning when they were not (a sandbox that cannot bound them:
        the grader is root and no unprivileged uid works).

    Raises
    ------
    SandboxUnavailable
        If ``sandbox`` and bubblewrap is missing or cannot run here.
    Interrupted
        On SIGINT/SIGTERM: finished grades are saved, nothing in flight.
    """
    limits = limits or Limits()
    lab = Lab(solution)
    subs = subm.collect(submissions, lab.name, lab.path, max_bytes=max_bytes)
    if not subs:
        raise GradingError("no submissions to grade (only the solution itself was given)")
    if shard is not None:
        keep = set(res.shard([s.path for s in subs], *shard))
        subs = [s for s in subs if s.path in keep]
    csv_path = json_path = None
    if out is not None:
        csv_path, json_path = res.output_paths(out)
    exclude = [os.path.abspath(p) for p in submissions] + [p for p in (csv_path, json_path, feedback) if p]
    exclude = [os.path.abspath(p) for p in exclude]
    box = find_sandbox(hide=[os.path.abspath(lab.path)] + exclude) if sandbox else None
    mode = box.name if box is not None else "none (--no-sandbox)"
    checked = bool(checker) and lab.plan is not None
    context = (f"labkit {_version()}; data {data_files_hash(lab, exclude)}; sandbox {bool(box)}"
               + ("; checker" if checked else "") + (f"; autotests {lab.autotests}" if lab.autotests else ""))
    table = res.load_table(json_path, lab) if json_path else None
    previous = None
    if table is not None and table.get("solution_sha256") != lab.sha256:
        if not force:
            raise GradingError(f"{json_path} holds grades made with another version of {lab.path}; pass --force "
                               "to regrade every submission into it (its other rows are dropped), or choose "
                               "another --out")
        previous, table = table, None
    table = table or res.new_table(lab)
    table["sandbox"] = mode
    table["checker"] = checked
    # how a kernel's processes are bounded (labkit.grading.processes); said once per run when they are not
    table["processes"] = box.processes if box is not None else "not bounded (--no-sandbox)"
    table["warnings"] = [] if box is None or box.bounded else [f"a grading kernel's processes are {box.processes}"]

    def on_record(rec):
        rec["sandbox"] = mode
        if json_path:
            res.save_table(table, csv_path, json_path)
        if feedback:
            write_feedback(rec, feedback, lab.name, lab=lab)

    bar = None
    if progress:
        from tqdm.auto import tqdm  # lazy: tqdm (ml/grading extra)
        bar = tqdm(total=len(subs), unit="nb", desc=f"grading {lab.name}", disable=None)
    try:
        info = asyncio.run(grade_async(lab, subs, table, limits, jobs=jobs, force=force, on_record=on_record,
                                       progress=bar, sandbox=box, exclude=exclude, context=context,
                                       checker=checked,
                                       previous=previous))
    finally:
        if bar is not None:
            bar.close()
    if previous is not None:  # rows of the earlier solution's table not regraded now are dropped with it
        for sid, rec in sorted(previous["submissions"].items()):
            if sid not in table["submissions"]:
                table["hand_grades"]["dropped"] += [
                    {"student": sid, "grade_id": g, "points": float(e["score"]), "max": float(e["max"]),
                     "comment": e.get("comment", ""), "why": "its row was dropped with the table of the earlier "
                     "version of the solution (give this submission too to keep it)"}
                    for g, e in rec.get("questions", {}).items() if e.get("status") == "graded by hand"]
    if json_path:
        res.save_table(table, csv_path, json_path)
    table["run"] = info
    return table
