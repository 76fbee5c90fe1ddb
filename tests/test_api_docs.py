"""Every public function and class of labkit is documented in numpydoc's form, with examples.

"Public" is what a package exports in ``__all__``. numpydoc's own validator
(``numpydoc.validate``) checks each one; the codes below are the ones labkit holds itself to:
a docstring, every parameter documented and no unknown ones, a Returns section where the code
returns a value, and an Examples section with at least one ``>>>`` line (those run as doctests,
``tests/test_doctests.py``). Public methods of exported classes need a docstring.

One exception, and only one: a function whose body is a single ``return`` (the docstring aside)
needs its summary and its Examples but no Parameters or Returns sections (PR01, RT01), since its
signature and its one line say what those sections would repeat. A Parameters section it does
have is still checked (PR02, PR07).
"""

import ast
import importlib
import inspect
import textwrap

import pytest

numpydoc_validate = pytest.importorskip("numpydoc.validate")

PACKAGES = ["labkit.errors", "labkit.printing", "labkit.kinematics", "labkit.robots", "labkit.motion", "labkit.vision",
            "labkit.learn", "labkit.skills", "labkit.hardware", "labkit.viz", "labkit.grading",
            "labkit.cells"]

#: GL08 no docstring · PR01 a parameter not documented · PR02 an unknown parameter documented ·
#: PR07 a parameter with no description · RT01 no Returns section · EX01 no Examples section ·
#: GL02/GL03 blank lines misplaced (they break the rendered page)
CODES = {"GL08", "PR01", "PR02", "PR07", "RT01", "EX01"}

#: the codes a one-``return`` function is spared: its signature and its line are the documentation
ONE_RETURN_SPARED = {"PR01", "RT01"}


def one_return(obj):
    """Whether ``obj`` is a function whose body, docstring aside, is a single ``return`` statement."""
    if not inspect.isfunction(obj):
        return False
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(obj)))
    except (OSError, TypeError, SyntaxError):
        return False
    func = tree.body[0]
    if not isinstance(func, (ast.FunctionDef, ast.AsyncFunctionDef)):
        return False
    body = func.body
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
            and isinstance(body[0].value.value, str):
        body = body[1:]
    return len(body) == 1 and isinstance(body[0], ast.Return)


def doc_errors(obj, report):
    """The errors of numpydoc's ``report`` on ``obj`` that labkit holds itself to."""
    codes = CODES - ONE_RETURN_SPARED if one_return(obj) else CODES
    if inspect.isclass(obj):
        codes = codes - {"RT01"}   # a class returns an instance
    errors = [f"{code}: {msg}" for code, msg in report["errors"] if code in codes]
    doc = inspect.getdoc(obj) or ""
    if "Examples" in doc and ">>>" not in doc.split("Examples", 1)[1]:
        errors.append("EX: the Examples section has no >>> line to run")
    return errors


def _public():
    items = {}
    for pkg in PACKAGES:
        try:
            module = importlib.import_module(pkg)
        except ModuleNotFoundError as exc:
            if exc.name == pkg:
                continue
            raise
        for name in getattr(module, "__all__", []):
            obj = getattr(module, name)
            if not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue
            qual = f"{obj.__module__}.{obj.__qualname__}"
            items.setdefault(qual, (pkg, name, obj))
    return items


PUBLIC = _public()


@pytest.mark.parametrize("qualname", sorted(PUBLIC))
def test_numpydoc(qualname):
    pkg, name, obj = PUBLIC[qualname]
    # by the defining module's path: "labkit.robots.desktop_arm" names the module, not the function it exports
    report = numpydoc_validate.validate(qualname)
    assert report["type"] in ("function", "type", "_ProtocolMeta"), f"{qualname} resolved to a {report['type']}, not {name}"
    errors = doc_errors(obj, report)
    assert not errors, f"{pkg}.{name} ({qualname}):\n  " + "\n  ".join(errors)


@pytest.mark.parametrize("qualname", sorted(q for q, (_, _, o) in PUBLIC.items() if inspect.isclass(o)))
def test_public_methods_have_docstrings(qualname):
    _, _, cls = PUBLIC[qualname]
    missing = []
    for attr, value in vars(cls).items():
        if attr.startswith("_"):
            continue
        func = value.fget if isinstance(value, property) else getattr(value, "__func__", value)
        if inspect.isfunction(func) and not (func.__doc__ or "").strip():
            missing.append(attr)
    assert not missing, f"{qualname}: public methods without a docstring: {', '.join(missing)}"


# The exception for one-``return`` functions, checked on functions written here.

def _short(x, y):
    """Sum of two lengths in metres.

    Examples
    --------
    >>> _short(1, 2)
    3
    """
    return x + y


def _long(x, y):
    """Sum of two lengths in metres.

    Examples
    --------
    >>> _long(1, 2)
    3
    """
    total = x
    total += y
    return total


def _short_no_example(x, y):
    """Sum of two lengths in metres."""
    return x + y


def _short_unknown_parameter(x):
    """Twice a length in metres.

    Parameters
    ----------
    x : float
        The length.
    y : float
        Not a parameter.

    Examples
    --------
    >>> _short_unknown_parameter(2)
    4
    """
    return 2 * x


def _codes(func):
    report = numpydoc_validate.validate(numpydoc_validate.get_doc_object(func))
    return {e.split(":", 1)[0] for e in doc_errors(func, report)}


def test_one_return_needs_no_parameters_or_returns():
    assert one_return(_short) and not one_return(_long)
    assert _codes(_short) == set()


def test_a_longer_function_still_needs_parameters_and_returns():
    assert {"PR01", "RT01"} <= _codes(_long)


def test_one_return_still_needs_its_example_and_true_parameters():
    assert "EX01" in _codes(_short_no_example)
    assert "PR02" in _codes(_short_unknown_parameter)
