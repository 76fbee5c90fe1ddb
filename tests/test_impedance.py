"""1-D impedance (seed 001 §6.1), arm simulations (eq 6.1), schedules (Table 6.1, eq 6.5), cleaning (§6.5)."""

import subprocess
import sys

import numpy as np
import pytest

from labkit.errors import InputError
from labkit.kinematics import pose_error
from labkit.motion import (TwoLinkArm, cleaning_stiffness, cleaning_stiffness_as_printed, critical_damping,
                           damping_ratio, simulate_contact, simulate_panda, simulate_two_link, stage_stiffness,
                           steady_contact_force, step_response, surface_cleaning, track)
from labkit.motion.panda_impedance import _FastKinematics
from labkit.robots import panda


# -- 1-D model ------------------------------------------------------------------------------
@pytest.mark.parametrize("k, k_e, x_d, x_e", [(300, 1e4, 0.10, 0.05), (525, 5e3, 0.02, 0.0), (200, 2e5, 1.0, 0.3)])
def test_steady_contact_force_matches_closed_form(k, k_e, x_d, x_e):
    m = 1.0
    r = simulate_contact(m, critical_damping(m, k, k_e), k, x_d, x_e=x_e, k_e=k_e, duration=3.0)
    f = k * (x_d - x_e) * k_e / (k + k_e)
    assert steady_contact_force(k, k_e, x_d, x_e) == pytest.approx(f)
    assert r.f[-1] == pytest.approx(f, rel=1e-6)
    assert r.x[-1] == pytest.approx((k * x_d + k_e * x_e) / (k + k_e), abs=1e-9)
    assert steady_contact_force(k, k_e, x_e - 0.1, x_e) == 0.0   # target in front of the wall: no force


def _settle_time(t, x, target, tol=0.02):
    out = np.abs(x - target) > tol * abs(target)
    return t[np.nonzero(out)[0][-1] + 1] if out.any() else 0.0


def test_critical_damping_no_overshoot_and_fastest():
    m, k = 1.2, 300.0
    bc = critical_damping(m, k)
    assert bc == pytest.approx(2 * np.sqrt(m * k))
    assert damping_ratio(m, bc, k) == pytest.approx(1.0)
    rc = simulate_contact(m, bc, k, 1.0, duration=2.0)
    assert rc.x.max() <= 1.0 + 1e-9                                   # no overshoot
    under = simulate_contact(m, 0.8 * bc, k, 1.0, duration=2.0)
    assert under.x.max() > 1.0 + 1e-3                                 # less damping oscillates
    ts = {f: _settle_time(rc.t, simulate_contact(m, f * bc, k, 1.0, duration=2.0).x, 1.0) for f in (1.0, 1.3, 2.0)}
    assert ts[1.0] < ts[1.3] < ts[2.0]                                # more damping is slower
    # in contact the wall adds to k: critical b grows; free-motion b leaves contact underdamped
    assert critical_damping(m, k, 1e4) > bc
    assert damping_ratio(m, bc, k, 1e4) == pytest.approx(np.sqrt(k / (k + 1e4)))


def test_python_control_step_response_matches_simulation():
    pytest.importorskip("control")
    m, b, k, k_e = 1.0, 20.0, 300.0, 5e3
    t, y = step_response(m, b, k, duration=2.0)
    r = simulate_contact(m, b, k, 1.0, duration=2.0)
    np.testing.assert_allclose(r.t, t)
    np.testing.assert_allclose(r.x, y, atol=1e-9)
    # in contact from the wall at rest: force = step response of F/X_d times (x_d - x_e)
    t, f = step_response(m, b, k, k_e, amplitude=0.05, duration=1.0, which="force")
    rc = simulate_contact(m, b, k, 0.05, x_e=0.0, k_e=k_e, duration=1.0, x0=0.0)
    assert f[-1] == pytest.approx(steady_contact_force(k, k_e, 0.05, 0.0), rel=1e-3)
    # the wall only pushes: while the mass bounces off, the sim has f = 0 and the linear model goes negative
    np.testing.assert_allclose(rc.f, np.maximum(f, 0), atol=0.05 * f.max())


def test_import_labkit_motion_does_not_import_control():
    code = "import sys, labkit, labkit.motion; sys.exit(('control' in sys.modules) + 2 * ('matplotlib' in sys.modules))"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


# -- 2-link arm -----------------------------------------------------------------------------
@pytest.mark.parametrize("model", ["rods", "point"])
def test_two_link_inertia_spd_and_skew_symmetry(model):
    arm = TwoLinkArm(model=model)
    rng = np.random.default_rng(3)
    for _ in range(20):
        q, qd = rng.uniform(-np.pi, np.pi, 2), rng.normal(0, 3, 2)
        M = arm.M(q)
        np.testing.assert_allclose(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 0
        S = arm.Mdot(q, qd) - 2 * arm.C(q, qd)
        np.testing.assert_allclose(S, -S.T, atol=1e-12)
        # Mdot is the derivative of M along the motion (finite difference)
        h = 1e-6
        np.testing.assert_allclose((arm.M(q + h * qd) - arm.M(q - h * qd)) / (2 * h), arm.Mdot(q, qd), atol=1e-6)


def _energy(arm, r, K):
    ke = np.array([arm.kinetic_energy(q, qd) for q, qd in zip(r.q, r.qd)])
    return ke + 0.5 * K * np.sum((r.x - r.x_d) ** 2, axis=1)


@pytest.mark.parametrize("coriolis", [False, True])
def test_two_link_energy_decays_without_input(coriolis):
    arm = TwoLinkArm()
    r = simulate_two_link(arm, [0.3, 1.2], [0.45, 0.25], qd0=[2.0, -3.0], duration=3.0, coriolis=coriolis)
    E = _energy(arm, r, 525.0)
    assert E[-1] < 1e-6 * E[0]
    assert np.all(np.diff(E) <= 1e-9 * E[0])                         # never gains energy
    np.testing.assert_allclose(r.x[-1], [0.45, 0.25], atol=1e-5)


def test_two_link_gravity_compensation_matters():
    arm = TwoLinkArm()
    r = simulate_two_link(arm, [0.3, 1.2], [0.45, 0.25], duration=3.0, gravity_comp=False)
    sag = np.linalg.norm(r.x[-1] - [0.45, 0.25])
    assert sag > 0.01                                                 # sags under its own weight


def test_two_link_matches_its_jacobian():
    arm = TwoLinkArm()
    q = np.array([0.4, 0.9])
    h = 1e-7
    Jfd = np.column_stack([(arm.fkine(q + h * e) - arm.fkine(q - h * e)) / (2 * h) for e in np.eye(2)])
    np.testing.assert_allclose(arm.jacob0(q), Jfd, atol=1e-7)


# -- Panda ----------------------------------------------------------------------------------
def test_fast_kinematics_match_chain():
    robot = panda()
    fk = _FastKinematics(robot)
    for q in robot.random_q(10, seed=5):
        J, T = fk(q)
        np.testing.assert_allclose(J, robot.jacob0(q), atol=1e-12)
        np.testing.assert_allclose(T, robot.fkine(q), atol=1e-12)


def test_panda_impedance_converges_to_target_pose():
    robot = panda()
    T_d = robot.fkine(robot.qr)
    T_d[:3, 3] += [0.08, -0.10, 0.05]
    c, s = np.cos(0.3), np.sin(0.3)
    T_d[:3, :3] = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ T_d[:3, :3]
    r = simulate_panda(T_d, duration=4.0)
    e = pose_error(T_d[None], robot.fkine(r.q[-1])[None])[0]
    assert np.linalg.norm(e[:3]) < 1e-3 and np.linalg.norm(e[3:]) < 1e-3
    assert np.abs(r.qd[-1]).max() < 1e-2


# -- schedules ------------------------------------------------------------------------------
def test_eq_6_5_values():
    t = np.array([0.0, 10.0, 29.0, 48.0, 60.0])
    np.testing.assert_allclose(cleaning_stiffness(t), [150, 150, 150 + 150 / 38 * 19, 300, 300])
    assert cleaning_stiffness(29.0) == pytest.approx(225.0)
    # as printed, it does not reach 300 and jumps
    assert cleaning_stiffness_as_printed(47.999) == pytest.approx(150 + 0.375 * 47.999)
    assert cleaning_stiffness_as_printed(47.999) < 170


def test_table_6_1_levels():
    np.testing.assert_array_equal(stage_stiffness(np.arange(1, 8)), [300, 300, 250, 250, 200, 300, 300])
    assert stage_stiffness(5, {"high": 500, "medium": 400, "low": 100}) == 100
    with pytest.raises(InputError, match="1-7"):
        stage_stiffness(8)


def test_stiffness_switch_jumps_only_by_dK_times_error():
    t = np.arange(0, 6, 1e-3)
    s = np.clip(t / 5, 0, 1)
    x_d = np.column_stack([0.3 * (10 * s**3 - 15 * s**4 + 6 * s**5), 0.1 * np.sin(np.pi * s), 0.05 * s])
    steps = np.minimum(1 + (t // 0.8).astype(int), 7)
    K = stage_stiffness(steps)
    r = track(x_d, K, f_ext=[0, 0, -1.5])
    assert np.isfinite(r.x).all() and np.abs(r.x - x_d).max() < 0.05
    dF = np.linalg.norm(np.diff(r.force, axis=0), axis=1)
    sw = np.nonzero(np.diff(K))[0]
    assert len(sw) >= 3
    for j in sw:
        bound = abs(K[j + 1] - K[j]) * np.linalg.norm(r.x[j + 1] - x_d[j + 1])
        smooth = dF[j - 5:j].max()                                   # the ordinary change per step
        assert dF[j] <= bound + 2 * smooth + 1e-9


# -- surface cleaning -------------------------------------------------------------------------
def test_surface_cleaning_offsets():
    r = surface_cleaning(duration=60.0)
    for ts in (8.0, 30.0, 55.0):
        i = int(ts * 1000)
        Fn, K = r.contact[i, 2], r.K[i]
        assert Fn > 0
        assert r.x[i, 2] - r.x_d[i, 2] == pytest.approx(Fn / K, rel=1e-3)          # the z offset
        assert abs(r.contact[i, 1]) == pytest.approx(0.3 * Fn, rel=1e-6)          # sliding: |F_f| = mu F_n
    # the normal force follows the stiffness ramp: 150 -> 300 N/m doubles it
    assert r.contact[55000, 2] / r.contact[8000, 2] == pytest.approx(2.0, rel=0.02)
    assert np.abs(r.contact[:, 0]).max() < 1e-9                                   # no force along x


# -- bad input --------------------------------------------------------------------------------
@pytest.mark.parametrize("call, msg", [
    (lambda: simulate_contact(-1.0, 10, 300, 0.1), "mass"),
    (lambda: simulate_contact(1.0, 10, -300, 0.1), "stiffness"),
    (lambda: simulate_contact(1.0, -10, 300, 0.1), "damping"),
    (lambda: simulate_contact(1.0, 10, 300, 0.1, dt=0.0), "dt"),
    (lambda: simulate_contact(1.0, 10, 300, 0.1, dt=-1e-3), "dt"),
    (lambda: simulate_contact(1.0, 10, 300, np.nan), "finite"),
    (lambda: simulate_contact(1.0, 10, 300, 0.1, k_e=-5, x_e=0.0), "k_e"),
    (lambda: critical_damping(1.0, np.nan), "stiffness"),
    (lambda: steady_contact_force(-3, 1e4, 0.1, 0), "stiffness"),
    (lambda: TwoLinkArm(m1=-1), "m1"),
    (lambda: simulate_two_link(TwoLinkArm(), [0.1, 0.2], [0.3, np.nan]), "NaN"),
    (lambda: simulate_two_link(TwoLinkArm(), [0.1, 0.2], [0.3, 0.3], K=-5), "negative"),
    (lambda: simulate_two_link(TwoLinkArm(), [0.1, 0.2], [0.3, 0.3], dt=0), "dt"),
    (lambda: simulate_panda(np.eye(4), K=(-1, 5)), "negative"),
    (lambda: surface_cleaning(duration=1.0, mu=-0.1), "mu"),
    (lambda: track(np.zeros((10, 3)), -1.0), "K"),
])
def test_bad_input_raises_input_error(call, msg):
    with pytest.raises(InputError, match=msg):
        call()


def test_a_too_stiff_two_link_run_is_reported_not_returned():
    """sqrt(K/m) dt > 2 makes the explicit step unstable: the run must raise, not spin the arm to 1e4 rad."""
    from labkit.errors import ConvergenceError
    from labkit.motion import TwoLinkArm, simulate_two_link
    with pytest.raises(ConvergenceError, match="diverged.*lower the gains or dt"):
        simulate_two_link(TwoLinkArm(), [0.3, 0.6], [0.5, 0.2], K=1e7, B=35, duration=2.0)
    ok = simulate_two_link(TwoLinkArm(), [0.3, 0.6], [0.5, 0.2], K=1e7, B=35, duration=0.05, dt=1e-5)
    assert np.isfinite(ok.q).all() and np.abs(ok.q).max() < 10        # the same gains, a step small enough
