"""nbgrader's ``### AUTOTEST`` directives made into tests, from the solution (nbgrader >= 0.8).

A test cell may hold directives (:mod:`labkit.grading.directives`) instead
of asserts::

    ### AUTOTEST squares(1); squares(2)
    ### HASHED AUTOTEST squares(3)

:func:`instantiate` turns them into plain Python, as nbgrader's
``InstantiateTests`` preprocessor does when ``nbgrader generate_assignment``
runs: the solution notebook runs in a fresh kernel, cell by cell, and at
each directive, for each snippet,

1. the ``dispatch`` template (``type({{snippet}})``) picks the checks of
   the snippet's type (``int``: its type and its value; ``list``: type,
   length, values, order ...; ``default`` for any other type);
2. each check's expression is ``normalize`` d (``str(...)``) and hashed
   with a salt (``sha1(... + b"<salt>").hexdigest()``), and evaluated in
   the solution's kernel: that is its expected value;
3. a ``check`` line is written in place of the directive (the default
   template quotes the value and the message with triple quotes)::

       assert sha1(str(type(squares(3))).encode("utf-8")+b"c2d0f").hexdigest() == "8a4e...", "type of ..."

The student sees only hashes and the failure messages, never an expected
value: labkit hashes the values of plain ``### AUTOTEST`` lines too (nbgrader
writes those in clear and hashes only ``### HASHED AUTOTEST`` ones; the score
is the same either way, and a ``HASHED`` cell comes out byte for byte as
nbgrader writes it). The generated code reads only the names the snippets
name, and the template's own imports (``from hashlib import sha1``), so it
runs the same in the student's kernel and in labkit's checker.

The salts are nbgrader's (from the cell's source and index), so the same
solution always gives the same tests: ``labkit assign`` writes them into the
exercise (hidden ones are then removed with their region) and ``labkit
grade`` computes them again from the solution to grade against. A solution
whose values change from run to run (unseeded randomness, the time) cannot
be tested this way.

The templates come from ``autotests.yml`` (nbgrader's format): the first one
found in the notebook's folder or a folder above it, up to the course root
(the first folder holding ``nbgrader_config.py``, ``pyproject.toml`` or
``.git``; at most three levels up); without one, nbgrader's default
templates, which ship with labkit (:data:`DEFAULT_TEMPLATES`). The section
used is the one named by the notebook's kernel (``python3``, else
``python``).
"""

import asyncio
import copy
import hashlib
import json
import os
import re
import time
from dataclasses import dataclass

from nbformat.v4 import new_code_cell, new_notebook

from labkit.errors import ConfigError, NotebookError
from labkit.grading import core
from labkit.grading.directives import has_directives, parse_directives
from labkit.grading.execute import Kernel, Limits, run_cells

__all__ = ["DEFAULT_TEMPLATES", "Templates", "find_templates", "load_templates", "render", "needs_instantiating",
           "instantiate"]

#: nbgrader's default templates (the ``python3`` section of its documentation's autotests.yml)
DEFAULT_TEMPLATES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "autotests.yml")
FILENAME = "autotests.yml"
_COURSE_ROOT = ("nbgrader_config.py", "pyproject.toml", ".git")
_LEVELS_UP = 3
_PLACEHOLDER = re.compile(r"\{\{\s*(\w+)\s*\}\}")
_MIME, _MIME_TYPE = "text/x-labkit-autotest", "text/x-labkit-autotest-type"
#: the instructor's own solution runs with generous limits (its cells may train a model)
SOLUTION_LIMITS = Limits(cell_timeout=600.0, notebook_timeout=3600.0)


@dataclass
class Templates:
    """One kernel's section of an ``autotests.yml``: the code templates nbgrader's format defines.

    Parameters
    ----------
    path : str
        The file they were read from.
    kernel : str
        The section's name (``python3``).
    setup, hash, dispatch, normalize, check, success : str or None
        The templates (``setup`` and ``success`` may be None); ``hash`` is the
        file's, or labkit's default when the file has none.
    by_type : dict
        ``{type name: [(test, fail message), ...]}``, with a ``"default"`` entry.
    """

    path: str
    kernel: str
    setup: str
    hash: str
    dispatch: str
    normalize: str
    check: str
    success: str
    by_type: dict

    @property
    def digest(self):
        """SHA-256 of the templates (what the tests written from them depend on)."""
        return hashlib.sha256(json.dumps([self.setup, self.hash, self.dispatch, self.normalize, self.check,
                                          self.success, self.by_type], sort_keys=True).encode()).hexdigest()


def find_templates(notebook_path):
    """The ``autotests.yml`` that applies to ``notebook_path``, or None (then the defaults apply).

    Examples
    --------
    >>> import os
    >>> from labkit.grading.autotest import find_templates
    >>> os.makedirs("course/source/ps1")
    >>> _ = open("course/nbgrader_config.py", "w").write("c = get_config()\\n")
    >>> find_templates("course/source/ps1/problem1.ipynb") is None
    True
    >>> _ = open("course/autotests.yml", "w").write("python3: {}\\n")
    >>> find_templates("course/source/ps1/problem1.ipynb")
    'course/autotests.yml'
    """
    folder = os.path.dirname(os.fspath(notebook_path)) or "."
    for _ in range(_LEVELS_UP + 1):
        candidate = os.path.join(folder, FILENAME)
        if os.path.isfile(candidate):
            return os.path.normpath(candidate)
        if any(os.path.exists(os.path.join(folder, m)) for m in _COURSE_ROOT) or \
                os.path.dirname(os.path.abspath(folder)) == os.path.abspath(folder):
            return None
        folder = os.path.join(folder, os.pardir)
    return None


def _read_yaml(path):
    try:
        import yaml  # lazy: PyYAML (grading extra), read only for a lab with AUTOTEST directives
    except ImportError:
        raise ConfigError(f"{path}: reading AUTOTEST templates needs PyYAML: "
                          "pip install 'labkit-robotics[grading]'") from None
    try:
        with open(path, encoding="utf-8") as f:
            return yaml.safe_load(f)
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None


def _text(path, section, key, value, required):
    if value is None and not required:
        return None
    if not isinstance(value, str) or not value.strip():
        raise ConfigError(f"{path}: {section}.{key} must be a non-empty string of code, not {value!r}")
    return value


def load_templates(notebook_path=None, kernel="python3"):
    """The AUTOTEST templates for a notebook: its ``autotests.yml``, or nbgrader's defaults.

    Parameters
    ----------
    notebook_path : str or path-like, optional
        The solution notebook; :func:`find_templates` looks beside it and above.
        None: the defaults.
    kernel : str, optional
        The notebook's kernel name (its kernelspec's ``name``); its section is
        used, else ``python3``'s, else ``python``'s.

    Returns
    -------
    templates : Templates

    Raises
    ------
    ConfigError
        If the file is not valid YAML, has no section for the kernel, or a
        template is missing or of the wrong kind (the message names the key).

    Examples
    --------
    >>> from labkit.grading.autotest import load_templates
    >>> t = load_templates()
    >>> t.kernel, t.dispatch, t.normalize
    ('python3', 'type({{snippet}})', 'str({{snippet}})')
    >>> [test for test, fail in t.by_type["int"]]
    ['type({{snippet}})', '{{snippet}}']
    """
    found = find_templates(notebook_path) if notebook_path is not None else None
    path = found or DEFAULT_TEMPLATES
    data = _read_yaml(path)
    if not isinstance(data, dict) or not data:
        raise ConfigError(f"{path}: needs a section per kernel name (python3: {{check: ..., templates: ...}})")
    name = next((k for k in (kernel, "python3", "python") if k in data), None)
    if name is None:
        raise ConfigError(f"{path}: no section for the kernel {kernel!r} (nor python3, python); it has "
                          f"{', '.join(map(str, data))}")
    sec = data[name]
    if not isinstance(sec, dict):
        raise ConfigError(f"{path}: {name} must be a mapping of templates, not {type(sec).__name__}")
    default = None if path == DEFAULT_TEMPLATES else load_templates(None)
    hash_, setup = sec.get("hash"), sec.get("setup")
    if hash_ is None:  # labkit hashes every value: borrow nbgrader's default hash (and its import)
        hash_ = default.hash
        setup = default.setup if setup is None else f"{setup}\n{default.setup}"
    raw = sec.get("templates")
    if not isinstance(raw, dict) or "default" not in raw:
        raise ConfigError(f"{path}: {name}.templates must be a mapping of type names to checks, with a "
                          "'default' entry")
    by_type = {}
    for type_name, checks in raw.items():
        if not isinstance(checks, list) or not checks or not all(
                isinstance(c, dict) and isinstance(c.get("test"), str) and isinstance(c.get("fail"), str)
                for c in checks):
            raise ConfigError(f"{path}: {name}.templates.{type_name} must be a list of "
                              "{test: code, fail: message} entries")
        by_type[str(type_name)] = [(c["test"], c["fail"]) for c in checks]
    return Templates(path, name, _text(path, name, "setup", setup, False), _text(path, name, "hash", hash_, True),
                     _text(path, name, "dispatch", sec.get("dispatch"), True),
                     _text(path, name, "normalize", sec.get("normalize"), True),
                     _text(path, name, "check", sec.get("check"), True),
                     _text(path, name, "success", sec.get("success"), False), by_type)


def render(template, **values):
    """``template`` with each ``{{name}}`` replaced by ``values[name]`` (one pass, as Jinja renders it).

    Raises
    ------
    ConfigError
        If the template names a placeholder not given, or uses other Jinja
        syntax (``{% ... %}``, filters), which labkit does not render.

    Examples
    --------
    >>> from labkit.grading.autotest import render
    >>> render('sha1({{snippet}}.encode("utf-8")+b"{{ salt }}").hexdigest()', snippet="str(a)", salt="1f")
    'sha1(str(a).encode("utf-8")+b"1f").hexdigest()'
    """
    def sub(m):
        if m.group(1) not in values:
            raise ConfigError(f"AUTOTEST template {template!r}: no value for {{{{{m.group(1)}}}}} "
                              f"(it may use {', '.join('{{%s}}' % k for k in values)})")
        return str(values[m.group(1)])
    if "{%" in template or re.search(r"\{\{[^}]*\|", template):
        raise ConfigError(f"AUTOTEST template {template!r}: labkit substitutes {{{{snippet}}}}, {{{{salt}}}}, "
                          "{{value}} and {{message}} only (no Jinja statements or filters)")
    return _PLACEHOLDER.sub(sub, template)


def needs_instantiating(nb):
    """True when a code cell of ``nb`` holds an AUTOTEST directive."""
    return any(c.get("cell_type") == "code" and has_directives(c.get("source", "")) for c in nb.cells)


def _where(path, i, cell):
    gid = core.grade_id(cell)
    return f"{path}: cell {core.cell_number(i)}" + (f" ({gid})" if gid else "")


class _Solution:
    """The solution's kernel, fed one piece of code at a time."""

    def __init__(self, kernel, limits):
        self.kernel, self.limits = kernel, limits
        self.work = new_notebook()
        self.deadline = time.monotonic() + limits.notebook_timeout

    async def run(self, code, what):
        self.work.cells.append(new_code_cell(code))
        k = len(self.work.cells) - 1
        result = (await run_cells(self.kernel, self.work, self.limits, indices=[k], deadline=self.deadline))[k]
        if not result.ok:
            raise NotebookError(f"{what} failed when the solution ran to compute the AUTOTEST values: "
                                f"{result.message}")
        return result.outputs

    async def dispatch(self, code, what):
        for out in await self.run(code, what):
            if out.get("output_type") == "execute_result":
                text = out.get("data", {}).get("text/plain", "")
                text = "".join(text) if isinstance(text, list) else text
                return text.strip('"').strip("'")  # nbgrader's python sanitizer
        return None

    async def value(self, expr, what):
        code = (f'(lambda v: __import__("IPython.display", fromlist=["display"]).display(\n'
                f'    {{"{_MIME}": v}} if isinstance(v, str) else {{"{_MIME_TYPE}": type(v).__name__}}, raw=True))(\n'
                f"{expr}\n)")
        for out in await self.run(code, what):
            data = out.get("data", {})
            if _MIME in data:
                return "".join(data[_MIME]) if isinstance(data[_MIME], list) else data[_MIME]
            if _MIME_TYPE in data:
                raise NotebookError(f"{what}: the hash template gave a {data[_MIME_TYPE]}, not a str")
        raise NotebookError(f"{what}: the solution's kernel showed no value")


async def _instantiate_cell(sol, templates, path, i, cell):
    """The source of test cell ``i`` with its directives replaced by checks (running what comes before)."""
    where = _where(path, i, cell)
    directives = {d.line: d for d in parse_directives(cell.source, where)}
    salt = int(hashlib.sha256((cell.source + str(i)).encode("utf-8")).hexdigest(), 16) % 10**6
    out, pending = [], []
    setup_any = setup_visible = False
    hidden_lines = {n + 1 for a, b in core.regions(cell.source, core.BEGIN_HIDDEN, core.END_HIDDEN)
                    for n in range(a + 1, b)}  # 1-based numbers of the lines inside a hidden region
    for n, line in enumerate(cell.source.split("\n"), 1):
        hidden = n in hidden_lines
        if n not in directives:
            out.append(line)
            pending.append(line)
            continue
        await sol.run("\n".join(pending), f"{where}: the code before line {n}")
        pending = []
        if templates.setup and (not setup_visible if not hidden else not setup_any):
            out.append(templates.setup)
            if not setup_any:
                await sol.run(templates.setup, f"{where}: the setup template of {templates.path}")
            setup_any, setup_visible = True, setup_visible or not hidden
        for snippet in directives[n].snippets:
            what = f"{where}: line {n}: AUTOTEST {snippet!r}"
            salt += 1
            kind = await sol.dispatch(render(templates.dispatch, snippet=snippet), what)
            for test, fail in templates.by_type.get(kind, templates.by_type["default"]):
                expr = render(render(templates.hash, snippet=render(templates.normalize, snippet=test),
                                     salt=hex(salt)[2:]), snippet=snippet)
                value = await sol.value(expr, what)
                if any(c in value for c in '"\\\n\r'):
                    raise NotebookError(f"{what}: the hash template gave {value[:40]!r}, which cannot be written "
                                        "into a test (a quote, backslash or line break)")
                message = render(fail, snippet=snippet).replace('"', '\\"')
                check = render(templates.check, snippet=expr, value=value, message=message)
                try:
                    compile(check, "<AUTOTEST>", "exec")
                except SyntaxError as exc:
                    raise NotebookError(f"{what}: the check written for it is not valid Python ({exc.msg}): "
                                        f"{check[:200]}") from None
                out.append(check)
            out.append("")  # nbgrader's blank line after each snippet's checks
    if templates.success:
        out.append(templates.success)
        pending.append(templates.success)
    await sol.run("\n".join(pending), f"{where}: the code after its last AUTOTEST line")
    return "\n".join(out)


async def _instantiate(nb, path, templates, limits, data_dir):
    last = max(i for i, c in enumerate(nb.cells) if c.cell_type == "code" and has_directives(c.source))
    kernel = await Kernel(limits, data_dir).start()
    try:
        sol = _Solution(kernel, limits)
        for i, cell in enumerate(nb.cells[:last + 1]):
            if cell.cell_type != "code" or not cell.source:
                continue
            if not has_directives(cell.source):
                await sol.run(cell.source, _where(path, i, cell))
            elif not core.is_test(cell):
                raise NotebookError(f"{_where(path, i, cell)}: AUTOTEST directives are only for test cells "
                                    "(nbgrader 'grade' true, 'solution' false)")
            else:
                cell.source = await _instantiate_cell(sol, templates, path, i, cell)
    finally:
        await kernel.close()
    return nb


def instantiate(nb, path="notebook", templates=None, limits=None):
    """``nb`` with every AUTOTEST directive replaced by hashed checks computed from the solution.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The solution notebook (not changed).
    path : str or path-like, optional
        Its file: the solution runs in a copy of that folder's data files,
        and the ``autotests.yml`` is looked for from there. Messages name it.
    templates : Templates, optional
        Use these instead of :func:`load_templates` ``(path, kernel)``.
    limits : Limits, optional
        For the solution's kernel (default :data:`SOLUTION_LIMITS`).

    Returns
    -------
    nb : nbformat.NotebookNode
        A copy; ``nb`` itself when it has no directive.

    Raises
    ------
    NotebookError
        If a directive does not parse, sits outside a test cell, or the
        solution fails before or while computing a value (the message names
        the cell, the line and the snippet).
    ConfigError
        If the ``autotests.yml`` is broken.

    Examples
    --------
    The solution runs in a kernel (a second or two), so the last lines are not run here:

    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> from labkit.grading.autotest import instantiate
    >>> ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}
    >>> nb = new_notebook(cells=[
    ...     new_code_cell("a = 5", metadata=ng("set-a", solution=True)),
    ...     new_code_cell("### HASHED AUTOTEST a", metadata=ng("a-test", grade=True, points=1))])
    >>> print(instantiate(nb).cells[1].source)  # doctest: +SKIP
    from hashlib import sha1
    assert sha1(str(type(a)).encode("utf-8")+b"...").hexdigest() == "...", "type of a is not int. ..."
    assert sha1(str(a).encode("utf-8")+b"...").hexdigest() == "...", "value of a is not correct"
    <BLANKLINE>
    print('Success!')
    """
    if not needs_instantiating(nb):
        return nb
    path = os.fspath(path)
    kernel = nb.get("metadata", {}).get("kernelspec", {}).get("name") or "python3"
    templates = templates or load_templates(path if os.path.isfile(path) else None, kernel)
    data_dir = os.path.dirname(os.path.abspath(path)) if os.path.isfile(path) else None
    return asyncio.run(_instantiate(copy.deepcopy(nb), path, templates, limits or SOLUTION_LIMITS, data_dir))

