"""Shared helpers of labkit.learn: the fast switch, torch determinism, progress bars.

Nothing here imports torch at module level.
"""

import contextlib
import os
import sys


__all__ = ["fast_mode", "torch_seeded", "progress", "require_torch", "DEFAULT_THREADS"]

#: torch intra-op threads of labkit's trainers: one. On two *idle* cores a second thread makes an
#: epoch of the Fig 16 CNN about 1.9x faster; on two *busy* ones (a browser, Jupyter, another
#: kernel, a grader running several notebooks) torch's threads spin at every barrier waiting for
#: a core: measured on the course's 2-core machine while other notebooks ran, the CNN then spent
#: 6x the CPU time and 4x the wall time per epoch on 2 threads than on 1, the autoencoder 15x
#: the wall time -- a 25-epoch tutorial training took over 15 minutes instead of about a minute.
#: One thread is never more than 2x slower. Pass ``threads=2`` on an idle machine.
DEFAULT_THREADS = 1


def fast_mode():
    """True when ``LABKIT_FAST`` is set to something other than '', '0' or 'false'.

    Notebooks and tests use it to shorten *training* (fewer parts, fewer epochs); checks stay the same.
    """
    return os.environ.get("LABKIT_FAST", "").strip().lower() not in ("", "0", "false", "no")


def require_torch(what="training"):
    """Import torch or raise a clear error naming the ``ml`` extra."""
    try:
        import torch  # lazy: torch (ml extra)
    except ImportError as exc:  # pragma: no cover - CI has torch
        raise ImportError(f"{what} needs PyTorch: pip install 'labkit-robotics[ml]' "
                          "(inference alone runs without it: labkit.learn.load_onnx)") from exc
    return torch


def torch_threads(threads):
    """``threads``, capped by ``OMP_NUM_THREADS`` when that is set to a number.

    Grading kernels run with ``OMP_NUM_THREADS=1`` so that parallel kernels do not fight for
    the cores; asking torch for more threads there made a 5 s training cell take 100 s with
    two kernels on two cores.
    """
    n = int(threads)
    cap = os.environ.get("OMP_NUM_THREADS", "").strip()
    return min(n, int(cap)) if cap.isdigit() and int(cap) > 0 else n


@contextlib.contextmanager
def torch_seeded(seed, threads=DEFAULT_THREADS):
    """Run a block with torch seeded, deterministic algorithms on and ``threads`` intra-op threads.

    ``threads`` is capped by ``OMP_NUM_THREADS`` (:func:`torch_threads`). Restores the previous
    thread count and determinism flag afterwards, so a lab that trains does not change the
    rest of the kernel.
    """
    torch = require_torch()
    old_threads = torch.get_num_threads()
    old_det = torch.are_deterministic_algorithms_enabled()
    torch.set_num_threads(torch_threads(threads))
    torch.use_deterministic_algorithms(True)
    torch.manual_seed(int(seed))
    try:
        yield torch
    finally:
        torch.set_num_threads(old_threads)
        torch.use_deterministic_algorithms(old_det)


def progress(iterable=None, total=None, desc=None, enabled=None, leave=False, **kw):
    """A ``tqdm.auto`` bar, shown only on a TTY or in a notebook (``enabled=None``); a plain iterator without tqdm.

    ``tqdm.auto`` draws a widget in Jupyter and a text bar elsewhere (a headless run, a
    terminal). ``leave=True`` keeps the finished bar, e.g. the last epoch's loss of a training.
    """
    if enabled is None:
        enabled = _interactive()
    if not enabled:
        return _NoBar(iterable, total)
    try:
        from tqdm.auto import tqdm  # lazy: tqdm (ml/grading extra)
    except ImportError:  # pragma: no cover
        return _NoBar(iterable, total)
    return tqdm(iterable, total=total, desc=desc, leave=leave, **kw)


def _interactive():
    if "ipykernel" in sys.modules and os.environ.get("LABKIT_FAST") is None and not os.environ.get("CI"):
        return True
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


class _NoBar:
    def __init__(self, iterable, total):
        self.iterable = iterable if iterable is not None else range(total or 0)

    def __iter__(self):
        return iter(self.iterable)

    def update(self, n=1):
        pass

    def set_postfix(self, *a, **k):
        pass

    def set_description(self, *a, **k):
        pass

    def close(self):
        pass
