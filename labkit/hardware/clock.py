"""Clocks for step timing: the real monotonic clock and a fake one for tests.

Every timed loop in :mod:`labkit.hardware` works against *absolute deadlines*
on a clock object with two methods,

- ``now()`` -> seconds (float, monotonic), and
- ``sleep_until(t)`` -> returns once ``now() >= t``,

so a late wake-up does not push every later step back (no accumulating sleep
drift). :class:`MonotonicClock` is the one for real hardware and benchmarks;
:class:`FakeClock` jumps instead of sleeping, so a 10 000-step move on the mock
takes milliseconds in a test while the recorded pin timeline still shows the
commanded timing exactly.
"""

import heapq
import time

__all__ = ["MonotonicClock", "FakeClock", "default_clock"]


class MonotonicClock:
    """``time.monotonic`` with a precise ``sleep_until``.

    Parameters
    ----------
    spin_s : float
        The last ``spin_s`` seconds before a deadline are busy-waited instead of
        slept (``time.sleep`` on Linux overshoots by 50-100 us, a fifth of a
        step period at 2 kHz). Busy-waiting keeps one core busy during a move.

    Examples
    --------
    >>> from labkit.hardware import MonotonicClock
    >>> clock = MonotonicClock()
    >>> t0 = clock.now()
    >>> clock.sleep_until(t0 + 0.002)           # an absolute deadline, 2 ms ahead
    >>> clock.now() - t0 >= 0.002
    True
    """

    fake = False

    def __init__(self, spin_s=2e-4):
        self.spin_s = float(spin_s)
        self.now = time.monotonic

    def sleep_until(self, t):
        """Return once ``time.monotonic() >= t`` (t in seconds)."""
        remaining = t - time.monotonic()
        if remaining > self.spin_s:
            time.sleep(remaining - self.spin_s)
        while time.monotonic() < t:
            pass

    def sleep(self, dt):
        """Sleep ``dt`` seconds (relative; prefer :meth:`sleep_until` in loops)."""
        self.sleep_until(time.monotonic() + dt)

    def __repr__(self):
        return f"MonotonicClock(spin_s={self.spin_s})"


class FakeClock:
    """A clock that advances only when slept on: ``sleep_until(t)`` sets the time to ``t``.

    Parameters
    ----------
    start : float
        Initial time in seconds.
    tick : float, optional
        Seconds added on every ``now()`` call, to model the time that the code
        itself takes; keep it 0 (the default) for exact timelines.

    Notes
    -----
    ``call_at(t, fn)`` schedules ``fn()`` for the moment the clock passes
    ``t``; tests use it to press the e-stop button in the middle of a move.

    Examples
    --------
    >>> from labkit.hardware import FakeClock
    >>> clock = FakeClock(start=1.0)
    >>> clock.call_at(1.5, lambda: print("e-stop at", clock.t))
    >>> clock.sleep_until(2.0)                   # jumps, firing the event on the way
    e-stop at 1.5
    >>> clock.now()
    2.0
    >>> FakeClock(tick=1e-3).now()               # each now() costs 1 ms
    0.001
    """

    fake = True

    def __init__(self, start=0.0, tick=0.0):
        self.t = float(start)
        self.tick = float(tick)
        self._events = []
        self._n = 0

    def now(self):
        """Current fake time, seconds."""
        self.t += self.tick
        return self.t

    def sleep_until(self, t):
        """Jump to ``t`` (never backwards), firing the ``call_at`` events on the way."""
        while self._events and self._events[0][0] <= t:
            te, _, fn = heapq.heappop(self._events)
            self.t = max(self.t, te)
            fn()
        self.t = max(self.t, float(t))

    def sleep(self, dt):
        """Advance by ``dt`` seconds."""
        self.sleep_until(self.t + dt)

    def call_at(self, t, fn):
        """Run ``fn()`` when the clock first reaches time ``t`` (seconds)."""
        self._n += 1
        heapq.heappush(self._events, (float(t), self._n, fn))

    def __repr__(self):
        return f"FakeClock(t={self.t})"


def default_clock():
    """The real monotonic clock (what hardware and benchmarks use)."""
    return MonotonicClock()
