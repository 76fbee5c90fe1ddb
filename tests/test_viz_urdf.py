"""URDF files of the desktop arm and the SCARA: parsed with xml.etree, their joint-chain FK against the models."""

import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from labkit.robots import ParallelScara, desktop_arm, panda
from labkit.viz import chain_to_urdf, scara_joint_values, scara_to_urdf, write_urdfs

HERE = os.path.dirname(__file__)
URDF_DIR = os.path.join(HERE, "..", "hardware", "urdf")


def _origin(el):
    o = el.find("origin")
    T = np.eye(4)
    if o is not None:
        T[:3, :3] = Rotation.from_euler("xyz", [float(v) for v in o.get("rpy", "0 0 0").split()]).as_matrix()
        T[:3, 3] = [float(v) for v in o.get("xyz", "0 0 0").split()]
    return T


def urdf_fk(text, values):
    """World pose of every link of a URDF tree (independent of labkit.viz.urdf): {link: (4, 4)}."""
    root = ET.fromstring(text)
    links = {l.get("name") for l in root.findall("link")}
    joints = root.findall("joint")
    children = {j.find("child").get("link") for j in joints}
    (base,) = links - children
    poses = {base: np.eye(4)}
    pending = list(joints)
    while pending:
        for j in list(pending):
            parent, child = j.find("parent").get("link"), j.find("child").get("link")
            if parent not in poses:
                continue
            T = poses[parent] @ _origin(j)
            if j.get("type") in ("revolute", "continuous"):
                axis = np.array([float(v) for v in j.find("axis").get("xyz").split()])
                R = np.eye(4)
                R[:3, :3] = Rotation.from_rotvec(axis * values[j.get("name")]).as_matrix()
                T = T @ R
            poses[child] = T
            pending.remove(j)
    return poses


@pytest.mark.parametrize("make", [desktop_arm, panda])
def test_chain_urdf_fk_matches_model(make):
    robot = make()
    text = chain_to_urdf(robot)
    root = ET.fromstring(text)
    revolute = [j for j in root.findall("joint") if j.get("type") == "revolute"]
    assert [j.get("name") for j in revolute] == [f"joint{k + 1}" for k in range(robot.n)]
    for j, lo, hi in zip(revolute, *robot.qlim):
        lim = j.find("limit")
        assert float(lim.get("lower")) == pytest.approx(lo) and float(lim.get("upper")) == pytest.approx(hi)
    for q in robot.random_q(5, seed=4):
        poses = urdf_fk(text, {f"joint{k + 1}": v for k, v in enumerate(q)})
        F = robot.fkine_all(q)
        for k in range(robot.n + 1):
            np.testing.assert_allclose(poses[f"frame{k}"], F[k], atol=1e-9)
        np.testing.assert_allclose(poses["tool"], robot.fkine(q), atol=1e-9)


def test_scara_urdf_both_branches_close_at_the_model_tcp():
    sc = ParallelScara()
    text = scara_to_urdf(sc)
    root = ET.fromstring(text)
    assert {j.get("name") for j in root.findall("joint") if j.get("type") == "revolute"} == {
        "motor_L", "motor_R", "elbow_L", "elbow_R"}
    for phi in sc.ikine_geometric(sc.sample_workspace(6, seed=5)):
        poses = urdf_fk(text, scara_joint_values(sc, phi))
        tcp = sc.fkine(phi)
        np.testing.assert_allclose(poses["tcp"][:2, 3], tcp, atol=1e-9)
        np.testing.assert_allclose(poses["distal_R_end"][:3, 3], poses["tcp"][:3, 3], atol=1e-9)  # loop closure
        AL, AR = sc.elbows(phi)
        np.testing.assert_allclose(poses["distal_L"][:2, 3], AL, atol=1e-9)
        np.testing.assert_allclose(poses["distal_R"][:2, 3], AR, atol=1e-9)


def test_committed_urdf_files_are_up_to_date(tmp_path):
    for path in write_urdfs(str(tmp_path)):
        name = os.path.basename(path)
        committed = os.path.join(URDF_DIR, name)
        assert os.path.exists(committed), f"hardware/urdf/{name} missing: run labkit.viz.write_urdfs('hardware/urdf')"
        with open(path) as a, open(committed) as b:
            assert a.read() == b.read(), f"hardware/urdf/{name} is stale: regenerate with labkit.viz.write_urdfs"
