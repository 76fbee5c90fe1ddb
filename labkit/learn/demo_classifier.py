"""The sorting demo's classifier: the small Fig 16 CNN of [ParallelScara] for the worktable's defects.

:data:`SHIPPED_MODEL` is the one labkit ships (``labkit/learn/data/defect_cnn.onnx``, made by
``tools/train_shipped_model.py``), run through OpenCV's dnn on the Pi: Fig 16's two convolution
blocks strengthened by :data:`SHIPPED_PARAMS` (8 and 16 filters where the on-the-fly default has
4 and 8, batch norm, a third convolution and global max pooling instead of the dense layer, a
cosine schedule), trained on 600 + 600 parts. :func:`train_demo_classifier` trains the
plain Fig 16 network on the fly (seeded, needs torch; ``params=SHIPPED_PARAMS`` for the shipped
one). The sorting cell that uses it is :mod:`labkit.cells.sorting`.

It is trained for a real camera: defects from severity 0.15 up, every crop through another
camera of :data:`~labkit.learn.CAMERA_RANGES` (gamma, gain, white balance, blur, noise, scale),
and the network's input normalised per image (``DefectCNN(normalise="log")``); the sidecar
carries the tone of its good parts on the renderer's own camera (``tone_reference``), which the
sorting cell's camera calibration matches (:func:`labkit.cells.calibrate_tone`), and the decision
threshold chosen on its validation split (``threshold``: at most :data:`FALSE_ALARM` of the good
crops flagged). The shifted
suite scores it on :data:`DEMO_PARTS` (``shifted_suite(data=DEMO_PARTS)``).
"""

from pathlib import Path

from labkit.learn.camera import CAMERA_RANGES

__all__ = ["DEMO_DATA", "DEMO_PARTS", "FALSE_ALARM", "SHIPPED_MODEL", "SHIPPED_PARAMS", "train_demo_classifier"]

#: the packaged demo classifier (tools/train_shipped_model.py writes it and its .json sidecar)
SHIPPED_MODEL = Path(__file__).resolve().parent / "data" / "defect_cnn.onnx"

#: the demo's parts: the worktable's own defects (the vision renderer's) and gloss
DEMO_PARTS = dict(defects=("spot", "scratch", "stain"), gloss=(0.3, 0.8), style="worktable")
#: the demo classifier's training data: those parts, defects from severity 0.15, under random cameras
DEMO_DATA = dict(DEMO_PARTS, severity=(0.15, 1.0), camera=CAMERA_RANGES)
#: its decision threshold: at most this fraction of the validation split's good crops flagged
#: (:func:`~labkit.learn.false_alarm_threshold`; the sidecar's ``threshold``)
FALSE_ALARM = 0.025
#: the shipped model's network and schedule beyond :func:`train_demo_classifier`'s defaults: Fig 16's
#: filters, batch norm, a third convolution and global max pooling instead of the dense layer, a cosine
#: schedule at its floor from epoch 32 (early stopping then sees the plateau; a gain under 0.001 nats is none)
SHIPPED_PARAMS = {"filters": (8, 16), "head": "max", "batchnorm": True, "schedule": "cosine", "decay_epochs": 32,
                  "min_delta": 1e-3, "min_epochs": 30}


def train_demo_classifier(seed=0, n_parts=100, epochs=12, progress=None, return_data=False, threads=1, params=None):
    """A small Fig 16 CNN for the worktable's defects (spot, scratch, stain), seeded; a few seconds on 2 cores.

    Trains on ``n_parts`` good + ``n_parts`` defective rendered crops (:data:`DEMO_DATA`, data
    seed ``seed + 1000``), each in 4 rotations, with a grouped 80/20 validation split for early
    stopping; ``tone_reference_`` is set from good parts on the renderer's own camera
    (:func:`labkit.learn.lab_cnn.tone_reference`), and ``threshold_`` so that at most
    :data:`FALSE_ALARM` of the validation split's good crops are called defective. Returns the
    fitted :class:`DefectCNN` (and
    ``(train, val)`` with ``return_data``). :class:`DefectCNN`'s defaults otherwise (the input
    normalised per image, mirrors and shifts of each batch, patience 8), on one torch thread
    (labkit's default: the shipped model was trained so, and another thread count sums in
    another order, so ``tools/train_shipped_model.py --check`` could no longer confirm the file).

    Parameters
    ----------
    seed : int
        Seeds the data (``seed + 1000``), the split and the network.
    n_parts : int
        Good parts and defective parts rendered, each.
    epochs : int
        Most epochs to train (early stopping may end sooner).
    progress : bool or callable, optional
        The progress bar of :class:`DefectCNN` (None: shown in a notebook only).
    return_data : bool
        Also return the ``(train, val)`` :class:`~labkit.learn.PartsDataset` pair.
    threads : int
        torch intra-op threads (1: how the shipped model was trained).
    params : dict, optional
        More :class:`DefectCNN` parameters, ``filters`` included (default (4, 8)); the shipped model:
        :data:`SHIPPED_PARAMS`.

    Returns
    -------
    DefectCNN or (DefectCNN, (PartsDataset, PartsDataset))
        The fitted network (with the data when ``return_data``).

    Examples
    --------
    >>> from labkit.learn import train_demo_classifier
    >>> cnn, (train, val) = train_demo_classifier(seed=0, n_parts=8, epochs=1, progress=False, return_data=True)
    >>> cnn.predict_proba(val.images).shape[1], len(train) + len(val) == 4 * 16
    (2, True)
    """
    # lazy: the sorting cell (on the Pi too) imports this module for SHIPPED_MODEL alone; training needs torch
    from labkit.learn.cnn import DefectCNN, capped_params
    from labkit.learn.data import make_parts_dataset, split_dataset
    from labkit.learn.lab_cnn import tone_reference

    ds = make_parts_dataset(n_parts, n_parts, seed=seed + 1000, progress_bar=False, **DEMO_DATA)
    tr, va, _ = split_dataset(ds, (0.8, 0.2, 0.0), seed=seed)
    kw = capped_params({"filters": (4, 8), **(params or {})}, epochs)     # params may set the filters too
    cnn = DefectCNN(seed=seed, progress=progress, threads=threads, false_alarm=FALSE_ALARM,
                    **kw).fit(tr.images, tr.labels, validation_data=(va.images, va.labels))
    cnn.tone_reference_ = tone_reference({**DEMO_DATA, "seed": seed + 1000})
    return (cnn, (tr, va)) if return_data else cnn
