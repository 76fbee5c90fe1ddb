"""Every registered robot speaks one interface: the same names mean the same, the same shapes, batch on a leading axis.

The tests run over ``labkit.robots.MODELS`` plus a fourth, toy robot registered here (a 2-link planar arm,
:class:`ToyPlanarArm`) and never ask which robot they hold: what a test needs of a model beyond
:class:`~labkit.robots.RobotModel` it asks of a protocol (:class:`~labkit.robots.ArmModel`,
:class:`~labkit.robots.SteppedModel`), by the parametrisation. The toy then goes through the 3-D view, the
workspace plot, the teach pendant and URDF export with nothing outside this file edited.
"""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from labkit.errors import InputError, LabkitError
from labkit.kinematics import Chain, IKResult, RevoluteDH
from labkit.robots import ArmModel, MODELS, ModelEntry, RobotModel, SteppedModel, robot_model, views_of


class ToyPlanarArm(Chain):
    """A planar 2R arm (0.12 m and 0.09 m links) whose tool moves in the x-y plane; elbow-up closed-form IK."""

    model_key = "toy_planar"
    task_axes = ("x", "y")

    def __init__(self, l1=0.12, l2=0.09):
        super().__init__([RevoluteDH(a=l1, qlim=(-2.5, 2.5)), RevoluteDH(a=l2, qlim=(0.2, 2.8))],
                         name="toy planar arm", qr=[0.3, 1.0])
        self.l1, self.l2 = l1, l2

    def tool_position(self, q):
        return self.fkine(q)[..., :2, 3]

    def ikine_point(self, p, tol=1e-9):
        P = np.asarray(p, dtype=float)
        Pb = P.reshape(-1, 2)
        c2 = (np.sum(Pb ** 2, axis=1) - self.l1 ** 2 - self.l2 ** 2) / (2 * self.l1 * self.l2)
        q2 = np.arccos(np.clip(c2, -1, 1))
        q1 = np.arctan2(Pb[:, 1], Pb[:, 0]) - np.arctan2(self.l2 * np.sin(q2), self.l1 + self.l2 * np.cos(q2))
        q1 = (q1 + np.pi) % (2 * np.pi) - np.pi
        q = np.column_stack([q1, q2])
        residual = np.linalg.norm(self.tool_position(q) - Pb, axis=1)
        ok = (np.abs(c2) <= 1) & self.within_limits(q) & (residual <= tol)
        reason = np.where(ok, "converged", f"{self.name}: target out of reach or outside the joint ranges")
        q[~ok] = np.nan
        if P.ndim == 1:
            return IKResult(q[0], bool(ok[0]), 0, 1, float(residual[0]), str(reason[0]))
        return IKResult(q, ok, np.zeros(len(Pb), int), np.ones(len(Pb), int), residual, reason)


TOY = "toy_planar"
TOY_ENTRY = ModelEntry(ToyPlanarArm, {"visual": "chain", "gripper": "sphere", "workspace": "joints", "urdf": "chain"})
ENTRIES = {**MODELS, TOY: TOY_ENTRY}
ALL = list(ENTRIES)
ARMS = [k for k, e in ENTRIES.items() if isinstance(e.make(), ArmModel)]
STEPPED = [k for k, e in ENTRIES.items() if isinstance(e.make(), SteppedModel)]


@pytest.fixture(autouse=True)
def toy_registered(monkeypatch):
    """The toy is one registry entry, as any fourth robot would be."""
    monkeypatch.setitem(MODELS, TOY, TOY_ENTRY)


def _configs(robot, n, seed):
    """n configurations the robot's own point IK reaches (its working space, passive joints as the model sets them):
    random joints inside qlim, kept where the tool position exists and ikine_point solves it back."""
    rng = np.random.default_rng(seed)
    lo, hi = np.asarray(robot.qlim, dtype=float)
    lo, hi = np.where(np.isfinite(lo), lo, -np.pi), np.where(np.isfinite(hi), hi, np.pi)
    found = []
    while len(found) < n:
        for q in lo + (hi - lo) * rng.random((4 * n, robot.n)):
            try:
                p = robot.tool_position(q)
            except LabkitError:                  # a closed chain that does not close there
                continue
            res = robot.ikine_point(p)
            if res.success:
                found.append(res.q)
            if len(found) == n:
                break
    return np.array(found)


def test_the_protocols_sort_the_registry_by_what_a_model_has():
    assert {"desktop_arm", "parallel_scara", "panda", TOY} <= set(MODELS)
    for key in MODELS:
        robot = robot_model(key)
        assert isinstance(robot, RobotModel), key
        assert robot.model_key == key and views_of(robot) is MODELS[key].views, key
    assert len(ARMS) >= 3 and len(STEPPED) >= 2 and set(ALL) - set(ARMS), "the SCARA is a robot model, not an arm"
    assert not isinstance(object(), RobotModel)


@pytest.mark.parametrize("name", ALL)
def test_names_and_shapes(name):
    robot = robot_model(name)
    n, k = robot.n, len(robot.task_axes)
    assert set(robot.task_axes) <= {"x", "y", "z"} and robot.task_axes[:2] == ("x", "y"), name
    assert np.asarray(robot.qlim).shape == (2, n), f"{name}: qlim must be (2, n)"
    assert (np.asarray(robot.qlim)[0] < np.asarray(robot.qlim)[1]).all(), name
    for attr in ("qz", "qr"):
        assert np.asarray(getattr(robot, attr)).shape == (n,), f"{name}.{attr} must be a joint vector (n,)"
    assert np.isfinite(robot.qr).all(), name
    Q = _configs(robot, 5, seed=1)
    assert Q.shape == (5, n)
    P = robot.tool_position(Q)
    assert P.shape == (5, k), f"{name}: tool_position gives one coordinate per task axis"
    for i in range(5):
        np.testing.assert_allclose(P[i], robot.tool_position(Q[i]), atol=1e-12, err_msg=name)


@pytest.mark.parametrize("name", ALL)
def test_ikine_point_returns_a_verified_result(name):
    robot = robot_model(name)
    Q = _configs(robot, 6, seed=2)
    target = robot.tool_position(Q)
    res = robot.ikine_point(target)
    assert isinstance(res, IKResult), f"{name}.ikine_point must return an IKResult"
    assert np.asarray(res.q).shape == Q.shape and np.asarray(res.success).shape == (6,)
    assert np.asarray(res.success).all(), f"{name}: {res.reason}"
    np.testing.assert_allclose(robot.tool_position(res.q), target, atol=1e-6)
    lo, hi = np.asarray(robot.qlim)
    assert ((res.q >= lo - 1e-9) & (res.q <= hi + 1e-9)).all(), name
    one = robot.ikine_point(target[0])
    assert np.asarray(one.q).shape == (robot.n,) and bool(one.success) is True


@pytest.mark.parametrize("name", ALL)
def test_ikine_point_reports_an_unreachable_target_as_failed(name):
    robot = robot_model(name)
    far = np.array(robot.tool_position(robot.qr), dtype=float)
    far[0] += 2.0                                   # 2 m along x: beyond every course robot's reach
    res = robot.ikine_point(far)
    assert res.success is False, f"{name}: a target 2 m out of reach succeeded"
    assert str(res.reason) != "converged"


def _fd_jacobian(robot, q, h=1e-6):
    """(6, n) by central differences of fkine: translation, and the rotation's angular velocity."""
    cols = []
    for e in np.eye(robot.n):
        Tp, Tm = robot.fkine(q + h * e), robot.fkine(q - h * e)
        dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ robot.fkine(q)[:3, :3].T
        cols.append(np.r_[(Tp[:3, 3] - Tm[:3, 3]) / (2 * h), dR[2, 1], dR[0, 2], dR[1, 0]])
    return np.column_stack(cols)


@pytest.mark.parametrize("name", ARMS)
def test_an_arm_has_poses_pose_ik_and_the_geometric_jacobian(name):
    robot = robot_model(name)
    Q = _configs(robot, 4, seed=3)
    T = robot.fkine(Q)
    assert T.shape == (4, 4, 4), f"{name}: fkine of (N, n) is (N, 4, 4)"
    axes = [("x", "y", "z").index(a) for a in robot.task_axes]
    np.testing.assert_allclose(robot.tool_position(Q), T[:, axes, 3], atol=1e-12, err_msg="tool_position is fkine's")
    assert np.asarray(robot.base).shape == (4, 4) and np.asarray(robot.tool).shape == (4, 4)
    res = robot.ikine(T, seed=0)
    assert isinstance(res, IKResult) and np.asarray(res.success).all(), f"{name}: {res.reason}"
    np.testing.assert_allclose(robot.fkine(res.q), T, atol=1e-5)
    J = np.asarray(robot.jacob0(Q[0]))
    assert J.shape == (6, robot.n), name
    np.testing.assert_allclose(J, _fd_jacobian(robot, Q[0]), atol=1e-6, err_msg=name)


@pytest.mark.parametrize("name", STEPPED)
def test_the_motor_interface_round_trips(name):
    robot = robot_model(name)
    Q = _configs(robot, 8, seed=4)
    M = robot.motors_from_joints(Q)
    assert M.shape == (8, robot.motor_count)
    np.testing.assert_allclose(robot.joints_from_motors(M), Q, atol=1e-12, err_msg="passive joints follow the motors")
    for p in robot.tool_position(Q):
        qm = robot.motor_ikine(p)
        assert qm.shape == (robot.motor_count,)
        q = robot.check_motors(qm)
        np.testing.assert_allclose(q, robot.joints_from_motors(qm))
        np.testing.assert_allclose(robot.tool_position(q), p, atol=1e-9)
    assert robot.floor_z is None or np.isfinite(robot.floor_z)


@pytest.mark.parametrize("name", STEPPED)
def test_check_motors_refuses_what_the_mechanism_cannot_take(name):
    """Motor angles inside every motor's range whose model joints leave ``qlim`` (a passive joint) or whose tool
    has no position (a closed chain that does not close) are refused; what it accepts has both."""
    robot = robot_model(name)
    lo, hi = np.asarray(robot.qlim)[:, :robot.motor_count]
    refused = accepted = 0
    for qm in lo + (hi - lo) * np.random.default_rng(9).random((300, robot.motor_count)):
        q = robot.joints_from_motors(qm)
        try:
            robot.tool_position(q)
            impossible = bool(((q < robot.qlim[0] - 1e-9) | (q > robot.qlim[1] + 1e-9)).any())
        except LabkitError:
            impossible = True
        try:
            np.testing.assert_allclose(robot.check_motors(qm), q)
            accepted += 1
            assert not impossible, f"{name}: accepted motors {qm} whose joints {q} it cannot take"
        except LabkitError:
            refused += 1
    assert refused and accepted, (refused, accepted)
    with pytest.raises(LabkitError):
        robot.motor_ikine(robot.tool_position(robot.qr) + np.r_[2.0, np.zeros(len(robot.task_axes) - 1)])


@pytest.mark.parametrize("config", STEPPED)
def test_the_runtime_solves_one_ik_per_move_and_uses_no_model_name(config, monkeypatch):
    """hardware.Robot moves through the motor interface only: one IK per move_to, no IK at all for move_joints
    (the mechanism is checked from the angles), and nothing keyed on the config's model name."""
    from labkit.hardware import load_robot
    calls = {"ik": 0, "check": 0}
    with load_robot(config, backend="mock") as robot:
        model, q_home = robot.model, robot.home_q
        target = model.tool_position(_configs(model, 1, seed=5)[0])
        ik, check = model.motor_ikine, model.check_motors

        def counting_ik(*a, **k):
            calls["ik"] += 1
            return ik(*a, **k)

        def counting_check(*a, **k):
            calls["check"] += 1
            return check(*a, **k)

        monkeypatch.setattr(model, "motor_ikine", counting_ik)
        monkeypatch.setattr(model, "check_motors", counting_check)
        robot.move_to(*target)
        assert calls == {"ik": 1, "check": 0}, calls
        np.testing.assert_allclose(robot.position, target, atol=2e-3)
        robot.config["model"] = "renamed"            # the runtime never reads the name again
        robot.move_joints(q_home)
        assert calls == {"ik": 1, "check": 1}, calls
        with pytest.raises(Exception, match=r"^[a-zA-Z ]+: (?!.*(desktop arm|parallel SCARA): ).*no step was sent"):
            robot.move_to(*(np.asarray(target) + np.r_[0.5, np.zeros(len(target) - 1)]))   # out of reach: named once


# -- the fourth robot through the views, the pendant and URDF export ------------------------------------------

def test_an_unregistered_model_is_refused_by_name(monkeypatch):
    from labkit.viz import visual_for
    monkeypatch.delitem(MODELS, TOY)
    with pytest.raises(InputError, match="toy_planar.*MODELS"):
        visual_for(ToyPlanarArm())


def test_the_toy_is_drawn_in_3d_where_its_fk_puts_it():
    from labkit.viz import Viewer
    toy = robot_model(TOY)
    q = _configs(toy, 1, seed=6)[0]
    v = Viewer(live=False)
    v.show(toy, q, name="toy")
    np.testing.assert_allclose(v.scene.world_transform("/labkit/toy/tool"), toy.fkine(q), atol=1e-12)
    Q = _configs(toy, 5, seed=7)
    v.animate(toy, Q, dt=0.1, name="toy")
    np.testing.assert_allclose(v.scene.frames("/labkit/toy/tool")[-1], toy.fkine(Q[-1]), atol=1e-9)


def test_the_toys_workspace_plot_shows_its_reachable_points():
    pytest.importorskip("matplotlib")
    import matplotlib.pyplot as plt
    from labkit.viz import plot_workspace
    toy = robot_model(TOY)
    ax = plot_workspace(toy, n=300, seed=1)
    xy = ax.collections[0].get_offsets() / 1000
    assert len(xy) == 300 and ax.get_title() == "toy planar arm: 300 reachable tool positions (top view)"
    r = np.hypot(*np.asarray(xy).T)
    assert (r <= toy.l1 + toy.l2 + 1e-9).all() and (r >= np.sqrt(toy.l1 ** 2 + toy.l2 ** 2 + 2 * toy.l1 * toy.l2
                                                                  * np.cos(2.8)) - 1e-9).all()
    assert toy.ikine_point(xy).success.all(), "every plotted point is one the toy's IK reaches"
    with pytest.raises(InputError, match="z task axis"):
        plot_workspace(toy, n=10, view="side")
    plt.close("all")


def test_the_pendant_jogs_the_toy_in_its_plane():
    from labkit.cells import TeachPendant
    toy = robot_model(TOY)
    moves = []
    tp = TeachPendant(toy, drivers=[moves.append], step=0.01)
    assert tp.n_sliders == 2
    p0 = tp.tool_position()
    assert tp.jog("x", -0.01), tp.message
    np.testing.assert_allclose(tp.tool_position(), p0 + [-0.01, 0.0], atol=1e-9)
    np.testing.assert_allclose(tp.viewer.scene.world_transform("/labkit/pendant/tool"), toy.fkine(tp.q), atol=1e-12)
    assert moves and np.allclose(moves[-1], tp.q)
    assert tp.jog("z", 0.01) is False and "x, y only" in tp.message
    assert tp.jog("x", 1.0) is False and "refused" in tp.message
    assert tp.set_joint(1, 0.1) is False and "outside" in tp.message     # below the elbow's 0.2 rad
    assert tp.set_joint(1, 1.5) and tp.q[1] == pytest.approx(1.5)


def test_the_toys_urdf_reproduces_its_fk():
    from test_viz_urdf import urdf_fk
    from labkit.viz import robot_to_urdf
    toy = robot_model(TOY)
    text = robot_to_urdf(toy)
    root = ET.fromstring(text)
    assert root.get("name") == TOY
    joints = [j for j in root.iter("joint") if j.get("type") == "revolute"]
    assert [j.get("name") for j in joints] == ["joint1", "joint2"]
    lim = [(float(j.find("limit").get("lower")), float(j.find("limit").get("upper"))) for j in joints]
    np.testing.assert_allclose(np.array(lim).T, toy.qlim)
    for q in _configs(toy, 4, seed=8):
        links = urdf_fk(text, {"joint1": q[0], "joint2": q[1]})
        np.testing.assert_allclose(links["tool"], toy.fkine(q), atol=1e-9)
