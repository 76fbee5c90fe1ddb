"""Seed 000 Table 8 (simulated: fusion beats each channel) and teaching the mock desktop arm end to
end: demonstration (synthetic video + espeak-ng speech) -> fused action group -> hardware runner."""

import os
import pathlib

import numpy as np
import pytest

pytest.importorskip("sklearn")

from labkit.errors import InputError  # noqa: E402
from labkit.skills import TASKS, KeywordSpotter, demonstrate, replay, simulate_table8, teach, train_recognizer  # noqa: E402
from labkit.skills.experiment import score_trial, simulate_channel  # noqa: E402
from labkit.skills.speech import pocketsphinx_available  # noqa: E402
from labkit.skills.teach import joint_path  # noqa: E402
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
