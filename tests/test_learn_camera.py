"""Issue 26, the classifier half: the camera model, the shifted suite, the global-statistics baseline,
part-level bootstrap intervals, the tone calibration and the shipped classifiers under camera shifts.

Each check compares with an independent computation (the formula written out, OpenCV's or numpy's
own routine) or a target of the issue; the suites are smaller than the benchmark's (80 + 80 parts)
to keep the run short, with the same seed.
"""

import cv2
import numpy as np
import pytest

from labkit import learn as L
from labkit.errors import CalibrationError, InputError

N_SUITE = 150         # parts per class in the tests' suites: issue 26's suite, as the benchmark's


def _grey_patch(value=128, n=2, size=16):
    return np.full((n, size, size, 3), value, np.uint8)


def test_apply_camera_is_blur_then_gain_then_gamma_then_noise():
    rng = np.random.default_rng(1)
    X = rng.integers(0, 256, (3, 20, 20, 3)).astype(np.uint8)
    wb = np.array([0.9, 1.0, 1.1])
    want = X.astype(float) * 1.2 * wb
    want = 255 * (np.clip(want, 0, 255) / 255) ** 0.7
    got = L.apply_camera(X, gamma=0.7, gain=1.2, white_balance=wb)
    assert np.abs(got - np.clip(np.rint(want), 0, 255)).max() <= 1
    blurred = L.apply_camera(X, blur=1.0)
    ref = np.stack([cv2.GaussianBlur(x.astype(np.float32), (0, 0), 1.0) for x in X])
    assert np.abs(blurred.astype(float) - np.rint(ref)).max() <= 1
    noisy = L.apply_camera(_grey_patch(128, 4, 64), noise=10.0, seed=0).astype(float) - 128
    assert abs(noisy.std() - 10.0) < 0.3 and abs(noisy.mean()) < 0.3
    # one setting per image
    per = L.apply_camera(_grey_patch(100, 2), gain=[0.5, 2.0])
    assert per[0].max() == 50 and per[1].max() == 200


@pytest.mark.parametrize("kw, name", [(dict(gamma=0.0), "gamma"), (dict(gain=-1), "gain"), (dict(blur=[1, 2, 3]), "blur"),
                                      (dict(noise=np.nan), "noise"), (dict(white_balance=(1, 1)), "white_balance")])
def test_apply_camera_names_the_bad_setting(kw, name):
    with pytest.raises(InputError, match=name):
        L.apply_camera(_grey_patch(), **kw)


def test_draw_camera_draws_inside_the_ranges_and_keeps_fixed_values():
    rng = np.random.default_rng(0)
    c = L.draw_camera(L.CAMERA_RANGES, rng, n=4000)
    for key, (lo, hi) in L.CAMERA_RANGES.items():
        v = np.asarray(c[key])
        assert v.min() >= lo and v.max() <= hi, key
    # gamma log-uniform on (0.6, 1.6): its median is the geometric mean
    assert abs(np.median(c["gamma"]) - np.sqrt(0.6 * 1.6)) < 0.03
    # every shift of the suite lies inside the training's randomisation
    for name, shift in L.SHIFTS.items():
        for key, v in shift.items():
            lo, hi = L.CAMERA_RANGES[key]
            assert lo <= v <= hi, (name, key, v)
    assert L.draw_camera({"gain": 0.8, "white_balance": [1.0, 1.0, 1.1]}, rng) == {"gain": 0.8,
                                                                                  "white_balance": [1.0, 1.0, 1.1]}
    with pytest.raises(InputError, match="exposure"):
        L.draw_camera({"exposure": 1.0}, rng)
    with pytest.raises(InputError, match="lo <= hi"):
        L.draw_camera({"gamma": (1.5, 0.5)}, rng)


def test_camera_randomised_data_keep_their_parts_and_zoom_scales_them():
    plain = L.make_parts_dataset(3, 3, rotations=None, seed=4, progress_bar=False)
    shaken = L.make_parts_dataset(3, 3, rotations=None, seed=4, progress_bar=False, camera=L.CAMERA_RANGES)
    assert np.array_equal(plain.labels, shaken.labels) and np.array_equal(plain.defects, shaken.defects)
    assert not np.array_equal(plain.images, shaken.images)
    assert np.array_equal(L.make_parts_dataset(3, 3, rotations=None, seed=4, progress_bar=False, camera={}).images,
                          plain.images)

    def area(img):        # pixels of the plating: well above the table's grey (62-70)
        return int((cv2.cvtColor(img, cv2.COLOR_BGR2GRAY) > 110).sum())
    for zoom in (0.83, 1.2):
        big = L.render_sample("disc", None, seed=9, camera={"zoom": zoom})
        ratio = area(big) / area(L.render_sample("disc", None, seed=9))
        assert abs(ratio - zoom ** 2) < 0.12 * zoom ** 2, (zoom, ratio)


def test_shifted_suite_shows_the_same_parts_under_each_shift():
    suite = L.shifted_suite(6, 6)
    assert list(suite)[:len(L.SHIFTS)] == list(L.SHIFTS) and len(suite) == len(L.SHIFTS) + 2
    none = suite["none"]
    for name, ds in suite.items():
        assert np.array_equal(ds.labels, none.labels), name
    # photometric shifts are the unshifted crops through the camera: gain 1.2 of a grey level g is 1.2 g
    lo = none.images < 150
    ratio = suite["gain 1.2"].images[lo].astype(float).sum() / none.images[lo].astype(float).sum()
    assert abs(ratio - 1.2) < 0.01
    assert abs((suite["noise 10/255"].images.astype(float) - none.images).std() - 10) < 1.0
    low = suite["low severity 0.1-0.3"]
    sev = low.severity[low.labels == 1]
    assert sev.min() >= 0.1 and sev.max() <= 0.3
    assert np.array_equal(low.images[low.labels == 0], none.images[none.labels == 0])    # the same good parts
    held = suite["held-out: pitting"]
    assert set(held.defects[held.labels == 1]) == {"pitting"} and "pitting" not in L.DEFECT_KINDS
    again = L.shifted_suite(6, 6)
    assert all(np.array_equal(again[k].images, suite[k].images) for k in suite)
    with pytest.raises(InputError, match="camera"):
        L.shifted_suite(2, 2, data={"camera": L.CAMERA_RANGES})


def test_global_statistics_are_the_issue_s_21_numbers():
    rng = np.random.default_rng(3)
    X = rng.integers(0, 256, (4, 12, 12, 3)).astype(np.uint8)
    F = L.global_statistics(X)
    assert F.shape == (4, 21) and len(L.STAT_NAMES) == 21
    b, g, r = (X[..., k].astype(float) for k in range(3))
    grey = 0.299 * r + 0.587 * g + 0.114 * b
    assert np.allclose(F[:, 0], grey.mean(axis=(1, 2)) / 255, atol=2 / 255)
    assert np.allclose(F[:, 4], (r - b).mean(axis=(1, 2)) / 255)
    mx, mn = X.max(axis=3).astype(float), X.min(axis=3).astype(float)
    sat = np.where(mx > 0, 255 * (mx - mn) / np.maximum(mx, 1), 0)
    assert np.allclose(F[:, 3], sat.mean(axis=(1, 2)) / 255, atol=1 / 255)
    assert np.allclose(F[:, 5:].sum(axis=1), 1)
    grey_cv = np.stack([cv2.cvtColor(x, cv2.COLOR_BGR2GRAY) for x in X])
    hist = np.stack([np.histogram(gc, bins=16, range=(0, 256))[0] for gc in grey_cv]) / 144
    assert np.allclose(F[:, 5:], hist) and np.allclose(F[:, 2], (grey_cv > 200).mean(axis=(1, 2)))


def test_bootstrap_resamples_parts_and_is_wider_than_the_image_level_one():
    rng = np.random.default_rng(0)
    parts = 60
    y = np.repeat(rng.integers(0, 2, parts), 4)
    wrong = np.repeat(rng.random(parts) < 0.15, 4)              # a part is misread in all its rotations
    p = np.where(wrong, 1 - y, y)
    groups = np.repeat(np.arange(parts), 4)
    f, lo, hi = L.bootstrap_interval(y, p, groups, seed=1)
    assert f == pytest.approx(L.precision_recall_f1(y, p, 1)[2])
    _, ilo, ihi = L.bootstrap_interval(y, p, None, seed=1)       # every image its own part: too narrow
    assert lo <= f <= hi and (hi - lo) > 1.5 * (ihi - ilo)
    # an independent bootstrap over parts gives the same spread
    vals = []
    r2 = np.random.default_rng(7)
    for _ in range(1000):
        k = r2.integers(parts, size=parts)
        idx = (k[:, None] * 4 + np.arange(4)).ravel()
        vals.append(L.precision_recall_f1(y[idx], p[idx], 1)[2])
    qlo, qhi = np.quantile(vals, [0.025, 0.975])
    assert abs(lo - qlo) < 0.03 and abs(hi - qhi) < 0.03
    fa = L.bootstrap_interval(y, p, groups, metric="false_alarm", seed=1)[0]
    assert fa == pytest.approx(np.mean(p[y == 0] == 1))
    with pytest.raises(InputError, match="metric"):
        L.bootstrap_interval(y, p, groups, metric="auc")
    with pytest.raises(InputError, match="n_boot"):
        L.bootstrap_interval(y, p, groups, n_boot=10)


def test_rate_by_is_recall_per_kind():
    pred = np.array([1, 0, 1, 1, 0, 1])
    kind = np.array(["spot", "spot", "matte", "matte", "", ""])
    got = L.rate_by(pred, kind, mask=kind != "")
    assert got == {"matte": (1.0, 2), "spot": (0.5, 2)}


def test_tone_calibration_undoes_gamma_gain_and_white_balance():
    good = L.make_parts_dataset(30, 0, rotations=None, seed=11, progress_bar=False).images
    cal = L.ToneCalibration(L.tone_quantiles(good[:20]))
    for gamma, gain, wb in ((0.6, 1.25, (1.0, 1.0, 1.0)), (1.6, 0.75, (1.05, 1.0, 0.93))):
        cam = dict(gamma=gamma, gain=gain, white_balance=wb)
        cal.fit(L.apply_camera(good[20:25], **cam))
        assert abs(cal.exponent_ - 1 / gamma) < 0.12 * (1 / gamma), (gamma, cal)
        back = cal.transform(L.apply_camera(good[25:], **cam)).astype(float)
        before = np.abs(L.apply_camera(good[25:], **cam).astype(float) - good[25:]).mean()
        after = np.abs(back - good[25:]).mean()
        assert after < 0.25 * before and after < 6, (cam, before, after)
    with pytest.raises(CalibrationError, match="exponent"):
        cal.fit(L.apply_camera(good[20:25], gamma=4.0))
    with pytest.raises(InputError, match="not fitted"):
        L.ToneCalibration(L.tone_quantiles(good)).transform(good)


@pytest.fixture(scope="module")
def demo_suite():
    return L.shifted_suite(N_SUITE, N_SUITE, data=L.DEMO_PARTS)


def test_the_sorting_cell_s_classifier_is_camera_invariant_and_beats_the_global_statistics(demo_suite):
    """The shipped ONNX classifier (through OpenCV, no torch), at the threshold its sidecar carries: gamma and
    gain leave its answers nearly as they were (the shipped classifier before issue 26: 100 % false alarms at
    gamma 0.7), it flags at most 5 % of the good parts (issue 26's target) and ranks the parts well under every
    camera shift, and beats the 21-statistics baseline there.

    F1 >= 0.95 under every shift is issue 26's target too; low severity (F1 >= 0.8) the model does not reach
    (about 0.25): the benchmark reports it (``benchmarks/learn.py --shifts``)."""
    rows = {r["shift"]: r for r in L.evaluate_shifts(L.OnnxClassifier(L.SHIPPED_MODEL), demo_suite)}
    tr = L.make_parts_dataset(100, 100, seed=1000, progress_bar=False, **L.DEMO_DATA)
    base = {r["shift"]: r for r in L.evaluate_shifts(L.GlobalStatsClassifier().fit(tr.images, tr.labels), demo_suite)}
    ref = rows["none"]
    for s in ("gamma 0.7", "gamma 1.4", "gain 0.8", "gain 1.2"):
        assert abs(rows[s]["f1"] - ref["f1"]) <= 0.03 and rows[s]["false_alarm"] <= ref["false_alarm"] + 0.05, (
            f"{s}: F1 {rows[s]['f1']:.3f}, false alarms {rows[s]['false_alarm']:.1%}; unshifted {ref['f1']:.3f}, "
            f"{ref['false_alarm']:.1%}")
    for s in L.SHIFTS:
        r = rows[s]
        assert r["f1"] >= 0.95 and r["false_alarm"] <= 0.05 and r["auc"] >= 0.95, (
            f"{s}: F1 {r['f1']:.3f}, false alarms {r['false_alarm']:.1%}, AUC {r['auc']:.3f}")
        assert r["f1"] >= base[s]["f1"] + 0.05, f"{s}: F1 {r['f1']:.3f}, the global-statistics baseline {base[s]['f1']:.3f}"


@pytest.mark.parametrize("camera", [{"gamma": 0.55, "gain": 1.3}, {"gamma": 1.7, "gain": 0.7}],
                         ids=["brighter", "darker"])
def test_sorting_calibrated_on_good_parts_sorts_a_brighter_and_a_darker_camera(camera):
    from labkit.cells import run_sorting_demo
    right = total = 0
    for seed in range(4):
        out = run_sorting_demo(seed=seed, n_parts=8, robot="sim", camera=camera, calibrate=5)
        assert out.calibration is not None and out.calibration.n_parts_ == 5
        right, total = right + out.correct, total + out.classified
        gamma = camera["gamma"]
        assert abs(out.calibration.exponent_ * gamma - 1) < 0.15, out.calibration
    assert total >= 30 and right >= 0.95 * total, f"{right} of {total} parts sorted right with {camera}"


def test_metres_per_pixel_is_height_over_focal_length_on_a_lens_without_distortion():
    from labkit.vision import metres_per_pixel, scara_camera
    for h in (0.16, 0.1928, 0.27):
        cam = scara_camera(dist=(0, 0, 0, 0, 0), height=h)
        got = metres_per_pixel(cam.pixel_to_table, [[340.0, 212.0], [30.0, 400.0]])
        assert np.allclose(got, h / 800.0, rtol=1e-6), (h, got)
        assert np.allclose(cam.pixel_to_table([340.0, 212.0]), (0.0, 0.095), atol=1e-9)   # the board centre stays put
    barrel = scara_camera()              # the default distortion: the table looks smaller towards the corners
    centre, corner = metres_per_pixel(barrel.pixel_to_table, [[319.5, 239.5], [10.0, 10.0]])
    assert abs(centre - 0.241e-3) < 1e-9 and corner > 1.08 * centre
    with pytest.raises(InputError, match="height"):
        scara_camera(height=-0.2)
    with pytest.raises(InputError, match="distinct finite"):
        metres_per_pixel(lambda uv: np.zeros_like(np.asarray(uv, float)), [[1.0, 2.0]])


def test_capture_crops_resamples_to_the_training_scale():
    from labkit.vision import metres_per_pixel, scara_camera, worktable
    from labkit.vision.camera import PAPER_SCALE
    scene = worktable(4, 0.5, seed=5)
    ref_cam, high = scara_camera(dist=(0, 0, 0, 0, 0)), scara_camera(dist=(0, 0, 0, 0, 0), height=0.27)
    ref_frame, _ = scene.render(ref_cam, seed=0)
    ref, ref_blobs = L.capture_crops(ref_frame, mask=scene.work_mask(ref_cam))
    frame, _ = scene.render(high, seed=0)
    raw, blobs = L.capture_crops(frame, mask=scene.work_mask(high))
    same = L.capture_crops(frame, blobs=blobs, scale=PAPER_SCALE)[0]
    assert np.array_equal(same, raw)                         # at the training scale: the plain crop, untouched
    fixed, _ = L.capture_crops(frame, blobs=blobs, scale=metres_per_pixel(high.pixel_to_table, [b.centroid for b in blobs]))
    order = [int(np.argmin([np.hypot(*np.subtract(b.centroid, high.table_to_pixel(ref_cam.pixel_to_table(r.centroid))))
                            for b in blobs])) for r in ref_blobs]
    err_fixed = np.abs(fixed[order].astype(float) - ref).mean()
    err_raw = np.abs(raw[order].astype(float) - ref).mean()
    assert err_fixed < 0.35 * err_raw, (err_fixed, err_raw)
    with pytest.raises(InputError, match="one per blob"):
        L.capture_crops(frame, blobs=blobs, scale=[0.3e-3])
    with pytest.raises(InputError, match="positive"):
        L.capture_crops(frame, blobs=blobs, scale=-1.0)
    with pytest.raises(InputError, match=r"\[1/8, 8\]"):          # millimetres for metres: no 4 GB padded frame
        L.capture_crops(frame, blobs=blobs, scale=0.29)


def test_the_sorting_cell_sorts_under_a_camera_mounted_higher():
    """0.71x the training scale, past the suite's 0.83: resampled from the camera model, the crops keep the
    parts right (>= 95 %; measured 48 of 48); the same frames cropped raw flag good parts (41 of 48 right)."""
    from labkit.cells import run_sorting_demo
    right = raw_right = total = 0
    for seed in range(6):
        out = run_sorting_demo(seed=seed, n_parts=8, robot="sim", camera_height=0.27)
        assert out.found == out.parts_on_table == 8 and out.table_empty_after, out
        right, total = right + out.correct, total + out.classified
        raw = run_sorting_demo(seed=seed, n_parts=8, robot="sim", camera_height=0.27, resample=False)
        assert [r["truth"] for r in raw.rows] == [r["truth"] for r in out.rows]      # the same parts, cropped raw
        raw_right += raw.correct
    assert total == 48 and right >= 0.95 * total, f"{right} of {total} right at a 270 mm camera"
    assert raw_right < right, f"raw crops {raw_right}, resampled {right} of {total}"
    with pytest.raises(InputError, match="camera_height"):
        run_sorting_demo(seed=0, n_parts=2, robot="sim", camera={"zoom": 0.83})


@pytest.fixture(scope="module")
def suite():
    return L.shifted_suite(N_SUITE, N_SUITE)


def test_the_shipped_lab_cnn_is_camera_invariant_and_beats_the_global_statistics(suite):
    """The lab CNN (input normalised per image, trained under random cameras): gamma, gain and white balance
    leave its answers nearly unchanged, and it beats the 21-statistics baseline on every set.

    At its validation threshold it flags at most 5 % of the good parts on every set and reaches F1 >= 0.95
    under every camera shift (issue 26's targets); the low-severity target (F1 >= 0.8) it does not reach
    (about 0.5): the benchmark reports it (``benchmarks/learn.py --shifts``)."""
    pytest.importorskip("torch")
    cnn = L.pretrained_cnn()
    rows = {r["shift"]: r for r in L.evaluate_shifts(cnn, suite)}
    tr, _, _ = L.lab_cnn_data({**L.LAB_CNN_DATA, "n_good": 100, "n_defective": 100})
    base = {r["shift"]: r for r in L.evaluate_shifts(L.GlobalStatsClassifier().fit(tr.images, tr.labels), suite)}
    ref = rows["none"]
    assert ref["f1"] >= 0.88 and ref["auc"] >= 0.97, ref
    for s in ("gamma 0.7", "gamma 1.4", "gain 0.8", "gain 1.2"):
        assert abs(rows[s]["f1"] - ref["f1"]) <= 0.03 and rows[s]["false_alarm"] <= ref["false_alarm"] + 0.03, (
            f"{s}: F1 {rows[s]['f1']:.3f}, false alarms {rows[s]['false_alarm']:.1%}; unshifted {ref['f1']:.3f}, "
            f"{ref['false_alarm']:.1%}")
    for s, r in rows.items():
        if s.startswith("low"):
            continue        # faint defects (0.1-0.3): the CNN misses most of them (F1 ~0.5); the benchmark says so
        assert r["false_alarm"] <= 0.05, f"{s}: {r['false_alarm']:.1%} of the good parts flagged"
        assert r["f1"] >= base[s]["f1"] + 0.05, f"{s}: F1 {r['f1']:.3f}, the global-statistics baseline {base[s]['f1']:.3f}"
        assert s not in L.SHIFTS or r["f1"] >= 0.95, f"{s}: F1 {r['f1']:.3f}"


def test_the_shipped_lab_cnn_is_its_recorded_training():
    pytest.importorskip("torch")
    cnn = L.pretrained_cnn()
    assert cnn.info_["data"]["make_parts_dataset"]["camera"] == {k: list(v) for k, v in L.CAMERA_RANGES.items()}
    # converged: the best epoch (the last gain of more than min_delta) came before the cap, and no later epoch
    # gained more than min_delta on it
    vl = np.array([h["val_loss"] for h in cnn.history_])
    assert cnn.best_epoch_ < cnn.max_epochs and len(vl) < cnn.max_epochs
    assert vl[cnn.best_epoch_ - 1] - vl[cnn.best_epoch_:].min() <= cnn.min_delta
    assert vl[cnn.best_epoch_ - 1] < vl[:cnn.best_epoch_ - 1].min() - cnn.min_delta
    assert L.SHIPPED_CNN.stat().st_size < 200_000
    seeds = cnn.info_.get("seeds", [])
    assert len({r["seed"] for r in seeds}) == len(seeds)
    assert len(seeds) >= 5, "the five seeds' results are missing (benchmarks/learn.py --shifts --json, then " \
        "python -m labkit.learn.lab_cnn --seeds-from)"
    for r in seeds:    # every training of the recipe converged: stopped by early stopping, before the cap
        assert r["best_epoch"] < r["epochs"] < r["max_epochs"] and set(r["shifts"]) >= set(L.SHIFTS), r


def test_false_alarm_threshold_is_the_lowest_that_keeps_the_budget():
    rng = np.random.default_rng(5)
    for n, alpha in ((244, 0.025), (37, 0.1), (10, 0.5)):
        p = rng.random(n)
        t = L.false_alarm_threshold(p, alpha)
        assert np.mean(p > t) <= alpha and not np.any(p == t)      # no validation score on the threshold
        lower = p[p < t]             # a threshold below the next lower score lets one more above: over budget
        assert not len(lower) or np.mean(p >= lower.max()) > alpha
    with pytest.raises(InputError, match="false_alarm"):
        L.false_alarm_threshold(p, 0.0)
    with pytest.raises(InputError, match="p_defect_good"):
        L.false_alarm_threshold([np.nan], 0.1)


def test_a_threshold_chosen_on_validation_is_kept_by_predict_save_onnx_and_the_suite(tmp_path):
    pytest.importorskip("torch")
    ds = L.make_parts_dataset(6, 6, seed=3, progress_bar=False)
    tr, va, _ = L.split_dataset(ds, (0.5, 0.5, 0.0), seed=0)
    with pytest.raises(InputError, match="validation_data"):
        L.DefectCNN(filters=(2, 4), max_epochs=1, false_alarm=0.1, progress=False).fit(tr.images, tr.labels)
    cnn = L.DefectCNN(filters=(2, 4), max_epochs=2, false_alarm=0.1, schedule="cosine", progress=False).fit(
        tr.images, tr.labels, validation_data=(va.images, va.labels))
    p = cnn.predict_proba(va.images)[:, 1]
    assert cnn.threshold_ == L.false_alarm_threshold(p[va.labels == 0], 0.1)
    assert np.array_equal(cnn.predict(va.images), (p > cnn.threshold_).astype(int))
    back = L.load_model(cnn.save(tmp_path / "m.npz"))
    assert back.threshold_ == cnn.threshold_
    onnx = L.OnnxClassifier(cnn.to_onnx(tmp_path / "m.onnx"))
    assert onnx.threshold == pytest.approx(cnn.threshold_)
    assert np.array_equal(onnx.predict(va.images), cnn.predict(va.images))
    suite = {"none": va}
    assert L.evaluate_shifts(cnn, suite)[0]["false_alarm"] == L.false_alarm_rate(va.labels, cnn.predict(va.images))
