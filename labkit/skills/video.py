"""Synthetic demonstration video: an arm performing [DesktopArm]'s ten action primitives.

The paper records a chemist with a fixed camera (320x240, 25 fps, changes in
lighting, background and occlusion, §4.1). The labs need video without
recordings, so :func:`make_clip` draws a side view of a two-link human arm
(shoulder, elbow, hand) over a bench with a test-tube rack (left), a glass-rod
holder (right) and a dish of solid (centre), and moves the hand along a
per-primitive path (Table 4's descriptions):

==  =====================  ==========================================================
1   take test tube         reach to the rack, grasp, come back up holding a tube
2   shake test tube        tube in hand, repeated side-to-side strokes
3   stir                   hand draws circles in one place
4   liquid titration       hand high, wrist vertical, small squeezes; drops fall
5   rinse instrument       tube in hand tipped up and down (tube rotates)
6   take glass rod         reach to the holder on the right, come back with the rod
7   grip solid             reach down to the dish, pinch (fingers close), lift
8   place solid            solid in hand carried over the tube, released, falls
9   place test tube        tube carried to the rack and let go, hand comes back
10  take high test tube    tube in hand raised to head height
==  =====================  ==========================================================

Every clip varies from its seed (speed, amplitude, position, lighting, noise, an
occluder: :func:`make_clip`). :func:`make_demonstration` chains clips with idle
pauses into a long demonstration with the true segments.
"""

from dataclasses import dataclass, field

import cv2
import numpy as np

from labkit.errors import InputError
from labkit.skills.library import PRIMITIVES

__all__ = ["FPS", "make_clip", "make_dataset", "make_demonstration", "Demonstration", "Clip"]

FPS = 10.0
_SKIN = (205, 160, 130)
_SLEEVE = (60, 90, 170)
_TUBE = (120, 200, 235)
_ROD = (200, 200, 200)
_SOLID = (150, 90, 40)
_RACK = (90, 60, 40)
_DROP = (40, 120, 230)


@dataclass
class Clip:
    """One synthetic clip of a primitive.

    Parameters
    ----------
    frames : ndarray of uint8, shape (T, H, W, 3)
        RGB frames.
    primitive : int
        The Table 4 primitive performed.
    fps : float
        Frames per second.
    params : dict, optional
        The variation drawn (duration, amplitude, noise, occlusion, lighting, seed).

    Examples
    --------
    >>> from labkit.skills import make_clip
    >>> clip = make_clip(5, seed=1, size=32, duration=2.0)
    >>> clip.primitive, clip.frames.shape, clip.params["duration"]
    (5, (20, 32, 32, 3), 2.0)
    """

    frames: np.ndarray
    primitive: int
    fps: float
    params: dict = field(default_factory=dict)


def _smooth(u):
    """Minimum-jerk time scaling of u in [0, 1]."""
    return u * u * u * (10 - 15 * u + 6 * u * u)


def _via(points, u):
    """Point on a piecewise min-jerk path through ``points`` at phase u in [0, 1]."""
    pts = np.asarray(points, float)
    k = len(pts) - 1
    s = np.clip(u, 0, 1) * k
    i = np.minimum(s.astype(int), k - 1)
    w = _smooth(s - i)[..., None]
    return pts[i] * (1 - w) + pts[i + 1] * w


def _path(p, u, amp, rng_phase):
    """Hand position (x, y in [0,1] image units, y down), held object, object angle, fingers closed, per u.

    Returns arrays over u: hand (n, 2), holding (n,) str codes, angle (n,), closed (n,).
    """
    n = len(u)
    rest = np.array([0.5, 0.62])
    hold = np.zeros(n, dtype=object)
    ang = np.zeros(n)
    closed = np.zeros(n, bool)
    a = amp
    if p == 1:
        h = _via([rest, [0.2, 0.55], [0.16, 0.72], [0.2, 0.55], rest], u)
        hold[:] = np.where(u > 0.5, "tube", "")
        closed = u > 0.5
    elif p == 2:
        x = rest[0] + 0.16 * a * np.sin(2 * np.pi * 3 * u + rng_phase) * np.sin(np.pi * u)
        h = np.stack([x, np.full(n, rest[1] - 0.05)], 1)
        hold[:] = "tube"
        closed[:] = True
    elif p == 3:
        th = 2 * np.pi * 2.5 * u + rng_phase
        r = 0.11 * a * np.sin(np.pi * u) ** 0.5
        h = np.stack([rest[0] + r * np.cos(th), rest[1] + 0.05 + 0.6 * r * np.sin(th)], 1)
        hold[:] = "rod"
        closed[:] = True
    elif p == 4:
        up = np.array([0.5, 0.38])
        h = _via([rest, up, up, up, rest], u)
        h = h + np.stack([np.zeros(n), 0.02 * a * np.sin(2 * np.pi * 4 * u) * (np.abs(u - 0.5) < 0.3)], 1)
        hold[:] = "tube"
        ang[:] = 0.0
        closed[:] = True
    elif p == 5:
        h = _via([rest, [0.5, 0.5], [0.5, 0.5], rest], u)
        hold[:] = "tube"
        ang = 1.2 * a * np.sin(2 * np.pi * 2 * u) * np.sin(np.pi * u)
        closed[:] = True
    elif p == 6:
        h = _via([rest, [0.82, 0.5], [0.86, 0.66], [0.82, 0.5], rest], u)
        hold[:] = np.where(u > 0.5, "rod", "")
        closed = u > 0.5
    elif p == 7:
        h = _via([rest, [0.5, 0.8], [0.5, 0.8], rest], u)
        closed = u > 0.45
        hold[:] = np.where(u > 0.55, "solid", "")
    elif p == 8:
        h = _via([rest, [0.32, 0.5], [0.3, 0.6], [0.32, 0.5], rest], u)
        hold[:] = np.where(u < 0.5, "solid", "")
        closed = u < 0.5
    elif p == 9:
        h = _via([rest, [0.2, 0.55], [0.16, 0.72], [0.2, 0.55], rest], u)
        hold[:] = np.where(u < 0.5, "tube", "")
        closed = u < 0.5
    elif p == 10:
        h = _via([rest, [0.45, 0.25], [0.45, 0.2], [0.45, 0.25], rest], u)
        hold[:] = "tube"
        closed[:] = True
    else:
        raise InputError(f"no action primitive {p!r}; Table 4 numbers them 1 to {len(PRIMITIVES)}")
    if p not in (2, 3):
        h = rest + (h - rest) * a
    return h, hold, ang, closed


def _elbow(sh, hand, l1, l2):
    """Elbow of a 2-link arm from shoulder ``sh`` to ``hand`` (elbow below the line), arrays (n, 2)."""
    d = hand - sh
    r = np.clip(np.linalg.norm(d, axis=1), 1e-6, l1 + l2 - 1e-6)
    cos_a = np.clip((l1 ** 2 + r ** 2 - l2 ** 2) / (2 * l1 * r), -1, 1)
    base = np.arctan2(d[:, 1], d[:, 0])
    a = base + np.arccos(cos_a)
    return sh + l1 * np.stack([np.cos(a), np.sin(a)], 1)


def _background(size, gain, grad, rng, offset):
    yy, xx = np.mgrid[0:size, 0:size] / size
    light = gain * (1.0 + grad[0] * (xx - 0.5) + grad[1] * (yy - 0.5))
    img = np.empty((size, size, 3), float)
    img[...] = np.array([225, 220, 210], float)
    table = int(0.78 * size)
    img[table:] = (170, 150, 120)
    s = size
    ox = offset[0]
    cv2.rectangle(img, (int((0.08 + ox) * s), int(0.66 * s)), (int((0.26 + ox) * s), table), _RACK, -1)  # rack
    cv2.rectangle(img, (int((0.84 + ox) * s), int(0.6 * s)), (int((0.9 + ox) * s), table), (110, 110, 120), -1)
    cv2.ellipse(img, (int((0.5 + ox) * s), int(0.84 * s)), (int(0.09 * s), int(0.03 * s)), 0, 0, 360, (190, 190, 200), -1)
    return img, light


def make_clip(primitive, seed=0, size=64, fps=FPS, duration=None, amplitude=None, noise=None,
              occlusion=None, lighting=None, position=None, gradient=None):
    """A seeded synthetic clip of the arm performing one primitive (the module docstring's scene).

    Parameters
    ----------
    primitive : int
        Table 4 number, 1-10.
    seed : int
        Draws every unset variation below.
    size : int
        Frame width and height in pixels (32 to 320).
    fps : float
        Frames per second.
    duration : float, optional
        Seconds (default: 1.6-2.8 s, i.e. the speed varies).
    amplitude : float, optional
        Scale of the motion (default 0.75-1.15).
    noise : float, optional
        Std of Gaussian pixel noise (default 2-9 grey levels).
    occlusion : bool, optional
        Whether an occluding block crosses the frames (default: 30 % of clips).
    lighting : float, optional
        Global light gain (default 0.7-1.2).
    position : (dx, dy), optional
        Offset of the scene and the arm, image units (default: +-0.06 each).
    gradient : (gx, gy), optional
        Lighting gradient across the frame (default: +-0.4 each).

    Returns
    -------
    Clip
        With T = round(duration x fps) frames (at least 4) and the variation drawn in ``params``.

    Examples
    --------
    >>> from labkit.skills import make_clip
    >>> clip = make_clip(3, seed=0)            # stir
    >>> clip.frames.shape, clip.frames.dtype.name, clip.fps
    ((27, 64, 64, 3), 'uint8', 10.0)
    >>> clip.params["duration"]                # 27 frames at 10 fps
    2.7
    >>> bool((make_clip(3, seed=0).frames == clip.frames).all())   # same seed, same clip
    True
    >>> make_clip(3, seed=0, duration=2.0, size=32).frames.shape
    (20, 32, 32, 3)
    """
    p = int(primitive)
    if p not in PRIMITIVES:
        raise InputError(f"no action primitive {primitive!r}; Table 4 numbers them 1 to {len(PRIMITIVES)}")
    size = int(size)
    if not 32 <= size <= 320:
        raise InputError(f"size = {size} pixels; allowed 32 to 320")
    rng = np.random.default_rng([int(seed), p])
    dur = rng.uniform(1.6, 2.8) if duration is None else float(duration)
    amp = rng.uniform(0.75, 1.15) if amplitude is None else float(amplitude)
    sig = rng.uniform(2, 9) if noise is None else float(noise)
    occ = (rng.random() < 0.3) if occlusion is None else bool(occlusion)
    gain = rng.uniform(0.7, 1.2) if lighting is None else float(lighting)
    grad = rng.uniform(-0.4, 0.4, 2)
    offset = rng.uniform(-0.06, 0.06, 2)
    grad = grad if gradient is None else np.asarray(gradient, float).reshape(2)
    offset = offset if position is None else np.asarray(position, float).reshape(2)
    phase = rng.uniform(0, 2 * np.pi)
    n = max(4, int(round(dur * fps)))
    u = np.linspace(0, 1, n)
    hand, hold, ang, closed = _path(p, u, amp, phase)
    hand = hand + offset
    sh = np.array([0.55, 0.18]) + offset * np.array([1, 0.5])
    l1, l2 = 0.3, 0.32
    elbow = _elbow(np.repeat(sh[None], n, 0), hand, l1, l2)
    bg, light = _background(size, gain, grad, rng, offset)
    s = size
    th = max(2, s // 14)
    occ_box = None
    if occ:
        w, h = rng.uniform(0.15, 0.3) * s, rng.uniform(0.2, 0.45) * s
        x0, y0 = rng.uniform(-0.3, 0.0) * s, rng.uniform(0.2, 0.6) * s
        occ_box = (x0, y0, w, h, rng.uniform(0.6, 1.2) * s)  # moves right over the clip
    frames = np.empty((n, s, s, 3), np.uint8)
    noise_rng = np.random.default_rng([int(seed), p, 1])
    drop_t = []
    for i in range(n):
        img = bg.copy()
        in_rack = 3 - (p == 1 and u[i] > 0.5) - (p == 9 and u[i] < 0.5)  # a tube leaves / joins the rack
        for k in range(in_rack):
            x = int((0.11 + offset[0] + 0.05 * k) * s)
            cv2.rectangle(img, (x, int(0.6 * s)), (x + max(1, s // 32), int(0.78 * s)), _TUBE, -1)
        P = lambda q: (int(round(q[0] * s)), int(round(q[1] * s)))  # noqa: E731
        cv2.line(img, P(sh), P(elbow[i]), _SLEEVE, th + 1, cv2.LINE_AA)
        cv2.line(img, P(elbow[i]), P(hand[i]), _SKIN, th, cv2.LINE_AA)
        cv2.circle(img, P(sh), th, _SLEEVE, -1, cv2.LINE_AA)
        hx, hy = hand[i]
        obj = hold[i]
        fl = 0.035 if not closed[i] else 0.015
        if obj == "tube":
            a = ang[i]
            d = np.array([np.sin(a), np.cos(a)]) * 0.12
            cv2.line(img, P((hx - d[0] * 0.3, hy - d[1] * 0.3)), P((hx + d[0], hy + d[1])), _TUBE, max(3, s // 16),
                     cv2.LINE_AA)
        elif obj == "rod":
            cv2.line(img, P((hx, hy - 0.05)), P((hx + 0.02, hy + 0.16)), _ROD, max(1, s // 40), cv2.LINE_AA)
        elif obj == "solid":
            c = P((hx, hy + 0.03))
            r = max(1, s // 30)
            cv2.rectangle(img, (c[0] - r, c[1] - r), (c[0] + r, c[1] + r), _SOLID, -1)
        cv2.line(img, P((hx - fl, hy)), P((hx - fl * 0.6, hy + 0.04)), _SKIN, max(1, th // 2), cv2.LINE_AA)
        cv2.line(img, P((hx + fl, hy)), P((hx + fl * 0.6, hy + 0.04)), _SKIN, max(1, th // 2), cv2.LINE_AA)
        cv2.circle(img, P((hx, hy)), max(2, th // 2 + 1), _SKIN, -1, cv2.LINE_AA)
        if p == 4 and 0.25 < u[i] < 0.75 and i % 2 == 0:
            drop_t.append((i, hx, hy))
        for (j, dx, dy) in drop_t:
            yy = dy + 0.16 + 0.05 * (i - j)
            if i >= j and yy < 0.78:
                cv2.circle(img, P((dx, yy)), max(1, s // 45), _DROP, -1)
        if p == 8 and u[i] >= 0.5:  # released solid falls into the tube below
            k = i - int(np.searchsorted(u, 0.5))
            yy = 0.63 + offset[1] + 0.05 * k
            if yy < 0.77:
                c = P((0.3 * amp + 0.5 * (1 - amp) + offset[0], yy))
                r = max(1, s // 30)
                cv2.rectangle(img, (c[0] - r, c[1] - r), (c[0] + r, c[1] + r), _SOLID, -1)
        if occ_box is not None:
            x0, y0, w, h, travel = occ_box
            x = x0 + travel * i / max(n - 1, 1)
            cv2.rectangle(img, (int(x), int(y0)), (int(x + w), int(y0 + h)), (70, 70, 70), -1)
        img = img * light[..., None] + noise_rng.normal(0, sig, img.shape)
        frames[i] = np.clip(img, 0, 255).astype(np.uint8)
    params = dict(duration=n / fps, amplitude=amp, noise=sig, occlusion=occ, lighting=gain, seed=int(seed))
    return Clip(frames, p, float(fps), params)


def make_dataset(n_per_class=20, seed=0, size=64, fps=FPS, primitives=None):
    """``(clips, labels)``: ``n_per_class`` seeded clips of each primitive.

    Parameters
    ----------
    n_per_class : int, optional
        Clips per primitive.
    seed : int, optional
        Draws every clip's seed, hence its variation (:func:`make_clip`).
    size : int, optional
        Frame width and height in pixels (32 to 320).
    fps : float, optional
        Frames per second.
    primitives : sequence of int, optional
        Which primitives (Table 4 numbers); all ten by default.

    Returns
    -------
    clips : list of ndarray
        One (T, size, size, 3) uint8 RGB array per clip; T varies with each clip's speed.
    labels : ndarray of int, shape (n_clips,)
        The primitive of each clip, grouped by primitive.

    Examples
    --------
    >>> from labkit.skills import make_dataset
    >>> clips, labels = make_dataset(n_per_class=3, size=32, primitives=[2, 7])
    >>> len(clips), clips[0].shape[1:], labels.tolist()
    (6, (32, 32, 3), [2, 2, 2, 7, 7, 7])
    """
    prims = sorted(PRIMITIVES) if primitives is None else [int(p) for p in primitives]
    clips, labels = [], []
    rng = np.random.default_rng(seed)
    seeds = rng.integers(0, 2 ** 31, size=(len(prims), int(n_per_class)))
    for i, p in enumerate(prims):
        for s in seeds[i]:
            clips.append(make_clip(p, seed=int(s), size=size, fps=fps).frames)
            labels.append(p)
    return clips, np.array(labels)


@dataclass
class Demonstration:
    """A long demonstration with its truth.

    Parameters
    ----------
    frames : ndarray of uint8, shape (T, H, W, 3)
        RGB frames of the whole demonstration.
    fps : float
        Frames per second.
    primitives : list of int
        The primitives performed, in order.
    segments : list of (float, float)
        Start and end of each primitive, seconds.

    Examples
    --------
    >>> from labkit.skills import make_demonstration
    >>> demo = make_demonstration([3, 9], seed=0, size=32)
    >>> len(demo.segments) == len(demo.primitives), demo.frames.shape[0] / demo.fps   # seconds
    (True, 6.9)
    """

    frames: np.ndarray
    fps: float
    primitives: list
    segments: list


def make_demonstration(primitives, seed=0, size=64, fps=FPS, pause=(0.8, 1.4)):
    """Clips of ``primitives`` joined by idle pauses (arm at rest), with the true segment times.

    The whole demonstration is one scene: lighting, position, lighting gradient and
    noise are drawn once, and no occluder crosses it.

    Parameters
    ----------
    primitives : sequence of int
        The primitives performed, in order (Table 4 numbers).
    seed : int, optional
        Draws the scene, every clip and every pause.
    size : int, optional
        Frame width and height in pixels (32 to 320).
    fps : float, optional
        Frames per second.
    pause : (float, float), optional
        Range of the idle pause before each primitive, seconds (the pause after the
        last one is ``pause[0]``).

    Returns
    -------
    Demonstration

    Examples
    --------
    >>> from labkit.skills import make_demonstration
    >>> demo = make_demonstration([1, 4, 9], seed=0, size=32)   # task 1 without the shake
    >>> demo.frames.shape, demo.primitives
    ((105, 32, 32, 3), [1, 4, 9])
    >>> demo.segments                                          # seconds
    [(1.2, 3.5), (4.5, 6.7), (8.0, 9.7)]
    """
    rng = np.random.default_rng(seed)
    prims = [int(p) for p in primitives]
    # one scene: the same lighting, position and noise for the whole demonstration
    lighting = rng.uniform(0.8, 1.1)
    noise = rng.uniform(2, 6)
    position = rng.uniform(-0.05, 0.05, 2)
    gradient = rng.uniform(-0.3, 0.3, 2)
    base = int(rng.integers(2 ** 31))
    parts, segs, t = [], [], 0
    rest = None
    for k, p in enumerate(prims):
        c = make_clip(p, seed=base + k, size=size, fps=fps, lighting=lighting, noise=noise, occlusion=False,
                      position=position, gradient=gradient)
        # idle frames: the clip's own rest pose (first frame) with fresh noise
        npause = int(round(rng.uniform(*pause) * fps))
        rest = c.frames[0].astype(float)
        idle = np.clip(rest[None] + rng.normal(0, noise, (npause,) + rest.shape), 0, 255).astype(np.uint8)
        parts.append(idle)
        t += npause
        segs.append((t / fps, (t + len(c.frames)) / fps))
        parts.append(c.frames)
        t += len(c.frames)
    if rest is not None:
        npause = int(round(pause[0] * fps))
        idle = np.clip(rest[None] + rng.normal(0, noise, (npause,) + rest.shape), 0, 255).astype(np.uint8)
        parts.append(idle)
    frames = np.concatenate(parts) if parts else np.zeros((0, size, size, 3), np.uint8)
    return Demonstration(frames, float(fps), prims, segs)
