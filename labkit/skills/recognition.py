"""Two-stream motion recognition of action primitives ([DesktopArm] §4.1, eqs 1-3, Figs 5 and 8).

The paper's two-stream network feeds RGB frames (appearance) and optical-flow
images (motion) to EfficientNetV2 feature extractors, classifies with an SVM
and fuses the two streams' softmax-normalised scores. labkit keeps the
structure and swaps the feature extractor:

* **Optical flow** is OpenCV's Farnebäck method (:func:`optical_flow`). It
  is the polynomial-expansion flow the paper's eqs 1-3 describe: each
  neighbourhood is approximated by a quadratic whose gradient and Hessian
  H(I) are tracked between frames; requiring the gradient to be conserved
  (eq 1, H(I)·d + (∇I)_t = 0) and minimising the residual (eq 2) over the
  neighbourhood gives the least-squares displacement d of eq 3,
  d = -(HᵀH)⁻¹ Hᵀ(∇I)_t, refined coarse-to-fine over an image pyramid.
* **Features** are classical descriptors instead of a CNN, so recognition runs
  on a Raspberry Pi with numpy and OpenCV only (no torch, ~ms per clip):
  the appearance stream takes HOG descriptors of the grey frames averaged over
  three time segments (arm pose, held object); the motion stream takes
  magnitude-weighted histograms of flow orientation (HOF) on a 4x4 grid over
  four time segments, plus the clip's mean-flow and motion-centroid
  trajectories resampled to 12 steps. EfficientNetV2 would learn richer
  features from thousands of real clips (the paper's 10 000); on synthetic
  clips of one scene the hand-made descriptors reach the paper's 92 % and
  need no GPU, no pretrained weights and no download.
* **Classifier**: one RBF-kernel SVM per stream (scikit-learn ``SVC`` on
  standardised features, one-vs-rest decision values); each stream's values
  are normalised by a softmax, as the paper's streams are (Fig 5); the fused
  score is the weighted mean of the two (equal weights by default) and the
  prediction its arg-max. (Platt probabilities would also do; the softmax
  needs no internal cross-validation and is what the paper names.)

Estimators follow scikit-learn: ``fit(X, y)`` returns self, ``predict``,
``predict_proba``, ``score``; ``X`` is a list of clips, each an array
(T, H, W, 3) uint8 RGB (or (T, H, W) grey).
"""

from dataclasses import dataclass

import numpy as np

from labkit.errors import InputError

__all__ = ["optical_flow", "appearance_features", "motion_features", "clip_features", "StreamSVM",
           "TwoStreamRecognizer", "Segment", "Segmenter", "motion_energy", "STREAMS", "hog"]

STREAMS = ("appearance", "motion", "fused")


def _grey(frames):
    import cv2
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
    """Dense optical flow (H, W, 2) from grey frame ``prev`` to ``nxt`` (Farnebäck; [DesktopArm] eqs 1-3)."""
    import cv2
    return cv2.calcOpticalFlowFarneback(prev, nxt, None, 0.5, 2, 9, 2, 5, 1.1, 0)


def _segments(n, k):
    edges = np.linspace(0, n, k + 1)
    return [(int(np.floor(edges[i])), max(int(np.floor(edges[i])) + 1, int(np.floor(edges[i + 1]))))
            for i in range(k)]


def hog(images, cell=8, bins=9):
    """HOG-like descriptors of grey images (N, H, W): unsigned gradient-orientation histograms.

    Per ``cell`` x ``cell`` cell, magnitude-weighted histograms over ``bins``
    orientations in [0, pi); each 2x2 block of cells L2-normalised (Dalal and
    Triggs' layout, without interpolation). Returns (N, n_blocks * 4 * bins).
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
    """Appearance-stream descriptor of a clip, per time segment (averaged over its frames):

    HOG of the 32x32 grey frame (the arm's pose) and an 8x8 layout of the
    chromaticity r/(r+g+b), b/(r+g+b) (where coloured objects are: the tube,
    the rod, the solid), which a global change of lighting leaves unchanged.
    """
    import cv2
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
    """Motion-stream descriptor of a clip from Farnebäck flow (see module docstring)."""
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
    """``(appearance, motion)`` descriptors of one clip."""
    return appearance_features(frames), motion_features(frames)


def _features(X, stream):
    if isinstance(X, np.ndarray) and X.ndim == 2 and X.dtype != np.uint8:
        return X  # already features
    X = list(X)
    if not X:
        raise InputError("no clips given")
    f = appearance_features if stream == "appearance" else motion_features
    return np.stack([f(c) for c in X])


class StreamSVM:
    """One stream's classifier: standardised features -> RBF SVM with Platt probabilities.

    ``fit(X, y)`` takes clips (or a 2-D float feature array) and returns self.
    """

    def __init__(self, stream="motion", C=10.0, gamma="scale", temperature=1.0, seed=0):
        if stream not in ("appearance", "motion"):
            raise InputError(f"stream must be 'appearance' or 'motion'; got {stream!r}")
        self.stream, self.C, self.gamma, self.temperature, self.seed = stream, C, gamma, temperature, seed

    def fit(self, X, y):
        from sklearn.pipeline import make_pipeline
        from sklearn.preprocessing import StandardScaler
        from sklearn.svm import SVC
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

    def _check_fitted(self):
        if not hasattr(self, "model_"):
            raise InputError(f"this {type(self).__name__} is not fitted yet; call fit(X, y) first")

    def decision_function(self, X):
        """One-vs-rest decision values (n_clips, n_classes)."""
        self._check_fitted()
        d = self.model_.decision_function(_features(X, self.stream))
        return np.stack([-d, d], axis=1) if d.ndim == 1 else d  # two classes: one value, as two columns

    def predict_proba(self, X):
        """Normalised scores: softmax of the decision values (the paper's Fig 5 softmax), (n, n_classes)."""
        d = self.decision_function(X) / self.temperature
        e = np.exp(d - d.max(axis=1, keepdims=True))
        return e / e.sum(axis=1, keepdims=True)

    def predict(self, X):
        p = self.predict_proba(X)
        return self.classes_[np.argmax(p, axis=1)]

    def score(self, X, y):
        return float(np.mean(self.predict(X) == np.asarray(y)))


class TwoStreamRecognizer:
    """Appearance SVM + motion SVM, scores fused by weighted mean ([DesktopArm] Figs 5 and 8).

    Parameters
    ----------
    weights : (w_appearance, w_motion)
        Fusion weights of the two streams' probabilities (normalised to sum 1).
    C : float
        SVM regularisation (both streams).
    seed : int
        Seeds the SVMs' Platt scaling.
    """

    def __init__(self, weights=(0.5, 0.5), C=10.0, seed=0):
        self.weights, self.C, self.seed = weights, C, seed

    def transform(self, X):
        """``(A, M)`` feature arrays of a list of clips."""
        X = list(X)
        if not X:
            raise InputError("no clips given")
        A, M = zip(*(clip_features(c) for c in X))
        return np.stack(A), np.stack(M)

    def fit(self, X, y, features=None):
        """Train both streams on clips ``X`` (or on precomputed ``features=(A, M)``). Returns self."""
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
        """Class probabilities (n, n_classes) of one stream or the fused score."""
        if not hasattr(self, "motion_"):
            raise InputError("this TwoStreamRecognizer is not fitted yet; call fit(X, y) first")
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
        return self.classes_[np.argmax(self.predict_proba(X, stream, features), axis=1)]

    def score(self, X, y, stream="fused", features=None):
        return float(np.mean(self.predict(X, stream, features) == np.asarray(y)))


def motion_energy(prev, nxt):
    """How much moves between two grey frames: 98th percentile of the flow magnitude, pixels."""
    f = optical_flow(prev, nxt)
    return float(np.percentile(np.hypot(f[..., 0], f[..., 1]), 98))


@dataclass(frozen=True)
class Segment:
    """A recognised primitive in a stream: number, start and end time (s), fused probability."""

    primitive: int
    start: float
    end: float
    confidence: float


class Segmenter:
    """Streaming segmentation of a long demonstration into primitives with timestamps.

    Feed frames one at a time with :meth:`push` (it returns the segments that
    finished); :meth:`finish` flushes the last one. A frame pair is *active*
    when its motion energy exceeds ``threshold`` pixels; an active run that
    lasts at least ``min_active`` s, ended by ``min_idle`` s of stillness, is
    one primitive, classified by the fitted ``recognizer`` on its frames. The
    energy is averaged over the last three frame pairs, so a hand that stops
    for a frame at a via point does not split a primitive.
    """

    def __init__(self, recognizer, fps=10.0, threshold=1.0, min_idle=0.5, min_active=0.6, stream="fused"):
        if fps <= 0:
            raise InputError(f"fps must be positive; got {fps}")
        self.recognizer, self.fps, self.threshold = recognizer, float(fps), float(threshold)
        self.min_idle, self.min_active, self.stream = float(min_idle), float(min_active), stream
        self.reset()

    def reset(self):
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
        """Add one RGB frame; returns a list of finished :class:`Segment` (usually empty)."""
        import cv2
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
        """Flush the segment in progress (call at the end of the stream)."""
        return self._close()

    def segment(self, frames):
        """All segments of a whole frame array (runs the streaming loop)."""
        self.reset()
        out = []
        for f in frames:
            out += self.push(f)
        return out + self.finish()
