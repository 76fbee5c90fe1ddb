"""Trivial outlier baselines beside labkit's detectors, and a second, unrelated data set to check them on.

A detector is only worth its training if it beats what needs none, on data nobody tuned it on:

- :func:`baseline_detectors`: scikit-learn's ``IsolationForest`` and ``OneClassSVM`` and a PCA
  reconstruction error (:class:`PCAReconstruction`) on the same 28x28 grey pixels the
  autoencoder sees, each thresholded as labkit's detectors are (:class:`BaselineDetector`: the
  quantile of good validation scores);
- :func:`digits_task`: scikit-learn's hand-written digits (shipped with it, no download), one
  digit as the normal class, the other nine as anomalies, at the autoencoder's 28x28;
- :func:`detector_metrics` / :func:`compare_detectors`: AUC, F1 at the detector's threshold and
  the fraction of normal samples rejected.

scikit-learn (extra ``ml``) is imported when a baseline is made or a metric computed.
"""

import json
from pathlib import Path

import cv2
import numpy as np

from labkit._estimator import Estimator
from labkit.errors import InputError
from labkit.learn._reconstruction import gray_batch
from labkit.learn.outliers import _Threshold

__all__ = ["flat_gray", "PCAReconstruction", "BaselineDetector", "baseline_detectors", "digits_task",
           "detector_metrics", "compare_detectors", "SHIPPED_DIGITS_AUTOENCODER", "detector_benchmark"]

#: ``ConvAutoencoder(seed=0)`` with its defaults trained on ``digits_task(3)``'s training images (validation
#: images for early stopping), as ``benchmarks/learn.py --detectors`` trains one per digit: the tests compare
#: the detectors on digits with it, without training (read it with :func:`labkit.learn.load_model`)
SHIPPED_DIGITS_AUTOENCODER = Path(__file__).resolve().parent / "data" / "digits3_autoencoder.npz"
#: what ``python benchmarks/learn.py --detectors --ae-seeds 0 1 2 --json ...`` printed, kept for lab 09
DETECTOR_BENCHMARK = Path(__file__).resolve().parent / "data" / "detector_benchmark.json"


def flat_gray(X, size=28):
    """The autoencoder's input, one row per image: (N, size * size) float32 grey levels in [0, 1].

    ``X``: BGR images (N, H, W, 3) uint8 or a prepared batch (N, 1, size, size) float in [0, 1].

    Examples
    --------
    >>> from labkit.learn import flat_gray, render_sample
    >>> flat_gray(render_sample(seed=0)[None]).shape
    (1, 784)
    """
    return gray_batch(X, size).reshape(-1, size * size)


class PCAReconstruction(Estimator):
    """PCA reconstruction error as an outlier score: minus the squared distance of a row to the training rows' subspace.

    Parameters
    ----------
    variance : float in (0, 1)
        Fraction of the training variance the kept components explain.

    Attributes
    ----------
    pca_ : sklearn.decomposition.PCA

    Examples
    --------
    Points near a line in 3-D; one off it:

    >>> import numpy as np
    >>> from labkit.learn import PCAReconstruction
    >>> rng = np.random.default_rng(0)
    >>> t = rng.normal(size=(200, 1))
    >>> X = np.hstack([t, 2 * t, -t]) + rng.normal(0, 0.01, (200, 3))
    >>> pca = PCAReconstruction(0.9).fit(X)
    >>> int(pca.pca_.n_components_), bool(pca.score_samples([[1.0, 2.0, -1.0]])[0] > pca.score_samples([[1.0, 0, 0]])[0])
    (1, True)
    """

    def __init__(self, variance=0.95):
        self.variance = variance

    def fit(self, X, y=None):
        """Fit the PCA on normal training rows ``X`` (n, d); ``y`` is ignored."""
        from sklearn.decomposition import PCA  # lazy: scikit-learn (ml extra)

        if not 0 < float(self.variance) < 1:
            raise InputError(f"variance must be in (0, 1); got {self.variance!r}")
        self.pca_ = PCA(float(self.variance), svd_solver="full").fit(np.asarray(X, dtype=float))
        return self

    def score_samples(self, X):
        """-||x - reconstruction(x)||^2 of each row of ``X`` (n, d), shape (n,)."""
        X = np.asarray(X, dtype=float)
        R = self.pca_.inverse_transform(self.pca_.transform(X))
        return -((X - R) ** 2).sum(axis=1)


class BaselineDetector(_Threshold):
    """A scikit-learn outlier estimator on the flattened grey pixels, thresholded as labkit's detectors are.

    Parameters
    ----------
    estimator : object
        Unfitted, with ``fit(X)`` and ``score_samples(X)`` (higher = more normal):
        ``IsolationForest``, ``OneClassSVM``, :class:`PCAReconstruction`, ...
    quantile : float in (0, 1]
        Quantile of the good validation scores taken as the threshold.
    size : int
        Side of the grey input (:func:`flat_gray`).

    Attributes
    ----------
    estimator_ : object
        A fitted clone of ``estimator`` (``sklearn.base.clone``: the one given is left unfitted).
    offset_, rejection_, rejection_sd_ : float
        As labkit's detectors' (:mod:`labkit.learn.outliers`).

    Examples
    --------
    >>> from sklearn.ensemble import IsolationForest
    >>> from labkit.learn import BaselineDetector, make_parts_dataset
    >>> good = make_parts_dataset(30, 0, rotations=None, seed=0).images
    >>> det = BaselineDetector(IsolationForest(random_state=0), quantile=1.0).fit(good[:20], X_val=good[20:])
    >>> det.predict(good[:3])
    array([1, 1, 1])
    """

    def __init__(self, estimator, quantile=0.975, size=28):
        self.quantile = quantile
        self.estimator = estimator
        self.size = size

    def fit(self, X, y=None, X_val=None):
        """Fit the estimator on good training images ``X`` (:func:`flat_gray`'s input), the threshold on ``X_val``.

        Without ``X_val``, ``X`` itself (optimistic). ``y`` is ignored.
        """
        from sklearn.base import clone  # lazy: scikit-learn (ml extra)

        self.estimator_ = clone(self.estimator).fit(flat_gray(X, self.size))
        self._set_offset(self.score_samples(X if X_val is None else X_val))
        return self

    def score_samples(self, X):
        """The estimator's ``score_samples`` of :func:`flat_gray` ``(X)``, shape (N,)."""
        self._check_fitted()
        return np.asarray(self.estimator_.score_samples(flat_gray(X, self.size)), dtype=float)


def baseline_detectors(quantile=0.975, seed=0, pca_variance=(0.9, 0.99)):
    """The trivial baselines, unfitted: PCA reconstruction (at each ``pca_variance``), IsolationForest, OneClassSVM.

    IsolationForest with scikit-learn's defaults (100 trees), OneClassSVM with an RBF kernel
    (``gamma="scale"``) and ``nu=0.1``; no setting was tuned on labkit's data.

    Parameters
    ----------
    quantile : float in (0, 1]
        Each detector's threshold quantile.
    seed : int
        IsolationForest's ``random_state``.
    pca_variance : sequence of float
        A PCA baseline for each fraction of variance kept.

    Returns
    -------
    dict
        Name -> :class:`BaselineDetector`.

    Examples
    --------
    >>> from labkit.learn import baseline_detectors
    >>> list(baseline_detectors())
    ['PCA reconstruction (90 %)', 'PCA reconstruction (99 %)', 'IsolationForest', 'OneClassSVM']
    """
    from sklearn.ensemble import IsolationForest  # lazy: scikit-learn (ml extra)
    from sklearn.svm import OneClassSVM  # lazy: scikit-learn (ml extra)

    out = {f"PCA reconstruction ({100 * v:.0f} %)": BaselineDetector(PCAReconstruction(v), quantile)
           for v in pca_variance}
    out["IsolationForest"] = BaselineDetector(IsolationForest(random_state=seed), quantile)
    out["OneClassSVM"] = BaselineDetector(OneClassSVM(nu=0.1, gamma="scale"), quantile)
    return out


def digits_task(digit, seed=0, size=28, fractions=(0.5, 0.25)):
    """scikit-learn's digits as an outlier task: one digit normal, the other nine anomalies.

    The 8x8 images (grey levels 0-16) are scaled to [0, 1] and resized (bilinear) to ``size`` x
    ``size``, the autoencoder's input. The normal digit's images are shuffled and split into
    training, validation and held-out parts (by default 50 / 25 / 25 %, about 90 / 45 / 45
    images); the test set is the held-out normal images, then every image of the other nine digits.

    Parameters
    ----------
    digit : int in 0..9
        The normal class.
    seed : int
        Seeds the shuffle of the normal images.
    size : int
        Side of the output images, pixels.
    fractions : (float, float)
        Training and validation fractions of the normal images (the rest is held out).

    Returns
    -------
    train, val : ndarray, float32, shape (n, 1, size, size)
        Normal images only.
    test : ndarray, float32, shape (m, 1, size, size)
        Held-out normal images, then the anomalies.
    y_test : ndarray, int64, shape (m,)
        1 for an anomaly (another digit), 0 for the normal digit.

    Examples
    --------
    >>> from labkit.learn import digits_task
    >>> train, val, test, y = digits_task(1)
    >>> train.shape, val.shape, test.shape, int(y.sum())
    ((91, 1, 28, 28), (45, 1, 28, 28), (1661, 1, 28, 28), 1615)
    """
    from sklearn.datasets import load_digits  # lazy: scikit-learn (ml extra; the data ship with it)

    if int(digit) != digit or not 0 <= digit <= 9:
        raise InputError(f"digit must be an integer 0..9; got {digit!r}")
    f_tr, f_va = (float(f) for f in fractions)
    if not (f_tr > 0 and f_va > 0 and f_tr + f_va < 1):
        raise InputError(f"fractions must be two positive numbers with a sum below 1; got {fractions!r}")
    X, t = load_digits(return_X_y=True)
    imgs = np.stack([cv2.resize((x.reshape(8, 8) / 16.0).astype(np.float32), (size, size),
                                interpolation=cv2.INTER_LINEAR) for x in X])[:, None]
    idx = np.random.default_rng(seed).permutation(np.flatnonzero(t == digit))
    a, b = int(f_tr * len(idx)), int((f_tr + f_va) * len(idx))
    test = np.r_[idx[b:], np.flatnonzero(t != digit)]
    return imgs[idx[:a]], imgs[idx[a:b]], imgs[test], (t[test] != digit).astype(np.int64)


def detector_metrics(scores, y_true, y_pred=None):
    """AUC of an anomaly score, and at a threshold F1 and the fraction of normal samples rejected.

    F1 is taken at equal class prevalence (precision = TPR / (TPR + FPR)), so that it means the
    same on a balanced parts test set and on digits' one normal to nine anomalies.

    Parameters
    ----------
    scores : array_like, shape (n,)
        Anomaly scores, higher = more abnormal (``-score_samples``).
    y_true : array_like of int, shape (n,)
        1 anomaly / defective, 0 normal / good; both present.
    y_pred : array_like of int, shape (n,), optional
        The detector's labels at its threshold.

    Returns
    -------
    dict
        ``auc``; with ``y_pred`` also ``f1``, ``recall`` (anomalies found) and ``rejection``
        (normal samples flagged).

    Examples
    --------
    >>> from labkit.learn import detector_metrics
    >>> m = detector_metrics([0.1, 0.4, 0.35, 0.8], [0, 0, 1, 1], [0, 1, 0, 1])
    >>> m["auc"], m["recall"], m["rejection"], m["f1"]
    (0.75, 0.5, 0.5, 0.5)
    """
    from sklearn.metrics import roc_auc_score  # lazy: scikit-learn (ml extra)

    s, y = np.asarray(scores, dtype=float), np.asarray(y_true)
    if s.shape != y.shape or s.ndim != 1 or set(np.unique(y).tolist()) != {0, 1}:
        raise InputError(f"scores and y_true must be 1-D of one length with both classes 0 and 1; got shapes "
                         f"{s.shape}, {y.shape} and classes {np.unique(y).tolist()}")
    out = {"auc": float(roc_auc_score(y, s))}
    if y_pred is not None:
        p = np.asarray(y_pred)
        if p.shape != y.shape:
            raise InputError(f"y_pred has shape {p.shape}; y_true {y.shape}")
        tpr, fpr = float(np.mean(p[y == 1] == 1)), float(np.mean(p[y == 0] == 1))
        prec = tpr / (tpr + fpr) if tpr + fpr > 0 else 0.0
        out.update(f1=2 * prec * tpr / (prec + tpr) if prec + tpr > 0 else 0.0, recall=tpr, rejection=fpr)
    return out


def compare_detectors(detectors, X_test, y_test):
    """:func:`detector_metrics` of each fitted detector on one test set.

    Parameters
    ----------
    detectors : dict
        Name -> fitted outlier detector (``score_samples`` and ``offset_``, as labkit's and :class:`BaselineDetector`).
    X_test : array_like
        What the detectors take (images).
    y_test : array_like of int, shape (n,)
        1 anomaly, 0 normal.

    Returns
    -------
    dict
        Name -> :func:`detector_metrics` dict.

    Examples
    --------
    >>> from labkit.learn import baseline_detectors, compare_detectors, digits_task
    >>> train, val, test, y = digits_task(0)
    >>> dets = {k: d.fit(train, X_val=val) for k, d in baseline_detectors(quantile=0.95).items()}
    >>> round(compare_detectors(dets, test, y)["PCA reconstruction (90 %)"]["auc"], 3)
    1.0
    """
    out = {}
    for name, det in detectors.items():
        s = np.asarray(det.score_samples(X_test), dtype=float)
        out[name] = detector_metrics(-s, y_test, (s < det.offset_).astype(np.int64))   # = is_defective
    return out


def detector_benchmark():
    """The detectors' table as ``benchmarks/learn.py --detectors`` measured it: parts over autoencoder seeds, digits.

    Training the autoencoders takes many minutes, so lab 09 reads these shipped results instead.

    Returns
    -------
    dict
        ``names``: the detectors; ``parts``: ``ae_seeds`` and ``rows`` (one dict per seed: name ->
        ``auc``, ``f1``, ``recall``, ``rejection``); ``digits``: ``digits`` and ``rows`` (one per
        normal digit); ``made_by``: the command.

    Examples
    --------
    >>> from labkit.learn import detector_benchmark
    >>> R = detector_benchmark()
    >>> R["parts"]["ae_seeds"][0], "AutoencoderDetector (default)" in R["names"]   # seed 0: the shipped autoencoder
    (0, True)
    """
    R = json.loads(DETECTOR_BENCHMARK.read_text())
    R["names"] = list(R["parts"]["rows"][0])
    return R
