"""Numbers as an example prints them: rounded, and the same on every CPU.

A computed coordinate that is zero in exact arithmetic comes out of floating point as a tiny
residue (``-1.2e-17``) or as a signed zero, and which sign it gets depends on the order the
machine added the terms in: numpy's BLAS picks a different kernel on a different CPU (an AMD
EPYC's Haswell kernels, a Raspberry Pi's Cortex-A53 ones), so ``np.round(x, 4)`` prints
``-0.`` on one machine and ``0.`` on the next. :func:`rounded` rounds and then writes every
zero as ``+0.0``, so what a docstring, a notebook check or a message shows does not depend on
the machine it ran on.

Only numpy is imported here, so ``import labkit`` stays light.
"""

import operator

import numpy as np

from labkit.errors import InputError

__all__ = ["rounded"]


def rounded(x, decimals=4):
    """``x`` rounded to ``decimals`` places, with every zero (``-0.0`` included) written as ``0.0``.

    ``np.round(x, decimals) + 0.0``: adding ``+0.0`` turns ``-0.0`` into ``+0.0`` (IEEE 754) and
    leaves every other number as it is.

    Parameters
    ----------
    x : float or array_like
        The number or numbers, any shape (units are the caller's).
    decimals : int, optional
        Places after the decimal point (default 4); negative rounds to tens, hundreds...

    Returns
    -------
    float or ndarray
        A Python float for a scalar ``x``, else a float array of ``x``'s shape.

    Raises
    ------
    InputError
        If ``x`` is not numeric or ``decimals`` is not an integer.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit import rounded
    >>> np.round([-1.2e-17, 0.12], 4)          # a residue keeps its sign: machine-dependent
    array([-0.  ,  0.12])
    >>> rounded([-1.2e-17, 0.12], 4)
    array([0.  , 0.12])
    >>> rounded(-0.0), rounded(2 / 3, 3), rounded(1234.5, -2)
    (0.0, 0.667, 1200.0)
    """
    try:
        places = operator.index(decimals)
    except TypeError:
        raise InputError(f"decimals must be an integer number of places; got {decimals!r}") from None
    try:
        if isinstance(x, (str, bytes)):
            raise TypeError
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"rounded needs a number or an array of numbers; got {x!r}") from None
    out = np.round(a, places) + 0.0
    return float(out) if out.ndim == 0 else out
