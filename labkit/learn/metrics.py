"""Precision, recall, F1 and the confusion matrix ([ParallelScara] Figs 17 and 24), written out with numpy.

Tested equal to scikit-learn's ``precision_score``, ``recall_score``, ``f1_score`` and
``confusion_matrix`` (including the zero-division convention: 0.0).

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
    """C[i, j] = number of samples of true class ``labels[i]`` predicted as ``labels[j]`` (sklearn's layout)."""
    t, p = _check(y_true, y_pred)
    labels = list(labels)
    C = np.zeros((len(labels), len(labels)), dtype=np.int64)
    for i, a in enumerate(labels):
        for j, b in enumerate(labels):
            C[i, j] = np.count_nonzero((t == a) & (p == b))
    return C


def precision_recall_f1(y_true, y_pred, pos_label=1):
    """(precision, recall, F1) of class ``pos_label``.

    precision = TP / (TP + FP), recall = TP / (TP + FN), F1 = 2PR / (P + R); 0.0 where a
    denominator is 0 (scikit-learn's ``zero_division=0``).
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
    """Dict: per class precision/recall/F1/support, accuracy and the confusion matrix."""
    t, p = _check(y_true, y_pred)
    out = {}
    for c, name in enumerate(names):
        pr, rc, f = precision_recall_f1(t, p, pos_label=c)
        out[name] = {"precision": pr, "recall": rc, "f1": f, "support": int(np.count_nonzero(t == c))}
    out["accuracy"] = float(np.mean(t == p))
    out["confusion"] = confusion_matrix(t, p, labels=range(len(names)))
    return out


def plot_confusion_matrix(C, names=("good", "defective"), ax=None, title="confusion matrix"):
    """Draw a confusion matrix (counts and row percentages), [ParallelScara] Fig 17 style. Returns the axes."""
    import matplotlib.pyplot as plt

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
