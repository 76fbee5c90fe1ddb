"""nbgrader as a real client: its generate_assignment and autograde against labkit's.

Skipped when nbgrader is not installed (it is in the ``dev`` extra).
"""

import os
import shutil
import subprocess
import sys

import pytest

pytest.importorskip("nbgrader")
pytest.importorskip("nbclient")

from grading_helpers import TESTS, crafted, make_lab, write_submission  # noqa: E402

from labkit.grading import assign as asg  # noqa: E402
from labkit.grading import grade as grd  # noqa: E402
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
    _, course, _, labkit_ex = course
    release = course / "release" / "ps1"
    assert (release / "lab_demo.ipynb").read_bytes() == (labkit_ex / "lab_demo.ipynb").read_bytes()
    assert (release / "points.csv").read_bytes() == (labkit_ex / "points.csv").read_bytes()


def test_autograde_scores_agree_with_nbgrader(course):
    root, course, src, labkit_ex = course
    exercise = nbk.read_notebook(str(labkit_ex / "lab_demo.ipynb"))
    lab = grd.load_lab(str(src / "lab_demo.ipynb"))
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
