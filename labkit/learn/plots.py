"""Figures of [ParallelScara] §4: training curves (Fig 19), reconstructions (Fig 20), latent images (Fig 21).

matplotlib is imported inside each function (extra ``viz``).
"""

import numpy as np

from labkit.errors import InputError

__all__ = ["plot_training", "plot_reconstructions", "plot_latent_images"]


def plot_training(history, ax=None, title="training"):
    """Training and validation loss per epoch ([ParallelScara] Fig 19) from a model's ``history_``."""
    import matplotlib.pyplot as plt

    if not history:
        raise InputError("history is empty: fit the model first")
    if ax is None:
        _, ax = plt.subplots(figsize=(4.5, 3))
    ep = [h["epoch"] for h in history]
    ax.plot(ep, [h["train_loss"] for h in history], "o-", label="training")
    if history[0].get("val_loss") is not None:
        ax.plot(ep, [h["val_loss"] for h in history], "s-", label="validation")
    ax.set_xlabel("epoch")
    ax.set_ylabel("loss")
    ax.set_title(title)
    ax.legend()
    return ax


def plot_reconstructions(originals, reconstructions, n=8, title="input (top) and reconstruction (bottom)"):
    """Two rows of greyscale images ([ParallelScara] Fig 20). ``originals`` (N, 1, s, s) or (N, s, s)."""
    import matplotlib.pyplot as plt

    A = np.asarray(originals).reshape(len(originals), *np.asarray(originals).shape[-2:])
    B = np.asarray(reconstructions).reshape(len(reconstructions), *np.asarray(reconstructions).shape[-2:])
    n = min(n, len(A), len(B))
    if n == 0:
        raise InputError("no images to plot")
    fig, axes = plt.subplots(2, n, figsize=(1.2 * n, 2.6), squeeze=False)
    for i in range(n):
        for r, img in enumerate((A[i], B[i])):
            axes[r, i].imshow(img, cmap="gray", vmin=0, vmax=1)
            axes[r, i].axis("off")
    fig.suptitle(title)
    return fig


def plot_latent_images(latent_good, latent_bad, n=6, title="latent images: good (top), defective (bottom)"):
    """Latent images (N, L, 7, 7) of good and defective parts, the L channels side by side ([ParallelScara] Fig 21)."""
    import matplotlib.pyplot as plt

    G, D = np.asarray(latent_good), np.asarray(latent_bad)
    if G.ndim != 4 or D.ndim != 4:
        raise InputError(f"latent images must be (N, L, h, w); got {G.shape} and {D.shape}")
    n = min(n, len(G), len(D))
    vmax = max(G[:n].max(), D[:n].max(), 1e-6)
    fig, axes = plt.subplots(2, n, figsize=(1.6 * n, 2.8), squeeze=False)
    for i in range(n):
        for r, Z in enumerate((G[i], D[i])):
            mosaic = np.concatenate(list(Z), axis=1)        # L channels side by side
            axes[r, i].imshow(mosaic, cmap="magma", vmin=0, vmax=vmax)
            axes[r, i].axis("off")
    fig.suptitle(title)
    return fig
