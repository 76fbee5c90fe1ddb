"""Pick-and-handover stage machine (seed 001 Table 6.1, eq 3.7, §3.3.5 settle counter)."""

import numpy as np
import pytest

from labkit.errors import InputError
from labkit.motion import SettleCounter, incremental_error, simulate_handover


def test_settle_counter_needs_n_consecutive_loops():
    c = SettleCounter(0.01, n=5)
    seq = [0.001] * 4 + [0.02] + [0.001] * 4
    assert not any(c.update(e) for e in seq)          # the spike at loop 5 restarts the count
    assert c.count == 4
    assert c.update(0.005)                             # the 5th consecutive loop settles
    assert c.update(np.array([0.003, 0.004]))          # vectors are judged by their norm
    assert not c.update([0.008, 0.008])                # norm 0.0113 > threshold
    assert c.count == 0
    assert SettleCounter(0.01).n == 500


def test_incremental_error_eq_3_7():
    x, xd = np.array([0.5, 0.0, 0.5]), np.array([0.4, 0.2, 0.5])
    np.testing.assert_allclose(incremental_error(x, xd, 0, 100), 0.0)
    np.testing.assert_allclose(incremental_error(x, xd, 25, 100), 0.25 * (x - xd))
    np.testing.assert_allclose(incremental_error(x, xd, 400, 100), x - xd)   # capped at C_max
    with pytest.raises(InputError, match="c_max"):
        incremental_error(x, xd, 1, 0)
    with pytest.raises(InputError, match="NaN"):
        incremental_error([np.nan, 0, 0], xd, 1, 10)


@pytest.fixture(scope="module")
def run():
    return simulate_handover(seed=0)


def test_handover_visits_all_steps_in_order_and_returns_home(run):
    steps = run.step[np.r_[0, np.nonzero(np.diff(run.step))[0] + 1]]
    np.testing.assert_array_equal(steps, np.arange(1, 8))
    assert "task done" in run.events[-1][2]
    np.testing.assert_allclose(run.x[-1], [0.555, 0.0, 0.521], atol=0.01)
    # the object is held from the grasp to the release only
    assert not run.holding[run.step <= 2].any() and run.holding[(run.step >= 3) & (run.step <= 4)].all()
    np.testing.assert_array_equal(np.unique(run.K[run.step == 5]), [200.0])
    # it stays bounded
    assert np.isfinite(run.x).all() and np.abs(run.x - run.x_d).max() < 0.1


def test_each_step_ends_after_n_settled_loops(run):
    for j in np.nonzero(np.diff(run.step))[0]:
        if run.step[j] == 5:
            continue                                    # step 5 ends on time (the hand is followed)
        err = np.linalg.norm(run.x[j - 499:j + 1] - run.target[j - 499:j + 1], axis=1)
        assert (err < 0.01).all()


def test_stage_switch_force_jump_is_the_stiffness_step(run):
    dF = np.linalg.norm(np.diff(run.force, axis=0), axis=1)
    for j in np.nonzero(np.diff(run.step))[0]:
        bound = abs(run.K[j + 1] - run.K[j]) * np.linalg.norm(run.x[j + 1] - run.x_d[j + 1])
        assert dF[j] <= bound + 2 * dF[j - 5:j].max() + 1e-6


def test_literal_eq_3_7_drops_the_force_at_a_switch():
    r = simulate_handover(seed=0, eq37="literal")
    j = np.nonzero((r.step[:-1] == 5) & (r.step[1:] == 6))[0][0]
    # as printed, the error restarts at zero: the setpoint jumps to where the arm is
    np.testing.assert_allclose(r.x_d[j + 1], r.x[j + 1], atol=1e-12)
    assert np.linalg.norm(r.x_d[j] - r.x[j]) > 1e-3


def test_handover_seed_reproducible():
    a, b = simulate_handover(seed=3, follow_time=1.0), simulate_handover(seed=3, follow_time=1.0)
    np.testing.assert_array_equal(a.x, b.x)


@pytest.mark.parametrize("kw, msg", [({"threshold": 0}, "threshold"), ({"dt": 0}, "dt"),
                                     ({"obj": (0.4, np.nan, 0.1)}, "NaN"), ({"object_mass": -1}, "object_mass"),
                                     ({"levels": {"high": 300, "medium": -5, "low": 200}}, "medium"),
                                     ({"eq37": "other"}, "eq37")])
def test_bad_input(kw, msg):
    with pytest.raises(InputError, match=msg):
        simulate_handover(**kw)
