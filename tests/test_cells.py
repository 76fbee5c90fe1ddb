"""The course scenarios run on either SCARA, the simulated one and the one on mock GPIO, with no adapter.

The hardware robot's parts are moved from its pins alone (STEP pulses counted to the TCP, the magnet
pin's switches), so agreeing with the SimScara, which carries parts itself, checks both.
"""

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")

import labkit.vision as V  # noqa: E402
from labkit.cells import (PickPlaceRobot, SimScara, carry_parts_by_pins, execute, pick_and_place,  # noqa: E402
                          plan, run_sorting_demo)
from labkit.errors import InputError, UnreachableError  # noqa: E402
from labkit.hardware import gripper_events, load_robot  # noqa: E402


def _cell(seed=3, n=4):
    scene = V.worktable(n, seed=seed)
    cam = V.scara_camera()
    return scene, cam, V.SyntheticCamera(scene, cam), scene.work_mask(cam)


def test_both_robots_speak_the_protocol():
    with load_robot("parallel_scara", backend="mock") as robot:
        assert isinstance(robot, PickPlaceRobot)
    assert isinstance(SimScara(), PickPlaceRobot)
    with pytest.raises(InputError, match="lacks move_to"):
        pick_and_place(object(), None, None, [(0.07, 0.095)])


def test_pick_and_place_moves_the_same_parts_on_either_robot():
    boxes = [(0.07, 0.095), (-0.07, 0.095)]
    results = {}
    for kind in ("sim", "mock"):
        scene, cam, camera, mask = _cell()
        to_table = lambda uv: cam.pixel_to_table(uv, 0.0)  # noqa: E731
        if kind == "sim":
            robot = SimScara(scene=scene)
            plan = pick_and_place(robot, camera, to_table, boxes, mask=mask, choose_box=lambda i, b: i % 2)
        else:
            robot = load_robot("parallel_scara", backend="mock")
            mark = robot.timeline.mark()
            plan = pick_and_place(robot, camera, to_table, boxes, mask=mask, choose_box=lambda i, b: i % 2)
            lifted = carry_parts_by_pins(scene, robot, mark)
            assert len(lifted) == len(plan) and None not in lifted, "every magnet switch-on found its part"
            assert [on for _, on in gripper_events(robot, mark)] == [True, False] * len(plan)
            assert np.allclose(robot.position, robot.model.home_p, atol=2e-3), "back home at the end"
            robot.close()
        results[kind] = (np.array([s["robot"] for s in plan]), np.array([p.position for p in scene.parts]))
        assert all(any(b.contains(p.position) for b in scene.boxes) for p in scene.parts), kind
        assert V.detect_parts(camera.read(), mask=mask) == [], f"{kind}: parts left on the table"
    np.testing.assert_allclose(results["sim"][0], results["mock"][0])          # same targets from the same frame
    # the pins put each part where the steps took the TCP: within a step or two of the SimScara's drop
    np.testing.assert_allclose(results["mock"][1], results["sim"][1], atol=1e-3)


def test_the_sorting_cell_gives_the_same_answer_on_either_robot():
    a, b = run_sorting_demo(seed=2, n_parts=5, robot="mock"), run_sorting_demo(seed=2, n_parts=5, robot="sim")
    assert [r["status"] for r in a.rows] == [r["status"] for r in b.rows] == ["placed"] * a.found
    assert (a.placed, a.in_right_box, a.table_empty_after) == (b.placed, b.in_right_box, b.table_empty_after)
    assert a.in_right_box == a.parts_on_table == 5 and a.table_empty_after
    with pytest.raises(InputError, match="robot must be 'mock'"):
        run_sorting_demo(robot="real")


@pytest.mark.parametrize("kind", ["mock", "sim"])
def test_a_wrong_calibration_shows_as_missed_parts(kind):
    """Locating parts 15 mm off: the magnet switches on over bare table, and the summary says so."""
    cam = V.scara_camera()
    out = run_sorting_demo(seed=3, n_parts=4, robot=kind, locate=lambda uv: cam.pixel_to_table(uv, 0.0) + [0.015, 0.0])
    assert [r["status"] for r in out.rows] == ["missed"] * out.found
    assert not out.table_empty_after and out.in_right_box == 0
    assert all("found no part" in e for e in out.errors)


@pytest.mark.parametrize("kind", ["mock", "sim"])
def test_an_unreachable_box_skips_the_part_or_stops_the_run(kind):
    scene, cam, camera, mask = _cell(n=2)
    to_table = lambda uv: cam.pixel_to_table(uv, 0.0)  # noqa: E731
    robot = SimScara(scene=scene) if kind == "sim" else load_robot("parallel_scara", backend="mock")
    try:
        plan = pick_and_place(robot, camera, to_table, [(0.5, 0.5)], mask=mask, errors="skip")
        assert len(plan) == 2 and all("unreachable" in s["error"].lower() or "out of reach" in s["error"]
                                      for s in plan), [s.get("error") for s in plan]
        assert all("dropped_at" not in s for s in plan)
        assert np.allclose(robot.position, robot.model.home_p, atol=2e-3)
        with pytest.raises(UnreachableError):
            pick_and_place(robot, camera, to_table, [(0.5, 0.5)], mask=mask)
        with pytest.raises(InputError, match="errors must be"):
            pick_and_place(robot, camera, to_table, [(0.5, 0.5)], errors="ignore")
    finally:
        getattr(robot, "close", lambda: None)()


def test_plan_and_execute_need_only_detections_and_a_robot():
    """Any detector's answer plans the moves (no image); executing them on the SimScara carries the parts."""
    scene, cam, camera, mask = _cell(n=3)
    found = V.detect_parts(camera.read(), mask=mask)
    boxes = [b.position for b in scene.boxes]
    steps = plan(found, lambda uv: cam.pixel_to_table(uv, 0.0), boxes, choose_box=lambda i, b: 1)
    np.testing.assert_allclose([s["robot"] for s in steps], cam.pixel_to_table(np.array([b.centroid for b in found]), 0.0))
    assert [s["box"] for s in steps] == [1, 1, 1] and "dropped_at" not in steps[0]
    robot = SimScara(scene=scene)
    done = execute(robot, steps)
    assert done is steps and all(scene.boxes[1].contains(p.position) for p in scene.parts)
    assert [s["held"] for s in steps] != [None] * 3 and len({id(s["held"]) for s in steps}) == 3
    assert plan([], None, boxes) == []
    with pytest.raises(InputError, match="at least one box"):
        plan(found, None, [])
    with pytest.raises(InputError, match="lacks move_to"):
        execute(object(), steps)


def test_the_sorting_cell_runs_any_detector():
    """detect= is the cell's detector, on the frame it sorts and on the frame afterwards: one that sees only
    the leftmost part sorts that part alone, and afterwards still sees one (the next leftmost)."""
    def leftmost(image, mask=None):
        return sorted(V.detect_parts(image, mask=mask), key=lambda b: b.centroid[0])[:1]
    full = run_sorting_demo(seed=4, n_parts=4, robot="sim")
    one = run_sorting_demo(seed=4, n_parts=4, robot="sim", detect=leftmost)
    first = min(full.rows, key=lambda r: r["pixel"][0])
    assert (one.found, one.placed, one.in_right_box, one.table_empty_after) == (1, 1, 1, False)
    np.testing.assert_allclose(one.rows[0]["robot"], first["robot"])
    assert one.rows[0]["label"] == first["label"] and full.table_empty_after


def test_the_sorting_cell_names_its_robots_once():
    """robot= picks one of the cell's robots by name; the run itself never asks which one it has."""
    import ast
    import inspect

    import labkit.cells.sorting as sorting
    tree = ast.parse(inspect.getsource(sorting.run_sorting_demo))
    compared = [ast.unparse(n) for n in ast.walk(tree) if isinstance(n, ast.Compare)
                and any(isinstance(c, ast.Constant) and c.value in ("mock", "sim") for c in n.comparators)]
    assert compared == [], compared
    for name, kind in sorting._ROBOTS.items():
        cell = kind(V.worktable(1, seed=0))
        try:
            assert isinstance(cell.robot, PickPlaceRobot), name
        finally:
            cell.close()
