"""[ParallelScara]'s outlier rule: t-SNE of the latent vectors, one cluster of good points, a radius.

[ParallelScara] (§4, "Latent space exploration", Figs 22-24) embeds the latent vectors in 3-D
with t-SNE, takes the good ("blue") points as one cluster (k-means with k = 1: its centre is
their mean), sets r_lim to the mean distance of the good points to that centre (17.58 in the
paper) and calls a point an outlier (defective) when it lies farther than r_lim.

**Do not sort parts with it.** Two reasons, both by construction, whatever the autoencoder:

- it rejects every good point beyond the good points' *mean* distance: for points spread evenly
  in a 3-D ball that is 1 - (3/4)^3 = 58 % of them; measured, 35-65 % of the normal digits of
  scikit-learn's digits and about half the good test parts (``benchmarks/learn.py``);
- it is **transductive**: t-SNE has no mapping from latent space to the embedding; it places a
  fixed set of points relative to each other, and adding one new part moves all of them (and,
  with a new random start, rotates the whole picture). A sorting robot sees one part at a
  time, so it cannot use the rule without re-embedding everything for every part; and the
  paper's centre comes from knowing which test points are good.

Use it to *look at* a latent space (lab 09 reproduces the paper's figure with it); to sort, use
an inductive detector of :mod:`labkit.learn.outliers` (:class:`~labkit.learn.AutoencoderDetector`,
labkit's default), fitted on training parts with a threshold from validation parts only.

Labels: 1 = outlier / defective, 0 = inlier / good; ``score_samples`` is higher for a more
normal point, as every labkit detector's.
"""

import contextlib

import numpy as np

from labkit._checks import as_matrix
from labkit._estimator import Estimator, OutlierMixin
from labkit.errors import InputError

__all__ = ["TSNERadiusRule", "radius_rule"]


def radius_rule(E, good, reference="good"):
    """[ParallelScara]'s one-cluster rule on an embedding ``E`` (n, d) given the known-good points ``good`` (mask or indices).

    ``reference="all"`` is a labelled *variant*, not the paper's wording: centre and r_lim from
    every point of ``E`` (t-SNE centres its output, which fits the paper's centre "near zero").
    If the defective points surround the good cluster they raise the mean distance, so most good
    points fall inside -- the only reading found under which the paper's recall of 0.96 for the
    good class is plausible; if they lie among the good points it does not help.

    Parameters
    ----------
    E : array_like, shape (n, d)
        The embedding (t-SNE coordinates, no unit).
    good : array_like of bool, shape (n,), or of int
        Mask or indices of the known-good points of ``E``.
    reference : {"good", "all"}
        Which points define centre and r_lim: the good ones (the paper) or all (the variant).

    Returns
    -------
    labels : ndarray, int64, shape (n,)
        1 beyond r_lim (defective), else 0.
    centre : ndarray, shape (d,)
        The cluster centre.
    r_lim : float
        The radius, in the units of ``E``.
    distances : ndarray, shape (n,)
        Distance of each point to ``centre``.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.learn import radius_rule
    >>> E = np.array([[0.0, 0, 0], [2, 0, 0], [0, 1, 0], [10, 0, 0], [0.5, 0, 0]])
    >>> labels, centre, r_lim, d = radius_rule(E, [True, True, True, False, False])
    >>> labels.tolist(), rounded(centre, 3).tolist(), round(r_lim, 3)
    ([0, 1, 0, 1, 0], [0.667, 0.333, 0.0], 1.021)

    The known-good point (2, 0, 0) lies beyond the good points' mean distance: it is rejected.
    """
    E = as_matrix(E, "E")
    g = E[np.asarray(good)]
    if len(g) == 0:
        raise InputError("the radius rule needs at least one known-good point")
    if reference not in ("good", "all"):
        raise InputError(f"reference must be 'good' (the paper) or 'all' (variant); got {reference!r}")
    ref = g if reference == "good" else E
    centre = ref.mean(axis=0)
    r_lim = float(np.linalg.norm(ref - centre, axis=1).mean())
    d = np.linalg.norm(E - centre, axis=1)
    return (d > r_lim).astype(np.int64), centre, r_lim, d


class TSNERadiusRule(OutlierMixin, Estimator):
    """[ParallelScara]'s t-SNE + radius rule (transductive: it labels exactly the points it was fitted on).

    Parameters
    ----------
    n_components : int
        Dimension of the embedding (3, as the paper).
    perplexity : float
        t-SNE's perplexity, capped at (n - 1) / 3 for small sets.
    seed : int
        Seeds t-SNE's random start; same seed, same embedding.
    max_iter : int
        t-SNE iterations; 500 is plenty for a few hundred points.
    reference : {"good", "all"}
        "good" (the paper: centre and r_lim of the known-good points) or "all" (a variant: of
        every embedded point; see :func:`radius_rule`).
    method : {"auto", "exact", "barnes_hut"}
        scikit-learn's ``TSNE(method=)``; "auto" takes the exact gradient up to ``EXACT_MAX`` =
        1000 points and Barnes-Hut above: for a few hundred points the exact one is also the
        faster (488 points of 196 dimensions in 3-D, one thread: 2.5 s of CPU exact, 4.2 s
        Barnes-Hut; Barnes-Hut on two threads on two busy cores: 35 s of wall time).

    Attributes
    ----------
    embedding_ : ndarray, shape (n, n_components)
        The t-SNE coordinates of the fitted ``Z``.
    centre_, r_lim_ : ndarray (n_components,) and float
        The cluster centre and radius (:func:`radius_rule`).
    distances_ : ndarray, shape (n,)
        Distance of each point of ``Z`` to ``centre_``.
    labels_ : ndarray, int64, shape (n,)
        The paper's labels: 1 (defective) beyond ``r_lim_``, else 0 (``is_defective(Z)`` as integers).
    offset_ : float
        ``-r_lim_``; :meth:`score_samples` is ``-distances_``.
    known_embedding_ : ndarray, shape (m, n_components), or None
        The embedded ``known_good`` points, when given.

    Notes
    -----
    :meth:`fit` takes the good cluster one of two ways: ``good``, a mask over ``Z`` (the paper's
    reading: the good points among Z are known), or ``known_good``, (m, d) labelled good latent
    vectors from training embedded together with Z, so that no label of Z is used (still
    transductive). :meth:`predict` and :meth:`score_samples` accept only the fitted Z.

    Examples
    --------
    40 good latent vectors around 0, 10 defective ones around 6 (8-D):

    >>> import numpy as np
    >>> from labkit.learn import TSNERadiusRule
    >>> rng = np.random.default_rng(0)
    >>> Z = np.vstack([rng.normal(0, 1, (40, 8)), rng.normal(6, 1, (10, 8))])
    >>> good = np.r_[np.ones(40, bool), np.zeros(10, bool)]
    >>> rule = TSNERadiusRule(perplexity=10, seed=0).fit(Z, good=good)
    >>> rule.embedding_.shape
    (50, 3)
    >>> float(rule.labels_[~good].mean()), float(rule.labels_[good].mean())   # far points out; so is half the good cluster
    (0.8, 0.5)
    >>> bool(np.array_equal(rule.labels_, rule.is_defective(Z)))
    True
    >>> rule.predict(Z[:2] + 1.0)
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: the t-SNE radius rule is transductive: ...
    """

    EXACT_MAX = 1000
    _fit_call = "fit(Z, good=...)"

    def __init__(self, n_components=3, perplexity=30.0, seed=0, max_iter=500, reference="good", method="auto"):
        self.reference = reference
        self.method = method
        self.n_components = n_components
        self.perplexity = perplexity
        self.seed = seed
        self.max_iter = max_iter

    def fit(self, Z, y=None, good=None, known_good=None):
        """Embed latent vectors ``Z`` (n, d) with t-SNE and apply the radius rule.

        Give exactly one of ``good`` and ``known_good``.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.learn import TSNERadiusRule
        >>> rng = np.random.default_rng(0)
        >>> train_good = rng.normal(0, 1, (35, 8))
        >>> Z = np.vstack([rng.normal(0, 1, (5, 8)), rng.normal(6, 1, (10, 8))])   # new parts, no labels
        >>> rule = TSNERadiusRule(perplexity=10, seed=0).fit(Z, known_good=train_good)
        >>> rule.labels_.shape, rule.known_embedding_.shape
        ((15,), (35, 3))
        """
        from sklearn.manifold import TSNE  # lazy: scikit-learn (ml/skills extra)

        Z = as_matrix(Z, "Z")
        if (good is None) == (known_good is None):
            raise InputError("give exactly one of good= (a mask of the known-good rows of Z, the paper's way) "
                             "or known_good= (labelled good latent vectors from training)")
        if known_good is not None:
            K = as_matrix(known_good, "known_good")
            if K.shape[1] != Z.shape[1]:
                raise InputError(f"known_good has {K.shape[1]} features, Z has {Z.shape[1]}")
            A = np.vstack([Z, K])
            mask = np.r_[np.zeros(len(Z), bool), np.ones(len(K), bool)]
        else:
            mask = np.asarray(good)
            if mask.dtype != bool or mask.shape != (len(Z),):
                raise InputError(f"good must be a boolean mask of shape ({len(Z)},); got {mask.dtype} {mask.shape}")
            A = Z
        if np.ptp(A, axis=0).max() == 0:
            raise InputError("all latent vectors are identical (a collapsed encoder, e.g. dead ReLUs in the "
                             "latent layer); t-SNE cannot embed them -- retrain or use more latent channels")
        perp = min(float(self.perplexity), (len(A) - 1) / 3.0)
        if self.method not in ("auto", "exact", "barnes_hut"):
            raise InputError(f"method must be 'auto', 'exact' or 'barnes_hut'; got {self.method!r}")
        method = self.method
        if method == "auto":
            method = "exact" if len(A) <= self.EXACT_MAX or self.n_components >= 4 else "barnes_hut"
        tsne = TSNE(n_components=self.n_components, perplexity=perp, init="pca", random_state=self.seed,
                    max_iter=int(self.max_iter), method=method)
        with _one_thread():
            E = tsne.fit_transform(A)
        labels, self.centre_, self.r_lim_, d = radius_rule(E, mask, self.reference)
        self.embedding_, self.distances_, self.labels_ = E[:len(Z)], d[:len(Z)], labels[:len(Z)]
        self.known_embedding_ = E[len(Z):] if known_good is not None else None
        self.offset_ = -self.r_lim_
        self._fitted_on = Z
        return self

    def _same(self, Z):
        self._check_fitted()
        Z = np.asarray(Z, dtype=float)
        if Z.shape != self._fitted_on.shape or not np.array_equal(Z, self._fitted_on):
            raise InputError("the t-SNE radius rule is transductive: t-SNE embeds a fixed set of points and has "
                             "no mapping for a new one, so it can only label the points it was fitted on. "
                             "Refit with the new parts included, or use an inductive detector "
                             "(AutoencoderDetector, ReconstructionDetector, LatentDistanceDetector)")

    def fit_predict(self, Z, y=None, good=None, known_good=None):
        """:meth:`fit`, then :meth:`predict` of ``Z``: -1 beyond ``r_lim_`` (defective), 1 within."""
        return self.fit(Z, y, good, known_good).predict(Z)

    def score_samples(self, Z):
        """Minus the distance of each fitted point to the good cluster's centre (``-distances_``, t-SNE units)."""
        self._same(Z)
        return -self.distances_.copy()


def _one_thread():
    """BLAS / OpenMP on one thread (threadpoolctl).

    t-SNE of 488 points took 3.2 s of CPU with two threads, 2.5 s with one.
    """
    try:
        from threadpoolctl import threadpool_limits  # lazy: threadpoolctl (comes with scikit-learn, ml extra)
    except ImportError:  # pragma: no cover - scikit-learn depends on it
        return contextlib.nullcontext()
    return threadpool_limits(1)
