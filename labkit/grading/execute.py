"""Running notebooks in fresh, limited kernels (nbclient), with a warm pool.

Every notebook runs in its own brand-new IPython kernel, started from the
*running* interpreter (``sys.executable``), so the kernel sees exactly the
packages of the environment that runs ``labkit``; the notebook's own
``kernelspec`` is ignored. ``labkit grade`` starts it inside the bubblewrap
sandbox of :mod:`labkit.grading.sandbox` (``ipc://`` sockets, no network,
its own PID namespace); ``labkit check`` (a student's own notebook) without.
The kernel process is started with

- hard ``RLIMIT_AS`` (address space), ``RLIMIT_CPU``, ``RLIMIT_FSIZE`` and, in
  the sandbox, ``RLIMIT_NPROC`` limits set before ipykernel is imported, so
  student code cannot raise them again (only root can raise a hard limit);
- a whitelisted environment (:func:`~labkit.grading.sandbox.kernel_env`), not
  a copy of the grader's;
- ``--HistoryManager.hist_file=:memory:`` (no shared sqlite history, as
  nbgrader's ``Execute`` preprocessor does);
- its own temporary working directory holding the lab's data files.

Cells run one by one (:func:`run_cells`). A cell that runs past its timeout is
interrupted (SIGINT, like nbgrader's ``interrupt_on_timeout``); a cell that
prints more than the output cap is interrupted too. If the kernel does not
become idle within a grace period after an interrupt, or dies (``os._exit``,
``exit()``, a segfault, the OOM killer), it is killed and every remaining cell
is reported as not run: a dead kernel never yields a pass (nbgrader #427).

Kernels are never reused: :class:`KernelPool` only keeps *fresh* kernels
started ahead of time, so a kernel's start-up overlaps the previous
notebook's run.
"""

import asyncio
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field

from jupyter_client.kernelspec import KernelSpec, KernelSpecManager
from jupyter_client.manager import AsyncKernelManager
from nbclient import NotebookClient
from nbclient.exceptions import CellTimeoutError, DeadKernelError

from labkit.errors import GradingError
from labkit.grading.sandbox import copy_data_files, kernel_env

__all__ = ["Limits", "CellResult", "Kernel", "KernelPool", "run_cells", "copy_data_files"]

# Sets hard limits (memory MiB, CPU s, processes, file MiB; 0: none), then runs what
# ``python -m ipykernel_launcher`` runs. Only root can raise a hard limit again.
_LAUNCHER = (
    "import resource as r, signal, sys\n"
    "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
    "mb, cpu, nproc, fmb = (int(x) for x in sys.argv.pop(1).split(','))\n"
    "for res, v in ((r.RLIMIT_AS, mb << 20), (r.RLIMIT_CPU, cpu), (r.RLIMIT_NPROC, nproc),\n"
    "               (r.RLIMIT_FSIZE, fmb << 20), (r.RLIMIT_CORE, 0)):\n"
    "    if v > 0 or res == r.RLIMIT_CORE:\n"
    "        try:\n"
    "            r.setrlimit(res, (v, v))\n"
    "        except (ValueError, OSError):\n"
    "            pass\n"
    "from ipykernel import kernelapp\n"
    "kernelapp.launch_new_instance()\n"
)

#: the longest message (exception text, note) kept per cell, in characters
MESSAGE_CHARS = 500



@dataclass
class Limits:
    """What a graded notebook may use.

    ``labkit grade`` and ``labkit check`` take these from their options
    (``--timeout``, ``--memory-mb`` ...); each parameter is kept as the
    attribute of the same name.

    Parameters
    ----------
    cell_timeout : float
        Seconds one cell may run before it is interrupted.
    notebook_timeout : float
        Seconds the whole notebook may run; cells after it are not run.
    memory_mb : int
        Hard address-space limit of the kernel process in MiB (0: no limit).
        The default, 6144, leaves room for torch (which maps about 1.5 GB of
        address space on import) in the learning labs; a runaway allocation
        still fails with MemoryError long before a 2-core grading box swaps.
    output_bytes : int
        Output one cell may produce before it is interrupted and fails.
    interrupt_grace : float
        Seconds a kernel has to become idle after an interrupt before it is
        declared unresponsive and killed.
    startup_timeout : float
        Seconds a kernel may take to start.
    processes : int
        Hard ``RLIMIT_NPROC`` of a sandboxed kernel (threads count too; 0: none).
        Linux does not enforce it for root.
    file_mb : int
        Largest file a kernel may write, MiB (``RLIMIT_FSIZE``; 0: none).
    restarts : int
        Fresh kernels a submission may get after its kernel died or had to be
        killed (each re-runs the earlier answer cells, then grading goes on).

    Examples
    --------
    >>> from labkit.grading import Limits
    >>> limits = Limits(cell_timeout=10, notebook_timeout=120, memory_mb=2048)
    >>> limits.cpu_seconds          # 2 * notebook_timeout + 60 s for start-up and replays
    300
    >>> limits.key()                # what the rerun cache compares
    [10.0, 120.0, 2048, 1000000, 3]
    >>> Limits().key() == limits.key()
    False
    """

    cell_timeout: float = 30.0
    notebook_timeout: float = 600.0
    memory_mb: int = 6144
    output_bytes: int = 1_000_000
    interrupt_grace: float = 5.0
    startup_timeout: float = 60.0
    processes: int = 256
    file_mb: int = 1024
    restarts: int = 3

    @property
    def cpu_seconds(self):
        """Hard CPU-time limit of a kernel: the notebook's time plus start-up and replays."""
        return int(2 * self.notebook_timeout + 60)

    def key(self):
        """The settings that change a grade, for the rerun cache."""
        return [float(self.cell_timeout), float(self.notebook_timeout), int(self.memory_mb), int(self.output_bytes),
                int(self.restarts)]


@dataclass
class CellResult:
    """How one cell ran.

    ``status`` is one of ``"ok"``, ``"error"`` (an exception; ``ename`` and
    ``evalue`` say which), ``"timeout"``, ``"output-limit"``, ``"dead"``
    (the kernel died or stopped answering during this cell) and
    ``"not-run"`` (after the kernel died, or past the notebook time limit).
    ``outputs`` are the cell's nbformat outputs (capped).
    """

    index: int
    status: str
    ename: str = ""
    evalue: str = ""
    message: str = ""
    outputs: list = field(default_factory=list)
    seconds: float = 0.0
    kernel_lost: bool = False  # the kernel died or was killed during this cell

    @property
    def ok(self):
        return self.status == "ok"


class _SpecManager(KernelSpecManager):
    """Hands out one kernelspec: the running interpreter, with limits, in the sandbox if any."""

    def __init__(self, limits, prefix=(), **kw):
        super().__init__(**kw)
        nproc = limits.processes if prefix else 0  # without a user namespace it would count all our processes
        caps = f"{int(limits.memory_mb)},{limits.cpu_seconds},{int(nproc)},{int(limits.file_mb)}"
        argv = list(prefix) + (["--"] if prefix else []) + [
            sys.executable, "-c", _LAUNCHER, caps, "-f", "{connection_file}",
            "--HistoryManager.hist_file=:memory:"]
        self._spec = KernelSpec(argv=argv, display_name="labkit grading (python3)", language="python",
                                interrupt_mode="signal")

    def get_kernel_spec(self, kernel_name):
        return self._spec


#: how often a kernel start that lost the port race is tried (see :meth:`Kernel.start`)
PORT_RACE_ATTEMPTS = 3
_PORT_IN_USE = "Address already in use"


class _PortRace(Exception):
    """The kernel could not bind a port Jupyter had picked for it (the message: its log)."""


class Kernel:
    """A fresh kernel in its own temporary directory; use once, then :meth:`close`.

    With a ``sandbox`` (:class:`labkit.grading.sandbox.Sandbox`) the kernel
    runs inside it and talks over ``ipc://`` sockets in a private folder that
    only it and the grader see; ``exclude`` are data paths never copied.
    """

    def __init__(self, limits, data_dir=None, sandbox=None, exclude=(), copy_limits=(None, None)):
        self.limits = limits
        self.copy_limits = copy_limits  # (folder depth, bytes) of the data files copied
        self.data_dir = data_dir
        self.sandbox = sandbox
        self.exclude = exclude
        self.workdir = None
        self.private = None
        self.km = None
        self.kc = None
        self.start_seconds = 0.0
        self.log = None

    async def start(self):
        """Start the kernel and wait until it answers; returns self.

        Jupyter picks the kernel's ports, frees them and hands them to the new process, which
        binds them a moment later; another process can take one in between (jupyter_client
        #154, papermill #511), and the kernel then dies with "Address already in use". That
        start is retried with fresh ports, up to :data:`PORT_RACE_ATTEMPTS` times.
        """
        for attempt in range(1, PORT_RACE_ATTEMPTS + 1):
            try:
                return await self._start_once()
            except _PortRace as race:
                if attempt == PORT_RACE_ATTEMPTS:
                    raise GradingError(f"a grading kernel did not start: its ports were taken "
                                       f"{PORT_RACE_ATTEMPTS} times in a row; its log ends:\n{race}") from None

    async def _start_once(self):
        t0 = time.perf_counter()
        self.workdir = tempfile.mkdtemp(prefix="labkit-grade-")
        try:
            copy_data_files(self.data_dir, self.workdir, self.exclude, *self.copy_limits)
        except BaseException:
            shutil.rmtree(self.workdir, ignore_errors=True)
            raise
        if self.sandbox is not None:
            self.private = tempfile.mkdtemp(prefix="labkit-kernel-")
            spec = _SpecManager(self.limits, self.sandbox.argv(self.workdir, self.private))
            self.km = AsyncKernelManager(kernel_name="labkit-grading", kernel_spec_manager=spec,
                                         transport="ipc", ip=os.path.join(self.private, "kernel"))
            self.km.connection_file = os.path.join(self.private, "kernel.json")
            home = "/tmp/home"
        else:
            self.km = AsyncKernelManager(kernel_name="labkit-grading", kernel_spec_manager=_SpecManager(self.limits))
            home = os.path.join(self.workdir, ".home")
            os.mkdir(home)
        # the kernel's own chatter (and C-level prints) goes to a log, not our terminal
        self.log = tempfile.TemporaryFile()
        await self.km.start_kernel(cwd=self.workdir, env=kernel_env(home), stdout=subprocess.DEVNULL,
                                   stderr=self.log)
        self.kc = self.km.client()
        self.kc.start_channels()
        deadline = time.monotonic() + self.limits.startup_timeout
        while True:
            try:
                # short waits, so that a kernel that lost the port race is noticed at once
                await self.kc.wait_for_ready(timeout=max(0.1, min(2.0, deadline - time.monotonic())))
                break
            except BaseException as exc:
                tail = self.log_tail()
                race = _PORT_IN_USE in tail
                if (isinstance(exc, Exception) and not race and time.monotonic() < deadline
                        and await self.km.is_alive()):
                    continue
                await self.close()
                if race:
                    raise _PortRace(tail) from None
                if isinstance(exc, Exception):
                    raise GradingError(f"a grading kernel did not start ({exc}); its log ends:\n{tail}") from exc
                raise
        self.kc.allow_stdin = False
        self.start_seconds = time.perf_counter() - t0
        return self

    def log_tail(self, n=2000):
        """The last ``n`` characters the kernel process wrote to stderr."""
        try:
            self.log.seek(0)
            return self.log.read().decode("utf-8", "replace")[-n:]
        except Exception:
            return ""

    async def responsive(self, timeout):
        """True if the kernel answers a ``kernel_info`` request within ``timeout``.

        Shell requests are handled in order, so the reply also means that
        whatever ran before has finished.
        """
        if not await self.km.is_alive():
            return False
        return await self.reply_to(self.kc.kernel_info(), timeout) is not None

    async def reply_to(self, msg_id, timeout):
        """The shell reply to request ``msg_id``, or None if none came within ``timeout`` seconds."""
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            try:
                msg = await self.kc.get_shell_msg(timeout=left)
            except Exception:  # queue.Empty
                return None
            if msg.get("parent_header", {}).get("msg_id") == msg_id:
                return msg

    async def close(self):
        """Kill the kernel (its whole process group) and remove its directory."""
        if self.kc is not None:
            try:
                self.kc.stop_channels()
            except Exception:
                pass
        if self.km is not None:
            try:
                if self.km.has_kernel:
                    await self.km.shutdown_kernel(now=True)
            except Exception:
                pass
        if getattr(self, "log", None) is not None:
            self.log.close()
            self.log = None
        for folder in (self.workdir, self.private):
            if folder:
                shutil.rmtree(folder, ignore_errors=True)
        self.workdir = self.private = None
        self.km = self.kc = None


class KernelPool:
    """Keeps up to ``size`` fresh kernels started ahead of need.

    ``needed`` (if given) is how many kernels will be asked for in all, so the
    pool does not start kernels nobody will use. Nothing starts until the
    first :meth:`get`; a kernel is never handed out twice.

    Parameters
    ----------
    size : int
        Kernels kept starting or started ahead (at least 1); ``labkit grade
        --jobs``.
    limits : Limits
        The limits every kernel is started with.
    data_dir : str or path-like, optional
        The folder whose data files are copied into each kernel's working
        directory (the solution's folder); None: an empty one.
    needed : int, optional
        How many kernels will be asked for in all (default: no limit).
    sandbox : Sandbox, optional
        Start every kernel in this bubblewrap sandbox (:func:`~labkit.grading.sandbox.find_sandbox`).
    exclude : iterable of str, optional
        Paths under ``data_dir`` never copied (submissions, grade tables).

    Examples
    --------
    >>> import asyncio
    >>> from labkit.grading import KernelPool, Limits
    >>> pool = KernelPool(2, Limits(cell_timeout=10), needed=1)
    >>> pool.size, pool.new_kernel().km is None    # not started yet
    (2, True)
    >>> async def kernel_answers(pool):
    ...     kernel = await pool.get()      # started ahead: only one, as one is needed
    ...     try:
    ...         return await kernel.responsive(5)
    ...     finally:
    ...         await kernel.close()
    ...         await pool.close()
    >>> asyncio.run(kernel_answers(pool))  # doctest: +SKIP
    True
    """

    def __init__(self, size, limits, data_dir=None, needed=None, sandbox=None, exclude=()):
        self.size = max(1, int(size))
        self.limits = limits
        self.data_dir = data_dir
        self.sandbox = sandbox
        self.exclude = exclude
        self._left = needed
        self._ready = []  # tasks starting (or having started) a kernel

    def new_kernel(self):
        """An unstarted kernel with the pool's settings."""
        return Kernel(self.limits, self.data_dir, self.sandbox, self.exclude)

    def _top_up(self):
        while len(self._ready) < self.size and (self._left is None or self._left > len(self._ready)):
            self._ready.append(asyncio.ensure_future(self.new_kernel().start()))

    async def get(self):
        """A started kernel (the caller closes it); one beyond ``needed`` is started on demand."""
        self._top_up()
        if not self._ready:
            return await self.new_kernel().start()
        task = self._ready.pop(0)
        if self._left is not None:
            self._left = max(0, self._left - 1)
        self._top_up()
        return await task

    async def close(self):
        """Close every kernel started ahead and not handed out (those handed out are the callers' to close)."""
        tasks, self._ready = self._ready, []
        for task in tasks:
            try:
                kernel = await task
            except BaseException:
                continue
            await kernel.close()


class _Client(NotebookClient):
    """nbclient with an output cap: a flooding cell is interrupted."""

    def __init__(self, nb, kernel, output_bytes, **kw):
        super().__init__(nb, km=kernel.km, **kw)
        self.kc = kernel.kc
        self.output_cap = output_bytes
        self.output_size = 0
        self.flooded = False
        self.last_reply = None
        self.on_cell_executed = self._keep_reply

    def _keep_reply(self, cell, cell_index, execute_reply):
        self.last_reply = execute_reply

    def output(self, outs, msg, display_id, cell_index):
        if self.flooded:
            return None
        content = msg.get("content", {})
        size = len(content.get("text", "")) + sum(len(str(v)) for v in content.get("data", {}).values())
        size += sum(len(line) for line in content.get("traceback", []))
        self.output_size += size
        if self.output_size > self.output_cap:
            self.flooded = True
            asyncio.ensure_future(self.km.interrupt_kernel())
            return None
        return super().output(outs, msg, display_id, cell_index)


def cap(text, n=MESSAGE_CHARS):
    """``text`` cut to ``n`` characters, saying how much was cut."""
    text = str(text)
    return text if len(text) <= n else f"{text[:n]}... ({len(text) - n} more characters cut)"


def _error_text(reply_content):
    # generous here: the grader redacts hidden-test lines first, then cuts to MESSAGE_CHARS
    ename = cap(reply_content.get("ename", "") or "Error", 100)
    evalue = cap(reply_content.get("evalue", ""), 40 * MESSAGE_CHARS)
    return ename, evalue


async def run_cells(kernel, nb, limits, indices=None, deadline=None):
    """Run the code cells of ``nb`` (in place) in ``kernel``, one by one.

    Parameters
    ----------
    kernel : Kernel
        A started, unused kernel. It is not closed here.
    nb : nbformat.NotebookNode
        The notebook; outputs are written into its cells.
    limits : Limits
        ``cell_timeout`` (a longer cell is interrupted), ``notebook_timeout``
        (unless ``deadline`` is given), ``output_bytes`` (a cell printing more
        is interrupted), ``interrupt_grace`` and ``startup_timeout``.
    indices : iterable of int, optional
        Only these cells (default: every cell). Markdown cells are skipped.
    deadline : float, optional
        ``time.monotonic()`` by which the notebook must be done (default:
        ``limits.notebook_timeout`` from now).

    Returns
    -------
    results : dict
        ``{cell index: CellResult}`` for every code cell asked for.

    Examples
    --------
    Running needs a kernel (a second or so to start), so the last two lines
    are not run here:

    >>> import asyncio
    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> from labkit.grading import KernelPool, Limits, run_cells
    >>> nb = new_notebook(cells=[new_code_cell("x = 6 * 7"), new_code_cell("assert x == 41, f'x is {x}'"),
    ...                          new_code_cell("print(x)")])
    >>> async def run(nb, limits):
    ...     kernel = await KernelPool(1, limits, needed=1).get()
    ...     try:
    ...         return await run_cells(kernel, nb, limits)
    ...     finally:
    ...         await kernel.close()
    >>> results = asyncio.run(run(nb, Limits(cell_timeout=10)))  # doctest: +SKIP
    >>> [(i, r.status, r.message) for i, r in results.items()]  # doctest: +SKIP
    [(0, 'ok', ''), (1, 'error', 'AssertionError: x is 42'), (2, 'ok', '')]
    """
    client = _Client(nb, kernel, limits.output_bytes, allow_errors=True, interrupt_on_timeout=False,
                     raise_on_iopub_timeout=False, iopub_timeout=2, record_timing=False,
                     store_widget_state=False, startup_timeout=int(limits.startup_timeout))
    indices = range(len(nb.cells)) if indices is None else indices
    if deadline is None:
        deadline = time.monotonic() + limits.notebook_timeout
    results = {}
    dead_reason = ""
    for index in indices:
        cell = nb.cells[index]
        if cell.cell_type != "code":
            continue
        if dead_reason:
            results[index] = CellResult(index, "not-run", message=dead_reason)
            continue
        left = deadline - time.monotonic()
        if left <= 0:
            dead_reason = f"not run: the notebook time limit ({limits.notebook_timeout:g} s) was reached"
            results[index] = CellResult(index, "not-run", message=dead_reason)
            continue
        timeout = min(limits.cell_timeout, left)
        client.timeout = max(1, int(round(timeout)))
        client.flooded, client.output_size, client.last_reply = False, 0, None
        t0 = time.perf_counter()
        result = CellResult(index, "ok")
        try:
            await client.async_execute_cell(cell, index)
        except CellTimeoutError:
            await kernel.km.interrupt_kernel()
            result.status = "timeout"
            result.message = f"the cell ran longer than {timeout:g} s and was interrupted"
            if not await kernel.responsive(limits.interrupt_grace):
                dead_reason = "not run: the kernel stopped answering after an interrupt"
                result.message += "; the kernel stopped answering and was killed"
                result.kernel_lost = True
        except DeadKernelError:
            result.status = "dead"
            result.message = "the kernel died while running this cell (os._exit, exit(), a crash or out of memory)"
            dead_reason = "not run: the kernel died in an earlier cell"
            result.kernel_lost = True
        else:
            if client.flooded:
                result.status = "output-limit"
                result.message = f"the cell printed more than {limits.output_bytes} characters and was interrupted"
                if not await kernel.responsive(limits.interrupt_grace):
                    dead_reason = "not run: the kernel stopped answering after an interrupt"
                    result.kernel_lost = True
            else:
                content = (client.last_reply or {}).get("content", {})
                if content.get("status") == "error":
                    result.status = "error"
                    result.ename, result.evalue = _error_text(content)
                    result.message = f"{result.ename}: {result.evalue}" if result.evalue else result.ename
                elif content.get("status") not in ("ok", None):
                    result.status = "error"
                    result.message = f"the kernel answered {cap(content.get('status'), 50)!r}"
                if not result.ok and not await kernel.km.is_alive():
                    result.kernel_lost = True
                    dead_reason = "not run: the kernel died in an earlier cell"
        result.seconds = time.perf_counter() - t0
        result.outputs = list(cell.get("outputs", []))
        if result.status != "ok" and not result.ename:
            result.ename = {"timeout": "Timeout", "output-limit": "OutputLimit", "dead": "DeadKernel"}.get(
                result.status, "Error")
            result.evalue = result.message
        results[index] = result
    return results
