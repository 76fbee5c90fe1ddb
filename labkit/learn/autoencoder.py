"""[ParallelScara]'s convolutional autoencoder (§4, Figs 18-21), as an estimator.

Fig 18: the encoder has five 2-D convolutions with ReLU and two max-pooling layers, the
decoder five (up-sampling) transposed convolutions; Adam on the mean squared error (Fig 19).
Input: 28x28 greyscale, normalised (here standardised with the training set's mean and
standard deviation, so an MSE of 0.15 -- the paper's converged loss -- means 85 % of the
pixel variance is reconstructed). Trained on good parts only.

Layers (``channels=(c1, c2)``, ``latent_channels=L``)::

    encoder  conv3x3(1, c1) conv3x3(c1, c1) pool2 conv3x3(c1, c2) conv3x3(c2, c2) pool2 conv3x3(c2, L)
             (ReLU after every convolution)      28x28 -> 14x14 -> 7x7: latent image L x 7 x 7
    decoder  tconv3x3(L, c2) tconv4x4/2(c2, c2) tconv3x3(c2, c1) tconv4x4/2(c1, c1) tconv3x3(c1, 1)
             (ReLU between them, linear output)  7x7 -> 14x14 -> 28x28

The latent images (Fig 21) are non-negative (ReLU): the paper reads their bright pixels as
the part's gloss, fewer on defective parts. torch is imported only when a network is built.
The ONNX export is :func:`labkit.learn.deploy.export_onnx` through :meth:`ConvAutoencoder.onnx_spec`.
"""

import hashlib
import time

import cv2
import numpy as np

from labkit._checks import as_images
from labkit._estimator import Estimator
from labkit.errors import InputError
from labkit.learn._common import DEFAULT_THREADS, require_torch, torch_seeded
from labkit.learn._store import save_model
from labkit.learn._train import predict_batches, train_loop
from labkit.learn.data import to_gray
from labkit.learn.deploy import OnnxSpec, export_onnx

__all__ = ["ConvAutoencoder", "build_autoencoder"]


def build_autoencoder(channels=(8, 16), latent_channels=4, mean=0.0, std=1.0):
    """(autoencoder, encoder) torch modules of [ParallelScara] Fig 18; the autoencoder returns (reconstruction, latent).

    Input (N, 1, 28, 28) float32 greyscale in [0, 1]; the module standardises it with
    ``mean``/``std`` itself, and the reconstruction is in those standardised units.

    Parameters
    ----------
    channels : (int, int)
        Channels (c1, c2) of the two convolution stages (the module docstring draws the layers).
    latent_channels : int
        L, the channels of the latent image L x 7 x 7.
    mean, std : float
        The training pixels' mean and standard deviation (greyscale 0-1), stored as buffers.

    Returns
    -------
    autoencoder : torch.nn.Module
        ``autoencoder(x)`` gives ``(reconstruction (N, 1, 28, 28), latent (N, L, 7, 7))``.
    encoder : torch.nn.Sequential
        Its encoder, shared (the same weights), taking *standardised* input.

    Examples
    --------
    >>> import torch
    >>> from labkit.learn import build_autoencoder
    >>> net, encoder = build_autoencoder((8, 16), latent_channels=4, mean=0.4, std=0.2)
    >>> reconstruction, latent = net(torch.zeros(2, 1, 28, 28))
    >>> reconstruction.shape, latent.shape
    (torch.Size([2, 1, 28, 28]), torch.Size([2, 4, 7, 7]))
    """
    torch = require_torch()
    nn = torch.nn
    c1, c2 = (int(c) for c in channels)
    L = int(latent_channels)
    encoder = nn.Sequential(
        nn.Conv2d(1, c1, 3, padding=1), nn.ReLU(), nn.Conv2d(c1, c1, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
        nn.Conv2d(c1, c2, 3, padding=1), nn.ReLU(), nn.Conv2d(c2, c2, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
        nn.Conv2d(c2, L, 3, padding=1), nn.ReLU())
    decoder = nn.Sequential(
        nn.ConvTranspose2d(L, c2, 3, padding=1), nn.ReLU(),
        nn.ConvTranspose2d(c2, c2, 4, stride=2, padding=1), nn.ReLU(),
        nn.ConvTranspose2d(c2, c1, 3, padding=1), nn.ReLU(),
        nn.ConvTranspose2d(c1, c1, 4, stride=2, padding=1), nn.ReLU(),
        nn.ConvTranspose2d(c1, 1, 3, padding=1))

    class Standardise(nn.Module):
        def __init__(self):
            super().__init__()
            self.register_buffer("mean", torch.tensor(float(mean)))
            self.register_buffer("inv_std", torch.tensor(1.0 / float(std)))

        def forward(self, x):
            return (x - self.mean) * self.inv_std

    class AE(nn.Module):
        def __init__(self):
            super().__init__()
            self.standardise = Standardise()
            self.encoder = encoder
            self.decoder = decoder

        def forward(self, x):
            z = self.encoder(self.standardise(x))
            return self.decoder(z), z

    return AE(), encoder


class ConvAutoencoder(Estimator):
    """Convolutional autoencoder of [ParallelScara] Fig 18 with scikit-learn's estimator shape.

    ``X`` everywhere is either BGR images (N, H, W, 3) uint8 (converted by
    :func:`labkit.learn.data.to_gray`) or prepared greyscale (N, 1, 28, 28) float in [0, 1].

    Parameters
    ----------
    channels : (int, int)
        Channels (c1, c2) of the two convolution stages. The defaults (16/32 channels, lr 2e-3,
        up to 100 epochs, patience 15) were chosen on a calibration rendering
        (``make_parts_dataset(seed=1)``), not the benchmark's data: a better-trained autoencoder
        reconstructs good parts more closely, which is what makes the reconstruction error of a
        defect stand out (local-error F1 0.73 with 8/16 channels and 40 epochs, 0.90 with these).
    latent_channels : int
        L: the latent image is L x 7 x 7, the latent vector L * 7 * 7 long.
    size : int
        Side of the greyscale input in pixels ([ParallelScara]: 28).
    lr : float
        Adam's learning rate.
    batch_size : int
        Images per mini-batch.
    max_epochs : int
        Most passes over the training set.
    patience : int
        Early stopping: epochs without a better validation loss before training stops.
    seed : int
        Seeds initial weights and batch order; same seed, same data -> same network.
    threads : int
        torch intra-op threads, as :class:`~labkit.learn.DefectCNN`.
    progress : bool or None
        A progress bar over the epochs; None shows it on a TTY / in a notebook only.

    Attributes
    ----------
    net_ : torch.nn.Module
        The trained network (:func:`build_autoencoder`); set by :meth:`fit`.
    history_ : list of dict
        Per epoch: ``epoch``, ``train_loss``, ``val_loss`` (MSE, standardised units), ``seconds``.
    best_epoch_ : int
        The epoch whose weights were kept.
    fit_seconds_ : float
        Wall time of the training.
    mean_, std_ : float
        Mean and standard deviation of the training pixels (greyscale 0-1).

    Notes
    -----
    ``score_samples`` follows scikit-learn's convention, as every labkit model does: higher =
    more normal (minus the reconstruction error).

    Examples
    --------
    The shipped autoencoder, trained on good parts only, reconstructs a part with a matte
    patch less well than good ones:

    >>> from labkit.learn import make_parts_dataset, pretrained_autoencoder
    >>> ae = pretrained_autoencoder()
    >>> ae, len(ae.history_)                           # the default network, 100 epochs
    (ConvAutoencoder(), 100)
    >>> ds = make_parts_dataset(2, 2, rotations=None, seed=0)
    >>> ds.labels.tolist(), ds.defects.tolist()
    ([0, 0, 1, 1], ['', '', 'matte', 'matte'])
    >>> err = ae.reconstruction_error(ds.images)            # MSE per image, standardised units
    >>> bool(err[2:].min() > err[:2].max())
    True

    Training takes good parts only (a trivial run here; lab 09 trains the real one):

    >>> from labkit.learn import ConvAutoencoder
    >>> small = ConvAutoencoder(channels=(2, 4), max_epochs=2, progress=False).fit(ds.images[:2])
    >>> small.transform(ds.images).shape                    # latent vectors, 4 x 7 x 7
    (4, 196)
    """

    def __init__(self, channels=(16, 32), latent_channels=4, size=28, lr=2e-3, batch_size=32, max_epochs=100,
                 patience=15, seed=0, threads=DEFAULT_THREADS, progress=None):
        self.channels = channels
        self.latent_channels = latent_channels
        self.size = size
        self.lr = lr
        self.batch_size = batch_size
        self.max_epochs = max_epochs
        self.patience = patience
        self.seed = seed
        self.threads = threads
        self.progress = progress

    # -- data -----------------------------------------------------------------------
    def prepare(self, X):
        """The network's input, (N, 1, size, size) float32 in [0, 1], from BGR images or an already prepared batch.

        Parameters
        ----------
        X : array_like
            BGR images (N, H, W, 3) uint8 (converted by :func:`~labkit.learn.to_gray`), or a
            prepared float batch (N, 1, size, size), returned as float32.

        Returns
        -------
        ndarray, float32, shape (N, 1, size, size)
            Greyscale in [0, 1].

        Raises
        ------
        InputError
            If a prepared batch has another size, is empty or holds NaN/inf, or the images are not BGR.

        Examples
        --------
        >>> from labkit.learn import ConvAutoencoder, render_sample
        >>> G = ConvAutoencoder().prepare(render_sample(seed=0)[None])
        >>> G.shape, G.dtype
        ((1, 1, 28, 28), dtype('float32'))
        """
        a = np.asarray(X)
        if a.ndim == 4 and a.shape[1] == 1 and a.dtype.kind == "f":
            if a.shape[2:] != (self.size, self.size):
                raise InputError(f"prepared input must be (N, 1, {self.size}, {self.size}); got shape {a.shape}")
            if len(a) == 0 or not np.isfinite(a).all():
                raise InputError("prepared input is empty or holds NaN/inf")
            return np.ascontiguousarray(a, dtype=np.float32)
        return to_gray(as_images(a, "X", channels=3), self.size)

    # -- training ---------------------------------------------------------------------
    def fit(self, X, y=None, validation_data=None):
        """Train to reconstruct ``X`` (good parts only, [ParallelScara]); ``validation_data`` = X_val for early stopping.

        Adam on the mean squared error between the standardised input and the reconstruction
        ([ParallelScara] Fig 19).

        Parameters
        ----------
        X : array_like
            Good training parts: BGR images (N, H, W, 3) or prepared greyscale (N, 1, size, size).
        y : None
            Ignored (unsupervised).
        validation_data : array_like or tuple, optional
            Good validation parts (``X_val`` or ``(X_val, ...)``): early stopping on their MSE.

        Returns
        -------
        ConvAutoencoder
            self, fitted (``net_``, ``history_``, ``mean_``, ``std_``, ...).

        Raises
        ------
        InputError
            If ``X`` or the validation images are not valid input (:meth:`prepare`).

        Examples
        --------
        >>> from labkit.learn import ConvAutoencoder, make_parts_dataset
        >>> good = make_parts_dataset(3, 0, rotations=None, seed=0).images
        >>> ae = ConvAutoencoder(channels=(2, 4), max_epochs=2, progress=False).fit(good[:2], validation_data=good[2:])
        >>> len(ae.history_), ae.history_[0]["val_loss"] is not None
        (2, True)
        """
        G = self.prepare(X)
        self._last = (None,)          # _forward's kept batch belongs to the old network
        V = None
        if validation_data is not None:
            Xv = validation_data[0] if isinstance(validation_data, tuple) else validation_data
            V = self.prepare(Xv)
        self.mean_, self.std_ = float(G.mean()), float(G.std() + 1e-6)
        t0 = time.perf_counter()
        with torch_seeded(self.seed, self.threads) as torch:
            self.net_, _ = build_autoencoder(self.channels, self.latent_channels, self.mean_, self.std_)
            mse = torch.nn.MSELoss()
            net = self.net_

            def loss(out, x):
                return mse(out[0], net.standardise(x))

            self.history_, self.best_epoch_ = train_loop(
                net, loss, G, G, None if V is None else (V, V), self.lr, self.batch_size, self.max_epochs,
                self.patience, self.seed, self.progress, "autoencoder")
        self.fit_seconds_ = time.perf_counter() - t0
        return self

    def _forward(self, X):
        """(input, reconstruction, latent) of X; the last batch's are kept, so that the error and the latent
        vectors of one batch (AutoencoderDetector takes both) cost one pass."""
        self._check_fitted()
        G = self.prepare(X)
        key = (G.shape, hashlib.blake2b(G.tobytes(), digest_size=16).digest(), id(self.net_))
        if getattr(self, "_last", (None,))[0] != key:
            with torch_seeded(self.seed, self.threads):
                self._last = (key, predict_batches(self.net_, G))
        R, Z = self._last[1]
        return G, R.copy(), Z.copy()

    # -- outputs ------------------------------------------------------------------------
    def latent_images(self, X):
        """Latent images (N, L, 7, 7), [ParallelScara] Fig 21: non-negative (ReLU), the encoder's output.

        Parameters
        ----------
        X : array_like
            BGR images (N, H, W, 3) or prepared greyscale (N, 1, size, size).

        Returns
        -------
        ndarray, float32, shape (N, L, size / 4, size / 4)
            L x 7 x 7 for 28 x 28 input.

        Examples
        --------
        >>> from labkit.learn import pretrained_autoencoder, render_sample
        >>> Z = pretrained_autoencoder().latent_images(render_sample(seed=0)[None])
        >>> Z.shape, bool(Z.min() >= 0)
        ((1, 4, 7, 7), True)
        """
        return self._forward(X)[2]

    def transform(self, X):
        """Latent vectors (N, L * 7 * 7): the input of the t-SNE radius rule and the latent detector.

        Parameters
        ----------
        X : array_like
            BGR images (N, H, W, 3) or prepared greyscale (N, 1, size, size).

        Returns
        -------
        ndarray, float32, shape (N, L * 7 * 7)
            The flattened :meth:`latent_images`.

        Examples
        --------
        >>> from labkit.learn import LatentDistanceDetector, make_parts_dataset, pretrained_autoencoder
        >>> ae = pretrained_autoencoder()
        >>> Z = ae.transform(make_parts_dataset(6, 0, rotations=None, seed=3).images)
        >>> Z.shape
        (6, 196)
        >>> LatentDistanceDetector().fit(Z).predict(Z[:1]).shape           # one new part at a time
        (1,)
        """
        Z = self.latent_images(X)
        return Z.reshape(len(Z), -1)

    def reconstruct(self, X):
        """Reconstructions (N, size, size) in input units (greyscale 0-1), [ParallelScara] Fig 20.

        Parameters
        ----------
        X : array_like
            BGR images (N, H, W, 3) or prepared greyscale (N, 1, size, size).

        Returns
        -------
        ndarray, float32, shape (N, size, size)
            Clipped to [0, 1].

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.learn import pretrained_autoencoder, render_sample
        >>> ae = pretrained_autoencoder()
        >>> x = render_sample(seed=0)[None]
        >>> R = ae.reconstruct(x)
        >>> R.shape, bool(np.abs(R - ae.prepare(x)[:, 0]).mean() < 0.05)    # close to the input
        ((1, 28, 28), True)
        """
        _, R, _ = self._forward(X)
        return np.clip(R[:, 0] * self.std_ + self.mean_, 0, 1)

    def error_map(self, X):
        """Per-pixel squared reconstruction error (N, size, size), standardised units.

        Where a defect is, the error is large: plot it beside the part to see what the
        autoencoder did not expect.

        Parameters
        ----------
        X : array_like
            BGR images (N, H, W, 3) or prepared greyscale (N, 1, size, size).

        Returns
        -------
        ndarray, float32, shape (N, size, size)
            ``((reconstruction - standardised input) ** 2)``; its mean per image is
            :meth:`reconstruction_error`.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.learn import pretrained_autoencoder, render_sample
        >>> ae = pretrained_autoencoder()
        >>> x = render_sample("disc", "spot", 1.0, seed=1)[None]
        >>> E = ae.error_map(x)
        >>> E.shape, bool(np.isclose(E.mean(), ae.reconstruction_error(x)[0]))
        ((1, 28, 28), True)
        """
        G, R, _ = self._forward(X)
        S = (G - self.mean_) / self.std_
        return (R - S)[:, 0] ** 2

    def reconstruction_error(self, X, reduce="mean"):
        """Per-image reconstruction error (N,), standardised units.

        ``reduce="mean"``: the mean squared error (the training loss per image); ``"local"``: the
        largest mean squared error over any 3x3 pixel window -- a small defect (a spot, a
        scratch) changes a few of the 784 pixels, which the mean dilutes and the window does not.

        Parameters
        ----------
        X : array_like
            BGR images (N, H, W, 3) or prepared greyscale (N, 1, size, size).
        reduce : {"mean", "local"}
            How the :meth:`error_map` becomes one number per image.

        Returns
        -------
        ndarray, float32, shape (N,)
            Higher = more abnormal.

        Raises
        ------
        InputError
            If ``reduce`` is neither "mean" nor "local".

        Examples
        --------
        One part, clean and with fully developed spots: the window sees the spots far more clearly.

        >>> import numpy as np
        >>> from labkit.learn import pretrained_autoencoder, render_sample
        >>> ae = pretrained_autoencoder()
        >>> pair = np.stack([render_sample("disc", None, seed=1), render_sample("disc", "spot", 1.0, seed=1)])
        >>> mean, local = ae.reconstruction_error(pair), ae.reconstruction_error(pair, reduce="local")
        >>> bool(mean[1] > mean[0]), bool(local[1] / local[0] > mean[1] / mean[0])
        (True, True)
        """
        E = self.error_map(X)
        if reduce == "mean":
            return E.reshape(len(E), -1).mean(axis=1)
        if reduce == "local":
            return np.array([cv2.blur(e, (3, 3), borderType=cv2.BORDER_REPLICATE).max() for e in E])
        raise InputError(f"reduce must be 'mean' or 'local'; got {reduce!r}")

    def score_samples(self, X):
        """Normality score: minus the mean reconstruction error (scikit-learn's convention: higher = more normal).

        The same sense as :meth:`DefectCNN.score_samples <labkit.learn.DefectCNN.score_samples>`
        and the outlier detectors' (lower = more abnormal), so ROC curves of all of them against
        "good" point the same way.

        Parameters
        ----------
        X : array_like
            BGR images (N, H, W, 3) or prepared greyscale (N, 1, size, size).

        Returns
        -------
        ndarray, float32, shape (N,)
            ``-reconstruction_error(X)``.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.learn import pretrained_autoencoder, render_sample
        >>> ae = pretrained_autoencoder()
        >>> pair = np.stack([render_sample("disc", None, seed=1), render_sample("disc", "spot", 1.0, seed=1)])
        >>> s = ae.score_samples(pair)
        >>> bool(s[0] > s[1])                               # the clean part scores higher
        True
        """
        return -self.reconstruction_error(X)

    def _save_meta(self):
        """What :func:`labkit.learn.load_model` needs beyond the weights and parameters."""
        return {"kind": "ConvAutoencoder", "mean": float(self.mean_), "std": float(self.std_)}

    def save(self, path, **info):
        """Write the fitted network to ``path`` (``.npz``: weights, parameters, history, pixel statistics).

        Read it back with :func:`labkit.learn.load_model`; see :func:`~labkit.learn.save_model`.

        Parameters
        ----------
        path : str or path
            The file to write (any name; numpy adds no suffix).
        **info
            JSON-able notes stored with it; they come back as ``info_``.

        Returns
        -------
        pathlib.Path
            ``path``.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.learn import load_model, pretrained_autoencoder, render_sample
        >>> ae = pretrained_autoencoder()
        >>> back = load_model(ae.save("ae.npz", note="copy"))
        >>> x = render_sample(seed=0)[None]
        >>> back.info_, bool(np.array_equal(back.transform(x), ae.transform(x)))
        ({'note': 'copy'}, True)
        """
        return save_model(self, path, **info)

    def onnx_spec(self):
        """How :func:`~labkit.learn.deploy.export_onnx` exports this model (an :class:`~labkit.learn.deploy.OnnxSpec`).

        The network itself (standardisation inside), input "gray" (N, 1, size, size) in [0, 1],
        outputs "reconstruction" (standardised units) and "latent" (N, L, 7, 7); the sidecar holds
        the training pixels' ``mean`` and ``std``, with which :class:`~labkit.learn.OnnxAutoencoder`
        turns reconstructions into errors.

        Returns
        -------
        OnnxSpec
            Module, input shape (1, size, size), names, kind "autoencoder", metadata mean and std.

        Raises
        ------
        InputError
            If the model is not fitted.
        """
        self._check_fitted()
        return OnnxSpec(self.net_.eval(), (1, self.size, self.size), ("gray",), ("reconstruction", "latent"),
                        "autoencoder", {"mean": self.mean_, "std": self.std_})

    def to_onnx(self, path):
        """Export to ONNX (input "gray" (N, 1, 28, 28) in [0, 1]; outputs "reconstruction", "latent").

        :func:`~labkit.learn.export_onnx` of this model; run the file with
        :class:`~labkit.learn.OnnxAutoencoder` (OpenCV, no torch).

        Parameters
        ----------
        path : str or path
            The ``.onnx`` file to write; the sidecar goes to ``path + ".json"``.

        Returns
        -------
        pathlib.Path
            ``path``.

        Examples
        --------
        >>> from labkit.learn import load_onnx, pretrained_autoencoder
        >>> type(load_onnx(pretrained_autoencoder().to_onnx("ae.onnx"))).__name__
        'OnnxAutoencoder'
        """
        return export_onnx(self, path)
