"""[ParallelScara]'s general pick-and-place algorithm (Fig A.1) against a small robot protocol.

Detect every part (getObjCoords, Fig A.5), :func:`plan` the moves: convert the centroids to robot
coordinates (px2xy, eq 4 or a full calibration); then :func:`execute` them, for each part: move
there (invKin + motorSync inside the robot), magnet on, move to its box, magnet off; finally
return home. :func:`pick_and_place` does the three on one camera frame. Any robot with ``move_to(x, y)``, ``pick()``, ``place()``,
``home()`` and ``release()`` works: :class:`~labkit.cells.sim_scara.SimScara`, or the robot of
``labkit.hardware.load_robot("parallel_scara")`` (mock GPIO or real pins), with no adapter.
"""

from typing import Protocol, runtime_checkable

import numpy as np

from labkit.errors import InputError, LabkitError
from labkit.vision.detection import detect_parts

__all__ = ["PickPlaceRobot", "execute", "pick_and_place", "plan", "plan_pick_and_place"]


@runtime_checkable
class PickPlaceRobot(Protocol):
    """What the pick-and-place loop needs from a robot (metres).

    A structural type (:class:`typing.Protocol`): a robot conforms by having the five methods,
    with no base class, and ``isinstance(robot, PickPlaceRobot)`` checks it (by the names only).
    :class:`~labkit.cells.sim_scara.SimScara` and :class:`labkit.hardware.Robot` conform.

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
        """Move the tool to (x, y) metres; raise a :class:`~labkit.errors.LabkitError` if it cannot.

        Parameters
        ----------
        x, y : float
            Target position in robot coordinates, metres.
        """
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
        What a detector found, each with a ``centroid`` (u, v) px (:func:`labkit.vision.detect_parts`,
        or any other detector's).
    to_table : callable (n, 2) px -> (n, 2) m
        e.g. ``ScaleCalibration.pixel_to_table`` or ``CameraCalibration.pixel_to_table``.
    boxes : (k, 2) m
        Box positions in robot coordinates.
    to_robot : callable (n, 2) -> (n, 2), optional
        Table -> robot frame (identity by default: the table frame is the robot's).
    choose_box : callable (i, blob) -> box index, or sequence of int, optional
        The box of each detection: a function of its number and blob, or one index per detection.
        Default: the paper's counter, part i into box ``i % k``.

    Returns
    -------
    list of dict
        One per detection: ``"pixel"`` (u, v) px, ``"robot"`` (x, y) m where to pick, ``"box"``
        (index), ``"box_position"`` (x, y) m and ``"blob"``; empty for no detection.

    Raises
    ------
    InputError
        If ``boxes`` is empty.

    Examples
    --------
    Any detector's answer will do: here one part at pixel (10, 20), 1 mm a pixel.

    >>> from types import SimpleNamespace
    >>> from labkit.cells import plan
    >>> steps = plan([SimpleNamespace(centroid=(10.0, 20.0))], lambda uv: uv / 1000, [(0.07, 0.095)])
    >>> steps[0]["robot"].tolist(), steps[0]["box"], steps[0]["box_position"].tolist()
    ([0.01, 0.02], 0, [0.07, 0.095])
    >>> two = [SimpleNamespace(centroid=(1.0, 2.0))] * 2
    >>> [s["box"] for s in plan(two, lambda uv: uv / 1000, [(0, 0), (1, 0)], choose_box=[1, 1])]
    [1, 1]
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
    """Detect the parts in one frame and :func:`plan` their moves.

    Parameters
    ----------
    image : ndarray, uint8, shape (H, W, 3)
        The camera frame, BGR.
    to_table : callable (n, 2) px -> (n, 2) m
        As in :func:`plan`.
    boxes : (k, 2) m
        As in :func:`plan`.
    mask : ndarray of bool, shape (H, W), optional
        Where to look for parts (e.g. ``Scene.work_mask``); passed to ``detect``.
    to_robot : callable (n, 2) -> (n, 2), optional
        As in :func:`plan`.
    choose_box : callable (i, blob) -> box index, optional
        As in :func:`plan`.
    detect : callable, optional
        ``detect(image)`` or ``detect(image, mask=mask)`` -> list of blobs with a ``centroid``
        (u, v) px; default :func:`labkit.vision.detect_parts` ([ParallelScara] Fig A.5).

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
    >>> image = SyntheticCamera(scene, cam).read()
    >>> steps = plan_pick_and_place(image, lambda px: cam.pixel_to_table(px, 0.0),
    ...                             [b.position for b in scene.boxes], mask=scene.work_mask(cam))
    >>> [np.round(s["robot"], 3).tolist() for s in steps], [s["box"] for s in steps]
    ([[0.009, 0.111], [-0.006, 0.086]], [0, 1])
    >>> sorted(np.round(p.position, 3).tolist() for p in scene.parts)    # where the parts really are
    [[-0.006, 0.086], [0.009, 0.111]]
    """
    boxes = np.asarray(boxes, float).reshape(-1, 2)
    if len(boxes) == 0:
        raise InputError("pick-and-place needs at least one box position")
    blobs = detect(image) if mask is None else detect(image, mask=mask)
    return plan(blobs, to_table, boxes, to_robot, choose_box)


def drop_offset(j):
    """Where the ``j``-th part dropped into one box lands, relative to the box centre (2,) m.

    A spiral-free zigzag along y, 4 mm apart (0, -4, +4, -8, +8 mm, ...), so parts do not stack.

    Parameters
    ----------
    j : int
        How many parts this box already holds (0 for the first).

    Returns
    -------
    ndarray, shape (2,)
        Offset (x, y) from the box centre, metres.

    Examples
    --------
    >>> from labkit.cells import drop_offset
    >>> [round(float(drop_offset(j)[1]) * 1000, 1) for j in range(5)]      # y offsets, mm
    [0.0, -4.0, 4.0, -8.0, 8.0]
    """
    return 0.004 * np.array([0.0, (-1) ** j * ((j + 1) // 2)])


def execute(robot, steps, drop_offsets=None, errors="raise"):
    """Run a :func:`plan` on a robot: for each step ``move_to`` the part, ``pick()``, ``move_to`` the box
    (plus a drop offset), ``place()``; at the end ``home()``.

    Parameters
    ----------
    robot : PickPlaceRobot
        :class:`~labkit.cells.sim_scara.SimScara`, ``load_robot("parallel_scara")`` or any robot
        with the protocol's five methods.
    steps : list of dict
        :func:`plan`'s steps; each is updated in place.
    drop_offsets : array_like, shape (n, 2), optional
        Offsets (m) that spread the parts inside a box, used in turn; default :func:`drop_offset`
        (a zigzag so they do not stack).
    errors : {"raise", "skip"}
        "skip" goes on with the next part when one fails (unreachable, a limit): the robot lets go
        (``release()``) and the step records ``"error"``; "raise" stops at the first.

    Returns
    -------
    list of dict
        ``steps``, each with ``"dropped_at"`` (m) or ``"error"`` (the message), and ``"held"``
        (what ``pick()`` returned, None for a robot that cannot tell) where the pick ran.

    Raises
    ------
    InputError
        If ``errors`` is not "raise" or "skip", or the robot lacks one of the five methods.
    LabkitError
        With ``errors="raise"``, the first failure of a move.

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
    """Run Fig A.1 once on one camera frame: detect its parts, :func:`plan` their moves, :func:`execute` them.

    Parameters
    ----------
    robot : PickPlaceRobot
        Any robot with ``move_to(x, y)``, ``pick()``, ``place()``, ``home()`` and ``release()``:
        :class:`~labkit.cells.sim_scara.SimScara` or ``load_robot("parallel_scara")``.
    camera : object with ``read()``
        Gives one BGR frame (a :mod:`labkit.vision.sources` camera).
    to_table : callable (n, 2) px -> (n, 2) m
        Pixels to table coordinates, as in :func:`plan_pick_and_place`.
    boxes : (k, 2) m
        Box positions in robot coordinates.
    mask : ndarray of bool, shape (H, W), optional
        Where to look for parts.
    to_robot : callable (n, 2) -> (n, 2), optional
        Table -> robot frame (identity by default).
    choose_box : callable (i, blob) -> box index, optional
        Default: part i into box ``i % k``.
    detect : callable, optional
        The part detector, as in :func:`plan_pick_and_place`.
    drop_offsets : array_like, shape (n, 2), optional
        As in :func:`execute`.
    errors : {"raise", "skip"}
        As in :func:`execute`.

    Returns
    -------
    list of dict
        :func:`execute`'s steps.

    Raises
    ------
    InputError
        If ``errors`` is not "raise" or "skip", or the robot lacks one of the five methods.
    LabkitError
        With ``errors="raise"``, the first failure of a move.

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
    >>> [verb for verb, _ in robot.log]
    ['move_to', 'pick', 'move_to', 'place', 'move_to', 'pick', 'move_to', 'place', 'home']
    """
    if errors not in ("raise", "skip"):
        raise InputError(f"errors must be 'raise' or 'skip'; got {errors!r}")
    if not isinstance(robot, PickPlaceRobot):
        raise InputError(f"{type(robot).__name__} lacks move_to/pick/place/home/release; it cannot run pick-and-place")
    steps = plan_pick_and_place(camera.read(), to_table, boxes, mask, to_robot, choose_box, detect)
    return execute(robot, steps, drop_offsets, errors)
