"""Tutorials (notebooks/) and graded labs (solutions/): they run headless, follow nbgrader's
format, and their tests can fail.

- (execution of every notebook: tests/test_student_path.py, from the wheel)
- committed notebooks carry no outputs; lab cells carry complete nbgrader v3 metadata, unique
  grade_ids, balanced markers, and 10-20 points ending with a hand-graded reflection;
- for each kinematics lab one answer cell is replaced by a plausible wrong implementation and the
  test cell that checks it must then fail with an AssertionError;
"""

import textwrap
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")
from nbclient import NotebookClient  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TUTORIALS = sorted((ROOT / "notebooks").glob("*.ipynb"))
LABS = sorted((ROOT / "solutions").glob("*.ipynb"))
NB_KEYS = {"schema_version", "grade_id", "grade", "solution", "locked", "task"}
MARKERS = ("### BEGIN SOLUTION", "### END SOLUTION", "### BEGIN HIDDEN TESTS", "### END HIDDEN TESTS")


def _ids(paths):
    return [f"{p.parent.name}/{p.name}" for p in paths]


def _read(path):
    return nbformat.read(path, as_version=4)


def _execute(nb, path, allow_errors=False):
    client = NotebookClient(nb, timeout=120, kernel_name="python3", allow_errors=allow_errors,
                            resources={"metadata": {"path": str(path.parent)}})
    client.execute()
    return nb


def _errors(cell):
    return [o for o in cell.get("outputs", []) if o.get("output_type") == "error"]


@pytest.fixture(autouse=True)
def _headless(monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")


# -- execution ------------------------------------------------------------------------------
# Every tutorial runs top to bottom, and every lab is checked untouched and solved, once per suite, from
# the installed wheel in a fresh venv: tests/test_student_path.py. The solutions, hidden tests included,
# are graded by tests/test_courseware.py.


# -- format ---------------------------------------------------------------------------------
@pytest.mark.parametrize("path", TUTORIALS + LABS, ids=_ids(TUTORIALS + LABS))
def test_committed_without_outputs_and_with_python3_kernel(path):
    nb = _read(path)
    nbformat.validate(nb)
    assert nb.metadata.get("kernelspec", {}).get("name") == "python3"
    assert nb.metadata.get("language_info", {}).get("name") == "python"
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, f"cell {i} has committed outputs"


@pytest.mark.parametrize("path", TUTORIALS, ids=_ids(TUTORIALS))
def test_tutorials_carry_no_grading_marks(path):
    for i, cell in enumerate(_read(path).cells):
        assert "nbgrader" not in cell.metadata, f"tutorial cell {i} has nbgrader metadata"
        assert not any(m in cell.source for m in MARKERS), f"tutorial cell {i} has a grading marker"


def _graded_cells(nb):
    return [(i, c, c.metadata["nbgrader"]) for i, c in enumerate(nb.cells) if "nbgrader" in c.metadata]


@pytest.mark.parametrize("path", LABS, ids=_ids(LABS))
def test_lab_follows_nbgrader_format(path):
    nb = _read(path)
    graded = _graded_cells(nb)
    assert graded, "a lab needs nbgrader cells"
    gids = [m.get("grade_id") for _, _, m in graded]
    dup = sorted({g for g in gids if gids.count(g) > 1})
    assert not dup, f"duplicate grade_ids: {dup}"
    total, kinds = 0, []
    for i, cell, m in graded:
        where = f"cell {i} ({m.get('grade_id')})"
        missing = NB_KEYS - set(m)
        assert not missing, f"{where} lacks nbgrader keys {sorted(missing)}"
        assert m["schema_version"] == 3 and m["task"] is False, where
        assert all(isinstance(m[k], bool) for k in ("grade", "solution", "locked")), where
        src = cell.source
        counts = {mk: src.count(mk) for mk in MARKERS}
        if m["grade"]:
            assert isinstance(m.get("points"), (int, float)) and m["points"] > 0, f"{where} needs points"
            total += m["points"]
        if m["solution"] and not m["grade"]:          # autograded answer cell
            assert cell.cell_type == "code" and not m["locked"], where
            # nbgrader allows several solution regions in one cell; each must open before it closes
            assert counts["### BEGIN SOLUTION"] == counts["### END SOLUTION"] >= 1, f"{where}: solution markers"
            opens = [i for i, line in enumerate(src.splitlines()) if line.strip() == "### BEGIN SOLUTION"]
            closes = [i for i, line in enumerate(src.splitlines()) if line.strip() == "### END SOLUTION"]
            assert all(o < c for o, c in zip(opens, closes)) and all(c < o for c, o in zip(closes, opens[1:])), \
                f"{where}: solution regions must not nest or interleave"
            kinds.append("answer")
        elif m["grade"] and not m["solution"]:        # autograded test cell
            assert cell.cell_type == "code" and m["locked"], f"{where}: test cells are locked code"
            assert counts["### BEGIN HIDDEN TESTS"] == counts["### END HIDDEN TESTS"] == 1, f"{where}: hidden markers"
            visible = src[:src.index("### BEGIN HIDDEN TESTS")]
            assert "assert" in visible or "expect_raises(" in visible, f"{where}: a test cell shows a visible check"
            kinds.append("test")
        elif m["grade"] and m["solution"]:            # manually graded answer
            assert cell.cell_type == "markdown" and not m["locked"], f"{where}: written answers are markdown"
            assert m["points"] <= 3, f"{where}: the reflection is worth 0-3 points"
            kinds.append("written")
        else:                                         # read-only instructions / setup / demos
            assert m["locked"], f"{where}: cells that are neither answers nor tests should be locked"
            kinds.append("read-only")
        if not m["solution"]:  # answer cells, code or markdown, may hold solution regions (nbgrader's rule)
            assert counts["### BEGIN SOLUTION"] == counts["### END SOLUTION"] == 0, f"{where}: stray solution marker"
        else:
            assert counts["### BEGIN SOLUTION"] == counts["### END SOLUTION"], f"{where}: unbalanced markers"
        if not (m["grade"] and not m["solution"]):
            assert counts["### BEGIN HIDDEN TESTS"] == counts["### END HIDDEN TESTS"] == 0, f"{where}: stray hidden marker"
    assert 10 <= total <= 20, f"a lab is worth 10-20 points; this one {total}"
    # every answer is checked by at least one test before the next answer; the lab ends with the reflection
    steps = [k for k in kinds if k != "read-only"]
    for j, k in enumerate(steps):
        if k == "answer":
            assert j + 1 < len(steps) and steps[j + 1] == "test", f"answer #{j} is not followed by a test cell"
    assert steps[-1] == "written" and steps.count("written") == 1, "a lab ends with one written reflection"
    for i, cell in enumerate(nb.cells):
        if "nbgrader" not in cell.metadata:
            assert not any(mk in cell.source for mk in MARKERS), f"cell {i} has markers but no nbgrader metadata"


# -- the tests can fail -----------------------------------------------------------------------
# lab file -> (answer grade_id, wrong body for its solution region, test grade_id that must fail,
#              the failures that count, a phrase the failed check's message must hold: where to look)
MUTATIONS = {
    "lab01_frames_dh.ipynb": ("dh_transform", """
        # wrong: Craig's order Rx(alpha) Tx(a) Rz(theta) Tz(d) instead of Rz Tz Tx Rx
        return RevoluteMDH(d=d, a=a, alpha=alpha).A(theta)
    """, "test_dh_transform", ("AssertionError",), "Rz(theta) Tz(d) Tx(a) Rx(alpha)"),
    "lab02_inverse_kinematics.ipynb": ("geometric_ik", """
        # wrong: eq 11 as printed, arctan instead of arccos
        theta1 = np.arctan2(p[1], p[0])
        x1, z1 = np.hypot(p[0], p[1]) - a3, p[2] - d1
        D2 = x1 ** 2 + z1 ** 2
        if np.sqrt(D2) > a1 + a2 or np.sqrt(D2) < abs(a1 - a2):
            raise UnreachableError("out of reach")
        th_aoc = np.arctan2(z1, x1)
        th_boa = np.arctan((a1 ** 2 + D2 - a2 ** 2) / (2 * a1 * np.sqrt(D2)))
        th_oba = np.arccos(np.clip((a1 ** 2 + a2 ** 2 - D2) / (2 * a1 * a2), -1, 1))
        th2 = np.pi / 2 - th_aoc - th_boa
        th3 = np.pi - th_oba
        return np.array([theta1, th2, th3, np.pi / 2 - th2 - th3])
    """, "test_geometric_ik", ("AssertionError",), "eq 11 is an arccos"),
    "lab03_parallel_scara.ipynb": ("scara_ik", """
        # wrong: eq 1 as printed, cos in front of the fraction instead of arccos
        p = np.asarray(p, dtype=float)
        x, y = p[..., 0], p[..., 1]
        rR, rL = np.hypot(x - e, y), np.hypot(x + e, y)
        cR = (rR ** 2 + l1 ** 2 - l2 ** 2) / (2 * l1 * rR)
        cL = (rL ** 2 + l1 ** 2 - l2 ** 2) / (2 * l1 * rL)
        return np.stack([np.arctan2(y, x + e) + np.cos(cL), np.arctan2(y, x - e) - np.cos(cR)], axis=-1)
    """, "test_scara_ik", ("AssertionError",), "arccos of the law-of-cosines fraction"),
}


def _replace_solution(src, body):
    lines = src.split("\n")
    b = next(i for i, l in enumerate(lines) if "### BEGIN SOLUTION" in l)
    e = next(i for i, l in enumerate(lines) if "### END SOLUTION" in l)
    indent = lines[b][: len(lines[b]) - len(lines[b].lstrip())]
    new = textwrap.indent(textwrap.dedent(body).strip("\n"), indent).split("\n")
    return "\n".join(lines[:b] + new + lines[e + 1:])


def assert_wrong_answer_fails(path, answer_id, body, test_id, failures=("AssertionError",), message=None):
    """Replace answer cell ``answer_id``'s solution by ``body``, run the lab up to test cell ``test_id``:
    nothing before may fail, and the test must fail with one of ``failures`` (a failed check). With
    ``message``, the failure's message must contain it: the check tells the student where to look."""
    nb = _read(path)
    gid = [c.metadata.get("nbgrader", {}).get("grade_id") for c in nb.cells]
    a, t = gid.index(answer_id), gid.index(test_id)
    assert a < t
    nb.cells[a].source = _replace_solution(nb.cells[a].source, body)
    nb.cells = nb.cells[: t + 1]  # nothing after the test cell is needed
    _execute(nb, path, allow_errors=True)
    before = [i for i in range(a + 1) if _errors(nb.cells[i])]
    assert not before, f"cells {before} failed before the test cell: the mutation itself is broken"
    errs = _errors(nb.cells[t])
    assert errs, f"{test_id} passed although {answer_id} was replaced by a wrong implementation"
    assert errs[0]["ename"] in failures, f"{test_id} failed with {errs[0]['ename']}, not a failed check"
    if message is not None:
        got = errs[0].get("evalue", "")
        assert message in got, f"{test_id} failed with the message {got!r}; it should point to {message!r}"


@pytest.mark.parametrize("lab", sorted(MUTATIONS))
def test_a_wrong_answer_loses_points(lab):
    path = ROOT / "solutions" / lab
    if not path.exists():
        pytest.skip(f"{lab} not written yet")
    assert_wrong_answer_fails(path, *MUTATIONS[lab])
