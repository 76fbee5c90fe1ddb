"""detect_parts under the shifts a real camera brings, and the noise pre-filter it gained for them.

Oracles: the synthetic scenes' ground truth (part centres in pixels), the noise a test adds itself
(its sigma is known), and a Monte-Carlo count of the Sobel edges that pure noise makes.
The scenes use seeds no other test, lab or benchmark uses.
"""

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")

import labkit.vision as V  # noqa: E402
from labkit.errors import InputError  # noqa: E402

N_SCENES = 8
GREY = np.sqrt(0.299 ** 2 + 0.587 ** 2 + 0.114 ** 2)   # noise of sigma per BGR channel is GREY * sigma in grey


@pytest.fixture(scope="module")
def scenes():
    out = []
    for s in range(N_SCENES):
        scene = V.worktable(6, defect_rate=0.5, seed=31_000 + s, boxes=s % 2 == 0)
        img, truth = scene.render(seed=s)
        out.append((img, truth.part_pixels(), scene.work_mask()))
    return out


def camera(img, kind, value, seed):
    """``img`` as another camera would give it: gamma, gain, defocus blur or sensor noise (grey levels per channel)."""
    f = img.astype(np.float64)
    if kind == "gamma":
        f = 255.0 * (f / 255.0) ** value
    elif kind == "gain":
        f = f * value
    elif kind == "blur":
        f = cv2.GaussianBlur(f, (0, 0), value)
    elif kind == "noise":
        f = f + np.random.default_rng(seed).normal(0.0, value, f.shape)
    return np.clip(np.round(f), 0, 255).astype(np.uint8)


def score(scenes, kind, value, **kw):
    """Missed parts, spurious blobs per frame (worst frame) and centroid errors (px) of the found parts."""
    missed, spurious, errors = 0, 0, []
    for k, (img, gt, mask) in enumerate(scenes):
        found = np.array([b.centroid for b in V.detect_parts(camera(img, kind, value, k), mask, **kw)]).reshape(-1, 2)
        d = np.linalg.norm(found[:, None] - gt[None], axis=-1) if len(found) else np.full((0, len(gt)), np.inf)
        hit = d.min(axis=0, initial=np.inf) <= 3.0
        missed += int((~hit).sum())
        errors.extend(d.min(axis=0)[hit])
        spurious = max(spurious, int((d.min(axis=1) > 3.0).sum()))
    return missed, spurious, np.array(errors)


SHIFTS = [("none", 0), ("gamma", 0.7), ("gamma", 1.4), ("gain", 0.7), ("gain", 1.3), ("blur", 1.5),
          ("noise", 2), ("noise", 4), ("noise", 6), ("noise", 8), ("noise", 10)]


@pytest.mark.parametrize("kind, value", SHIFTS, ids=[f"{k}-{v}" for k, v in SHIFTS])
def test_detect_parts_holds_under_camera_shifts(scenes, kind, value):
    missed, spurious, err = score(scenes, kind, value)
    assert missed == 0, f"{kind} {value}: {missed} of {6 * N_SCENES} parts missed"
    assert spurious <= 1, f"{kind} {value}: {spurious} spurious blobs in one frame (at most 1 allowed)"
    assert err.max() <= (0.5 if kind in ("none", "gamma", "gain") else 1.0), \
        f"{kind} {value}: centroid error up to {err.max():.2f} px"


def test_the_papers_pipeline_alone_breaks_under_noise(scenes):
    # what the pre-filter is for: without it, sigma 8 per channel floods the table with edges of noise
    missed, spurious, _ = score(scenes, "noise", 8, noise=0)
    assert missed > 3 * N_SCENES or spurious > 5, (missed, spurious)
    assert score(scenes, "noise", 8)[:2] == (0, 0)


def test_clean_frames_get_the_papers_pipeline_exactly(scenes):
    for k, (img, _, mask) in enumerate(scenes[:4]):
        for im in (img, camera(img, "noise", 1.5, k)):
            a, b = V.detect_parts(im, mask), V.detect_parts(im, mask, noise=0)
            assert [(x.centroid, x.area, x.bbox) for x in a] == [(x.centroid, x.area, x.bbox) for x in b]
            st = V.detection_stages(im, mask)
            assert st["smoothed"] is st["gray"]


@pytest.mark.parametrize("sigma", [1.0, 3.0, 6.0, 10.0])
def test_estimate_noise_recovers_the_noise_added(scenes, sigma):
    img, _, mask = scenes[1]
    gray = cv2.cvtColor(camera(img, "noise", sigma, 7), cv2.COLOR_BGR2GRAY)
    # the table's own mottling and the part edges add a little; 8-bit rounding adds 1/12 in variance
    want = np.hypot(GREY * sigma, np.sqrt(1 / 12))
    assert V.estimate_noise(gray, mask) == pytest.approx(want, rel=0.15)
    flat = np.clip(np.round(120 + np.random.default_rng(1).normal(0, sigma, (200, 300))), 0, 255).astype(np.uint8)
    assert V.estimate_noise(flat) == pytest.approx(sigma, rel=0.05)


@pytest.mark.parametrize("sigma", [2.5, 4.0, 6.7, 9.0])
def test_presmoothing_keeps_noise_edges_under_the_false_rate(sigma):
    rng = np.random.default_rng(int(sigma * 10))
    noise = np.clip(np.round(128 + rng.normal(0, sigma, (600, 600))), 0, 255).astype(np.uint8)

    def edge_rate(rho):
        g = cv2.GaussianBlur(noise, (0, 0), rho) if rho else noise
        E = np.hypot(cv2.Sobel(g, cv2.CV_64F, 1, 0, ksize=3), cv2.Sobel(g, cv2.CV_64F, 0, 1, ksize=3))
        return float((E[5:-5, 5:-5] > 25).mean())

    rho = V.presmoothing(sigma)
    assert rho > 0 and edge_rate(0) > 0.01
    assert edge_rate(rho) <= 2 * V.noise.FALSE_EDGE_RATE          # the promise, within Monte-Carlo scatter
    assert edge_rate(max(rho - 0.2, 0.1)) > V.noise.FALSE_EDGE_RATE  # and no wider than needed
    assert V.presmoothing(1.5) == 0.0 and V.presmoothing(0) == 0.0


def test_noise_stage_bad_input(scenes):
    img, _, mask = scenes[0]
    with pytest.raises(InputError, match="'auto'"):
        V.detect_parts(img, noise="loud")
    with pytest.raises(InputError, match="noise"):
        V.detect_parts(img, noise=-1.0)
    with pytest.raises(InputError, match="false_rate"):
        V.presmoothing(3.0, false_rate=0)
    with pytest.raises(InputError, match="mask selects no pixel"):
        V.estimate_noise(np.full((20, 20), 9, np.uint8), np.zeros((20, 20), bool))
    with pytest.raises(InputError, match="3 x 3"):
        V.estimate_noise(np.full((2, 20), 9, np.uint8))
