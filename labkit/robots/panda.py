"""Franka Emika Panda, 7 DOF, modified DH (Craig) as published by Franka Emika ([PandaHandover] eq 3.5)."""

import numpy as np

from labkit.kinematics import Chain, RevoluteMDH

__all__ = ["panda", "PANDA_MDH", "PANDA_FLANGE"]

#: (a_{j-1} [m], d_j [m], alpha_{j-1} [rad], qlim [rad]) per joint, Franka Emika's published table
PANDA_MDH = (
    (0.0, 0.333, 0.0, (-2.8973, 2.8973)),
    (0.0, 0.0, -np.pi / 2, (-1.7628, 1.7628)),
    (0.0, 0.316, np.pi / 2, (-2.8973, 2.8973)),
    (0.0825, 0.0, np.pi / 2, (-3.0718, -0.0698)),
    (-0.0825, 0.384, -np.pi / 2, (-2.8973, 2.8973)),
    (0.0, 0.0, np.pi / 2, (-0.0175, 3.7525)),
    (0.088, 0.0, np.pi / 2, (-2.8973, 2.8973)),
)
#: distance from joint 7's frame to the flange along its z axis, metres
PANDA_FLANGE = 0.107


def panda(tool=None):
    """The Panda as a :class:`~labkit.kinematics.Chain` of :data:`PANDA_MDH`, ending at the flange.

    Franka publishes the flange as an extra frame ``d = 0.107 m`` along z7; here it is folded into
    the tool, ``Tz(0.107) @ tool``. ``qz`` is all zeros (outside joint 4's and 6's limits, as on the
    real arm); ``qr`` is the usual ready pose.

    Parameters
    ----------
    tool : array_like (4, 4), optional
        Flange-to-tool transform (e.g. the Franka Hand's TCP, ``Tz(0.1034) Rz(-pi/4)``).

    Returns
    -------
    Chain
        Joints ``panda_joint1`` ... ``panda_joint7``.

    Examples
    --------
    >>> from labkit import rounded
    >>> from labkit.robots import panda
    >>> pa = panda()
    >>> rounded(pa.fkine(pa.qz)[:3, 3], 3)     # x = a7 = 0.088; z = 0.333 + 0.316 + 0.384 - 0.107
    array([0.088, 0.   , 0.926])
    """
    links = [RevoluteMDH(a=a, d=d, alpha=al, qlim=lim, name=f"panda_joint{j + 1}")
             for j, (a, d, al, lim) in enumerate(PANDA_MDH)]
    flange = np.eye(4)
    flange[2, 3] = PANDA_FLANGE
    T_tool = flange if tool is None else flange @ np.asarray(tool, dtype=float)
    robot = Chain(links, tool=T_tool, name="Panda",
                  qz=np.zeros(7), qr=np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, np.pi / 4]))
    robot.model_key = "panda"       # its entry in labkit.robots.MODELS
    return robot
