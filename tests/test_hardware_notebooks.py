"""Lab 04 notebooks: the tutorial and the graded lab run headless; the lab's tests grade the student's timeline."""

import json
import time
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = ROOT / "notebooks" / "04_steppers_and_gpio.ipynb"
LAB = ROOT / "solutions" / "lab04_steppers_gpio.ipynb"


def run(nb, cwd, allow_errors=False):
    client = nbclient.NotebookClient(nb, timeout=60, kernel_name="python3", allow_errors=allow_errors,
                                     resources={"metadata": {"path": str(cwd)}})
    client.execute()
    return nb


def errors(nb):
    """grade_id (or cell index) -> error name, for every code cell that raised."""
    out = {}
    for i, c in enumerate(nb.cells):
        for o in c.get("outputs", []):
            if o.get("output_type") == "error":
                out[c.metadata.get("nbgrader", {}).get("grade_id", i)] = o["ename"]
    return out


@pytest.mark.parametrize("path", [TUTORIAL, LAB], ids=["tutorial", "lab"])
def test_notebook_committed_clean(path):
    nb = json.loads(path.read_text())
    assert nb["metadata"]["kernelspec"]["name"] == "python3"
    for c in nb["cells"]:
        if c["cell_type"] == "code":
            assert c["outputs"] == [] and c["execution_count"] is None


def test_lab_nbgrader_format():
    nb = nbformat.read(LAB, as_version=4)
    metas = [c.metadata["nbgrader"] for c in nb.cells]
    assert all(m["schema_version"] == 3 and m["task"] is False for m in metas)
    ids = [m["grade_id"] for m in metas]
    assert len(ids) == len(set(ids))
    graded = [(c, m) for c, m in zip(nb.cells, metas) if m["grade"]]
    total = sum(m["points"] for _, m in graded)
    assert 10 <= total <= 20
    tests = [c for c, m in graded if not m["solution"]]
    assert all(m["locked"] for c, m in graded if not m["solution"])
    assert all("assert" in c.source and "### BEGIN HIDDEN TESTS" in c.source and "### END HIDDEN TESTS" in c.source
               for c in tests)
    answers = [c for c, m in zip(nb.cells, metas) if m["solution"] and not m["grade"]]
    assert answers and all("### BEGIN SOLUTION" in c.source and "### END SOLUTION" in c.source for c in answers)
    last = nb.cells[-2]
    assert last.cell_type == "markdown" and last.metadata["nbgrader"]["points"] == 2 and \
        last.metadata["nbgrader"]["solution"] and last.metadata["nbgrader"]["grade"]
    text = " ".join(c.source for c in nb.cells)
    assert "[DesktopArm]" in text and "[ParallelScara]" in text and "1024" in text
    try:
        from labkit.grading.notebook import validate_notebook
    except ImportError:
        return
    assert validate_notebook(nb, str(LAB)) == []


def test_tutorial_runs():
    t = time.perf_counter()
    nb = run(nbformat.read(TUTORIAL, as_version=4), TUTORIAL.parent)
    assert errors(nb) == {}
    assert time.perf_counter() - t < 30


def test_lab_solution_passes_and_wrong_answers_fail():
    nb = nbformat.read(LAB, as_version=4)
    t = time.perf_counter()
    run(nb, LAB.parent)
    assert errors(nb) == {}
    assert time.perf_counter() - t < 30
    # a student who sleeps relative periods (drift) and forgets DIR: the timeline checks must catch it
    wrong = nbformat.read(LAB, as_version=4)
    for c in wrong.cells:
        gid = c.metadata["nbgrader"]["grade_id"]
        if gid == "q5-answer":
            c.source = ("def run_two_axis(a, b, steps_a, steps_b, rate_hz, clock):\n"
                        "    ta, tb = sync_ticks(abs(steps_a), abs(steps_b))\n"
                        "    for k in range(max(abs(steps_a), abs(steps_b))):\n"
                        "        clock.sleep(1.0 / rate_hz)\n"
                        "        if k in ta: a.step_start()\n"
                        "        if k in tb: b.step_start()\n"
                        "        clock.sleep(2e-6)\n"
                        "        a.step_end(); b.step_end()\n")
        if gid == "q3-answer":
            c.source = "steps_18_base, steps_18_arm, implied_ratio = 1024, 1024, 1.0"
    run(wrong, LAB.parent, allow_errors=True)
    assert set(errors(wrong)) == {"q3-tests", "q5-tests"}
