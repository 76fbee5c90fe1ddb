"""Seed 000 §4.1: synthetic arm video, two-stream recognition (flow + HOG, SVMs), segmenter."""

import numpy as np
import pytest

pytest.importorskip("sklearn")

from labkit.errors import InputError  # noqa: E402
from labkit.skills import Segmenter, StreamSVM, TwoStreamRecognizer, make_clip, make_dataset, make_demonstration  # noqa: E402
from labkit.skills.recognition import appearance_features, hog, motion_features, optical_flow  # noqa: E402


@pytest.fixture(scope="module")
def trained():
    Xtr, ytr = make_dataset(12, seed=11)
    Xte, yte = make_dataset(4, seed=12)
    rec = TwoStreamRecognizer(seed=0)
    F = rec.transform(Xtr)
    rec.fit(None, ytr, features=F)
    return rec, rec.transform(Xte), yte


def test_generator_is_deterministic_and_varied():
    a, b = make_clip(3, seed=7), make_clip(3, seed=7)
    assert np.array_equal(a.frames, b.frames) and a.params == b.params
    c = make_clip(3, seed=8)
    assert a.frames.shape[1:] == (64, 64, 3) and a.frames.dtype == np.uint8
    assert a.params != c.params  # speed, amplitude, lighting, noise differ
    assert make_clip(5, seed=1, size=96).frames.shape[1:] == (96, 96, 3)
    d = make_clip(2, seed=1, duration=2.0, fps=10)
    assert len(d.frames) == 20
    X, y = make_dataset(2, seed=0)
    X2, y2 = make_dataset(2, seed=0)
    assert all(np.array_equal(p, q) for p, q in zip(X, X2)) and list(y) == list(y2) == sorted(list(range(1, 11)) * 2)
    with pytest.raises(InputError, match="primitive"):
        make_clip(11)
    with pytest.raises(InputError, match="size"):
        make_clip(1, size=8)


def test_features_shapes_and_flow():
    c = make_clip(2, seed=0).frames
    assert appearance_features(c).ndim == 1 and motion_features(c).ndim == 1
    g0 = np.zeros((32, 32), np.uint8)
    g0[10:20, 10:20] = 255
    g1 = np.roll(g0, 2, axis=1)
    f = optical_flow(g0, g1)
    assert f.shape == (32, 32, 2) and f[12:18, 12:18, 0].mean() > 1.0  # moved right ~2 px
    h = hog(np.stack([g0, g1]).astype(float))
    assert h.shape == (2, 3 * 3 * 4 * 9)
    with pytest.raises(InputError, match="frames"):
        motion_features(c[:1])


def test_recognition_accuracy_on_held_out_clips(trained):
    rec, Fte, yte = trained
    acc = {s: rec.score(None, yte, s, features=Fte) for s in ("appearance", "motion", "fused")}
    assert acc["fused"] >= 0.8, acc
    p = rec.predict_proba(None, features=Fte)
    assert p.shape == (len(yte), 10) and np.allclose(p.sum(axis=1), 1)
    assert list(rec.classes_) == list(range(1, 11))


def test_estimator_shape_and_errors(trained):
    X, y = make_dataset(2, seed=3, primitives=[2, 3])
    m = StreamSVM("motion", seed=1)
    assert m.fit(X, y) is m
    assert set(m.predict(X)) <= {2, 3}
    with pytest.raises(InputError, match="not fitted"):
        StreamSVM().predict(X)
    with pytest.raises(InputError, match="labels"):
        StreamSVM().fit(X, y[:-1])
    with pytest.raises(InputError, match="stream"):
        trained[0].predict(X, stream="audio")


def test_segmenter_gives_the_sequence_with_timestamps(trained):
    rec = trained[0]
    demo = make_demonstration([1, 3, 10], seed=5)
    seg = Segmenter(rec, fps=demo.fps)
    got = []
    for f in demo.frames:  # streaming: one frame at a time
        got += seg.push(f)
    got += seg.finish()
    assert len(got) == 3
    for s, (a, b) in zip(got, demo.segments):
        assert abs(s.start - a) <= 0.35 and abs(s.end - b) <= 0.6, (s, a, b)
    assert sum(s.primitive == p for s, p in zip(got, demo.primitives)) >= 2
    assert Segmenter(rec).segment(demo.frames[:5]) == []  # idle only: nothing
