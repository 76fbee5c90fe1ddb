"""Synchronised multi-axis moves: Bresenham interleaving, trapezoidal timing, deadlines.

[ParallelScara]'s motorSync (§3, Appendix Fig A.2) moves two steppers so that they
arrive together: the axis with more steps takes ``dStep = stepsL / stepsR``
steps per step of the other. Generalised here to 2-3 (or more) axes: the axis
with the most steps (N) sets the tick rate, and every other axis with d steps
steps on the ticks where the Bresenham line from (0, 0) to (N - 1, d - 1)
rises, so every axis takes its first step on tick 0 and its last on tick N - 1.

A move is planned whole (steps, directions, tick times, limit checks) before
the first pulse; execution waits for absolute deadlines ``t0 + t_k`` on the
robot's clock, so sleep overshoot never accumulates.
"""

import math

import numpy as np

from labkit.errors import ConfigError, EStopError, InputError

__all__ = ["bresenham_ticks", "sync_schedule", "tick_times", "MovePlan", "plan_move", "execute", "EStopError"]


def bresenham_ticks(d, n):
    """Ticks, strictly increasing, of an axis with ``|d|`` steps out of ``n >= |d|``: the module docstring's line.

    Step j falls on tick ``round(j (n - 1) / (d - 1))`` (halves up); a single step falls on the last tick.

    Parameters
    ----------
    d : int
        Steps of this axis (the sign is ignored).
    n : int
        Ticks of the move (the steps of the axis with the most).

    Returns
    -------
    ndarray of int64, shape (abs(d),)

    Examples
    --------
    >>> from labkit.hardware import bresenham_ticks
    >>> bresenham_ticks(3, 7), bresenham_ticks(-1, 5)
    (array([0, 3, 6]), array([4]))
    """
    d, n = int(abs(d)), int(n)
    if d > n:
        raise InputError(f"abs(d) must be at most n (one step a tick at most): an axis cannot take {d} steps "
                         f"in {n} ticks")
    if d == 0:
        return np.zeros(0, dtype=np.int64)
    if d == 1:
        return np.array([n - 1], dtype=np.int64)
    j = np.arange(d, dtype=np.int64)
    return (2 * j * (n - 1) + (d - 1)) // (2 * (d - 1))


def sync_schedule(deltas):
    """Which axes step on each tick, bool (N, n_axes), N = max |delta| (generalised motorSync, [ParallelScara]).

    Parameters
    ----------
    deltas : sequence of int
        Signed steps per axis; column i holds ``abs(deltas[i])`` True values.

    Returns
    -------
    ndarray of bool, shape (N, n_axes)

    Examples
    --------
    The left motor takes 4 steps while the right takes 2, and both arrive together:

    >>> from labkit.hardware import sync_schedule
    >>> sync_schedule([4, -2]).astype(int)
    array([[1, 1],
           [1, 0],
           [1, 0],
           [1, 1]])
    """
    deltas = [int(v) for v in deltas]
    n = max((abs(v) for v in deltas), default=0)
    out = np.zeros((n, len(deltas)), dtype=bool)
    for i, v in enumerate(deltas):
        out[bresenham_ticks(v, n), i] = True
    return out


def tick_times(n, rate_hz, accel=None, start_rate_hz=None):
    """Times (n,) s of ``n`` ticks from the first, non-decreasing: constant ``rate_hz`` or a trapezoid.

    With ``accel`` (steps/s^2) the rate ramps from ``start_rate_hz`` (default ``rate_hz / 10``): step k
    is reached at ``t_k = (sqrt(v0^2 + 2 a k) - v0) / a`` (D. Austin, "Generate stepper-motor speed
    profiles in real time", 2005) and the deceleration mirrors it, so a short move becomes a triangle.

    Parameters
    ----------
    n : int
        Number of ticks.
    rate_hz : float
        Cruise rate, steps/s of the axis with the most steps.
    accel : float, optional
        Acceleration, steps/s^2 (None: constant rate).
    start_rate_hz : float, optional
        Rate of the first interval with ``accel``.

    Returns
    -------
    ndarray, shape (n,)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.hardware import tick_times
    >>> t = tick_times(200, rate_hz=2000, accel=20000)
    >>> np.round(np.diff(t)[[0, 99, -1]] * 1e3, 3)   # ms: ramp up, cruise at 0.5 ms, ramp down
    array([4.142, 0.5  , 4.142])
    """
    if not (rate_hz > 0 and math.isfinite(rate_hz)):
        raise ConfigError(f"step rate {rate_hz!r} Hz must be positive and finite")
    m = max(int(n) - 1, 0)
    if accel is None:
        dt = np.full(m, 1.0 / rate_hz)
    else:
        if not accel > 0:
            raise ConfigError(f"acceleration {accel!r} steps/s^2 must be positive (or None)")
        v0 = rate_hz / 10 if start_rate_hz is None else float(start_rate_hz)
        k = np.arange(m + 1, dtype=float)
        t = (np.sqrt(v0 ** 2 + 2 * accel * k) - v0) / accel
        up = np.maximum(np.diff(t), 1.0 / rate_hz)
        i = np.arange(m)
        dt = up[np.minimum(i, m - 1 - i)] if m else up[:0]
    return np.concatenate([[0.0], np.cumsum(dt)]) if n else np.zeros(0)


class MovePlan:
    """A checked move: signed steps per axis, the tick schedule and tick times; :func:`plan_move` builds one.

    Parameters
    ----------
    steppers : sequence of Stepper
        The axes, in the order of ``deltas``.
    deltas : sequence of int
        Signed steps per axis.
    schedule, times : ndarray
        :func:`sync_schedule`'s (N, n_axes) and :func:`tick_times`' (N,) s.
    label : str, optional
        A name shown in the printed plan.
    rate_hz : float, optional
        The tick rate; sets ``first_interval`` for a one-tick move.

    Attributes
    ----------
    start_steps : list of int
        Each axis's ``position_steps`` when the plan was made.

    Examples
    --------
    >>> from labkit.hardware import A4988, FakeClock, PinBank, Stepper, make_factory, plan_move
    >>> clock = FakeClock()
    >>> bank = PinBank(make_factory("mock", clock))
    >>> left = Stepper(A4988(bank.output(17), bank.output(27), clock=clock), name="left")
    >>> right = Stepper(A4988(bank.output(23), bank.output(24), clock=clock), name="right")
    >>> print(plan_move([left, right], [8, -4], rate_hz=1000))          # 8 ticks, 7 ms from first to last
    move plan: 8 ticks, 0.007 s
      axis            from deg    to deg    steps  dir
      left               0.000     0.900        8    +
      right              0.000    -0.450       -4    -
    """

    def __init__(self, steppers, deltas, schedule, times, label="", rate_hz=None):
        self.steppers, self.deltas, self.schedule, self.times = list(steppers), list(deltas), schedule, times
        #: gap (s) kept before the first tick after a driver's previous step
        self.first_interval = float(times[1] - times[0]) if len(times) > 1 else 1.0 / (rate_hz or 1000.0)
        self.label = label
        self.start_steps = [st.position_steps for st in self.steppers]

    @property
    def duration(self):
        """Seconds from the first to the last tick."""
        return float(self.times[-1]) if len(self.times) else 0.0

    @property
    def targets(self):
        """Joint angles (rad) after the move, one per axis."""
        return [s.steps_to_angle(p + d) for s, p, d in zip(self.steppers, self.start_steps, self.deltas)]

    def rows(self):
        """One dict per axis: name, from_deg, to_deg, steps, direction, pulses."""
        out = []
        for s, p, d, t in zip(self.steppers, self.start_steps, self.deltas, self.targets):
            out.append({"axis": s.name, "from_deg": math.degrees(s.steps_to_angle(p)), "to_deg": math.degrees(t),
                        "steps": d, "direction": "+" if d > 0 else ("-" if d < 0 else "0"), "pulses": abs(d)})
        return out

    def __str__(self):
        head = f"move plan{(' (' + self.label + ')') if self.label else ''}: {len(self.times)} ticks, " \
               f"{self.duration:.3f} s"
        lines = [head, f"  {'axis':<14}{'from deg':>10}{'to deg':>10}{'steps':>9}{'dir':>5}"]
        for r in self.rows():
            lines.append(f"  {r['axis']:<14}{r['from_deg']:>10.3f}{r['to_deg']:>10.3f}{r['steps']:>9d}"
                         f"{r['direction']:>5}")
        return "\n".join(lines)

    __repr__ = __str__


def plan_move(steppers, deltas, rate_hz, accel=None, start_rate_hz=None, label=""):
    """Check every axis's end position against its soft limits, then plan the synchronised move by ``deltas``;
    drives nothing.

    Parameters
    ----------
    steppers : sequence of Stepper
        The axes to move.
    deltas : sequence of int
        Signed (micro)steps per axis.
    rate_hz, accel, start_rate_hz
        The timing, as :func:`tick_times`.
    label : str, optional
        A name shown in the printed plan.

    Returns
    -------
    MovePlan

    Examples
    --------
    >>> import math
    >>> from labkit.hardware import A4988, FakeClock, PinBank, Stepper, make_factory, plan_move
    >>> clock = FakeClock()
    >>> bank = PinBank(make_factory("mock", clock))
    >>> j = Stepper(A4988(bank.output(17), bank.output(27), clock=clock), gear_ratio=19,
    ...             limits=(-math.radians(15), math.radians(80)), name="shoulder")
    >>> plan = plan_move([j], [j.steps_to(math.radians(30))], rate_hz=4000, accel=40000)
    >>> plan.deltas, round(plan.duration, 3), round(math.degrees(plan.targets[0]), 3)   # to 1/16 step
    ([5067], 1.348, 30.002)
    >>> plan_move([j], [-3500], rate_hz=4000)
    Traceback (most recent call last):
    ...
    labkit.errors.JointLimitError: shoulder: -20.724 deg is outside the soft limits [-15.000, 80.000] deg; ...
    """
    if len(steppers) != len(deltas):
        raise ConfigError(f"{len(deltas)} step counts for {len(steppers)} axes")
    deltas = [int(d) for d in deltas]
    for s, d in zip(steppers, deltas):
        s.check_steps(d)
    sched = sync_schedule(deltas)
    return MovePlan(steppers, deltas, sched, tick_times(len(sched), rate_hz, accel, start_rate_hz), label, rate_hz)


def execute(plan, clock, estop=None, max_late=None, record_lateness=False):
    """Drive a :class:`MovePlan`: DIR first, then one tick per absolute deadline on ``clock``.

    Positions are booked step by step, so after an abort each stepper's ``position_steps`` is what the
    motor did.

    Parameters
    ----------
    plan : MovePlan
        From :func:`plan_move` (limits already checked).
    clock : clock with ``now()`` and ``sleep_until(t)``
        The robot's clock (:class:`~labkit.hardware.clock.FakeClock` in tests).
    estop : callable, optional
        Polled before every tick: True stops the move (no further pulse) and raises
        :class:`~labkit.errors.EStopError`, within one tick period.
    max_late : float, optional
        A tick later than this (s; default one nominal interval) shifts the remaining deadlines by
        the lateness instead of bursting steps to catch up.
    record_lateness : bool
        Also return each tick's seconds between its deadline and its STEP rising edge.

    Returns
    -------
    dict
        ``late_ticks`` (re-anchors), ``t0`` (s) and, if asked, ``lateness`` (N,).

    Examples
    --------
    >>> from labkit import rounded
    >>> from labkit.hardware import A4988, FakeClock, PinBank, Stepper, execute, make_factory, plan_move
    >>> clock = FakeClock()
    >>> bank = PinBank(make_factory("mock", clock))
    >>> left = Stepper(A4988(bank.output(17), bank.output(27), clock=clock), name="left")
    >>> right = Stepper(A4988(bank.output(23), bank.output(24), clock=clock), name="right")
    >>> out = execute(plan_move([left, right], [8, -4], rate_hz=1000), clock)
    >>> rounded((bank.timeline.rising_edges(23) - out["t0"]) * 1e3, 3)   # ms: the right motor's ticks 0, 2, 5, 7
    array([0., 2., 5., 7.])

    An e-stop pressed 10.5 ms into a 1 kHz move stops it after ten steps:

    >>> from labkit.hardware import EStopError
    >>> pressed = []
    >>> clock.call_at(clock.now() + 0.0105, lambda: pressed.append(True))
    >>> try:
    ...     execute(plan_move([left], [100], rate_hz=1000), clock, estop=lambda: bool(pressed))
    ... except EStopError as exc:
    ...     print(exc, left.position_steps)      # 8 + 10: what the motor did
    e-stop pressed: move stopped after 10 of 100 ticks 18
    """
    steppers, deltas, sched, times = plan.steppers, plan.deltas, plan.schedule, plan.times
    active = [i for i, d in enumerate(deltas) if d]
    if not active or not len(times):
        return {"late_ticks": 0, "t0": clock.now()}
    if estop is not None and estop():
        raise EStopError("e-stop is pressed: move refused before energising anything")
    drivers = [s.driver for s in steppers]
    sign = [1 if d > 0 else -1 for d in deltas]
    for i in active:
        drivers[i].enable()
    for i in active:
        drivers[i].set_direction(-sign[i] if steppers[i].invert else sign[i])
    pw = max(drivers[i].pulse_width_s for i in active)
    rows = [np.flatnonzero(r).tolist() for r in sched]
    nominal = float(times[1] - times[0]) if len(times) > 1 else 0.0
    limit = nominal if max_late is None else float(max_late)
    late_ticks = 0
    # the first tick keeps one interval after any active driver's previous step (back-to-back moves)
    prev = max(getattr(drivers[i], "last_step_t", -math.inf) for i in active)
    t0 = max(clock.now(), prev + plan.first_interval)
    now, sleep_until = clock.now, clock.sleep_until
    lateness = [] if record_lateness else None
    for k in range(len(rows)):
        dl = t0 + times[k]
        sleep_until(dl)
        if estop is not None and estop():
            raise EStopError(f"e-stop pressed: move stopped after {k} of {len(rows)} ticks")
        late = now() - dl
        if late > limit > 0:
            t0 += late
            dl += late
            late_ticks += 1
        axes = rows[k]
        t_rise = now()
        if lateness is not None:
            lateness.append(t_rise - dl)
        for i in axes:
            drivers[i].step_start()
        if pw:
            sleep_until(t_rise + pw)
        for i in axes:
            drivers[i].step_end()
            drivers[i].last_step_t = t_rise
            steppers[i].position_steps += sign[i]
    out = {"late_ticks": late_ticks, "t0": t0}
    if lateness is not None:
        out["lateness"] = np.asarray(lateness)
    return out
