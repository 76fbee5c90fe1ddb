"""Inductive outlier detectors on an autoencoder: fitted on good parts, a threshold from good validation parts.

Each scores any new part on its own (a sorting robot sees one at a time), unlike
[ParallelScara]'s t-SNE rule (:mod:`labkit.learn.tsne_rule`, transductive):

- :class:`ReconstructionDetector`: the autoencoder's reconstruction error, the whole image's
  mean (``reduce="mean"``) or its worst 3x3 window (``"local"``);
- :class:`LatentDistanceDetector`: the Mahalanobis distance of the latent vector to the training
  parts' (Ledoit-Wolf shrunk covariance);
- :class:`AutoencoderDetector` (**labkit's default**): both, each standardised on the validation
  parts, the larger counts.

Which to use (``benchmarks/learn.py --detectors``, mean AUC: parts over 3 autoencoder seeds;
scikit-learn's digits: one digit as normal, the other nine as anomalies, over the 10 digits):

=========================  ============  =======================  ==========================
detector                   parts (AUC)   digits (AUC, 10 digits)  when
=========================  ============  =======================  ==========================
reconstruction, local      0.98          0.91                     a small defect on a known object
reconstruction, mean       0.97          0.97                     -
latent distance            0.72          1.00                     another object (a new class)
AutoencoderDetector        0.98          0.98                     not knowing which (default)
PCA reconstruction         0.84          1.00                     the baseline to beat
=========================  ============  =======================  ==========================

A small defect changes a few of 784 pixels, which the latent code (it must rebuild the part's
pose and light) hardly registers; another digit lands far from the training digits' latent
codes while the autoencoder, which can rebuild almost any stroke, still reconstructs it well.

Every detector keeps scikit-learn's outlier contract (:class:`labkit._estimator.OutlierMixin`):
``score_samples`` is higher for a more normal part (as the CNN's and the autoencoder's are, so
ROC curves of all of them point the same way). Fitted, each has ``offset_``, the ``1 - quantile``
quantile of the good validation scores, and ``rejection_``, ``rejection_sd_``: the fraction of
good parts that threshold rejects and its sampling spread (:func:`threshold_rejection`; not
``1 - quantile``: ``np.quantile`` interpolates between the largest scores). Give at least
:data:`MIN_ABOVE` / (1 - quantile) validation scores (200 at 0.975), from different parts (the
rotations of one part are not independent); fewer warn. Images are BGR (N, H, W, 3) or prepared
greyscale (N, 1, 28, 28).
"""

import warnings

import numpy as np

from labkit._checks import as_matrix
from labkit._estimator import Estimator, OutlierMixin
from labkit.errors import InputError

__all__ = ["LatentDistanceDetector", "ReconstructionDetector", "AutoencoderDetector", "threshold_rejection",
           "MIN_ABOVE"]

#: validation scores a quantile threshold needs above it: n (1 - quantile) >= MIN_ABOVE (see :func:`threshold_rejection`)
MIN_ABOVE = 5


def threshold_rejection(n, quantile=0.975):
    """Fraction of good parts a threshold at the ``quantile`` of ``n`` good validation scores rejects.

    The fraction of the good population above the k-th smallest of ``n`` independent scores is
    Beta(n + 1 - k, k), whatever the score's distribution; ``np.quantile`` (linear) sits at
    k = 1 + quantile (n - 1). The spread is about sqrt(q (1 - q) / n): rejecting 2.5 % to within
    a point takes n of about 240 ([ParallelScara]'s 245 good validation images); sd / (1 - q)
    stays under about 0.45 when n (1 - q) >= :data:`MIN_ABOVE`.

    Parameters
    ----------
    n : int
        Number of good validation scores (at least 1).
    quantile : float in (0, 1]
        The threshold's quantile.

    Returns
    -------
    mean, sd : float
        Expected fraction of good parts rejected, and its standard deviation over validation sets.

    Examples
    --------
    >>> from labkit.learn import threshold_rejection
    >>> [round(x, 3) for x in threshold_rejection(36)]       # lab 09's validation parts before: 5 +- 4 %
    [0.051, 0.036]
    >>> [round(x, 3) for x in threshold_rejection(244)]      # tutorial 09's
    [0.029, 0.011]
    """
    n, q = int(n), float(quantile)
    if n < 1 or not 0 < q <= 1:
        raise InputError(f"n must be at least 1 and quantile in (0, 1]; got n={n}, quantile={quantile!r}")
    k = 1 + q * (n - 1)
    a, b = n + 1 - k, k
    return float(a / (a + b)), float(np.sqrt(a * b / ((a + b) ** 2 * (a + b + 1))))


class _Threshold(OutlierMixin, Estimator):
    """Inductive detector base: ``offset_`` from a quantile of good validation scores."""

    def _set_offset(self, s_val):
        q = float(self.quantile)
        if not 0 < q <= 1:
            raise InputError(f"quantile must be in (0, 1]; got {self.quantile!r}")
        s_val = np.asarray(s_val, dtype=float)
        self.offset_ = -float(np.quantile(-s_val, q))
        self.n_val_ = len(s_val)
        self.rejection_, self.rejection_sd_ = threshold_rejection(len(s_val), q)
        need = int(np.ceil(MIN_ABOVE / (1 - q) - 1e-9)) if q < 1 else 0
        if len(s_val) < need:
            warnings.warn(f"{type(self).__name__}: a threshold at the {q:g} quantile of {len(s_val)} validation "
                          f"scores rejects {100 * self.rejection_:.1f} +- {100 * self.rejection_sd_:.1f} % of good "
                          f"parts; give at least {need} validation scores (n (1 - quantile) >= {MIN_ABOVE}) for a "
                          "stable one", UserWarning, stacklevel=3)


class LatentDistanceDetector(_Threshold):
    """Mahalanobis distance of a latent vector to the training parts', with a Ledoit-Wolf shrunk covariance.

    Parameters
    ----------
    quantile : float in (0, 1]
        Quantile of the good validation scores taken as the threshold: 0.975 rejects about
        2.5 % of good parts.

    Attributes
    ----------
    centre_ : ndarray, shape (d,)
        Mean of the training vectors.
    precision_ : ndarray, shape (d, d)
        Inverse of their shrunk covariance (scikit-learn's ``LedoitWolf``).

    Notes
    -----
    labkit's first version divided each dimension by its own spread and ignored the
    correlations; on the parts it scored at chance (AUC 0.58): the 196 latent numbers of a part
    move together with its pose and light, and what a defect changes lies across them. The full
    covariance, shrunk towards a multiple of the identity (196 dimensions from a few hundred
    parts), gives the table's 0.72. Only :meth:`fit` needs scikit-learn; scoring is numpy.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.learn import LatentDistanceDetector
    >>> rng = np.random.default_rng(1)
    >>> det = LatentDistanceDetector(quantile=0.9).fit(rng.normal(0, 1, (200, 5)), Z_val=rng.normal(0, 1, (100, 5)))
    >>> round(float(det.is_defective(rng.normal(0, 1, (1000, 5))).mean()), 2)    # good parts rejected: about 10 %
    0.11
    >>> det.predict(np.full((1, 5), 4.0)), np.round(det.score_samples(np.zeros((1, 5))), 2)
    (array([-1]), array([-0.08]))

    Correlated dimensions: a point off the training parts' diagonal is far, though each of its
    coordinates is ordinary.

    >>> t = rng.normal(0, 1, 500)
    >>> Z = np.c_[t, t + rng.normal(0, 0.1, 500)]
    >>> LatentDistanceDetector().fit(Z).predict([[1.0, 1.0], [1.0, -1.0]])
    array([ 1, -1])
    """

    _fit_call = "fit(Z_train, Z_val=...)"

    def __init__(self, quantile=0.975):
        self.quantile = quantile

    def fit(self, Z, y=None, Z_val=None):
        """Mean and covariance from good training vectors ``Z`` (n, d), n >= 2; the threshold from ``Z_val`` (m, d).

        Without ``Z_val`` the threshold comes from ``Z`` itself (optimistic). ``y`` is ignored.
        """
        from sklearn.covariance import LedoitWolf  # lazy: scikit-learn (ml extra), only to fit

        Z = as_matrix(Z, "Z")
        if len(Z) < 2:
            raise InputError(f"Z must hold at least 2 training vectors for a covariance; got {len(Z)}")
        lw = LedoitWolf().fit(Z)
        self.centre_, self.precision_ = lw.location_, lw.precision_
        self._set_offset(self.score_samples(Z if Z_val is None else Z_val))
        return self

    def score_samples(self, Z):
        """-sqrt((z - centre)^T precision (z - centre) / d) of each row of ``Z`` (n, d).

        About -1 for a typical training vector.
        """
        self._check_fitted()
        Z = as_matrix(Z, "Z")
        if Z.shape[1] != len(self.centre_):
            raise InputError(f"Z has {Z.shape[1]} features; the detector was fitted on {len(self.centre_)}")
        D = Z - self.centre_
        return -np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", D, self.precision_, D), 0) / Z.shape[1])


class ReconstructionDetector(_Threshold):
    """Reconstruction error of a fitted :class:`~labkit.learn.ConvAutoencoder`, thresholded on validation parts.

    Parameters
    ----------
    autoencoder : ConvAutoencoder
        Trained already, on the training parts (or anything with ``reconstruction_error(X, reduce=)``).
    quantile : float in (0, 1]
        Quantile of the good validation scores taken as the threshold.
    reduce : {"mean", "local"}
        The image's mean squared error, or its worst 3x3 window
        (:meth:`~labkit.learn.ConvAutoencoder.reconstruction_error`).

    Examples
    --------
    The shipped autoencoder, a threshold from six good parts, then three good and three defective ones:

    >>> from labkit.learn import ReconstructionDetector, make_parts_dataset, pretrained_autoencoder
    >>> good_val = make_parts_dataset(6, 0, rotations=None, seed=6)
    >>> test = make_parts_dataset(3, 3, rotations=None, seed=5)
    >>> det = ReconstructionDetector(pretrained_autoencoder(), quantile=1.0, reduce="local").fit(good_val.images)
    >>> det.is_defective(test.images).astype(int), test.labels
    (array([0, 0, 0, 1, 1, 1]), array([0, 0, 0, 1, 1, 1]))
    >>> round(det.rejection_, 2)                  # the largest of 6 scores: about 1 good part in 7 above it
    0.14
    """

    def __init__(self, autoencoder, quantile=0.975, reduce="mean"):
        self.quantile = quantile
        self.autoencoder = autoencoder
        self.reduce = reduce

    def fit(self, X_val, y=None):
        """Set ``offset_`` from good validation images (the autoencoder is not trained again); ``y`` is ignored."""
        self._set_offset(self.score_samples(X_val))
        return self

    def score_samples(self, X):
        """Minus the autoencoder's reconstruction error of each image (``reduce``), shape (N,)."""
        return -self.autoencoder.reconstruction_error(X, reduce=self.reduce)


class AutoencoderDetector(_Threshold):
    """labkit's default detector: the local reconstruction error and the latent distance, whichever is worse.

    Each score's logarithm is standardised on the good validation parts; the anomaly score is
    the largest of them. A small defect raises the local reconstruction error, another object
    (a new class) the latent distance; on digits the latent distance alone, or a plain PCA, does
    better (the module's table): which score to use depends on what an anomaly is.

    Parameters
    ----------
    autoencoder : ConvAutoencoder
        A fitted autoencoder (anything with ``transform(X)`` and ``reconstruction_error(X, reduce=)``).
    quantile : float in (0, 1]
        Quantile of the good validation scores taken as the threshold.
    scores : sequence of {"local", "mean", "latent"}
        Which scores it combines: "local" and "mean" are :class:`ReconstructionDetector`'s
        ``reduce``, "latent" the :class:`LatentDistanceDetector`'s distance.

    Attributes
    ----------
    latent_ : LatentDistanceDetector or None
        Fitted on the training parts' latent vectors (when "latent" is among ``scores``).
    log_mean_, log_sd_ : ndarray, shape (len(scores),)
        Mean and standard deviation of each score's logarithm on the validation parts.

    Examples
    --------
    The shipped autoencoder; it was trained on tutorial 09's good parts, which fit the latent
    distance here, and a threshold from 40 good parts of another rendering (the largest score):

    >>> from labkit.learn import AutoencoderDetector, make_parts_dataset, pretrained_autoencoder
    >>> train = make_parts_dataset(40, 0, rotations=None, seed=0)
    >>> val = make_parts_dataset(40, 0, rotations=None, seed=6)
    >>> det = AutoencoderDetector(pretrained_autoencoder(), quantile=1.0).fit(train.images, X_val=val.images)
    >>> test = make_parts_dataset(3, 3, rotations=None, seed=5)
    >>> det.is_defective(test.images).astype(int), test.labels
    (array([0, 0, 0, 1, 1, 1]), array([0, 0, 0, 1, 1, 1]))
    >>> det.scores_of(test.images).shape          # each score per image, standardised
    (6, 2)
    """

    SCORES = ("local", "mean", "latent")

    def __init__(self, autoencoder, quantile=0.975, scores=("local", "latent")):
        self.quantile = quantile
        self.autoencoder = autoencoder
        self.scores = scores

    def _raw(self, X):
        cols = []
        for name in self.scores_:
            if name == "latent":
                cols.append(-self.latent_.score_samples(self.autoencoder.transform(X)))
            else:
                cols.append(self.autoencoder.reconstruction_error(X, reduce=name))
        return np.log(np.maximum(np.column_stack(cols).astype(float), 1e-12))

    def fit(self, X, y=None, X_val=None):
        """Fit the latent distance on the autoencoder's training parts ``X``; standardise and threshold on ``X_val``.

        Without ``X_val``, ``X`` itself (optimistic: the autoencoder has seen those). ``y`` is ignored.
        """
        names = tuple(self.scores) if not isinstance(self.scores, str) else (self.scores,)
        bad = [s for s in names if s not in self.SCORES]
        if not names or bad or len(set(names)) != len(names):
            raise InputError(f"scores must be distinct names out of {self.SCORES}; got {self.scores!r}")
        self.scores_ = names
        X_val = X if X_val is None else X_val
        self.latent_ = None
        if "latent" in names:
            self.latent_ = LatentDistanceDetector(self.quantile)
            with warnings.catch_warnings():          # its own threshold is not used here
                warnings.simplefilter("ignore", UserWarning)
                self.latent_.fit(self.autoencoder.transform(X), Z_val=self.autoencoder.transform(X_val))
        L = self._raw(X_val)
        self.log_mean_ = L.mean(axis=0)
        self.log_sd_ = np.maximum(L.std(axis=0), 1e-12)
        self._set_offset(-((L - self.log_mean_) / self.log_sd_).max(axis=1))
        return self

    def scores_of(self, X):
        """Each standardised log score of each image, (N, len(scores)) in ``scores``' order: higher = more abnormal."""
        self._check_fitted()
        return (self._raw(X) - self.log_mean_) / self.log_sd_

    def score_samples(self, X):
        """Minus the largest of :meth:`scores_of`, shape (N,), in validation standard deviations."""
        return -self.scores_of(X).max(axis=1)
