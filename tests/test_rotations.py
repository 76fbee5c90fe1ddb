import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from labkit.errors import InputError
from labkit.kinematics import (euler_to_quat, matrix_to_quat, quat_to_euler, quat_to_matrix,
                               rotvec_from_matrix, rotx, roty, rotz)


def test_seed001_euler_example_and_its_sign_slip():
    # seed 001 §3.3.7: Euler (170, 80, 30) deg about fixed x, y, z
    q = euler_to_quat([170, 80, 30], "xyz", degrees=True, order="wxyz")
    np.testing.assert_allclose(q, [0.230, 0.723, 0.252, -0.601], atol=1e-3)
    # independent: compose the three fixed-axis rotations by hand, R = Rz Ry Rx
    R = rotz(np.radians(30)) @ roty(np.radians(80)) @ rotx(np.radians(170))
    np.testing.assert_allclose(quat_to_matrix(q), R, atol=1e-12)
    # the thesis prints z = +0.601: that quaternion is a different rotation
    printed = np.array([0.230, 0.723, 0.252, 0.601])
    assert np.abs(quat_to_matrix(printed / np.linalg.norm(printed)) - R).max() > 0.5


def test_quaternion_orders_and_round_trips():
    rng = np.random.default_rng(0)
    ang = rng.uniform(-np.pi / 2 + 0.1, np.pi / 2 - 0.1, (50, 3))
    q_wxyz = euler_to_quat(ang, "xyz")
    q_xyzw = euler_to_quat(ang, "xyz", order="xyzw")
    np.testing.assert_allclose(q_wxyz[:, 1:], q_xyzw[:, :3])
    np.testing.assert_allclose(q_wxyz[:, 0], q_xyzw[:, 3])
    assert (q_wxyz[:, 0] >= 0).all()
    np.testing.assert_allclose(quat_to_euler(q_wxyz, "xyz"), ang, atol=1e-12)
    R = Rotation.from_euler("xyz", ang).as_matrix()
    np.testing.assert_allclose(np.abs(np.einsum("ki,ki->k", matrix_to_quat(R), q_wxyz)), 1, atol=1e-12)


def test_bad_quaternion_input():
    with pytest.raises(InputError, match="order"):
        euler_to_quat([0, 0, 0], order="wzyx")
    with pytest.raises(InputError, match="zero norm"):
        quat_to_matrix([0, 0, 0, 0])
    with pytest.raises(InputError, match="4 components"):
        quat_to_matrix([1, 0, 0])
    with pytest.raises(InputError, match="finite"):
        euler_to_quat([np.nan, 0, 0])


def test_rotvec_matches_scipy_including_near_pi():
    rng = np.random.default_rng(1)
    rv = Rotation.random(200, random_state=2).as_rotvec()
    axes = rng.normal(size=(6, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    extra = np.vstack([axes * np.pi, axes * (np.pi - 1e-9), axes * 1e-9, np.zeros((1, 3))])
    rv = np.vstack([rv, extra])
    R = Rotation.from_rotvec(rv).as_matrix()
    got = rotvec_from_matrix(R)
    # same rotation (rotvec at exactly pi is defined up to sign)
    np.testing.assert_allclose(Rotation.from_rotvec(got).as_matrix(), R, atol=1e-7)
    np.testing.assert_allclose(np.linalg.norm(got, axis=1), np.linalg.norm(rv, axis=1), atol=1e-7)
