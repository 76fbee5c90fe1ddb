"""Figures of [ParallelScara] §4: training curves (Fig 19), reconstructions (Fig 20), latent images (Fig 21),
the t-SNE embedding of the latent space (Figs 22-24).

Images are drawn with pixel axes (``u (pixels)`` to the right, ``v (pixels)`` down, the image
convention of labkit.vision): the outer row and column of a grid carry the labels. Each
function draws on ``ax`` when given, else on a new figure; empty or misshapen input raises
:class:`~labkit.errors.InputError`. matplotlib is imported inside each function (extra ``viz``).
"""

import numpy as np

from labkit.errors import InputError

__all__ = ["plot_training", "plot_reconstructions", "plot_latent_images", "plot_embedding", "pixel_axes"]


def pixel_axes(axes, shape=None, unit="pixels", fontsize=7):
    """Label a grid of image axes once: ``u (unit)`` under the bottom row, ``v (unit)`` left of the left column.

    Parameters
    ----------
    axes : matplotlib.axes.Axes or array of them, shape (rows, cols)
        The image axes.
    shape : (int, int), optional
        Image (h, w) in pixels: ticks at the first and last pixel only, so that small thumbnails
        stay readable. None keeps matplotlib's ticks.
    unit : str
        What the axes count, e.g. "pixels" or "latent px".
    fontsize : float
        Size of the labels and tick labels, points.

    Returns
    -------
    axes
        ``axes``, the inner ones without tick labels.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> from labkit.learn import pixel_axes
    >>> fig, axes = plt.subplots(2, 3)
    >>> for ax in axes.flat:
    ...     _ = ax.imshow(np.zeros((28, 28)), cmap="gray")
    >>> _ = pixel_axes(axes, (28, 28))
    >>> axes[1, 0].get_xlabel(), axes[1, 0].get_ylabel(), axes[0, 1].get_ylabel()
    ('u (pixels)', 'v (pixels)', '')
    >>> [float(t) for t in axes[1, 0].get_xticks()]        # first and last pixel
    [0.0, 27.0]
    >>> plt.close(fig)
    """
    A = np.atleast_2d(np.asarray(axes, dtype=object))
    rows, cols = A.shape
    for r in range(rows):
        for c in range(cols):
            ax = A[r, c]
            if shape is not None:
                h, w = shape[:2]
                ax.set_xticks([0, w - 1])
                ax.set_yticks([0, h - 1])
            ax.tick_params(labelsize=fontsize, length=2, pad=1)
            if r == rows - 1:
                ax.set_xlabel(f"u ({unit})", fontsize=fontsize, labelpad=0)
            else:
                ax.set_xticklabels([])
            if c == 0:
                ax.set_ylabel(f"v ({unit})", fontsize=fontsize, labelpad=0)
            else:
                ax.set_yticklabels([])
    return axes


def plot_training(history, ax=None, title="training", ylabel="loss (mean per image)"):
    """Training and validation loss per epoch ([ParallelScara] Fig 19) from a model's ``history_``.

    Parameters
    ----------
    history : list of dict
        One dict per epoch with ``epoch``, ``train_loss`` and ``val_loss`` (None without
        validation data): the ``history_`` of a fitted :class:`~labkit.learn.DefectCNN` or
        :class:`~labkit.learn.ConvAutoencoder`.
    ax : matplotlib.axes.Axes, optional
        4.5 x 3 inches when new.
    title : str
        The axes' title.
    ylabel : str
        Names the loss and its unit, e.g. "cross-entropy (nats per image)" for the CNN,
        "MSE (standardised grey levels²)" for the autoencoder.

    Returns
    -------
    matplotlib.axes.Axes
        One line per loss, epochs on x.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from labkit.learn import plot_training
    >>> history = [{"epoch": 1, "train_loss": 0.69, "val_loss": 0.70},
    ...            {"epoch": 2, "train_loss": 0.41, "val_loss": 0.45}]
    >>> ax = plot_training(history, ylabel="cross-entropy (nats per image)")
    >>> [line.get_label() for line in ax.get_lines()]
    ['training', 'validation']
    >>> plt.close(ax.figure)
    """
    import matplotlib.pyplot as plt  # lazy: matplotlib (viz extra)

    if not history:
        raise InputError("history is empty: fit the model first")
    if ax is None:
        _, ax = plt.subplots(figsize=(4.5, 3))
    ep = [h["epoch"] for h in history]
    ax.plot(ep, [h["train_loss"] for h in history], "o-", label="training")
    if history[0].get("val_loss") is not None:
        ax.plot(ep, [h["val_loss"] for h in history], "s-", label="validation")
    ax.set_xlabel("epoch")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend()
    return ax


def plot_reconstructions(originals, reconstructions, n=8, title="input (top) and reconstruction (bottom)"):
    """Two rows of greyscale images, inputs above their reconstructions ([ParallelScara] Fig 20).

    Parameters
    ----------
    originals : array_like, shape (N, 1, s, s) or (N, s, s)
        Autoencoder inputs, greyscale in [0, 1] (:meth:`ConvAutoencoder.prepare <labkit.learn.ConvAutoencoder.prepare>`).
    reconstructions : array_like, shape (N, 1, s, s) or (N, s, s)
        Their reconstructions in the same units (:meth:`~labkit.learn.ConvAutoencoder.reconstruct`).
    n : int
        How many pairs to show (at most N).
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
        Two rows of ``n`` image axes (:func:`pixel_axes`).

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> from labkit.learn import plot_reconstructions
    >>> X = np.random.default_rng(0).uniform(0, 1, (5, 1, 28, 28))
    >>> fig = plot_reconstructions(X, X[:, 0] * 0.9, n=4)
    >>> len(fig.axes)
    8
    >>> plt.close(fig)
    """
    A = np.asarray(originals).reshape(len(originals), *np.asarray(originals).shape[-2:])
    B = np.asarray(reconstructions).reshape(len(reconstructions), *np.asarray(reconstructions).shape[-2:])
    n = min(n, len(A), len(B))
    if n == 0:
        raise InputError("no images to plot")
    return _two_rows(A[:n], B[:n], (1.3 * n + 0.4, 3.0), title, cmap="gray", vmin=0, vmax=1)


def plot_latent_images(latent_good, latent_bad, n=6, title="latent images: good (top), defective (bottom)"):
    """Latent images of good and defective parts, the L channels tiled in one mosaic ([ParallelScara] Fig 21).

    Parameters
    ----------
    latent_good, latent_bad : array_like, shape (N, L, h, w)
        Latent images (:meth:`~labkit.learn.ConvAutoencoder.latent_images`: L x 7 x 7) of good
        and of defective parts; one colour scale (0 black) for both rows.
    n : int
        Parts per row (at most the smaller N).
    title : str
        The figure's title (the channel layout is added below it).

    Returns
    -------
    matplotlib.figure.Figure
        Good parts in the top row, defective ones below.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> from labkit.learn import plot_latent_images
    >>> rng = np.random.default_rng(0)
    >>> fig = plot_latent_images(rng.uniform(0, 2, (3, 4, 7, 7)), rng.uniform(0, 1, (3, 4, 7, 7)), n=3)
    >>> len(fig.axes), fig.axes[0].images[0].get_array().shape     # 4 channels tiled 2 x 2
    (6, (15, 15))
    >>> plt.close(fig)
    """
    G, D = np.asarray(latent_good), np.asarray(latent_bad)
    if G.ndim != 4 or D.ndim != 4:
        raise InputError(f"latent images must be (N, L, h, w); got {G.shape} and {D.shape}")
    n = min(n, len(G), len(D))
    if n == 0:
        raise InputError("no latent images to plot")
    vmax = max(G[:n].max(), D[:n].max(), 1e-6)
    L, h, w = G.shape[1:]
    cols = int(np.ceil(np.sqrt(L)))
    rows = int(np.ceil(L / cols))

    def mosaic(Z):
        """The L channels tiled rows x cols, one blank (NaN) pixel between them."""
        M = np.full((rows * (h + 1) - 1, cols * (w + 1) - 1), np.nan)
        for k, z in enumerate(Z):
            r, c = divmod(k, cols)
            M[r * (h + 1):r * (h + 1) + h, c * (w + 1):c * (w + 1) + w] = z
        return M

    return _two_rows([mosaic(Z) for Z in G[:n]], [mosaic(Z) for Z in D[:n]], (1.5 * n + 0.5, 3.4),
                     f"{title}\n({L} channels of {h}x{w}, tiled {rows}x{cols}; black = 0)", {"fontsize": 9},
                     unit="latent px", cmap="magma", vmin=0, vmax=vmax)


def _two_rows(top, bottom, figsize, title, title_kw=None, unit="pixels", **imshow):
    """A figure of two rows of images, ``top[i]`` above ``bottom[i]``, labelled by :func:`pixel_axes`."""
    import matplotlib.pyplot as plt  # lazy: matplotlib (viz extra)

    fig, axes = plt.subplots(2, len(top), figsize=figsize, squeeze=False)
    for i, pair in enumerate(zip(top, bottom)):
        for r, img in enumerate(pair):
            axes[r, i].imshow(img, **imshow)
    pixel_axes(axes, np.shape(top[0]), unit=unit)
    fig.suptitle(title, **(title_kw or {}))
    fig.tight_layout()
    return fig


def plot_embedding(E, labels, ax=None, names=("good", "defective"), colors=("tab:blue", "tab:red"), centre=None,
                   title="t-SNE of the latent space", s=5):
    """Scatter a 2-D or 3-D embedding ([ParallelScara] Figs 22-24) by class.

    t-SNE coordinates have no unit: only distances between the points mean something (and only
    locally).

    Parameters
    ----------
    E : array_like, shape (n, 2) or (n, 3)
        The embedding (:attr:`TSNERadiusRule.embedding_ <labkit.learn.TSNERadiusRule>`).
    labels : array_like of int, shape (n,)
        Class per point: 0 good, 1 defective (index into ``names`` and ``colors``).
    ax : matplotlib.axes.Axes, optional
        A 3-D axes for a 3-D embedding.
    names : sequence of str
        Class names for the legend (with each class's count).
    colors : sequence of str
        Matplotlib colours, one per class ([ParallelScara]: good blue, defective red).
    centre : array_like, shape (d,), optional
        Drawn as a black cross: the radius rule's cluster centre (``centre_``).
    title : str
        The axes' title.
    s : float
        Marker size, points².

    Returns
    -------
    matplotlib.axes.Axes
        Axes "t-SNE 1", "t-SNE 2" (, "t-SNE 3"), no unit.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> from labkit.learn import plot_embedding
    >>> rng = np.random.default_rng(0)
    >>> E = np.vstack([rng.normal(0, 1, (20, 3)), rng.normal(5, 1, (5, 3))])
    >>> ax = plot_embedding(E, np.r_[np.zeros(20, int), np.ones(5, int)], centre=E[:20].mean(axis=0))
    >>> [t.get_text() for t in ax.get_legend().get_texts()]
    ['good (20)', 'defective (5)', 'cluster centre']
    >>> plt.close(ax.figure)
    """
    import matplotlib.pyplot as plt  # lazy: matplotlib (viz extra)

    E = np.asarray(E, float)
    labels = np.asarray(labels)
    if E.ndim != 2 or E.shape[1] not in (2, 3) or len(E) != len(labels):
        raise InputError(f"E must be (n, 2) or (n, 3) with one label per row; got {E.shape} and {labels.shape}")
    d = E.shape[1]
    if ax is None:
        fig = plt.figure(figsize=(5.2, 4.4))
        ax = fig.add_subplot(projection="3d" if d == 3 else None)
    for c, (name, col) in enumerate(zip(names, colors)):
        m = labels == c
        ax.scatter(*E[m].T, s=s, c=col, label=f"{name} ({int(m.sum())})")
    if centre is not None:
        ax.scatter(*np.asarray(centre, float).reshape(d, 1), s=80, c="k", marker="x", label="cluster centre")
    ax.set_xlabel("t-SNE 1 (no unit)")
    ax.set_ylabel("t-SNE 2 (no unit)")
    if d == 3:
        ax.set_zlabel("t-SNE 3 (no unit)")
    ax.tick_params(labelsize=7)
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="upper left")
    return ax
