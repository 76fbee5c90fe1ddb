"""Precision, recall, F1 and the confusion matrix ([ParallelScara] Figs 17 and 24), written out with numpy.

Tested equal to scikit-learn's ``precision_score``, ``recall_score``, ``f1_score`` and
``confusion_matrix`` (including the zero-division convention: 0.0). Labels must be 1-D, of one
non-empty length (else :class:`~labkit.errors.InputError`).

Which class is "positive" matters. Labels are 0 = good, 1 = defective. For the CNN either
reading is natural; for the autoencoder's radius rule ([ParallelScara]: P = 1.00, R = 0.96) only
``pos_label=0`` (good) fits: r_lim is the *mean* distance of the good points to their centre,
so unless all are equally far some good point lies beyond r_lim and is flagged defective --
with "defective" as the positive class precision 1.00 is then out of reach. With "good"
positive, P = 1.00 says no defective part fell inside r_lim and R = 0.96 that 4 % of the good
ones fell outside (lab 09 works this through).
"""

import numpy as np

from labkit.errors import InputError

__all__ = ["confusion_matrix", "precision_recall_f1", "classification_report", "plot_confusion_matrix"]


def _check(y_true, y_pred):
    t, p = np.asarray(y_true), np.asarray(y_pred)
    if t.ndim != 1 or t.shape != p.shape:
        raise InputError(f"y_true and y_pred must be 1-D and the same length; got shapes {t.shape} and {p.shape}")
    if t.size == 0:
        raise InputError("y_true and y_pred are empty; nothing to score")
    return t, p


def confusion_matrix(y_true, y_pred, labels=(0, 1)):
    """C[i, j] = number of samples of true class ``labels[i]`` predicted as ``labels[j]`` (sklearn's layout).

    Parameters
    ----------
    y_true, y_pred : array_like, shape (N,)
        True and predicted labels (0 good, 1 defective).
    labels : sequence
        The classes, in the order of the rows and columns.

    Returns
    -------
    C : ndarray of int64, shape (len(labels), len(labels))

    Examples
    --------
    >>> from labkit.learn import confusion_matrix
    >>> confusion_matrix([0, 0, 0, 0, 1, 1], [0, 0, 1, 1, 1, 1])    # two good parts rejected
    array([[2, 2],
           [0, 2]])
    """
    t, p = _check(y_true, y_pred)
    labels = list(labels)
    C = np.zeros((len(labels), len(labels)), dtype=np.int64)
    for i, a in enumerate(labels):
        for j, b in enumerate(labels):
            C[i, j] = np.count_nonzero((t == a) & (p == b))
    return C


def precision_recall_f1(y_true, y_pred, pos_label=1):
    """(precision, recall, F1) of class ``pos_label``: TP / (TP + FP), TP / (TP + FN), 2PR / (P + R).

    Parameters
    ----------
    y_true, y_pred : array_like, shape (N,)
        True and predicted labels (0 good, 1 defective).
    pos_label : int
        The class counted as positive: 1 (defective) or 0 (good, the reading of the paper's
        radius rule; see the module notes).

    Returns
    -------
    precision, recall, f1 : float

    Examples
    --------
    Two good parts rejected: every defect caught (recall 1), half the rejects wrong (precision 0.5).

    >>> from labkit.learn import precision_recall_f1
    >>> y_true, y_pred = [0, 0, 0, 0, 1, 1], [0, 0, 1, 1, 1, 1]
    >>> [round(v, 3) for v in precision_recall_f1(y_true, y_pred)]
    [0.5, 1.0, 0.667]
    >>> [round(v, 3) for v in precision_recall_f1(y_true, y_pred, pos_label=0)]   # "good" positive
    [1.0, 0.5, 0.667]
    """
    t, p = _check(y_true, y_pred)
    tp = np.count_nonzero((p == pos_label) & (t == pos_label))
    fp = np.count_nonzero((p == pos_label) & (t != pos_label))
    fn = np.count_nonzero((p != pos_label) & (t == pos_label))
    prec = tp / (tp + fp) if tp + fp else 0.0
    rec = tp / (tp + fn) if tp + fn else 0.0
    f1 = 2 * tp / (2 * tp + fp + fn) if tp + fp + fn else 0.0
    return float(prec), float(rec), float(f1)


def classification_report(y_true, y_pred, names=("good", "defective")):
    """Per class precision, recall, F1 and support, the accuracy and the confusion matrix.

    Parameters
    ----------
    y_true, y_pred : array_like, shape (N,)
        True and predicted labels; label ``c`` is class ``names[c]``.
    names : sequence of str
        In label order.

    Returns
    -------
    dict
        ``{name: {"precision", "recall", "f1", "support"}}`` for each class (that class
        positive), ``"accuracy"`` (float) and ``"confusion"`` (:func:`confusion_matrix`).

    Examples
    --------
    >>> from labkit.learn import classification_report
    >>> r = classification_report([0, 0, 0, 0, 1, 1], [0, 0, 1, 1, 1, 1])
    >>> r["good"]                                           # f1 = 2 p r / (p + r) = 2/3
    {'precision': 1.0, 'recall': 0.5, 'f1': 0.666..., 'support': 4}
    >>> round(r["accuracy"], 3), r["confusion"].tolist()
    (0.667, [[2, 2], [0, 2]])
    """
    t, p = _check(y_true, y_pred)
    out = {}
    for c, name in enumerate(names):
        pr, rc, f = precision_recall_f1(t, p, pos_label=c)
        out[name] = {"precision": pr, "recall": rc, "f1": f, "support": int(np.count_nonzero(t == c))}
    out["accuracy"] = float(np.mean(t == p))
    out["confusion"] = confusion_matrix(t, p, labels=range(len(names)))
    return out


def plot_confusion_matrix(C, names=("good", "defective"), ax=None, title="confusion matrix"):
    """Draw a confusion matrix (counts and row percentages), [ParallelScara] Fig 17 style.

    Parameters
    ----------
    C : array_like, shape (K, K)
        Counts, rows true and columns predicted classes (:func:`confusion_matrix`).
    names : sequence of str
        The K class names.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new 3.6 x 3.2 inch figure when None.
    title : str
        The axes' title.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> from labkit.learn import confusion_matrix, plot_confusion_matrix
    >>> ax = plot_confusion_matrix(confusion_matrix([0, 0, 0, 0, 1, 1], [0, 0, 1, 1, 1, 1]))
    >>> [t.get_text().split() for t in ax.texts]          # count and row percentage per cell
    [['2', '50.0%'], ['2', '50.0%'], ['0', '0.0%'], ['2', '100.0%']]
    """
    import matplotlib.pyplot as plt  # lazy: matplotlib (viz extra)

    C = np.asarray(C)
    if C.ndim != 2 or C.shape[0] != C.shape[1] or C.shape[0] != len(names):
        raise InputError(f"C must be a square {len(names)}x{len(names)} matrix; got shape {C.shape}")
    if ax is None:
        _, ax = plt.subplots(figsize=(3.6, 3.2))
    ax.imshow(C, cmap="Blues")
    rows = C.sum(axis=1, keepdims=True)
    for i in range(C.shape[0]):
        for j in range(C.shape[1]):
            pct = 100 * C[i, j] / rows[i, 0] if rows[i, 0] else 0
            ax.text(j, i, f"{C[i, j]}\n{pct:.1f}%", ha="center", va="center",
                    color="white" if C[i, j] > C.max() / 2 else "black")
    ax.set_xticks(range(len(names)), names)
    ax.set_yticks(range(len(names)), names)
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    ax.set_title(title)
    return ax
