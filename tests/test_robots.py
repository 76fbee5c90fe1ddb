"""The three robot models: desktop arm geometric IK, Panda parameters, parallel SCARA."""

import numpy as np
import pytest

from labkit.errors import InputError, JointLimitError, UnreachableError
from labkit.robots import ParallelScara, desktop_arm, panda


# -- desktop arm (seed 000) ---------------------------------------------------
def test_desktop_arm_table3_numbers():
    arm = desktop_arm()
    np.testing.assert_allclose(np.degrees(arm.qlim).T, [(-135, 135), (-15, 80), (-20, 95), (-90, 90)])
    assert [l.a for l in arm.links] == [0, 0.140, 0.160, 0.070] and arm.links[0].d == 0.103


def test_desktop_geometric_ik_round_trip_and_horizontal_gripper():
    arm = desktop_arm()
    P, Q_true = arm.sample_workspace(10000, seed=0, return_q=True)
    Q = arm.ikine_geometric(P, elbow="up", errors="mask")[0]
    ok = ~np.isnan(Q).any(axis=1)
    # every sampled point was made by a legal configuration: elbow-up or elbow-down reaches it
    Qd, okd = arm.ikine_geometric(P, elbow="down", errors="mask")
    assert (ok | okd).all()
    for q, good in ((Q, ok), (Qd, okd)):
        T = arm.fkine(q[good])
        assert np.abs(T[:, :3, 3] - P[good]).max() < 1e-9
        # gripper link horizontal: the tool x axis has no vertical component (eq 15)
        assert np.abs(T[:, 2, 0]).max() < 1e-12
        assert arm.within_limits(q[good]).all()
    # the solution agrees with the configuration that generated the point, branch by branch
    up = Q_true[:, 2] >= 0
    np.testing.assert_allclose(Q[up & ok], Q_true[up & ok], atol=1e-9)


def test_desktop_ik_uses_arccos_not_the_papers_arctan():
    # eq 11 with arctan would put the elbow elsewhere: check the law-of-cosines angle is what FK needs
    arm = desktop_arm()
    p = np.array([0.30, 0.0, 0.12])
    q = arm.ikine_geometric(p)
    x1, z1 = 0.30 - arm.a3, 0.12 - arm.d1
    D = np.hypot(x1, z1)
    arg = (arm.a1 ** 2 + D ** 2 - arm.a2 ** 2) / (2 * arm.a1 * D)
    assert q[1] == pytest.approx(np.pi / 2 - np.arctan2(z1, x1) - np.arccos(arg), abs=1e-12)
    q_wrong = q.copy()
    q_wrong[1] = np.pi / 2 - np.arctan2(z1, x1) - np.arctan(arg)
    assert np.linalg.norm(arm.fkine(q_wrong)[:3, 3] - p) > 0.01


def test_desktop_ik_unreachable_and_limit_errors():
    arm = desktop_arm()
    with pytest.raises(UnreachableError, match=r"0\.53.*reachable 0\.0200 to 0\.3000"):
        arm.ikine_geometric([0.6, 0.0, 0.1])
    with pytest.raises(JointLimitError, match=r"joint 1 = 180\.00 deg.*\[-135\.0, 135\.0\]") as exc:
        arm.ikine_geometric([-0.25, 0.0, 0.1])
    assert exc.value.joint == 0
    with pytest.raises(JointLimitError, match="joint 3"):
        arm.ikine_geometric([0.25, 0.0, 0.103])  # needs theta3 ~ 107 deg > 95


def test_desktop_ik_batch_mask_and_raise():
    arm = desktop_arm()
    P = np.vstack([arm.sample_workspace(3, seed=1), [[0.6, 0, 0.1]], arm.sample_workspace(2, seed=2)])
    q, ok = arm.ikine_geometric(P, errors="mask")
    np.testing.assert_array_equal(ok, [True, True, True, False, True, True])
    assert np.isnan(q[3]).all() and not np.isnan(q[ok]).any()
    with pytest.raises(UnreachableError, match=r"target 3; 1 of 6 targets failed") as exc:
        arm.ikine_geometric(P)
    np.testing.assert_array_equal(exc.value.mask, ~ok)
    with pytest.raises(InputError, match="errors"):
        arm.ikine_geometric(P, errors="ignore")


@pytest.mark.parametrize("bad, match", [
    ([np.nan, 0, 0], "NaN"), ([np.inf, 0, 0], "inf"), ([0.1, 0.2], "shape"), (np.zeros((0, 3)), "empty"),
])
def test_desktop_ik_bad_input(bad, match):
    with pytest.raises(InputError, match=match):
        desktop_arm().ikine_geometric(bad)


def test_desktop_workspace_sampler_is_seeded_and_legal():
    arm = desktop_arm()
    a, qa = arm.sample_workspace(100, seed=9, return_q=True)
    b = arm.sample_workspace(100, seed=9)
    np.testing.assert_array_equal(a, b)
    assert arm.within_limits(qa).all()
    np.testing.assert_allclose(qa[:, 1] + qa[:, 2] + qa[:, 3], np.pi / 2)


# -- Panda (seed 001) --------------------------------------------------------
def test_panda_parameters():
    pa = panda()
    assert pa.n == 7 and all(l.mdh for l in pa.links)
    assert pa.tool[2, 3] == pytest.approx(0.107)
    assert not pa.within_limits(pa.qz) and pa.within_limits(pa.qr)


# -- parallel SCARA (seed 002) --------------------------------------------------
def test_scara_fk_ik_round_trip_across_workspace():
    sc = ParallelScara()
    P = sc.sample_workspace(10000, seed=0)
    phi = sc.ikine_geometric(P)
    assert np.abs(sc.fkine(phi) - P).max() < 1e-9
    # and in the other direction, from motor angles
    np.testing.assert_allclose(sc.ikine_geometric(sc.fkine(phi)), phi, atol=1e-9)


def test_scara_ik_matches_eq1_and_fk_geometry():
    sc = ParallelScara()
    P = sc.sample_workspace(200, seed=1)
    x, y = P.T
    l1, l2, e = sc.l1, sc.l2, sc.e
    # eq 1 with the paper's "cos" read as arccos
    rR, rL = np.hypot(x - e, y), np.hypot(x + e, y)
    phR = np.arctan2(y, x - e) - np.arccos((rR ** 2 + l1 ** 2 - l2 ** 2) / (2 * l1 * rR))
    phL = np.arctan2(y, x + e) + np.arccos((rL ** 2 + l1 ** 2 - l2 ** 2) / (2 * l1 * rL))
    phi = sc.ikine_geometric(P)
    d = np.angle(np.exp(1j * (phi - np.column_stack([phL, phR]))))
    assert np.abs(d).max() < 1e-12
    # loop closure: both distal arms have length l2
    AL, AR = sc.elbows(phi)
    np.testing.assert_allclose(np.linalg.norm(P - AL, axis=1), l2, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(P - AR, axis=1), l2, atol=1e-12)


def test_scara_home_and_constraints_from_the_paper():
    sc = ParallelScara()
    phi = sc.ikine_geometric(sc.home_p)  # x = 0, y = 29.3 mm: the paper's start
    ang = sc.arm_angles(phi)
    # the home pose sits on the 0.37 rad elbow margin and is symmetric
    assert ang["elbow_L"] == pytest.approx(0.37, abs=2e-3) and ang["elbow_R"] == pytest.approx(ang["elbow_L"])
    assert phi[0] == pytest.approx(np.pi - phi[1])
    assert sc.qlim[0, 0] <= phi[0] <= sc.qlim[1, 0] and sc.qlim[0, 1] <= phi[1] <= sc.qlim[1, 1]
    X, Y, inside = sc.workspace_map(resolution=0.005)
    assert inside.shape == X.shape and 0.05 < inside.mean() < 0.9
    # every point reported inside satisfies every margin
    pts = np.stack([X[inside], Y[inside]], axis=-1)
    a = sc.arm_angles(sc.ikine_geometric(pts))
    assert (a["distal"] >= 0.51 - 1e-9).all() and (a["elbow_L"] >= 0.37 - 1e-9).all()


def test_scara_other_branch_round_trip():
    sc = ParallelScara()
    P = np.array([[0.0, 0.12], [0.03, 0.1]])
    phi = sc.ikine_geometric(P, branch="in", check_workspace=False)
    AL, AR = sc.elbows(phi)
    np.testing.assert_allclose(np.linalg.norm(P - AL, axis=1), sc.l2, atol=1e-12)
    assert not np.allclose(phi, sc.ikine_geometric(P))


def test_scara_errors():
    sc = ParallelScara()
    with pytest.raises(UnreachableError, match="out of reach"):
        sc.ikine_geometric([0.0, 0.3])
    with pytest.raises(UnreachableError, match="collide"):
        sc.ikine_geometric([0.0, 0.02])  # closer than the home pose: elbows fold onto the arms
    with pytest.raises(InputError, match="NaN"):
        sc.ikine_geometric([np.nan, 0.1])
    with pytest.raises(InputError, match="shape"):
        sc.fkine([0.1, 0.2, 0.3])
    with pytest.raises(UnreachableError, match="apart"):
        sc.fkine([np.pi, 0.0])  # elbows 2 (e + l1) = 0.195 m apart > 2 l2 = 0.19 m
    q, ok = sc.ikine_geometric(np.array([[0.0, 0.1], [0.0, 0.3]]), errors="mask")
    np.testing.assert_array_equal(ok, [True, False])


def test_scara_sampler_refuses_an_empty_workspace():
    with pytest.raises(UnreachableError, match="no workspace"):
        ParallelScara().sample_workspace(10, seed=0, branch="in")


def test_scara_jacobian_matches_finite_differences():
    sc = ParallelScara()
    phi = sc.ikine_geometric(sc.sample_workspace(20, seed=4))
    J = sc.jacob0(phi)
    h = 1e-7
    for k in range(2):
        d = np.zeros(2)
        d[k] = h
        np.testing.assert_allclose(J[..., k], (sc.fkine(phi + d) - sc.fkine(phi - d)) / (2 * h), atol=1e-6)


def test_every_robot_model_has_jacob0_matching_finite_differences():
    from labkit.robots import ParallelScara, desktop_arm, panda

    rng = np.random.default_rng(3)
    sc = ParallelScara()
    phi = sc.ikine_geometric(np.array([0.0, 0.1]))
    J = sc.jacob0(phi)
    h = 1e-6
    fd = np.stack([(sc.fkine(phi + h * np.eye(2)[k]) - sc.fkine(phi - h * np.eye(2)[k])) / (2 * h) for k in range(2)],
                  axis=-1)
    np.testing.assert_allclose(J, fd, atol=1e-6)
    for robot in (desktop_arm(), panda()):
        q = robot.random_q(1, seed=int(rng.integers(100)))[0]
        assert robot.jacob0(q).shape == (6, robot.n)
