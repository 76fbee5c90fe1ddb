"""Deployment to the robot's Pi: export a trained model to ONNX, run it with OpenCV's ``dnn`` (no torch).

``export_onnx`` (needs torch and the ``onnx`` package) writes ``model.onnx`` and a small
``model.onnx.json`` beside it (kind, input shape, output names). :class:`OnnxClassifier` and
:class:`OnnxAutoencoder` load it with ``cv2.dnn.readNetFromONNX`` -- this module imports
neither torch nor onnx, so the inference side runs on a Pi Zero 2W with only
opencv-python-headless and numpy. ``python -m labkit.learn.deploy MODEL.onnx`` runs a
classifier on random crops in a fresh process and prints its peak memory (used by the tests
and the benchmark: the process must stay under 150 MB and never import torch).
"""

import json
import os
import sys
import time
from pathlib import Path

import numpy as np

from labkit.errors import InputError
from labkit.learn._common import as_images

__all__ = ["export_onnx", "OnnxClassifier", "OnnxAutoencoder", "load_onnx", "inference_footprint"]

OPSET = 13


def export_onnx(model, path):
    """Write a fitted :class:`~labkit.learn.DefectCNN` or :class:`~labkit.learn.ConvAutoencoder` to ONNX.

    Classifier: input ``images`` (N, 3, H, W) float32 BGR 0-255 (zero-centring is inside),
    output ``probabilities`` (N, 2). Autoencoder: input ``gray`` (N, 1, 28, 28) in [0, 1],
    outputs ``reconstruction`` (standardised units) and ``latent`` (N, L, 7, 7).
    Uses torch's TorchScript-based exporter (``dynamo=False``), which needs the ``onnx`` package.
    Returns the path.
    """
    import warnings

    import torch

    from labkit.learn.autoencoder import ConvAutoencoder
    from labkit.learn.cnn import DefectCNN

    path = Path(path)
    if isinstance(model, DefectCNN):
        model._check_fitted()
        h, w, c = model.input_shape_

        class WithSoftmax(torch.nn.Module):
            def __init__(self, net):
                super().__init__()
                self.net = net

            def forward(self, x):
                return torch.softmax(self.net(x), dim=1)

        module, dummy = WithSoftmax(model.net_).eval(), torch.zeros(1, c, h, w)
        names_in, names_out = ["images"], ["probabilities"]
        meta = {"kind": "classifier", "input": [c, h, w], "classes": ["good", "defective"]}
    elif isinstance(model, ConvAutoencoder):
        model._check_fitted()
        module, dummy = model.net_.eval(), torch.zeros(1, 1, model.size, model.size)
        names_in, names_out = ["gray"], ["reconstruction", "latent"]
        meta = {"kind": "autoencoder", "input": [1, model.size, model.size], "mean": model.mean_, "std": model.std_}
    else:
        raise InputError(f"export_onnx takes a fitted DefectCNN or ConvAutoencoder; got {type(model).__name__}")
    try:
        import onnx  # noqa: F401
    except ImportError as exc:  # pragma: no cover
        raise ImportError("ONNX export needs the 'onnx' package: pip install onnx") from exc
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(module, dummy, str(path), input_names=names_in, output_names=names_out,
                          dynamic_axes={n: {0: "batch"} for n in names_in + names_out}, opset_version=OPSET,
                          dynamo=False)
    meta.update({"inputs": names_in, "outputs": names_out, "opset": OPSET})
    Path(str(path) + ".json").write_text(json.dumps(meta, indent=1))
    return path


def _meta(path):
    p = Path(str(path) + ".json")
    return json.loads(p.read_text()) if p.exists() else {}


def _read_net(path):
    import cv2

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
    :meth:`DefectCNN.predict_proba` -- and returns (N, 2) probabilities.
    """

    def __init__(self, path, input_shape=None):
        self.path = Path(path)
        meta = _meta(path)
        if meta and meta.get("kind") != "classifier":
            raise InputError(f"{path} holds a {meta.get('kind')}, not a classifier")
        self.input_shape = tuple(input_shape or meta.get("input", (3, 90, 90)))
        self.net = _read_net(path)

    def __repr__(self):
        return f"OnnxClassifier({str(self.path)!r}, input={self.input_shape})"

    def predict_proba(self, X):
        c, h, w = self.input_shape
        X = as_images(X, "X", size=(h, w), channels=c)
        blob = np.ascontiguousarray(X.astype(np.float32).transpose(0, 3, 1, 2))
        self.net.setInput(blob)
        return np.asarray(self.net.forward(), dtype=np.float32).reshape(len(X), -1)

    def predict(self, X):
        return self.predict_proba(X).argmax(axis=1)

    def score_samples(self, X):
        return self.predict_proba(X)[:, 1]


class OnnxAutoencoder:
    """An exported autoencoder run by OpenCV's dnn module: latent vectors and reconstruction errors."""

    def __init__(self, path, size=28):
        self.path = Path(path)
        meta = _meta(path)
        if meta and meta.get("kind") != "autoencoder":
            raise InputError(f"{path} holds a {meta.get('kind')}, not an autoencoder")
        self.size = int(meta.get("input", (1, size, size))[1])
        self.mean, self.std = float(meta.get("mean", 0.0)), float(meta.get("std", 1.0))
        self.net = _read_net(path)

    def _run(self, X):
        from labkit.learn.data import to_gray

        a = np.asarray(X)
        G = a.astype(np.float32) if (a.ndim == 4 and a.shape[1] == 1) else to_gray(as_images(a, "X", channels=3),
                                                                                     self.size)
        self.net.setInput(np.ascontiguousarray(G))
        R, Z = self.net.forward(["reconstruction", "latent"])
        return G, np.asarray(R), np.asarray(Z)

    def transform(self, X):
        _, _, Z = self._run(X)
        return Z.reshape(len(Z), -1)

    def reconstruction_error(self, X):
        G, R, _ = self._run(X)
        S = (G - self.mean) / self.std
        return ((R - S) ** 2).reshape(len(G), -1).mean(axis=1)


def load_onnx(path):
    """An :class:`OnnxClassifier` or :class:`OnnxAutoencoder`, by the sidecar JSON written at export."""
    kind = _meta(path).get("kind", "classifier")
    return OnnxAutoencoder(path) if kind == "autoencoder" else OnnxClassifier(path)


def inference_footprint(path, n_images=32, timeout=120):
    """Run a classifier in a fresh Python process (``python -m labkit.learn.deploy``) on random crops.

    Returns a dict: ``peak_rss_mb`` (the process's maximum resident set size), ``torch_imported``
    (must be False), ``seconds_per_image``, ``n_images``.
    """
    import subprocess

    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", "2")
    r = subprocess.run([sys.executable, "-m", "labkit.learn.deploy", str(path), "--n", str(int(n_images))],
                       capture_output=True, text=True, timeout=timeout, env=env)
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
    import resource
    r = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return r / 1024.0 / (1024.0 if sys.platform == "darwin" else 1.0)


def _main(argv=None):
    import argparse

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
