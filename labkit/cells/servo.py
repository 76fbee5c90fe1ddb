"""Vision-based TCP correction ([ParallelScara] eq 5, Fig 10): move by IK, observe the marker, correct the angles.

Eq 5 writes the correction as Delta phi' = -(phi' - phi), phi' = invKin(TCP') for the wanted
position and phi = invKin(TCP) for the one the camera sees. Applied as
``phi_cmd <- phi_cmd - Delta phi'``, i.e. ``phi_cmd + (invKin(TCP') - invKin(TCP))``: the
commanded angles move by the angle difference between where the TCP should be and where it
is. (Adding eq 5's Delta as printed would double the error; the lab asks why.)
"""

from dataclasses import dataclass, field

import numpy as np

from labkit.errors import InputError
from labkit.vision.colour import detect_marker

__all__ = ["tcp_correction", "servo_to", "ServoResult", "marker_observer"]


def tcp_correction(model, target, observed):
    """Eq 5: Delta phi' = -(phi' - phi) (rad, (2,)), phi' = IK(target), phi = IK(observed); subtract it."""
    phi_t = np.asarray(model.ikine(np.asarray(target, float), check_workspace=False), float)
    phi_o = np.asarray(model.ikine(np.asarray(observed, float), check_workspace=False), float)
    return -(phi_t - phi_o)


@dataclass
class ServoResult:
    """History of a correction run: observed TCP positions (m), errors (m) and commanded angles (rad)."""

    target: np.ndarray
    observed: list = field(default_factory=list)
    errors: list = field(default_factory=list)
    commands: list = field(default_factory=list)

    @property
    def final_error(self):
        return self.errors[-1]

    @property
    def iterations(self):
        """Corrections applied (observations minus one)."""
        return max(len(self.errors) - 1, 0)


def servo_to(robot, target, observe, iterations=3, tol=0.5e-3, model=None):
    """Move to ``target`` (x, y) m by IK, then correct from the camera up to ``iterations`` times.

    Parameters
    ----------
    robot : object with ``move_joints(phi)`` and ``phi`` (e.g. :class:`~labkit.vision.sim_robot.SimScara`)
    observe : callable () -> (x, y) m
        Where the camera sees the TCP (e.g. :func:`marker_observer`).
    tol : float
        Stop when the observed error is below this (m).

    Returns
    -------
    ServoResult; ``errors[0]`` is the open-loop error, ``errors[k]`` the error after k corrections.
    """
    model = robot.model if model is None else model
    target = np.asarray(target, float).reshape(2)
    phi = np.asarray(model.ikine(target), float)
    robot.move_joints(phi)
    res = ServoResult(target)
    res.commands.append(phi.copy())
    for k in range(iterations + 1):
        p = np.asarray(observe(), float).reshape(2)
        res.observed.append(p)
        res.errors.append(float(np.linalg.norm(p - target)))
        if res.errors[-1] < tol or k == iterations:
            break
        phi = phi - tcp_correction(model, target, p)
        robot.move_joints(phi)
        res.commands.append(phi.copy())
    return res


def marker_observer(camera, thresholds, to_table, height=0.0, space="rgb"):
    """A callable () -> (x, y) m: grab a frame, find the colour marker, convert its centroid to the table.

    ``to_table(uv, z)`` maps pixels to the plane at height ``z`` (e.g. a
    :class:`CameraCalibration`'s ``pixel_to_table``); the marker sits ``height`` m above the
    table, so it needs a calibration in its own plane (the paper's px2xy_det).
    """
    def observe():
        frame = camera.read()
        blob = detect_marker(frame, thresholds, space)
        if blob is None:
            raise InputError("the TCP marker is not in the image (no pixels inside the colour thresholds)")
        return np.asarray(to_table(np.asarray(blob.centroid), height), float)[:2]

    return observe
