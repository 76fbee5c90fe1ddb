"""Writing a trained network to ``.npz``: arrays and one JSON text, never a pickle.

The models' half of :mod:`labkit.learn.pretrained`: a model saves itself through
:func:`save_model` with what only it knows (``_save_meta``), and
:func:`labkit.learn.pretrained.load_model`, which knows every model, reads it back. Kept
apart so that the models need not import the module that imports them (no import circle).
"""

import json
from pathlib import Path

import numpy as np

from labkit.errors import InputError

__all__ = ["FORMAT", "save_model"]

FORMAT = "labkit-model-1"


def save_model(model, path, **info):
    """Write a fitted :class:`DefectCNN` or :class:`ConvAutoencoder` to ``path`` (``.npz``).

    Parameters
    ----------
    model : DefectCNN or ConvAutoencoder
        A fitted model.
    path : str or path
        The file to write, any name (numpy adds no ``.npz``); parent folders are created.
    **info
        JSON-able notes (e.g. ``data=...``, ``made_by=...``) stored with the weights; they come
        back as ``model.info_`` from :func:`labkit.learn.load_model`.

    Returns
    -------
    pathlib.Path
        ``path``, written.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.learn import ConvAutoencoder, load_model, make_parts_dataset, save_model
    >>> good = make_parts_dataset(2, 0, rotations=None, seed=0).images
    >>> ae = ConvAutoencoder(channels=(2, 4), max_epochs=2, progress=False).fit(good)
    >>> path = save_model(ae, "models/ae.npz", made_by="example")
    >>> back = load_model(path)
    >>> back.info_, bool(np.array_equal(back.transform(good), ae.transform(good)))
    ({'made_by': 'example'}, True)
    """
    own = getattr(model, "_save_meta", None)
    if own is None:
        raise InputError(f"save_model takes a fitted DefectCNN or ConvAutoencoder; got {type(model).__name__}")
    model._check_fitted()
    import torch  # lazy: extra 'ml': only a trained network gets here

    params = {k: (list(v) if isinstance(v, tuple) else v) for k, v in model.get_params().items() if k != "progress"}
    meta = {"format": FORMAT, "params": params, "history": model.history_,
            "best_epoch": int(model.best_epoch_), "fit_seconds": float(getattr(model, "fit_seconds_", 0.0)),
            "torch": torch.__version__, "info": info}
    meta.update(own())  # "kind" and what the model needs to be rebuilt
    arrays = {f"state/{k}": v.detach().cpu().numpy() for k, v in model.net_.state_dict().items()}
    try:
        text = json.dumps(meta)
    except TypeError as exc:
        raise InputError(f"save_model: info must be JSON-able (numbers, strings, lists, dicts): {exc}") from exc
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as f:       # a file object: numpy would otherwise append ".npz" to other names
        np.savez_compressed(f, __meta__=np.array(text), **arrays)
    return path
