"""labkit.grading without kernels: format, validation, assign, grade tables, wheel."""

import glob
import json
import os
import re
import subprocess
import sys
import zipfile

import pytest

nbformat = pytest.importorskip("nbformat")

from grading_helpers import FIXTURES, build, gid, make_lab  # noqa: E402

from labkit.cli import main  # noqa: E402
from labkit.errors import GradingError, NotebookError  # noqa: E402
from labkit.grading import assign as asg  # noqa: E402
from labkit.grading import core  # noqa: E402
from labkit.grading import notebook as nbk  # noqa: E402
from labkit.grading import results as res  # noqa: E402
from labkit.grading.lab import _partial, build_graded, Lab  # noqa: E402
from labkit.grading.submissions import student_id  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture
def lab(tmp_path):
    return make_lab(str(tmp_path / "solutions"))


def test_committed_fixture_is_what_build_writes(tmp_path):
    build.write(str(tmp_path))
    for name in ("lab_demo.ipynb", "lab_other.ipynb", "points.csv"):
        assert (tmp_path / name).read_bytes() == open(os.path.join(FIXTURES, name), "rb").read(), name


def test_import_labkit_stays_light():
    code = "import sys, labkit, labkit.cli, labkit.grading; labkit.cli.build_parser(); " \
           "print(sorted(m for m in ('nbformat', 'nbclient', 'jupyter_client') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


# ------------------------------------------------------------------ validation

def test_fixture_lab_validates(lab, capsys):
    assert nbk.validate_paths([lab]) == []
    assert main(["validate", os.path.dirname(lab)]) == 0


def _broken(lab, edit):
    nb = nbk.read_notebook(lab)
    edit(nb)
    return nbk.validate_notebook(nb, "lab.ipynb")


def _cell(nb, grade_id):
    return next(i for i, c in enumerate(nb.cells) if gid(c) == grade_id)


@pytest.mark.parametrize("case, target, pattern", [
    ("duplicate_id", "centroid", "duplicate grade_id"),
    ("no_points", "wrap-visible", "without 'points'"),
    ("bad_points", "wrap-visible", "must be a number"),
    ("unclosed", "rot2d", "never closed"),
    ("nested", "rot2d", "nested"),
    ("stray_end", "rot2d-tests", "no matching"),
    ("outputs", "rot2d-tests", "committed outputs"),
    ("exec_count", "rot2d-tests", "execution count"),
    ("solution_outside", "rot2d-tests", "not an answer cell"),
    ("hidden_outside", "rot2d", "not a test cell"),
    ("schema", "rot2d", "schema_version"),
    ("no_grade_id", "rot2d", "without a grade_id"),
])
def test_validate_catches_each_problem(lab, case, target, pattern):
    def edit(nb):
        i = _cell(nb, target)
        c = nb.cells[i]
        meta = c.metadata.nbgrader
        if case == "duplicate_id":
            nb.cells[_cell(nb, "wrap")].metadata.nbgrader["grade_id"] = "centroid"
        elif case == "no_points":
            del meta["points"]
        elif case == "bad_points":
            meta["points"] = "two"
        elif case == "unclosed":
            c.source = c.source.replace("### END SOLUTION", "")
        elif case == "nested":
            c.source = c.source.replace("    c, s", "    ### BEGIN SOLUTION\n    c, s")
        elif case == "stray_end":
            c.source += "\n### END HIDDEN TESTS"
        elif case == "outputs":
            c.outputs = [nbformat.v4.new_output("stream", text="hi")]
        elif case == "exec_count":
            c.execution_count = 3
        elif case == "solution_outside":
            c.source += "\n### BEGIN SOLUTION\nx = 1\n### END SOLUTION"
        elif case == "hidden_outside":
            c.source += "\n### BEGIN HIDDEN TESTS\nassert 1\n### END HIDDEN TESTS"
        elif case == "schema":
            meta["schema_version"] = 1
        elif case == "no_grade_id":
            del meta["grade_id"]
    problems = _broken(lab, edit)
    hits = [p for p in problems if re.search(pattern, p.message)]
    assert hits, problems
    nb = nbk.read_notebook(lab)
    index = _cell(nb, target) if case != "duplicate_id" else _cell(nb, "wrap")
    assert hits[0].cell == index
    if case != "no_grade_id":
        assert hits[0].grade_id == (target if case != "duplicate_id" else "centroid")
        assert f"cell {index + 1} ({hits[0].grade_id})" in str(hits[0])  # JupyterLab numbers cells from 1


def test_validate_kernelspec_and_cli_exit(lab, tmp_path, capsys):
    nb = nbk.read_notebook(lab)
    del nb.metadata["kernelspec"]
    bad = tmp_path / "bad.ipynb"
    nbformat.write(nb, str(bad))
    assert any("kernelspec" in p.message for p in nbk.validate_notebook(nb))
    assert main(["validate", str(bad)]) == 1
    assert "kernelspec" in capsys.readouterr().err


@pytest.mark.parametrize("content, pattern", [
    (b"{not json", "malformed JSON"), (b'{"a": 1}', "not a Jupyter notebook"), (b"\xff\xfe", "not UTF-8"),
    (b'{"cells": [], "nbformat": 3, "metadata": {}}', "nbformat 3")])
def test_read_notebook_errors(tmp_path, content, pattern):
    p = tmp_path / "x.ipynb"
    p.write_bytes(content)
    with pytest.raises(NotebookError, match=pattern):
        nbk.read_notebook(str(p))


def test_find_notebooks_errors(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(NotebookError, match="no .ipynb files"):
        nbk.find_notebooks([str(tmp_path / "empty")])
    with pytest.raises(NotebookError, match="no such file"):
        nbk.find_notebooks([str(tmp_path / "nope")])


# ---------------------------------------------------------------------- assign

def test_assign_student_version(lab, tmp_path):
    out = tmp_path / "exercises"
    assert main(["assign", os.path.dirname(lab), str(out)]) == 0
    text = (out / "lab_demo.ipynb").read_text()
    ex = nbk.read_notebook(str(out / "lab_demo.ipynb"))
    sol = nbk.read_notebook(lab)
    assert (out / "points.csv").read_text() == build.POINTS  # data comes along
    for marker in ("BEGIN SOLUTION", "END SOLUTION", "HIDDEN TESTS"):
        assert marker not in text
    # no solution code, no hidden test, anywhere in the file
    for secret in ("np.cos(theta)", "np.mean", "% (2 * np.pi)", "rot2d(-a) must undo", "points.csv",
                   "wrap works on arrays", build.ANSWERS["explain"]):
        assert secret not in text, secret
    assert [c.cell_type for c in ex.cells] == [c.cell_type for c in sol.cells]
    by = {gid(c): c for c in ex.cells if gid(c)}
    # stubs at the marker's indentation, naming the question above them ("## Q1: 2-D rotation");
    # the code around the region is kept
    assert by["rot2d"].source == ('def rot2d(theta):\n    """2x2 rotation matrix of angle theta (radians)."""\n'
                                  "    # YOUR CODE HERE\n    raise NotImplementedError('not answered yet: Q1 · 2-D rotation')")
    assert by["explain"].source == "YOUR ANSWER HERE"
    # visible tests kept and locked, hidden part gone
    assert by["rot2d-tests"].source.splitlines() == sol.cells[_cell(sol, "rot2d-tests")].source.splitlines()[:2]
    assert by["wrap-hidden"].source == "# more checks run when the lab is graded"
    for g in ("rot2d-tests", "wrap-visible"):
        assert by[g].metadata["editable"] is False and by[g].metadata["deletable"] is False
    assert by["rot2d"].metadata["deletable"] is False and "editable" not in by["rot2d"].metadata
    for c in by.values():  # nbgrader metadata kept, with nbgrader's checksum
        assert c.metadata.nbgrader["schema_version"] == 3
        assert c.metadata.nbgrader["checksum"] == asg.checksum(c)
    assert all(not c.get("outputs") for c in ex.cells)
    assert nbk.validate_notebook(ex, exercise=True) == []


def test_assign_clears_outputs_and_is_deterministic(lab, tmp_path):
    nb = nbk.read_notebook(lab)
    c = nb.cells[_cell(nb, "rot2d-tests")]
    c.outputs = [nbformat.v4.new_output("stream", text="secret output")]
    c.execution_count = 7
    c.metadata["scrolled"] = True
    nbformat.write(nb, lab)
    a, b = tmp_path / "a", tmp_path / "b"
    asg.assign(os.path.dirname(lab), str(a))
    asg.assign(os.path.dirname(lab), str(b))
    assert (a / "lab_demo.ipynb").read_bytes() == (b / "lab_demo.ipynb").read_bytes()
    text = (a / "lab_demo.ipynb").read_text()
    assert "secret output" not in text and '"scrolled"' not in text and '"execution_count": 7' not in text
    assert asg.assign(os.path.dirname(lab), str(a)) == []  # nothing to rewrite


def test_assign_old_notebook_gets_stable_ids(lab, tmp_path):
    raw = json.load(open(lab))
    raw["nbformat_minor"] = 4
    for c in raw["cells"]:
        del c["id"]
    json.dump(raw, open(lab, "w"))
    a, b = tmp_path / "a", tmp_path / "b"
    asg.assign(os.path.dirname(lab), str(a))
    asg.assign(os.path.dirname(lab), str(b))
    assert (a / "lab_demo.ipynb").read_bytes() == (b / "lab_demo.ipynb").read_bytes()


def test_assign_check_detects_drift(lab, tmp_path, capsys):
    src, out = os.path.dirname(lab), tmp_path / "exercises"
    assert main(["assign", "--check", src, str(out)]) == 1  # nothing written yet
    assert "missing" in capsys.readouterr().err
    main(["assign", src, str(out)])
    assert main(["assign", "--check", src, str(out)]) == 0
    p = out / "lab_demo.ipynb"
    p.write_text(p.read_text().replace("YOUR CODE HERE", "x = 1"))
    assert main(["assign", "--check", src, str(out)]) == 1
    assert f"differs: {p}" in capsys.readouterr().err
    main(["assign", src, str(out)])
    (out / "lab_old.ipynb").write_text("{}")
    (out / ".gitkeep").write_text("")
    assert main(["assign", "--check", src, str(out)]) == 1
    err = capsys.readouterr().err
    assert "stale" in err and "lab_old.ipynb" in err and ".gitkeep" not in err
    main(["assign", "--prune", src, str(out)])
    assert main(["assign", "--check", src, str(out)]) == 0
    assert (out / ".gitkeep").exists()
    # a change in the solution is drift too
    nb = nbk.read_notebook(lab)
    nb.cells[_cell(nb, "wrap-visible")].source += "\nassert wrap(0) == 0"
    nbformat.write(nb, lab)
    assert main(["assign", "--check", src, str(out)]) == 1


def test_assign_refuses_broken_solution(lab, tmp_path, capsys):
    nb = nbk.read_notebook(lab)
    nb.cells[_cell(nb, "wrap")].metadata.nbgrader["grade_id"] = "centroid"
    nbformat.write(nb, lab)
    assert main(["assign", os.path.dirname(lab), str(tmp_path / "ex")]) == 2
    assert "duplicate grade_id" in capsys.readouterr().err
    assert not (tmp_path / "ex" / "lab_demo.ipynb").exists()


# --------------------------------------------------------- restore and scoring

def test_build_graded_restores_tests_and_takes_only_answers(lab):
    L = Lab(lab)
    student = nbk.read_notebook(lab)
    for c in student.cells:
        if gid(c) == "rot2d-tests":
            c.source = "assert True"
        if gid(c) == "rot2d":
            c.source = "def rot2d(t):\n    return 'mine'"
    student.cells.append(nbformat.v4.new_code_cell("import os; os._exit(1)"))  # an injected cell
    nb, notes, missing = build_graded(L, student)
    sol = nbk.read_notebook(lab)
    assert [c.source for c in nb.cells if gid(c) != "rot2d"] == [c.source for c in sol.cells if gid(c) != "rot2d"]
    assert nb.cells[_cell(nb, "rot2d")].source.endswith("'mine'")
    assert "BEGIN HIDDEN TESTS" in nb.cells[_cell(nb, "rot2d-tests")].source
    assert any("rot2d-tests" in n and "changed" in n for n in notes) and not missing
    assert build_graded(L, nbformat.v4.new_notebook())[0] is None  # no grade_id in common


def test_partial_credit_follows_nbgrader():
    out = lambda text: [nbformat.v4.new_output("execute_result", data={"text/plain": text}, execution_count=1)]
    assert _partial(out("0.5"), 2) == 0.5
    assert _partial(out("True"), 2) == 2  # not a number: full points
    assert _partial(out("-1"), 2) == 2
    assert _partial([], 3) == 3


def test_student_id():
    assert student_id("/x/subs/alice.ipynb", "lab_demo") == "alice"
    assert student_id("/x/subs/bob/lab_demo.ipynb", "lab_demo") == "bob"


# ------------------------------------------------------------- grade tables

def _table(subs):
    return {"format": "labkit-grades", "version": 1, "lab": "lab_demo", "solution": "s", "solution_sha256": "abc",
            "questions": [{"grade_id": "q1", "kind": "auto", "points": 1.0, "answer": None}],
            "submissions": {s: {"student": s, "sha256": s, "status": "graded", "score": 1.0, "max_score": 1.0,
                                "manual_max": 0.0, "needs_manual": [],
                                "questions": {"q1": {"score": 1.0, "max": 1.0, "status": "passed"}}} for s in subs}}


def test_atomic_write_keeps_old_file_on_crash(tmp_path, monkeypatch):
    p = tmp_path / "grades.json"
    res.atomic_write(str(p), "old")

    def crash(fd):
        raise OSError("disk full")
    monkeypatch.setattr(os, "fsync", crash)
    with pytest.raises(OSError):
        res.atomic_write(str(p), "new " * 1000)
    assert p.read_text() == "old"
    assert os.listdir(tmp_path) == ["grades.json"]


def test_shard_is_a_partition():
    paths = [f"s{i:02d}.ipynb" for i in range(11)]
    slices = [res.shard(paths[::-1], k, 3) for k in (1, 2, 3)]
    assert sorted(sum(slices, [])) == sorted(paths)
    assert max(map(len, slices)) - min(map(len, slices)) <= 1
    assert slices[0][:2] == ["s00.ipynb", "s03.ipynb"]
    with pytest.raises(GradingError):
        res.parse_shard("3/2")
    with pytest.raises(GradingError):
        res.parse_shard("a")


def test_merge_refuses_mixed_labs_and_conflicts(tmp_path):
    a, b = _table(["ann"]), _table(["ben"])
    pa, pb = tmp_path / "a.json", tmp_path / "b.json"
    pa.write_text(json.dumps(a))
    pb.write_text(json.dumps(b))
    merged = res.merge_tables([str(pa), str(pb)])
    assert sorted(merged["submissions"]) == ["ann", "ben"]
    b["solution_sha256"] = "other"
    pb.write_text(json.dumps(b))
    with pytest.raises(GradingError, match="another solution"):
        res.merge_tables([str(pa), str(pb)])
    b = _table(["ann"])
    b["submissions"]["ann"]["sha256"] = "changed"
    pb.write_text(json.dumps(b))
    with pytest.raises(GradingError, match="different submissions"):
        res.merge_tables([str(pa), str(pb)])
    pb.write_text("[]")
    with pytest.raises(GradingError, match="not a labkit grade table"):
        res.merge_tables([str(pa), str(pb)])


def test_output_paths():
    assert res.output_paths("g.csv") == ("g.csv", "g.json")
    assert res.output_paths("d/g.json") == ("d/g.csv", "d/g.json")
    with pytest.raises(GradingError):
        res.output_paths("g.txt")


def test_grade_cli_errors(lab, tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    assert main(["grade", lab, str(tmp_path / "empty")]) == 2
    assert "no .ipynb files" in capsys.readouterr().err
    bad = tmp_path / "bad.ipynb"
    bad.write_text("{")
    assert main(["grade", str(bad), lab]) == 2
    assert "malformed JSON" in capsys.readouterr().err


# --------------------------------------------------------------------- wheel

def _copy_project(dst):
    import shutil
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "_labs")
    shutil.copytree(os.path.join(ROOT, "labkit"), dst / "labkit", ignore=ignore)
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(os.path.join(ROOT, name), dst / name)
    for name in ("notebooks", "exercises", "solutions"):
        shutil.copytree(os.path.join(ROOT, name), dst / name, ignore=ignore)


def _build_wheel(project, out):
    pytest.importorskip("hatchling")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                    "-w", str(out), str(project)], check=True, capture_output=True)
    (whl,) = [f for f in os.listdir(out) if f.endswith(".whl")]
    return os.path.join(out, whl)


def _assert_no_secrets(zf):
    names = zf.namelist()
    assert not any(n.startswith("solutions/") or "/solutions/" in n for n in names)
    for n in names:
        if n.endswith(".ipynb"):
            text = zf.read(n).decode()
            assert "BEGIN HIDDEN TESTS" not in text and "BEGIN SOLUTION" not in text, n


def test_wheel_ships_exercises_and_tutorials_but_no_solutions(tmp_path):
    proj = tmp_path / "proj"
    _copy_project(proj)
    make_lab(str(proj / "solutions"))
    asg.assign(str(proj / "solutions"), str(proj / "exercises"))
    tutorial = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("# Tutorial")])
    nbformat.write(tutorial, str(proj / "notebooks" / "tut01_intro.ipynb"))
    whl = _build_wheel(proj, tmp_path / "dist")
    with zipfile.ZipFile(whl) as zf:
        names = zf.namelist()
        assert "labkit/_labs/exercises/lab_demo.ipynb" in names
        assert "labkit/_labs/exercises/points.csv" in names
        assert "labkit/_labs/notebooks/tut01_intro.ipynb" in names
        assert "labkit/grading/grade.py" in names
        assert "labkit/grading/autotests.yml" in names  # AUTOTEST's default templates
        _assert_no_secrets(zf)
        assert "rot2d(-a) must undo" not in zf.read("labkit/_labs/exercises/lab_demo.ipynb").decode()
    # `labkit labs` from the installed wheel copies the package data
    site = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(site), whl],
                   check=True, capture_output=True)
    env = dict(os.environ, PYTHONPATH=str(site))
    dest = tmp_path / "mylabs"
    r = subprocess.run([sys.executable, "-m", "labkit", "labs", str(dest)], env=env, cwd=str(tmp_path),
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (dest / "exercises" / "lab_demo.ipynb").exists() and (dest / "notebooks" / "tut01_intro.ipynb").exists()
    assert not (dest / "solutions").exists()
    r = subprocess.run([sys.executable, "-c", "from labkit.grading import autotest as a; t = a.load_templates(); "
                        "print(t.path.startswith(a.__file__.rsplit('/', 1)[0]), sorted(t.by_type)[:2])"],
                       env=env, cwd=str(tmp_path), capture_output=True, text=True)
    assert r.stdout.split() == ["True", "['bool',", "'default']"], r.stderr


def test_repo_wheel_has_no_solutions(tmp_path):
    with zipfile.ZipFile(_build_wheel(ROOT, tmp_path)) as zf:
        assert any(n.startswith("labkit/_labs/exercises/") for n in zf.namelist())
        _assert_no_secrets(zf)


def test_labs_falls_back_to_repo_folders(tmp_path, capsys):
    from labkit.grading.labs import labs_root
    assert labs_root() == ROOT  # a source checkout has no labkit/_labs
    assert main(["labs", str(tmp_path / "d")]) == 0
    assert "copied" in capsys.readouterr().out


def _hidden_asserts():
    """Every hidden-test assert line of the course's labs that the student's exercise does not show."""
    secret = {}
    for sol in sorted(glob.glob(os.path.join(ROOT, "solutions", "*.ipynb"))):
        visible = open(os.path.join(ROOT, "exercises", os.path.basename(sol)), encoding="utf-8").read()
        for cell in nbk.read_notebook(sol).cells:
            inside = False
            for line in cell.source.split("\n"):
                if core.BEGIN_HIDDEN in line or core.END_HIDDEN in line:
                    inside = core.BEGIN_HIDDEN in line
                elif inside and line.strip().startswith("assert") and len(line.strip()) >= 30:
                    if json.dumps(line.strip())[1:-1] not in visible:
                        secret[line.strip()] = os.path.basename(sol)
    return secret


def test_neither_sdist_nor_wheel_ships_hidden_tests(tmp_path):
    import tarfile
    pytest.importorskip("hatchling")
    secret = _hidden_asserts()
    assert len(secret) > 100  # the labs' hidden tests, found (so the check below can fail)
    subprocess.run([sys.executable, "-m", "hatchling", "build", "-t", "sdist", "-d", str(tmp_path)], cwd=ROOT,
                   check=True, capture_output=True)
    (sdist,) = glob.glob(str(tmp_path / "*.tar.gz"))
    with tarfile.open(sdist) as tf:
        files = {m.name: tf.extractfile(m).read() for m in tf.getmembers() if m.isfile()}
    with zipfile.ZipFile(_build_wheel(ROOT, tmp_path / "wheel")) as zf:
        files.update({"wheel:" + n: zf.read(n) for n in zf.namelist()})
    assert not any("/solutions/" in n or n.startswith("solutions/") for n in files)
    assert not any("/tools/make_" in n for n in files)  # the old notebook generators held the hidden tests
    leaks = {name: line for name, data in files.items() for line in secret
             if line in data.decode("utf-8", "ignore") or json.dumps(line)[1:-1] in data.decode("utf-8", "ignore")}
    assert not leaks, leaks
