"""The synthetic worktable: table, boxes, zinc-plated parts, a TCP marker and a checkerboard.

Everything flat lies on the table plane z = 0 and is drawn into a metric table
texture; the texture is seen through a :class:`~labkit.vision.camera.CameraModel`
(every supersampled image pixel is traced back to the table through the lens
distortion and the camera pose, ``cv2.remap``), so the image has exactly the
geometry of that camera. The TCP marker sits above the table (the screw head
holding the electromagnet, [ParallelScara] Fig 11a) and is projected as a 3-D disc.
"""

from dataclasses import dataclass, field

import cv2
import numpy as np

from labkit._checks import positive
from labkit.errors import InputError
from labkit.vision.camera import CameraModel, scara_camera
from labkit.vision.detection import work_mask
from labkit.vision.parts import TABLE_BGR, Part, part_sprite

__all__ = ["Box", "Marker", "Checkerboard", "Scene", "GroundTruth", "worktable", "calibration_scene",
           "calibration_views"]

FLOOR_BGR = np.array([28.0, 28.0, 30.0])
WORK_AREA = ((-0.058, 0.058), (0.033, 0.146))   # between the two trays of :func:`worktable`, metres


@dataclass
class Box:
    """A tray that parts are sorted into (metres, colours BGR 0-255).

    Parameters
    ----------
    position, size : (float, float)
        Centre on the table; extent along x and y.
    colour : (b, g, r)
        Colour in the rendered image.
    name : str
        A label carried into the ground truth.

    Examples
    --------
    >>> from labkit.vision import Box
    >>> tray = Box((0.07, 0.095), (0.016, 0.04), name="good")
    >>> tray.contains((0.07, 0.11)), tray.contains((0.07, 0.12))
    (True, False)
    """

    position: tuple = (0.06, 0.05)
    size: tuple = (0.03, 0.03)
    colour: tuple = (150, 95, 40)          # BGR
    name: str = ""

    def contains(self, xy, margin=0.0):
        """Whether the table point ``xy`` (2,) m lies inside the tray, at least ``margin`` m from its walls.

        Examples
        --------
        >>> from labkit.vision import Box
        >>> Box((0.07, 0.095), (0.016, 0.04)).contains((0.07, 0.11), margin=0.006)   # 5 mm from the end wall
        False
        """
        xy = np.asarray(xy, dtype=float)
        return bool(np.all(np.abs(xy - np.asarray(self.position)) <= np.asarray(self.size) / 2 - margin))


@dataclass
class Marker:
    """The coloured TCP marker ([ParallelScara] Fig 11a, the screw head holding the magnet): a disc above the table.

    Parameters
    ----------
    position : (x, y)
        Centre on the table, m.
    height, radius : float
        Height above the table and disc radius, m.
    colour : (b, g, r)
        0-255 (pink, as in the paper).

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import Marker, Scene
    >>> image, truth = Scene(marker=Marker((0.0, 0.1), height=0.03)).render(supersample=1)
    >>> np.round(truth.marker["pixel"], 1)          # seen 30 mm up, it sits off its table point
    array([343.7, 182.4])
    """

    position: tuple = (0.0, 0.1)
    height: float = 0.03
    radius: float = 0.003
    colour: tuple = (190, 90, 240)          # BGR pink, as in [ParallelScara] Fig 11


@dataclass
class Checkerboard:
    """A checkerboard on the table with a white margin of one square (OpenCV's detector needs it); default
    [ParallelScara]'s.

    Parameters
    ----------
    center : (x, y)
        Centre on the table, m.
    squares : (nx, ny)
        Squares along each side.
    square_size : float
        Side of one square, m.
    angle : float
        Turn about the vertical, rad.

    Examples
    --------
    >>> from labkit.vision import Checkerboard
    >>> Checkerboard().inner_corners().shape        # 10 x 10 squares of 10 mm at y = 95 mm
    (81, 3)
    """

    center: tuple = (0.0, 0.095)
    squares: tuple = (10, 10)
    square_size: float = 0.010
    angle: float = 0.0

    def _to_world(self, bx, by):
        c, s = np.cos(self.angle), np.sin(self.angle)
        return np.stack([self.center[0] + c * bx - s * by, self.center[1] + s * bx + c * by], axis=-1)

    def inner_corners(self):
        """World positions ((nx - 1) (ny - 1), 3) m of the inner corners, row-major from the top-left (+y, -x):
        :func:`find_board`'s order.

        Examples
        --------
        >>> from labkit import rounded
        >>> from labkit.vision import Checkerboard
        >>> rounded(Checkerboard(squares=(4, 4)).inner_corners()[:3], 3)   # 3 x 3 corners, the top row first
        array([[-0.01 ,  0.105,  0.   ],
               [ 0.   ,  0.105,  0.   ],
               [ 0.01 ,  0.105,  0.   ]])
        """
        nx, ny = self.squares
        j, i = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1))
        bx = (j.ravel() - (nx - 2) / 2) * self.square_size
        by = -(i.ravel() - (ny - 2) / 2) * self.square_size
        xy = self._to_world(bx, by)
        return np.column_stack([xy, np.zeros(len(xy))])


@dataclass
class GroundTruth:
    """What the render shows: world positions (m) and pixels (u right, v down) of every object."""

    parts: list = field(default_factory=list)
    boxes: list = field(default_factory=list)
    marker: dict = None
    board: dict = None
    camera: CameraModel = None

    def part_pixels(self, visible_only=True):
        """(n, 2) pixel centres of the parts (those inside the image by default)."""
        rows = [p["pixel"] for p in self.parts if p["visible"] or not visible_only]
        return np.array(rows, dtype=float).reshape(-1, 2)

    def part_world(self, visible_only=True):
        """(n, 2) table positions (m) of the parts (those inside the image by default)."""
        rows = [p["world"][:2] for p in self.parts if p["visible"] or not visible_only]
        return np.array(rows, dtype=float).reshape(-1, 2)


class Scene:
    """A worktable with parts, boxes, an optional TCP marker and an optional checkerboard (metres).

    Parameters
    ----------
    parts : list of Part
        The parts lying on the table.
    boxes : list of Box
        The trays.
    marker : Marker or None
        The TCP marker, if it is in view.
    board : Checkerboard or None
        A calibration board lying on the table.
    extent : ((x0, x1), (y0, y1))
        The table top; outside it the camera sees the dark floor.
    table_colour : BGR
        0-255.
    work_area : ((x0, x1), (y0, y1)), optional
        Where parts may lie; :meth:`work_mask` shows the detector only that.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import Part, Scene
    >>> scene = Scene([Part("disc", (0.01, 0.1), size=0.014)])
    >>> image, truth = scene.render(supersample=1)     # [ParallelScara]'s camera by default
    >>> image.shape, np.round(truth.part_pixels(), 1)
    ((480, 640, 3), array([[381.3, 191.4]]))
    """

    def __init__(self, parts=(), boxes=(), marker=None, board=None,
                 extent=((-0.2, 0.2), (-0.05, 0.25)), table_colour=tuple(TABLE_BGR), work_area=None):
        self.work_area = None if work_area is None else np.array(work_area, dtype=float)
        self.parts = list(parts)
        self.boxes = list(boxes)
        self.marker = marker
        self.board = board
        self.extent = np.array(extent, dtype=float)
        self.table_colour = np.array(table_colour, dtype=np.float32)
        self._maps = {}

    def __repr__(self):
        return (f"Scene({len(self.parts)} parts, {len(self.boxes)} boxes, marker={self.marker is not None}, "
                f"board={self.board is not None})")

    def work_mask(self, camera=None):
        """Table mask M (H, W) ([ParallelScara] Fig 6c) for ``camera`` (default :func:`scara_camera`): True where
        the work area is seen.

        Without a work area the whole image less a 2 px border is inside.

        Examples
        --------
        >>> from labkit.vision import worktable
        >>> M = worktable(3, seed=0).work_mask()       # between the two trays
        >>> bool(M[240, 320]), bool(M[240, 20])
        (True, False)
        """
        camera = scara_camera() if camera is None else camera
        w, h = camera.size
        if self.work_area is None:
            return work_mask((h, w))
        (x0, x1), (y0, y1) = self.work_area
        s = np.linspace(0, 1, 33)
        edge = np.concatenate([np.column_stack([x0 + (x1 - x0) * s, np.full_like(s, y0)]),
                               np.column_stack([np.full_like(s, x1), y0 + (y1 - y0) * s]),
                               np.column_stack([x1 - (x1 - x0) * s, np.full_like(s, y1)]),
                               np.column_stack([np.full_like(s, x0), y1 - (y1 - y0) * s])])
        uv = camera.project(np.column_stack([edge, np.zeros(len(edge))]))
        M = np.zeros((h, w), np.uint8)
        cv2.fillPoly(M, [np.round(uv).astype(np.int32)], 1)
        return M.astype(bool) & work_mask((h, w))

    # -- geometry cache ---------------------------------------------------------
    def _table_maps(self, camera, ss):
        key = (camera.K.tobytes(), camera.dist.tobytes(), camera.R.tobytes(), camera.t.tobytes(), camera.size, ss)
        if key in self._maps:
            return self._maps[key]
        w, h = camera.size
        W, H = w * ss, h * ss
        # trace a coarse grid of rays (every 4 px, beyond the edges) and interpolate: the map is smooth
        step, pad = 4.0, 8.0
        cu = np.arange(-pad, w - 1 + pad + step, step)
        cv_ = np.arange(-pad, h - 1 + pad + step, step)
        CU, CV = np.meshgrid(cu, cv_)
        coarse = camera.pixel_to_table(np.stack([CU, CV], axis=-1), 0.0).astype(np.float32)
        u = (np.arange(W) + 0.5) / ss - 0.5
        v = (np.arange(H) + 0.5) / ss - 0.5
        fu, fv = np.meshgrid(((u + pad) / step).astype(np.float32), ((v + pad) / step).astype(np.float32))
        P = np.stack([cv2.remap(coarse[..., k], fu, fv, cv2.INTER_CUBIC) for k in range(2)], axis=-1).astype(float)
        res = max(camera.scale_at(0.0) / ss / 1.25, 0.04e-3)
        flat = coarse.reshape(-1, 2)
        lo = np.maximum(flat.min(0) - 0.002, self.extent[:, 0])
        hi = np.minimum(flat.max(0) + 0.002, self.extent[:, 1])
        hi = np.maximum(hi, lo + 10 * res)
        nx, ny = int(np.ceil((hi[0] - lo[0]) / res)), int(np.ceil((hi[1] - lo[1]) / res))
        if nx * ny > 16e6:
            raise InputError("the camera sees too much of the table at this resolution; "
                             "lower supersample or the scene extent")
        frame = (lo[0], lo[0] + nx * res, lo[1] + 0 * res, lo[1] + ny * res, res)  # x0, x1, y0, y1, res
        y1 = frame[3]
        mx = ((P[..., 0] - lo[0]) / res - 0.5).astype(np.float32)
        my = ((y1 - P[..., 1]) / res - 0.5).astype(np.float32)
        if len(self._maps) > 8:
            self._maps.clear()
        self._maps[key] = (frame, (nx, ny), mx, my)
        return self._maps[key]

    # -- texture ------------------------------------------------------------------
    def _texture(self, frame, shape, rng):
        x0, x1, y0, y1, res = frame
        nx, ny = shape
        tex = np.empty((ny, nx, 3), np.float32)
        tex[:] = FLOOR_BGR
        # table top: colour with a faint low-frequency mottling (gradients stay far below 25 grey levels)
        tx = np.clip(((self.extent[0] - x0) / res).round().astype(int), 0, nx)
        ty = np.clip(((y1 - self.extent[1][::-1]) / res).round().astype(int), 0, ny)
        top = tex[ty[0]:ty[1], tx[0]:tx[1]]
        top[:] = self.table_colour
        if top.size:
            small = cv2.resize(rng.standard_normal((8, 8)).astype(np.float32), (top.shape[1], top.shape[0]),
                               interpolation=cv2.INTER_CUBIC)
            top += 2.5 * small[..., None]

        def to_tex(xy):
            xy = np.asarray(xy, dtype=float)
            return np.stack([(xy[..., 0] - x0) / res - 0.5, (y1 - xy[..., 1]) / res - 0.5], axis=-1)

        def poly(pts_world, colour):
            pts = np.round(to_tex(pts_world) * 16).astype(np.int32)
            cv2.fillPoly(tex, [pts], [float(c) for c in colour], lineType=cv2.LINE_AA, shift=4)

        for b in self.boxes:
            cx, cy = b.position
            hw, hh = b.size[0] / 2, b.size[1] / 2
            poly([(cx - hw, cy - hh), (cx + hw, cy - hh), (cx + hw, cy + hh), (cx - hw, cy + hh)], b.colour)
            wall = 0.0025
            inner = np.array(b.colour, dtype=float) * 0.7
            poly([(cx - hw + wall, cy - hh + wall), (cx + hw - wall, cy - hh + wall),
                  (cx + hw - wall, cy + hh - wall), (cx - hw + wall, cy + hh - wall)], inner)
        if self.board is not None:
            bd = self.board
            nxs, nys = bd.squares
            s = bd.square_size
            mx, my = (nxs / 2 + 1) * s, (nys / 2 + 1) * s
            poly(bd._to_world(np.array([-mx, mx, mx, -mx]), np.array([-my, -my, my, my])), (236, 236, 236))
            for i in range(nys):
                for j in range(nxs):
                    if (i + j) % 2:
                        continue
                    bx = np.array([j, j + 1, j + 1, j]) * s - nxs * s / 2
                    by = nys * s / 2 - np.array([i, i, i + 1, i + 1]) * s
                    poly(bd._to_world(bx, by), (24, 24, 24))
        light = (0.4, -0.5)
        for p in self.parts:
            bgr, alpha, half = part_sprite(p, res, light)
            n = bgr.shape[0]
            c = to_tex(np.array([p.position[0] - half, p.position[1] + half])) + 0.5  # sprite's top-left corner
            c0, r0 = int(np.floor(c[0])), int(np.floor(c[1]))
            fx, fy = c[0] - c0, c[1] - r0
            M = np.float32([[1, 0, fx], [0, 1, fy]])
            sb = cv2.warpAffine(bgr, M, (n + 2, n + 2), flags=cv2.INTER_LINEAR, borderValue=0)
            sa = cv2.warpAffine(alpha, M, (n + 2, n + 2), flags=cv2.INTER_LINEAR, borderValue=0)
            ra, rb = max(r0, 0), min(r0 + n + 2, ny)
            ca, cb = max(c0, 0), min(c0 + n + 2, nx)
            if ra >= rb or ca >= cb:
                continue
            sl = (slice(ra - r0, rb - r0), slice(ca - c0, cb - c0))
            a = sa[sl][..., None]
            tex[ra:rb, ca:cb] = tex[ra:rb, ca:cb] * (1 - a) + sb[sl] * a
        return tex

    # -- rendering --------------------------------------------------------------------
    def render(self, camera=None, lighting=1.0, light_gradient=(0.0, 0.0), vignette=0.0,
               noise=0.0, blur=0.0, supersample=2, seed=None):
        """BGR image (H, W, 3) and :class:`GroundTruth` of the scene seen by ``camera`` (default :func:`scara_camera`).

        ``lighting`` is an overall gain (1 = nominal exposure), ``light_gradient`` (gx, gy) the relative
        brightness change across the image, ``vignette`` the relative darkening at the corners; ``noise``
        (grey levels) and ``blur`` (px) are standard deviations of Gaussian sensor noise and defocus.
        ``supersample`` (1-4) samples per pixel and axis; ``seed`` seeds the noise and the table's mottling.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.vision import detect_parts, worktable
        >>> scene = worktable(3, seed=0)
        >>> image, truth = scene.render(supersample=1, noise=1.0, seed=0)
        >>> found = np.array([b.centroid for b in detect_parts(image, scene.work_mask())])
        >>> off = np.linalg.norm(found[:, None] - truth.part_pixels()[None], axis=-1).min(axis=1)
        >>> len(found), bool(off.max() < 0.5)          # every part found, within half a pixel of the truth
        (3, True)
        """
        camera = scara_camera() if camera is None else camera
        ss = int(supersample)
        if ss < 1 or ss > 4:
            raise InputError(f"supersample must be 1-4; got {supersample!r}")
        for name, v in (("lighting", lighting), ("noise", noise), ("blur", blur), ("vignette", vignette)):
            positive(v, name, allow_zero=True)
        rng = np.random.default_rng(seed)
        frame, shape, mx, my = self._table_maps(camera, ss)
        tex = self._texture(frame, shape, rng)
        big = cv2.remap(tex, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                        borderValue=[float(c) for c in FLOOR_BGR])
        truth = GroundTruth(camera=camera)
        if self.marker is not None:
            m = self.marker
            ang = np.linspace(0, 2 * np.pi, 96, endpoint=False)
            ring = np.column_stack([m.position[0] + m.radius * np.cos(ang), m.position[1] + m.radius * np.sin(ang),
                                    np.full(ang.size, m.height)])
            uv = (camera.project(ring) + 0.5) * ss - 0.5
            cv2.fillPoly(big, [np.round(uv * 16).astype(np.int32)], [float(c) for c in m.colour],
                         lineType=cv2.LINE_AA, shift=4)
            w3 = np.array([m.position[0], m.position[1], m.height])
            truth.marker = {"world": w3, "pixel": camera.project(w3)}
        w, h = camera.size
        img = cv2.resize(big, (w, h), interpolation=cv2.INTER_AREA) if ss > 1 else big
        if lighting != 1.0 or any(light_gradient) or vignette:
            u = np.linspace(-0.5, 0.5, w, dtype=np.float32)
            v = np.linspace(-0.5, 0.5, h, dtype=np.float32)
            U, V = np.meshgrid(u, v)
            field = lighting * (1 + light_gradient[0] * U + light_gradient[1] * V) * (1 - vignette * 2 * (U ** 2 + V ** 2))
            img = img * field[..., None]
        if blur > 0:
            img = cv2.GaussianBlur(img, (0, 0), blur)
        if noise > 0:
            img = img + rng.normal(0.0, noise, img.shape).astype(np.float32)
        image = np.clip(img + 0.5, 0, 255).astype(np.uint8)
        for p in self.parts:
            w3 = np.array([p.position[0], p.position[1], 0.0])
            px = camera.project(w3)
            vis = bool(0 <= px[0] <= w - 1 and 0 <= px[1] <= h - 1)
            truth.parts.append({"name": p.name, "kind": p.kind, "defect": p.defect, "angle": p.angle,
                                "world": w3, "pixel": px, "visible": vis, "size": p.size})
        for b in self.boxes:
            w3 = np.array([b.position[0], b.position[1], 0.0])
            truth.boxes.append({"name": b.name, "world": w3, "pixel": camera.project(w3)})
        if self.board is not None:
            cw = self.board.inner_corners()
            truth.board = {"world": cw, "pixel": camera.project(cw)}
        return image, truth


def worktable(n_parts=6, defect_rate=0.0, seed=0, kinds=("disc", "bracket"), region=((-0.045, 0.045), (0.045, 0.13)),
              boxes=True, marker=None, min_gap=0.006):
    """A seeded [ParallelScara] worktable: parts scattered without overlaps, two trays, optionally the marker.

    Parameters
    ----------
    n_parts : int
        Number of parts.
    defect_rate : float
        Probability that a part is defective (spot, scratch or stain).
    seed : int
        Seeds kinds, sizes, positions, angles and defects.
    kinds : sequence of str
        Part kinds to draw from (:data:`~labkit.vision.parts.KINDS`).
    region : ((x0, x1), (y0, y1))
        Where the parts' centres may lie, m: the work area.
    boxes : bool
        Put two trays at the left and right image edges, outside the work area.
    marker : (x, y), optional
        Add the TCP marker there, m.
    min_gap : float
        Smallest gap between two parts, m.

    Returns
    -------
    Scene

    Examples
    --------
    >>> from labkit.vision import worktable
    >>> scene = worktable(3, defect_rate=0.5, seed=0)
    >>> scene, [(p.kind, str(p.defect)) for p in scene.parts]
    (Scene(3 parts, 2 boxes, marker=False, board=False), [('bracket', 'None'), ('bracket', 'stain'), ('disc', 'scratch')])
    """
    rng = np.random.default_rng(seed)
    parts = []
    tries = 0
    while len(parts) < n_parts:
        tries += 1
        if tries > 5000:
            raise InputError(f"could not place {n_parts} parts without overlap in region {region}")
        kind = kinds[rng.integers(len(kinds))]
        size = rng.uniform(0.011, 0.015) if kind == "disc" else rng.uniform(0.015, 0.019)
        pos = (rng.uniform(*region[0]), rng.uniform(*region[1]))
        r = size / 2 if kind == "disc" else np.hypot(size, size / 2) / 2
        if any(np.hypot(pos[0] - q.position[0], pos[1] - q.position[1]) < r + q.radius + min_gap for q in parts):
            continue
        defect = rng.choice(["spot", "scratch", "stain"]) if rng.uniform() < defect_rate else None
        parts.append(Part(kind, pos, float(rng.uniform(0, np.pi)), float(size), defect,
                          int(rng.integers(2 ** 31)), float(rng.uniform(0.3, 0.8)), name=f"part{len(parts)}"))
    bx = [Box((-0.07, 0.095), (0.016, 0.04), name="box0"), Box((0.07, 0.095), (0.016, 0.04), (60, 140, 60), "box1")] \
        if boxes else []
    mk = Marker(tuple(marker)) if marker is not None else None
    return Scene(parts, bx, mk, work_area=WORK_AREA)


def calibration_scene(squares=(10, 10), square_size=0.010, center=(0.0, 0.095), angle=0.0):
    """A table holding only a :class:`Checkerboard` (its parameters) and a margin of 6 cm: [ParallelScara]'s
    calibration.

    Parameters
    ----------
    squares, square_size, center, angle
        As :class:`Checkerboard`.

    Returns
    -------
    Scene

    Examples
    --------
    >>> from labkit.vision import ScaleCalibration, calibration_scene
    >>> image, truth = calibration_scene().render(supersample=1)
    >>> print(f"{ScaleCalibration.from_checkerboard(image).scale * 1e3:.2f} mm/px")   # eq 4, about 0.241
    0.24 mm/px
    """
    half = max(squares) * square_size / 2 + 0.06
    extent = ((center[0] - half, center[0] + half), (center[1] - half, center[1] + half))
    return Scene(board=Checkerboard(center, squares, square_size, angle), extent=extent)


def calibration_views(camera=None, n=10, seed=0, distance=(0.30, 0.42), max_tilt=0.5, target=(0.0, 0.095)):
    """``n`` seeded poses of ``camera``'s lens (default :func:`scara_camera`'s) around the board: the views a full
    calibration needs.

    Each sits ``distance`` (a range, m) from ``target`` (x, y) m, tilted up to ``max_tilt`` rad from
    the vertical, with a random roll; ``seed`` seeds distances, tilts, azimuths and rolls.

    Parameters
    ----------
    camera : CameraModel, optional
        Whose K, distortion and size the views keep.
    n, seed : int
        Number of views; seed.
    distance : (float, float)
        Range of distances from the target, m.
    max_tilt : float
        Largest tilt, rad.
    target : (x, y)
        The table point looked at, m.

    Returns
    -------
    list of CameraModel

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import calibration_views
    >>> [round(float(np.linalg.norm(v.centre - [0.0, 0.095, 0.0])), 3) for v in calibration_views(n=3, seed=0)]
    [0.376, 0.373, 0.403]
    """
    cam = scara_camera() if camera is None else camera
    rng = np.random.default_rng(seed)
    out = []
    T = np.array([target[0], target[1], 0.0])
    for _ in range(int(n)):
        d = rng.uniform(*distance)
        tilt, az = rng.uniform(0.1, max_tilt), rng.uniform(0, 2 * np.pi)
        pos = T + d * np.array([np.sin(tilt) * np.cos(az), np.sin(tilt) * np.sin(az), np.cos(tilt)])
        aim = T + np.array([rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01), 0.0])
        view = CameraModel.look_at(pos, aim, size=cam.size, roll=rng.uniform(-0.3, 0.3))
        out.append(CameraModel(cam.K, cam.dist, cam.size, view.R, view.t))
    return out
