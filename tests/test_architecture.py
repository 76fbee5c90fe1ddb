"""labkit's import graph has no circle: a module never imports, however indirectly, a module that imports it.

The graph is read from the source (``ast``), every ``import labkit...`` in a module counted, at the top or inside
a function alike: a lazy import hides a circle from Python's import machinery, not from the reader. An edge goes
to the most specific labkit module named (``from labkit.hardware.safety import x`` -> ``labkit.hardware.safety``;
``from labkit.hardware import x`` -> the submodule ``x`` if there is one, else the package).
"""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "labkit"


def _modules():
    mods = {}
    for p in ROOT.rglob("*.py"):
        parts = p.relative_to(ROOT.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        mods[name] = p
    return mods


def import_graph():
    """{module: {labkit modules it imports}} over every .py file of labkit."""
    mods = _modules()

    def resolve(name):
        while name and name not in mods:
            name = name.rpartition(".")[0]
        return name or None

    graph = {}
    for m, p in mods.items():
        deps = set()
        for node in ast.walk(ast.parse(p.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                deps |= {resolve(a.name) for a in node.names if a.name.split(".")[0] == "labkit"}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").split(".")[0] == "labkit":
                for a in node.names:
                    full = f"{node.module}.{a.name}"
                    deps.add(full if full in mods else resolve(node.module))
        graph[m] = deps - {None, m}
    return graph


def circles(graph):
    """Strongly connected components of more than one module (Tarjan), each sorted."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_labkit_has_no_import_circle():
    found = circles(import_graph())
    assert not found, "import circles (each: modules that import one another): " + "; ".join(map(str, found))


def test_the_circle_finder_finds_one():
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert circles({"a": {"b"}, "b": set()}) == []
    g = import_graph()
    assert "labkit.kinematics.chain" in g["labkit.kinematics"]  # the package re-exports Chain


def _floor(module):
    """The package (or top-level module) a labkit module belongs to: labkit.vision.camera -> vision."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "labkit"


def test_every_import_keeps_to_the_rules():
    """``labkit.IMPORT_RULES`` is where the floors are written down; every import, lazy ones included, keeps to it."""
    from labkit import IMPORT_RULES

    broken = []
    for module, deps in sorted(import_graph().items()):
        here = _floor(module)
        if here == "labkit":
            continue
        assert here in IMPORT_RULES, f"{module}: its package {here!r} has no entry in labkit.IMPORT_RULES"
        for dep in sorted(deps):
            there = _floor(dep)
            if there not in (here, "labkit") and there not in IMPORT_RULES[here]:
                broken.append(f"{module} -> {dep} ({here} may import: {', '.join(sorted(IMPORT_RULES[here])) or 'nothing'})")
    assert not broken, "imports that break labkit.IMPORT_RULES:\n  " + "\n  ".join(broken)


def test_the_rules_are_a_ladder():
    """The rules themselves have no circle: no two packages may import each other, however indirectly."""
    from labkit import IMPORT_RULES

    assert not circles({k: set(v) for k, v in IMPORT_RULES.items()})
    assert "hardware" not in IMPORT_RULES["vision"] | IMPORT_RULES["learn"] | IMPORT_RULES["skills"]
    assert "viz" not in IMPORT_RULES["vision"] | IMPORT_RULES["learn"] | IMPORT_RULES["skills"]


def test_the_rule_checker_catches_a_broken_rule(tmp_path, monkeypatch):
    """Rules without the one validation module for vision report vision's imports of it (the checker can fail)."""
    import labkit

    rules = dict(labkit.IMPORT_RULES)
    monkeypatch.setattr(labkit, "IMPORT_RULES", {**rules, "vision": rules["vision"] - {"_checks"}})
    try:
        test_every_import_keeps_to_the_rules()
    except AssertionError as exc:
        assert "labkit.vision.camera -> labkit._checks" in str(exc), str(exc)
    else:
        raise AssertionError("labkit.vision.camera imports labkit._checks, and rules without it were not broken")


def _own_returns(func):
    """Return statements of ``func`` itself, not of functions defined inside it."""
    out, todo = [], list(func.body)
    while todo:
        node = todo.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            continue
        if isinstance(node, ast.Return):
            out.append(node)
        todo.extend(ast.iter_child_nodes(node))
    return out


def test_one_meaning_per_name():
    """``fit`` fits in place and returns ``self`` (no classmethod constructor called fit); one pixel->table name;
    ``jacob0``, not ``jacobian``, on every robot."""
    fits, stale, seen = [], [], 0
    for p in ROOT.rglob("*.py"):
        tree = ast.parse(p.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef) and node.name == "fit":
                seen += 1
                decorators = {ast.unparse(d) for d in node.decorator_list}
                returns = _own_returns(node)
                if decorators & {"classmethod", "staticmethod"} or not returns or not all(
                        isinstance(r.value, ast.Name) and r.value.id == "self" for r in returns):
                    fits.append(f"{p.relative_to(ROOT.parent)}:{node.lineno}")
            if isinstance(node, ast.FunctionDef) and node.name in ("pixel_to_plane", "pixel_to_cartesian", "jacobian"):
                stale.append(f"{p.relative_to(ROOT.parent)}:{node.lineno} {node.name}")
    assert fits == [], f"fit that does not return self: {fits}"
    assert stale == [], f"old names back: {stale}"
    assert seen >= 8, f"only {seen} fit methods found: the scan is not reading labkit"


def test_every_import_inside_a_function_says_why():
    """Imports sit at the top of a file; one kept inside a function (an optional extra, the Pi's footprint)
    carries a ``lazy:`` comment on its line or on the import block's lines just above it."""
    silent = []
    for p in sorted(ROOT.rglob("*.py")):
        lines = p.read_text(encoding="utf-8").splitlines()
        for func in ast.walk(ast.parse("\n".join(lines))):
            if not isinstance(func, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(func):
                if not isinstance(node, (ast.Import, ast.ImportFrom)):
                    continue
                k, said = node.lineno - 1, False
                while k >= 0:
                    text = lines[k].strip()
                    if "lazy" in text.split("#", 1)[-1] and "#" in text:
                        said = True
                        break
                    if k < node.lineno - 1 and not (text.startswith(("import ", "from ", "#")) or text == ""):
                        break
                    k -= 1
                if not said:
                    silent.append(f"{p.relative_to(ROOT.parent)}:{node.lineno}: {lines[node.lineno - 1].strip()}")
    assert not silent, "imports inside functions with no 'lazy:' reason:\n  " + "\n  ".join(silent)


def test_the_readme_map_names_every_package_in_the_rules():
    """README's Layout table repeats the floors for readers; it may not drift from labkit.IMPORT_RULES."""
    import re

    from labkit import IMPORT_RULES

    text = (ROOT.parent / "README.md").read_text(encoding="utf-8")
    table = text.split("## Layout", 1)[1].split("\n## ", 1)[0]
    named = set(re.findall(r"`([a-z_]+)`", "\n".join(l for l in table.splitlines() if l.startswith("| "))))
    assert set(IMPORT_RULES) - {"__main__"} <= named, f"README's map lacks {set(IMPORT_RULES) - named - {'__main__'}}"
    assert named <= set(IMPORT_RULES), f"README's map names packages the rules do not know: {named - set(IMPORT_RULES)}"


def _robot_classes():
    """Names of the concrete classes the robot registry builds, and their labkit bases (DesktopArm, Chain, ...)."""
    from labkit.robots import MODELS, robot_model

    return {c.__name__ for key in MODELS for c in type(robot_model(key)).__mro__ if c.__module__.startswith("labkit.")}


def isinstance_checks(tree, classes):
    """Line numbers of the ``isinstance(x, C)`` calls in ``tree`` whose class (or one in a tuple of them) is named in
    ``classes``, written plainly or as an attribute (``labkit.robots.ParallelScara``)."""
    def named(node):
        if isinstance(node, ast.Tuple):
            return set().union(*(named(e) for e in node.elts)) if node.elts else set()
        return {node.id} if isinstance(node, ast.Name) else {node.attr} if isinstance(node, ast.Attribute) else set()

    return sorted(node.lineno for node in ast.walk(tree)
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "isinstance"
            and len(node.args) == 2 and named(node.args[1]) & classes)


def test_no_isinstance_on_a_robot_class_outside_robots():
    """Views, the pendant, the demo, URDF export and the maker tools look a model up in ``labkit.robots.MODELS``
    (its ``model_key``) or ask a protocol what it can do; only ``labkit/robots/`` may ask which class a model is."""
    classes = _robot_classes()
    assert {"DesktopArm", "ParallelScara", "Chain"} <= classes, classes
    found = []
    for p in sorted(ROOT.rglob("*.py")):
        if p.relative_to(ROOT).parts[0] == "robots":
            continue
        found += [f"{p.relative_to(ROOT.parent)}:{n}" for n in isinstance_checks(ast.parse(p.read_text("utf-8")), classes)]
    assert not found, "isinstance on a robot class outside labkit/robots/ (use the registry or a protocol):\n  " + \
        "\n  ".join(found)


def test_the_isinstance_scan_finds_one():
    tree = ast.parse("if isinstance(r, (int, labkit.robots.ParallelScara)) or isinstance(r, SteppedModel):\n    pass\n"
                     "ok = isinstance(r, DesktopArm)")
    assert isinstance_checks(tree, {"ParallelScara", "DesktopArm"}) == [1, 3]


_DELIMITERS = {"BEGIN_SOLUTION", "END_SOLUTION", "BEGIN_HIDDEN", "END_HIDDEN", "BEGIN_MARK_SCHEME", "END_MARK_SCHEME"}
#: what may take a delimiter outside labkit.grading.core: its scanner's functions, and tuples handed to them
_SCANNER_CALLS = {"regions", "region_texts", "replace_regions", "marker_problems", "has_marker", "checker_source"}


def scanner_bypasses(tree):
    """Lines where a nbgrader delimiter is used other than as an argument of one of core's region functions."""
    ok = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", None)
            if name in _SCANNER_CALLS:
                ok |= {id(a) for a in node.args}
        elif isinstance(node, (ast.For, ast.comprehension)) and isinstance(node.iter, ast.Tuple):
            ok |= {id(e) for t in node.iter.elts for e in (t.elts if isinstance(t, ast.Tuple) else [t])}
    bad = []
    for node in ast.walk(tree):
        name = node.attr if isinstance(node, ast.Attribute) else node.id if isinstance(node, ast.Name) else None
        if name in _DELIMITERS and id(node) not in ok and isinstance(getattr(node, "ctx", None), ast.Load):
            bad.append(node.lineno)
    return bad


def test_one_region_scanner():
    """nbgrader's regions are found by labkit.grading.core alone: no module scans lines for a delimiter itself."""
    found = []
    for p in sorted((ROOT / "grading").glob("*.py")):
        if p.name == "core.py":
            continue
        found += [f"{p.name}:{n}" for n in scanner_bypasses(ast.parse(p.read_text(encoding="utf-8")))]
    assert not found, f"delimiters used outside labkit.grading.core's scanner: {found}"


def test_the_scanner_scan_finds_one():
    """A loop of its own over the lines (as assign.py, grade.py and questions.py each had) is found."""
    mine = ("def hidden(source):\n    for line in source.split('\\n'):\n"
            "        if core.BEGIN_HIDDEN in line:\n            yield line\n")
    assert scanner_bypasses(ast.parse(mine)) == [3]
    assert scanner_bypasses(ast.parse("core.region_texts(s, core.BEGIN_HIDDEN, core.END_HIDDEN)")) == []


def learners_off_the_base(trees):
    """Classes that define ``fit`` but do not reach ``Estimator`` through their bases (by name, across ``trees``)."""
    bases, fits = {}, set()
    for tree in trees:
        for node in ast.walk(tree):
            if isinstance(node, ast.ClassDef):
                bases[node.name] = {b.attr if isinstance(b, ast.Attribute) else getattr(b, "id", None) for b in node.bases}
                if any(isinstance(m, ast.FunctionDef) and m.name == "fit" for m in node.body):
                    fits.add(node.name)

    def reaches(name, seen=()):
        return name == "Estimator" or any(b not in seen and reaches(b, (*seen, name)) for b in bases.get(name, ()))
    return sorted(c for c in fits if not reaches(c))


def test_every_learner_subclasses_the_estimator_base():
    """Every class of labkit with a ``fit`` (the CNN, the autoencoder, the detectors, the SVMs, the DMP, the
    calibrations) takes its parameters, ``repr`` and fitted check from ``labkit._estimator.Estimator``."""
    trees = [ast.parse(p.read_text("utf-8")) for p in sorted(ROOT.rglob("*.py"))]
    fits = [n.name for t in trees for n in ast.walk(t) if isinstance(n, ast.ClassDef)
            and any(isinstance(m, ast.FunctionDef) and m.name == "fit" for m in n.body)]
    assert len(fits) >= 12, f"the scan found only {fits}"
    assert learners_off_the_base(trees) == []


def test_the_learner_scan_finds_one():
    tree = ast.parse("class Estimator: pass\nclass _T(OutlierMixin, Estimator): pass\n"
                     "class Good(_T):\n    def fit(self, X): return self\n"
                     "class Stray:\n    def fit(self, X): return self\n")
    assert learners_off_the_base([tree]) == ["Stray"]
