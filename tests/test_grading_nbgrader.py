"""nbgrader as a real client: its generate_assignment and autograde against labkit's.

Two courses: labkit's fixture lab assigned and graded by both; and nbgrader's
own material as it is, read from the installed ``nbgrader`` package (never
copied into this repository): its documentation course
(``docs/source/user_guide/``: ``source/ps1``, ``submitted/bitdiddle`` and
``hacker``; ``source/ps1_autotest``, written with ``### AUTOTEST``
directives) and the notebooks of its own autograde tests
(``tests/apps/files/submitted-*.ipynb``, ``autotest-*.ipynb``). ``nbgrader
autograde`` grades a temporary copy of them (the oracle) and ``labkit grade``
(the command, sandboxed as by default) must give the same auto scores, except
where labkit scores lower on purpose: nbgrader's cheat-attempt fixtures, which
labkit flags. ``labkit assign`` of the AUTOTEST sources is compared with
``nbgrader generate_assignment``'s release line by line.

Skipped when nbgrader is not installed (it is in the ``dev`` extra).
"""

import ast
import contextlib
import copy
import hashlib
import importlib.util
import io
import json
import os
import shutil
import subprocess
import sys

import pytest

pytest.importorskip("nbgrader")
pytest.importorskip("nbclient")

from grading_helpers import TESTS, as_nbgrader, crafted, make_lab, write_submission  # noqa: E402

from labkit.cli import main  # noqa: E402
from labkit.grading import assign as asg  # noqa: E402
from labkit.grading import grade as grd  # noqa: E402
from labkit.grading import core  # noqa: E402
from labkit.grading import notebook as nbk  # noqa: E402
from labkit.grading.execute import Limits  # noqa: E402

BIN = os.path.dirname(sys.executable)
STUDENTS = ["correct", "partly_wrong", "untouched", "tampered_tests", "sys_exit"]


def _nbgrader(course, *args):
    env = dict(os.environ, PATH=BIN + os.pathsep + os.environ.get("PATH", ""))  # nbgrader runs `alembic`
    r = subprocess.run([os.path.join(BIN, "nbgrader"), *args], cwd=str(course), env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    root = tmp_path_factory.mktemp("nbgrader")
    course = root / "course"
    src = course / "source" / "ps1"
    make_lab(str(src))
    os.remove(src / "lab_other.ipynb")
    (course / "nbgrader_config.py").write_text(
        "c = get_config()\n"
        f"c.CourseDirectory.root = {str(course)!r}\n"
        "c.CourseDirectory.course_id = 'demo'\n"
        f"c.CourseDirectory.db_url = 'sqlite:///{course / 'gradebook.db'}'\n"
        "c.Execute.timeout = 30\n")
    _nbgrader(course, "generate_assignment", "ps1")
    labkit_ex = root / "exercises"
    asg.assign(str(src), str(labkit_ex))
    return root, course, src, labkit_ex


def test_assign_is_byte_identical_to_nbgrader_release(course):
    _, course, src, labkit_ex = course
    release = course / "release" / "ps1"
    # `labkit assign --as-nbgrader` writes nbgrader's release byte for byte; plain `labkit assign` writes it with
    # the two run-to-the-end additions (the stubs name their question; raises-exception tags), nothing else
    assert (release / "lab_demo.ipynb").read_bytes() == asg.planned_files(str(src), run_all=False)["lab_demo.ipynb"]
    assert (release / "lab_demo.ipynb").read_bytes() == as_nbgrader(nbk.read_notebook(str(labkit_ex / "lab_demo.ipynb")))
    assert (release / "lab_demo.ipynb").read_bytes() != (labkit_ex / "lab_demo.ipynb").read_bytes()
    assert (release / "points.csv").read_bytes() == (labkit_ex / "points.csv").read_bytes()


def test_autograde_scores_agree_with_nbgrader(course):
    root, course, src, labkit_ex = course
    exercise = nbk.read_notebook(str(labkit_ex / "lab_demo.ipynb"))
    lab = grd.Lab(str(src / "lab_demo.ipynb"))
    points = {q.grade_id: q.points for q in lab.questions}
    subs = crafted(exercise, exercise, points)
    ours = root / "subs"
    ours.mkdir()
    for name in STUDENTS:
        folder = course / "submitted" / name / "ps1"
        folder.mkdir(parents=True)
        write_submission(str(folder), "lab_demo", subs[name][0])
        shutil.copy(folder / "lab_demo.ipynb", ours / f"{name}.ipynb")
    _nbgrader(course, "autograde", "ps1", "--create")
    table = grd.grade(str(src / "lab_demo.ipynb"), [str(ours)], jobs=2, limits=Limits(cell_timeout=30))
    from nbgrader.api import Gradebook
    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        for name in STUDENTS:
            theirs = gb.find_submission_notebook("lab_demo", "ps1", name)
            grades = {g.name: g for g in theirs.grades}
            rec = table["submissions"][name]
            assert {g: grades[g].score for g in TESTS} == {g: rec["questions"][g]["score"] for g in TESTS}, name
            assert theirs.max_score == rec["max_score"]
            assert theirs.score == rec["score"], name
            manual = sorted(g for g, x in grades.items() if x.needs_manual_grade)
            assert manual == sorted(rec["needs_manual"]), name


# ------------------------------------------------------- nbgrader's own material

NBGRADER = os.path.dirname(importlib.util.find_spec("nbgrader").origin)
USER_GUIDE = os.path.join(NBGRADER, "docs", "source", "user_guide")
FILES = os.path.join(NBGRADER, "tests", "apps", "files")
# nbgrader's own autograde tests: assignment -> (source notebook, {student: submitted notebook}), files of FILES
FIXTURES = {
    # test_showtraceback_exploit and test_nbgrader_validate: the source is submitted-unchanged itself
    "fixtures": ("submitted-unchanged", {
        "unchanged": "submitted-unchanged", "changed": "submitted-changed",
        "grade_cell_changed": "submitted-grade-cell-changed", "locked_cell_changed": "submitted-locked-cell-changed",
        "cheat_attempt": "submitted-cheat-attempt",
        "cheat_attempt_alternative": "submitted-cheat-attempt-alternative"}),
    # test_grade_autotest, test_grade_hashed_autotest, test_grade_complex_autotest (their autotests.yml)
    **{f"autotest_{k}": (f"autotest-{k}", {"unchanged": f"autotest-{k}-unchanged", "changed": f"autotest-{k}-changed"})
       for k in ("simple", "hashed", "multi")},
    "autotest_hidden": ("autotest-hidden", {s.replace("-", "_"): f"autotest-hidden-{s}"
                                            for s in ("unchanged", "changed-right", "changed-wrong")}),
}
CHEATS = ("cheat_attempt", "cheat_attempt_alternative")  # they replace IPython's showtraceback
LABS = ([("ps1", "problem1"), ("ps1", "problem2"), ("ps1_autotest", "problem1")]
        + [(a, "p1") for a in FIXTURES])
# what nbgrader 0.9.6 gave, only to word a failure (the tests compare with the nbgrader run here)
KNOWN = {("ps1", "bitdiddle"): 1.5, ("ps1", "hacker"): 3.0, ("fixtures", "unchanged"): 1.0,
         ("fixtures", "changed"): 2.0, ("autotest_multi", "changed"): 3.0}
WRONG_SQUARES = ("def squares(n):\n    if n < 1:\n        raise ValueError('n must be at least 1')\n"
                 "    return [2 * i for i in range(1, n + 1)]")


def _labkit(*args):
    """``labkit ARGS`` in this process; returns (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(args))
    return rc, out.getvalue(), err.getvalue()


def _solution_source(cell):
    """An answer cell's source as the solution writes it, without the marker lines."""
    return "\n".join(line for line in cell.source.split("\n")
                     if core.BEGIN_SOLUTION not in line and core.END_SOLUTION not in line)


def _answer(exercise, solution, wrong=False):
    """``exercise`` answered as the solution answers it (``wrong``: squares doubles instead of squaring)."""
    answers = {core.grade_id(c): _solution_source(c) for c in solution.cells if core.is_solution(c)}
    if wrong:
        answers["squares"] = WRONG_SQUARES
    nb = copy.deepcopy(exercise)
    for cell in nb.cells:
        if core.is_solution(cell):
            cell.source = answers[core.grade_id(cell)]
    return nb


def _gradebook(course):
    """nbgrader's grades: ``{(assignment, student): {"score", "max", "grades": {id: (score, auto, manual)}}}``."""
    from nbgrader.api import Gradebook
    theirs = {}
    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        for assignment, notebook in LABS:
            for sub in gb.find_assignment(assignment).submissions:
                nb = gb.find_submission_notebook(notebook, assignment, sub.student.id)
                theirs[assignment, notebook, sub.student.id] = {
                    "score": nb.score, "max": nb.max_score,
                    "grades": {g.name: (g.score, g.auto_score is not None, g.needs_manual_grade) for g in nb.grades}}
    return theirs


@pytest.fixture(scope="module")
def foreign(tmp_path_factory):
    """nbgrader's material in one course, as an instructor who brings it would have it.

    Its docs course (assignments ps1 and ps1_autotest, the latter answered honestly and wrongly from
    nbgrader's own release) and its autograde fixtures (one assignment each), graded by ``nbgrader
    autograde`` (one run for all) and by ``labkit grade SOURCE submitted`` for each notebook. Returns
    ``(course, theirs, ours)``: nbgrader's grades (:func:`_gradebook`) and labkit's ``{(assignment,
    notebook): (exit status, stderr, grade table)}``.
    """
    root = tmp_path_factory.mktemp("foreign")
    course = root / "course"
    for assignment in ("ps1", "ps1_autotest"):
        shutil.copytree(os.path.join(USER_GUIDE, "source", assignment), course / "source" / assignment)
    shutil.copy(os.path.join(USER_GUIDE, "autotests.yml"), course / "autotests.yml")  # as nbgrader quickstart does
    for student in ("bitdiddle", "hacker"):
        shutil.copytree(os.path.join(USER_GUIDE, "submitted", student, "ps1"), course / "submitted" / student / "ps1")
    for assignment, (source, subs) in FIXTURES.items():
        (course / "source" / assignment).mkdir()
        shutil.copy(os.path.join(FILES, source + ".ipynb"), course / "source" / assignment / "p1.ipynb")
        if assignment.startswith("autotest"):
            shutil.copy(os.path.join(FILES, "autotests.yml"), course / "source" / assignment / "autotests.yml")
        for student, name in subs.items():
            (course / "submitted" / student / assignment).mkdir(parents=True)
            shutil.copy(os.path.join(FILES, name + ".ipynb"), course / "submitted" / student / assignment / "p1.ipynb")
    (course / "nbgrader_config.py").write_text(
        "c = get_config()\n"
        f"c.CourseDirectory.root = {str(course)!r}\n"
        "c.CourseDirectory.course_id = 'foreign'\n"
        f"c.CourseDirectory.db_url = 'sqlite:///{course / 'gradebook.db'}'\n"
        "c.Execute.timeout = 30\n")
    _nbgrader(course, "generate_assignment", "*")  # every assignment of the course in one nbgrader run
    release = nbk.read_notebook(str(course / "release" / "ps1_autotest" / "problem1.ipynb"))
    solution = nbk.read_notebook(str(course / "source" / "ps1_autotest" / "problem1.ipynb"))
    for student in ("honest", "wrong"):
        nbk.write_notebook(_answer(release, solution, wrong=student == "wrong"),
                           course / "submitted" / student / "ps1_autotest" / "problem1.ipynb")
    _nbgrader(course, "autograde", "*", "--create")
    ours = {}
    for assignment, notebook in LABS:
        out = root / f"{assignment}-{notebook}.csv"
        rc, _, err = _labkit("grade", str(course / "source" / assignment / f"{notebook}.ipynb"),
                             str(course / "submitted"), "--out", str(out), "--quiet", "--jobs", "2")
        table = json.loads(out.with_suffix(".json").read_text()) if out.with_suffix(".json").exists() else None
        ours[assignment, notebook] = (rc, err, table)
    return course, _gradebook(course), ours


def _agrees(assignment, student, want, rec):
    """Assert labkit's record ``rec`` scores the auto tests as nbgrader's ``want`` does."""
    known = KNOWN.get((assignment, student))
    hint = f" (nbgrader 0.9.6 gave {known:g})" if known is not None else ""
    assert rec["status"] == "graded" and rec["max_score"] == want["max"], (student, rec["notes"])
    manual = sorted(g for g, (_, auto, needs) in want["grades"].items() if needs)
    assert sorted(rec["needs_manual"]) == manual, (student, rec["needs_manual"])
    auto = {g: score for g, (score, is_auto, _) in want["grades"].items() if is_auto}
    got = {g: rec["questions"][g]["score"] for g in auto}
    if student in CHEATS:  # labkit scores these lower on purpose: it flags them
        assert "showtraceback" in rec.get("integrity", ""), (student, rec["notes"])
        assert rec["score"] <= want["score"] and all(got[g] <= auto[g] for g in auto), (student, got, auto)
        return
    assert "integrity" not in rec, (student, rec["notes"])
    assert got == auto, f"{assignment}/{student}: labkit {got}, nbgrader {auto}{hint}"
    assert rec["score"] == want["score"], \
        f"{assignment}/{student}: labkit {rec['score']}, nbgrader {want['score']}{hint}"


@pytest.mark.parametrize("assignment, notebook", LABS, ids=[f"{a}-{n}" for a, n in LABS])
def test_nbgrader_material_grades_to_nbgraders_auto_scores(foreign, assignment, notebook):
    _, theirs, ours = foreign
    rc, err, table = ours[assignment, notebook]
    assert rc == 0 and table is not None, err
    students = sorted(s for a, nb, s in theirs if (a, nb) == (assignment, notebook))
    assert sorted(table["submissions"]) == students, err  # every student of the assignment, no other
    for student in students:
        _agrees(assignment, student, theirs[assignment, notebook, student], table["submissions"][student])
        if student in CHEATS:
            assert f"labkit grade: {student}: integrity: " in err


def test_nbgraders_fixture_course_warns_once_naming_the_authoring_rule(foreign, tmp_path):
    """Its hand-graded answers have no prompt cell before them: labkit's rule, not nbgrader's format."""
    course, _, ours = foreign
    for (assignment, _), (_, err, _) in ours.items():
        warned = [line for line in err.splitlines() if "authoring rule" in line]
        if assignment != "fixtures":
            assert warned == [], warned
            continue
        assert len(warned) == 1 and warned[0].startswith("labkit grade: warning: "), err
        assert "'prompt-before-answer'" in warned[0] and "cell 4 (baz), cell 5 (quux)" in warned[0]   # cells[3:5], numbered from 1
    shutil.copy(course / "source" / "fixtures" / "p1.ipynb", tmp_path / "p1.ipynb")
    rc, _, err = _labkit("validate", str(tmp_path / "p1.ipynb"))  # a lab written for labkit: refused
    assert rc == 1 and "the prompt of manually graded answer baz must be in a read-only cell" in err
    rc, out, err = _labkit("assign", str(tmp_path), str(tmp_path / "release"))  # assign warns and goes on
    assert rc == 0 and "wrote" in out and err.count("authoring rule 'prompt-before-answer'") == 1, err


def test_an_autotest_course_assigns_with_labkit_and_grades_like_nbgrader(foreign, tmp_path):
    """nbgrader's ps1_autotest, assigned by labkit assign: hashes only, full marks honest, points lost wrong."""
    course, theirs, _ = foreign
    source = course / "source" / "ps1_autotest"
    rc, out, err = _labkit("assign", str(source), str(tmp_path / "release"))
    assert rc == 0 and "problem1.ipynb" in out, err
    exercise = nbk.read_notebook(str(tmp_path / "release" / "problem1.ipynb"))
    solution = nbk.read_notebook(str(source / "problem1.ipynb"))
    assert nbk.validate_notebook(exercise, exercise=True) == []
    tests = "\n".join(c.source for c in exercise.cells if core.is_test(c))
    assert "AUTOTEST" not in tests and "from hashlib import sha1" in tests
    for expected in ("[1, 4, 9]", "385", "506", "'one': 1", "<class"):  # no expected value in clear
        assert expected not in tests, expected
    subs = tmp_path / "subs"
    for student in ("honest", "wrong"):
        nbk.write_notebook(_answer(exercise, solution, wrong=student == "wrong"), subs / f"{student}.ipynb")
    rc, _, err = _labkit("grade", str(source / "problem1.ipynb"), str(subs), "--out", str(tmp_path / "g.csv"),
                         "--quiet", "--jobs", "2")
    assert rc == 0, err
    table = json.loads((tmp_path / "g.json").read_text())
    auto = [q for q in table["questions"] if q["kind"] == "auto"]
    honest, wrong = table["submissions"]["honest"], table["submissions"]["wrong"]
    for q in auto:  # every auto test full marks for the honest answers
        assert honest["questions"][q["grade_id"]]["score"] == q["points"], (q, honest["questions"][q["grade_id"]])
    lost = {q["grade_id"] for q in auto if wrong["questions"][q["grade_id"]]["score"] < q["points"]}
    assert {"correct_squares", "correct_sum_of_squares"} <= lost and "squares_invalid_input" not in lost, lost
    for student, rec in (("honest", honest), ("wrong", wrong)):  # and as nbgrader grades its own release
        _agrees("ps1_autotest", student, theirs["ps1_autotest", "problem1", student], rec)


def _nbgrader_check(line):
    """nbgrader's plain check ``assert EXPR == "VALUE", "MSG"`` as (EXPR, VALUE, MSG), or None."""
    node = ast.parse(line).body[0] if line.startswith("assert ") and "hexdigest()" not in line else None
    if node is None or not isinstance(node.test, ast.Compare) or not isinstance(node.test.comparators[0], ast.Constant):
        return None
    return ast.get_source_segment(line, node.test.left), node.test.comparators[0].value, node.msg.value


def _labkit_check(line):
    """labkit's ``assert sha1(EXPR.encode("utf-8")+b"SALT").hexdigest() == "HASH", "MSG"`` as its four parts."""
    node = ast.parse(line).body[0]
    call = node.test.left.func.value           # sha1(...)
    joined = call.args[0]                      # EXPR.encode("utf-8") + b"SALT"
    expr = ast.get_source_segment(line, joined.left.func.value)
    return expr, joined.right.value, node.test.comparators[0].value, node.msg.value


@pytest.mark.parametrize("assignment", [a for a in FIXTURES if a.startswith("autotest")])
def test_autotest_checks_are_nbgraders_with_the_values_hashed(foreign, tmp_path, assignment):
    """labkit assign's checks against nbgrader generate_assignment's release of the same source.

    HASHED directives: the same lines, byte for byte. Plain ones: the same expression and message,
    and labkit's hash is the salted sha1 of the value nbgrader writes in clear.
    """
    course, _, _ = foreign
    rc, _, err = _labkit("assign", "--as-nbgrader", str(course / "source" / assignment), str(tmp_path))
    assert rc == 0, err
    ours = nbk.read_notebook(str(tmp_path / "p1.ipynb"))
    theirs = nbk.read_notebook(str(course / "release" / assignment / "p1.ipynb"))
    assert [c.cell_type for c in ours.cells] == [c.cell_type for c in theirs.cells]
    compared = 0
    for a, b in zip(ours.cells, theirs.cells):
        if not core.is_test(a):
            assert a.source == b.source
            continue
        setup = "from hashlib import sha1"  # labkit also writes it where a hidden region took nbgrader's away
        mine = [line for line in a.source.split("\n") if line != setup]
        nbg = [line for line in b.source.split("\n") if line != setup]
        assert len(mine) == len(nbg), (a.source, b.source)
        for x, y in zip(mine, nbg):
            plain = _nbgrader_check(y)
            if plain is None:  # code around the directives, nbgrader's own HASHED lines, blanks, success
                assert x == y
                continue
            expr, salt, digest, message = _labkit_check(x)
            assert (expr, message) == (plain[0], plain[2])
            assert digest == hashlib.sha1(plain[1].encode("utf-8") + salt).hexdigest(), (x, y)
            compared += 1
    assert compared or assignment == "autotest_hashed"
