"""Viewer scene content through the recording backend: objects present, transforms equal to FK."""

import subprocess
import sys

import numpy as np
import pytest

from labkit.errors import InputError
from labkit.robots import ParallelScara, desktop_arm, panda
from labkit.viz import RecordingBackend, Viewer, viewer_mode

CHAINS = [desktop_arm, panda]


def test_import_labkit_viz_is_light():
    code = ("import sys, labkit.viz; "
            "print(' '.join(m for m in ('meshcat', 'matplotlib', 'ipywidgets', 'zmq', 'IPython', 'umsgpack') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"import labkit.viz pulled in: {out.stdout}"


@pytest.mark.parametrize("make", CHAINS)
def test_show_chain_frames_equal_fkine(make):
    robot = make()
    v = Viewer(live=False)
    q = robot.random_q(seed=3)
    v.show(robot, q)
    root = f"/labkit/{v._visuals and list(v._visuals.values())[0].name}"
    F = robot.fkine_all(q)
    for j in range(robot.n + 1):
        np.testing.assert_allclose(v.scene.world_transform(f"{root}/frame{j}"), F[j], atol=1e-12)
    np.testing.assert_allclose(v.scene.world_transform(f"{root}/tool"), robot.fkine(q), atol=1e-12)
    paths = v.scene.paths(root)
    assert f"{root}/base/plate" in paths
    assert sum("/joint" in p for p in paths) == robot.n  # one axis marker per joint
    assert any(p.startswith(f"{root}/tool/gripper/") for p in paths)
    links = [p for p in paths if "/link" in p]
    assert len(links) >= robot.n - 1  # every non-zero DH length drawn


def test_link_cylinders_span_the_dh_lengths():
    arm = desktop_arm()
    v = Viewer(live=False).show(arm, arm.qr)
    root = "/labkit/desktop_arm"
    g = v.scene.geometry(f"{root}/frame0/link1_d")
    assert g["kind"] == "cylinder" and g["length"] == pytest.approx(arm.d1)
    for j, a in ((2, arm.a1), (3, arm.a2), (4, arm.a3)):
        g = v.scene.geometry(f"{root}/frame{j}/link{j}_a")
        assert g["length"] == pytest.approx(a)
        # the a-cylinder ends at frame j's origin and starts at frame j-1's origin
        T = v.scene.world_transform(f"{root}/frame{j}/link{j}_a")
        ends = [T[:3, 3] + s * a / 2 * T[:3, 2] for s in (-1, 1)]
        F = arm.fkine_all(arm.qr)
        want = [F[j - 1][:3, 3], F[j][:3, 3]]
        got = sorted(ends, key=lambda p: np.linalg.norm(p - want[0]))
        np.testing.assert_allclose(got, want, atol=1e-12)


def test_frames_option_draws_triads_and_base_moves_robot():
    arm = desktop_arm()
    base = np.eye(4)
    base[:3, 3] = (0.5, -0.2, 0.1)
    v = Viewer(live=False).show(arm, arm.qz, frames=True, base=base, name="left_arm")
    triads = [p for p in v.scene.paths("/labkit/left_arm") if p.endswith("/triad")]
    assert len(triads) == arm.n + 2
    np.testing.assert_allclose(v.scene.world_transform("/labkit/left_arm/tool"), base @ arm.fkine(arm.qz),
                               atol=1e-12)


def test_animate_chain_every_frame_equals_fkine():
    arm = desktop_arm()
    Q = arm.random_q(12, seed=1)
    v = Viewer(live=False).animate(arm, Q, dt=0.1)
    assert v.scene.n_frames == 12
    times, _ = v.scene.tracks["/labkit/desktop_arm/tool"]
    np.testing.assert_allclose(times, 0.1 * np.arange(12))
    np.testing.assert_allclose(v.scene.frames("/labkit/desktop_arm/tool"), arm.fkine(Q), atol=1e-12)
    F = arm.fkine_all(Q)
    for k in (0, 5, 11):
        for j in range(arm.n + 1):
            np.testing.assert_allclose(v.scene.world_transform(f"/labkit/desktop_arm/frame{j}", frame=k),
                                       F[k, j], atol=1e-12)
    # the still view shows the first configuration
    np.testing.assert_allclose(v.scene.world_transform("/labkit/desktop_arm/tool"), arm.fkine(Q[0]), atol=1e-12)


def test_two_robots_share_one_timeline():
    arm, sc = desktop_arm(), ParallelScara()
    v = Viewer(live=False)
    v.animate(arm, arm.random_q(5, seed=0), dt=0.2)
    phi = sc.ikine_geometric(sc.sample_workspace(8, seed=0))
    v.animate(sc, phi, dt=0.1, base=(0.4, 0, 0))
    assert "/labkit/desktop_arm/tool" in v.scene.tracks and "/labkit/parallel_scara/tcp" in v.scene.tracks
    assert v.scene.n_frames == 8


@pytest.mark.parametrize("branch", ["out", "in"])
def test_scara_closed_chain_consistent_with_fk(branch):
    sc = ParallelScara()
    P = sc.sample_workspace(6, seed=2)
    phi = sc.ikine_geometric(P, branch=branch, check_workspace=branch == "out")
    v = Viewer(live=False).animate(sc, phi, dt=0.1)
    root = "/labkit/parallel_scara"
    AL, AR = sc.elbows(phi)
    tcp = sc.fkine(phi)
    if branch == "out":
        np.testing.assert_allclose(tcp, P, atol=1e-9)
    for k in range(len(P)):
        W = {n: v.scene.world_transform(f"{root}/{n}", frame=k) for n in
             ("proximal_L", "proximal_R", "distal_L", "distal_R", "tcp")}
        tip = lambda T, L: (T @ [L, 0, 0, 1])[:2]  # noqa: E731
        np.testing.assert_allclose(W["proximal_L"][:2, 3], [-sc.e, 0], atol=1e-12)
        np.testing.assert_allclose(W["proximal_R"][:2, 3], [sc.e, 0], atol=1e-12)
        np.testing.assert_allclose(tip(W["proximal_L"], sc.l1), AL[k], atol=1e-12)
        np.testing.assert_allclose(tip(W["proximal_R"], sc.l1), AR[k], atol=1e-12)
        np.testing.assert_allclose(W["distal_L"][:2, 3], AL[k], atol=1e-12)
        np.testing.assert_allclose(W["distal_R"][:2, 3], AR[k], atol=1e-12)
        # both distal arms end exactly at the TCP of the model's FK: the loop is closed
        np.testing.assert_allclose(tip(W["distal_L"], sc.l2), tcp[k], atol=1e-12)
        np.testing.assert_allclose(tip(W["distal_R"], sc.l2), tcp[k], atol=1e-12)
        np.testing.assert_allclose(W["tcp"][:2, 3], tcp[k], atol=1e-12)
    assert f"{root}/tcp/gripper/magnet" in v.scene.paths()


def test_markers_points_paths_table_camera_force():
    v = Viewer(live=False)
    T = np.eye(4)
    T[:3, 3] = (0.1, 0.2, 0.3)
    v.target((0.2, 0.0, 0.1), name="goal")
    v.target(T, name="pose")
    v.points(np.random.default_rng(0).random((50, 3)), name="ws")
    v.points(np.zeros((4, 2)), name="flat")
    v.polyline(np.column_stack([np.linspace(0, 1, 10)] * 3), name="traj")
    v.table(image=np.zeros((8, 8, 3), np.uint8))
    v.camera_frustum(T, K=[[500, 0, 320], [0, 500, 240], [0, 0, 1]], image_size=(640, 480))
    v.force((0, 0, 0.2), (0, 0, -5.0), name="push")
    p = set(v.scene.paths())
    for want in ("/labkit/markers/goal/ball", "/labkit/markers/pose/triad", "/labkit/points/ws",
                 "/labkit/points/flat", "/labkit/paths/traj", "/labkit/scene/table", "/labkit/scene/camera/frustum",
                 "/labkit/forces/push/head", "/labkit/forces/push/shaft"):
        assert want in p, want
    assert v.scene.geometry("/labkit/scene/table")["kind"] == "image_plane"
    np.testing.assert_allclose(v.scene.world_transform("/labkit/markers/goal")[:3, 3], (0.2, 0, 0.1))
    np.testing.assert_allclose(v.scene.world_transform("/labkit/scene/camera"), T)
    # the arrow points along the force, 5 N * 0.01 m/N = 5 cm long
    Tf = v.scene.world_transform("/labkit/forces/push/head")
    np.testing.assert_allclose(Tf[:3, 2], (0, 0, -1), atol=1e-12)
    assert Tf[2, 3] < 0.2 and Tf[2, 3] > 0.2 - 0.05


def test_bad_input_is_refused_clearly():
    arm = desktop_arm()
    v = Viewer(live=False)
    with pytest.raises(InputError, match="shape"):
        v.show(arm, [0.0, 0.1])
    with pytest.raises(InputError, match="animate"):
        v.show(arm, np.zeros((3, 4)))
    with pytest.raises(InputError, match="dt"):
        v.animate(arm, np.zeros((3, 4)), dt=0)
    with pytest.raises(InputError, match="cannot draw"):
        v.show(object())
    with pytest.raises(InputError, match="colour"):
        v.target((0, 0, 0), color=(2, 0, 0))


def test_delete_removes_subtree():
    v = Viewer(live=False).show(desktop_arm())
    v.target((0, 0, 0))
    v.delete("/labkit/desktop_arm")
    assert not v.scene.paths("/labkit/desktop_arm") and v.scene.paths("/labkit/markers")
    v.show(desktop_arm())  # drawn again from scratch
    assert v.scene.paths("/labkit/desktop_arm")


def test_recording_backend_inspection():
    rec = RecordingBackend()
    T = np.eye(4)
    T[0, 3] = 1.0
    rec.set_transform("/a", T)
    rec.set_transform("a/b/", T)
    assert rec.world_transform("/a/b")[0, 3] == 2.0
    with pytest.raises(InputError):
        rec.set_animation({"/a": ([0.0, 0.0], np.stack([T, T]))})
    assert rec.commands[0][0] == "set_transform"


def test_viewer_mode_rules(monkeypatch):
    for k in ("LABKIT_VIEWER", "CI", "COLAB_RELEASE_TAG"):
        monkeypatch.delenv(k, raising=False)
    assert viewer_mode(False) == "static" and viewer_mode(True) == "live"
    assert viewer_mode() == "static"  # not inside a notebook kernel
    monkeypatch.setenv("LABKIT_VIEWER", "static")
    assert viewer_mode() == "static"
    monkeypatch.setenv("LABKIT_VIEWER", "bogus")
    with pytest.raises(InputError):
        viewer_mode()
    monkeypatch.delenv("LABKIT_VIEWER")
    monkeypatch.setenv("JUPYTERHUB_API_TOKEN", "x")
    assert viewer_mode() == "static"


def test_animate_node_moves_any_object_on_the_robots_timeline():
    from labkit.viz import shapes

    arm = desktop_arm()
    v = Viewer(live=False)
    v.animate(arm, arm.random_q(3, seed=1), dt=0.5)
    v.set_object("/labkit/scene/ball", shapes.sphere(0.01), T=np.diag([1.0, 1, 1, 1]))
    v.force((0, 0, 0), (0, 0, -1.0), name="w")
    R = v.scene.transforms["/labkit/forces/w"][:3, :3].copy()
    v.animate_node("/labkit/scene/ball", [0, 1], [[0, 0, 0], [0.1, 0, 0]])
    v.animate_node("/labkit/forces/w", [0, 1], [[0, 0, 0], [0, 0.2, 0]])
    tracks = v.scene.tracks
    assert "/labkit/scene/ball" in tracks and any(p.startswith("/labkit/desktop_arm") for p in tracks)
    np.testing.assert_allclose(tracks["/labkit/scene/ball"][1][1][:3, 3], [0.1, 0, 0])
    np.testing.assert_allclose(tracks["/labkit/forces/w"][1][1][:3, :3], R)  # positions keep the orientation
    v.animate(arm, arm.random_q(3, seed=2), dt=0.5)  # a later robot animation keeps the node's track
    assert "/labkit/scene/ball" in v.scene.tracks
    before = dict(v.scene.tracks)
    for times, poses in (([0, 1], [[0, 0, 0]]), ([1, 0], [[0, 0, 0], [1, 0, 0]]),
                         ([0, 1], [[0, 0, 0], [np.nan, 0, 0]]), ([0, 1], np.zeros((2, 3, 3)))):
        with pytest.raises(InputError, match="animate_node"):
            v.animate_node("/labkit/scene/ball", times, poses)
    assert v.scene.tracks.keys() == before.keys()  # a refused call changes nothing


def test_handover_view_shows_the_stages():
    from labkit.motion import simulate_handover
    from labkit.viz.scenes import STIFFNESS_COLOURS, handover_view

    h = simulate_handover(seed=0)
    tracks = handover_view(h, frame_dt=0.1).scene.tracks
    dt = h.t[1] - h.t[0]
    k = np.arange(0, len(h.t), int(round(0.1 / dt)))  # the animation's frames
    for level in STIFFNESS_COLOURS:
        t, T = tracks[f"/labkit/scene/lamp_{level:.0f}"]
        for ti, Ti in zip(t, T):
            frame = k[np.searchsorted(h.t[k], ti + 1e-9) - 1]  # the frame on screen at time ti
            # the lamp sits up in the tower (z > 0.2 m) exactly while that frame is at its stiffness
            assert (Ti[2, 3] > 0.2) == (h.K[frame] == level), (level, ti, h.K[frame])
    # the fruit rides with the TCP from the grasp to the release
    held = np.flatnonzero(h.holding)
    t, T = tracks["/labkit/scene/fruit"]
    for ti, Ti in zip(t, T):
        j = int(round((ti - h.t[0]) / dt))
        np.testing.assert_allclose(Ti[:3, 3], h.x[np.clip(j, held[0], held[-1])], atol=1e-12)
    with pytest.raises(InputError, match="frame_dt"):
        handover_view(h, frame_dt=0)
