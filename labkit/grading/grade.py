"""Autograding (``labkit grade``): each submission's graded notebook run, scored and recorded.

What runs and how it is scored is :mod:`labkit.grading.lab`'s (:func:`~labkit.grading.lab.build_graded`,
:func:`~labkit.grading.lab.score_notebook`); this module runs the submissions (sandboxed kernels,
the checker, ``jobs`` at once), keeps the results table and the feedback, and regrades only what
changed.
"""

import asyncio
import hashlib
import json
import os
import signal
import time
from importlib import metadata

from labkit.errors import GradingError, NotebookError
from labkit.grading import core
from labkit.grading import results as res
from labkit.grading import submissions as subm
from labkit.grading.execute import KernelPool, Limits, cap
from labkit.grading.feedback import write_feedback
from labkit.grading.handgrades import keep_hand_grades
from labkit.grading.lab import Lab, build_graded, score_notebook
from labkit.grading.checked import CheckerKernels, run_checked
from labkit.grading.runner import run_graded
from labkit.grading.sandbox import data_files, find_sandbox

__all__ = ["grade", "grade_async"]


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
