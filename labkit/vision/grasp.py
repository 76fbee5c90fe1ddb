"""Grasp rectangles (x, y, theta, h, w) and the six adjustment actions ([DesktopArm] §5.3, Fig 15).

[DesktopArm] describes the gripper's target by the rectangle's centre (x, y), the
angle theta between the image's horizontal axis and the rectangle, its height h
and width w, and brings the gripper there with six basic actions: left/right,
up/down, clockwise/counter-clockwise. Here everything is in image pixels
(x right, y down) and radians; theta is the direction of the side of length w,
measured from +x towards +y (so a positive theta turns *clockwise* on screen),
and w >= h.
"""

from dataclasses import dataclass

import cv2
import numpy as np

from labkit.errors import InputError

__all__ = ["GraspRect", "grasp_rectangle", "adjustment_actions", "apply_actions", "ACTIONS"]

ACTIONS = ("left", "right", "up", "down", "cw", "ccw")


@dataclass
class GraspRect:
    """Grasp rectangle ([DesktopArm] §5.3) in the image, px and rad as the module docstring says.

    Parameters
    ----------
    x, y : float
        Centre, px.
    theta : float
        Direction of the side of length ``w``, rad, in (-pi/2, pi/2].
    h, w : float
        The short and the long side, px.

    Examples
    --------
    >>> from labkit.vision import GraspRect
    >>> GraspRect(100.0, 50.0, theta=0.0, h=10.0, w=40.0).corners()
    array([[ 80.,  45.],
           [120.,  45.],
           [120.,  55.],
           [ 80.,  55.]])
    """

    x: float
    y: float
    theta: float = 0.0
    h: float = 0.0
    w: float = 0.0

    def corners(self):
        """The four corners (4, 2) px, counter-clockwise in the image's maths sense.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.vision import GraspRect
        >>> np.round(GraspRect(0.0, 0.0, theta=np.pi / 2, h=2.0, w=4.0).corners(), 6)   # turned a quarter
        array([[ 1., -2.],
               [ 1.,  2.],
               [-1.,  2.],
               [-1., -2.]])
        """
        c, s = np.cos(self.theta), np.sin(self.theta)
        u, v = np.array([c, s]) * self.w / 2, np.array([-s, c]) * self.h / 2
        p = np.array([self.x, self.y])
        return np.array([p - u - v, p + u - v, p + u + v, p - u + v])

    def as_tuple(self):
        """(x, y, theta, h, w), the order [DesktopArm] writes the rectangle in."""
        return (self.x, self.y, self.theta, self.h, self.w)


def _wrap_half(a):
    """Angle to (-pi/2, pi/2] (a rectangle looks the same after a half turn)."""
    a = (a + np.pi / 2) % np.pi - np.pi / 2
    return a + np.pi if a <= -np.pi / 2 + 1e-12 else a


def grasp_rectangle(blob):
    """A blob's grasp rectangle: its centroid and the minimum-area rectangle around its contour, w along the long side.

    Parameters
    ----------
    blob : Blob or array_like, shape (N, 2)
        A :class:`Blob`, or a contour (3 points at least), px.

    Returns
    -------
    GraspRect

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import find_blobs, grasp_rectangle
    >>> B = np.zeros((40, 60), bool)
    >>> B[10:20, 5:45] = True                  # a 40 x 10 px bar
    >>> grasp_rectangle(find_blobs(B)[0])
    GraspRect(x=24.5, y=14.5, theta=0.0, h=10.0, w=40.0)
    """
    contour = np.asarray(getattr(blob, "contour", blob))
    if contour.ndim != 2 or contour.shape[-1] != 2 or len(contour) < 3:
        raise InputError("grasp_rectangle needs a blob with a contour of at least 3 points")
    (cx, cy), (a, b), ang = cv2.minAreaRect(contour.astype(np.float32).reshape(-1, 1, 2))
    th = np.deg2rad(ang)
    if b > a:                      # make w the long side and theta its direction
        a, b, th = b, a, th + np.pi / 2
    x, y = getattr(blob, "centroid", (cx, cy))
    # minAreaRect measures the side around the hull; add one pixel for the pixels' own extent
    return GraspRect(float(x), float(y), float(_wrap_half(th)), float(b + 1), float(a + 1))


def adjustment_actions(gripper, target, tol_px=1.0, tol_rad=np.deg2rad(2.0), step_px=None, step_rad=None):
    """The six basic actions ([DesktopArm] §5.3) that put the gripper's rectangle on the target's.

    Parameters
    ----------
    gripper, target : GraspRect or (x, y, theta[, h, w])
        Where the gripper's rectangle is and where it should be (px, rad).
    tol_px, tol_rad : float
        No action for an offset within tolerance.
    step_px, step_rad : float, optional
        Size of one action; when given, amounts are counts of steps (rounded to the nearest).

    Returns
    -------
    list of (action, amount)
        ``action`` in :data:`ACTIONS`: "left"/"right" along -x/+x, "up"/"down" along -y/+y (image
        rows), "cw"/"ccw" by +theta/-theta (clockwise on screen is +theta since y points down).
        Amounts are positive; the turn is the shorter of the two that align a rectangle (<= pi/2).

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import adjustment_actions
    >>> adjustment_actions((10, 20, 0.0), (15, 18, np.pi / 6), step_px=1, step_rad=np.deg2rad(5))
    [('right', 5), ('up', 2), ('cw', 6)]
    """
    g = gripper.as_tuple() if isinstance(gripper, GraspRect) else tuple(gripper)
    t = target.as_tuple() if isinstance(target, GraspRect) else tuple(target)
    if len(g) < 3 or len(t) < 3:
        raise InputError("gripper and target need (x, y, theta)")
    dx, dy = t[0] - g[0], t[1] - g[1]
    dth = _wrap_half(t[2] - g[2])
    if abs(dth - np.pi / 2) < 1e-12:
        dth = np.pi / 2
    out = []
    for amount, pos, neg, tol, step in ((dx, "right", "left", tol_px, step_px), (dy, "down", "up", tol_px, step_px),
                                        (dth, "cw", "ccw", tol_rad, step_rad)):
        if abs(amount) <= tol:
            continue
        if step:
            n = int(round(abs(amount) / step))
            if n:
                out.append((pos if amount > 0 else neg, n))
        else:
            out.append((pos if amount > 0 else neg, float(abs(amount))))
    return out


def apply_actions(gripper, actions, step_px=None, step_rad=None):
    """The gripper's (x, y, theta) after ``actions`` (:func:`adjustment_actions`'), theta in (-pi/2, pi/2].

    Parameters
    ----------
    gripper : GraspRect or (x, y, theta[, h, w])
        Pose before, px and rad.
    actions : list of (action, amount)
        Actions from :data:`ACTIONS` and their amounts.
    step_px, step_rad : float, optional
        Size of one step when the amounts are step counts.

    Returns
    -------
    (x, y, theta)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import adjustment_actions, apply_actions
    >>> x, y, th = apply_actions((10, 20, 0.0), adjustment_actions((10, 20, 0.0), (15, 18, np.pi / 6)))
    >>> x, y, round(float(np.degrees(th)), 6)            # the actions reach the target
    (15.0, 18.0, 30.0)
    """
    g = gripper.as_tuple() if isinstance(gripper, GraspRect) else tuple(gripper)
    x, y, th = float(g[0]), float(g[1]), float(g[2])
    for action, amount in actions:
        a = amount * (step_rad if action in ("cw", "ccw") else step_px) if (step_px or step_rad) else amount
        if action == "right":
            x += a
        elif action == "left":
            x -= a
        elif action == "down":
            y += a
        elif action == "up":
            y -= a
        elif action == "cw":
            th += a
        elif action == "ccw":
            th -= a
        else:
            raise InputError(f"unknown action {action!r}; allowed: {ACTIONS}")
    return (x, y, float(_wrap_half(th)))
