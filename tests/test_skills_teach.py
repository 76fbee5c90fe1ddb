"""Seed 000 Table 8 (simulated: fusion beats each channel) and teaching the mock desktop arm end to
end: demonstration (synthetic video + espeak-ng speech) -> fused action group -> hardware runner."""

import os
import pathlib

import numpy as np
import pytest

pytest.importorskip("sklearn")

from labkit.errors import InputError  # noqa: E402
from labkit.cells.teaching import demonstrate, joint_path, replay, teach, train_recognizer  # noqa: E402
from labkit.hardware import load_robot, pulse_path  # noqa: E402
from labkit.skills import TASKS, KeywordSpotter, simulate_table8  # noqa: E402
from labkit.skills.experiment import score_trial, simulate_channel  # noqa: E402
from labkit.skills.speech import pocketsphinx_available  # noqa: E402
from labkit.skills.tts import espeak_available  # noqa: E402

CFG = pathlib.Path(__file__).resolve().parents[1] / "hardware" / "desktop_arm.toml"
CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


def test_simulated_table8_fusion_beats_both_channels():
    r = simulate_table8(600, seed=1)
    assert r.group["fusion"] > r.group["video"] and r.group["fusion"] > r.group["audio"], r.table()
    assert r.primitive["fusion"] >= max(r.primitive["video"], r.primitive["audio"])
    # channel accuracies in the paper's ranges (video 76-89 %, audio 80-93 % of primitives)
    assert 0.70 < r.primitive["video"] < 0.90 and 0.75 < r.primitive["audio"] < 0.95
    assert sum(r.rules.values()) == 600 and {"agree", "eq5"} <= set(r.rules)
    assert simulate_table8(50, seed=3).group == simulate_table8(50, seed=3).group  # seeded


def test_simulated_channel():
    rng = np.random.default_rng(0)
    assert simulate_channel(TASKS["task5"], 1.0, rng) == list(TASKS["task5"])
    assert len(simulate_channel(TASKS["task5"], 0.0, rng, miss_share=1.0)) == 0
    with pytest.raises(InputError):
        simulate_channel((1,), 1.5, rng)
    g, p, f = score_trial("task1", [1, 4, 2, 9], [1, 4, 9])
    assert g == {"video": True, "audio": True, "fusion": True} and p["audio"] == 0.75 and f.rule == "agree"
    g, p, f = score_trial("task12", [1, 5, 9], [])  # audio heard nothing: video alone decides
    assert g["fusion"] and not g["audio"] and f.rule == "single"


@pytest.fixture(scope="module")
def recognizer():
    return train_recognizer(10, seed=0)


def test_teach_and_replay_on_the_mock_arm(recognizer):
    hw = pytest.importorskip("labkit.hardware")
    speech = espeak_available() and pocketsphinx_available()
    if not speech and CI:
        pytest.fail("CI=true but espeak-ng or pocketsphinx is missing (tools/system-deps.sh, extra 'speech')")
    demo = demonstrate("task3", seed=2, speech=speech)
    result = teach(demo, recognizer, KeywordSpotter() if speech else None)
    assert result.group == "task3", result.summary()
    if speech:
        assert result.audio_sequence == list(TASKS["task3"])
        assert all(h.start is not None for h in result.audio_hits)
    assert [s.start for s in result.video_segments] == sorted(s.start for s in result.video_segments)
    with hw.load_robot(CFG, backend="mock") as robot:
        q0 = robot.q.copy()
        n0 = len(robot.timeline)
        assert replay(result.group, robot) == "task3"
        assert len(robot.timeline) > n0 and np.allclose(robot.q, q0)  # moved, and every primitive came home
        path = joint_path(result.group, robot)
        assert path.shape[1] == 4 and np.ptp(path[:, 1]) > 0.1
    with pytest.raises(InputError, match="nothing to replay"):
        replay(None, robot)


def test_demonstrate_errors():
    with pytest.raises(InputError, match="task"):
        demonstrate("task99", speech=False)
    with pytest.raises(InputError, match="primitive"):
        demonstrate([1, 12], speech=False)


def test_pulse_path_decodes_what_the_mock_pins_did():
    with load_robot("desktop_arm", backend="mock") as robot:
        robot.jog(0, np.radians(10))                  # before the mark: not part of the path
        mark = robot.timeline.mark()
        q0 = robot.full_q()
        assert replay("task5", robot) == "task5"
        t, q = pulse_path(robot, dt=0.1, since=mark)
        assert q.shape == (len(t), 4) and np.all(np.diff(t) > 0), (q.shape, t[:3])
        assert np.allclose(q[0], q0) and np.allclose(q[-1], robot.full_q()), (q[0], q0, q[-1], robot.full_q())
        assert np.allclose(q[:, 3], np.pi / 2 - q[:, 1] - q[:, 2]), "joint 4 keeps the gripper level (eq 15)"
        assert abs(t[-1] - (robot.clock.now() - robot.timeline.t[mark])) < 0.1 + 1e-9, t[-1]
        plan = joint_path("task5", robot)             # the runner's plan passes through the same extremes
        _, fine = pulse_path(robot, dt=0.002, since=mark)
        assert np.allclose(fine[:, :3].max(0), plan[:, :3].max(0), atol=1e-9), (fine.max(0), plan.max(0))
        assert np.allclose(fine[:, :3].min(0), plan[:, :3].min(0), atol=1e-9), (fine.min(0), plan.min(0))
        assert np.allclose(q[:, :3].max(0), plan[:, :3].max(0), atol=np.radians(0.5)), "dt = 0.1 s keeps the peaks"
        t1, q1 = pulse_path(robot, since=len(robot.timeline))   # nothing since: where it is now
        assert t1.shape == (1,) and np.allclose(q1[0], robot.full_q())
        with pytest.raises(InputError, match="dt"):
            pulse_path(robot, dt=0)
