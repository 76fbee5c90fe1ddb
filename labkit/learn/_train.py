"""The training loop shared by the CNN and the autoencoder: Adam, mini-batches, early stopping.

torch is imported inside the functions only.
"""

import copy
import time

import numpy as np

from labkit.errors import InputError
from labkit.learn._common import _NoBar, progress

__all__ = ["train_loop", "predict_batches"]


def train_loop(net, loss_fn, X, Y, val=None, lr=1e-3, batch_size=64, max_epochs=20, patience=3, seed=0,
               progress_bar=None, desc="training", min_delta=1e-4, augment=None, min_epochs=0, schedule=None,
               warmup=0.05, decay_epochs=None):
    """Train ``net`` with Adam on (X, Y) (numpy float32 arrays); early stopping on ``val`` = (Xv, Yv).

    Each epoch shuffles with a generator seeded from ``seed``; after ``patience`` epochs
    without a validation-loss improvement of ``min_delta`` training stops (never before
    ``min_epochs``: a network may sit on a plateau at chance for its first epochs) and the best
    weights are restored. Without ``val`` it runs ``max_epochs`` epochs. ``augment(x, generator)``, if
    given, transforms each training mini-batch (not the validation data).

    ``schedule``: None keeps Adam's learning rate at ``lr``; "cosine" sets it at every mini-batch
    to a linear warm-up from 0 over the first ``warmup`` fraction of the ``max_epochs`` epochs'
    steps, then half a cosine down to ``lr / 100`` at the end of epoch ``decay_epochs`` (default
    ``max_epochs``), where it stays. With ``decay_epochs`` below ``max_epochs`` the last epochs
    run at the floor rate, so early stopping can see the plateau: a run whose validation loss
    no longer improves at the smallest steps stops before the cap (converged); one that still
    improves runs into it.

    ``progress_bar`` (None: on a TTY or in a notebook) shows a ``tqdm.auto`` bar over the epochs
    with the training and validation loss of the latest epoch; it stays when training ends, and
    a line with the first and last training loss and the best validation loss is printed.

    Returns
    -------
    history : list of dict (epoch, train_loss, val_loss, seconds)
    best_epoch : int (1-based)
    """
    import torch  # lazy: torch (ml extra)

    Xt, Yt = torch.from_numpy(np.ascontiguousarray(X)), torch.from_numpy(np.ascontiguousarray(Y))
    images = Xt.ndim == 4
    if images:
        # channels-last convolutions run ~35-40 % faster on CPU (oneDNN); converted back at the end
        net.to(memory_format=torch.channels_last)
        Xt = Xt.contiguous(memory_format=torch.channels_last)
    if val is not None:
        Xv, Yv = torch.from_numpy(np.ascontiguousarray(val[0])), torch.from_numpy(np.ascontiguousarray(val[1]))
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    gen = torch.Generator().manual_seed(int(seed))
    n = len(Xt)
    if decay_epochs is not None and not (isinstance(decay_epochs, (int, np.integer)) and 1 <= decay_epochs <= max_epochs):
        raise InputError(f"decay_epochs must be a whole number of epochs in [1, max_epochs={max_epochs}] or None; "
                         f"got {decay_epochs!r}")
    rate = _schedule(schedule, lr, (decay_epochs or max_epochs) * -(-n // batch_size), warmup)
    step = 0
    history, best, best_state, best_epoch, bad = [], np.inf, None, 0, 0
    bar = progress(total=max_epochs, desc=desc, enabled=progress_bar, leave=True, unit="epoch")
    t0 = time.perf_counter()
    try:
        for epoch in range(1, max_epochs + 1):
            net.train()
            perm = torch.randperm(n, generator=gen)
            total = 0.0
            for i in range(0, n, batch_size):
                idx = perm[i:i + batch_size]
                if rate is not None:
                    for group in opt.param_groups:
                        group["lr"] = rate(step)
                    step += 1
                opt.zero_grad()
                xb = Xt[idx] if augment is None else augment(Xt[idx], gen)
                loss = loss_fn(net(xb), Yt[idx])
                loss.backward()
                opt.step()
                total += float(loss.detach()) * len(idx)
            rec = {"epoch": epoch, "train_loss": total / n, "val_loss": None,
                   "seconds": time.perf_counter() - t0}
            if val is not None:
                rec["val_loss"] = evaluate_loss(net, loss_fn, Xv, Yv, batch_size)
                if rec["val_loss"] < best - min_delta:
                    best, best_epoch, bad = rec["val_loss"], epoch, 0
                    best_state = copy.deepcopy(net.state_dict())
                else:
                    bad += 1
            history.append(rec)
            post = {"loss": f"{rec['train_loss']:.4f}"}
            if rec["val_loss"] is not None:
                post.update(val_loss=f"{rec['val_loss']:.4f}", best_epoch=best_epoch)
            bar.set_postfix(post, refresh=False)
            bar.update(1)
            if val is not None and bad >= patience and epoch >= min_epochs:
                bar.set_description(f"{desc} (stopped early: no better validation loss in {patience} epochs)")
                break
    finally:
        bar.close()
    if history and not isinstance(bar, _NoBar):
        # one plain line as well: a saved or exported notebook keeps it (a widget's final state is not saved)
        first, last = history[0], history[-1]
        line = (f"{desc}: {len(history)} epochs in {last['seconds']:.1f} s, training loss {first['train_loss']:.4f} "
                f"-> {last['train_loss']:.4f}")
        if val is not None:
            line += f", best validation loss {best:.4f} (epoch {best_epoch})"
        print(line)
    if best_state is not None:
        net.load_state_dict(best_state)
    else:
        best_epoch = len(history)
    if images:
        net.to(memory_format=torch.contiguous_format)
    net.eval()
    return history, best_epoch


def _schedule(name, lr, total, warmup):
    """The learning rate at step k (0-based) of ``total``, or None for a constant rate."""
    if name is None:
        return None
    if name != "cosine":
        raise InputError(f"schedule must be None or 'cosine'; got {name!r}")
    ramp = max(1, int(round(warmup * total)))

    def rate(k):
        if k < ramp:
            return lr * (k + 1) / ramp
        t = min(1.0, (k - ramp) / max(1, total - ramp))
        return lr / 100 + (lr - lr / 100) * 0.5 * (1 + np.cos(np.pi * t))
    return rate


def evaluate_loss(net, loss_fn, Xv, Yv, batch_size=256):
    import torch  # lazy: torch (ml extra)

    net.eval()
    total = 0.0
    with torch.no_grad():
        for i in range(0, len(Xv), batch_size):
            total += float(loss_fn(net(Xv[i:i + batch_size]), Yv[i:i + batch_size])) * len(Xv[i:i + batch_size])
    return total / len(Xv)


def predict_batches(fn, X, batch_size=256):
    """Apply a torch callable to a float32 numpy batch in chunks (no grad); numpy out (tuple-aware)."""
    import torch  # lazy: torch (ml extra)

    outs = []
    with torch.no_grad():
        for i in range(0, len(X), batch_size):
            o = fn(torch.from_numpy(np.ascontiguousarray(X[i:i + batch_size])))
            outs.append(tuple(t.numpy() for t in o) if isinstance(o, tuple) else o.numpy())
    if isinstance(outs[0], tuple):
        return tuple(np.concatenate(k) for k in zip(*outs))
    return np.concatenate(outs)
