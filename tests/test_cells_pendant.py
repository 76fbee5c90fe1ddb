"""Teach pendant (labkit.cells.pendant): slider per motor with model limits, Cartesian jog through IK, waypoints, play, save (no browser)."""

import json

import numpy as np
import pytest

from labkit.robots import ParallelScara, desktop_arm, panda

pytest.importorskip("ipywidgets")

from labkit.cells import TeachPendant  # noqa: E402
from labkit.viz import Viewer  # noqa: E402


def test_sliders_follow_model_limits_and_drive_viewer():
    arm = desktop_arm()
    moves = []
    tp = TeachPendant(arm, drivers=[moves.append])
    w = tp.widget
    assert len(tp._sliders) == 3  # one per motor, as [DesktopArm]'s GUI; joint 4 is passive
    for s, lo, hi in zip(tp._sliders, *np.degrees(arm.qlim[:, :3])):
        assert s.min == pytest.approx(lo) and s.max == pytest.approx(hi)
    tp._sliders[0].value = 30.0  # what a user dragging the slider does
    assert tp.q[0] == pytest.approx(np.radians(30))
    np.testing.assert_allclose(tp.viewer.scene.world_transform("/labkit/pendant/tool"), arm.fkine(tp.q), atol=1e-12)
    assert moves and np.allclose(moves[-1], tp.q)
    assert "deg" in tp.message and w is tp.widget


def test_jog_moves_the_tool_and_refuses_unreachable():
    arm = desktop_arm()
    tp = TeachPendant(arm, step=0.01)
    tp.widget
    p0 = tp.tool_position()
    tp.buttons["+x"].click()
    np.testing.assert_allclose(tp.tool_position(), p0 + [0.01, 0, 0], atol=1e-9)
    q_before = tp.q.copy()
    assert tp.jog("x", 1.0) is False  # a metre further: out of reach
    assert "refused" in tp.message and "reach" in tp.message
    np.testing.assert_array_equal(tp.q, q_before)  # nothing moved
    assert tp._status.value == tp.message
    assert tp.set_joint(1, np.radians(120)) is False and "outside" in tp.message


def test_jog_scara_in_plane_only_and_panda_keeps_orientation():
    sc = ParallelScara()
    tp = TeachPendant(sc, step=0.005)
    p0 = tp.tool_position()
    assert tp.jog("y", 0.005)
    np.testing.assert_allclose(tp.tool_position()[:2], p0[:2] + [0, 0.005], atol=1e-9)
    assert tp.jog("z", 0.01) is False and "plane" in tp.message
    assert tp.jog("y", 0.5) is False
    pa = panda()
    tp = TeachPendant(pa)
    R0 = pa.fkine(tp.q)[:3, :3]
    assert tp.jog("z", -0.02)
    np.testing.assert_allclose(pa.fkine(tp.q)[:3, :3], R0, atol=1e-5)


def test_waypoints_play_and_save_action_group(tmp_path):
    arm = desktop_arm()
    v = Viewer(live=False)
    played = []
    tp = TeachPendant(arm, viewer=v, drivers=[played.append])
    tp.widget
    tp.buttons["start teaching"].click()
    tp.buttons["add waypoint"].click()
    tp.jog("z", 0.02)
    tp.add_waypoint(duration=0.5)
    tp.jog("y", 0.03)
    tp.add_waypoint(duration=0.5)
    played.clear()
    tp.buttons["play"].click()
    assert len(played) == 3
    assert v.scene.n_frames == 21 and "/labkit/pendant/tool" in v.scene.tracks
    np.testing.assert_allclose(v.scene.frames("/labkit/pendant/tool")[-1], arm.fkine(tp.waypoints[-1]["q"]), atol=1e-9)
    path = tp.save_action_group(str(tmp_path / "pour.json"), name="pour")
    data = json.load(open(path))
    assert data["name"] == "pour" and data["units"] == {"q": "rad", "duration": "s"}
    assert len(data["actions"]) == 3 and len(data["actions"][0]["q"]) == 4
    tp.start_teaching()
    assert tp.waypoints == [] and tp.save_action_group(str(tmp_path / "x.json")) is None


def test_pendant_drives_the_mock_robot_and_saves_its_xml_action_file(tmp_path):
    from labkit.hardware import load_robot
    from labkit.action_xml import read_actions
    from labkit.robots import desktop_arm
    from labkit.cells import TeachPendant, hardware_driver

    hw = load_robot("hardware/desktop_arm.toml", backend="mock")
    arm = desktop_arm()
    p = TeachPendant(arm, q0=hw.full_q(), drivers=[hardware_driver(hw)])
    p.add_waypoint()
    assert p.jog("x", +0.01)                      # a Cartesian jog through IK moves the motors
    np.testing.assert_allclose(hw.q, p.q[:3], atol=3 * max(s.resolution for s in hw.joints))
    p.add_waypoint()
    assert p.jog("z", -0.02)
    p.add_waypoint()
    path = p.save_action_group(str(tmp_path / "taught.xml"), name="taught", hardware=hw)
    groups = read_actions(path)
    assert list(groups) == ["taught"] and len(groups["taught"]) == 2
    # replaying the file from the first waypoint ends where the pendant ended
    hw2 = load_robot("hardware/desktop_arm.toml", backend="mock")
    hw2.move_joints(np.asarray(p.waypoints[0]["q"])[:3])
    hw2.run_actions(path, group="taught")
    np.testing.assert_allclose(hw2.q, p.q[:3], atol=3 * max(s.resolution for s in hw2.joints))


def test_desktop_arm_pendant_has_three_motor_sliders_and_keeps_the_gripper_level():
    arm = desktop_arm()
    p = TeachPendant(arm)
    assert p.n_sliders == 3
    assert p.set_joint(1, np.radians(30)) and p.set_joint(2, np.radians(40))
    assert np.degrees(p.q[3]) == pytest.approx(90 - 30 - 40)  # [DesktopArm] eq 15
    assert not p.set_joint(3, 0.1) and "passive" in p.message
    assert p.set_joint(2, np.radians(-20))  # joint 4 -> 90 - 30 + 20 = 80 deg, inside +-90
    before = p.q.copy()
    assert not p.set_joint(1, np.radians(-15))  # joint 4 would be 125 deg
    assert "passive joint 4 at 125.0 deg" in p.message
    np.testing.assert_array_equal(p.q, before)  # nothing moved
