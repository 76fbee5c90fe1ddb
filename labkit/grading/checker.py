"""The checker: a lab's test cells run in a kernel of their own, which no student code reaches.

In a checked run (:func:`labkit.grading.checked.run_checked`, the default of
``labkit grade``) a submission has two sandboxed kernels:

- the **student's kernel** runs the answer cells and the lab's own cells, as
  before, and never sees a test cell (hidden tests included);
- the **checker** runs every test cell, and the lab's own cells the tests
  read names from (:func:`labkit.grading.scopes.plan`), from the solution.

Before a checker cell runs, the names it reads that an answer cell binds are
looked up in the student's kernel; a function arrives as a proxy that runs
the student's function there, and every value (a look-up, a call's result,
the exception a call raised) crosses as data (:mod:`labkit.grading.crossing`).
So nothing a submission does to its own interpreter (replacing
``np.allclose``, forging the integrity recorder, answers whose ``==`` is
always True) reaches the comparisons. What a submission can still do is
what any answer can: return a value, raise an exception, print, run long or
crash its own kernel.

The grader relays: the checker asks over its stdin channel (an
``input_request`` whose prompt starts with :data:`REQUEST_PREFIX`), the
grader runs the request in the student's kernel (a silent
``user_expressions`` request) and answers with an ``input_reply`` holding
the student's text (at most :data:`~labkit.grading.crossing.MAX_BYTES`), what
the call printed, or why there is no answer (it ran past the cell's time
and was interrupted, the kernel died). :class:`CheckerSession` does this for
one checker kernel and one student kernel.
"""

import ast
import functools
import json
import secrets
import time

import zmq
import zmq.asyncio
from nbformat.v4 import output_from_msg

from labkit.errors import GradingError
from labkit.grading.checker_code import CHECKER_SIDE, REQUEST_PREFIX, STUDENT_SIDE, hidden_asserts, synced_names
from labkit.grading.crossing import MAX_BYTES
from labkit.grading.execute import CellResult, cap

__all__ = ["CheckerSession", "REQUEST_PREFIX"]

_SETUP_TIMEOUT = 60.0


async def _silent(kernel, timeout, code="", expressions=None):
    """A silent request to ``kernel``: ``(reply or None, printed stdout, printed stderr, flooded)``."""
    msg_id = kernel.kc.execute(code, silent=True, store_history=False, user_expressions=expressions or {},
                               allow_stdin=False)
    return await _collect(kernel, msg_id, timeout, 1 << 20)


def _poller(kc, *channels):
    """One zmq poller on the named channels of a kernel client, and their sockets in that order."""
    poller = zmq.asyncio.Poller()
    socks = [getattr(kc, f"{name}_channel").socket for name in channels]
    for sock in socks:
        poller.register(sock, zmq.POLLIN)
    return poller, socks


async def _collect(kernel, msg_id, timeout, out_cap):
    """The reply to ``msg_id`` and what it printed: ``(reply or None, stdout, stderr, flooded)``."""
    kc = kernel.kc
    poller, (iopub, shell) = _poller(kc, "iopub", "shell")
    deadline = time.monotonic() + timeout
    reply, idle, out, err, size, flooded, replied = None, False, [], [], 0, False, 0.0
    while reply is None or not idle:
        left = deadline - time.monotonic()
        if left <= 0:
            break
        ready = dict(await poller.poll(int(1000 * min(left, 0.25))))
        if shell in ready:
            msg = await kc.get_shell_msg(timeout=0)
            if reply is None and msg.get("parent_header", {}).get("msg_id") == msg_id:
                reply, replied = msg, time.monotonic()
            continue
        if iopub not in ready:
            if reply is not None and time.monotonic() - replied > 1.0:
                break  # the reply came and iopub has been quiet: its idle message is late
            if reply is None and not await kernel.km.is_alive():
                break
            continue
        msg = await kc.get_iopub_msg(timeout=0)
        if msg.get("parent_header", {}).get("msg_id") != msg_id:
            continue
        kind, content = msg["msg_type"], msg.get("content", {})
        if kind == "status" and content.get("execution_state") == "idle":
            idle = True
        elif kind == "stream":
            text = str(content.get("text", ""))
            size += len(text)
            if size > out_cap:
                flooded = True
                break
            (out if content.get("name") == "stdout" else err).append(text)
    return reply, "".join(out), "".join(err), flooded


def _expression_text(reply, key):
    """The string a user expression evaluated to (its repr parsed back), or None."""
    expr = (reply or {}).get("content", {}).get("user_expressions", {}).get(key, {})
    if expr.get("status") != "ok":
        return None
    text = expr.get("data", {}).get("text/plain", "")
    if not isinstance(text, str) or len(text) > 4 * MAX_BYTES + 2 or text[:1] not in ("'", '"'):
        return None
    try:
        value = ast.literal_eval(text)
    except (ValueError, SyntaxError, MemoryError, RecursionError):
        return None
    return value if isinstance(value, str) else None


class CheckerSession:
    """One submission's checker kernel and student kernel, and the relay between them.

    Parameters
    ----------
    student, checker : Kernel
        Started kernels (:class:`~labkit.grading.execute.Kernel`); either can
        be replaced later (:meth:`set_up_student`, :meth:`set_up_checker`).
    limits : Limits
        ``output_bytes`` (what one cell may print, calls included),
        ``interrupt_grace``.
    modules : dict
        ``{name: module}`` an answer of the solution imports: the only modules
        the checker imports when the student's name is a module.

    Examples
    --------
    >>> from labkit.grading import Limits
    >>> from labkit.grading.checker import CheckerSession
    >>> session = CheckerSession(None, None, Limits(), {"np": "numpy"})
    >>> session.student_lost, session.modules
    (False, {'np': 'numpy'})
    """

    def __init__(self, student, checker, limits, modules):
        self.student = student
        self.checker = checker
        self.limits = limits
        self.modules = dict(modules)
        self.student_lost = False  # the student's kernel died or stopped answering during a checker cell
        self._helper = "_labkit_student_" + secrets.token_hex(8)
        self.calls = 0

    async def set_up_student(self, kernel):
        """Install the look-up and call helper in a (fresh) student kernel."""
        self.student, self.student_lost = kernel, False
        reply, _, _, _ = await _silent(kernel, _SETUP_TIMEOUT, STUDENT_SIDE,
                                       {"setup": f"_labkit_student({self._helper!r})"})
        if _expression_text(reply, "setup") != self._helper:
            raise _setup_error("student's", reply, "setup")

    async def set_up_checker(self, kernel, reset=False):
        """Install the proxies and the look-up in a checker kernel (a fresh one, or one kept: ``reset`` first)."""
        self.checker = kernel
        code = "get_ipython().reset(new_session=False)\n" + CHECKER_SIDE if reset else CHECKER_SIDE
        reply, _, _, _ = await _silent(kernel, _SETUP_TIMEOUT, code, {
            "setup": f"_labkit_checker({self.modules!r}, {REQUEST_PREFIX!r})"})
        if _expression_text(reply, "setup") != "ready":
            raise _setup_error("checker's", reply, "setup")

    async def _student_call(self, expression, timeout):
        """Run ``expression`` (the helper's export or call) in the student's kernel; the checker's reply."""
        if self.student_lost or self.student is None:
            return {"failure": "the kernel running the answers was lost earlier in this test"}
        self.calls += 1
        msg_id = self.student.kc.execute("", silent=True, store_history=False, user_expressions={"r": expression},
                                         allow_stdin=False)
        reply, out, err, flooded = await _collect(self.student, msg_id, max(0.1, timeout), self.limits.output_bytes)
        if reply is None or flooded:
            await self.student.km.interrupt_kernel()
            if flooded:
                why = f"the answer printed more than {self.limits.output_bytes} characters and was interrupted"
            else:
                why = f"the answer ran longer than the test's time ({self.limits.cell_timeout:g} s) and was interrupted"
            if not await self.student.responsive(self.limits.interrupt_grace):
                self.student_lost = True
                why += "; its kernel stopped answering and was killed"
            return {"failure": why, "stdout": cap(out, 10000), "stderr": cap(err, 10000)}
        text = _expression_text(reply, "r")
        if text is None:
            if not await self.student.km.is_alive():
                self.student_lost = True
                return {"failure": "the kernel running the answers died during this call (os._exit, exit(), "
                                   "a crash or out of memory)", "stdout": out, "stderr": err}
            expr = reply.get("content", {}).get("user_expressions", {}).get("r", {})
            return {"failure": "the student's kernel did not answer the grader "
                               f"({cap(expr.get('ename', 'no value'), 100)}: {cap(expr.get('evalue', ''), 300)})",
                    "stdout": out, "stderr": err}
        return {"value": text, "stdout": out, "stderr": err}

    async def _answer(self, prompt, timeout):
        """The checker's reply (a JSON string) to one of its requests."""
        try:
            request = json.loads(prompt[len(REQUEST_PREFIX):])
            op = request["op"]
        except (ValueError, KeyError, TypeError):
            return json.dumps({"failure": "the grader could not read the checker's request"})
        helper = f"__import__('sys').modules[{self._helper!r}]"
        if op == "fetch":
            names = [n for n in request.get("names", []) if isinstance(n, str) and n.isidentifier()]
            reply = await self._student_call(f"{helper}.export({json.dumps(names)!r})", timeout)
        elif op == "call" and isinstance(request.get("payload"), str) and str(request.get("name")).isidentifier():
            reply = await self._student_call(f"{helper}.call({request['payload']!r})", timeout)
        elif op == "sync" and isinstance(request.get("payload"), str):
            reply = await self._student_call(f"{helper}.sync({request['payload']!r})", timeout)
        else:
            reply = {"failure": "the grader could not read the checker's request"}
        return json.dumps(reply)

    async def run(self, source, index, timeout, fetch=(), absent=()):
        """Run ``source`` (a checker cell) in the checker, after taking ``fetch`` names from the student.

        Returns the cell's :class:`~labkit.grading.execute.CellResult`
        (status ``ok``, ``error``, ``timeout``, ``output-limit`` or ``dead``;
        ``kernel_lost`` means the *checker* was lost). ``student_lost`` tells
        whether the student's kernel was lost meanwhile.
        """
        deadline = time.monotonic() + timeout
        t0 = time.perf_counter()
        result = CellResult(index, "ok")
        code = source
        if fetch or absent:
            take = f"__import__('sys').modules['_labkit_checker'].fetch({list(fetch)!r}, {list(absent)!r})"
            if _takes_a_first_line(source):
                code = take + "\n" + source  # one request instead of two (a test's line numbers move by one)
            else:
                pre = await self._execute(take, deadline, silent=True)
                if pre.status != "ok":
                    pre.seconds = time.perf_counter() - t0
                    return pre
        result = await self._execute(code, deadline)
        result.index = index
        result.seconds = time.perf_counter() - t0
        self.checker.busy = getattr(self.checker, "busy", 0.0) + result.seconds
        if result.status in ("timeout", "output-limit", "dead"):
            self.checker.reusable = False  # interrupted mid-cell: never handed to another submission
        return result

    async def _execute(self, code, deadline, silent=False):
        kernel = self.checker
        kc = kernel.kc
        msg_id = kc.execute(code, silent=silent, store_history=False, allow_stdin=True, stop_on_error=False)
        result = CellResult(-1, "ok")
        outputs, size, reply, idle, replied = [], 0, None, False, 0.0
        # one poller on the three sockets: a checker's request is answered the moment it is asked
        poller, (stdin, iopub, shell) = _poller(kc, "stdin", "iopub", "shell")
        while reply is None or not idle:
            left = deadline - time.monotonic()
            if left <= 0:
                return await self._interrupted(result, f"the cell ran longer than {self.limits.cell_timeout:g} s "
                                                       "and was interrupted", "timeout", outputs)
            ready = dict(await poller.poll(int(1000 * min(left, 0.25))))
            if stdin in ready:
                msg = await kc.get_stdin_msg(timeout=0)
                if msg.get("parent_header", {}).get("msg_id") == msg_id and msg["msg_type"] == "input_request":
                    prompt = str(msg.get("content", {}).get("prompt", ""))
                    if prompt.startswith(REQUEST_PREFIX):
                        kc.input(await self._answer(prompt, deadline - time.monotonic()))
                    else:
                        kc.input("\x04")  # a test's own input(): EOF
                continue
            if shell in ready:
                msg = await kc.get_shell_msg(timeout=0)
                if reply is None and msg.get("parent_header", {}).get("msg_id") == msg_id:
                    reply, replied = msg, time.monotonic()
                continue
            if iopub not in ready:
                if reply is not None and time.monotonic() - replied > 1.0:
                    break  # the reply came and iopub has been quiet: its idle message is late
                if reply is None and not await kernel.km.is_alive():
                    result.status, result.kernel_lost = "dead", True
                    result.message = "the checker's kernel died while running this cell"
                    result.outputs = outputs
                    return result
                continue
            msg = await kc.get_iopub_msg(timeout=0)
            if msg.get("parent_header", {}).get("msg_id") != msg_id:
                continue
            kind, content = msg["msg_type"], msg.get("content", {})
            if kind == "status":
                idle = content.get("execution_state") == "idle"
                continue
            if kind == "clear_output":
                outputs.clear()
                continue
            if kind not in ("stream", "display_data", "execute_result", "error"):
                continue
            size += len(content.get("text", "")) + sum(len(str(v)) for v in content.get("data", {}).values())
            if size > self.limits.output_bytes:
                return await self._interrupted(result, f"the cell printed more than {self.limits.output_bytes} "
                                                       "characters and was interrupted", "output-limit", outputs)
            if kind == "stream" and outputs and outputs[-1].get("output_type") == "stream" \
                    and outputs[-1].get("name") == content.get("name"):
                outputs[-1]["text"] += content.get("text", "")
            else:
                outputs.append(output_from_msg(msg))
        result.outputs = outputs
        content = (reply or {}).get("content", {})
        if content.get("status") == "error":
            ename, evalue = cap(content.get("ename", "") or "Error", 100), cap(content.get("evalue", ""), 20000)
            if ename == "HiddenTestFailure":
                ename = "AssertionError"
            result.status, result.ename, result.evalue = "error", ename, evalue
            result.message = f"{ename}: {evalue}" if evalue else ename
        elif content.get("status") not in ("ok", None):
            result.status, result.message = "error", f"the checker answered {cap(content.get('status'), 50)!r}"
        return result

    async def _interrupted(self, result, message, status, outputs):
        await self.checker.km.interrupt_kernel()
        result.status, result.message, result.outputs = status, message, outputs
        result.ename = {"timeout": "Timeout", "output-limit": "OutputLimit"}[status]
        result.evalue = message
        if not await self.checker.responsive(self.limits.interrupt_grace):
            result.kernel_lost = True
            result.message += "; the checker stopped answering and was killed"
        return result


def _takes_a_first_line(source):
    """Whether a line can go before ``source``: not before a cell magic or a ``__future__`` import."""
    return not source.lstrip().startswith("%%") and "__future__" not in source


def _setup_error(which, reply, key):
    content = (reply or {}).get("content", {})
    expr = content.get("user_expressions", {}).get(key, {})
    return GradingError(f"the grader's set-up of the {which} kernel failed: "
                        f"{expr.get('ename') or content.get('ename') or 'no answer'} "
                        f"{expr.get('evalue') or content.get('evalue') or ''}")


@functools.lru_cache(maxsize=1024)  # the same test cells, rewritten once for a whole class
def checker_source(source, begin, end, answers=()):
    """The source a test cell runs as in the checker.

    Its hidden asserts report their messages (:func:`hidden_asserts`), and a
    ``del`` or assignment of an answer's name is repeated in the student's
    kernel (:func:`synced_names`).
    """
    return synced_names(hidden_asserts(source, begin, end), answers)
