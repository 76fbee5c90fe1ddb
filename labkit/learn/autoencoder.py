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
``X`` everywhere is BGR images (N, H, W, 3) uint8 (:func:`labkit.learn.data.to_gray` converts them)
or prepared greyscale (N, 1, 28, 28) float in [0, 1]; errors are in standardised units.
"""

import hashlib
import time

import numpy as np

from labkit._estimator import Estimator
from labkit.learn._common import DEFAULT_THREADS, require_torch, torch_seeded
from labkit.learn._reconstruction import error_map, gray_batch, reduce_errors
from labkit.learn._store import save_model
from labkit.learn._train import predict_batches, train_loop
from labkit.learn.deploy import OnnxSpec, export_onnx

__all__ = ["ConvAutoencoder", "build_autoencoder"]


def build_autoencoder(channels=(8, 16), latent_channels=4, mean=0.0, std=1.0):
    """(autoencoder, encoder) torch modules of [ParallelScara] Fig 18, drawn in the module docstring.

    The autoencoder standardises its input (N, 1, 28, 28) in [0, 1] with ``mean``/``std`` itself.

    Parameters
    ----------
    channels : (int, int)
        Channels (c1, c2) of the two convolution stages.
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
    batch_size, max_epochs, patience, seed, threads : int
        As :class:`~labkit.learn.DefectCNN`'s: images per mini-batch, most epochs, epochs without
        a better validation loss before training stops, the seed of the initial weights and the
        batch order, torch's threads.
    progress : bool or None
        A progress bar over the epochs; None shows it on a TTY or in a notebook only.

    Attributes
    ----------
    net_ : torch.nn.Module
        The trained network (:func:`build_autoencoder`).
    history_ : list of dict
        Per epoch: ``epoch``, ``train_loss``, ``val_loss`` (MSE), ``seconds``.
    best_epoch_ : int
        The epoch whose weights were kept.
    fit_seconds_ : float
        Wall time of the training, s.
    mean_, std_ : float
        Mean and standard deviation of the training pixels (greyscale 0-1).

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

        Examples
        --------
        >>> from labkit.learn import ConvAutoencoder, render_sample
        >>> G = ConvAutoencoder().prepare(render_sample(seed=0)[None])
        >>> G.shape, G.dtype
        ((1, 1, 28, 28), dtype('float32'))
        """
        return gray_batch(X, self.size)

    # -- training ---------------------------------------------------------------------
    def fit(self, X, y=None, validation_data=None):
        """Train to reconstruct good parts ``X`` (Adam on the MSE, [ParallelScara] Fig 19); ``y`` is ignored.

        ``validation_data``: good validation parts (``X_val`` or ``(X_val, ...)``), early stopping on their MSE.

        Examples
        --------
        A trivial run (lab 09 trains the real one):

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
        """(input, reconstruction, latent) of X; the last batch's are kept (AutoencoderDetector's two scores: one pass)."""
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
        """Latent images (N, L, size / 4, size / 4) float32, [ParallelScara] Fig 21: the encoder's output.

        Examples
        --------
        >>> from labkit.learn import pretrained_autoencoder, render_sample
        >>> Z = pretrained_autoencoder().latent_images(render_sample(seed=0)[None])
        >>> Z.shape, bool(Z.min() >= 0)
        ((1, 4, 7, 7), True)
        """
        return self._forward(X)[2]

    def transform(self, X):
        """The flattened :meth:`latent_images` (N, L * 7 * 7): the t-SNE radius rule's and the latent detector's input.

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
        """Reconstructions (N, size, size) float32 in greyscale, clipped to [0, 1] ([ParallelScara] Fig 20).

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
        """Per-pixel squared reconstruction error (N, size, size).

        Plotted beside a part, it shows what the autoencoder did not expect.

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
        return error_map(G, R, self.mean_, self.std_)

    def reconstruction_error(self, X, reduce="mean"):
        """Per-image error (N,): the :meth:`error_map`'s mean (the training loss) or (``"local"``) its worst 3x3 window's.

        A small defect (a spot, a scratch) changes a few of the 784 pixels, which the mean dilutes
        and the window does not.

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
        return reduce_errors(self.error_map(X), reduce)

    def score_samples(self, X):
        """``-reconstruction_error(X)``: higher for a more normal part, as every labkit detector's and the CNN's.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.learn import pretrained_autoencoder, render_sample
        >>> pair = np.stack([render_sample("disc", None, seed=1), render_sample("disc", "spot", 1.0, seed=1)])
        >>> s = pretrained_autoencoder().score_samples(pair)
        >>> bool(s[0] > s[1])                               # the clean part scores higher
        True
        """
        return -self.reconstruction_error(X)

    def _save_meta(self):
        """What :func:`labkit.learn.load_model` needs beyond the weights and parameters."""
        return {"kind": "ConvAutoencoder", "mean": float(self.mean_), "std": float(self.std_)}

    def save(self, path, **info):
        """:func:`~labkit.learn.save_model` of this autoencoder and its pixel statistics; ``info`` returns as ``info_``.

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
        """The :class:`~labkit.learn.deploy.OnnxSpec` :func:`~labkit.learn.deploy.export_onnx` exports.

        The sidecar holds the training pixels' ``mean`` and ``std``, with which
        :class:`~labkit.learn.OnnxAutoencoder` turns reconstructions into errors.
        """
        self._check_fitted()
        return OnnxSpec(self.net_.eval(), (1, self.size, self.size), ("gray",), ("reconstruction", "latent"),
                        "autoencoder", {"mean": self.mean_, "std": self.std_})

    def to_onnx(self, path):
        """:func:`~labkit.learn.export_onnx`: input "gray" (N, 1, 28, 28) in [0, 1], outputs "reconstruction", "latent".

        Run the file with :class:`~labkit.learn.OnnxAutoencoder` (OpenCV, no torch).

        Examples
        --------
        >>> from labkit.learn import load_onnx, pretrained_autoencoder
        >>> type(load_onnx(pretrained_autoencoder().to_onnx("ae.onnx"))).__name__
        'OnnxAutoencoder'
        """
        return export_onnx(self, path)
