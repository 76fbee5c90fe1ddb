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

from labkit.errors import ConfigError, EStopError

__all__ = ["bresenham_ticks", "sync_schedule", "tick_times", "MovePlan", "plan_move", "execute", "EStopError"]


def bresenham_ticks(d, n):
    """Ticks (0 .. n-1) on which an axis with ``d`` steps steps, out of ``n >= d`` ticks.

    Integer Bresenham rasterisation of the line from (0, 0) to (n - 1, d - 1):
    step j falls on tick ``round(j (n - 1) / (d - 1))`` (halves rounded up),
    so the first step is on tick 0 and the last on tick n - 1. One step (d = 1)
    falls on the last tick. Returns an int array of shape (d,), strictly increasing.
    """
    d, n = int(abs(d)), int(n)
    if d > n:
        raise ValueError(f"an axis cannot take {d} steps in {n} ticks")
    if d == 0:
        return np.zeros(0, dtype=np.int64)
    if d == 1:
        return np.array([n - 1], dtype=np.int64)
    j = np.arange(d, dtype=np.int64)
    return (2 * j * (n - 1) + (d - 1)) // (2 * (d - 1))


def sync_schedule(deltas):
    """Boolean matrix (N, n_axes): which axes step on each tick (generalised motorSync, [ParallelScara]).

    Parameters
    ----------
    deltas : sequence of int
        Signed steps per axis; N = max |delta|.
    """
    deltas = [int(v) for v in deltas]
    n = max((abs(v) for v in deltas), default=0)
    out = np.zeros((n, len(deltas)), dtype=bool)
    for i, v in enumerate(deltas):
        out[bresenham_ticks(v, n), i] = True
    return out


def tick_times(n, rate_hz, accel=None, start_rate_hz=None):
    """Time (s) of each of ``n`` ticks from the first (t[0] = 0), shape (n,).

    Parameters
    ----------
    rate_hz : float
        Cruise tick rate (steps/s of the axis with the most steps).
    accel : float, optional
        Trapezoidal profile: acceleration in steps/s^2 (None: constant rate).
    start_rate_hz : float, optional
        Rate of the first interval with ``accel`` (default ``rate_hz / 10``).

    Notes
    -----
    Constant acceleration from v0: step k is reached at
    ``t_k = (sqrt(v0^2 + 2 a k) - v0) / a`` (D. Austin, "Generate stepper-motor
    speed profiles in real time", 2005); the deceleration mirrors the ramp, so
    a short move becomes a triangle profile.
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
    """A checked move: per-axis signed steps, the tick schedule and tick times.

    Attributes
    ----------
    steppers : list of Stepper
    deltas : list of int
        Signed steps per axis.
    schedule : ndarray of bool, shape (N, n_axes)
    times : ndarray, shape (N,)
        Tick times from the first tick, seconds.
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
    """Check and plan a synchronised move of ``steppers`` by signed ``deltas`` steps.

    Every axis's end position is checked against its soft limits first;
    nothing is driven here.

    Raises
    ------
    JointLimitError
        If any axis would leave its limits (names the joint; no plan, no pulse).
    """
    if len(steppers) != len(deltas):
        raise ConfigError(f"{len(deltas)} step counts for {len(steppers)} axes")
    deltas = [int(d) for d in deltas]
    for s, d in zip(steppers, deltas):
        s.check_steps(d)
    sched = sync_schedule(deltas)
    return MovePlan(steppers, deltas, sched, tick_times(len(sched), rate_hz, accel, start_rate_hz), label, rate_hz)


def execute(plan, clock, estop=None, max_late=None, record_lateness=False):
    """Drive a :class:`MovePlan`: DIR first, then one tick per deadline.

    Parameters
    ----------
    clock : clock with ``now()`` and ``sleep_until(t)``
    estop : callable, optional
        Polled before every tick; when it returns True the move stops (no
        further pulse) and :class:`EStopError` is raised. A press therefore
        stops the motion within one tick period.
    max_late : float, optional
        If a tick is already later than this (s; default: one nominal tick
        interval), the remaining deadlines shift by the lateness instead of
        bursting steps to catch up.

    record_lateness : bool
        Also return ``lateness``: for each tick, seconds between its
        (re-anchored) deadline and its STEP rising edge (for benchmarks).

    Returns
    -------
    dict
        ``late_ticks`` (how many re-anchors happened), ``t0`` (s) and, if
        asked, ``lateness`` (ndarray, shape (N,)).

    Notes
    -----
    Positions are booked step by step, so after an abort each stepper's
    ``position_steps`` is what the motor did.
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
