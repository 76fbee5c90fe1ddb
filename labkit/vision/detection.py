"""[ParallelScara]'s part detector (getObjCoords, §3.1.3, Fig 6 and Appendix Fig A.5), one function per stage.

greyscale -> table mask M -> [noise pre-filter] -> Sobel H and V -> gradient magnitude
E = sqrt(H.H + V.V) -> B = (E > 25) & M -> area opening -> hole filling -> blobs (centroid, area,
bbox, contour, orientation). Images are OpenCV arrays: BGR ``uint8`` (H, W, 3) in, pixel
coordinates (x right, y down) out.

The noise pre-filter is labkit's, not the paper's (:mod:`labkit.vision.noise`): a Gaussian blur
whose width follows the sensor noise estimated in the frame, 0 (no blur, the paper's pipeline)
while the noise is too weak to make edges of its own.
"""

from dataclasses import dataclass

import cv2
import numpy as np

from labkit._checks import as_bgr, as_gray, as_mask, positive
from labkit.errors import InputError
from labkit.vision.noise import estimate_noise, presmoothing

__all__ = ["Blob", "work_mask", "sobel_edges", "gradient_magnitude", "threshold_edges", "area_opening",
           "fill_holes", "find_blobs", "detection_stages", "detect_parts", "PAPER_THRESHOLD"]

PAPER_THRESHOLD = 25.0   # [ParallelScara] Fig A.5 line 18


@dataclass
class Blob:
    """One connected region of a binary image (what :func:`find_blobs` and :func:`detect_parts` return), px.

    Parameters
    ----------
    centroid : (x, y)
        Centre of its pixels (float).
    area : int
        Number of pixels.
    bbox : (x, y, w, h)
        Bounding box.
    contour : ndarray, int, shape (N, 2)
        Outer boundary, OpenCV's order.
    orientation : float
        Principal axis from the image x axis towards +y (down), rad in (-pi/2, pi/2]:
        ``0.5 atan2(2 mu11, mu20 - mu02)``.
    axes : (major, minor)
        Lengths of the equal-moment ellipse.
    label : int
        Its label in the connected-components image (:func:`find_blobs`), or its number among the
        parts from 1, in OpenCV's contour order (:func:`detect_parts`).

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import find_blobs
    >>> B = np.zeros((40, 60), bool)
    >>> B[10:20, 5:45] = True                  # a 40 x 10 px bar
    >>> find_blobs(B)[0]
    Blob(centroid=(24.50, 14.50), area=400, bbox=(5, 10, 40, 10), orientation=0.000)
    """

    centroid: tuple
    area: int
    bbox: tuple
    contour: np.ndarray
    orientation: float
    axes: tuple = (0.0, 0.0)
    label: int = 0

    def __repr__(self):
        return (f"Blob(centroid=({self.centroid[0]:.2f}, {self.centroid[1]:.2f}), area={self.area}, "
                f"bbox={tuple(int(b) for b in self.bbox)}, orientation={self.orientation:.3f})")


def work_mask(shape, roi=None, border=2):
    """Binary table mask M (H, W) ([ParallelScara] Fig 6c): True inside ``roi`` (x0, y0, x1, y1) px, ends excluded.

    ``shape`` is the image's (H, W[, 3]); without ``roi`` the mask is the image less ``border`` px at
    each edge. A ``roi`` with no pixels inside the image raises :class:`~labkit.errors.InputError`.

    Parameters
    ----------
    shape : tuple
        Image shape.
    roi : (x0, y0, x1, y1), optional
        The rectangle, px.
    border : int
        Margin when ``roi`` is None, px.

    Returns
    -------
    ndarray, bool, shape (H, W)

    Examples
    --------
    >>> from labkit.vision import work_mask
    >>> M = work_mask((120, 160), roi=(10, 20, 150, 100))
    >>> int(M.sum()), bool(M[20, 10]), bool(M[100, 150])   # 140 x 80 px inside
    (11200, True, False)
    """
    h, w = int(shape[0]), int(shape[1])
    M = np.zeros((h, w), dtype=bool)
    if roi is None:
        roi = (border, border, w - border, h - border)
    x0, y0, x1, y1 = (int(round(v)) for v in roi)
    x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, w), min(y1, h)
    if x0 >= x1 or y0 >= y1:
        raise InputError(f"roi {roi} leaves no pixels inside a {w}x{h} image")
    M[y0:y1, x0:x1] = True
    return M


def sobel_edges(gray):
    """Sobel responses (H, V) of a grey uint8 image, float32 (H, W): horizontal edges (d/dy), vertical edges (d/dx).

    The unnormalised 3x3 kernels of MATLAB's ``fspecial('sobel')`` ([ParallelScara] Fig A.5 lines
    14-16); signs follow OpenCV (positive towards +y / +x), the paper's correlation gives -H and -V,
    which only the magnitude sees.

    Parameters
    ----------
    gray : ndarray, uint8, shape (H, W)
        Grey image.

    Returns
    -------
    H, V : ndarray, float32, shape (H, W)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import sobel_edges
    >>> gray = np.zeros((20, 20), np.uint8)
    >>> gray[:, 10:] = 100                     # a vertical step of 100 grey levels
    >>> H, V = sobel_edges(gray)
    >>> float(np.abs(H).max()), V[5, 8:12]     # (1 + 2 + 1) x 100 across the step, nothing along it
    (0.0, array([  0., 400., 400.,   0.], dtype=float32))
    """
    g = as_gray(gray, "gray", allow_black=True)
    H = cv2.Sobel(g, cv2.CV_32F, 0, 1, ksize=3, borderType=cv2.BORDER_REPLICATE)
    V = cv2.Sobel(g, cv2.CV_32F, 1, 0, ksize=3, borderType=cv2.BORDER_REPLICATE)
    return H, V


def gradient_magnitude(H, V):
    """E = sqrt(H .* H + V .* V) of :func:`sobel_edges`' responses ([ParallelScara] Fig A.5 line 17), float32.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import gradient_magnitude
    >>> gradient_magnitude(np.array([[3.0, 0.0]]), np.array([[4.0, 2.0]]))
    array([[5., 2.]], dtype=float32)
    """
    return cv2.magnitude(np.asarray(H, np.float32), np.asarray(V, np.float32))


def threshold_edges(E, threshold=PAPER_THRESHOLD, mask=None):
    """The edge image B = (E > threshold) & M, bool (H, W) ([ParallelScara] Fig A.5 line 18).

    Parameters
    ----------
    E : array_like, shape (H, W)
        Gradient magnitude, grey levels.
    threshold : float
        The paper's 25.
    mask : bool array_like, shape (H, W), optional
        Table mask M; none by default.

    Returns
    -------
    ndarray, bool, shape (H, W)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import threshold_edges
    >>> threshold_edges(np.array([[10.0, 25.0, 30.0, 90.0]]), mask=np.array([[1, 1, 1, 0]], bool))
    array([[False, False,  True, False]])
    """
    B = np.asarray(E) > threshold
    if mask is not None:
        B &= as_mask(mask, B.shape)
    return B


def _components(B8):
    """connectedComponentsWithStats with 16-bit labels where they suffice (much faster), else 32-bit."""
    try:
        return cv2.connectedComponentsWithStats(B8, connectivity=8, ltype=cv2.CV_16U)
    except cv2.error:  # more than 65535 regions
        return cv2.connectedComponentsWithStats(B8, connectivity=8, ltype=cv2.CV_32S)


def area_opening(B, min_area):
    """``B`` (H, W) without its 8-connected regions of fewer than ``min_area`` px (MATLAB ``bwareaopen``, Fig 6g).

    Parameters
    ----------
    B : array_like, bool, shape (H, W)
        Binary image.
    min_area : int
        Smallest region kept, px.

    Returns
    -------
    ndarray, bool, shape (H, W)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import area_opening
    >>> B = np.zeros((10, 10), bool)
    >>> B[1:4, 1:4] = True                     # 9 px: kept
    >>> B[7, 7] = True                         # 1 px of noise: removed
    >>> int(area_opening(B, 2).sum())
    9
    """
    B8 = np.ascontiguousarray(np.asarray(B, dtype=np.uint8))
    n, labels, stats, _ = _components(B8)
    keep = stats[:, cv2.CC_STAT_AREA] >= min_area
    keep[0] = False
    return np.take(keep, labels)


def fill_holes(B):
    """``B`` (H, W) with every hole filled, background not connected to the border (``imfill(B, 'holes')``, Fig 6h).

    Each outer contour is drawn filled, which is what hole filling does to an 8-connected region.

    Parameters
    ----------
    B : array_like, bool, shape (H, W)
        Binary image.

    Returns
    -------
    ndarray, bool, shape (H, W)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import fill_holes
    >>> ring = np.zeros((7, 7), bool)
    >>> ring[1:6, 1:6] = True
    >>> ring[3, 3] = False                     # a one-pixel hole
    >>> int(ring.sum()), int(fill_holes(ring).sum())
    (24, 25)
    """
    B8 = np.ascontiguousarray(np.asarray(B, dtype=np.uint8))
    contours, _ = cv2.findContours(B8, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    out = np.zeros_like(B8)
    cv2.drawContours(out, contours, -1, 1, thickness=cv2.FILLED)
    return out.astype(bool)


def _blob(c, area, centroid, bbox, label):
    """A Blob from its outer contour ``c`` (orientation and axes from its moments) and its pixel statistics."""
    m = cv2.moments(c)
    if m["m00"] > 0:
        mu20, mu02, mu11 = m["mu20"] / m["m00"], m["mu02"] / m["m00"], m["mu11"] / m["m00"]
    else:
        mu20 = mu02 = mu11 = 0.0
    th = 0.5 * np.arctan2(2 * mu11, mu20 - mu02)
    if th <= -np.pi / 2 + 1e-12:
        th += np.pi
    common = np.sqrt(((mu20 - mu02) / 2) ** 2 + mu11 ** 2)
    l1, l2 = (mu20 + mu02) / 2 + common, max((mu20 + mu02) / 2 - common, 0.0)
    return Blob((float(centroid[0]), float(centroid[1])), int(area), tuple(int(v) for v in bbox), c.reshape(-1, 2),
                float(th), (float(4 * np.sqrt(l1)), float(4 * np.sqrt(l2))), int(label))


def _blobs(B8, contours, min_area):
    """Blobs of the 8-connected regions of ``B8`` that ``contours`` (its outer contours) trace, largest first."""
    n, labels, stats, cents = _components(B8)
    out = []
    for c in contours:
        x0, y0 = c[0, 0]
        k = int(labels[y0, x0])
        if k and stats[k, cv2.CC_STAT_AREA] >= min_area:
            out.append(_blob(c, stats[k, cv2.CC_STAT_AREA], cents[k], stats[k, :4], k))
    out.sort(key=lambda b: -b.area)
    return out


def _filled_blobs(contours, min_area):
    """Blobs of the outer ``contours`` filled (what hole filling leaves), largest first, each drawn in its own box."""
    out = []
    for i, c in enumerate(contours):
        x, y, w, h = cv2.boundingRect(c)
        region = np.zeros((h, w), np.uint8)
        cv2.drawContours(region, [c], -1, 1, thickness=cv2.FILLED, offset=(-x, -y))
        mp = cv2.moments(region, binaryImage=True)
        if mp["m00"] > 0 and mp["m00"] >= min_area:
            out.append(_blob(c, round(mp["m00"]), (x + mp["m10"] / mp["m00"], y + mp["m01"] / mp["m00"]),
                             (x, y, w, h), i + 1))
    out.sort(key=lambda b: -b.area)
    return out


def _opened_outline(B8, min_area):
    """Outer contours of ``B8`` after an area opening (one labelling, the kept regions copied by box)."""
    n, labels, stats, _c = _components(B8)
    keep = np.flatnonzero(stats[1:, cv2.CC_STAT_AREA] >= min_area) + 1
    if keep.size > 32:            # many regions: one pass over the whole image is faster
        lut = np.zeros(n, np.uint8)
        lut[keep] = 1
        opened = np.take(lut, labels)
    else:
        opened = np.zeros_like(B8)
        for k in keep:
            x, y, w, h = stats[k, :4]
            box = opened[y:y + h, x:x + w]
            box |= labels[y:y + h, x:x + w] == k
    return cv2.findContours(opened, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)[0]


def find_blobs(B, min_area=0):
    """:class:`Blob` s of a binary image, largest first, at least ``min_area`` px (the paper's hBlob, Fig A.5 lines
    21-22).

    Centroid and area count the pixels of 8-connected regions; orientation and axes come from the
    outer contour's second moments.

    Parameters
    ----------
    B : array_like, bool, shape (H, W)
        Binary image.
    min_area : int
        Smallest blob returned, px.

    Returns
    -------
    list of Blob

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import find_blobs
    >>> B = np.zeros((10, 10), bool)
    >>> B[1:4, 1:4] = True
    >>> B[7, 7] = True
    >>> [(b.centroid, b.area) for b in find_blobs(B)]
    [((2.0, 2.0), 9), ((7.0, 7.0), 1)]
    """
    B8 = np.ascontiguousarray(np.asarray(B, dtype=np.uint8))
    contours, _ = cv2.findContours(B8, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    return _blobs(B8, contours, min_area)


def _presmooth(gray, M, threshold, noise):
    """The noise pre-filter: ``gray`` blurred for ``noise`` ("auto": estimated inside ``M``), and the width, px."""
    if isinstance(noise, str):
        if noise != "auto":
            raise InputError(f"noise must be 'auto' or a standard deviation in grey levels (0: no pre-filter, "
                             f"the paper's pipeline); got {noise!r}")
        sigma = estimate_noise(gray, M)
    else:
        sigma = positive(noise, "noise", "grey levels", allow_zero=True)
    rho = presmoothing(sigma, threshold)
    return (cv2.GaussianBlur(gray, (0, 0), rho) if rho else gray), rho


def detection_stages(image, mask=None, threshold=PAPER_THRESHOLD, min_area=60, noise="auto"):
    """Every stage of :func:`detect_parts` (Fig 6 b-i), with its arguments, as a dict of (H, W) images.

    Parameters
    ----------
    image, mask, threshold, min_area, noise
        As :func:`detect_parts`.

    Returns
    -------
    dict of str to ndarray
        ``gray`` (uint8), ``mask`` M, ``smoothed`` (``gray`` after the noise pre-filter; ``gray``
        itself when it needs none), ``H``, ``V``, ``E`` (float32), ``B``, ``opened``, ``filled``.

    Examples
    --------
    >>> import cv2
    >>> import numpy as np
    >>> image = np.full((120, 160, 3), 60, np.uint8)                    # dark table, BGR
    >>> _ = cv2.circle(image, (100, 60), 15, (200, 190, 180), -1)      # a bright washer at (100, 60) px
    >>> _ = cv2.circle(image, (100, 60), 5, (60, 60, 60), -1)          # and its hole
    >>> from labkit.vision import detection_stages
    >>> st = detection_stages(image)
    >>> st["smoothed"] is st["gray"]                   # no noise: nothing to smooth
    True
    >>> int(st["opened"].sum()), int(st["filled"].sum())   # the edge rings, then the washer filled in
    (328, 837)
    """
    img = as_bgr(image)
    gray = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    M = work_mask(gray.shape) if mask is None else as_mask(mask, gray.shape)
    smoothed, _ = _presmooth(gray, M, threshold, noise)
    H, V = sobel_edges(smoothed)
    E = gradient_magnitude(H, V)
    B = threshold_edges(E, threshold, M)
    opened = area_opening(B, min_area)
    filled = fill_holes(opened)
    return {"gray": gray, "mask": M, "smoothed": smoothed, "H": H, "V": V, "E": E, "B": B, "opened": opened,
            "filled": filled}


def detect_parts(image, mask=None, threshold=PAPER_THRESHOLD, min_area=60, min_blob_area=None, noise="auto"):
    """Parts on the table, largest first: [ParallelScara]'s Sobel pipeline (getObjCoords, Fig A.5) on a BGR frame.

    Before the Sobel step the grey image is blurred just enough that sensor noise makes almost no edges
    of its own (the module docstring's pre-filter). On a clean frame the blur is 0 and the result is
    the paper's pipeline exactly; ``noise=0`` forces that.

    Parameters
    ----------
    image : ndarray, uint8, shape (H, W, 3)
        OpenCV BGR image.
    mask : bool array (H, W), optional
        Table mask M; default :func:`work_mask`'s.
    threshold : float
        Gradient-magnitude threshold, grey levels (the paper's 25).
    min_area : int
        Area opening: edge regions with fewer pixels are dropped.
    min_blob_area : int, optional
        Drop filled blobs smaller than this, px; default ``2 * min_area``.
    noise : "auto" or float
        Sensor noise of the grey image, grey levels: estimated inside the mask, or given (e.g.
        :func:`~labkit.vision.noise.estimate_noise` measured once); 0 turns the pre-filter off.

    Returns
    -------
    list of Blob

    Examples
    --------
    >>> import cv2
    >>> import numpy as np
    >>> image = np.full((120, 160, 3), 60, np.uint8)                    # dark table, BGR
    >>> _ = cv2.circle(image, (100, 60), 15, (200, 190, 180), -1)      # a bright washer at (100, 60) px
    >>> _ = cv2.circle(image, (100, 60), 5, (60, 60, 60), -1)          # and its hole
    >>> from labkit.vision import detect_parts
    >>> [b.centroid for b in detect_parts(image)]
    [(100.0, 60.0)]

    A dim room's sensor noise (8 grey levels per channel): the paper's pipeline finds seven "parts"
    in the edges of noise, the pre-filter the one washer.

    >>> noisy = np.clip(image + np.random.default_rng(0).normal(0, 8, image.shape), 0, 255).astype(np.uint8)
    >>> len(detect_parts(noisy, noise=0)), len(detect_parts(noisy))
    (7, 1)
    """
    img = as_bgr(image)
    gray = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    M = work_mask(gray.shape) if mask is None else as_mask(mask, gray.shape)
    gray, _ = _presmooth(gray, M, threshold, noise)
    H = cv2.Sobel(gray, cv2.CV_32F, 0, 1, ksize=3, borderType=cv2.BORDER_REPLICATE)
    V = cv2.Sobel(gray, cv2.CV_32F, 1, 0, ksize=3, borderType=cv2.BORDER_REPLICATE)
    B = (cv2.magnitude(H, V) > threshold) & M
    contours = _opened_outline(B.view(np.uint8), min_area)
    return _filled_blobs(contours, 2 * min_area if min_blob_area is None else min_blob_area)
