"""Two-stream motion recognition of action primitives ([DesktopArm] §4.1, eqs 1-3, Figs 5 and 8).

The paper's two-stream network feeds RGB frames (appearance) and optical-flow
images (motion) to EfficientNetV2 feature extractors, classifies with an SVM
and fuses the two streams' softmax-normalised scores. labkit keeps the
structure and swaps the feature extractor:

* **Optical flow** is OpenCV's Farnebäck method (:func:`optical_flow`), the
  polynomial-expansion flow of the paper's eqs 1-3: each neighbourhood is
  approximated by a quadratic whose gradient and Hessian H(I) are tracked
  between frames; requiring the gradient to be conserved (eq 1,
  H(I)·d + (∇I)_t = 0) and minimising the residual (eq 2) gives the
  least-squares displacement of eq 3, d = -(HᵀH)⁻¹ Hᵀ(∇I)_t, refined
  coarse-to-fine over an image pyramid.
* **Features** are classical descriptors instead of a CNN (HOG and a colour
  layout per time segment: :func:`appearance_features`; histograms of flow
  orientation and motion trajectories: :func:`motion_features`), so
  recognition runs on a Raspberry Pi with numpy and OpenCV only (no torch, ~ms
  per clip). EfficientNetV2 would learn richer features from thousands of real
  clips (the paper's 10 000); on synthetic clips of one scene the hand-made
  descriptors reach the paper's 92 % with no GPU, no pretrained weights and no
  download.
* **Classifier**: one RBF-kernel SVM per stream (scikit-learn ``SVC`` on
  standardised features, one-vs-rest decision values), each stream's values
  normalised by a softmax as the paper's are (Fig 5; Platt probabilities
  would need an internal cross-validation); the fused score is the weighted
  mean of the two, the prediction its arg-max.

Estimators follow scikit-learn (``fit(X, y)`` returns self, ``predict``,
``predict_proba``, ``score``); ``X`` is a list of clips, each an array
(T, H, W, 3) uint8 RGB or (T, H, W) grey. A clip of another shape or dtype,
or with too few frames, is an InputError.
"""

from dataclasses import dataclass

import cv2
import numpy as np

from labkit._estimator import Estimator
from labkit.errors import InputError

__all__ = ["optical_flow", "appearance_features", "motion_features", "clip_features", "StreamSVM",
           "TwoStreamRecognizer", "Segment", "Segmenter", "motion_energy", "STREAMS", "hog"]

STREAMS = ("appearance", "motion", "fused")


def _grey(frames):
    f = np.asarray(frames)
    if f.ndim == 4 and f.shape[-1] == 3:
        if f.dtype != np.uint8:
            raise InputError(f"frames must be uint8; got {f.dtype}")
        return np.stack([cv2.cvtColor(x, cv2.COLOR_RGB2GRAY) for x in f])
    if f.ndim == 3:
        return f.astype(np.uint8)
    raise InputError(f"a clip must have shape (T, H, W, 3) or (T, H, W); got {f.shape}")


def _check_clip(frames, min_frames=2):
    g = _grey(frames)
    if len(g) < min_frames:
        raise InputError(f"a clip needs at least {min_frames} frames; got {len(g)}")
    return g


def optical_flow(prev, nxt):
    """Dense optical flow from grey uint8 frame ``prev`` (H, W) to ``nxt`` (Farnebäck; [DesktopArm] eqs 1-3).

    Per pixel the displacement (dx, dy) in pixels, float32 (H, W, 2).

    Examples
    --------
    A bright square moved 2 pixels to the right:

    >>> import numpy as np
    >>> from labkit.skills.recognition import optical_flow
    >>> a = np.zeros((32, 32), np.uint8)
    >>> a[10:20, 10:20] = 255
    >>> flow = optical_flow(a, np.roll(a, 2, axis=1))
    >>> flow.shape, round(float(flow[12:18, 12:18, 0].mean()), 1)
    ((32, 32, 2), 2.0)
    """
    return cv2.calcOpticalFlowFarneback(prev, nxt, None, 0.5, 2, 9, 2, 5, 1.1, 0)


def _segments(n, k):
    edges = np.linspace(0, n, k + 1)
    return [(int(np.floor(edges[i])), max(int(np.floor(edges[i])) + 1, int(np.floor(edges[i + 1]))))
            for i in range(k)]


def hog(images, cell=8, bins=9):
    """HOG descriptors of grey images: per ``cell`` x ``cell`` pixels a magnitude-weighted histogram of
    the unsigned gradient orientation over [0, pi), each 2x2 block of cells L2-normalised (Dalal and
    Triggs' layout without interpolation; the image is cropped to whole cells).

    Parameters
    ----------
    images : array_like, shape (N, H, W)
        Grey images, any numeric type.
    cell, bins : int, optional
        Cell size in pixels; orientation bins.

    Returns
    -------
    ndarray, shape (N, (H // cell - 1) * (W // cell - 1) * 4 * bins)
        Every block's 4 * bins values have unit norm (or are zero).

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.skills.recognition import hog
    >>> img = np.zeros((1, 32, 32))
    >>> img[:, :, 16:] = 255                  # one vertical edge
    >>> h = hog(img)
    >>> h.shape                               # 3 x 3 blocks of 4 cells, 9 bins each
    (1, 324)
    >>> blocks = h.reshape(3, 3, 4, 9)
    >>> int(blocks[1, 1].sum(axis=0).argmax())  # horizontal gradient: orientation bin 0
    0
    """
    x = np.asarray(images, float)
    gy, gx = np.gradient(x, axis=(1, 2))
    mag = np.hypot(gx, gy)
    ang = np.mod(np.arctan2(gy, gx), np.pi)
    b = np.minimum((ang / np.pi * bins).astype(int), bins - 1)
    n, H, W = x.shape
    ch, cw = H // cell, W // cell
    mag, b = mag[:, : ch * cell, : cw * cell], b[:, : ch * cell, : cw * cell]
    cy = (np.arange(ch * cell) // cell)[:, None]
    cx = (np.arange(cw * cell) // cell)[None, :]
    idx = ((np.arange(n)[:, None, None] * ch + cy) * cw + cx) * bins + b
    h = np.bincount(idx.ravel(), weights=mag.ravel(), minlength=n * ch * cw * bins).reshape(n, ch, cw, bins)
    blocks = np.concatenate([h[:, :-1, :-1], h[:, 1:, :-1], h[:, :-1, 1:], h[:, 1:, 1:]], axis=-1)
    blocks = blocks / (np.linalg.norm(blocks, axis=-1, keepdims=True) + 1e-6)
    return blocks.reshape(n, -1)


def appearance_features(frames, segments=3):
    """Appearance-stream descriptor of a clip: per time segment, the mean over its frames of the
    :func:`hog` of the 32x32 grey frame (the arm's pose) and an 8x8 map of the chromaticity
    r/(r+g+b), b/(r+g+b) (where the coloured tube, rod and solid are), which a global change of
    lighting leaves unchanged.

    Parameters
    ----------
    frames : array_like, shape (T, H, W, 3) or (T, H, W)
        The clip, T >= 1; a grey clip gives the HOG part only.
    segments : int, optional
        Number of time segments.

    Returns
    -------
    ndarray, shape (segments * 452,), or (segments * 324,) for a grey clip
        The segments' descriptors, concatenated.

    Examples
    --------
    >>> from labkit.skills import make_clip
    >>> from labkit.skills.recognition import appearance_features
    >>> appearance_features(make_clip(6, seed=0, size=48).frames).shape
    (1356,)
    """
    f = np.asarray(frames)
    g = _check_clip(f, 1)
    small = np.stack([cv2.resize(x, (32, 32), interpolation=cv2.INTER_AREA) for x in g])
    feats = [hog(small)]
    if f.ndim == 4:
        c = np.stack([cv2.resize(x, (8, 8), interpolation=cv2.INTER_AREA) for x in f]).astype(float) + 1.0
        chrom = c[..., [0, 2]] / c.sum(axis=-1, keepdims=True)
        feats.append(3.0 * (chrom.reshape(len(f), -1) - 1 / 3))
    h = np.concatenate(feats, axis=1)
    return np.concatenate([h[a:b].mean(axis=0) for a, b in _segments(len(h), segments)])


def _flows(g):
    return np.stack([optical_flow(g[i], g[i + 1]) for i in range(len(g) - 1)])


def _resample(v, k):
    t = np.linspace(0, 1, len(v))
    return np.stack([np.interp(np.linspace(0, 1, k), t, v[:, j]) for j in range(v.shape[1])], 1)


def motion_features(frames, segments=4, grid=4, bins=8, steps=12, flows=None):
    """Motion-stream descriptor of a clip: the flow-orientation histograms per cell of a ``grid`` x
    ``grid`` layout and per time segment (unit norm together), then five trajectories resampled to
    ``steps`` values: the mean flow of the moving pixels (x, y), the motion centroid (x, y, in
    fractions of the frame) and log(1 + the mean flow magnitude).

    Parameters
    ----------
    frames : array_like, shape (T, H, W, 3) or (T, H, W)
        The clip, T >= 2.
    segments, grid, bins, steps : int, optional
        Time segments, cells per side, orientation bins over the full circle, trajectory length.
    flows : ndarray, shape (T - 1, H, W, 2), optional
        The clip's :func:`optical_flow` per frame pair, if already computed.

    Returns
    -------
    ndarray, shape (segments * grid**2 * bins + 5 * steps,)
        The histograms, then the trajectories.

    Examples
    --------
    >>> from labkit.skills import make_clip
    >>> from labkit.skills.recognition import motion_features
    >>> m = motion_features(make_clip(2, seed=0, size=32).frames)
    >>> m.shape                       # 4 * 16 * 8 histogram values + 5 * 12 trajectory values
    (572,)
    """
    g = _check_clip(frames, 2)
    fl = _flows(g) if flows is None else flows
    n, H, W, _ = fl.shape
    mag = np.hypot(fl[..., 0], fl[..., 1])
    ang = np.arctan2(fl[..., 1], fl[..., 0])
    b = ((ang + np.pi) / (2 * np.pi) * bins).astype(int) % bins
    cy = np.minimum(np.arange(H) * grid // H, grid - 1)
    cx = np.minimum(np.arange(W) * grid // W, grid - 1)
    cell = (cy[:, None] * grid + cx[None, :])[None].repeat(n, 0)
    idx = (np.arange(n)[:, None, None] * grid * grid + cell) * bins + b
    hof = np.bincount(idx.ravel(), weights=mag.ravel(), minlength=n * grid * grid * bins).reshape(n, -1)
    parts = [hof[a:bb].sum(axis=0) for a, bb in _segments(n, segments)]
    hof_f = np.concatenate(parts)
    hof_f /= np.linalg.norm(hof_f) + 1e-9
    # trajectories: mean flow of moving pixels and the motion centroid, per frame
    moving = mag > max(0.3, float(np.percentile(mag, 90)) * 0.5)
    w = mag * moving
    ws = w.sum(axis=(1, 2)) + 1e-9
    mean_flow = np.stack([(fl[..., 0] * w).sum((1, 2)) / ws, (fl[..., 1] * w).sum((1, 2)) / ws], 1)
    yy, xx = np.mgrid[0:H, 0:W]
    centroid = np.stack([(w * xx).sum((1, 2)) / ws / W, (w * yy).sum((1, 2)) / ws / H], 1)
    energy = np.log1p(mag.mean(axis=(1, 2)))[:, None]
    traj = np.concatenate([_resample(mean_flow, steps).ravel() * 0.3, _resample(centroid, steps).ravel(),
                           _resample(energy, steps).ravel()])
    return np.concatenate([hof_f, traj])


def clip_features(frames):
    """``(appearance, motion)`` descriptors of one clip: :func:`appearance_features` and :func:`motion_features`.

    (1356,) and (572,) at every frame size; 972 appearance values (HOG only) for a grey clip.

    Examples
    --------
    >>> from labkit.skills import clip_features, make_clip
    >>> a, m = clip_features(make_clip(3, seed=0).frames)   # 27 frames of 64 x 64
    >>> a.shape, m.shape
    ((1356,), (572,))
    """
    return appearance_features(frames), motion_features(frames)


def _features(X, stream):
    if isinstance(X, np.ndarray) and X.ndim == 2 and X.dtype != np.uint8:
        return X  # already features
    X = list(X)
    if not X:
        raise InputError("no clips given")
    f = appearance_features if stream == "appearance" else motion_features
    return np.stack([f(c) for c in X])


class StreamSVM(Estimator):
    """One stream's classifier: standardised features, an RBF SVM, decision values normalised by a softmax.

    Its methods take ``X`` as clips or as this stream's features already computed (a 2-D float
    array, n_clips x n_features); all but :meth:`fit` raise InputError before it.

    Parameters
    ----------
    stream : {"motion", "appearance"}
        The descriptor the clips are turned into (:func:`motion_features`, :func:`appearance_features`).
    C : float
        SVM regularisation, ``SVC(C=...)``.
    gamma : {"scale", "auto"} or float
        RBF kernel width, as for ``SVC``.
    temperature : float
        Divides the decision values before the softmax (larger: flatter probabilities, same arg-max).
    seed : int
        ``SVC``'s ``random_state`` (the SVM is deterministic: no Platt scaling is fitted).

    Examples
    --------
    Tell "take test tube" (1, a reach to the rack on the left) from "take glass
    rod" (6, to the holder on the right) on held-out clips:

    >>> from labkit.skills import StreamSVM, make_dataset
    >>> X, y = make_dataset(n_per_class=5, size=32, primitives=[1, 6], seed=0)
    >>> Xt, yt = make_dataset(n_per_class=5, size=32, primitives=[1, 6], seed=1)
    >>> svm = StreamSVM("motion").fit(X, y)
    >>> svm.classes_.tolist(), svm.score(Xt, yt)
    ([1, 6], 0.9)
    """

    def __init__(self, stream="motion", C=10.0, gamma="scale", temperature=1.0, seed=0):
        if stream not in ("appearance", "motion"):
            raise InputError(f"stream must be 'appearance' or 'motion'; got {stream!r}")
        self.stream, self.C, self.gamma, self.temperature, self.seed = stream, C, gamma, temperature, seed

    def fit(self, X, y):
        """Train on ``X`` with one primitive label per clip in ``y`` (at least two different ones). Returns self.

        ``classes_`` holds the sorted labels.

        Examples
        --------
        >>> from labkit.skills import StreamSVM, make_dataset
        >>> X, y = make_dataset(n_per_class=3, size=32, primitives=[3, 9])
        >>> svm = StreamSVM("appearance")
        >>> svm.fit(X, y) is svm, svm.classes_.tolist()
        (True, [3, 9])
        """
        from sklearn.pipeline import make_pipeline  # lazy: scikit-learn (ml/skills extra)
        from sklearn.preprocessing import StandardScaler  # lazy: scikit-learn (ml/skills extra)
        from sklearn.svm import SVC  # lazy: scikit-learn (ml/skills extra)
        F = _features(X, self.stream)
        y = np.asarray(y)
        if len(y) != len(F):
            raise InputError(f"{len(F)} clips but {len(y)} labels")
        if len(np.unique(y)) < 2:
            raise InputError("training needs clips of at least two primitives")
        self.model_ = make_pipeline(StandardScaler(), SVC(C=self.C, gamma=self.gamma,
                                                          decision_function_shape="ovr", random_state=self.seed))
        self.model_.fit(F, y)
        self.classes_ = self.model_.classes_
        return self

    def decision_function(self, X):
        """One-vs-rest decision values (n_clips, n_classes), columns in the order of ``classes_``.

        With two classes the SVM's single value ``d`` is returned as the columns ``(-d, d)``.

        Examples
        --------
        >>> from labkit.skills import StreamSVM, make_dataset
        >>> X, y = make_dataset(n_per_class=3, size=32, primitives=[3, 9])
        >>> d = StreamSVM().fit(X, y).decision_function(X[:2])
        >>> d.shape, bool((d[:, 0] == -d[:, 1]).all())
        ((2, 2), True)
        """
        self._check_fitted()
        d = self.model_.decision_function(_features(X, self.stream))
        return np.stack([-d, d], axis=1) if d.ndim == 1 else d  # two classes: one value, as two columns

    def predict_proba(self, X):
        """``softmax(decision_function(X) / temperature)`` per row, (n_clips, n_classes): the paper's Fig 5 scores.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.skills import StreamSVM, make_dataset
        >>> X, y = make_dataset(n_per_class=3, size=32, primitives=[3, 9])
        >>> p = StreamSVM().fit(X, y).predict_proba(X)
        >>> p.shape, bool(np.allclose(p.sum(axis=1), 1))
        ((6, 2), True)
        """
        d = self.decision_function(X) / self.temperature
        e = np.exp(d - d.max(axis=1, keepdims=True))
        return e / e.sum(axis=1, keepdims=True)

    def predict(self, X):
        """The most probable primitive of each clip, (n_clips,) values of ``classes_``.

        Examples
        --------
        >>> from labkit.skills import StreamSVM, make_dataset
        >>> X, y = make_dataset(n_per_class=5, size=32, primitives=[1, 6], seed=0)
        >>> svm = StreamSVM().fit(X, y)
        >>> svm.predict(X[:2]).tolist(), svm.predict(X[-2:]).tolist()
        ([1, 1], [6, 6])
        """
        p = self.predict_proba(X)
        return self.classes_[np.argmax(p, axis=1)]

    def score(self, X, y):
        """Accuracy in [0, 1]: the fraction of clips ``X`` whose predicted primitive is ``y``.

        Examples
        --------
        >>> from labkit.skills import StreamSVM, make_dataset
        >>> X, y = make_dataset(n_per_class=5, size=32, primitives=[1, 6], seed=0)
        >>> StreamSVM().fit(X, y).score(X, y)   # on its own training clips
        1.0
        """
        return float(np.mean(self.predict(X) == np.asarray(y)))


class TwoStreamRecognizer(Estimator):
    """Appearance SVM + motion SVM, scores fused by weighted mean ([DesktopArm] Figs 5 and 8).

    Its methods take clips ``X``, or ``X=None`` and ``features=(A, M)`` from :meth:`transform` to
    train and score several times without recomputing them; ``stream`` is one of :data:`STREAMS`.

    Parameters
    ----------
    weights : (w_appearance, w_motion)
        Fusion weights of the two streams' probabilities (normalised to sum 1).
    C : float
        SVM regularisation (both streams).
    seed : int
        Both :class:`StreamSVM`'s ``seed``.

    Examples
    --------
    Train on five clips each of "take test tube" (1) and "take glass rod" (6),
    score held-out clips per stream and fused:

    >>> from labkit.skills import TwoStreamRecognizer, make_dataset
    >>> X, y = make_dataset(n_per_class=5, size=32, primitives=[1, 6], seed=0)
    >>> Xt, yt = make_dataset(n_per_class=5, size=32, primitives=[1, 6], seed=1)
    >>> rec = TwoStreamRecognizer(seed=0).fit(X, y)
    >>> F = rec.transform(Xt)   # features once, reused for every stream
    >>> for s in ("appearance", "motion", "fused"):
    ...     print(s, rec.score(None, yt, stream=s, features=F))
    appearance 0.8
    motion 0.9
    fused 1.0
    """

    def __init__(self, weights=(0.5, 0.5), C=10.0, seed=0):
        self.weights, self.C, self.seed = weights, C, seed

    def transform(self, X):
        """``(A, M)``: the :func:`clip_features` of a list of clips, stacked, (n_clips, 1356) and (n_clips, 572).

        Examples
        --------
        >>> from labkit.skills import TwoStreamRecognizer, make_dataset
        >>> X, _ = make_dataset(n_per_class=2, size=32, primitives=[1, 6])
        >>> A, M = TwoStreamRecognizer().transform(X)
        >>> A.shape, M.shape
        ((4, 1356), (4, 572))
        """
        X = list(X)
        if not X:
            raise InputError("no clips given")
        A, M = zip(*(clip_features(c) for c in X))
        return np.stack(A), np.stack(M)

    def fit(self, X, y, features=None):
        """Train both streams on one primitive label per clip in ``y`` (at least two different ones). Returns self.

        Sets ``appearance_`` and ``motion_`` (the streams' :class:`StreamSVM`) and ``classes_``.

        Examples
        --------
        >>> from labkit.skills import TwoStreamRecognizer, make_dataset
        >>> X, y = make_dataset(n_per_class=3, size=32, primitives=[3, 9])
        >>> rec = TwoStreamRecognizer()
        >>> rec.fit(X, y) is rec, rec.classes_.tolist()
        (True, [3, 9])
        """
        A, M = self.transform(X) if features is None else features
        self.appearance_ = StreamSVM("appearance", self.C, seed=self.seed).fit(A, y)
        self.motion_ = StreamSVM("motion", self.C, seed=self.seed).fit(M, y)
        self.classes_ = self.motion_.classes_
        return self

    def _w(self):
        w = np.asarray(self.weights, float)
        if w.shape != (2,) or (w < 0).any() or w.sum() <= 0:
            raise InputError(f"weights must be two non-negative numbers, not both 0; got {self.weights!r}")
        return w / w.sum()

    def predict_proba(self, X, stream="fused", features=None):
        """Class probabilities (n_clips, n_classes), in the order of ``classes_``, of one stream or fused.

        Fused is the streams' mean with ``weights``; InputError for ``weights`` that are not two
        non-negative numbers (not both 0), an unknown ``stream``, or before :meth:`fit`.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.skills import TwoStreamRecognizer, make_dataset
        >>> X, y = make_dataset(n_per_class=3, size=32, primitives=[3, 9])
        >>> rec = TwoStreamRecognizer(weights=(1, 3)).fit(X, y)
        >>> F = rec.transform(X[:2])
        >>> pa, pm = (rec.predict_proba(None, s, features=F) for s in ("appearance", "motion"))
        >>> bool(np.allclose(rec.predict_proba(None, features=F), 0.25 * pa + 0.75 * pm))
        True
        """
        self._check_fitted()
        if stream not in STREAMS:
            raise InputError(f"stream must be one of {STREAMS}; got {stream!r}")
        A, M = self.transform(X) if features is None else features
        if stream == "appearance":
            return self.appearance_.predict_proba(A)
        if stream == "motion":
            return self.motion_.predict_proba(M)
        w = self._w()
        return w[0] * self.appearance_.predict_proba(A) + w[1] * self.motion_.predict_proba(M)

    def predict(self, X, stream="fused", features=None):
        """The most probable primitive of each clip (arg-max of :meth:`predict_proba`).

        Examples
        --------
        >>> from labkit.skills import TwoStreamRecognizer, make_clip, make_dataset
        >>> X, y = make_dataset(n_per_class=5, size=32, primitives=[1, 6], seed=0)
        >>> rec = TwoStreamRecognizer().fit(X, y)
        >>> new = [make_clip(6, seed=100, size=32).frames, make_clip(1, seed=100, size=32).frames]
        >>> rec.predict(new).tolist()
        [6, 1]
        """
        return self.classes_[np.argmax(self.predict_proba(X, stream, features), axis=1)]

    def score(self, X, y, stream="fused", features=None):
        """Accuracy in [0, 1] of :meth:`predict` against the true primitives ``y``.

        Examples
        --------
        >>> from labkit.skills import TwoStreamRecognizer, make_dataset
        >>> X, y = make_dataset(n_per_class=5, size=32, primitives=[1, 6], seed=0)
        >>> Xt, yt = make_dataset(n_per_class=5, size=32, primitives=[1, 6], seed=1)
        >>> TwoStreamRecognizer().fit(X, y).score(Xt, yt)
        1.0
        """
        return float(np.mean(self.predict(X, stream, features) == np.asarray(y)))


def motion_energy(prev, nxt):
    """How much moves between two frames: the 98th percentile of the flow magnitude, pixels.

    Parameters
    ----------
    prev, nxt : ndarray of uint8, shape (H, W)
        Two consecutive grey frames.

    Returns
    -------
    float
        What :class:`Segmenter` compares with its ``threshold``; 0 for identical frames.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.skills.recognition import motion_energy
    >>> a = np.zeros((32, 32), np.uint8)
    >>> a[10:20, 10:20] = 255
    >>> motion_energy(a, a), motion_energy(a, np.roll(a, 2, axis=1)) > 1.0
    (0.0, True)
    """
    f = optical_flow(prev, nxt)
    return float(np.percentile(np.hypot(f[..., 0], f[..., 1]), 98))


@dataclass(frozen=True)
class Segment:
    """A recognised primitive in a stream.

    Parameters
    ----------
    primitive : int
        Its Table 4 number.
    start, end : float
        Times of its first and last frame, seconds from the start of the stream.
    confidence : float
        The recognizer's probability of ``primitive`` on the segment's frames.

    Examples
    --------
    >>> from labkit.skills import Segment
    >>> s = Segment(3, 1.4, 3.6, 0.72)
    >>> f"stir from {s.start} s to {s.end} s ({s.end - s.start:.1f} s)"
    'stir from 1.4 s to 3.6 s (2.2 s)'
    """

    primitive: int
    start: float
    end: float
    confidence: float


class Segmenter:
    """Streaming segmentation of a long demonstration into primitives with timestamps.

    Feed frames one at a time with :meth:`push` (it returns the segments that
    finished); :meth:`finish` flushes the last one. A frame pair is *active*
    when its :func:`motion_energy`, averaged over the last three pairs so that a
    hand pausing at a via point does not split a primitive, exceeds
    ``threshold``; an active run of at least ``min_active`` s, ended by
    ``min_idle`` s of stillness, is one primitive, classified by ``recognizer``
    on its frames.

    Parameters
    ----------
    recognizer : TwoStreamRecognizer
        Fitted (anything with ``classes_`` and ``predict_proba(clips, stream=...)``).
    fps : float
        Frame rate of the stream, frames per second (> 0).
    threshold : float
        Motion energy above which a frame pair is active, pixels of flow.
    min_idle, min_active : float
        Seconds of stillness that end a primitive; shortest primitive kept (shorter runs are noise).
    stream : {"fused", "appearance", "motion"}
        Which of the recognizer's scores classifies a segment.

    Examples
    --------
    >>> from labkit.skills import Segmenter, TwoStreamRecognizer, make_dataset, make_demonstration
    >>> X, y = make_dataset(n_per_class=5, size=32, primitives=[1, 6], seed=0)
    >>> rec = TwoStreamRecognizer().fit(X, y)
    >>> demo = make_demonstration([1, 6], seed=0, size=32)
    >>> demo.segments                                        # the truth, seconds
    [(1.2, 3.5), (4.5, 7.2)]
    >>> for s in Segmenter(rec, fps=demo.fps).segment(demo.frames):
    ...     print(s.primitive, s.start, s.end)
    1 1.4 3.6
    6 4.7 7.2
    """

    def __init__(self, recognizer, fps=10.0, threshold=1.0, min_idle=0.5, min_active=0.6, stream="fused"):
        if fps <= 0:
            raise InputError(f"fps must be positive; got {fps}")
        self.recognizer, self.fps, self.threshold = recognizer, float(fps), float(threshold)
        self.min_idle, self.min_active, self.stream = float(min_idle), float(min_active), stream
        self.reset()

    def reset(self):
        """Forget the stream so far: the next :meth:`push` is frame 0 (time 0 s); ``energy`` is emptied."""
        self._prev, self._i, self._buf, self._start, self._idle = None, 0, [], None, 0
        self.energy = []

    def _close(self):
        out = []
        if self._start is not None:
            frames = self._buf[: len(self._buf) - self._idle] if self._idle else self._buf
            if len(frames) / self.fps >= self.min_active and len(frames) >= 3:
                p = self.recognizer.predict_proba([np.stack(frames)], stream=self.stream)[0]
                k = int(np.argmax(p))
                end = self._start + len(frames)
                out.append(Segment(int(self.recognizer.classes_[k]), round(self._start / self.fps, 3),
                                   round(end / self.fps, 3), float(p[k])))
        self._buf, self._start, self._idle = [], None, 0
        return out

    def push(self, frame):
        """Add the next uint8 RGB (H, W, 3) or grey frame; returns ``[the Segment it finished]`` or ``[]``.

        The new pair's motion energy is appended to ``energy``.

        Examples
        --------
        Live use: feed frames as they come and act on each finished primitive.

        >>> from labkit.skills import Segmenter, TwoStreamRecognizer, make_dataset, make_demonstration
        >>> X, y = make_dataset(n_per_class=5, size=32, primitives=[1, 6], seed=0)
        >>> seg = Segmenter(TwoStreamRecognizer().fit(X, y), fps=10)
        >>> demo = make_demonstration([1, 6], seed=0, size=32)
        >>> for i, frame in enumerate(demo.frames):
        ...     for s in seg.push(frame):
        ...         print(f"frame {i}: primitive {s.primitive} ended at {s.end} s")
        frame 40: primitive 1 ended at 3.6 s
        frame 76: primitive 6 ended at 7.2 s
        >>> seg.finish()   # nothing was still moving
        []
        """
        frame = np.asarray(frame)
        g = cv2.cvtColor(frame, cv2.COLOR_RGB2GRAY) if frame.ndim == 3 else frame
        out = []
        if self._prev is not None:
            self.energy.append(motion_energy(self._prev[1], g))
            e = float(np.mean(self.energy[-3:]))  # 3-pair moving average: bridges a hand's brief stops
            if e > self.threshold:
                if self._start is None:
                    self._start = self._i - 1
                    self._buf = [self._prev[0]]
                self._idle = 0
            elif self._start is not None:
                self._idle += 1
            if self._start is not None:
                self._buf.append(frame)
                if self._idle / self.fps >= self.min_idle:
                    out = self._close()
        self._prev = (frame, g)
        self._i += 1
        return out

    def finish(self):
        """Flush the segment in progress at the end of the stream: ``[Segment]`` if it lasted ``min_active`` s, else ``[]``.

        Examples
        --------
        A stream cut off while the arm still moves: only :meth:`finish` reports it.

        >>> from labkit.skills import Segmenter, TwoStreamRecognizer, make_dataset, make_demonstration
        >>> X, y = make_dataset(n_per_class=5, size=32, primitives=[1, 6], seed=0)
        >>> seg = Segmenter(TwoStreamRecognizer().fit(X, y))
        >>> demo = make_demonstration([1, 6], seed=0, size=32)
        >>> [s for f in demo.frames[:30] for s in seg.push(f)]
        []
        >>> [(s.primitive, s.start, s.end) for s in seg.finish()]
        [(1, 1.4, 2.9)]
        """
        return self._close()

    def segment(self, frames):
        """All segments of a whole (T, H, W, 3) demonstration: :meth:`reset`, :meth:`push` every frame, :meth:`finish`.

        Examples
        --------
        >>> from labkit.skills import Segmenter, TwoStreamRecognizer, make_dataset, make_demonstration
        >>> X, y = make_dataset(n_per_class=5, size=32, primitives=[1, 6], seed=0)
        >>> seg = Segmenter(TwoStreamRecognizer().fit(X, y))
        >>> demo = make_demonstration([6, 1, 6], seed=1, size=32)
        >>> [s.primitive for s in seg.segment(demo.frames)]
        [6, 1, 6]
        >>> len(seg.energy) == len(demo.frames) - 1   # one motion energy per frame pair
        True
        """
        self.reset()
        out = []
        for f in frames:
            out += self.push(f)
        return out + self.finish()
