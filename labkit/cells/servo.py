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
    """Eq 5's Delta phi' = -(phi' - phi) (2,) rad, phi' = IK(target), phi = IK(observed): subtract it.

    ``model`` is a :class:`~labkit.robots.ParallelScara`, its IK (eq 1) run without workspace checks.

    Parameters
    ----------
    model : labkit.robots.ParallelScara
        The kinematic model.
    target, observed : array_like, shape (2,)
        Where the TCP should be (TCP') and where the camera sees it (TCP), metres.

    Returns
    -------
    ndarray, shape (2,)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.cells import tcp_correction
    >>> from labkit.robots import ParallelScara
    >>> sc = ParallelScara()
    >>> d = tcp_correction(sc, (0.0, 0.10), (0.001, 0.10))         # seen 1 mm too far right
    >>> phi = sc.ikine_geometric([0.0, 0.10]) - d                   # the corrected command aims ...
    >>> np.round(sc.fkine(phi) * 1000, 2)                           # ... 1 mm left of the target (mm)
    array([-1.  , 99.99])
    """
    phi_t = np.asarray(model.ikine_geometric(np.asarray(target, float), check_workspace=False), float)
    phi_o = np.asarray(model.ikine_geometric(np.asarray(observed, float), check_workspace=False), float)
    return -(phi_t - phi_o)


@dataclass
class ServoResult:
    """History of a correction run (:func:`servo_to`).

    Parameters
    ----------
    target : ndarray, shape (2,)
        The wanted TCP position (x, y), metres.
    observed : list of ndarray, shape (2,)
        Where the camera saw the TCP after each move, metres.
    errors : list of float
        Distance of each observation from ``target``, m: ``errors[0]`` open loop, ``errors[k]`` after k corrections.
    commands : list of ndarray, shape (2,)
        The motor angles commanded for each move, rad.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.cells import ServoResult
    >>> res = ServoResult(np.array([0.0, 0.1]), errors=[2.5e-3, 0.2e-3])
    >>> res.iterations, res.final_error
    (1, 0.0002)
    """

    target: np.ndarray
    observed: list = field(default_factory=list)
    errors: list = field(default_factory=list)
    commands: list = field(default_factory=list)

    @property
    def final_error(self):
        """Error of the last observation (m): after the last correction."""
        return self.errors[-1]

    @property
    def iterations(self):
        """Corrections applied (observations minus one)."""
        return max(len(self.errors) - 1, 0)


def servo_to(robot, target, observe, iterations=3, tol=0.5e-3, model=None):
    """Move to ``target`` (x, y) m by IK, then correct from the camera (eq 5) up to ``iterations`` times.

    Parameters
    ----------
    robot : object with ``move_joints(q)``
        :class:`~labkit.cells.sim_scara.SimScara`, or the SCARA of ``labkit.hardware``.
    target : array_like, shape (2,)
        Where the TCP should go, metres.
    observe : callable () -> (x, y) m
        Where the camera sees the TCP (e.g. :func:`marker_observer`).
    iterations : int
        Most corrections after the first move.
    tol : float
        Stop when the observed error is below this, m.
    model : labkit.robots.ParallelScara, optional
        The model for IK and eq 5; default ``robot.model``.

    Returns
    -------
    ServoResult

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.cells import SimScara, servo_to
    >>> robot = SimScara(joint_offset=np.radians([-1.0, 1.0]))     # an assembly error of 1 deg per motor
    >>> res = servo_to(robot, (0.02, 0.08), lambda: robot.tcp)      # a perfect camera: the true TCP
    >>> round(res.errors[0] * 1e3, 2), res.iterations, res.final_error < 1e-6   # mm open loop; corrections
    (2.5, 1, True)
    """
    model = robot.model if model is None else model
    target = np.asarray(target, float).reshape(2)
    phi = np.asarray(model.ikine_geometric(target), float)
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
    """``observe()`` -> the colour marker's (x, y) m: grab a frame, find the marker, convert its centroid.

    The marker sits ``height`` m above the table, so ``to_table(uv, z)`` must map pixels to the plane
    at that height (e.g. a :class:`~labkit.vision.CameraCalibration`'s ``pixel_to_table``; the paper's
    px2xy_det). ``observe`` raises :class:`~labkit.errors.InputError` when no marker is in the frame.

    Parameters
    ----------
    camera : object with ``read()``
        Gives a BGR frame (a :mod:`labkit.vision.sources` camera).
    thresholds : array_like, shape (3, 2)
        The marker's colour, (low, high) per channel (:func:`labkit.vision.marker_thresholds`), in ``space``.
    to_table : callable ((2,) px, z m) -> (x, y[, z]) m
        Pixel to the plane at height ``z``.
    height : float
        The marker's height above the table, m.
    space : {"rgb", "hsv"}
        Space the thresholds are in.

    Returns
    -------
    callable

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.cells import SimScara, marker_observer
    >>> from labkit.vision import SyntheticCamera, scara_camera, worktable
    >>> cam = scara_camera()
    >>> scene = worktable(0, marker=(0.0, 0.06))           # an empty table; a pink marker on the TCP
    >>> robot = SimScara(scene=scene)                      # moves the scene's marker
    >>> observe = marker_observer(SyntheticCamera(scene, cam), [[220, 255], [70, 110], [170, 210]],
    ...                           cam.pixel_to_table, scene.marker.height)      # RGB thresholds
    >>> robot.move_to(0.02, 0.08)
    >>> np.round(observe(), 4)
    array([0.02, 0.08])
    """
    def observe():
        frame = camera.read()
        blob = detect_marker(frame, thresholds, space)
        if blob is None:
            raise InputError("the TCP marker is not in the image (no pixels inside the colour thresholds)")
        return np.asarray(to_table(np.asarray(blob.centroid), height), float)[:2]

    return observe
