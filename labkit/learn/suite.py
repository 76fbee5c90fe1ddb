"""The fixed shifted test suite: fresh parts under each camera shift, low severities and a held-out defect.

:func:`shifted_suite` renders, from a seed used nowhere else in labkit (:data:`SUITE_SEED`),
150 good + 150 defective parts (one image each) and shows the *same* parts under each shift of
:data:`labkit.learn.SHIFTS` (none, gamma 0.7 / 1.4, gain 0.8 / 1.2, Gaussian blur 1 px, noise
10/255, scale x0.83 / x1.2), plus two sets that change the parts instead of the camera: low
severity (defects at 0.1-0.3 of their full strength) and a held-out defect kind no classifier
was trained on (:data:`labkit.learn.HELD_OUT_DEFECTS`). :func:`evaluate_shifts` scores any
classifier with ``predict_proba`` (or ``predict``) on it: F1 ("defective" positive), the
false-alarm rate (good parts flagged), recall and the ROC AUC. The tests, ``benchmarks/learn.py``
and lab 08 use it as it is.
"""

import numpy as np

from labkit.errors import InputError
from labkit.learn.camera import SHIFTS, apply_camera
from labkit.learn.data import HELD_OUT_DEFECTS, make_parts_dataset
from labkit.learn.evaluation import false_alarm_rate
from labkit.learn.metrics import precision_recall_f1

__all__ = ["SUITE_SEED", "LOW_SEVERITY", "shifted_suite", "evaluate_shifts", "format_shifts"]

#: the suite's data seed: no training, validation or test split of labkit uses it
SUITE_SEED = 2026_26
#: the low-severity set's severity range
LOW_SEVERITY = (0.1, 0.3)

_CACHE = {}


def _auc(y, s):
    """ROC AUC of score ``s`` (higher = more defective) by the rank-sum (Mann-Whitney U), ties shared."""
    y = np.asarray(y)
    pos, neg = s[y == 1], s[y == 0]
    if not len(pos) or not len(neg):
        return float("nan")
    order = np.argsort(np.r_[pos, neg], kind="mergesort")
    ranks = np.empty(len(order))
    vals = np.r_[pos, neg][order]
    # average ranks over ties
    _, start, counts = np.unique(vals, return_index=True, return_counts=True)
    avg = start + (counts + 1) / 2.0
    ranks[order] = np.repeat(avg, counts)
    return float((ranks[:len(pos)].sum() - len(pos) * (len(pos) + 1) / 2) / (len(pos) * len(neg)))


def shifted_suite(n_good=150, n_defective=150, seed=SUITE_SEED, data=None, shifts=None):
    """Fresh parts under every camera shift, at low severity and with a held-out defect kind.

    Parameters
    ----------
    n_good, n_defective : int
        Parts per class (one unrotated image each).
    seed : int
        The data seed (default :data:`SUITE_SEED`, used nowhere else).
    data : dict, optional
        Keyword arguments of :func:`~labkit.learn.make_parts_dataset` that fix the parts
        (``defects``, ``severity``, ``style``, ``gloss``, ``kinds``), e.g. the sorting demo's
        :data:`~labkit.learn.DEMO_DATA`; default: the tutorial's data (all five kinds,
        severity 0.6-1).
    shifts : dict, optional
        Name -> camera settings (:func:`~labkit.learn.apply_camera`'s and ``zoom``); default
        :data:`~labkit.learn.SHIFTS`.

    Returns
    -------
    dict of str to PartsDataset
        One entry per shift (the same parts), then ``"low severity 0.1-0.3"`` and
        ``"held-out: pitting"`` (no camera shift; fresh defective parts beside the same good ones).

    Raises
    ------
    InputError
        If ``data`` names an argument that is not the parts' (``n_good``, ``seed``, ``camera``...).

    Examples
    --------
    >>> from labkit.learn import shifted_suite
    >>> suite = shifted_suite(4, 4)
    >>> list(suite)[:3], len(suite)
    (['none', 'gamma 0.7', 'gamma 1.4'], 11)
    >>> suite["gamma 0.7"]
    PartsDataset(8 images 90x90, 4 good / 4 defective, 8 parts)
    >>> bool(suite["gamma 0.7"].images.mean() > suite["none"].images.mean() + 15)   # brighter
    True
    """
    data = dict(data or {})
    allowed = {"defects", "severity", "style", "gloss", "kinds", "size_px"}
    if set(data) - allowed:
        raise InputError(f"data may only fix the parts ({sorted(allowed)}); got {sorted(set(data) - allowed)}")
    shifts = SHIFTS if shifts is None else shifts
    key = (int(n_good), int(n_defective), int(seed), repr(sorted(data.items())), repr(shifts))
    if key not in _CACHE:
        base = dict(n_good=n_good, n_defective=n_defective, rotations=None, seed=seed, progress_bar=False, **data)
        none = make_parts_dataset(**base)
        out = {}
        for k, (name, cam) in enumerate(shifts.items()):
            cam = dict(cam)
            zoom = cam.pop("zoom", None)
            ds = make_parts_dataset(**base, camera={"zoom": zoom}) if zoom is not None else none.subset(
                np.arange(len(none)))
            if cam:
                ds.images = apply_camera(ds.images, **cam, seed=seed + 1 + k)
            out[name] = ds
        low = make_parts_dataset(**{**base, "severity": LOW_SEVERITY})
        out[f"low severity {LOW_SEVERITY[0]}-{LOW_SEVERITY[1]}"] = low
        held = make_parts_dataset(**{**base, "defects": HELD_OUT_DEFECTS})
        out[f"held-out: {', '.join(HELD_OUT_DEFECTS)}"] = held
        _CACHE.clear()                      # one suite in memory at a time (3300 crops: 80 MB)
        _CACHE[key] = out
    return {k: v.subset(np.arange(len(v))) for k, v in _CACHE[key].items()}


def evaluate_shifts(model, suite, threshold=None, transform=None):
    """F1, false alarms, recall and AUC of ``model`` on each set of the shifted suite.

    Parameters
    ----------
    model : object
        Has ``predict_proba(images)`` (column 1: defective) or ``predict(images)``.
    suite : dict of str to PartsDataset
        :func:`shifted_suite`'s answer.
    threshold : float, optional
        A part is called defective where its defect probability exceeds this; default the
        model's own (``threshold_`` of a :class:`~labkit.learn.DefectCNN`, ``threshold`` of an
        :class:`~labkit.learn.OnnxClassifier`: chosen on its validation split), else 0.5.
    transform : callable, optional
        Applied to each set's images first (e.g. a :class:`~labkit.learn.ToneCalibration`'s ``transform``).

    Returns
    -------
    list of dict
        One per set: ``shift``, ``f1``, ``false_alarm``, ``recall``, ``precision``, ``auc``
        (NaN for a model without ``predict_proba``), ``n``.

    Examples
    --------
    A model that calls every part defective: recall 1, every good part a false alarm.

    >>> import numpy as np
    >>> from labkit.learn import evaluate_shifts, shifted_suite
    >>> class Always:
    ...     def predict(self, X):
    ...         return np.ones(len(X), int)
    >>> row = evaluate_shifts(Always(), shifted_suite(4, 4))[0]
    >>> row["shift"], round(row["f1"], 3), row["false_alarm"], row["recall"]
    ('none', 0.667, 1.0, 1.0)
    """
    if threshold is None:
        threshold = float(getattr(model, "threshold_", getattr(model, "threshold", 0.5)))
    rows = []
    for name, ds in suite.items():
        X = ds.images if transform is None else transform(ds.images)
        if hasattr(model, "predict_proba"):
            score = np.asarray(model.predict_proba(X))[:, 1]
            pred = (score > threshold).astype(int)
            auc = _auc(ds.labels, score)
        else:
            pred, auc = np.asarray(model.predict(X)).astype(int), float("nan")
        P, R, F = precision_recall_f1(ds.labels, pred, 1)
        rows.append({"shift": name, "f1": F, "false_alarm": false_alarm_rate(ds.labels, pred), "recall": R,
                     "precision": P, "auc": auc, "n": len(ds)})
    return rows


def format_shifts(results, targets=True):
    """A plain-text table of :func:`evaluate_shifts` results, one column pair per model.

    Parameters
    ----------
    results : dict of str to list of dict
        Model name -> :func:`evaluate_shifts` rows (the same sets in the same order).
    targets : bool
        Add issue 26's targets (F1 >= 0.95, false alarms <= 5 %; low severity F1 >= 0.8) as a last column.

    Returns
    -------
    str
        The table.

    Examples
    --------
    >>> from labkit.learn.suite import format_shifts
    >>> print(format_shifts({"m": [{"shift": "none", "f1": 0.97, "false_alarm": 0.02}]}))
    set                       m F1  false al.  target
    none                     0.970      2.0 %  F1 >= 0.95, FA <= 5 %
    """
    names = list(results)
    head = f"{'set':<22}" + "".join(f" {n[:12] + ' F1':>7}  {'false al.':>9}" for n in names)
    lines = [head + ("  target" if targets else "")]
    for k, row in enumerate(results[names[0]]):
        s = row["shift"]
        line = f"{s:<22}" + "".join(f" {results[n][k]['f1']:>{max(7, len(n[:12]) + 3)}.3f}  "
                                    f"{100 * results[n][k]['false_alarm']:>7.1f} %" for n in names)
        if targets:
            line += "  " + ("F1 >= 0.8" if s.startswith("low") else "(reported)" if s.startswith("held")
                            else "F1 >= 0.95, FA <= 5 %")
        lines.append(line)
    return "\n".join(lines)
