"""Every ``>>>`` example in labkit's docstrings runs, as a reader would paste it.

Each docstring with examples is one test, run in an empty temporary folder with nothing
imported beforehand (an example imports what it uses), ``ELLIPSIS`` and ``NORMALIZE_WHITESPACE``
on, as numpy's own doctests are.
"""

import doctest
import importlib
import pkgutil

import pytest

import labkit


def _modules():
    names = ["labkit"]
    for info in pkgutil.walk_packages(labkit.__path__, "labkit."):
        if info.name.endswith("__main__"):
            continue
        names.append(info.name)
    return sorted(names)


def _doctests():
    finder = doctest.DocTestFinder(exclude_empty=True)
    found = {}
    for name in _modules():
        try:
            module = importlib.import_module(name)
        except ImportError as exc:  # an optional extra missing: its examples cannot run here
            found[name] = exc
            continue
        for test in finder.find(module, name):
            if test.examples and test.name not in found:
                found[test.name] = test
    return found


DOCTESTS = _doctests()


def test_examples_exist():
    ran = [t for t in DOCTESTS.values() if isinstance(t, doctest.DocTest)]
    assert len(ran) >= 100, f"only {len(ran)} docstrings with examples found in labkit"


@pytest.mark.parametrize("name", sorted(DOCTESTS))
def test_docstring_examples(name, tmp_path, monkeypatch):
    test = DOCTESTS[name]
    if isinstance(test, ImportError):
        pytest.skip(f"{name} needs an extra that is not installed: {test}")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    test.globs = {"__name__": test.globs.get("__name__", name)}
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    out = []
    runner.run(test, out=out.append)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed:\n" + "".join(out)
