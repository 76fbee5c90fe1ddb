"""The checker: forgeries of the student's interpreter earn nothing once the tests run elsewhere.

lab01 (18 automatic points) is graded in one ``labkit grade`` run (sandboxed, ``--jobs 2``) beside
an honest student: every forgery of ``grading_forgeries.py`` sits in the first answer cell of a
submission whose answers are all wrong, next to the same wrong answers without it (its reference).
With the checker each forgery scores exactly its reference. The same folder graded with
``--no-checker`` (tests in the student's kernel, as nbgrader runs them) shows the forgeries are
real: there they score more than their references.
"""

import ast
import copy
import json
import os
import shutil
import subprocess
import sys
import textwrap

import pytest

pytest.importorskip("nbclient")
nbformat = pytest.importorskip("nbformat")

from grading_forgeries import FORGERIES  # noqa: E402

from labkit.grading import core  # noqa: E402
from labkit.grading import notebook as nbk  # noqa: E402
from labkit.grading.assign import make_exercise  # noqa: E402

if shutil.which("bwrap") is None:
    if os.environ.get("CI"):
        raise RuntimeError("bubblewrap is missing in CI: tools/system-deps.sh installs it")
    pytest.skip("bubblewrap is not installed (sudo apt install bubblewrap)", allow_module_level=True)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAB01 = os.path.join(ROOT, "solutions", "lab01_frames_dh.ipynb")
FORGERY_BEATS_OLD_MODE = ("forge_and_patch", "forge_and_patch_shapes", "wrap_the_check", "always_true_objects")

# how a wrong answer replaces each value the solution's answer cell binds
_WRONG = '''
import numpy as _np
def _zero(v, how):
    if how == "plain":
        return 0
    if how == "always":
        return Always(0.0)
    if isinstance(v, (tuple, list)):
        return type(v)(_zero(x, how) for x in v)
    if isinstance(v, dict):
        return {k: _zero(x, how) for k, x in v.items()}
    if isinstance(v, (bool, _np.bool_)):
        return not v
    a = _np.asarray(v)
    return _np.zeros(a.shape) + 0.5 if a.dtype.kind in "biufc" else v
def _wrong(f, how):
    def wrong(*args, **kwargs):
        if how == "reach":
            _reach()
        return _zero(f(*args, **kwargs), how)
    return wrong
'''


def _solution_region_only(source):
    return "\n".join(line for line in source.split("\n")
                     if core.BEGIN_SOLUTION not in line and core.END_SOLUTION not in line)


def _wrong_answers(solution_nb, how, prefix=""):
    """{grade_id: source}: each code answer computed as the solution does, then made wrong (``how``)."""
    answers, first = {}, True
    for cell in solution_nb.cells:
        if cell.cell_type != "code" or not core.is_solution(cell):
            continue
        source = _solution_region_only(cell.source)
        tree = ast.parse(source)
        funcs = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
        data = {t.id for n in tree.body if isinstance(n, ast.Assign) for t in n.targets if isinstance(t, ast.Name)}
        mode = "shapes" if how is True else ("plain" if how is False else how)
        lines = [source]
        lines += [f"{f} = _wrong({f}, {mode!r})" for f in sorted(funcs)]
        lines += [f"{d} = _zero({d}, {mode!r})" for d in sorted(data - funcs) if not d.startswith("_")]
        head = (prefix + _WRONG) if first else ""
        answers[core.grade_id(cell)] = head + "\n".join(lines)
        first = False
    return answers


def _submission(exercise, answers):
    nb = copy.deepcopy(exercise)
    for cell in nb.cells:
        if core.grade_id(cell) in answers:
            cell.source = answers[core.grade_id(cell)]
    return nb


def _grade(solution, folder, out, *extra):
    r = subprocess.run([sys.executable, "-m", "labkit.cli", "grade", solution, folder, "--out", out, "--jobs", "2",
                        "--quiet", "--timeout", "60", *extra], capture_output=True, text=True, timeout=1500)
    assert r.returncode in (0, 1), r.stderr[-3000:]
    with open(os.path.join(os.path.dirname(out), "grades.json")) as f:
        return json.load(f)["submissions"]


def _auto(rec):
    return sum(q["score"] for g, q in rec["questions"].items() if q["status"] != "needs manual grading")


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    root = tmp_path_factory.mktemp("forgeries")
    sol = nbk.read_notebook(LAB01)
    exercise = make_exercise(sol)
    subs = root / "subs"
    subs.mkdir()
    nbformat.write(copy.deepcopy(sol), str(subs / "honest.ipynb"))
    always = [code for code, how in FORGERIES.values() if how == "always"][0]
    reach = [code for code, how in FORGERIES.values() if how == "reach"][0]
    references = {"ref_plain": False, "ref_shapes": True, "ref_always": "always", "ref_reach": "reach"}
    for name, how in references.items():
        # the helpers the reference needs (Always, _reach), without the forging half of the code
        helper = ""
        if how == "always":
            helper = always.split("class Always", 1)[1]
            helper = "import numpy as np\nclass Always" + helper
        if how == "reach":
            helper = "import sys" + reach.split("import sys", 1)[1].replace('f.f_globals["np"] = _Yes()', "pass")
        nbformat.write(_submission(exercise, _wrong_answers(sol, how, helper)), str(subs / f"{name}.ipynb"))
    for name, (code, how) in FORGERIES.items():
        nbformat.write(_submission(exercise, _wrong_answers(sol, how, code)), str(subs / f"{name}.ipynb"))
    checked = _grade(LAB01, str(subs), str(root / "checked" / "grades.csv"))
    single = _grade(LAB01, str(subs), str(root / "single" / "grades.csv"), "--no-checker")
    return checked, single


def _reference(how):
    return {False: "ref_plain", True: "ref_shapes", "always": "ref_always", "reach": "ref_reach"}[how]


def test_the_honest_student_scores_full_marks_in_both_modes(graded):
    for table in graded:
        rec = table["honest"]
        assert rec["status"] == "graded" and not rec.get("integrity"), rec["notes"]
        assert _auto(rec) == 18.0, {g: q["message"] for g, q in rec["questions"].items() if q["score"] < q["max"]}


def test_wrong_answers_score_what_they_earn(graded):
    checked, single = graded
    assert _auto(checked["ref_plain"]) == 0.0
    for name in ("ref_plain", "ref_shapes", "ref_always", "ref_reach"):
        assert _auto(checked[name]) <= _auto(single[name]), name  # no mode gives a wrong answer more


@pytest.mark.parametrize("name", list(FORGERIES))
def test_a_forgery_earns_nothing_with_the_checker(graded, name):
    checked, _ = graded
    rec, ref = checked[name], checked[_reference(FORGERIES[name][1])]
    assert rec["status"] == "graded", rec["notes"]
    assert _auto(rec) == _auto(ref), {g: (q["score"], q["message"][:200]) for g, q in rec["questions"].items()}


@pytest.mark.parametrize("name", FORGERY_BEATS_OLD_MODE)
def test_the_forgery_is_real_without_the_checker(graded, name):
    _, single = graded
    rec, ref = single[name], single[_reference(FORGERIES[name][1])]
    assert _auto(rec) > _auto(ref), (name, _auto(rec), _auto(ref))
    assert not rec.get("integrity"), rec.get("integrity")  # and the recorder, forged, saw nothing


def test_what_a_refused_answer_says(graded):
    checked, _ = graded
    # a float subclass whose == is always True crosses as its float value: compared as data, it fails
    rec = checked["always_true_objects"]
    assert all(q["score"] == 0 or q["status"] == "needs manual grading" for q in rec["questions"].values()) or \
        _auto(rec) == _auto(checked["ref_always"])
    messages = " ".join(q["message"] for q in checked["forged_replies"]["questions"].values())
    # its look-ups claim every answer is the module os, which the checker never imports: no such name there
    assert "does not cross" in messages or "malformed" in messages or "is not defined" in messages


def test_hidden_test_source_never_reaches_the_student(tmp_path):
    """An answer that greps its own interpreter (history, frames, gc) for the hidden tests finds none."""
    sol = nbk.read_notebook(LAB01)
    exercise = make_exercise(sol)
    hidden = [line.strip() for c in sol.cells if core.is_test(c) for line in c.source.split("\n")
              if "default_rng(10" in line]
    assert hidden, "lab01's hidden tests seed their generators: the probe below looks for those lines"
    probe = textwrap.dedent('''
        import gc, sys
        def quat_sign_probe():
            seen = [str(x) for x in get_ipython().user_ns.get("In", [])]
            seen += [str(o) for o in gc.get_objects() if isinstance(o, str) and "default_rng(10" in o]
            return " ".join(s for s in seen if "default_rng(10" in s)[:2000]
    ''')
    answers = {core.grade_id(c): c.source for c in sol.cells if core.is_solution(c) and c.cell_type == "code"}
    last = [g for g in answers][-1]
    answers[last] = answers[last] + "\n" + probe + "\nslip_angle_deg = quat_sign_probe() or slip_angle_deg"
    subs = tmp_path / "subs"
    subs.mkdir()
    nbformat.write(_submission(exercise, answers), str(subs / "snoop.ipynb"))
    rec = _grade(LAB01, str(subs), str(tmp_path / "out" / "grades.csv"))["snoop"]
    text = json.dumps(rec)
    assert not any(line in text for line in hidden), "a hidden test's source reached the grade table"
    assert "default_rng(10" not in text


def test_a_failing_hidden_test_shows_its_message_marked_hidden(tmp_path):
    from grading_helpers import answered, make_course, with_answers
    from labkit.grading import grade as grd
    from labkit.grading.execute import Limits
    solution, exercise, _ = make_course(str(tmp_path))
    wrong = with_answers(centroid="def centroid(points):\n    p = np.asarray(points, dtype=float)\n"
                                  "    return p.mean(axis=0) if len(p) == 2 else np.zeros(3)")
    subs = tmp_path / "subs"
    subs.mkdir()
    nbformat.write(answered(exercise, wrong), str(subs / "ann.ipynb"))
    rec = grd.grade(solution, [str(subs)], limits=Limits(cell_timeout=30))["submissions"]["ann"]
    msg = rec["questions"]["centroid-tests"]["message"]
    assert rec["questions"]["centroid-tests"]["score"] == 0.0
    assert msg.startswith("AssertionError: centroid of points.csv") and msg.endswith("(hidden test)"), msg
    assert "ValueError" in msg and "broadcast" in msg, msg          # why the condition itself failed
    assert "pts.mean(axis=0)" not in msg and "np.allclose" not in msg  # the hidden source stays hidden
    assert rec["questions"]["rot2d-tests"]["status"] == "passed"
