"""The estimator base every labkit learner shares, in scikit-learn's shape, and the outlier detectors' mixin.

On the base floor so that ``learn``, ``skills`` and ``motion``, which may not import each other, share it.

:class:`Estimator` gives ``get_params``/``set_params`` (the ``__init__`` arguments, read back as
scikit-learn's ``BaseEstimator`` does, so ``sklearn.base.clone`` and grid searches work), a
``repr`` of the parameters that differ from their defaults, and one fitted check. A learner's
``__init__`` only stores its arguments under their own names; ``fit`` sets the attributes that
end in ``_``.

:class:`OutlierMixin` is scikit-learn's outlier-detector contract: ``score_samples`` is higher
for a more normal sample, ``decision_function = score_samples - offset_`` is negative for an
outlier, ``predict`` returns -1 (outlier) or 1 (inlier). :meth:`OutlierMixin.is_defective` is
the labs' reading of the same decision: True where a part goes to the defective tray, so
``is_defective(X).astype(int)`` compares with the datasets' labels (1 = defective).

No torch and no scikit-learn here: the sorting robot's runtime loads learners without either.
"""

import inspect

import numpy as np

from labkit.errors import InputError

__all__ = ["Estimator", "OutlierMixin"]


class Estimator:
    """Parameters from ``__init__``, ``get_params``/``set_params``, a ``repr`` and one fitted check.

    Examples
    --------
    >>> from labkit._estimator import Estimator
    >>> class Scale(Estimator):
    ...     def __init__(self, factor=2.0, offset=0.0):
    ...         self.factor, self.offset = factor, offset
    ...     def fit(self, X, y=None):
    ...         self.n_features_in_ = len(X[0])
    ...         return self
    >>> Scale(factor=3.0)
    Scale(factor=3.0)
    >>> Scale().set_params(offset=1.0).get_params()
    {'factor': 2.0, 'offset': 1.0}
    >>> Scale()._check_fitted()
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: this Scale is not fitted yet; call fit first
    """

    @classmethod
    def _param_names(cls):
        sig = inspect.signature(cls.__init__)
        return [p.name for p in sig.parameters.values() if p.name != "self" and p.kind is p.POSITIONAL_OR_KEYWORD]

    def get_params(self, deep=True):
        """The constructor's arguments by name; ``deep`` is ignored (no learner nests tuned estimators)."""
        return {k: getattr(self, k) for k in self._param_names()}

    def set_params(self, **params):
        """Set constructor arguments by name (only names :meth:`get_params` lists; refit afterwards); returns self."""
        allowed = self._param_names()
        bad = [k for k in params if k not in allowed]
        if bad:
            raise InputError(f"{type(self).__name__} has no parameter {', '.join(map(repr, bad))}; "
                             f"allowed: {', '.join(allowed)}")
        for k, v in params.items():
            setattr(self, k, v)
        return self

    def __repr__(self):
        defaults = {p.name: p.default for p in inspect.signature(type(self).__init__).parameters.values()}
        changed = []
        for k, v in self.get_params().items():
            d = defaults.get(k, inspect.Parameter.empty)
            try:
                same = d is not inspect.Parameter.empty and bool(np.all(v == d)) and type(v) is type(d)
            except (TypeError, ValueError):
                same = False
            if not same:
                r = repr(v)
                changed.append(f"{k}={r if len(r) <= 40 else type(v).__name__ + '(...)'}")
        return f"{type(self).__name__}({', '.join(changed)})"

    def _fitted_attributes(self):
        return [k for k in vars(self) if k.endswith("_") and not k.startswith("_")]

    #: how the "not fitted" message tells the user to fit this learner
    _fit_call = "fit"

    def _check_fitted(self):
        """Raise InputError unless ``fit`` has run (some attribute ending in ``_`` exists, as scikit-learn checks)."""
        if not self._fitted_attributes():
            raise InputError(f"this {type(self).__name__} is not fitted yet; call {self._fit_call} first")


class OutlierMixin:
    """scikit-learn's outlier contract on a detector's ``score_samples`` and the ``offset_`` its ``fit`` sets.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit._estimator import Estimator, OutlierMixin
    >>> class Band(OutlierMixin, Estimator):
    ...     def __init__(self, width=1.0):
    ...         self.width = width
    ...     def fit(self, X, y=None):
    ...         self.offset_ = -self.width
    ...         return self
    ...     def score_samples(self, X):
    ...         return -np.abs(np.asarray(X, dtype=float))
    >>> det = Band().fit([0.0])
    >>> det.predict([0.5, 2.0]), det.is_defective([0.5, 2.0]), det.decision_function([0.5, 2.0])
    (array([ 1, -1]), array([False,  True]), array([ 0.5, -1. ]))
    """

    def decision_function(self, X):
        """``score_samples(X) - offset_``, shape (n,), in the score's units: negative for an outlier."""
        self._check_fitted()
        return np.asarray(self.score_samples(X), dtype=float) - self.offset_

    def predict(self, X):
        """-1 (outlier) where :meth:`decision_function` is negative, else 1: int64, shape (n,)."""
        return np.where(self.decision_function(X) < 0, -1, 1).astype(np.int64)

    def is_defective(self, X):
        """``predict(X) == -1``: the labs' labels (1 = defective) as booleans, shape (n,)."""
        return self.decision_function(X) < 0
