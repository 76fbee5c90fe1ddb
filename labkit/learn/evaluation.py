"""Evaluating a classifier as a sceptical reviewer would: intervals, errors by kind, a trivial baseline.

- :func:`bootstrap_interval`: a percentile interval of F1 (or precision, recall, false-alarm
  rate) that resamples whole *parts*, not images -- the four rotations of one part are not
  four independent tests;
- :func:`rate_by`: recall (or the flagged fraction) per defect kind, per severity band, per
  anything that labels the images;
- :class:`GlobalStatsClassifier` and :func:`global_statistics`: the baseline a model must beat --
  logistic regression on 21 numbers that describe the whole crop and nothing local (grey mean
  and standard deviation, the bright fraction, the mean saturation, mean R - B and a 16-bin grey
  histogram). A CNN no better than it has learnt the brightness, not the defect.

scikit-learn (extra ``ml``) is imported when the baseline is fitted.
"""

import cv2
import numpy as np

from labkit._checks import as_images, as_labels
from labkit._estimator import Estimator
from labkit.errors import InputError
from labkit.learn.metrics import precision_recall_f1

__all__ = ["global_statistics", "GlobalStatsClassifier", "bootstrap_interval", "rate_by", "false_alarm_rate",
           "false_alarm_threshold", "STAT_NAMES"]

#: the 21 global statistics, in :func:`global_statistics`'s column order
STAT_NAMES = ("grey mean", "grey std", "bright fraction", "saturation", "R - B") + tuple(
    f"hist {16 * k}-{16 * k + 15}" for k in range(16))


def global_statistics(images):
    """21 numbers per crop that see the whole image and nothing local (:data:`STAT_NAMES`).

    Grey mean and standard deviation (grey levels / 255), the fraction of pixels brighter than
    200, the mean HSV saturation (/ 255), the mean of R - B (/ 255) and the 16-bin histogram of
    the grey levels (fractions summing to 1).

    Parameters
    ----------
    images : array_like, uint8, shape (N, H, W, 3)
        BGR crops.

    Returns
    -------
    ndarray, float64, shape (N, 21)
        One row per crop.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.learn import global_statistics
    >>> F = global_statistics(np.full((1, 8, 8, 3), 255, np.uint8))     # a white crop
    >>> F.shape, F[0, :3].tolist(), float(F[0, 5:].sum()), float(F[0, -1])
    ((1, 21), [1.0, 0.0, 1.0], 1.0, 1.0)
    """
    X = as_images(images, "images", channels=3)
    X = X.astype(np.uint8) if X.dtype != np.uint8 else X
    out = np.empty((len(X), 21))
    for i, img in enumerate(X):
        img = np.ascontiguousarray(img)
        g = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
        s = cv2.cvtColor(img, cv2.COLOR_BGR2HSV)[..., 1]
        f = img.astype(np.float64)
        out[i, 0], out[i, 1] = g.mean() / 255, g.std() / 255
        out[i, 2] = np.mean(g > 200)
        out[i, 3] = s.mean() / 255
        out[i, 4] = (f[..., 2] - f[..., 0]).mean() / 255
        out[i, 5:] = np.bincount(g.ravel() // 16, minlength=16) / g.size
    return out


class GlobalStatsClassifier(Estimator):
    """The global-statistics baseline: standardised :func:`global_statistics`, then logistic regression.

    Parameters
    ----------
    C : float
        Inverse regularisation strength of scikit-learn's ``LogisticRegression``.

    Attributes
    ----------
    model_ : sklearn.pipeline.Pipeline
        ``StandardScaler`` + ``LogisticRegression``, set by :meth:`fit`.
    classes_ : ndarray
        ``array([0, 1])``.

    Examples
    --------
    >>> from labkit.learn import GlobalStatsClassifier, make_parts_dataset
    >>> ds = make_parts_dataset(10, 10, rotations=None, defects=("white_rust",), seed=0)
    >>> base = GlobalStatsClassifier().fit(ds.images, ds.labels)
    >>> base.predict_proba(ds.images).shape, bool(base.score(ds.images, ds.labels) > 0.8)   # chalk-white: easy
    ((20, 2), True)
    """

    def __init__(self, C=1.0):
        self.C = C

    def fit(self, X, y):
        """Fit the logistic regression on the crops' global statistics.

        Parameters
        ----------
        X : array_like, uint8, shape (N, H, W, 3)
            BGR training crops.
        y : array_like of int, shape (N,)
            0 good, 1 defective.

        Returns
        -------
        GlobalStatsClassifier
            self, fitted.
        """
        # lazy: scikit-learn is the optional extra "ml"; labkit.learn imports without it
        from sklearn.linear_model import LogisticRegression
        from sklearn.pipeline import make_pipeline
        from sklearn.preprocessing import StandardScaler

        F = global_statistics(X)
        y = as_labels(y, len(F), "y")
        self.model_ = make_pipeline(StandardScaler(), LogisticRegression(C=self.C, max_iter=2000)).fit(F, y)
        self.classes_ = np.array([0, 1])
        return self

    def predict_proba(self, X):
        """Class probabilities, columns good, defective.

        Parameters
        ----------
        X : array_like, uint8, shape (N, H, W, 3)
            BGR crops.

        Returns
        -------
        ndarray, shape (N, 2)
            Rows sum to 1.

        Raises
        ------
        InputError
            If not fitted.
        """
        self._check_fitted()
        return self.model_.predict_proba(global_statistics(X))

    def predict(self, X):
        """Labels: 1 where the defect probability exceeds 0.5.

        Parameters
        ----------
        X : array_like, uint8, shape (N, H, W, 3)
            BGR crops.

        Returns
        -------
        ndarray, int64, shape (N,)
            0 good, 1 defective.
        """
        return (self.predict_proba(X)[:, 1] > 0.5).astype(np.int64)

    def score(self, X, y):
        """Accuracy on (X, y).

        Parameters
        ----------
        X : array_like, uint8, shape (N, H, W, 3)
            BGR crops.
        y : array_like of int, shape (N,)
            True labels.

        Returns
        -------
        float
            The fraction predicted right.
        """
        return float(np.mean(self.predict(X) == as_labels(y, len(X))))


def false_alarm_rate(y_true, y_pred):
    """The fraction of good parts (label 0) called defective (1): the false-positive rate.

    Parameters
    ----------
    y_true, y_pred : array_like of int, shape (N,)
        True and predicted labels.

    Returns
    -------
    float
        FP / (FP + TN); 0.0 without good parts.

    Examples
    --------
    >>> from labkit.learn import false_alarm_rate
    >>> false_alarm_rate([0, 0, 0, 0, 1], [1, 0, 0, 0, 1])
    0.25
    """
    t, p = np.asarray(y_true), np.asarray(y_pred)
    good = t == 0
    return float(np.mean(p[good] == 1)) if good.any() else 0.0


def false_alarm_threshold(p_defect_good, false_alarm=0.025):
    """The lowest decision threshold that calls at most ``false_alarm`` of these good parts defective.

    A sorting line's budget for good parts thrown away, spent on validation data (Neyman-Pearson):
    a part is called defective where its defect probability exceeds the threshold, and at most
    ``floor(false_alarm * n)`` of the ``n`` good validation scores do. It lies halfway between
    the highest score kept and the lowest one let above it, so no validation score sits on it
    (torch and OpenCV, about 1e-6 apart, then agree on every validation part). The probabilities
    themselves are not changed. The threshold rests on order statistics of the good parts' scores,
    so it is only as stable as their number: with ``n * false_alarm`` below 5 it rests on
    fewer than five scores (a few hundred good images are enough for 2.5 %).

    Parameters
    ----------
    p_defect_good : array_like, shape (n,)
        Defect probabilities (``predict_proba(X)[:, 1]``) of good validation images.
    false_alarm : float
        The largest fraction of them to call defective, in (0, 0.5].

    Returns
    -------
    float
        The threshold, in [0, 1].

    Raises
    ------
    InputError
        If there is no finite score or ``false_alarm`` lies outside (0, 0.5].

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.learn import false_alarm_threshold
    >>> p = np.linspace(0.0, 0.99, 100)              # 100 good parts' defect probabilities
    >>> t = false_alarm_threshold(p, 0.05)
    >>> round(t, 3), int((p > t).sum())               # 5 of 100 above it, halfway between 0.94 and 0.95
    (0.945, 5)
    """
    p = np.asarray(p_defect_good, float).ravel()
    if not p.size or not np.isfinite(p).all():
        raise InputError(f"p_defect_good must be a non-empty array of finite probabilities; got {p.size} values")
    if not 0 < float(false_alarm) <= 0.5:
        raise InputError(f"false_alarm must be a fraction in (0, 0.5]; got {false_alarm!r}")
    p = np.sort(p)
    allowed = int(np.floor(float(false_alarm) * len(p) + 1e-9))        # scores that may lie above
    kept = p[len(p) - 1 - allowed]
    return float(kept if allowed == 0 else 0.5 * (kept + p[len(p) - allowed]))


_METRICS = {"f1": lambda t, p: precision_recall_f1(t, p, 1)[2], "precision": lambda t, p: precision_recall_f1(t, p, 1)[0],
            "recall": lambda t, p: precision_recall_f1(t, p, 1)[1], "false_alarm": false_alarm_rate,
            "accuracy": lambda t, p: float(np.mean(t == p))}


def bootstrap_interval(y_true, y_pred, groups=None, metric="f1", n_boot=1000, level=0.95, seed=0):
    """A percentile bootstrap interval of a metric that resamples whole parts.

    Each of ``n_boot`` replicates draws as many parts as there are, with replacement, and
    takes *all* images of each drawn part; the interval is the ``(1 - level) / 2`` and
    ``(1 + level) / 2`` quantiles of the replicates' metric. Resampling images instead would
    treat a part's four rotations as four independent tests and give too narrow an interval.

    Parameters
    ----------
    y_true, y_pred : array_like of int, shape (N,)
        True and predicted labels (1 defective, the positive class).
    groups : array_like, shape (N,), optional
        The part each image shows (:attr:`PartsDataset.groups`); None: every image its own part.
    metric : {"f1", "precision", "recall", "false_alarm", "accuracy"}
        The statistic.
    n_boot : int
        Replicates (at least 100).
    level : float
        Coverage, in (0, 1).
    seed : int
        Seeds the resampling.

    Returns
    -------
    value : float
        The metric on all the data.
    low, high : float
        The interval's ends.

    Raises
    ------
    InputError
        For an unknown metric, arrays of different lengths, ``n_boot`` below 100 or ``level``
        outside (0, 1).

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.learn import bootstrap_interval
    >>> y = np.repeat([0, 1] * 20, 4)                   # 40 parts x 4 rotations
    >>> p = y.copy(); p[:4] = 1                         # one good part flagged, all 4 of its images
    >>> f, lo, hi = bootstrap_interval(y, p, groups=np.repeat(np.arange(40), 4), seed=0)
    >>> round(f, 3), bool(lo < f <= hi <= 1)            # F1 = 2 * 80 / (2 * 80 + 4)
    (0.976, True)
    """
    if metric not in _METRICS:
        raise InputError(f"metric must be one of {tuple(_METRICS)}; got {metric!r}")
    t, p = np.asarray(y_true), np.asarray(y_pred)
    g = np.arange(len(t)) if groups is None else np.asarray(groups)
    if t.ndim != 1 or t.shape != p.shape or g.shape != t.shape or len(t) == 0:
        raise InputError(f"y_true, y_pred and groups must be 1-D of one non-zero length; got shapes {t.shape}, "
                         f"{p.shape}, {g.shape}")
    if int(n_boot) < 100 or not 0 < level < 1:
        raise InputError(f"n_boot must be at least 100 and level in (0, 1); got n_boot={n_boot}, level={level}")
    fn = _METRICS[metric]
    parts, inv = np.unique(g, return_inverse=True)
    members = np.argsort(inv, kind="stable")
    starts = np.r_[0, np.cumsum(np.bincount(inv))]
    rng = np.random.default_rng(seed)
    vals = np.empty(int(n_boot))
    for b in range(int(n_boot)):
        pick = rng.integers(len(parts), size=len(parts))
        idx = np.concatenate([members[starts[k]:starts[k + 1]] for k in pick])
        vals[b] = fn(t[idx], p[idx])
    lo, hi = np.quantile(vals, [(1 - level) / 2, (1 + level) / 2])
    return float(fn(t, p)), float(lo), float(hi)


def rate_by(y_pred, by, mask=None):
    """The fraction predicted defective (1) within each value of ``by``: recall per defect kind or severity.

    On defective images it is the recall of each kind; on good ones the false-alarm rate.

    Parameters
    ----------
    y_pred : array_like of int, shape (N,)
        Predicted labels.
    by : array_like, shape (N,)
        What to group by: :attr:`PartsDataset.defects`, a severity band (``np.digitize``), ...
    mask : array_like of bool, shape (N,), optional
        Only these images (e.g. ``labels == 1``).

    Returns
    -------
    dict
        Value of ``by`` -> (fraction flagged, number of images), sorted by value.

    Examples
    --------
    >>> from labkit.learn import rate_by
    >>> rate_by([1, 1, 0, 1, 0, 0], ["spot", "spot", "matte", "matte", "", ""])
    {'': (0.0, 2), 'matte': (0.5, 2), 'spot': (1.0, 2)}
    """
    p, b = np.asarray(y_pred), np.asarray(by)
    if p.shape != b.shape or p.ndim != 1:
        raise InputError(f"y_pred and by must be 1-D of one length; got shapes {p.shape} and {b.shape}")
    if mask is not None:
        m = np.asarray(mask, bool)
        p, b = p[m], b[m]
    out = {}
    for v in np.unique(b):
        sel = b == v
        out[v.item() if hasattr(v, "item") else v] = (float(np.mean(p[sel] == 1)), int(sel.sum()))
    return out
