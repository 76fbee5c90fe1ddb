"""Lab 04 notebooks: the tutorial and the graded lab run headless; the lab's tests grade the student's timeline.

The tutorial's teach pendant drives the mock desktop arm: its replay is an animated 3-D view and a pin timeline
whose pulses, counted, land on the taught waypoints. A wrong answer in the lab fails with a message that says
what was expected, what came and where to look.
"""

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


def errors(nb, messages=False):
    """grade_id (or cell index) -> error name (or (name, message)), for every code cell that raised."""
    out = {}
    for i, c in enumerate(nb.cells):
        for o in c.get("outputs", []):
            if o.get("output_type") == "error":
                out[c.metadata.get("nbgrader", {}).get("grade_id", i)] = \
                    (o["ename"], o.get("evalue", "")) if messages else o["ename"]
    return out


# appended to the tutorial: what its pendant section left in the kernel
PENDANT_PROBE = r"""
import json as _json
print("PENDANT-PROBE " + _json.dumps({
    "frames": pendant.viewer.scene.n_frames, "tracks": len(pendant.viewer.scene.tracks),
    "waypoints": [w["q"] for w in pendant.waypoints], "per_rad": [st.steps_per_rad for st in mock_arm.joints],
    "net": [replay.net_steps(j["step_pin"], j["dir_pin"]) for j in wiring],
    "axes": [[ax.get_xlabel(), ax.get_ylabel(), [t.get_text() for t in ax.get_yticklabels()]] for ax in fig.axes]}))
"""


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


def test_tutorial_runs_and_its_pendant_replays_on_the_mock_arm():
    nb = nbformat.read(TUTORIAL, as_version=4)
    nb.cells.append(nbformat.v4.new_code_cell(PENDANT_PROBE))
    t = time.perf_counter()
    run(nb, TUTORIAL.parent)
    assert errors(nb) == {}
    assert time.perf_counter() - t < 60
    # the pendant widget is shown, and the replay cell ends with the pendant's (animated) 3-D view
    shown = [c for c in nb.cells if c.cell_type == "code" and c.source.rstrip().endswith("\npendant")]
    assert shown and any("application/vnd.jupyter.widget-view+json" in o.get("data", {}) for o in shown[0].outputs), \
        "the tutorial should display the teach pendant's widget"
    play = [c for c in nb.cells if c.cell_type == "code" and "pendant.play(" in c.source]
    assert play and any('class="labkit-viewer"' in o.get("data", {}).get("text/html", "") for o in play[0].outputs), \
        "the replay cell should show the pendant's Viewer"
    (line,) = [ln for o in nb.cells[-1].outputs for ln in o.get("text", "").splitlines()
               if ln.startswith("PENDANT-PROBE ")]
    probe = json.loads(line[len("PENDANT-PROBE "):])
    assert probe["tracks"] > 0 and probe["frames"] > 50, f"the replay is not animated: {probe['frames']} frames"
    assert len(probe["waypoints"]) == 5, f"expected 5 taught waypoints, got {len(probe['waypoints'])}"
    # counting the replay's pulses brings every motor from the first waypoint to the last
    first, last = probe["waypoints"][0], probe["waypoints"][-1]
    for k, (net, per_rad) in enumerate(zip(probe["net"], probe["per_rad"])):
        assert abs(first[k] + net / per_rad - last[k]) <= 1.5 / per_rad, \
            f"motor {k}: {net} net pulses do not take it from {first[k]:.4f} to {last[k]:.4f} rad"
    # the timeline figure: time in s on every axis, pins named by joint and BCM number
    assert len(probe["axes"]) == 3
    for xlabel, ylabel, _ in probe["axes"]:
        assert "(s)" in xlabel and ylabel.strip(), (xlabel, ylabel)
    lanes = probe["axes"][0][2]
    assert {"base STEP (BCM 17)", "base DIR (BCM 27)", "shoulder STEP (BCM 22)", "elbow DIR (BCM 25)"} <= set(lanes), lanes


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
    failed = errors(wrong, messages=True)
    assert set(failed) == {"q3-tests", "q5-tests"}
    # each failed check says what it expected, what came, and where to look
    name, msg = failed["q3-tests"]
    assert name == "AssertionError" and "1024" in msg and "steps_for_angle" in msg, msg
    name, msg = failed["q5-tests"]
    assert name == "AssertionError" and "-120" in msg and "set_direction" in msg, msg
    # the demo after Q5 animates the student's own move on the desktop arm, and survives a wrong one
    demo = [c for c in nb.cells if c.metadata["nbgrader"]["grade_id"] == "q5-demo-arm"]
    assert demo and demo[0].metadata["nbgrader"]["locked"]
    assert any('class="labkit-viewer"' in o.get("data", {}).get("text/html", "") for o in demo[0].outputs)
    assert "the arm ends at base +40.0 deg, shoulder 25.0 deg" in "".join(o.get("text", "") for o in demo[0].outputs)


def test_every_check_in_the_lab_carries_a_message():
    """A bare ``assert`` fails with an empty AssertionError: the student learns nothing from it."""
    import ast

    nb = nbformat.read(LAB, as_version=4)
    for c in nb.cells:
        if c.cell_type != "code":
            continue
        for node in ast.walk(ast.parse(c.source)):
            if isinstance(node, ast.Assert):
                assert node.msg is not None and not (isinstance(node.msg, ast.Constant) and not node.msg.value), \
                    f"{c.metadata['nbgrader']['grade_id']} line {node.lineno}: an assert without a message"
