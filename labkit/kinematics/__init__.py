"""Serial-chain kinematics: DH and modified-DH links, FK, Jacobians, IK, rotations."""

from labkit.kinematics.chain import Chain
from labkit.kinematics.ik import IKResult, ikine_lm, pose_error
from labkit.kinematics.links import Link, PrismaticDH, PrismaticMDH, RevoluteDH, RevoluteMDH
from labkit.kinematics.rotations import (
    euler_to_matrix, euler_to_quat, make_pose, matrix_to_euler, matrix_to_quat,
    quat_to_euler, quat_to_matrix, rotvec_from_matrix, rotx, roty, rotz, transl,
)

__all__ = [
    "Chain", "IKResult", "ikine_lm", "pose_error",
    "Link", "RevoluteDH", "PrismaticDH", "RevoluteMDH", "PrismaticMDH",
    "euler_to_matrix", "euler_to_quat", "make_pose", "matrix_to_euler", "matrix_to_quat",
    "quat_to_euler", "quat_to_matrix", "rotvec_from_matrix", "rotx", "roty", "rotz", "transl",
]
