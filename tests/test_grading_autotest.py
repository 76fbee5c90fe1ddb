"""nbgrader's ### AUTOTEST directives: the parser, the templates, validation, and the solution run.

nbgrader's own AUTOTEST courses (its docs course's ps1_autotest, its autotest
fixtures) are assigned and graded in tests/test_grading_nbgrader.py, against
nbgrader's own output.
"""

import importlib.util
import os
import shutil

import pytest

nbformat = pytest.importorskip("nbformat")
yaml = pytest.importorskip("yaml")

from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook  # noqa: E402

from labkit.errors import ConfigError, NotebookError  # noqa: E402
from labkit.grading import assign as asg  # noqa: E402
from labkit.grading import autotest as at  # noqa: E402
from labkit.grading import notebook as nbk  # noqa: E402
from labkit.grading.directives import has_directives, parse_directives  # noqa: E402

KERNEL = {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}}


def ng(gid, **kw):
    return {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}


def lab(test_source, answer="a = 5\nb = 'hello'\ndef f(x):\n    return 2 * x", test_meta=None):
    return new_notebook(metadata=KERNEL, cells=[
        new_markdown_cell("Set `a`, `b` and write `f`."),
        new_code_cell("### BEGIN SOLUTION\n" + answer + "\n### END SOLUTION", metadata=ng("answer", solution=True)),
        new_code_cell(test_source, metadata=test_meta or ng("answer-test", grade=True, points=1))])


# ----------------------------------------------------------------- the parser

def test_directives_parse_as_nbgrader_reads_them():
    """The spellings of nbgrader's own autotest-multi fixture, and labkit's stricter ';' split."""
    src = "\n".join([
        "# a comment, then the directives",
        "### AUTOTEST type(a); str(a); a == \"5\";",
        "### AUTOTEST a                        ",
        "#AUTOTEST a", "# AUTOTEST a", "## AUTOTEST a", "#        AUTOTEST a", "# # # # AUTOTEST a",
        "### HASHED AUTOTEST squares(3)", "#HASHED AUTOTEST f('x;y'); g([1, 2])",
        "print('AUTOTEST is not a directive here')", "x = 1  # nor AUTOTEST here"])
    got = [(d.line, d.hashed, d.snippets) for d in parse_directives(src)]
    assert got == [(2, False, ["type(a)", "str(a)", 'a == "5"'])] + [(n, False, ["a"]) for n in range(3, 9)] + [
        (9, True, ["squares(3)"]), (10, True, ["f('x;y')", "g([1, 2])"])]
    assert has_directives(src) and not has_directives("print('AUTOTEST')\nx = 1  # AUTOTEST")


@pytest.mark.parametrize("line, why", [
    ("### AUTOTEST", "names nothing to check"),
    ("### AUTOTEST ;  ;", "names nothing to check"),
    ("### AUTOTEST squares(1", "'squares(1' in '### AUTOTEST squares(1' is not a Python expression"),
    ("### AUTOTEST x = 1", "'x = 1' in '### AUTOTEST x = 1' is not a Python expression"),
    ("### AUTOTEST f('a;b", "is not a Python expression"),
])
def test_a_bad_directive_is_refused_naming_the_cell_and_line(tmp_path, line, why):
    nb = lab("assert a == 5\n" + line)
    with pytest.raises(NotebookError) as err:
        parse_directives(nb.cells[2].source, "lab.ipynb: cell 3 (answer-test)")
    assert str(err.value).startswith("lab.ipynb: cell 3 (answer-test): line 2: ") and why in str(err.value)
    problems = nbk.validate_notebook(nb, "lab.ipynb")  # labkit validate says the same
    assert [(p.cell, p.grade_id, p.rule) for p in problems] == [(2, "answer-test", None)], problems
    assert problems[0].message.startswith("line 2: ") and why in problems[0].message
    # assign refuses, naming nb.cells[2] as JupyterLab numbers it (from 1)
    with pytest.raises(NotebookError, match=r"lab\.ipynb: cell 3 \(answer-test\): line 2: "):
        asg.make_exercise(nb, "lab.ipynb")


def test_directives_belong_in_test_cells_and_never_reach_an_exercise():
    nb = lab("assert a == 5")
    nb.cells[1].source += "\n### AUTOTEST a"  # in an answer cell
    msgs = [p.message for p in nbk.validate_notebook(nb, "lab.ipynb") if p.cell == 1]
    assert msgs == ["### AUTOTEST directive in a cell that is not a test cell (grade true, solution false)"]
    student = lab("### AUTOTEST a")
    assert any(p.message == "### AUTOTEST directive in a student notebook (run labkit assign)"
               for p in nbk.validate_notebook(student, exercise=True))
    with pytest.raises(NotebookError, match="still holds ### AUTOTEST directives"):
        asg.exercise_cell(student.cells[2])  # a cell nobody instantiated is never copied as it is


# -------------------------------------------------------------- the templates

def test_the_default_templates_are_nbgraders():
    """labkit ships nbgrader's documented python3 templates (the oracle: the installed nbgrader's file)."""
    theirs = os.path.join(os.path.dirname(importlib.util.find_spec("nbgrader").origin),
                          "docs", "source", "user_guide", "autotests.yml")
    with open(theirs) as f, open(at.DEFAULT_TEMPLATES) as g:
        assert yaml.safe_load(g)["python3"] == yaml.safe_load(f)["python3"]
    t = at.load_templates(None, "python")  # the kernel nbgrader's older notebooks name
    assert t.kernel == "python3" and t.path == at.DEFAULT_TEMPLATES and "default" in t.by_type


def test_autotests_yml_is_found_beside_the_lab_then_in_the_course(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    os.makedirs("course/source/ps1")
    open("course/nbgrader_config.py", "w").close()
    nb_path = "course/source/ps1/problem1.ipynb"
    assert at.find_templates(nb_path) is None and at.load_templates(nb_path).path == at.DEFAULT_TEMPLATES
    shutil.copy(at.DEFAULT_TEMPLATES, "autotests.yml")  # above the course root: never read
    assert at.find_templates(nb_path) is None
    shutil.copy(at.DEFAULT_TEMPLATES, "course/autotests.yml")
    assert at.find_templates(nb_path) == "course/autotests.yml"
    shutil.copy(at.DEFAULT_TEMPLATES, "course/source/ps1/autotests.yml")
    assert at.find_templates(nb_path) == "course/source/ps1/autotests.yml"


def _yml(tmp_path, text):
    (tmp_path / "autotests.yml").write_text(text)
    return str(tmp_path / "lab.ipynb")


def test_a_course_yml_without_a_hash_borrows_nbgraders(tmp_path):
    path = _yml(tmp_path, "python3:\n  setup: 'import math'\n  dispatch: 'type({{snippet}})'\n"
                          "  normalize: 'str({{snippet}})'\n"
                          "  check: 'assert {{snippet}} == \"{{value}}\", \"{{message}}\"'\n"
                          "  templates:\n    default:\n      - test: '{{snippet}}'\n"
                          "        fail: 'wrong {{snippet}}'\n")
    t = at.load_templates(path)
    default = at.load_templates()
    assert t.path == str(tmp_path / "autotests.yml") and t.hash == default.hash
    assert t.setup == "import math\n" + default.setup and t.success is None
    assert t.by_type == {"default": [("{{snippet}}", "wrong {{snippet}}")]}


@pytest.mark.parametrize("text, why", [
    ("python3: [", "not valid YAML"),
    ("ir:\n  check: x\n", "no section for the kernel 'python3' (nor python3, python); it has ir"),
    ("python3:\n  check: 'x'\n  dispatch: 'd'\n  normalize: 'n'\n", "python3.templates must be a mapping"),
    ("python3:\n  dispatch: 'd'\n  normalize: 'n'\n  templates: {default: [{test: t, fail: f}]}\n",
     "python3.check must be a non-empty string of code"),
    ("python3:\n  check: c\n  dispatch: d\n  normalize: n\n  templates: {default: [{test: t}]}\n",
     "python3.templates.default must be a list of {test: code, fail: message} entries"),
])
def test_a_broken_autotests_yml_is_refused_naming_the_key(tmp_path, text, why):
    with pytest.raises(ConfigError) as err:
        at.load_templates(_yml(tmp_path, text))
    assert str(err.value).startswith(str(tmp_path / "autotests.yml")) and why in str(err.value)


def test_render_substitutes_four_names_once_and_refuses_other_jinja():
    assert at.render("str({{snippet}})", snippet="type({{snippet}})") == "str(type({{snippet}}))"  # one pass
    assert at.render("{{ value }}-{{message}}", value="1", message="m") == "1-m"
    with pytest.raises(ConfigError, match=r"no value for \{\{salt\}\}"):
        at.render("{{salt}}", snippet="a")
    with pytest.raises(ConfigError, match="no Jinja statements or filters"):
        at.render("{% if x %}{{snippet}}{% endif %}", snippet="a")
    with pytest.raises(ConfigError, match="no Jinja statements or filters"):
        at.render("{{snippet | upper}}", snippet="a")


# ------------------------------------------------------- running the solution

def test_instantiated_checks_hash_what_the_solution_computes(tmp_path):
    """Each check compares a salted sha1 of the expression with the solution's: recomputed here by hand."""
    import hashlib
    import re
    (tmp_path / "nbgrader_config.py").touch()  # the course root: no autotests.yml above it is read
    nb = lab('"""a, b and f"""\n### AUTOTEST a; f(3)\n### BEGIN HIDDEN TESTS\n### HASHED AUTOTEST b\n'
             '### END HIDDEN TESTS\n### AUTOTEST f(-1)')
    nbk.write_notebook(nb, tmp_path / "lab.ipynb")
    out = at.instantiate(nb, str(tmp_path / "lab.ipynb"))
    assert out is not nb and nb.cells[2].source.count("AUTOTEST") == 3  # the solution is not changed
    src = out.cells[2].source
    assert "AUTOTEST" not in src and src.endswith("print('Success!')")
    env = {"a": 5, "b": "hello", "f": lambda x: 2 * x}
    checks = re.findall(r'^assert sha1\((.*)\.encode\("utf-8"\)\+b"([0-9a-f]+)"\)\.hexdigest\(\) == '
                        r'"""([0-9a-f]{40})""", """(.*)"""$', src, flags=re.M)
    assert len(checks) == 2 + 2 + 2 + 4  # int: type, value (a, f(3), f(-1)); str: type, len, lower, value (b)
    for expr, salt, digest, message in checks:
        want = hashlib.sha1(str(eval(expr, env)).encode("utf-8") + salt.encode()).hexdigest()
        assert digest == want, (expr, message)
    for value in ("'hello'", '"""5"""', '"""6"""', '"""-2"""'):  # no expected value in clear
        assert value not in src
    ex = asg.make_exercise(nb, str(tmp_path / "lab.ipynb"))  # the hidden checks leave with their region
    visible = ex.cells[2].source
    assert visible.count("from hashlib import sha1") == 1 and "(b)" not in visible and "f(-1)" in visible
    kept, inside = [], False
    for line in src.split("\n"):  # what the student sees: all but the hidden region
        inside = (inside or "BEGIN HIDDEN TESTS" in line) and "END HIDDEN TESTS" not in line
        if not inside and "HIDDEN TESTS" not in line:
            kept.append(line)
    assert kept == visible.split("\n")
    exec(compile(visible, "<test>", "exec"), dict(env))  # the solution's own names pass them
    with pytest.raises(AssertionError, match="value of f.3. is not correct"):
        exec(compile(visible, "<test>", "exec"), dict(env, f=lambda x: x + 2))


@pytest.mark.parametrize("test_source, answer, why", [
    ("### AUTOTEST missing_name", None, r"cell 3 \(answer-test\): line 1: AUTOTEST 'missing_name' failed when the "
                                        r"solution ran to compute the AUTOTEST values: NameError"),
    ("x = 1 / 0\n### AUTOTEST a", None, r"cell 3 \(answer-test\): the code before line 2 failed .*ZeroDivisionError"),
    ("### AUTOTEST a", "a = 5\nraise RuntimeError('broken solution')", r"cell 2 \(answer\) failed .*broken solution"),
])
def test_a_solution_that_fails_is_refused_naming_where(tmp_path, test_source, answer, why):
    nb = lab(test_source, **({"answer": answer} if answer else {}))
    with pytest.raises(NotebookError, match=why):
        at.instantiate(nb, str(tmp_path / "lab.ipynb"))


def test_a_hash_template_must_give_text(tmp_path):
    path = _yml(tmp_path, "python3:\n  hash: 'len({{snippet}} + \"{{salt}}\")'\n  dispatch: 'type({{snippet}})'\n"
                          "  normalize: 'str({{snippet}})'\n  check: 'assert {{snippet}} == {{value}}'\n"
                          "  templates:\n    default:\n      - test: '{{snippet}}'\n        fail: 'wrong'\n")
    nbk.write_notebook(lab("### AUTOTEST a"), path)
    with pytest.raises(NotebookError, match="the hash template gave a int, not a str"):
        at.instantiate(nbk.read_notebook(path), path)


def test_assign_check_of_an_autotest_lab_is_in_sync_and_a_new_yml_regrades(tmp_path):
    """The same solution gives the same checks (CI's assign --check); changed templates regrade."""
    from labkit.grading.grade import grade
    sol_dir = tmp_path / "solutions"
    (tmp_path / "nbgrader_config.py").touch()  # the course root
    nbk.write_notebook(lab("### AUTOTEST a; f(2)"), sol_dir / "lab.ipynb")
    asg.assign(str(sol_dir), str(tmp_path / "exercises"))
    assert asg.check_assign(str(sol_dir), str(tmp_path / "exercises")) == []
    ex = nbk.read_notebook(str(tmp_path / "exercises" / "lab.ipynb"))
    ex.cells[1].source = "a = 5\nb = 'hello'\ndef f(x):\n    return x * 2"
    nbk.write_notebook(ex, tmp_path / "subs" / "ana.ipynb")
    out = str(tmp_path / "grades.csv")
    first = grade(str(sol_dir / "lab.ipynb"), [str(tmp_path / "subs")], out=out, sandbox=False)
    assert first["submissions"]["ana"]["score"] == 1 and first["run"] == {"graded": 1, "skipped": 0}
    assert grade(str(sol_dir / "lab.ipynb"), [str(tmp_path / "subs")], out=out, sandbox=False)["run"]["skipped"] == 1
    with open(at.DEFAULT_TEMPLATES) as f:  # the course's own templates: other messages, so other checks
        (tmp_path / "autotests.yml").write_text(f.read().replace("is not correct", "is wrong"))
    again = grade(str(sol_dir / "lab.ipynb"), [str(tmp_path / "subs")], out=out, sandbox=False)
    assert again["run"] == {"graded": 1, "skipped": 0} and again["submissions"]["ana"]["score"] == 1
    assert asg.check_assign(str(sol_dir), str(tmp_path / "exercises")) == [
        f"differs: {tmp_path / 'exercises' / 'lab.ipynb'}"]
