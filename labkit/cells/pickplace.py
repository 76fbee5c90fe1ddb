"""[ParallelScara]'s general pick-and-place algorithm (Fig A.1) against a small robot protocol.

Detect every part (getObjCoords, Fig A.5); :func:`plan` the moves, converting the centroids to
robot coordinates (px2xy, eq 4 or a full calibration); :func:`execute` them: for each part move
there (invKin + motorSync inside the robot), magnet on, move to its box, magnet off; finally return
home. :func:`pick_and_place` does the three on one camera frame. Any :class:`PickPlaceRobot` works,
:class:`~labkit.cells.sim_scara.SimScara` or ``labkit.hardware.load_robot("parallel_scara")``'s
robot (mock GPIO or real pins), with no adapter. Positions are metres, pixels (u, v).
"""

from typing import Protocol, runtime_checkable

import numpy as np

from labkit.errors import InputError, LabkitError
from labkit.vision.detection import detect_parts

__all__ = ["PickPlaceRobot", "execute", "pick_and_place", "plan", "plan_pick_and_place"]


@runtime_checkable
class PickPlaceRobot(Protocol):
    """What the pick-and-place loop needs from a robot: five methods, no base class.

    ``isinstance(robot, PickPlaceRobot)`` checks the names only.

    Parameters
    ----------
    *args, **kwargs
        None: a protocol is a type to check against, not one to build.

    Examples
    --------
    >>> from labkit.cells import PickPlaceRobot, SimScara
    >>> from labkit.hardware import load_robot
    >>> isinstance(SimScara(), PickPlaceRobot), isinstance(object(), PickPlaceRobot)
    (True, False)
    >>> with load_robot("parallel_scara", backend="mock") as robot:
    ...     print(isinstance(robot, PickPlaceRobot))
    True
    """

    def move_to(self, x, y):
        """Move the tool to (x, y) m in robot coordinates; raise a :class:`~labkit.errors.LabkitError` if it cannot."""
        ...

    def pick(self):
        """Grip where the tool is (magnet on); may return what was lifted, or None."""
        ...

    def place(self):
        """Let go where the tool is (magnet off)."""
        ...

    def home(self):
        """Go back to the home pose."""
        ...

    def release(self):
        """Let go and de-energise after an error (the loop then goes on with the next part)."""
        ...


def plan(detections, to_table, boxes, to_robot=None, choose_box=None):
    """The moves Fig A.1 makes for parts already detected, without moving: one dict per part, in order.

    Parameters
    ----------
    detections : sequence of blobs
        Each with a ``centroid`` (u, v) px, from :func:`labkit.vision.detect_parts` or any detector.
    to_table : callable (n, 2) px -> (n, 2) m
        e.g. ``ScaleCalibration.pixel_to_table`` or ``CameraCalibration.pixel_to_table``.
    boxes : (k, 2) m
        Box positions in robot coordinates.
    to_robot : callable (n, 2) -> (n, 2), optional
        Table -> robot frame (default: they are the same).
    choose_box : callable (i, blob) -> box index, or sequence of int, optional
        Each detection's box; default the paper's counter, part i into box ``i % k``.

    Returns
    -------
    list of dict
        ``"pixel"`` (u, v), ``"robot"`` (x, y) where to pick, ``"box"`` (index), ``"box_position"``
        and ``"blob"``.

    Examples
    --------
    One part at pixel (10, 20), 1 mm a pixel:

    >>> from types import SimpleNamespace
    >>> from labkit.cells import plan
    >>> steps = plan([SimpleNamespace(centroid=(10.0, 20.0))], lambda uv: uv / 1000, [(0.07, 0.095)])
    >>> steps[0]["robot"].tolist(), steps[0]["box"], steps[0]["box_position"].tolist()
    ([0.01, 0.02], 0, [0.07, 0.095])
    """
    boxes = np.asarray(boxes, float).reshape(-1, 2)
    if len(boxes) == 0:
        raise InputError("pick-and-place needs at least one box position")
    if not len(detections):
        return []
    uv = np.array([b.centroid for b in detections], float)
    xy = np.asarray(to_table(uv), float)[..., :2]
    if to_robot is not None:
        xy = np.asarray(to_robot(xy), float)
    steps = []
    for i, (b, p) in enumerate(zip(detections, xy)):
        k = i % len(boxes) if choose_box is None else int(choose_box(i, b) if callable(choose_box) else choose_box[i])
        steps.append({"pixel": np.asarray(b.centroid), "robot": p, "box": k, "box_position": boxes[k], "blob": b})
    return steps


def plan_pick_and_place(image, to_table, boxes, mask=None, to_robot=None, choose_box=None, detect=detect_parts):
    """Detect the parts in one BGR frame ``image`` (H, W, 3) and :func:`plan` their moves.

    Parameters
    ----------
    image : ndarray, uint8, shape (H, W, 3)
        The camera frame.
    to_table, boxes, to_robot, choose_box
        As in :func:`plan`.
    mask : ndarray of bool, shape (H, W), optional
        Where to look for parts (e.g. ``Scene.work_mask``), passed to ``detect``.
    detect : callable, optional
        ``detect(image[, mask=mask])`` -> blobs with a ``centroid``; default
        :func:`labkit.vision.detect_parts` ([ParallelScara] Fig A.5).

    Returns
    -------
    list of dict
        :func:`plan`'s steps.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.cells import plan_pick_and_place
    >>> from labkit.vision import SyntheticCamera, scara_camera, worktable
    >>> cam = scara_camera()
    >>> scene = worktable(2, seed=9)                       # two parts, two boxes
    >>> steps = plan_pick_and_place(SyntheticCamera(scene, cam).read(), lambda px: cam.pixel_to_table(px, 0.0),
    ...                             [b.position for b in scene.boxes], mask=scene.work_mask(cam))
    >>> [np.round(s["robot"], 3).tolist() for s in steps]
    [[0.009, 0.111], [-0.006, 0.086]]
    >>> sorted(np.round(p.position, 3).tolist() for p in scene.parts)    # where the parts really are
    [[-0.006, 0.086], [0.009, 0.111]]
    """
    boxes = np.asarray(boxes, float).reshape(-1, 2)
    if len(boxes) == 0:
        raise InputError("pick-and-place needs at least one box position")
    blobs = detect(image) if mask is None else detect(image, mask=mask)
    return plan(blobs, to_table, boxes, to_robot, choose_box)


def drop_offset(j):
    """Where the ``j``-th part dropped into a box lands from its centre, (2,) m: a zigzag along y, 4 mm apart.

    Examples
    --------
    >>> from labkit.cells import drop_offset
    >>> [round(float(drop_offset(j)[1]) * 1000, 1) for j in range(5)]      # y offsets, mm
    [0.0, -4.0, 4.0, -8.0, 8.0]
    """
    return 0.004 * np.array([0.0, (-1) ** j * ((j + 1) // 2)])


def execute(robot, steps, drop_offsets=None, errors="raise"):
    """Run a :func:`plan`: per step ``move_to`` the part, ``pick()``, ``move_to`` the box, ``place()``; then ``home()``.

    Parameters
    ----------
    robot : PickPlaceRobot
        The robot.
    steps : list of dict
        :func:`plan`'s steps, updated in place.
    drop_offsets : array_like, shape (n, 2), optional
        Offsets (m) spreading the parts inside a box, used in turn; default :func:`drop_offset`.
    errors : {"raise", "skip"}
        "skip" goes on with the next part when one fails (unreachable, a limit): the robot lets go
        (``release()``) and the step records ``"error"``.

    Returns
    -------
    list of dict
        ``steps``, each with ``"dropped_at"`` (m) or ``"error"``, and ``"held"`` (what ``pick()``
        returned) where the pick ran.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from labkit.cells import SimScara, execute, plan
    >>> robot = SimScara()
    >>> steps = plan([SimpleNamespace(centroid=(20.0, 100.0))], lambda uv: uv / 1000, [(0.07, 0.095)])
    >>> [s["dropped_at"].tolist() for s in execute(robot, steps)], [verb for verb, _ in robot.log]
    ([[0.07, 0.095]], ['move_to', 'pick', 'move_to', 'place', 'home'])
    """
    if errors not in ("raise", "skip"):
        raise InputError(f"errors must be 'raise' or 'skip'; got {errors!r}")
    if not isinstance(robot, PickPlaceRobot):
        raise InputError(f"{type(robot).__name__} lacks move_to/pick/place/home/release; it cannot run pick-and-place")
    counts = {}
    for step in steps:
        k = step["box"]
        j = counts.get(k, 0)
        off = drop_offset(j) if drop_offsets is None else np.asarray(drop_offsets, float)[j % len(drop_offsets)]
        drop = step["box_position"] + off
        try:
            robot.move_to(*step["robot"])
            step["held"] = robot.pick()
            robot.move_to(*drop)
            robot.place()
        except LabkitError as exc:
            if errors == "raise":
                raise
            robot.release()
            step["error"] = str(exc)
            continue
        counts[k] = j + 1
        step["dropped_at"] = drop
    robot.home()
    return steps


def pick_and_place(robot, camera, to_table, boxes, mask=None, to_robot=None, choose_box=None, detect=detect_parts,
                   drop_offsets=None, errors="raise"):
    """Fig A.1 on one frame of ``camera`` (its ``read()``): :func:`plan_pick_and_place`, then :func:`execute`.

    Parameters
    ----------
    robot, drop_offsets, errors
        As in :func:`execute`.
    camera : object with ``read()``
        Gives one BGR frame (a :mod:`labkit.vision.sources` camera).
    to_table, boxes, mask, to_robot, choose_box, detect
        As in :func:`plan_pick_and_place`.

    Returns
    -------
    list of dict
        :func:`execute`'s steps.

    Examples
    --------
    >>> from labkit.cells import SimScara, pick_and_place
    >>> from labkit.vision import SyntheticCamera, scara_camera, worktable
    >>> cam = scara_camera()
    >>> scene = worktable(2, seed=9)
    >>> robot = SimScara(scene=scene)                      # carries the scene's parts
    >>> done = pick_and_place(robot, SyntheticCamera(scene, cam), lambda px: cam.pixel_to_table(px, 0.0),
    ...                       [b.position for b in scene.boxes], mask=scene.work_mask(cam))
    >>> [s["dropped_at"].tolist() for s in done]           # box0, then box1 (the paper's counter)
    [[-0.07, 0.095], [0.07, 0.095]]
    >>> all(any(b.contains(p.position) for b in scene.boxes) for p in scene.parts)
    True
    """
    if errors not in ("raise", "skip"):
        raise InputError(f"errors must be 'raise' or 'skip'; got {errors!r}")
    if not isinstance(robot, PickPlaceRobot):
        raise InputError(f"{type(robot).__name__} lacks move_to/pick/place/home/release; it cannot run pick-and-place")
    steps = plan_pick_and_place(camera.read(), to_table, boxes, mask, to_robot, choose_box, detect)
    return execute(robot, steps, drop_offsets, errors)
