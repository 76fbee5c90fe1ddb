"""``labkit demo``'s sorting cell locates the parts through the calibration lab 05 teaches, not the true camera.

The errors it prints are checked against the synthetic camera's true model, recomputed here
independently (the true camera, the seeded worktable's true part centres, cv2.projectPoints).
"""

import argparse
import re

import numpy as np
import pytest

import labkit.vision as V
from labkit import demo


@pytest.fixture(scope="module")
def cal():
    return demo.calibrate_cell(seed=0)


def _rows(summary):
    uv = np.array([r["pixel"] for r in summary.rows], float)
    xy = np.array([r["robot"] for r in summary.rows], float)
    return uv, xy


def test_calibrations_are_the_lab05_ones_and_deterministic(cal):
    cam = V.scara_camera()
    # the eq 4 calibration recovers the paper's scale and board centre (lab 05's checks), errs ~1 mm at the corners
    assert abs(cal.scale.scale - 0.241e-3) < 0.01e-3 and np.allclose(cal.scale.centre_pixel, (340, 212), atol=2)
    assert 0.5e-3 < cal.scale.max_error < 1.3e-3
    # the full calibration finds the true intrinsics and puts the board's true corners within 0.3 mm
    assert np.allclose(cal.full.K, cam.K, atol=20)
    W = cal.board_truth.board["world"]
    err = np.linalg.norm(cal.full.pixel_to_table(cam.project(W)) - W[:, :2], axis=-1)
    assert err.max() < 0.3e-3
    again = demo.calibrate_cell(seed=0)
    assert np.array_equal(again.full.K, cal.full.K) and again.scale.scale == cal.scale.scale


@pytest.mark.parametrize("kind", demo.CALIBRATIONS)
def test_located_positions_come_from_the_calibration(cal, kind):
    summary, _, _ = demo.sorting_cell(seed=0, n_parts=5, calibration=kind, cal=cal)
    assert summary.located_by == kind and summary.placed == summary.found == 5 and not summary.errors
    uv, xy = _rows(summary)
    # exactly the calibration's map of the detected pixels, and not the true camera's
    assert np.allclose(xy, cal.locator(kind)(uv), atol=1e-12, rtol=0)
    assert np.abs(xy - cal.camera.pixel_to_table(uv, 0.0)).max() > 1e-6

    # perturb the calibration by a known table offset d: every located part moves by d
    d = np.array([0.003, -0.002])
    if kind == "scale":
        s = cal.scale
        bad = V.ScaleCalibration(s.scale, s.v_x - d[0], s.v_y + d[1], s.t_y, s.t_x)
        moved = demo.CellCalibration(bad, cal.full, cal.camera, cal.board_truth)
    else:
        f = cal.full   # X_c = R X_w + t: t + R (-d, 0) makes every ray meet the table d further along
        bad = V.CameraCalibration(f.K, f.dist, f.size, f.rms, f.R, f.t - f.R @ np.array([d[0], d[1], 0.0]))
        bad.used = f.used
        moved = demo.CellCalibration(cal.scale, bad, cal.camera, cal.board_truth)
    summary2, _, _ = demo.sorting_cell(seed=0, n_parts=5, calibration=kind, cal=moved)
    uv2, xy2 = _rows(summary2)
    assert np.array_equal(uv2, uv)
    assert np.allclose(xy2 - xy, d, atol=1e-9, rtol=0)


def test_printed_errors_are_the_true_models(cal, capsys):
    args = argparse.Namespace(seed=0, parts=6, no_html=True, out=None, kinematics_only=False, calibration="full")
    assert demo.run(args) == 0
    text = capsys.readouterr().out
    cam = V.scara_camera()

    # calibrateCamera's fit RMS and the RMS against the true camera (board corners on the table)
    m = re.search(r"RMS reprojection ([\d.]+) px \(fit\), ([\d.]+) px against the true camera", text)
    assert m, text[-2000:]
    fit, true_rms = map(float, m.groups())
    assert abs(fit - np.sqrt(np.mean(np.square(cal.full.per_view)))) < 6e-4
    import cv2
    W = cal.board_truth.board["world"]
    p, _ = cv2.projectPoints(W, cv2.Rodrigues(cal.full.R)[0], cal.full.t, cal.full.K, cal.full.dist)
    d = p.reshape(-1, 2) - cam.project(W)
    assert abs(true_rms - np.sqrt(np.mean(np.sum(d ** 2, axis=1)))) < 6e-4
    m = re.search(r"Fig 9 max error on the board ([\d.]+) mm", text)
    assert m and abs(float(m.group(1)) - cal.scale.max_error * 1e3) < 6e-3

    # the sorted parts, as printed: located centres vs the seeded worktable's true centres, and vs the true camera
    rows = re.findall(r"^\s*\d+\s+\(\s*([-\d.]+),\s*([-\d.]+)\)\s+\(\s*([-\d.]+),\s*([-\d.]+)\)", text, re.MULTILINE)
    assert len(rows) == 6
    uv = np.array([r[:2] for r in rows], float)
    xy = np.array([r[2:] for r in rows], float) * 1e-3
    true_xy = np.array([p.position[:2] for p in V.worktable(6, demo.DEFECT_RATE, seed=0).parts])
    located = np.linalg.norm(xy[:, None] - true_xy[None], axis=-1).min(axis=1)
    share = np.linalg.norm(xy - cam.pixel_to_table(uv, 0.0), axis=-1)
    m = re.search(r"located part centres vs the true ones: mean ([\d.]+) mm, max ([\d.]+) mm \(the calibration's "
                  r"share, vs the true camera at the same pixels: mean ([\d.]+) mm, max ([\d.]+) mm\)", text)
    assert m, text[-2000:]
    got = np.array(m.groups(), float)
    want = np.array([located.mean(), located.max(), share.mean(), share.max()]) * 1e3
    # printed pixels have 0.1 px (0.012 mm on the table) and positions 0.01 mm
    assert np.allclose(got, want, atol=0.03, rtol=0), (got, want)
    assert got[1] < 0.5 and got[3] > 0.0     # a real calibration: small, but not the true camera


def test_bad_calibration_name_is_refused(cal):
    with pytest.raises(ValueError, match="unknown calibration 'fisheye'; allowed: full, scale"):
        demo.sorting_cell(seed=0, n_parts=2, calibration="fisheye", cal=cal)
    with pytest.raises(ValueError, match="allowed: full, scale"):
        cal.locator("true")
