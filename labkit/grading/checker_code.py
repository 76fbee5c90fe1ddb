"""The code the grader sends into the two kernels of a checked run.

:data:`STUDENT_SIDE` goes into the student's kernel: it answers the
grader's look-ups (:func:`~labkit.grading.crossing.encode` of each name asked
for) and calls (a student's function with the checker's arguments). It runs
beside student code, so nothing the checker does depends on it behaving:
whatever it sends back is decoded as untrusted data.

:data:`CHECKER_SIDE` goes into the checker's kernel, which only ever runs
the lab's own code. A name the student defined is there a :class:`Proxy`
(for a function) or the decoded value; a call of a proxy, and each look-up,
is one round trip through the grader over the kernel's *stdin* channel
(``input_request``/``input_reply``): the checker asks, the grader runs the
request in the student's kernel and replies with the data it got back. The
arguments of a call are pickled here and unpickled there (the instructor's
data, going to the untrusted side); proxies inside them travel as the
student's name.

:func:`hidden_asserts` rewrites the hidden region of a test cell before it
goes to the checker, so that a failing hidden test says which message its
author wrote, with "(hidden test)".
"""

import ast

from labkit.errors import NotebookError
from labkit.grading.core import regions

__all__ = ["STUDENT_SIDE", "CHECKER_SIDE", "REQUEST_PREFIX", "hidden_asserts", "synced_names"]

#: how a checker's input_request prompt begins (any other prompt is answered with EOF)
REQUEST_PREFIX = "\x1elabkit-checker\x1e"

STUDENT_SIDE = r'''
def _labkit_student(name):
    import base64, io, json, pickle, sys, types
    from IPython import get_ipython
    from labkit.grading import crossing
    ns = get_ipython().user_ns
    stash = {}  # what a test deleted or rebound, for the test to put back

    class Loader(pickle.Unpickler):
        def persistent_load(self, pid):
            if isinstance(pid, tuple) and len(pid) == 2 and pid[0] == "answer":
                if pid[1] in ns:
                    return ns[pid[1]]
                if pid[1] in stash:
                    return stash[pid[1]]
                raise NameError(f"name {pid[1]!r} is not defined")
            raise pickle.UnpicklingError("unknown persistent id")

    def describe(value):
        if isinstance(value, types.ModuleType):
            return {"module": value.__name__}
        if callable(value):
            return {"callable": True}
        return {"data": crossing.encode(value)}

    def export(names):
        out = {}
        for key in json.loads(names):
            out[key] = describe(ns[key]) if key in ns else {"missing": True}
        return json.dumps(out)

    def call(payload):
        key, args, kwargs = Loader(io.BytesIO(base64.b64decode(payload))).load()
        if key not in ns:
            return crossing.encode_error(NameError(f"name {key!r} is not defined"))
        try:
            result = ns[key](*args, **kwargs)
        except Exception as exc:
            return crossing.encode_error(exc)
        return crossing.encode(result)

    def sync(payload):
        key, action, value = Loader(io.BytesIO(base64.b64decode(payload))).load()
        if key in ns:
            stash.setdefault(key, ns[key])
        if action == "del":
            ns.pop(key, None)
        else:
            ns[key] = value
        return json.dumps({"value": None})

    sys.modules[name] = types.SimpleNamespace(export=export, call=call, sync=sync)
    get_ipython().user_ns.pop("_labkit_student", None)
    return name
'''

CHECKER_SIDE = r'''
def _labkit_checker(modules, prefix):
    import base64, importlib, json, pickle, sys, types, io
    from IPython import get_ipython
    from labkit.grading import crossing
    shell = get_ipython()
    kernel, ns = shell.kernel, shell.user_ns

    def ask(request):
        reply = json.loads(kernel.raw_input(prefix + json.dumps(request)))
        for stream, text in (("stdout", reply.get("stdout")), ("stderr", reply.get("stderr"))):
            if text:
                getattr(sys, stream).write(text)
        if reply.get("failure"):
            raise crossing.AnswerError(reply["failure"])
        return reply

    class Proxy:
        """The student's function: calling it runs it in the student's kernel; its result crosses as data."""
        __slots__ = ("_labkit_name",)

        def __init__(self, name):
            object.__setattr__(self, "_labkit_name", name)

        def __call__(self, *args, **kwargs):
            buf = io.BytesIO()
            try:
                Dumper(buf, protocol=4).dump((self._labkit_name, args, kwargs))
            except Exception as exc:
                raise crossing.AnswerError(
                    f"the test could not pass its arguments to {self._labkit_name}() ({type(exc).__name__}: {exc}); "
                    "arguments must be data or the lab's own names (not a lambda or an object of a test)") from None
            reply = ask({"op": "call", "name": self._labkit_name, "payload": base64.b64encode(buf.getvalue()).decode()})
            return crossing.decode(reply["value"])

        @property
        def __name__(self):
            return self._labkit_name

        def __repr__(self):
            return f"<function {self._labkit_name} (run in the student's kernel)>"

    class Refused:
        """An answer that could not cross: any use of it fails with the reason."""
        __slots__ = ("_labkit_why",)

        def __init__(self, why):
            object.__setattr__(self, "_labkit_why", why)

        def _fail(self, *args, **kwargs):
            raise crossing.AnswerError(self._labkit_why)

        __call__ = __getattr__ = __getitem__ = __iter__ = __len__ = __bool__ = __array__ = _fail
        __eq__ = __ne__ = __lt__ = __le__ = __gt__ = __ge__ = __add__ = __sub__ = __mul__ = __truediv__ = _fail
        __radd__ = __rsub__ = __rmul__ = __rtruediv__ = __matmul__ = __rmatmul__ = __float__ = __int__ = _fail
        __hash__ = None

        def __repr__(self):
            return f"<refused answer: {self._labkit_why}>"

    class Dumper(pickle.Pickler):
        def persistent_id(self, obj):
            if type(obj) is Proxy:
                return ("answer", obj._labkit_name)
            return None

    def fetch(names, absent):
        wanted = list(names) + [n for n in absent if n not in ns]
        if not wanted:
            return
        try:
            reply = ask({"op": "fetch", "names": wanted})
        except crossing.AnswerError as exc:
            raise crossing.AnswerError(f"the grader could not take the answers' names to the checker: {exc}") from None
        try:
            found = json.loads(reply["value"])
        except (ValueError, TypeError, RecursionError):
            found = None
        if not isinstance(found, dict):
            raise crossing.AnswerError("the grader could not take the answers' names to the checker: "
                                       "the student's kernel did not answer the grader's look-up")
        for key in wanted:
            item = found.get(key)
            if not isinstance(item, dict) or item.get("missing"):
                if key in names:
                    ns.pop(key, None)
            elif item.get("callable"):
                ns[key] = Proxy(key)
            elif "module" in item:
                if key in modules and modules[key] == item["module"]:
                    ns[key] = importlib.import_module(modules[key])
            else:
                try:
                    ns[key] = crossing.decode(item.get("data"))
                except Exception as exc:
                    ns[key] = Refused(f"{key}: {exc}")

    class HiddenTestFailure(AssertionError):
        """A hidden test failed: the message is its author's, with "(hidden test)"."""

    def hidden_failure(exc, message):
        if isinstance(exc, HiddenTestFailure):
            raise exc
        text = ""
        if message is not None:
            try:
                text = str(message())
            except Exception:
                text = ""
        if not text:
            text = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        elif not isinstance(exc, AssertionError):
            text += f" ({type(exc).__name__}: {exc})"
        raise HiddenTestFailure(text + " (hidden test)") from None

    def sync(key):
        """A test deleted or rebound the answer's name ``key``: the student's kernel does the same."""
        buf = io.BytesIO()
        if key in ns:
            Dumper(buf, protocol=4).dump((key, "set", ns[key]))
        else:
            Dumper(buf, protocol=4).dump((key, "del", None))
        ask({"op": "sync", "name": key, "payload": base64.b64encode(buf.getvalue()).decode()})

    sys.modules["_labkit_checker"] = types.SimpleNamespace(fetch=fetch, Proxy=Proxy, sync=sync)
    ns.pop("_labkit_checker", None)
    ns["_labkit_hidden_failure"] = hidden_failure
    return "ready"
'''


class _HiddenAsserts(ast.NodeTransformer):
    """``assert c, m`` -> a try whose failure reports ``m``, even when ``c`` itself raised."""

    def visit_Assert(self, node):
        message = ast.Lambda(args=ast.arguments(posonlyargs=[], args=[], kwonlyargs=[], kw_defaults=[],
                                                defaults=[]), body=node.msg) if node.msg else ast.Constant(None)
        check = ast.If(test=ast.UnaryOp(op=ast.Not(), operand=node.test),
                       body=[ast.Raise(exc=ast.Call(func=ast.Name("AssertionError", ast.Load()), args=[],
                                                    keywords=[]), cause=None)], orelse=[])
        handler = ast.ExceptHandler(
            type=ast.Name("Exception", ast.Load()), name="_labkit_exc",
            body=[ast.Expr(ast.Call(func=ast.Name("_labkit_hidden_failure", ast.Load()),
                                    args=[ast.Name("_labkit_exc", ast.Load()), message], keywords=[]))])
        return ast.copy_location(ast.Try(body=[check], handlers=[handler], orelse=[], finalbody=[]), node)


def hidden_asserts(source, begin, end):
    """``source`` with each assert of its hidden region rewritten to fail with its message and "(hidden test)".

    A hidden ``assert cond, msg`` whose ``cond`` raises (a wrong shape:
    ``ValueError: operands could not be broadcast``) fails with ``msg`` and
    the error's text; one that is false fails with ``msg``; either way the
    message ends in "(hidden test)". Every other statement of the hidden
    region is wrapped the same way, so its failure is marked too. The
    visible part is left as it is. A cell that does not parse, or has no
    hidden region, comes back unchanged.

    Parameters
    ----------
    source : str
        The test cell's source.
    begin, end : str
        The hidden region's markers (``### BEGIN HIDDEN TESTS``, ``### END HIDDEN TESTS``).

    Returns
    -------
    source : str
        Python for the checker (comments of the hidden region are dropped).

    Examples
    --------
    >>> from labkit.grading.checker_code import hidden_asserts
    >>> print(hidden_asserts("x = 1\\n### BEGIN HIDDEN TESTS\\nassert x == 2, 'x should be 2'\\n"
    ...                      "### END HIDDEN TESTS", "### BEGIN HIDDEN TESTS", "### END HIDDEN TESTS"))
    x = 1
    try:
        try:
            if not x == 2:
                raise AssertionError()
        except Exception as _labkit_exc:
            _labkit_hidden_failure(_labkit_exc, lambda: 'x should be 2')
    except Exception as _labkit_exc:
        _labkit_hidden_failure(_labkit_exc, None)
    """
    try:
        spans = regions(source, begin, end)
    except NotebookError:  # unbalanced markers: validate names them; the cell runs as written
        return source
    lines, out, at = source.split("\n"), [], 0
    for a, b in spans:
        out += lines[at:a] + [_rewrite("\n".join(lines[a + 1:b]))]
        at = b + 1
    return "\n".join(out + lines[at:])


def _rewrite(region):
    try:
        tree = ast.parse(region)
    except SyntaxError:
        return region
    tree = _HiddenAsserts().visit(tree)
    body = []
    for stmt in tree.body:
        handler = ast.ExceptHandler(
            type=ast.Name("Exception", ast.Load()), name="_labkit_exc",
            body=[ast.Expr(ast.Call(func=ast.Name("_labkit_hidden_failure", ast.Load()),
                                    args=[ast.Name("_labkit_exc", ast.Load()), ast.Constant(None)], keywords=[]))])
        body.append(ast.Try(body=[stmt], handlers=[handler], orelse=[], finalbody=[]))
    tree.body = body
    return ast.unparse(ast.fix_missing_locations(tree))


class _Sync(ast.NodeTransformer):
    """After each statement that deletes or rebinds one of ``names``, a call that tells the student's kernel."""

    def __init__(self, names):
        self.names = names
        self.changed = False

    def _after(self, stmt):
        hit = set()
        targets = stmt.targets if isinstance(stmt, (ast.Delete, ast.Assign)) else \
            [stmt.target] if isinstance(stmt, (ast.AugAssign, ast.AnnAssign)) else []
        for t in targets:
            for n in ast.walk(t):
                if isinstance(n, ast.Name) and n.id in self.names:
                    hit.add(n.id)
        modules = ast.Attribute(ast.Call(ast.Name("__import__", ast.Load()), [ast.Constant("sys")], []), "modules",
                                ast.Load())
        checker = ast.Subscript(modules, ast.Constant("_labkit_checker"), ast.Load())
        return [ast.Expr(ast.Call(func=ast.Attribute(checker, "sync", ast.Load()), args=[ast.Constant(n)],
                                  keywords=[])) for n in sorted(hit)]

    def generic_visit(self, node):
        super().generic_visit(node)
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            return node
        for field in ("body", "orelse", "finalbody"):
            stmts = getattr(node, field, None)
            if isinstance(stmts, list) and stmts and isinstance(stmts[0], ast.stmt):
                out = []
                for stmt in stmts:
                    out.append(stmt)
                    extra = self._after(stmt)
                    if extra:
                        self.changed = True
                        out.extend(extra)
                setattr(node, field, out)
        return node


def synced_names(source, names):
    """``source`` with every top-level ``del`` or assignment of one of ``names`` repeated in the student's kernel.

    nbgrader's own tests check that one answer uses another by deleting it
    (``del squares``, then expecting ``sum_of_squares`` to fail, then
    ``squares = orig``); in a checked run the student's function runs in the
    student's kernel, so the deletion and the restoring assignment must
    happen there too. Functions and classes the test defines are left alone
    (their locals are not the answers). A source that does not parse, or
    touches none of ``names``, comes back unchanged.

    Parameters
    ----------
    source : str
        A test cell's source (as the checker runs it).
    names : collection of str
        The answers' names the cell takes from the student's kernel.

    Returns
    -------
    source : str

    Examples
    --------
    >>> from labkit.grading.checker_code import synced_names
    >>> print(synced_names("orig = squares\\ndel squares\\nx = 1", {"squares"}))
    orig = squares
    del squares
    __import__('sys').modules['_labkit_checker'].sync('squares')
    x = 1
    """
    if not names:
        return source
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return source
    sync = _Sync(set(names))
    tree = sync.visit(tree)
    if not sync.changed:
        return source
    return ast.unparse(ast.fix_missing_locations(tree))
