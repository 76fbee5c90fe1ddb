"""The pick-and-handover task as a stage machine ([PandaHandover] §3.3.5, ch. 5, §6.4, Table 6.1).

Seven steps (Table 6.1), each with its stiffness level (high/medium/low = 300/250/200 N/m):

1. hold at the default position (high)            -- eq 3.7 incremental error to ``home``
2. move towards the object (high)                   -- DMP segment ("approach") to the object
3. pick the object and raise the arm (medium)       -- grasp (the object's weight now loads z), eq 3.7 to the lift point
4. move towards the hand's initial location (medium) -- DMP segment ("place") to the hand
5. follow the movement of the hand (low)            -- track the moving hand for ``follow_time``, then release
6. move back to the default position (high)         -- eq 3.7 to ``home``
7. hold at the default position (high)              -- eq 3.7 to ``home``; the task ends when settled

A step ends when its motion is over and the *settle counter* has seen the
position error below ``threshold`` for ``n_settle`` consecutive control loops
(500 in the thesis, §3.3.5); a single loop above the threshold starts the count again.

The end-effector is the Cartesian point mass of :mod:`labkit.motion.cartesian`
(apparent mass ``m``) under the translational part of eq 6.1, stepped at 1 kHz;
the counter counts those 1 kHz loops (the thesis's task loop ran at 30 Hz).
"""

from collections import namedtuple

import numpy as np

from labkit._checks import finite, positive, step_size
from labkit.errors import InputError
from labkit.motion.arm_dynamics import B_T
from labkit.motion.cartesian import CartesianMass
from labkit.motion.dmp import DMP
from labkit.motion.schedules import STIFFNESS_LEVELS, TABLE_6_1, stage_stiffness

__all__ = ["incremental_error", "SettleCounter", "demo_reach", "HandoverResult", "simulate_handover",
           "GRAVITY"]

GRAVITY = 9.81  # m/s^2

HandoverResult = namedtuple("HandoverResult", "t x x_d target K step force holding events")
HandoverResult.__doc__ = """A run of :func:`simulate_handover` (a named tuple), ``T`` control loops.

Parameters
----------
t : ndarray, shape (T,)
    Times, s.
x : ndarray, shape (T, 3)
    Actual end-effector position, m.
x_d : ndarray, shape (T, 3)
    Setpoint the controller pulls to (``x - x~``), m.
target : ndarray, shape (T, 3)
    The current step's goal, m.
K : ndarray, shape (T,)
    Translational stiffness, N/m.
step : ndarray of int, shape (T,)
    [PandaHandover] Table 6.1 step, 1-7.
force : ndarray, shape (T, 3)
    Commanded force, N.
holding : ndarray of bool, shape (T,)
    True while the object is held.
events : list of (float, int, str)
    (time in s, step, what happened), in order.

Examples
--------
>>> import numpy as np
>>> from labkit.motion import simulate_handover
>>> run = simulate_handover(n_settle=100, c_max=200, approach_time=1.0, place_time=1.0, follow_time=1.0)
>>> [int(k) for k in np.unique(run.step)]
[1, 2, 3, 4, 5, 6, 7]
>>> [float(run.K[run.step == k][0]) for k in (1, 3, 5)]      # high, medium, low (N/m)
[300.0, 250.0, 200.0]
"""


def incremental_error(x, x_d, counter, c_max):
    """Eq 3.7's incremental error ``min(C, C_max) / C_max (X - X_d)`` (..., d) m: a new target never makes the arm jerk.

    ``counter`` C (>= 0) counts the control loops since the step began, so the error fed to the
    controller grows from 0 to the full ``X - X_d`` over ``c_max`` (> 0) loops.

    Parameters
    ----------
    x, x_d : array_like (..., d)
        Current and desired state, m.
    counter, c_max : int
        Loops since the step began, and loops to the full error.

    Returns
    -------
    ndarray, shape (..., d)

    Examples
    --------
    A quarter of the way through the ramp, a 10 cm error is fed as 2.5 cm:

    >>> from labkit.motion import incremental_error
    >>> incremental_error([0.1, 0.0, 0.5], [0.0, 0.0, 0.5], counter=250, c_max=1000)
    array([0.025, 0.   , 0.   ])
    """
    counter = positive(counter, "counter", "loops", allow_zero=True)
    c_max = positive(c_max, "c_max", "loops")
    x, x_d = finite(x, "x"), finite(x_d, "x_d")
    return min(counter, c_max) / c_max * (x - x_d)


class SettleCounter:
    """Counts consecutive loops with the error norm under ``threshold`` m ([PandaHandover] §3.3.5, ``n`` = 500 loops).

    ``update(error)`` is True once the last ``n`` updates were all below it; one at or above resets the count.

    Parameters
    ----------
    threshold : float
        Error norm under which a loop counts as settled, m (> 0).
    n : int
        Consecutive settled loops needed (>= 1).

    Examples
    --------
    With ``n=3``, one loop at 2 cm error starts the count again:

    >>> from labkit.motion import SettleCounter
    >>> counter = SettleCounter(threshold=0.01, n=3)               # 1 cm
    >>> [counter.update(e) for e in (0.005, 0.002, 0.02, 0.001, 0.003, 0.004)]
    [False, False, False, False, False, True]
    """

    def __init__(self, threshold, n=500):
        self.threshold = positive(threshold, "threshold", "m")
        if int(n) != n or n < 1:
            raise InputError(f"n must be a positive whole number of loops; got {n!r}")
        self.n = int(n)
        self.count = 0

    def update(self, error):
        """Count one loop with position error ``error`` (m; its norm, finite); returns :attr:`settled`."""
        e = float(np.linalg.norm(error))
        if not np.isfinite(e):
            raise InputError("the error holds NaN or inf")
        self.count = self.count + 1 if e < self.threshold else 0
        return self.count >= self.n

    def reset(self):
        """Start counting again from 0 (at the start of a new step)."""
        self.count = 0

    @property
    def settled(self):
        """True when the last ``n`` updates were all below ``threshold``."""
        return self.count >= self.n


def demo_reach(start, goal, n=1000, duration=2.0, lift=0.08, noise=0.0, seed=None):
    """A seeded, synthetic human-like reach ``(t (n,) s, y (n, 3) m)`` from ``start`` to ``goal``: what the approach
    and place DMPs learn.

    Minimum-jerk from start to goal over ``duration`` s, a bump ``lift sin^2(pi s)`` m in z, and with
    ``noise`` (m) a few smooth random modes that vanish at both ends.

    Parameters
    ----------
    start, goal : array_like, shape (3,)
        Where the reach starts and ends, m.
    n : int
        Number of samples.
    duration : float
        Length of the reach, s.
    lift, noise : float
        Height of the bump at mid-reach and amplitude of the deviations, m.
    seed : int, optional
        Seed of the noise.

    Returns
    -------
    t, y : ndarray, shapes (n,) and (n, 3)

    Examples
    --------
    >>> from labkit import rounded
    >>> from labkit.motion import demo_reach
    >>> t, y = demo_reach([0.5, 0.0, 0.5], [0.45, 0.25, 0.12], n=201, lift=0.08)
    >>> rounded(y[[0, 100, -1]], 3)          # start, half-way (raised by the lift), goal
    array([[0.5  , 0.   , 0.5  ],
           [0.475, 0.125, 0.39 ],
           [0.45 , 0.25 , 0.12 ]])
    """
    start, goal = finite(start, "start", (3,)), finite(goal, "goal", (3,))
    t = np.linspace(0.0, positive(duration, "duration", "s"), int(n))
    s = t / t[-1]
    mj = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
    y = start + np.outer(mj, goal - start)
    y[:, 2] += lift * np.sin(np.pi * s) ** 2
    if noise:
        rng = np.random.default_rng(seed)
        # a few smooth random modes that vanish at both ends
        k = np.arange(1, 4)
        y += noise * (np.sin(np.pi * np.outer(s, k)) @ rng.normal(size=(3, 3)) / 3)
    return t, y


def simulate_handover(home=(0.555, 0.0, 0.521), obj=(0.45, 0.25, 0.12), hand=(0.40, -0.30, 0.35),
                      levels=None, m=1.0, damping=B_T, object_mass=0.15, n_settle=500, threshold=0.01,
                      c_max=1000, lift=0.15, approach=None, place=None, approach_time=2.5, place_time=3.0,
                      follow_time=4.0, hand_amplitude=0.05, hand_freq=0.25, dt=1e-3, max_time=60.0, seed=0,
                      eq37="ramp"):
    """Run the pick-and-handover task of [PandaHandover] Table 6.1 on the point-mass end-effector.

    Parameters
    ----------
    home, obj, hand : array_like (3,)
        Default position ([PandaHandover] §3.3: (0.555, 0, 0.521) m), the object, the hand's initial location (m).
    levels : dict, optional
        Stiffness levels ``{"high", "medium", "low"}`` in N/m (300/250/200 by default).
    m, damping : float
        Apparent mass (kg) and translational damping B_t (N·s/m).
    object_mass : float
        Mass of the fruit (kg): its weight loads the end-effector from the grasp to the release.
    n_settle, threshold : int, float
        Settle counter: loops under ``threshold`` (m) needed to end a step.
    c_max : int
        Loops for eq 3.7's incremental error to reach the full error.
    lift : float
        How far the arm raises the object in step 3 (m).
    approach, place : DMP, optional
        Fitted 3-D DMPs for steps 2 and 4; by default fitted to :func:`demo_reach` demonstrations.
    approach_time, place_time : float
        Durations of the two DMP segments (s).
    follow_time, hand_amplitude, hand_freq : float
        Step 5: how long the hand is followed (s) and how it moves: a sine of this amplitude (m)
        and frequency (Hz) along a random horizontal direction (``seed``).
    dt, max_time : float
        Control period (s) and a time limit (s).
    seed : int
        Seed of the default demonstrations' noise and of the hand's direction in step 5.
    eq37 : {"ramp", "literal"}
        How steps 1, 3, 6, 7 apply eq 3.7. ``"literal"``: the error ``C/C_max (X - X_d)`` as printed;
        it restarts at zero on every step, so the commanded force drops at each switch (by the
        payload's weight while an object is held). ``"ramp"`` (default): the same counter ramps the
        *setpoint* from the previous step's target to the new one,
        ``X_c = X_d,prev + C/C_max (X_d - X_d,prev)``, error ``X - X_c``: the commanded force is
        continuous across a switch except for the stiffness step dK (X - X_c).

    Returns
    -------
    HandoverResult
        Every control loop until the task ended (or ``max_time``), with the events.

    Raises
    ------
    InputError
        A position is not 3 finite values, a gain or time is out of its range,
        ``approach``/``place`` is not a fitted 3-D DMP, or ``eq37`` is unknown.

    Notes
    -----
    The DMP segments (steps 2 and 4) start at the previous step's target (where the arm was
    told to be, which differs from where it is by the load offset F/K) and end at the object /
    the hand, so the commanded setpoint is continuous too.

    Examples
    --------
    A quick run (shorter segments and settle counts than the thesis's 500 loops)
    goes through the seven steps of Table 6.1 and ends back home:

    >>> import numpy as np
    >>> from labkit.motion import simulate_handover
    >>> run = simulate_handover(n_settle=100, c_max=200, approach_time=1.0, place_time=1.0, follow_time=1.0)
    >>> for t, step, text in run.events[1:4]:
    ...     print(step, text)
    2 Move towards object's location and adjust orientation
    3 object reached: grasp
    3 Pick the object, raise arm and adjust orientation
    >>> print(run.events[-1][2])
    settled at the default position: task done
    >>> bool(np.linalg.norm(run.x[-1] - [0.555, 0.0, 0.521]) < 0.01)   # within the 1 cm threshold
    True
    """
    home, obj, hand = (finite(v, name, (3,)) for v, name in ((home, "home"), (obj, "obj"), (hand, "hand")))
    dt = step_size(dt)
    positive(max_time, "max_time", "s")
    object_mass = positive(object_mass, "object_mass", "kg", allow_zero=True)
    B = positive(damping, "damping", "N·s/m", allow_zero=True)
    lv = dict(STIFFNESS_LEVELS if levels is None else levels)
    K_of = {row[0]: stage_stiffness(row[0], lv) for row in TABLE_6_1}
    if int(c_max) != c_max or c_max < 1:
        raise InputError(f"c_max must be a positive whole number of loops; got {c_max!r}")
    lift_pt = obj + np.array([0.0, 0.0, positive(lift, "lift", "m", allow_zero=True)])
    if approach is None:
        approach = DMP(3, n_basis=30).fit(*demo_reach(home, obj, lift=0.05, noise=0.01, seed=seed))
    if place is None:
        place = DMP(3, n_basis=30).fit(*demo_reach(lift_pt, hand, lift=0.08, noise=0.01, seed=seed + 1))
    for name, d in (("approach", approach), ("place", place)):
        if not isinstance(d, DMP) or d.n_dims != 3:
            raise InputError(f"{name} must be a fitted 3-D labkit.motion.DMP")
    rng = np.random.default_rng(seed)
    ang = rng.uniform(0, 2 * np.pi)
    hand_dir = np.array([np.cos(ang), np.sin(ang), 0.0])
    w_hand = 2 * np.pi * hand_freq

    plant = CartesianMass(home, m=m, dt=dt)
    counter = SettleCounter(threshold, n_settle)
    n_max = int(round(max_time / dt))
    T = np.empty(n_max)
    X, XD, TG, F = (np.empty((n_max, 3)) for _ in range(4))
    KK, ST, HOLD = np.empty(n_max), np.empty(n_max, dtype=int), np.zeros(n_max, dtype=bool)
    events = [(0.0, 1, "start: hold at the default position")]
    if eq37 not in ("ramp", "literal"):
        raise InputError(f"eq37 must be 'ramp' or 'literal'; got {eq37!r}")
    step, C, traj, holding, t_step = 1, 0, None, False, 0.0
    prev = home.copy()          # the previous step's target
    weight = np.array([0.0, 0.0, -object_mass * GRAVITY])
    i = 0
    for i in range(n_max):
        t = i * dt
        x = plant.x
        if step in (2, 4):
            if traj is None:  # a DMP segment from the previous target to the goal ([PandaHandover] ch. 5)
                seg, goal, dur = (approach, obj, approach_time) if step == 2 else (place, hand, place_time)
                traj = seg.rollout(y0=prev, goal=goal, duration=dur, dt=dt, yd0=np.zeros(3))[1]
            x_d = traj[min(C, len(traj) - 1)]
            err = x - x_d
            moving = C < len(traj) - 1
        elif step == 5:
            # the hand moves from where step 4 ended (a sine along a random horizontal direction)
            x_d = prev + hand_amplitude * np.sin(w_hand * (t - t_step)) * hand_dir
            err = x - x_d
            moving = True
        else:
            x_d = lift_pt if step == 3 else home
            if eq37 == "literal":
                err = incremental_error(x, x_d, C, c_max)
            else:
                err = x - (prev + min(C, c_max) / c_max * (x_d - prev))
            moving = C < c_max
        K = K_of[step]
        T[i], X[i], XD[i], TG[i], KK[i], ST[i], HOLD[i] = t, x, x - err, x_d, K, step, holding
        F[i] = plant.step(x - err, K, B, weight if holding else None)   # F = -K err - B v
        C += 1
        done = counter.update(x - x_d) and not moving
        if step == 5 and (t - t_step) >= follow_time:
            done = True
        if done:
            if step == 7:
                events.append((t, 7, "settled at the default position: task done"))
                break
            if step == 2:
                holding = True
                events.append((t, 3, "object reached: grasp"))
            if step == 5:
                holding = False
                events.append((t, 6, "hand followed: release the object"))
            step, C, traj, t_step, prev = step + 1, 0, None, t + dt, x_d.copy()
            counter.reset()
            events.append((t + dt, step, TABLE_6_1[step - 1][1]))
    else:
        events.append((n_max * dt, step, f"time limit {max_time} s reached in step {step}"))
    k = i + 1
    return HandoverResult(T[:k], X[:k], XD[:k], TG[:k], KK[:k], ST[:k], F[:k], HOLD[:k], events)
