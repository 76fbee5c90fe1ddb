"""The three robots speak one interface: the same names, the same shapes, batch on a leading axis.

Every model: ``n``, ``qlim`` (2, n), ``qz``/``qr`` (n,), ``fkine`` (one configuration or a batch (N, n)),
``ikine`` -> :class:`~labkit.kinematics.IKResult` whose ``success`` is verified (FK of the answer lands on the
target), ``jacob0`` (checked against finite differences of ``fkine``). The two robots labkit drives on
steppers add the runtime's motor interface, checked here by round trips; ``labkit.hardware.Robot`` uses
nothing else of a model (``tests/test_hardware_robot.py`` drives both through it).
"""

import numpy as np
import pytest

from labkit.kinematics import IKResult
from labkit.robots import MODELS, ParallelScara, desktop_arm, panda, robot_model

ROBOTS = {"desktop_arm": desktop_arm, "panda": panda, "parallel_scara": ParallelScara}
DRIVEN = ["desktop_arm", "parallel_scara"]


def _configs(robot, n, seed):
    """n joint configurations inside the robot's working space."""
    if isinstance(robot, ParallelScara):
        return robot.ikine_geometric(robot.sample_workspace(n, seed=seed))
    if hasattr(robot, "sample_workspace"):
        return robot.sample_workspace(n, seed=seed, return_q=True)[1]
    return robot.random_q(n, seed=seed)


def _position(robot, T):
    """Tool position (..., k) from what fkine returns: a pose's translation, or the SCARA's (x, y)."""
    T = np.asarray(T)
    return T if isinstance(robot, ParallelScara) else T[..., :3, 3]


def test_the_registry_builds_every_model():
    assert set(MODELS) == set(ROBOTS)
    for name, make in ROBOTS.items():
        assert type(robot_model(name)) is type(make()), name


@pytest.mark.parametrize("name", ROBOTS)
def test_names_and_shapes(name):
    robot = ROBOTS[name]()
    n = robot.n
    assert np.asarray(robot.qlim).shape == (2, n), f"{name}: qlim must be (2, n)"
    assert (np.asarray(robot.qlim)[0] < np.asarray(robot.qlim)[1]).all(), name
    for attr in ("qz", "qr"):
        assert np.asarray(getattr(robot, attr)).shape == (n,), f"{name}.{attr} must be a joint vector (n,)"
    assert np.isfinite(robot.qr).all(), name
    Q = _configs(robot, 5, seed=1)
    assert Q.shape == (5, n)
    batch = robot.fkine(Q)
    assert batch.shape[0] == 5, f"{name}: fkine of (N, n) batches on the leading axis"
    for i in range(5):
        np.testing.assert_allclose(batch[i], robot.fkine(Q[i]), atol=1e-12, err_msg=name)


@pytest.mark.parametrize("name", ROBOTS)
def test_ikine_returns_a_verified_result(name):
    robot = ROBOTS[name]()
    Q = _configs(robot, 6, seed=2)
    target = robot.fkine(Q)
    res = robot.ikine(target, seed=0) if not isinstance(robot, ParallelScara) else robot.ikine(target)
    assert isinstance(res, IKResult), f"{name}.ikine must return an IKResult"
    assert np.asarray(res.q).shape == Q.shape and np.asarray(res.success).shape == (6,)
    assert np.asarray(res.success).all(), f"{name}: {res.reason}"
    np.testing.assert_allclose(_position(robot, robot.fkine(res.q)), _position(robot, target), atol=1e-6)
    lo, hi = np.asarray(robot.qlim)
    assert ((res.q >= lo - 1e-9) & (res.q <= hi + 1e-9)).all(), name
    one = robot.ikine(target[0], seed=0) if not isinstance(robot, ParallelScara) else robot.ikine(target[0])
    assert np.asarray(one.q).shape == (robot.n,) and bool(one.success) is True


@pytest.mark.parametrize("name", ROBOTS)
def test_ikine_reports_an_unreachable_target_as_failed(name):
    robot = ROBOTS[name]()
    target = robot.fkine(robot.qr)
    far = np.array(target, dtype=float, copy=True)
    if isinstance(robot, ParallelScara):
        far = far + [0.0, 1.0]
        res = robot.ikine(far)
    else:
        far[:3, 3] += [2.0, 0.0, 0.0]
        res = robot.ikine(far, seed=0)
    assert res.success is False or not np.any(res.success), f"{name}: a target 1-2 m out of reach succeeded"
    assert str(res.reason) != "converged"


@pytest.mark.parametrize("name", ROBOTS)
def test_jacob0_is_the_derivative_of_fkine(name):
    robot = ROBOTS[name]()
    q = _configs(robot, 1, seed=3)[0]
    J = np.asarray(robot.jacob0(q))
    k = 2 if isinstance(robot, ParallelScara) else 3
    assert J.shape == ((2, 2) if isinstance(robot, ParallelScara) else (6, robot.n)), name
    h = 1e-6
    fd = np.column_stack([(_position(robot, robot.fkine(q + h * e)) - _position(robot, robot.fkine(q - h * e))) / (2 * h)
                          for e in np.eye(robot.n)])
    np.testing.assert_allclose(J[:k], fd, atol=1e-6, err_msg=name)


@pytest.mark.parametrize("name", DRIVEN)
def test_the_motor_interface_round_trips(name):
    robot = ROBOTS[name]()
    Q = _configs(robot, 8, seed=4)
    P = robot.tool_position(Q)
    assert P.shape == (8, len(robot.task_axes)), f"{name}: tool_position gives one coordinate per task axis"
    np.testing.assert_allclose(P, _position(robot, robot.fkine(Q)), atol=1e-12)
    M = robot.motors_from_joints(Q)
    assert M.shape == (8, robot.motor_count)
    np.testing.assert_allclose(robot.joints_from_motors(M), Q, atol=1e-12, err_msg="passive joints follow the motors")
    for p in P:
        qm = robot.motor_ikine(p)
        assert qm.shape == (robot.motor_count,)
        q = robot.check_motors(qm)
        np.testing.assert_allclose(q, robot.joints_from_motors(qm))
        np.testing.assert_allclose(robot.tool_position(q), p, atol=1e-9)


@pytest.mark.parametrize("name", DRIVEN)
def test_check_motors_refuses_what_the_mechanism_cannot_take(name):
    from labkit.errors import LabkitError
    robot = ROBOTS[name]()
    qm = robot.motors_from_joints(robot.qr)
    bad = qm.copy()
    bad[-1] = np.asarray(robot.qlim)[1, robot.motor_count - 1] + 0.5   # past the last motor's range
    if name == "desktop_arm":
        bad = qm.copy()
        bad[1], bad[2] = np.radians(-15.0), np.radians(-20.0)   # each motor in range; joint 4 = 125 deg > 90
    with pytest.raises(LabkitError, match="passive gripper link" if name == "desktop_arm" else "outside its range"):
        robot.check_motors(bad)
    assert robot.floor_z is None or robot.floor_z == 0.0


@pytest.mark.parametrize("config, target", [("desktop_arm", (0.30, 0.05, 0.10)), ("parallel_scara", (0.02, 0.10))])
def test_the_runtime_solves_one_ik_per_move_and_uses_no_model_name(config, target, monkeypatch):
    """hardware.Robot moves through the motor interface only: one closed-form IK per move_to, no IK at all for
    move_joints (the mechanism is checked from the angles), and nothing keyed on the config's model name."""
    from labkit.hardware import load_robot
    calls = {"ik": 0, "check": 0}
    with load_robot(config, backend="mock") as robot:
        model, q_home = robot.model, robot.home_q
        ik, check = model.ikine_geometric, model.check_motors

        def counting_ik(*a, **k):
            calls["ik"] += 1
            return ik(*a, **k)

        def counting_check(*a, **k):
            calls["check"] += 1
            return check(*a, **k)

        monkeypatch.setattr(model, "ikine_geometric", counting_ik)
        monkeypatch.setattr(model, "check_motors", counting_check)
        robot.move_to(*target)
        assert calls == {"ik": 1, "check": 0}, calls
        np.testing.assert_allclose(robot.position, target, atol=2e-3)
        robot.config["model"] = "renamed"            # the runtime never reads the name again
        robot.move_joints(q_home)
        assert calls == {"ik": 1, "check": 1}, calls
        with pytest.raises(Exception, match=r"^[a-zA-Z ]+: (?!.*(desktop arm|parallel SCARA): ).*no step was sent"):
            robot.move_to(*(np.asarray(target) + np.r_[0.5, np.zeros(len(target) - 1)]))   # out of reach: named once
