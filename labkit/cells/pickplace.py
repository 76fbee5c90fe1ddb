"""[ParallelScara]'s general pick-and-place algorithm (Fig A.1) against a small robot protocol.

Detect every part (getObjCoords, Fig A.5), convert the centroids to robot
coordinates (px2xy, eq 4 or a full calibration), then for each part: move there
(invKin + motorSync inside the robot), magnet on, move to its box, magnet off;
finally return home. Any robot with ``move_to(x, y)``, ``pick()``, ``place()`` and
``home()`` works: :class:`~labkit.vision.sim_robot.SimScara`, or the robot of
``labkit.hardware.load_robot("parallel_scara")`` on the mock GPIO.
"""

from typing import Protocol, runtime_checkable

import numpy as np

from labkit.errors import InputError
from labkit.vision.detection import detect_parts

__all__ = ["PickPlaceRobot", "pick_and_place", "plan_pick_and_place"]


@runtime_checkable
class PickPlaceRobot(Protocol):
    """What the pick-and-place loop needs from a robot (metres)."""

    def move_to(self, x, y): ...

    def pick(self): ...

    def place(self): ...

    def home(self): ...


def plan_pick_and_place(image, to_table, boxes, mask=None, to_robot=None, choose_box=None, detect=detect_parts):
    """The list of moves Fig A.1 would make, without moving: one dict per part, in detection order.

    Parameters
    ----------
    image : BGR uint8
    to_table : callable (n, 2) px -> (n, 2) m
        e.g. ``ScaleCalibration.pixel_to_table`` or ``CameraCalibration.pixel_to_table``.
    boxes : (k, 2) m
        Box positions in robot coordinates.
    to_robot : callable (n, 2) -> (n, 2), optional
        Table -> robot frame (identity by default: the table frame is the robot's).
    choose_box : callable (i, blob) -> box index, optional
        Default: the paper's counter, part i into box ``i % k``.
    """
    boxes = np.asarray(boxes, float).reshape(-1, 2)
    if len(boxes) == 0:
        raise InputError("pick-and-place needs at least one box position")
    blobs = detect(image) if mask is None else detect(image, mask=mask)
    if not blobs:
        return []
    uv = np.array([b.centroid for b in blobs], float)
    xy = np.asarray(to_table(uv), float)[..., :2]
    if to_robot is not None:
        xy = np.asarray(to_robot(xy), float)
    plan = []
    for i, (b, p) in enumerate(zip(blobs, xy)):
        k = int(choose_box(i, b)) if choose_box is not None else i % len(boxes)
        plan.append({"pixel": np.asarray(b.centroid), "robot": p, "box": k, "box_position": boxes[k], "blob": b})
    return plan


def pick_and_place(robot, camera, to_table, boxes, mask=None, to_robot=None, choose_box=None, detect=detect_parts,
                   drop_offsets=None):
    """Run Fig A.1 once: one camera frame, every detected part moved to a box, then home.

    ``camera`` has ``read()`` (a :mod:`labkit.vision.sources` camera); ``drop_offsets`` (n, 2) m
    spreads parts inside a box (default: a small seeded-free spiral so they do not stack).
    Returns the executed plan (list of dicts as :func:`plan_pick_and_place`).
    """
    if not isinstance(robot, PickPlaceRobot):
        raise InputError(f"{type(robot).__name__} lacks move_to/pick/place/home; it cannot run pick-and-place")
    frame = camera.read()
    plan = plan_pick_and_place(frame, to_table, boxes, mask, to_robot, choose_box, detect)
    counts = {}
    for step in plan:
        k = step["box"]
        j = counts.get(k, 0)
        counts[k] = j + 1
        off = np.zeros(2) if drop_offsets is None else np.asarray(drop_offsets, float)[j % len(drop_offsets)]
        if drop_offsets is None and j:
            off = 0.004 * np.array([0.0, (-1) ** j * ((j + 1) // 2)])
        robot.move_to(*step["robot"])
        robot.pick()
        drop = step["box_position"] + off
        robot.move_to(*drop)
        robot.place()
        step["dropped_at"] = drop
    robot.home()
    return plan
