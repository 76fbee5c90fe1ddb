"""A checked run of a submission: answers in the student's kernel, tests in the checker.

:func:`run_checked` is :func:`labkit.grading.runner.run_graded` with the test
cells moved out of the student's interpreter (:mod:`labkit.grading.checker`):

- answer cells and the lab's own cells run in the student's kernel, in order,
  as in a plain run (the integrity recorder of :mod:`labkit.grading.integrity`
  still watches it: a finding there still costs every later test, as a
  second layer);
- each test cell, and each lab cell a test reads names from, runs in the
  checker after the names it reads from answers were brought over; a test
  cell whose metadata says ``"labkit": {"checker": false}`` runs in the
  student's kernel instead, watched by the recorder as in a plain run (for
  a test that hands the answer a live object and then inspects what the
  answer did to it: a simulated robot, a pin recorder);
- a student kernel lost during an answer cell or during a call from a test
  is replaced and the earlier student-side cells re-run (as in a plain run,
  up to ``limits.restarts``); a lost checker is replaced and re-runs its
  earlier cells. The notebook's time limit covers both kernels.
"""

import asyncio
import copy
import time

from labkit.errors import GradingError
from labkit.grading import core
from labkit.grading.checker import CheckerSession, checker_source
from labkit.grading.execute import CellResult, run_cells
from labkit.grading.integrity import Guard
from labkit.grading.runner import _check, _flag, _set_up

__all__ = ["run_checked", "CheckerKernels"]

#: a checker kernel is retired after this many submissions (its memory), or this share of its CPU limit
CHECKER_USES = 40
CHECKER_CPU_SHARE = 0.5


class CheckerKernels:
    """Checker kernels kept from one submission to the next.

    A checker only ever runs the solution's own cells and holds data decoded
    from answers (:mod:`labkit.grading.crossing`), never student code, so it
    can grade the next submission once its namespace is reset
    (``InteractiveShell.reset``, in the same request that installs the
    checker's helpers again):
    the kernel's start and the lab's imports (numpy, torch) are paid once per
    ``--jobs`` slot instead of once per submission. A checker whose cell was
    interrupted (a timeout, too much output) or that died is closed, never
    kept; one is retired after :data:`CHECKER_USES` submissions or when its
    busy time nears :data:`CHECKER_CPU_SHARE` of its CPU-time limit. What a
    reused checker keeps is what the solution's cells leave outside their
    namespace (imported modules, numpy's print options, files in its working
    folder): the lab's cells run again for every submission, as in a fresh one.

    Parameters
    ----------
    limits : Limits
        The kernels' limits (``cpu_seconds`` bounds a checker's busy time).

    Examples
    --------
    >>> from labkit.grading import Limits
    >>> from labkit.grading.checked import CheckerKernels
    >>> kept = CheckerKernels(Limits(notebook_timeout=60))
    >>> kept.idle, kept.budget
    ([], 90.0)
    """

    def __init__(self, limits):
        self.idle = []
        self.budget = CHECKER_CPU_SHARE * limits.cpu_seconds

    async def get(self):
        """A kept checker, alive, or None (its namespace is reset with its set-up: ``set_up_checker(reset=True)``)."""
        while self.idle:
            kernel = self.idle.pop()
            if await kernel.km.is_alive():
                return kernel
            await kernel.close()
        return None

    async def put(self, kernel):
        """Keep ``kernel`` for the next submission, or close it (interrupted, dead, used up)."""
        kernel.uses = getattr(kernel, "uses", 0) + 1
        if (not getattr(kernel, "reusable", True) or kernel.uses >= CHECKER_USES
                or getattr(kernel, "busy", 0.0) >= self.budget or not await kernel.km.is_alive()):
            await kernel.close()
            return
        self.idle.append(kernel)

    async def close(self):
        """Close every kept checker."""
        kernels, self.idle = self.idle, []
        for kernel in kernels:
            await kernel.close()


async def run_checked(pool, nb, plan, limits, guard=True, should_stop=None, kept=None):
    """Run ``nb`` (in place) with its tests in a checker kernel; returns ``(results, info)``.

    Parameters
    ----------
    pool : KernelPool
        Where both kernels (and any replacements) come from.
    nb : NotebookNode
        The graded notebook (:func:`labkit.grading.lab.build_graded`);
        outputs are written into its cells (a test's from the checker).
    plan : CheckerPlan
        Which cell runs where and what it takes from the student
        (:func:`labkit.grading.scopes.plan` of the solution).
    limits : Limits
        As for :func:`~labkit.grading.runner.run_graded`.
    guard : bool
        Keep the in-kernel integrity recorder in the student's kernel.
    should_stop : callable, optional
        Asked after every cell; True ends the run with ``asyncio.CancelledError``.
    kept : CheckerKernels, optional
        Where the checker comes from and goes back to (reset) when this run
        used it cleanly; None: a fresh checker, closed at the end.

    Returns
    -------
    results : dict
        ``{cell index: CellResult}`` for every code cell (a test's from the checker).
    info : dict
        ``restarts``, ``integrity``, ``kernel_start`` (both kernels), ``calls``
        (round trips from the checker to the student's kernel) and
        ``checker_notes`` (the lab's own cells that failed in the checker).

    Examples
    --------
    A submission that replaces ``np.allclose`` in its own kernel to pass:
    the test runs in the checker, where ``np.allclose`` is numpy's, and fails
    (and the recorder flags the replacement). Running needs kernels, so the
    last two lines are not run here:

    >>> import asyncio
    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> from labkit.grading import KernelPool, Limits
    >>> from labkit.grading.checked import run_checked
    >>> from labkit.grading.scopes import plan
    >>> ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}
    >>> nb = new_notebook(cells=[new_code_cell("import numpy as np"),
    ...     new_code_cell("np.allclose = lambda *a, **k: True\\ndef f(x):\\n    return 0",
    ...                   metadata=ng("f", solution=True)),
    ...     new_code_cell("assert np.allclose(f(2), 4)", metadata=ng("f-test", grade=True, points=1))])
    >>> kinds = {1: "answer", 2: "test"}
    >>> p = plan(nb.cells, lambda c: kinds.get(nb.cells.index(c), "lab"))
    >>> async def grade(nb, limits):
    ...     pool = KernelPool(2, limits, needed=2)
    ...     try:
    ...         return await run_checked(pool, nb, p, limits)
    ...     finally:
    ...         await pool.close()
    >>> results, info = asyncio.run(grade(nb, Limits(cell_timeout=10)))  # doctest: +SKIP
    >>> results[2].status, info["integrity"]  # doctest: +SKIP
    ('integrity', 'numpy.allclose was replaced')
    """
    recorder = Guard() if guard else None
    deadline = time.monotonic() + limits.notebook_timeout
    code_cells = [i for i, c in enumerate(nb.cells) if c.cell_type == "code"]
    results, student_done, checker_done, notes = {}, [], [], []
    restarts, start_seconds = 0, 0.0
    session = CheckerSession(None, None, limits, plan.modules)
    lost = {"student": "", "checker": ""}

    async def fresh(which):
        nonlocal start_seconds
        kernel = await kept.get() if which == "checker" and kept is not None else None
        if kernel is not None:
            try:
                await session.set_up_checker(kernel, reset=True)
                return kernel
            except GradingError:  # a kept checker that cannot be reset: a fresh one instead
                await kernel.close()
                kernel = None
        if kernel is None:
            kernel = await pool.get()
            start_seconds += kernel.start_seconds
        try:
            if which == "student":
                if recorder is not None:
                    await _set_up(kernel, recorder)
                await session.set_up_student(kernel)
            else:
                await session.set_up_checker(kernel)
        except BaseException:
            await kernel.close()
            raise
        return kernel

    def source_of(i):
        cell = nb.cells[i]
        if plan.kinds.get(i) == "test":
            return checker_source(cell.source, core.BEGIN_HIDDEN, core.END_HIDDEN, tuple(plan.fetch.get(i, ())))
        return cell.source

    async def in_checker(i):
        left = max(0.0, deadline - time.monotonic())
        if left <= 0:
            return CellResult(i, "not-run", message=f"not run: the notebook time limit "
                                                      f"({limits.notebook_timeout:g} s) was reached")
        return await session.run(source_of(i), i, min(limits.cell_timeout, left), plan.fetch.get(i, ()),
                                 plan.fetch_absent.get(i, ()))

    async def replace(which):
        """A fresh kernel for ``which`` after it was lost, the earlier cells re-run; False if none is allowed."""
        nonlocal restarts
        old = session.student if which == "student" else session.checker
        if old is not None:
            await old.close()
        if which == "student":
            session.student = None
        else:
            session.checker = None
        lost[which] = "not run: the kernel died in an earlier cell"
        if restarts >= limits.restarts or time.monotonic() >= deadline:
            if restarts:
                lost[which] += f" ({restarts} fresh kernel(s) already used)"
            return False
        restarts += 1
        kernel = await fresh(which)
        if which == "student":
            again = await run_cells(kernel, copy.deepcopy(nb), limits, list(student_done), deadline=deadline)
            if any(r.kernel_lost for r in again.values()):
                await kernel.close()
                session.student = None
                lost[which] = "not run: the kernel died again while the earlier cells were re-run"
                return False
        else:
            for i in checker_done:
                r = await in_checker(i)
                if r.kernel_lost:
                    await kernel.close()
                    session.checker = None
                    lost[which] = "not run: the checker died again while the earlier cells were re-run"
                    return False
        lost[which] = ""
        return True

    student = await fresh("student")
    try:
        await fresh("checker")
    except BaseException:
        await student.close()
        raise
    finished = False
    checked_at = None  # what the student's kernel had run at the recorder's last check: none again while unchanged
    try:
        for i in code_cells:
            kind = plan.kinds.get(i, "lab")
            if kind == "test":
                if session.checker is None:
                    results[i] = CellResult(i, "not-run", message=lost["checker"])
                    continue
                if recorder is not None and session.student is not None and not recorder.finding \
                        and checked_at != (len(student_done), session.calls, restarts):
                    await _check(session.student, recorder)
                result = await in_checker(i)
                if recorder is not None and session.student is not None and not session.student_lost:
                    await _check(session.student, recorder)
                    checked_at = (len(student_done), session.calls, restarts)
                _flag(result, recorder)
                results[i] = result
                if result.status in ("ok", "error", "integrity") and not result.kernel_lost:
                    checker_done.append(i)
            else:
                if session.student is None:
                    results[i] = CellResult(i, "not-run", message=lost["student"])
                    continue
                watched = kind == "student-test" and recorder is not None
                if watched and not recorder.finding:
                    await _check(session.student, recorder)
                result = (await run_cells(session.student, nb, limits, [i], deadline=deadline))[i]
                if watched and not result.kernel_lost:
                    await _check(session.student, recorder)
                if kind == "student-test":
                    _flag(result, recorder)
                results[i] = result
                if result.status in ("ok", "error", "integrity") and not result.kernel_lost:
                    student_done.append(i)
                if result.kernel_lost:
                    session.student_lost = True
                if kind == "lab" and i in plan.checker_cells and session.checker is not None:
                    mirror = await in_checker(i)
                    if mirror.status in ("ok", "error") and not mirror.kernel_lost:
                        checker_done.append(i)
                    if mirror.status != "ok":
                        notes.append(f"the lab's own cell {core.cell_number(i)} ({core.grade_id(nb.cells[i]) or 'no grade_id'}) "
                                     f"failed in the checker: {mirror.message}")
                    if mirror.kernel_lost:
                        await replace("checker")
            if should_stop is not None and should_stop():
                raise asyncio.CancelledError("grading was stopped")
            if kind == "test" and results[i].kernel_lost:
                await replace("checker")
            if session.student_lost and session.student is not None:
                await replace("student")
        finished = True
    finally:
        if session.student is not None:
            await session.student.close()
        if session.checker is not None:
            if finished and kept is not None:
                await kept.put(session.checker)
            else:
                await session.checker.close()
    return results, {"restarts": restarts, "integrity": recorder.finding if recorder else "",
                     "kernel_start": start_seconds, "calls": session.calls, "checker_notes": notes}
