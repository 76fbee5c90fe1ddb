"""Zinc-plated steel parts ([ParallelScara] §4: small galvanised brake parts), with and without surface defects.

One renderer draws a part as an RGBA sprite on a metric grid; the worktable
(:mod:`labkit.vision.scene`) composites sprites into its table texture, and
:func:`render_part` makes the 90x90 px crops the learning labs train on
([ParallelScara]: 307 good + 307 defective crops of 90x90 px).

Shapes (lengths in metres): ``"disc"`` is a washer (outer radius ``size/2``,
hole radius ``size/6``); ``"bracket"`` a rounded plate ``size`` x ``size/2``
with two holes. Defects: ``"spot"`` (dark corrosion spots), ``"scratch"``
(thin lines through the plating), ``"stain"`` (a dull, yellowish patch where
the passivation failed).
"""

from dataclasses import dataclass, field

import cv2
import numpy as np

from labkit.errors import InputError

__all__ = ["Part", "KINDS", "DEFECTS", "part_sprite", "render_part"]

KINDS = ("disc", "bracket")
DEFECTS = ("spot", "scratch", "stain")
ZINC_BGR = np.array([196.0, 188.0, 176.0])     # bluish silver
TABLE_BGR = np.array([62.0, 66.0, 70.0])


@dataclass
class Part:
    """A zinc-plated part lying on the table (the module docstring's kinds and defects).

    Parameters
    ----------
    kind : {"disc", "bracket"}
        A washer or a rounded plate with two holes.
    position : (x, y)
        Its area centroid, m, table frame.
    angle : float
        Rotation about the vertical, rad (a bracket's long axis from +x).
    size : float
        Outer diameter (disc) or length (bracket), m, 2-100 mm.
    defect : None, bool or str
        None (good), one of :data:`DEFECTS`, or True for one picked by ``seed``.
    seed : int
        Seeds the plating texture and the defect's shape.
    gloss : float
        Strength of the glossy highlight, 0-1.
    name : str
        A label carried into the scene's ground truth.

    Examples
    --------
    >>> from labkit.vision import Part
    >>> p = Part("bracket", position=(0.02, 0.1), size=0.016, defect="scratch")
    >>> print(f"reaches {p.radius * 1e3:.2f} mm from its centre")
    reaches 8.94 mm from its centre
    """

    kind: str = "disc"
    position: tuple = (0.0, 0.1)
    angle: float = 0.0
    size: float = 0.012
    defect: object = None
    seed: int = 0
    gloss: float = 0.6
    name: str = field(default="")

    def __post_init__(self):
        if self.kind not in KINDS:
            raise InputError(f"part kind must be one of {KINDS}; got {self.kind!r}")
        if self.defect is True:
            self.defect = DEFECTS[np.random.default_rng(self.seed).integers(len(DEFECTS))]
        if self.defect is False:
            self.defect = None
        if self.defect is not None and self.defect not in DEFECTS:
            raise InputError(f"defect must be None, True or one of {DEFECTS}; got {self.defect!r}")
        if not (np.isfinite(self.size) and 0.002 <= self.size <= 0.1):
            raise InputError(f"part size must be between 2 mm and 100 mm (in metres); got {self.size!r}")

    @property
    def radius(self):
        """Radius of a circle around the part (m)."""
        return self.size / 2 if self.kind == "disc" else np.hypot(self.size, self.size / 2) / 2


def _signed_distance(kind, size, x, y):
    """Signed distance (m, negative inside) to the part's outline in its own frame (holes are outside)."""
    if kind == "disc":
        rho = np.hypot(x, y)
        return np.maximum(rho - size / 2, size / 6 - rho)
    L, W, rc = size / 2, size / 4, size / 8
    qx, qy = np.abs(x) - (L - rc), np.abs(y) - (W - rc)
    box = np.hypot(np.maximum(qx, 0), np.maximum(qy, 0)) + np.minimum(np.maximum(qx, qy), 0) - rc
    rh, hx = size / 12, size * 0.3
    h1 = rh - np.hypot(x - hx, y)
    h2 = rh - np.hypot(x + hx, y)
    return np.maximum(box, np.maximum(h1, h2))


def _smooth_noise(rng, shape, cell):
    """Blocky value noise (zinc spangle facets): random values on cells of ``cell`` texels."""
    gh, gw = max(2, int(np.ceil(shape[0] / cell)) + 1), max(2, int(np.ceil(shape[1] / cell)) + 1)
    coarse = rng.standard_normal((gh, gw)).astype(np.float32)
    big = cv2.resize(coarse, (gw * cell, gh * cell), interpolation=cv2.INTER_NEAREST)[: shape[0], : shape[1]]
    return cv2.GaussianBlur(big, (0, 0), max(cell / 6, 0.5))


def part_sprite(part, res, light=(0.4, -0.5), gain=1.0):
    """Render ``part`` on a square metric grid of ``res`` metres per texel.

    Returns
    -------
    bgr : ndarray, float32, shape (n, n, 3)
        Colour, 0-255.
    alpha : ndarray, float32, shape (n, n)
        Coverage 0-1 (anti-aliased outline; 0 in the holes).
    half : float
        Half-width of the grid (m); texel (i, j) centres sit at
        ``(-half + (j + 0.5) res, half - (i + 0.5) res)`` in the part's rotated frame.
    """
    rng = np.random.default_rng(part.seed)
    half = part.radius + 3 * res
    n = int(np.ceil(2 * half / res))
    half = n * res / 2
    c = -half + (np.arange(n) + 0.5) * res
    X, Y = np.meshgrid(c, -c)                     # world-aligned (x right, y up)
    ca, sa = np.cos(part.angle), np.sin(part.angle)
    x, y = ca * X + sa * Y, -sa * X + ca * Y      # into the part's frame
    sd = _signed_distance(part.kind, part.size, x, y)
    alpha = np.clip(0.5 - sd / res, 0, 1).astype(np.float32)
    # shading: base zinc, spangle facets, bevelled edge, glossy highlight (in the world frame)
    spangle = _smooth_noise(rng, (n, n), max(2, int(0.0012 / res)))
    fine = rng.standard_normal((n, n)).astype(np.float32)
    bevel = np.clip(-sd / (0.08 * part.size), 0, 1)
    lx, ly = light
    hx, hy = lx * part.radius * 0.5, ly * part.radius * 0.5
    spec = part.gloss * np.exp(-((X - hx) ** 2 + (Y - hy) ** 2) / (2 * (0.45 * part.radius) ** 2))
    shade = (0.72 + 0.28 * bevel) * (0.92 + 0.08 * (X * lx + Y * ly) / part.radius)
    grey = shade * (1 + 0.045 * spangle + 0.012 * fine)
    bgr = ZINC_BGR[None, None, :] * grey[..., None] * gain + 70 * spec[..., None] * gain
    if part.defect is not None:
        bgr = _add_defect(bgr, part, x, y, res, rng)
    return np.clip(bgr, 0, 255).astype(np.float32), alpha, half


def _add_defect(bgr, part, x, y, res, rng):
    R = part.size / 2 if part.kind == "disc" else part.size / 4
    if part.defect == "spot":
        k = rng.integers(1, 4)
        for _ in range(k):
            ang, rr = rng.uniform(0, 2 * np.pi), rng.uniform(0.45, 0.8) * R
            cx, cy = (rr * np.cos(ang), rr * np.sin(ang)) if part.kind == "disc" else \
                (rng.uniform(-0.15, 0.15) * part.size, rng.uniform(-0.45, 0.45) * R)
            rad = rng.uniform(0.15, 0.25) * R
            w = np.clip(1.2 - np.hypot(x - cx, y - cy) / rad, 0, 1)[..., None]
            bgr = bgr * (1 - 0.8 * w) + np.array([48.0, 58.0, 82.0]) * 0.8 * w
    elif part.defect == "scratch":
        for _ in range(rng.integers(1, 3)):
            ang = rng.uniform(0, np.pi)
            off = rng.uniform(-0.4, 0.4) * R
            d = np.abs(-np.sin(ang) * x + np.cos(ang) * y - off)
            along = np.abs(np.cos(ang) * x + np.sin(ang) * y)
            w = (np.clip(1.5 - d / max(0.06e-3, res), 0, 1) * (along < 0.8 * part.size / 2))[..., None]
            bgr = bgr * (1 - 0.7 * w) + 40.0 * 0.7 * w
    elif part.defect == "stain":
        cx, cy = rng.uniform(-0.3, 0.3, 2) * R
        ang = rng.uniform(0, 2 * np.pi)
        rx, ry = rng.uniform(0.35, 0.6) * R, rng.uniform(0.25, 0.45) * R
        u = np.cos(ang) * (x - cx) + np.sin(ang) * (y - cy)
        v = -np.sin(ang) * (x - cx) + np.cos(ang) * (y - cy)
        wob = 1 + 0.25 * np.sin(5 * np.arctan2(v, u) + rng.uniform(0, 6))
        w = np.clip((1 - np.hypot(u / rx, v / ry) / wob) * 3, 0, 1)[..., None]
        bgr = bgr * (1 - 0.55 * w) + np.array([70.0, 120.0, 140.0]) * 0.55 * w
    return bgr


def render_part(kind="disc", defect=None, size_px=90, scale=0.241e-3, part_size=None, seed=None,
                variation=1.0, supersample=3):
    """One ``size_px`` square BGR uint8 crop of a part at its centre, as [ParallelScara]'s data set (90x90 px).

    Parameters
    ----------
    kind : {"disc", "bracket"}
        The part's shape.
    defect : None, True or str
        None (good), True (a random kind) or one of :data:`DEFECTS`.
    size_px : int
        Side of the crop, px (16 at least).
    scale : float
        Metres per pixel ([ParallelScara]'s camera: 0.241 mm/px).
    part_size : float, optional
        Part size, m; random around 14 mm (disc) / 17 mm (bracket) by default.
    seed : int
        Seeds pose (angle, +-3 px offset), lighting (gain 0.85-1.15, highlight direction), gloss,
        plating texture and the defect's shape.
    variation : float
        0 renders the canonical pose and lighting, 1 the full seeded variation.
    supersample : int
        Samples per pixel along each axis.

    Returns
    -------
    ndarray, uint8, shape (size_px, size_px, 3)

    Examples
    --------
    >>> from labkit.vision import render_part
    >>> good = render_part("disc", None, seed=1, variation=0)     # canonical pose and lighting
    >>> spot = render_part("disc", "spot", seed=1, variation=0)   # the same part, corroded
    >>> good.shape, bool(spot.mean() < good.mean())               # dark spots on the plating
    ((90, 90, 3), True)
    """

    if kind not in KINDS:
        raise InputError(f"kind must be one of {KINDS}; got {kind!r}")
    size_px = int(size_px)
    if size_px < 16:
        raise InputError(f"size_px must be at least 16; got {size_px}")
    rng = np.random.default_rng(seed)
    v = float(variation)
    base = 0.014 if kind == "disc" else 0.017
    psize = part_size if part_size is not None else base * (1 + v * rng.uniform(-0.08, 0.08))
    ang = v * rng.uniform(0, 2 * np.pi)
    light = (0.4 + v * rng.uniform(-0.4, 0.4), -0.5 + v * rng.uniform(-0.4, 0.4))
    gain = 1 + v * rng.uniform(-0.15, 0.15)
    gloss = 0.6 + v * rng.uniform(-0.4, 0.3)
    offset = v * rng.uniform(-3, 3, 2) * scale
    part = Part(kind, (0.0, 0.0), ang, psize, defect, int(rng.integers(2 ** 31)), gloss)
    res = scale / supersample
    bgr, alpha, half = part_sprite(part, res, light, gain)
    return composite_crop(bgr, alpha, size_px, supersample, res, offset, gain, rng)


def composite_crop(bgr, alpha, size_px, supersample, res, offset, gain, rng):
    """A part sprite (``bgr``, ``alpha`` from :func:`part_sprite`) on a noisy table, as a
    ``size_px`` x ``size_px`` BGR uint8 crop rendered ``supersample`` times finer and area-averaged.

    ``res`` is the sprite's metres per (supersampled) pixel; the sprite's centre lands at the
    crop centre plus ``offset`` (x, y metres); ``gain`` scales the table's brightness.
    """
    N = size_px * supersample
    canvas = np.empty((N, N, 3), np.float32)
    canvas[:] = TABLE_BGR * gain
    canvas += rng.standard_normal((N, N, 1)).astype(np.float32) * 1.5
    n = bgr.shape[0]
    c0 = N / 2 - n / 2 + offset[0] / res
    r0 = N / 2 - n / 2 - offset[1] / res
    M = np.float32([[1, 0, c0], [0, 1, r0]])
    sb = cv2.warpAffine(bgr, M, (N, N), flags=cv2.INTER_LINEAR, borderValue=0)
    sa = cv2.warpAffine(alpha, M, (N, N), flags=cv2.INTER_LINEAR, borderValue=0)[..., None]
    canvas = canvas * (1 - sa) + sb * sa
    out = cv2.resize(canvas, (size_px, size_px), interpolation=cv2.INTER_AREA)
    return np.clip(out + 0.5, 0, 255).astype(np.uint8)
