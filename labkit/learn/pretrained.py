"""Saving and loading trained networks (``.npz``, no pickle), and the autoencoder that ships with labkit.

:func:`save_model` writes a fitted :class:`~labkit.learn.DefectCNN` or
:class:`~labkit.learn.ConvAutoencoder` -- weights, constructor parameters, training history,
the statistics of its training data -- as a compressed numpy archive; :func:`load_model` reads
it back into the same estimator (it needs torch to rebuild the network). An ``.npz`` file
holds arrays and one JSON text, never Python objects, so loading a model cannot run code
(``np.load(..., allow_pickle=False)``), unlike a pickled torch model.

The shipped autoencoder (:data:`SHIPPED_AUTOENCODER`, ``labkit/learn/data/autoencoder.npz``,
about 170 kB) is :class:`~labkit.learn.ConvAutoencoder` with its defaults trained on the good
parts of tutorial 09's data (:data:`AUTOENCODER_DATA`): the full [ParallelScara] protocol, up
to 100 epochs, which takes minutes on a laptop. :func:`pretrained_autoencoder` loads it in a
fraction of a second; :func:`train_shipped_autoencoder` is the training that made it::

    python -m labkit.learn.pretrained            # retrain, write the file (needs torch)
    python -m labkit.learn.pretrained --check    # retrain in memory, compare with the shipped file

What ``--check`` printed for the shipped file (torch 2.13 CPU, one thread, a quiet 2-core machine)::

    trained on 740 good / validated on 244 good images: 100 epochs (best 89, validation MSE 0.0053), 69 s
    max |latent_retrained - latent_shipped| = 0.0e+00; same training images: True

The training is deterministic on the same torch build and thread count; another build or CPU
may differ in the last digits, and after 100 epochs more (tests/test_learn_torch.py checks the
first two epochs of the recorded history instead).
"""

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path

import numpy as np

from labkit.errors import InputError
from labkit.learn._common import require_torch
from labkit.learn._store import FORMAT, save_model  # noqa: F401 - save_model is public here too
from labkit.learn.autoencoder import ConvAutoencoder, build_autoencoder
from labkit.learn.cnn import DefectCNN, build_cnn
from labkit.learn.data import autoencoder_split, make_parts_dataset, split_dataset

__all__ = ["save_model", "load_model", "pretrained_autoencoder", "train_shipped_autoencoder", "data_fingerprint",
           "SHIPPED_AUTOENCODER", "AUTOENCODER_DATA"]

#: the packaged autoencoder (``python -m labkit.learn.pretrained`` writes it)
SHIPPED_AUTOENCODER = Path(__file__).resolve().parent / "data" / "autoencoder.npz"

#: the data it was trained on: tutorial 09's, ``make_parts_dataset(**AUTOENCODER_DATA)``, then
#: ``split_dataset(ds, seed=0)`` and ``autoencoder_split``: 740 good training / 244 good validation images
AUTOENCODER_DATA = {"n_good": 307, "n_defective": 307, "seed": 0}



def data_fingerprint(images):
    """A short SHA-256 of an image batch (shape, dtype and bytes): which images a model was trained on.

    Parameters
    ----------
    images : array_like
        The batch, e.g. (N, 90, 90, 3) uint8.

    Returns
    -------
    str
        16 hex digits.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.learn import data_fingerprint
    >>> X = np.zeros((2, 90, 90, 3), np.uint8)
    >>> data_fingerprint(X)
    '934b5bad446cb6b4'
    >>> Y = X.copy()
    >>> Y[0, 0, 0, 0] = 1                                 # one pixel of one image changed
    >>> data_fingerprint(Y) == data_fingerprint(X), data_fingerprint(X.astype(np.float32)) == data_fingerprint(X)
    (False, False)
    """
    a = np.ascontiguousarray(images)
    h = hashlib.sha256(repr((a.shape, str(a.dtype))).encode())
    h.update(a.tobytes())
    return h.hexdigest()[:16]


def load_model(path, progress=None):
    """The :class:`DefectCNN` or :class:`ConvAutoencoder` saved by :func:`save_model`, fitted, in eval mode.

    Needs torch. ``history_``, ``best_epoch_`` and ``fit_seconds_`` are those of its training,
    ``info_`` what was stored with it.

    Parameters
    ----------
    path : str or path
        A file written by :func:`save_model` (or a model's ``save``).
    progress : bool or None
        The loaded model's ``progress`` parameter (progress bars if it is trained again).

    Returns
    -------
    DefectCNN or ConvAutoencoder

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.learn import load_model
    >>> from labkit.learn.pretrained import SHIPPED_AUTOENCODER
    >>> load_model(SHIPPED_AUTOENCODER, progress=False)          # progress is not saved: the caller's
    ConvAutoencoder(progress=False)
    >>> np.savez("weights.npz", w=np.zeros(3))
    >>> load_model("weights.npz")
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: weights.npz is not a model saved by labkit.learn.save_model: ...
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"no saved model at {path}")
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["__meta__"]))
            state = {k[len("state/"):]: z[k] for k in z.files if k.startswith("state/")}
    except (OSError, ValueError, KeyError) as exc:
        raise InputError(f"{path} is not a model saved by labkit.learn.save_model: {exc}") from exc
    if meta.get("format") != FORMAT:
        raise InputError(f"{path}: unknown model format {meta.get('format')!r} (expected {FORMAT!r})")

    torch = require_torch("loading a saved network")
    params = dict(meta["params"])
    for k in ("filters", "channels"):
        if k in params:
            params[k] = tuple(params[k])
    if meta["kind"] == "ConvAutoencoder":
        model = ConvAutoencoder(**params, progress=progress)
        model.mean_, model.std_ = meta["mean"], meta["std"]
        model.net_, _ = build_autoencoder(model.channels, model.latent_channels, model.mean_, model.std_)
    elif meta["kind"] == "DefectCNN":
        params.setdefault("normalise", None)        # saved before the input normalisation existed
        params.setdefault("batchnorm", False)
        params.setdefault("min_epochs", 0)
        params.setdefault("head", "dense")
        model = DefectCNN(**params, progress=progress)
        model.input_shape_ = tuple(meta["input_shape"])
        mean = state["0.mean"][0].transpose(1, 2, 0)
        model.net_ = build_cnn(mean, model.filters, normalise=model.normalise, batchnorm=model.batchnorm,
                               head=model.head)
        model.classes_ = np.array([0, 1])
        if "tone_reference" in meta:
            model.tone_reference_ = np.asarray(meta["tone_reference"], float)
        model.threshold_ = float(meta.get("threshold", 0.5))      # 0.5: saved before thresholds were chosen
    else:
        raise InputError(f"{path}: unknown model kind {meta['kind']!r}")
    model.net_.load_state_dict({k: torch.from_numpy(np.array(v)) for k, v in state.items()})
    model.net_.eval()
    model.history_ = meta["history"]
    model.best_epoch_ = meta["best_epoch"]
    model.fit_seconds_ = meta["fit_seconds"]
    model.info_ = meta.get("info", {})
    return model


def pretrained_autoencoder(progress=None):
    """The shipped :class:`ConvAutoencoder` ([ParallelScara] Fig 18), trained on tutorial 09's good parts.

    ``info_["data"]`` says which images it was trained on (``train_fingerprint``: compare
    :func:`data_fingerprint` of your ``good_train.images``).

    Parameters
    ----------
    progress : bool or None
        The model's ``progress`` parameter (progress bars if it is trained again).

    Returns
    -------
    ConvAutoencoder
        :data:`SHIPPED_AUTOENCODER`, loaded by :func:`load_model`.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.learn import pretrained_autoencoder, render_sample
    >>> ae = pretrained_autoencoder()
    >>> ae.info_["data"]["n_train"], ae.info_["data"]["make_parts_dataset"]
    (740, {'n_good': 307, 'n_defective': 307, 'seed': 0})
    >>> pair = np.stack([render_sample("disc", None, seed=1), render_sample("disc", "spot", 1.0, seed=1)])
    >>> err = ae.reconstruction_error(pair, reduce="local")
    >>> bool(err[1] > 5 * err[0])                          # the spotted part stands out
    True
    """
    if not SHIPPED_AUTOENCODER.is_file():
        raise InputError(f"the shipped autoencoder {SHIPPED_AUTOENCODER} is missing; "
                         "run python -m labkit.learn.pretrained (needs torch) to train it again")
    return load_model(SHIPPED_AUTOENCODER, progress=progress)


def autoencoder_data(data=None):
    """(good_train, good_val, test) of tutorial 09: :data:`AUTOENCODER_DATA`, grouped split, good parts for training."""
    ds = make_parts_dataset(**(data or AUTOENCODER_DATA), progress_bar=False)
    return autoencoder_split(*split_dataset(ds, seed=0))


def train_shipped_autoencoder(seed=0, progress=None, data=None):
    """The training behind :data:`SHIPPED_AUTOENCODER` (minutes): ``ConvAutoencoder(seed=seed)`` on tutorial 09's data.

    Trained on the good training parts, early-stopped on the good validation parts.

    Parameters
    ----------
    seed : int
        The autoencoder's seed.
    progress : bool or None
        The autoencoder's ``progress``.
    data : dict, optional
        Keyword arguments of :func:`~labkit.learn.make_parts_dataset`; default :data:`AUTOENCODER_DATA`.

    Returns
    -------
    autoencoder : ConvAutoencoder
        Fitted; ``info_`` records the data (parameters, sizes, fingerprints) and the call.
    data : (PartsDataset, PartsDataset, PartsDataset)
        ``(good_train, good_val, test)``.
    """
    good_train, good_val, test = autoencoder_data(data)
    ae = ConvAutoencoder(seed=seed, progress=progress).fit(good_train.images, validation_data=good_val.images)
    ae.info_ = {"data": {"make_parts_dataset": dict(data or AUTOENCODER_DATA), "split_dataset": {"seed": 0},
                         "n_train": len(good_train), "n_val": len(good_val),
                         "train_fingerprint": data_fingerprint(good_train.images),
                         "val_fingerprint": data_fingerprint(good_val.images)},
                "made_by": f"labkit.learn.pretrained.train_shipped_autoencoder(seed={seed})"}
    return ae, (good_train, good_val, test)


def _main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m labkit.learn.pretrained", description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="retrain in memory and compare with the shipped file")
    ap.add_argument("--out", default=str(SHIPPED_AUTOENCODER))
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    ae, (g, v, te) = train_shipped_autoencoder(progress=False)
    secs = time.perf_counter() - t0
    best = ae.history_[ae.best_epoch_ - 1]
    print(f"trained on {len(g)} good / validated on {len(v)} good images: {len(ae.history_)} epochs "
          f"(best {ae.best_epoch_}, validation MSE {best['val_loss']:.4f}), {secs:.0f} s")
    return check_or_save(ae, a.out, a.check, lambda m: m.transform(te.images), "latent")


def check_or_save(model, path, check, outputs, name):
    """The end of a shipped model's ``python -m`` command, once ``model`` is trained; the exit status.

    With ``check``: load the file at ``path``, print the largest difference of ``outputs(model)``
    from ``outputs(shipped)`` (``name`` in the message) and whether both were trained on the
    same images (``info_["data"]["train_fingerprint"]``); 0 if the difference is below 1e-3 and
    the images are the same, else 1. Without: write ``model`` to ``path`` with its ``info_``.
    """
    if check:
        shipped = load_model(path)
        diff = float(np.abs(outputs(shipped) - outputs(model)).max())
        same = shipped.info_.get("data", {}).get("train_fingerprint") == model.info_["data"]["train_fingerprint"]
        print(f"max |{name}_retrained - {name}_shipped| = {diff:.1e}; same training images: {same}")
        return 0 if diff < 1e-3 and same else 1
    out = save_model(model, path, **model.info_)
    print(f"{out}: {out.stat().st_size / 1024:.0f} kB")
    return 0


if __name__ == "__main__":
    sys.exit(_main())
