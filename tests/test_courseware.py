"""The course's own labs through the courseware: valid format, exercises in sync, solutions
score full marks, an untouched exercise scores nothing, and nbgrader agrees on a real lab."""

import os
import pathlib
import shutil
import subprocess
import sys

import pytest

pytest.importorskip("nbclient")

from grading_helpers import as_nbgrader  # noqa: E402

from labkit.grading import assign as asg  # noqa: E402
from labkit.grading import notebook as nbk  # noqa: E402
from labkit.grading import grade as grd  # noqa: E402
from labkit.grading.execute import Limits  # noqa: E402
from labkit.grading.notebook import validate_paths  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
SOLUTIONS = sorted((ROOT / "solutions").glob("lab*.ipynb"))


def test_there_are_labs():
    assert SOLUTIONS, "solutions/ holds no lab notebooks"


def test_solutions_and_exercises_validate():
    assert validate_paths([str(ROOT / "solutions")]) == []
    assert validate_paths([str(ROOT / "exercises")], exercise=True) == []


def test_exercises_are_in_sync_with_solutions():
    drift = asg.check_assign(str(ROOT / "solutions"), str(ROOT / "exercises"))
    assert drift == [], "exercises/ drifted: run 'labkit assign solutions exercises'\n" + "\n".join(drift)


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    """Every lab graded twice: its own solution (full marks) and its untouched exercise (nothing)."""
    out = {}
    for sol in SOLUTIONS:
        d = tmp_path_factory.mktemp(sol.stem)
        shutil.copy(sol, d / "solution_copy.ipynb")
        shutil.copy(ROOT / "exercises" / sol.name, d / "untouched.ipynb")
        out[sol.stem] = grd.grade(str(sol), [str(d)], jobs=2, limits=Limits(cell_timeout=120))
    return out


@pytest.mark.parametrize("sol", SOLUTIONS, ids=[s.stem for s in SOLUTIONS])
def test_solution_scores_full_marks_and_exercise_nothing(graded, sol):
    subs = graded[sol.stem]["submissions"]
    full = subs["solution_copy"]
    failed = {g: q["message"] for g, q in full["questions"].items()
              if q["status"] not in ("passed", "needs manual grading")}
    assert not failed, failed
    # max_score counts the manually graded points too; everything else must be earned
    assert full["score"] == full["max_score"] - full["manual_max"] > 0
    assert 10 <= full["max_score"] <= 20
    assert subs["untouched"]["score"] == 0, subs["untouched"]["questions"]


def _nbgrader(course, *args):
    bindir = os.path.dirname(sys.executable)
    env = dict(os.environ, PATH=bindir + os.pathsep + os.environ.get("PATH", ""))
    r = subprocess.run([os.path.join(bindir, "nbgrader"), *args], cwd=str(course), env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]


def test_nbgrader_releases_and_grades_lab01_like_labkit(tmp_path):
    pytest.importorskip("nbgrader")
    sol = ROOT / "solutions" / "lab01_frames_dh.ipynb"
    course = tmp_path / "course"
    (course / "source" / "lab01").mkdir(parents=True)
    shutil.copy(sol, course / "source" / "lab01" / sol.name)
    (course / "nbgrader_config.py").write_text(
        "c = get_config()\n"
        f"c.CourseDirectory.root = {str(course)!r}\n"
        "c.CourseDirectory.course_id = 'labkit'\n"
        f"c.CourseDirectory.db_url = 'sqlite:///{course / 'gradebook.db'}'\n"
        "c.Execute.timeout = 120\n")
    _nbgrader(course, "generate_assignment", "lab01")
    # labkit's committed exercise is what nbgrader releases, byte for byte, once labkit's two run-to-the-end
    # additions are taken out (the stubs' "not answered yet" and the raises-exception tags)...
    released = course / "release" / "lab01" / sol.name
    committed = nbk.read_notebook(str(ROOT / "exercises" / sol.name))
    assert released.read_bytes() == as_nbgrader(committed)
    # ...and what `labkit assign --as-nbgrader` writes
    assert released.read_bytes() == nbk.notebook_bytes(asg.make_exercise(nbk.read_notebook(str(sol)), str(sol),
                                                                          run_all=False))
    # a student who submits the solution gets the same score from both graders
    sub = course / "submitted" / "alice" / "lab01"
    sub.mkdir(parents=True)
    shutil.copy(sol, sub / sol.name)
    _nbgrader(course, "autograde", "lab01", "--create")
    ours = tmp_path / "ours"
    ours.mkdir()
    shutil.copy(sol, ours / "alice.ipynb")
    table = grd.grade(str(sol), [str(ours)], limits=Limits(cell_timeout=120))
    from nbgrader.api import Gradebook
    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        theirs = gb.find_submission_notebook(sol.stem, "lab01", "alice")
        rec = table["submissions"]["alice"]
        assert theirs.score == rec["score"] and theirs.max_score == rec["max_score"]
        assert {g.name: g.score for g in theirs.grades if not g.needs_manual_grade} == \
            {g: q["score"] for g, q in rec["questions"].items() if q["status"] != "needs manual grading"}
