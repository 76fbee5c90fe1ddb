"""Deployment to the robot's Pi: export a trained model to ONNX, run it with OpenCV's ``dnn`` (no torch).

``export_onnx`` (needs torch and the ``onnx`` package) writes ``model.onnx`` and a small
``model.onnx.json`` beside it (kind, input shape, input and output names, the model's own
metadata). It exports any model that says how to export itself -- a method ``onnx_spec()``
returning an :class:`OnnxSpec` (the torch module to trace, the example input's shape, the
input/output names, the sidecar's metadata); :class:`~labkit.learn.DefectCNN` and
:class:`~labkit.learn.ConvAutoencoder` are two such models, and a new one needs no change here.
This module imports neither of them.

:class:`OnnxClassifier` and :class:`OnnxAutoencoder` load an export with
``cv2.dnn.readNetFromONNX`` -- this module imports neither torch nor onnx, so the inference
side runs on a Pi Zero 2W with only opencv-python-headless and numpy. ``python -m
labkit.learn.deploy MODEL.onnx`` runs a classifier on random crops in a fresh process and
prints its peak memory (used by the tests and the benchmark: the process must stay under
150 MB and never import torch).
"""

import argparse
import json
import os
import subprocess
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from labkit._checks import as_images
from labkit.errors import InputError
from labkit.learn._reconstruction import error_map, gray_batch, reduce_errors

__all__ = ["export_onnx", "OnnxSpec", "OnnxClassifier", "OnnxAutoencoder", "load_onnx", "inference_footprint"]

OPSET = 13

#: sidecar keys that :func:`export_onnx` writes itself; an :class:`OnnxSpec`'s ``metadata`` may not set them
RESERVED_KEYS = ("kind", "input", "inputs", "outputs", "opset")


@dataclass(frozen=True)
class OnnxSpec:
    """How a model exports to ONNX: what a model's ``onnx_spec()`` returns, all :func:`export_onnx` uses.

    Parameters
    ----------
    module : torch.nn.Module
        The network to trace, in eval mode; ``module(x)`` takes one float32 tensor of shape
        ``(N, *input_shape)`` and returns one tensor per name in ``outputs`` (a tuple when several).
        Put preprocessing (a baked-in mean image, a softmax) inside it: the export is all the Pi runs.
    input_shape : tuple of int
        One example's shape without the batch axis, e.g. ``(3, 90, 90)``; the batch axis is dynamic.
    inputs, outputs : tuple of str
        ONNX names of the input and of each output.
    kind : str
        What the sidecar says the file is (``"classifier"``, ``"autoencoder"``, ...): :func:`load_onnx` reads it.
    metadata : dict
        Further JSON-able sidecar entries (class names, pixel statistics); not the keys in :data:`RESERVED_KEYS`.

    Examples
    --------
    A model of your own exports once it says how (``deploy`` needs no change), and runs in OpenCV:

    >>> import cv2
    >>> import numpy as np
    >>> import torch
    >>> from labkit.learn import OnnxSpec, export_onnx
    >>> class MeanColour:                              # mean B, G, R of each image
    ...     def onnx_spec(self):
    ...         return OnnxSpec(torch.nn.AdaptiveAvgPool2d(1), (3, 8, 8), ("pixels",), ("mean",),
    ...                         "colour-mean", {"unit": "grey levels"})
    >>> path = export_onnx(MeanColour(), "mean.onnx")
    >>> net = cv2.dnn.readNetFromONNX(str(path))
    >>> x = np.arange(2 * 3 * 64, dtype=np.float32).reshape(2, 3, 8, 8)
    >>> net.setInput(x)
    >>> bool(np.allclose(net.forward().reshape(2, 3), x.mean(axis=(2, 3))))
    True
    >>> MeanColour().onnx_spec().sidecar()
    {'kind': 'colour-mean', 'input': [3, 8, 8], 'unit': 'grey levels', 'inputs': ['pixels'], 'outputs': ['mean'], 'opset': 13}
    """

    module: object
    input_shape: tuple
    inputs: tuple
    outputs: tuple
    kind: str
    metadata: dict = field(default_factory=dict)

    def sidecar(self):
        """The ``.onnx.json`` content: kind, input shape, the metadata, names and opset.

        Returns
        -------
        dict
            JSON-able: ``kind``, ``input``, the ``metadata`` entries, ``inputs``, ``outputs``, ``opset``.
        """
        return {"kind": self.kind, "input": [int(d) for d in self.input_shape], **self.metadata,
                "inputs": list(self.inputs), "outputs": list(self.outputs), "opset": OPSET}


def _names(value, what, owner):
    if isinstance(value, str):
        value = (value,)
    names = tuple(value) if isinstance(value, (tuple, list)) else None
    if not names or not all(isinstance(n, str) and n for n in names) or len(set(names)) != len(names):
        raise InputError(f"{owner}.onnx_spec(): {what} must be a non-empty list of distinct, non-empty names; "
                         f"got {value!r}")
    return names


def _check_spec(spec, owner):
    """The :class:`OnnxSpec` ``spec`` with its fields checked (clear errors before torch's exporter runs)."""
    if not isinstance(spec, OnnxSpec):
        raise InputError(f"{owner}.onnx_spec() must return a labkit.learn.deploy.OnnxSpec; "
                         f"got {type(spec).__name__}")
    shape = spec.input_shape
    if not isinstance(shape, (tuple, list)) or not shape or \
            not all(isinstance(d, (int, np.integer)) and not isinstance(d, bool) and d > 0 for d in shape):
        raise InputError(f"{owner}.onnx_spec(): input_shape must be positive ints without the batch axis, "
                         f"e.g. (3, 90, 90); got {shape!r}")
    inputs, outputs = _names(spec.inputs, "inputs", owner), _names(spec.outputs, "outputs", owner)
    if len(inputs) != 1:
        raise InputError(f"{owner}.onnx_spec(): export_onnx traces one input; got inputs {list(inputs)}")
    if set(inputs) & set(outputs):
        raise InputError(f"{owner}.onnx_spec(): an input and an output share the name(s) "
                         f"{sorted(set(inputs) & set(outputs))}")
    if not isinstance(spec.kind, str) or not spec.kind:
        raise InputError(f"{owner}.onnx_spec(): kind must be a non-empty string such as 'classifier'; "
                         f"got {spec.kind!r}")
    if not isinstance(spec.metadata, dict):
        raise InputError(f"{owner}.onnx_spec(): metadata must be a dict; got {type(spec.metadata).__name__}")
    clash = sorted(set(spec.metadata) & set(RESERVED_KEYS))
    if clash:
        raise InputError(f"{owner}.onnx_spec(): metadata may not set {clash}: export_onnx writes "
                         f"{list(RESERVED_KEYS)} itself")
    try:
        json.dumps(spec.metadata, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{owner}.onnx_spec(): metadata must be JSON-able (str, numbers, lists, dicts): {exc}") \
            from exc
    module = spec.module
    if not callable(module) or not callable(getattr(module, "eval", None)):
        raise InputError(f"{owner}.onnx_spec(): module must be a torch.nn.Module; got {type(module).__name__}")
    return OnnxSpec(module, tuple(int(d) for d in shape), inputs, outputs, spec.kind, dict(spec.metadata))


def export_onnx(model, path):
    """Write ``model`` to ONNX at ``path`` and its sidecar to ``path + ".json"``; returns the path.

    ``model`` is anything with a method ``onnx_spec()`` returning an :class:`OnnxSpec` (a fitted
    :class:`~labkit.learn.DefectCNN`: input ``images`` (N, 3, H, W) float32 BGR 0-255, zero-centring
    inside, output ``probabilities`` (N, 2); a fitted :class:`~labkit.learn.ConvAutoencoder`: input
    ``gray`` (N, 1, 28, 28) in [0, 1], outputs ``reconstruction`` (standardised units) and
    ``latent`` (N, L, 7, 7)). The batch axis of every input and output is dynamic.
    Uses torch's TorchScript-based exporter (``dynamo=False``), which needs the ``onnx`` package.

    Parameters
    ----------
    model : object
        A fitted model with a method ``onnx_spec()`` returning an :class:`OnnxSpec`.
    path : str or path
        The ``.onnx`` file to write.

    Returns
    -------
    pathlib.Path
        ``path``; the sidecar is ``path + ".json"``.

    Raises
    ------
    InputError
        If ``model`` has no ``onnx_spec()`` or its spec is malformed (the message names the field).
    ImportError
        If the ``onnx`` package is missing.

    Examples
    --------
    Export a (tiny, quickly trained) CNN and run it with OpenCV, as the Pi does:

    >>> import numpy as np
    >>> from labkit.learn import DefectCNN, OnnxClassifier, export_onnx, make_parts_dataset
    >>> ds = make_parts_dataset(4, 4, rotations=None, seed=0)
    >>> cnn = DefectCNN(filters=(2, 4), max_epochs=2, progress=False).fit(ds.images, ds.labels)
    >>> path = export_onnx(cnn, "cnn.onnx")
    >>> path.name, path.with_name("cnn.onnx.json").is_file()
    ('cnn.onnx', True)
    >>> clf = OnnxClassifier(path)
    >>> bool(np.abs(clf.predict_proba(ds.images) - cnn.predict_proba(ds.images)).max() < 1e-4)
    True
    """
    owner = type(model).__name__
    make_spec = getattr(model, "onnx_spec", None)
    if not callable(make_spec):
        raise InputError(f"export_onnx takes a model with an onnx_spec() method returning an OnnxSpec "
                         f"(a fitted DefectCNN or ConvAutoencoder, or your own); got a {owner}")
    spec = _check_spec(make_spec(), owner)
    # lazy: torch and onnx are the optional extra "ml": imported here so that this module (the Pi's
    # inference side) loads without them
    import torch
    try:
        # lazy: onnx (ml extra)
        import onnx  # noqa: F401
    except ImportError as exc:  # pragma: no cover
        raise ImportError("ONNX export needs the 'onnx' package: pip install onnx") from exc

    path = Path(path)
    names = list(spec.inputs) + list(spec.outputs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(spec.module.eval(), torch.zeros(1, *spec.input_shape), str(path),
                          input_names=list(spec.inputs), output_names=list(spec.outputs),
                          dynamic_axes={n: {0: "batch"} for n in names}, opset_version=OPSET, dynamo=False)
    Path(str(path) + ".json").write_text(json.dumps(spec.sidecar(), indent=1))
    return path


def _meta(path):
    p = Path(str(path) + ".json")
    return json.loads(p.read_text()) if p.exists() else {}


def _read_net(path):
    path = Path(path)
    if not path.is_file():
        raise InputError(f"no ONNX model at {path}")
    try:
        return cv2.dnn.readNetFromONNX(str(path))
    except cv2.error as exc:
        raise InputError(f"OpenCV could not read {path} as an ONNX network: {exc}") from exc


class OnnxClassifier:
    """An exported defect classifier run by OpenCV's dnn module (no torch).

    ``predict_proba(images)`` takes BGR ``uint8`` crops (N, H, W, 3) -- the same input as
    :meth:`DefectCNN.predict_proba` -- and returns (N, 2) probabilities, columns good, defective.

    Parameters
    ----------
    path : str or path
        The ``.onnx`` file written by :func:`export_onnx` (its sidecar, if present, must say
        "classifier").
    input_shape : (int, int, int), optional
        (C, H, W) of one input; default the sidecar's, else (3, 90, 90).

    Attributes
    ----------
    metadata : dict
        The sidecar's entries ({} without one): ``classes``, and for a model trained by labkit
        ``tone_reference`` (the pixel quantiles of good parts on its training camera,
        :func:`~labkit.learn.tone_quantiles`, which :class:`~labkit.learn.ToneCalibration` matches).
    threshold : float
        :meth:`predict` calls a crop defective where its defect probability exceeds this: the
        sidecar's ``threshold`` (the exported model's ``threshold_``, chosen on its validation
        split), 0.5 without one.

    Raises
    ------
    InputError
        If there is no file at ``path``, OpenCV cannot read it, or the sidecar names another kind.

    Examples
    --------
    >>> from labkit.learn import DefectCNN, OnnxClassifier, make_parts_dataset
    >>> ds = make_parts_dataset(4, 4, rotations=None, seed=0)
    >>> cnn = DefectCNN(filters=(2, 4), max_epochs=2, progress=False).fit(ds.images, ds.labels)
    >>> clf = OnnxClassifier(cnn.to_onnx("cnn.onnx"))
    >>> clf
    OnnxClassifier('cnn.onnx', input=(3, 90, 90))
    >>> clf.predict_proba(ds.images[:1]).shape, clf.predict(ds.images).shape      # a batch of one, as on the Pi
    ((1, 2), (8,))
    """

    def __init__(self, path, input_shape=None):
        self.path = Path(path)
        meta = _meta(path)
        if meta and meta.get("kind") != "classifier":
            raise InputError(f"{path} holds a {meta.get('kind')}, not a classifier")
        self.input_shape = tuple(input_shape or meta.get("input", (3, 90, 90)))
        self.metadata = meta
        self.threshold = float(meta.get("threshold", 0.5))
        if not 0.0 <= self.threshold <= 1.0:
            raise InputError(f"{path}: the sidecar's threshold must be a probability in [0, 1]; got {self.threshold!r}")
        self.net = _read_net(path)

    def __repr__(self):
        return f"OnnxClassifier({str(self.path)!r}, input={self.input_shape})"

    def predict_proba(self, X):
        """Class probabilities, columns good and defective (the export's softmax).

        Parameters
        ----------
        X : array_like, shape (N, H, W, C)
            BGR crops, uint8 0-255, of the model's input size.

        Returns
        -------
        ndarray, float32, shape (N, 2)
            ``[:, 1]`` is the defect probability.

        Raises
        ------
        InputError
            If ``X`` is not a batch of images of the input size and channel count.
        """
        c, h, w = self.input_shape
        X = as_images(X, "X", size=(h, w), channels=c)
        blob = np.ascontiguousarray(X.astype(np.float32).transpose(0, 3, 1, 2))
        self.net.setInput(blob)
        return np.asarray(self.net.forward(), dtype=np.float32).reshape(len(X), -1)

    def predict(self, X):
        """Predicted labels: 0 good, 1 defective (the defect probability above :attr:`threshold`).

        Parameters
        ----------
        X : array_like, shape (N, H, W, C)
            BGR crops, uint8.

        Returns
        -------
        ndarray, int64, shape (N,)
            The labels.
        """
        return (self.predict_proba(X)[:, 1] > self.threshold).astype(np.int64)

    def score_samples(self, X):
        """Normality score: the probability of 'good', as :meth:`DefectCNN.score_samples <labkit.learn.DefectCNN.score_samples>`.

        scikit-learn's convention: higher = more normal, lower = more abnormal; :meth:`predict`
        says defective where it is below ``1 - threshold``.

        Parameters
        ----------
        X : array_like, shape (N, H, W, C)
            BGR crops, uint8.

        Returns
        -------
        ndarray, float32, shape (N,)
            ``predict_proba(X)[:, 0]``, in [0, 1].
        """
        return self.predict_proba(X)[:, 0]


class OnnxAutoencoder:
    """An exported autoencoder run by OpenCV's dnn module: latent vectors and reconstruction errors.

    Input everywhere: BGR images (N, H, W, 3) uint8, or prepared greyscale (N, 1, size, size) in
    [0, 1], as :class:`~labkit.learn.ConvAutoencoder` takes.

    Parameters
    ----------
    path : str or path
        The ``.onnx`` file written by :func:`export_onnx` from a ConvAutoencoder (its sidecar
        holds the training pixels' mean and std).
    size : int
        Input side in pixels when there is no sidecar (it gives the size otherwise).

    Raises
    ------
    InputError
        If there is no file at ``path``, OpenCV cannot read it, or the sidecar names another kind.

    Examples
    --------
    The shipped autoencoder, exported: the same latent vectors and errors as in torch.

    >>> import numpy as np
    >>> from labkit.learn import OnnxAutoencoder, make_parts_dataset, pretrained_autoencoder
    >>> ae = pretrained_autoencoder()
    >>> onx = OnnxAutoencoder(ae.to_onnx("ae.onnx"))
    >>> X = make_parts_dataset(2, 2, rotations=None, seed=0).images
    >>> onx.transform(X).shape                                # 4 channels x 7 x 7
    (4, 196)
    >>> bool(np.allclose(onx.reconstruction_error(X), ae.reconstruction_error(X), atol=1e-5))
    True
    """

    def __init__(self, path, size=28):
        self.path = Path(path)
        meta = _meta(path)
        if meta and meta.get("kind") != "autoencoder":
            raise InputError(f"{path} holds a {meta.get('kind')}, not an autoencoder")
        self.size = int(meta.get("input", (1, size, size))[1])
        self.mean, self.std = float(meta.get("mean", 0.0)), float(meta.get("std", 1.0))
        self.net = _read_net(path)

    def _run(self, X):
        G = gray_batch(X, self.size)
        self.net.setInput(G)
        R, Z = self.net.forward(["reconstruction", "latent"])
        return G, np.asarray(R), np.asarray(Z)

    def transform(self, X):
        """Latent vectors (N, L * 7 * 7), as :meth:`ConvAutoencoder.transform <labkit.learn.ConvAutoencoder.transform>`."""
        _, _, Z = self._run(X)
        return Z.reshape(len(Z), -1)

    def reconstruction_error(self, X):
        """Per-image mean squared error (N,), as the torch model's ``reconstruction_error(X)``."""
        G, R, _ = self._run(X)
        return reduce_errors(error_map(G, R, self.mean, self.std))


def load_onnx(path):
    """An :class:`OnnxClassifier` or :class:`OnnxAutoencoder`, by the sidecar JSON written at export.

    Parameters
    ----------
    path : str or path
        The ``.onnx`` file; without a sidecar it is read as a classifier.

    Returns
    -------
    OnnxClassifier or OnnxAutoencoder
        The loaded model.

    Raises
    ------
    InputError
        If there is no file at ``path``, OpenCV cannot read it, or the sidecar names another kind
        than classifier or autoencoder.

    Examples
    --------
    >>> from labkit.learn import load_onnx, pretrained_autoencoder
    >>> path = pretrained_autoencoder().to_onnx("ae.onnx")
    >>> load_onnx(path).size
    28
    >>> type(load_onnx(path)).__name__
    'OnnxAutoencoder'
    """
    kind = _meta(path).get("kind", "classifier")
    return OnnxAutoencoder(path) if kind == "autoencoder" else OnnxClassifier(path)


def inference_footprint(path, n_images=32, timeout=120):
    """Run a classifier in a fresh Python process (``python -m labkit.learn.deploy``) on random crops.

    Measures what the Pi Zero 2W would carry: the process imports labkit's deployment side and
    OpenCV, never torch, and classifies the crops one at a time.

    Parameters
    ----------
    path : str or path
        An exported classifier (``.onnx``).
    n_images : int
        How many random crops to classify, one at a time (after one warm-up).
    timeout : float
        Seconds before the process is killed.

    Returns
    -------
    dict
        ``peak_rss_mb`` (the process's maximum resident set size, MB), ``torch_imported`` (must
        be False), ``seconds_per_image``, ``n_images``.

    Raises
    ------
    RuntimeError
        If the process fails (its stderr is in the message).
    subprocess.TimeoutExpired
        If it runs longer than ``timeout``.

    Examples
    --------
    >>> from labkit.learn import DefectCNN, inference_footprint, make_parts_dataset
    >>> ds = make_parts_dataset(4, 4, rotations=None, seed=0)
    >>> path = DefectCNN(filters=(2, 4), max_epochs=1, progress=False).fit(ds.images, ds.labels).to_onnx("cnn.onnx")
    >>> foot = inference_footprint(path, n_images=4)
    >>> foot["torch_imported"], foot["peak_rss_mb"] < 150, foot["n_images"]
    (False, True, 4)
    """
    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", "2")
    r = subprocess.run([sys.executable, "-m", "labkit.learn.deploy", str(path), "--n", str(int(n_images))],
                       capture_output=True, text=True, timeout=timeout, env=env, check=False)
    if r.returncode != 0:
        raise RuntimeError(f"inference process failed ({r.returncode}): {r.stderr[-2000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def _peak_rss_mb():
    """This process's peak resident set size, MB: VmHWM (Linux; reset at exec, unlike ru_maxrss, which
    keeps the forking parent's peak), else ru_maxrss."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return float(line.split()[1]) / 1024.0
    except OSError:
        pass
    import resource  # lazy: Unix only (not on Windows laptops): imported on this non-Linux fallback path only
    r = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return r / 1024.0 / (1024.0 if sys.platform == "darwin" else 1.0)


def _main(argv=None):
    p = argparse.ArgumentParser(prog="python -m labkit.learn.deploy",
                                description="run an exported classifier with OpenCV dnn; print peak memory")
    p.add_argument("model")
    p.add_argument("--n", type=int, default=32)
    a = p.parse_args(argv)
    clf = OnnxClassifier(a.model)
    c, h, w = clf.input_shape
    X = np.random.default_rng(0).integers(0, 256, (a.n, h, w, c), dtype=np.uint8)
    clf.predict_proba(X[:1])
    t0 = time.perf_counter()
    for i in range(a.n):
        clf.predict_proba(X[i:i + 1])
    dt = (time.perf_counter() - t0) / a.n
    peak = _peak_rss_mb()
    print(json.dumps({"peak_rss_mb": round(peak, 1), "torch_imported": "torch" in sys.modules,
                      "seconds_per_image": dt, "n_images": a.n}))
    return 0


if __name__ == "__main__":
    sys.exit(_main())
