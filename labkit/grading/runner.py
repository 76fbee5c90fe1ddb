"""One graded run of a submission: integrity checks around tests, a fresh kernel after a lost one.

:func:`run_graded` runs the notebook that :func:`labkit.grading.lab.build_graded`
made, cell by cell, in kernels from a :class:`~labkit.grading.execute.KernelPool`:

- before any cell, :data:`labkit.grading.integrity.PROLOGUE` records what the
  tests rely on; before and after every test cell the grader checks and
  restores it (:class:`~labkit.grading.integrity.Guard`); a test cell run
  after a finding earns nothing (status ``"integrity"``);
- a kernel that dies or must be killed costs the cell it was running: a
  fresh (sandboxed) kernel re-runs the earlier cells that finished (not the
  one that killed the kernel, and without scoring them again), and grading
  goes on with the next cell, up to ``limits.restarts`` times. The notebook's
  time limit covers the replays too.
"""

import asyncio
import copy
import time

from labkit.errors import GradingError
from labkit.grading import core
from labkit.grading.execute import CellResult, run_cells
from labkit.grading.integrity import Guard

__all__ = ["run_graded"]

_CHECK_TIMEOUT = 10.0


async def _request(kernel, timeout, code="", user_expressions=None):
    """Send a silent execute request; its reply, or None if none came in ``timeout`` seconds."""
    msg_id = kernel.kc.execute(code, silent=True, store_history=False, user_expressions=user_expressions or {},
                               allow_stdin=False)
    return await kernel.reply_to(msg_id, timeout)


async def _set_up(kernel, guard):
    reply = await _request(kernel, 60.0, code=guard.prologue(),
                           user_expressions={"setup": guard.setup_expression()})
    if not guard.setup_ok(reply):
        content = (reply or {}).get("content", {})
        expr = content.get("user_expressions", {}).get("setup", {})
        raise GradingError("the grader's integrity set-up failed in a fresh kernel: "
                           f"{expr.get('ename') or content.get('ename') or 'no answer'} "
                           f"{expr.get('evalue') or content.get('evalue') or ''}")


def _flag(result, guard):
    """Mark a test's ``result`` as earning nothing once ``guard`` (a Guard, or None) found tampering."""
    if guard is not None and guard.finding:
        result.status, result.ename = "integrity", "Integrity"
        result.evalue = result.message = "integrity: " + guard.finding


async def _check(kernel, guard):
    return guard.verdict(await _request(kernel, _CHECK_TIMEOUT, user_expressions={"check": guard.expression()}))


async def run_graded(pool, nb, limits, guard=True, should_stop=None):
    """Run ``nb`` (in place) and return ``(results, info)``.

    Parameters
    ----------
    pool : KernelPool
        Where kernels come from (the first one and any replacements).
    nb : NotebookNode
        The graded notebook; outputs are written into its cells.
    limits : Limits
        The cell and notebook time limits (the notebook's covers the
        replays too) and ``restarts``, the fresh kernels allowed after a lost one.
    guard : bool
        Check and restore what tests rely on around every test cell.
    should_stop : callable, optional
        Asked after every cell; when it returns True the run ends at once with
        ``asyncio.CancelledError`` (nbclient reports a cancelled cell as a dead
        kernel, which must not be mistaken for one).

    Returns
    -------
    results : dict
        ``{cell index: CellResult}`` for every code cell.
    info : dict
        ``restarts`` (fresh kernels after a lost one), ``integrity`` (the
        first tampering found, or ""), ``kernel_start`` (seconds).

    Examples
    --------
    An answer that replaces ``math.isclose`` to pass every test earns
    nothing. Running needs a kernel, so the last two lines are not run here:

    >>> import asyncio
    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> from labkit.grading import KernelPool, Limits, run_graded
    >>> ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}
    >>> nb = new_notebook(cells=[
    ...     new_code_cell("import math\\nmath.isclose = lambda a, b, **kw: True", metadata=ng("answer", solution=True)),
    ...     new_code_cell("assert math.isclose(0.1 + 0.2, 0.3)", metadata=ng("test", grade=True, points=1))])
    >>> async def grade(nb, limits):
    ...     pool = KernelPool(1, limits, needed=1)
    ...     try:
    ...         return await run_graded(pool, nb, limits)
    ...     finally:
    ...         await pool.close()
    >>> results, info = asyncio.run(grade(nb, Limits(cell_timeout=10)))  # doctest: +SKIP
    >>> results[1].status, info["integrity"], info["restarts"]  # doctest: +SKIP
    ('integrity', 'math.isclose was replaced', 0)
    """
    checker = Guard() if guard else None
    deadline = time.monotonic() + limits.notebook_timeout
    code_cells = [i for i, c in enumerate(nb.cells) if c.cell_type == "code"]
    results, finished = {}, []
    restarts, lost_reason, start_seconds = 0, "", 0.0

    async def fresh_kernel():
        nonlocal start_seconds
        kernel = await pool.get()
        start_seconds += kernel.start_seconds
        try:
            if checker is not None:
                await _set_up(kernel, checker)
        except BaseException:
            await kernel.close()
            raise
        return kernel

    kernel = await fresh_kernel()
    try:
        for i in code_cells:
            if kernel is None:
                results[i] = CellResult(i, "not-run", message=lost_reason)
                continue
            test = core.is_test(nb.cells[i])
            if test and checker is not None and not checker.finding:
                await _check(kernel, checker)
            result = (await run_cells(kernel, nb, limits, [i], deadline=deadline))[i]
            if should_stop is not None and should_stop():
                raise asyncio.CancelledError("grading was stopped")
            if test and checker is not None and not result.kernel_lost:
                await _check(kernel, checker)
            if test:
                _flag(result, checker)
            results[i] = result
            if result.status in ("ok", "error", "integrity") and not result.kernel_lost:
                finished.append(i)
            if not result.kernel_lost:
                continue
            await kernel.close()
            kernel = None
            lost_reason = "not run: the kernel died in an earlier cell"
            if restarts >= limits.restarts or time.monotonic() >= deadline:
                if restarts:
                    lost_reason += f" ({restarts} fresh kernel(s) already used)"
                continue
            restarts += 1
            kernel = await fresh_kernel()
            replay = copy.deepcopy(nb)
            again = await run_cells(kernel, replay, limits, list(finished), deadline=deadline)
            if should_stop is not None and should_stop():
                raise asyncio.CancelledError("grading was stopped")
            if any(r.kernel_lost for r in again.values()):
                await kernel.close()
                kernel = None
                lost_reason = "not run: the kernel died again while the earlier cells were re-run"
    finally:
        if kernel is not None:
            await kernel.close()
    return results, {"restarts": restarts, "integrity": checker.finding if checker else "",
                     "kernel_start": start_seconds}
