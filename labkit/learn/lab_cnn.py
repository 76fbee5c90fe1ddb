"""The lab CNN that ships with labkit: [ParallelScara]'s Fig 16 network, strengthened and trained for a real camera.

:data:`SHIPPED_CNN` (``labkit/learn/data/cnn.npz``) is :class:`~labkit.learn.DefectCNN` with
:data:`LAB_CNN_PARAMS`: Fig 16's two convolution blocks with batch normalisation, then a third
convolution and global max pooling instead of the dense layer (the dense layer of Fig 16 must
learn every position of a defect separately; trained under random cameras it missed about one
clearly visible defect in ten), a cosine learning-rate schedule that reaches its floor at
epoch 32 of at most 60 (early stopping then sees the plateau: 8 epochs without a gain of 0.001
nats end the training; five seeds stopped after 36-53 epochs), and a decision threshold
chosen on the validation split (at most 2.5 % of its good images flagged, ``threshold_``;
``predict_proba`` is the network's softmax). Trained on twice
the paper's data, drawn under labkit's camera randomisation (:data:`LAB_CNN_DATA`: 614 + 614
parts x 4 rotations, defects from severity 0.1 up, every image through another camera of
:data:`~labkit.learn.CAMERA_RANGES`; trained on the paper's 307 + 307, the same network missed
7-12 % of the shifted suite's clearly visible defects, on 614 + 614 0.7-6 %), grouped 60/20/20
split. Tutorial 08 trains a short Fig 16 network and compares it with this one on the shifted
suite (:func:`~labkit.learn.shifted_suite`), as tutorial 09 compares with the shipped
autoencoder; lab 08 scores it. Made by::

    python -m labkit.learn.lab_cnn            # retrain, write the file (needs torch)
    python -m labkit.learn.lab_cnn --check    # retrain in memory, compare with the shipped file

``info_["seeds"]`` holds what ``benchmarks/learn.py --shifts`` measured for five training
seeds (the same training, seeds 0-4), so a notebook can show the spread over seeds without
training five networks.
"""

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from labkit.errors import InputError
from labkit.learn._common import DEFAULT_THREADS
from labkit.learn.camera import CAMERA_RANGES, tone_quantiles
from labkit.learn.cnn import DefectCNN, capped_params
from labkit.learn.data import make_parts_dataset, split_dataset
from labkit.learn.evaluation import false_alarm_threshold
from labkit.learn.pretrained import check_or_save, data_fingerprint, load_model, save_model

__all__ = ["SHIPPED_CNN", "LAB_CNN_DATA", "LAB_CNN_PARAMS", "pretrained_cnn", "train_lab_cnn", "lab_cnn_data", "tone_reference"]

#: the packaged lab CNN (``python -m labkit.learn.lab_cnn`` writes it)
SHIPPED_CNN = Path(__file__).resolve().parent / "data" / "cnn.npz"

#: its data: ``make_parts_dataset(**LAB_CNN_DATA)``, then ``split_dataset(ds, seed=0)``
LAB_CNN_DATA = {"n_good": 614, "n_defective": 614, "seed": 0, "severity": (0.1, 1.0), "camera": CAMERA_RANGES}
#: its network and training: :class:`~labkit.learn.DefectCNN` with these (the rest its defaults)
LAB_CNN_PARAMS = {"head": "max", "batchnorm": True, "schedule": "cosine", "max_epochs": 60, "decay_epochs": 32,
                  "min_delta": 1e-3, "min_epochs": 30, "false_alarm": 0.025}


def tone_reference(data=None, n_parts=60):
    """:func:`~labkit.learn.tone_quantiles` of good parts of ``data``'s style on the renderer's own camera.

    What :class:`~labkit.learn.ToneCalibration` matches a new camera to: fresh good parts (data
    seed + 1) drawn as the training's are, without the camera randomisation.

    Parameters
    ----------
    data : dict, optional
        Keyword arguments of :func:`~labkit.learn.make_parts_dataset` (default :data:`LAB_CNN_DATA`);
        only the parts' style (``style``, ``gloss``, ``kinds``, ``size_px``) and ``seed`` are used.
    n_parts : int
        Good parts rendered.

    Returns
    -------
    ndarray, shape (3, 14)
        The reference quantiles.

    Examples
    --------
    >>> from labkit.learn.lab_cnn import tone_reference
    >>> tone_reference(n_parts=4).shape
    (3, 14)
    """
    data = dict(LAB_CNN_DATA if data is None else data)
    keep = {k: data[k] for k in ("style", "gloss", "kinds", "size_px") if k in data}
    good = make_parts_dataset(int(n_parts), 0, rotations=None, seed=int(data.get("seed", 0)) + 1,
                              progress_bar=False, **keep)
    return tone_quantiles(good.images)


def lab_cnn_data(data=None):
    """(train, val, test) of :data:`LAB_CNN_DATA` (or ``data``): the grouped 60/20/20 split, seed 0.

    Parameters
    ----------
    data : dict, optional
        Keyword arguments of :func:`~labkit.learn.make_parts_dataset`; default :data:`LAB_CNN_DATA`.

    Returns
    -------
    train, val, test : PartsDataset
        The split.

    Examples
    --------
    >>> from labkit.learn import LAB_CNN_DATA, lab_cnn_data
    >>> train, val, test = lab_cnn_data({**LAB_CNN_DATA, "n_good": 10, "n_defective": 10})
    >>> train, test
    (PartsDataset(48 images 90x90, 24 good / 24 defective, 12 parts), PartsDataset(16 images 90x90, 8 good / 8 defective, 4 parts))
    """
    ds = make_parts_dataset(**{"progress_bar": False, **(LAB_CNN_DATA if data is None else data)})
    return split_dataset(ds, seed=0)


def train_lab_cnn(seed=0, progress=None, data=None, threads=DEFAULT_THREADS, splits=None, max_epochs=None):
    """The training behind :data:`SHIPPED_CNN`: ``DefectCNN(seed=seed, **LAB_CNN_PARAMS)`` on :func:`lab_cnn_data`.

    Early-stopped on the validation split; ``tone_reference_`` set from :func:`tone_reference`.
    Minutes on one core.

    Parameters
    ----------
    seed : int
        The network's seed (the data stay those of :data:`LAB_CNN_DATA`).
    progress : bool or None
        Progress bar over the epochs.
    data : dict, optional
        Keyword arguments of :func:`~labkit.learn.make_parts_dataset`; default :data:`LAB_CNN_DATA`.
    threads : int
        torch threads.
    splits : (PartsDataset, PartsDataset, PartsDataset), optional
        :func:`lab_cnn_data`'s answer, when it is already at hand (several seeds on one data set).
    max_epochs : int, optional
        Overrides :class:`~labkit.learn.DefectCNN`'s cap on the epochs, and the schedule's ``decay_epochs`` where
        that is later (for a quick look only).

    Returns
    -------
    cnn : DefectCNN
        Fitted; ``info_`` records the data and the call.
    splits : (PartsDataset, PartsDataset, PartsDataset)
        ``(train, val, test)``.

    Examples
    --------
    >>> from labkit.learn import LAB_CNN_DATA, train_lab_cnn
    >>> cnn, (train, val, test) = train_lab_cnn(data={**LAB_CNN_DATA, "n_good": 10, "n_defective": 10}, max_epochs=1,
    ...                                         progress=False)
    >>> cnn.info_["made_by"], cnn.tone_reference_.shape
    ('labkit.learn.lab_cnn.train_lab_cnn(seed=0)', (3, 14))
    """
    data = dict(LAB_CNN_DATA if data is None else data)
    tr, va, te = lab_cnn_data(data) if splits is None else splits
    params = dict(LAB_CNN_PARAMS)
    if max_epochs is not None:
        params = capped_params(params, max_epochs)
    cnn = DefectCNN(seed=seed, progress=progress, threads=threads, **params).fit(
        tr.images, tr.labels, validation_data=(va.images, va.labels))
    cnn.tone_reference_ = tone_reference(data)
    cnn.info_ = {"data": {"make_parts_dataset": _jsonable(data), "split_dataset": {"seed": 0},
                          "n_train": len(tr), "n_val": len(va), "n_test": len(te),
                          "train_fingerprint": data_fingerprint(tr.images)},
                 "made_by": f"labkit.learn.lab_cnn.train_lab_cnn(seed={seed})"}
    return cnn, (tr, va, te)


def _jsonable(d):
    if isinstance(d, dict):
        return {k: _jsonable(v) for k, v in d.items()}
    if isinstance(d, (tuple, list)):
        return [_jsonable(v) for v in d]
    return d


def pretrained_cnn(progress=None):
    """The shipped lab CNN (:data:`SHIPPED_CNN`): :data:`LAB_CNN_PARAMS` trained under camera randomisation.

    Parameters
    ----------
    progress : bool or None
        The model's ``progress`` parameter (if it is trained again).

    Returns
    -------
    DefectCNN
        Fitted, in eval mode; ``info_["data"]`` names its training data, ``info_["seeds"]``
        the five-seed measurements of ``benchmarks/learn.py --shifts``.

    Raises
    ------
    InputError
        If the shipped file is missing.

    Examples
    --------
    >>> from labkit.learn import apply_camera, make_parts_dataset, pretrained_cnn
    >>> cnn = pretrained_cnn()
    >>> cnn.info_["data"]["n_train"], cnn.tone_reference_.shape
    (2960, (3, 14))
    >>> X = make_parts_dataset(10, 10, rotations=None, seed=5, progress_bar=False).images
    >>> same = cnn.predict(X) == cnn.predict(apply_camera(X, gamma=0.7, gain=1.2))   # a brighter camera
    >>> bool(same.mean() >= 0.9)
    True
    """
    if not SHIPPED_CNN.is_file():
        raise InputError(f"the shipped lab CNN {SHIPPED_CNN} is missing; run python -m labkit.learn.lab_cnn "
                         "(needs torch) to train it again")
    return load_model(SHIPPED_CNN, progress=progress)


def _main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m labkit.learn.lab_cnn", description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="retrain in memory and compare with the shipped file")
    ap.add_argument("--out", default=str(SHIPPED_CNN))
    ap.add_argument("--threshold-only", action="store_true", help="no training: choose the file's decision threshold "
                    "on its own validation split (what fit does with false_alarm) and store it in the file")
    ap.add_argument("--seeds-from", metavar="JSON", help="only store these five-seed results (benchmarks/learn.py "
                    "--shifts --json) in the shipped file's info_['seeds'], without training")
    a = ap.parse_args(argv)
    if a.threshold_only:
        shipped = load_model(a.out)
        tr, va, _ = lab_cnn_data()
        if shipped.info_.get("data", {}).get("train_fingerprint") != data_fingerprint(tr.images):
            raise InputError(f"{a.out} was not trained on lab_cnn_data()'s training split, so its validation split "
                             "is unknown here; train it again instead")
        p_good = shipped.predict_proba(va.images[va.labels == 0])[:, 1]
        shipped.threshold_ = false_alarm_threshold(p_good, LAB_CNN_PARAMS["false_alarm"])
        shipped.set_params(false_alarm=LAB_CNN_PARAMS["false_alarm"])
        save_model(shipped, a.out, **shipped.info_)
        print(f"{a.out}: threshold {shipped.threshold_:.4f} ({np.mean(p_good > shipped.threshold_):.1%} of the "
              f"{len(p_good)} good validation images above it)")
        return 0
    if a.seeds_from:
        shipped = load_model(a.out)
        shipped.info_["seeds"] = json.loads(Path(a.seeds_from).read_text())
        save_model(shipped, a.out, **shipped.info_)
        print(f"{a.out}: {len(shipped.info_['seeds'])} seeds' results stored")
        return 0
    t0 = time.perf_counter()
    cnn, (tr, va, te) = train_lab_cnn(progress=False)
    secs = time.perf_counter() - t0
    best = cnn.history_[cnn.best_epoch_ - 1]
    acc = float(np.mean(cnn.predict(te.images) == te.labels))
    print(f"trained on {len(tr)} / validated on {len(va)} images: {len(cnn.history_)} epochs (best {cnn.best_epoch_}, "
          f"validation loss {best['val_loss']:.4f}), {secs:.0f} s; test accuracy {acc:.3f}")
    return check_or_save(cnn, a.out, a.check, lambda m: m.predict_proba(te.images), "p")


if __name__ == "__main__":
    sys.exit(_main())
