"""One offline HTML animation of the three course robots (``labkit demo --html``, ``labkit view all``)."""

import numpy as np

from labkit.errors import UnreachableError
from labkit.robots import robot_model, views_of
from labkit.viz.viewer import Viewer

__all__ = ["demo_html", "demo_trajectory", "checkerboard"]


def checkerboard(rows=6, cols=8, px=32):
    """A synthetic checkerboard image (H, W, 3) uint8, ``px`` pixels per square (for the table texture).

    Parameters
    ----------
    rows, cols : int
        Number of squares down and across.
    px : int
        Square size, pixels.

    Returns
    -------
    ndarray of uint8, shape (rows * px, cols * px, 3)
        Light (235) and dark (30) squares, light in the top-left corner.
    """
    r, c = np.indices((rows * px, cols * px)) // px
    img = np.where(((r + c) % 2 == 0)[..., None], 235, 30).astype(np.uint8)
    return np.repeat(img, 3, axis=2)


def demo_trajectory(robot, duration=6.0, dt=0.05):
    """A smooth looping trajectory (N, n) for a robot, checked against its IK/limits.

    A model whose :data:`labkit.robots.MODELS` entry names a ``demo_loop`` draws that task-space loop
    through its ``ikine_point`` (the desktop arm's gripper a horizontal circle, eqs 8-15 of
    [DesktopArm]; the SCARA's TCP a circle, eq 1 of [ParallelScara]); other models sway their first
    three joints around ``qr``, kept inside ``qlim``.

    Parameters
    ----------
    robot : RobotModel or Chain
        The robot.
    duration : float
        Seconds of one loop.
    dt : float
        Seconds between samples.

    Returns
    -------
    ndarray, shape (N, n)
        Joint values (SCARA: motor angles), rad; N = ``round(duration / dt) + 1``.

    Raises
    ------
    UnreachableError
        If the model cannot follow its registered loop (the message names the first failing point).

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.robots import desktop_arm
    >>> from labkit.viz.demo import demo_trajectory
    >>> arm = desktop_arm()
    >>> q = demo_trajectory(arm, duration=1.0, dt=0.25)
    >>> q.shape, np.round(arm.tool_position(q[0]), 3).tolist()     # the loop starts at centre + (0.04, 0, 0)
    ((5, 4), [0.34, 0.0, 0.2])
    """
    s = 2 * np.pi * np.arange(int(round(duration / dt)) + 1) * dt / duration
    loop = views_of(robot).get("demo_loop")
    if loop is not None:
        centre, radius = (np.asarray(v, dtype=float) for v in loop)
        wave = np.column_stack([np.cos(s), np.sin(s), np.sin(2 * s)])[:, :len(centre)]
        res = robot.ikine_point(centre + radius * wave)
        if not np.all(res.success):
            i = int(np.nonzero(~np.asarray(res.success))[0][0])
            raise UnreachableError(f"{robot.name} cannot follow its demo loop: point {i}: {res.reason[i]}")
        return res.q
    q0 = np.asarray(robot.qr, dtype=float)
    amp = np.zeros(robot.n)
    amp[: min(3, robot.n)] = 0.35
    q = q0 + amp * np.sin(s)[:, None]
    lo, hi = robot.qlim
    return np.clip(q, lo, hi)


def demo_html(path, duration=6.0, dt=0.05):
    """Write one self-contained HTML page animating the desktop arm, the Panda and the SCARA; returns ``path``.

    The SCARA stands on a checkerboard table under a camera frustum (the
    vision labs' setup); every tool leaves a trace of its path. Opens offline.

    Parameters
    ----------
    path : str or os.PathLike
        The HTML file to write.
    duration : float
        Seconds of one loop of each robot's trajectory (:func:`demo_trajectory`).
    dt : float
        Seconds between animation frames.

    Returns
    -------
    str or os.PathLike
        ``path``.

    Examples
    --------
    >>> from labkit.viz import demo_html, network_references
    >>> demo_html("robots.html", duration=1.0, dt=0.1)
    'robots.html'
    >>> network_references(open("robots.html", encoding="utf-8").read())
    []
    """

    v = Viewer(live=False, title="labkit: desktop arm ([DesktopArm]), Panda ([PandaHandover]), parallel SCARA ([ParallelScara])")
    placements = [("desktop_arm", (0.35, -0.05, 0.0)), ("panda", (-0.45, -0.45, 0.0)), ("parallel_scara", (0.45, 0.4, 0.0))]
    for key, base in placements:
        robot = robot_model(key)
        v.animate(robot, demo_trajectory(robot, duration, dt), dt=dt, base=base, loop=True, trace=True)
    v.table(size=(0.3, 0.225), image=checkerboard(), center=(0.45, 0.4 + 0.1), z=0.0005)
    T_cam = np.eye(4)
    T_cam[:3, :3] = np.diag([1.0, -1.0, -1.0])  # looking straight down, OpenCV camera axes
    T_cam[:3, 3] = (0.45, 0.5, 0.35)
    v.camera_frustum(T_cam, fov_deg=(45.0, 34.0), depth=0.3)
    v.set_property("/Axes", "visible", False)
    v.look_at((1.3, -0.3, 0.62), (0.05, 0.0, 0.2))
    return v.save_html(path)
