"""Helpers for the checks in the labs' test cells.

The labs' setup cells import them (``from labkit.grading.testing import
expect_raises``) rather than each lab pasting its own copy, so the
solution, the student's exercise and the grader run the same code. Standard
library only: a grading kernel imports this module once per submission.
"""

__all__ = ["expect_raises"]

_REPR_LIMIT = 80


def _name(fn):
    """How a message names the callable ``fn`` (``ParallelScara.ikine``, ``geometric_ik`` ...)."""
    name = getattr(fn, "__qualname__", None)
    if not isinstance(name, str) or "<locals>" in name:
        name = getattr(fn, "__name__", None)
    return name if isinstance(name, str) else _short_repr(fn)


def _exception_names(exc_type):
    if isinstance(exc_type, tuple):
        return " or ".join(t.__name__ for t in exc_type)
    return exc_type.__name__


def _short_repr(value, limit=_REPR_LIMIT):
    """``repr(value)`` on one line, cut to ``limit`` characters (a broken ``__repr__`` is named, not raised)."""
    try:
        text = " ".join(repr(value).split())
    except Exception:  # noqa: BLE001 - a student's object may break repr; the message must still come
        return f"a {type(value).__name__} object"
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _is_exception_class(t):
    return isinstance(t, type) and issubclass(t, BaseException)


def expect_raises(exc_type, fn, *args, **kwargs):
    """Call ``fn(*args, **kwargs)`` and return the exception it raises, which must be an ``exc_type``.

    A test cell uses it to check that an answer refuses bad input, and may
    then look at the message::

        err = expect_raises(JointLimitError, check_limits, q_bad, arm.qlim, ARM_NAMES)
        assert "elbow" in str(err)

    Parameters
    ----------
    exc_type : type or tuple of type
        The exception class (or classes) expected; subclasses count, as in ``except``.
    fn : callable
        What to call.
    *args, **kwargs
        Passed to ``fn``.

    Returns
    -------
    exc : BaseException
        The exception ``fn`` raised.

    Raises
    ------
    AssertionError
        If ``fn`` returns instead of raising; the message names ``fn``, the
        exception expected and what ``fn`` returned, e.g. ``geometric_ik
        should raise UnreachableError here, but it returned array([0.1, 0.2])``.
    TypeError
        If ``exc_type`` is not an exception class or a tuple of them.

    Notes
    -----
    An exception of another type is not caught: it propagates unchanged, so
    the test fails with the student's own error and traceback.

    Examples
    --------
    >>> import math
    >>> from labkit.grading.testing import expect_raises
    >>> err = expect_raises(ValueError, math.sqrt, -1.0)
    >>> type(err).__name__
    'ValueError'
    >>> expect_raises((ValueError, TypeError), int, "twelve")
    ValueError("invalid literal for int() with base 10: 'twelve'")
    >>> expect_raises(ValueError, math.sqrt, 4.0)
    Traceback (most recent call last):
    ...
    AssertionError: sqrt should raise ValueError here, but it returned 2.0
    """
    types = exc_type if isinstance(exc_type, tuple) else (exc_type,)
    if not types or not all(_is_exception_class(t) for t in types):
        raise TypeError(f"expect_raises needs an exception class or a tuple of them, not {_short_repr(exc_type)} "
                        "(call it as expect_raises(ErrorType, fn, *args, **kwargs))")
    try:
        value = fn(*args, **kwargs)
    except exc_type as exc:
        return exc
    raise AssertionError(f"{_name(fn)} should raise {_exception_names(exc_type)} here, "
                         f"but it returned {_short_repr(value)}")
