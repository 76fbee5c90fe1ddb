"""DMPs (seed 001 ch. 5): reproduction, new goals, invariances, difference-based DMP, bad input."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from labkit.errors import InputError
from labkit.motion import DMP, DMPSequence


def _demo(T=1000, duration=2.0):
    t = np.linspace(0, duration, T)
    s = t / duration
    # a smooth reaching motion that starts and ends at rest, with a bump in y and z
    base = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
    y = np.column_stack([0.4 * base, 0.1 * np.sin(np.pi * s) ** 2 + 0.2 * base, 0.3 * np.sin(np.pi * s)])
    return t, y


def test_reproduces_its_demonstration():
    t, y = _demo()
    dmp = DMP(3, n_basis=50).fit(t, y)
    tt, yy = dmp.rollout()
    np.testing.assert_allclose(tt, t - t[0])
    rmse = np.sqrt(np.mean((yy - y) ** 2))
    assert rmse < 2e-3 * np.ptp(y)
    # more basis functions fit better
    coarse = DMP(3, n_basis=10).fit(t, y).rollout()[1]
    assert np.sqrt(np.mean((coarse - y) ** 2)) > rmse


def test_rollout_is_the_exact_solution_of_eqs_5_1_to_5_6():
    t, y = _demo()
    dmp = DMP(3).fit(t, y)
    y0, g, tau = np.array([0.1, -0.2, 0.0]), np.array([0.5, 0.3, 0.2]), 1.5
    tt, yy = dmp.rollout(y0=y0, goal=g, duration=tau, dt=0.002, yd0=np.zeros(3))

    def rhs(s, z):  # tau v' = alpha (beta (g - y) - v) + f ; tau y' = v
        x = np.exp(-dmp.alpha_x * s / tau)
        f = dmp.forcing(np.array([x]), y0, g)[0]
        return np.concatenate([z[3:] / tau, (dmp.alpha * (dmp.beta * (g - z[:3]) - z[3:]) + f) / tau])

    ref = solve_ivp(rhs, [0, tt[-1]], np.concatenate([y0, np.zeros(3)]), t_eval=tt, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(yy, ref.y[:3].T, atol=1e-5)


def test_converges_to_any_new_goal_and_scales_in_time():
    t, y = _demo()
    dmp = DMP(3).fit(t, y)
    rng = np.random.default_rng(0)
    for _ in range(5):
        g = rng.uniform(-1, 1, 3)
        tt, yy = dmp.rollout(goal=g, duration=6.0)  # long enough for the phase to die out
        np.testing.assert_allclose(yy[-1], g, atol=5e-3)
    # temporal scaling: twice the duration traces the same path at half speed
    _, y1 = dmp.rollout(duration=2.0, dt=0.004)
    _, y2 = dmp.rollout(duration=4.0, dt=0.008)
    np.testing.assert_allclose(y1, y2, atol=1e-5)


def test_translation_invariance():
    t, y = _demo()
    dmp = DMP(3).fit(t, y)
    shift = np.array([0.3, -0.1, 0.25])
    _, a = dmp.rollout()
    _, b = dmp.rollout(y0=y[0] + shift, goal=y[-1] + shift)
    np.testing.assert_allclose(b, a + shift, atol=1e-10)


def test_difference_based_dmp_keeps_the_displacement():
    t, y = _demo()
    dmp = DMP(3).fit(t, y)
    x = np.array([0.5, 0.5, 0.1])
    tt, yy = dmp.rollout_difference(x, duration=6.0)
    np.testing.assert_allclose(yy[0], x)
    np.testing.assert_allclose(yy[-1] - yy[0], y[-1] - y[0], atol=5e-3)


def test_uneven_sampling_fits_like_even_sampling():
    t, y = _demo(T=4000)
    rng = np.random.default_rng(1)
    idx = np.sort(rng.choice(np.arange(1, 3999), 600, replace=False))
    idx = np.concatenate([[0], idx, [3999]])
    even = DMP(3).fit(t, y).rollout(dt=0.01)[1]
    uneven = DMP(3).fit(t[idx], y[idx]).rollout(dt=0.01)[1]
    assert np.abs(even - uneven).max() < 5e-3


def test_one_dimensional_demo_as_flat_array():
    t = np.linspace(0, 1, 500)
    y = np.sin(np.pi * t / 2)
    dmp = DMP(1).fit(t, y)
    _, yy = dmp.rollout()
    assert yy.shape == (500, 1) and np.abs(yy[:, 0] - y).max() < 0.01


def test_sequence_chains_segments():
    t, y = _demo()
    a = DMP(3).fit(t, y)
    b = DMP(3).fit(t, y[::-1])
    seq = DMPSequence([a, b])
    tt, yy = seq.rollout(durations=[4.0, 4.0], dt=0.01)
    assert np.all(np.diff(tt) > 0) and tt[-1] == pytest.approx(8.0)
    np.testing.assert_allclose(yy[-1], y[0], atol=5e-3)
    with pytest.raises(InputError, match="one goal"):
        seq.rollout(goals=[None])


@pytest.mark.parametrize("mutate, match", [
    (lambda t, y: (t, np.where(np.arange(len(t))[:, None] == 5, np.nan, y)), "NaN"),
    (lambda t, y: (t[:20], y[:20]), "basis functions"),
    (lambda t, y: (np.zeros_like(t), y), "increasing"),
    (lambda t, y: (t, y[:, :2]), "shape"),
])
def test_bad_demonstrations(mutate, match):
    t, y = _demo()
    with pytest.raises(InputError, match=match):
        DMP(3).fit(*mutate(t, y))


def test_bad_rollout_arguments():
    t, y = _demo()
    dmp = DMP(3)
    with pytest.raises(InputError, match="not been fitted"):
        dmp.rollout()
    dmp.fit(t, y)
    with pytest.raises(InputError, match="duration"):
        dmp.rollout(duration=0)
    with pytest.raises(InputError, match="goal"):
        dmp.rollout(goal=[1, 2])
    with pytest.raises(InputError, match="dt"):
        dmp.rollout(dt=-0.1)
    with pytest.raises(InputError, match="n_basis"):
        DMP(3, n_basis=1)


def _moving_demo(n=1000, duration=2.0):
    # ends at the goal still moving (as benchmarks/motion.py's demo): the forcing term is still at work at T
    t = np.linspace(0, duration, n)
    s = t / duration
    base = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
    return t, np.column_stack([0.3 * base + 0.04 * np.sin(3 * np.pi * s) * s, 0.2 * base + 0.05 * np.sin(np.pi * s) ** 2,
                               0.25 * np.sin(np.pi * s) - 0.15 * base])


def test_new_goal_is_reached_at_the_demos_end_time_as_closely_as_movement_primitives():
    mp = pytest.importorskip("movement_primitives.dmp")
    t, y = _moving_demo()
    for goal in (y[-1] + [0.2, -0.15, 0.15],              # z's new goal is its start: eq 5.6 scales its forcing by 0
                 y[-1] + [-0.5, 0.1, -0.05]):             # x's displacement flips sign
        ref = mp.DMP(n_dims=3, execution_time=t[-1], dt=t[1] - t[0], n_weights_per_dim=50)
        ref.imitate(t, y)
        ref.configure(start_y=y[0], goal_y=goal)
        ref_err = np.linalg.norm(ref.open_loop()[1][-1] - goal)
        for regression in ("lstsq", "lwr"):
            dmp = DMP(3, n_basis=50, regression=regression).fit(t, y)
            err = np.linalg.norm(dmp.rollout(goal=goal)[1][-1] - goal)
            if regression == "lstsq":
                assert err <= ref_err, f"new goal {goal}: labkit misses it at T by {err:.2e} m, movement_primitives by {ref_err:.2e} m"
            # either way the miss is the demo's own miss at T stretched with the movement, not a mirrored shape
            stretch = np.abs(np.where(dmp.unscaled, 1.0, (goal - y[0]) / (y[-1] - y[0])))
            own = np.abs(dmp.rollout()[1][-1] - y[-1])
            assert err <= np.linalg.norm(stretch * own) + 1e-6, (regression, err, own)


def test_forcing_scale_follows_eq_5_6_for_a_dimension_that_moved_in_the_demo():
    t, y = _moving_demo()
    dmp = DMP(3).fit(t, y)
    goal = y[-1].copy()
    goal[2] = y[0, 2]                                       # z goes nowhere this time
    _, yy = dmp.rollout(goal=goal, yd0=np.zeros(3))
    assert np.abs(yy[:, 2] - y[0, 2]).max() < 1e-12         # (g - y0) = 0: no forcing, a spring at rest at its goal
    # a dimension that did not move in the demo keeps its demonstrated shape, not goal-scaled
    flat = y.copy()
    flat[:, 1] = 0.1 + 0.05 * np.sin(np.pi * t / t[-1]) ** 2   # a bump that returns to its start
    dmp = DMP(3).fit(t, flat)
    assert dmp.unscaled.tolist() == [False, True, False]
    _, a = dmp.rollout()
    _, b = dmp.rollout(goal=flat[-1] + [0.0, 0.1, 0.0])
    assert np.ptp(b[:, 1] - a[:, 1]) == pytest.approx(0.1, abs=2e-3)   # the same bump, on a spring to the new goal
    assert b[:, 1].max() > flat[:, 1].max() - 1e-3


def test_least_squares_fits_closer_than_lwr_and_regression_is_checked():
    t, y = _moving_demo()
    e = {r: np.sqrt(np.mean((DMP(3, regression=r).fit(t, y).rollout()[1] - y) ** 2)) for r in ("lstsq", "lwr")}
    assert e["lstsq"] < e["lwr"] / 10, e
    with pytest.raises(InputError, match="regression"):
        DMP(3, regression="ridge")
