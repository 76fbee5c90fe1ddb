"""matplotlib helpers for the labs: workspace maps, joint and Cartesian trajectories, 2-D frames.

matplotlib is imported inside each function. Every function draws into
``ax`` (a new figure's axes when omitted) and returns the axes. Plots show
millimetres and degrees (what students read off the papers); inputs stay SI.
"""

import numpy as np

from labkit.errors import InputError
from labkit.robots import views_of

__all__ = ["plot_workspace", "plot_joint_trajectory", "plot_cartesian_trajectory", "plot_frame_2d"]


def _axes(ax, projection=None):
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt  # lazy: matplotlib (viz extra)

    fig = plt.figure(figsize=(5, 4))
    return fig.add_subplot(111, projection=projection)


def _five_bar(robot, ax, n, seed, view, resolution):
    """The exact map of a five-bar's ``workspace_map`` (reach, motor ranges, collision margins), motor axes at +-e."""
    X, Y, inside = robot.workspace_map(resolution=resolution)
    ax.contourf(X * 1000, Y * 1000, inside.astype(float), levels=[0.5, 1.5], colors=["#7fb3e6"])
    ax.contour(X * 1000, Y * 1000, inside.astype(float), levels=[0.5], colors=["#1f4e8c"])
    ax.plot([-robot.e * 1000, robot.e * 1000], [0, 0], "ko", label="motor axes")
    ax.set_title(f"{robot.name}: workspace")
    ax.legend(loc="lower right")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")


def _scatter(robot, ax, P, n, view):
    axes = tuple(robot.task_axes)
    if view not in ("top", "side"):
        raise InputError(f"view must be 'top' or 'side'; got {view!r}")
    if view == "side" and "z" not in axes:
        raise InputError(f"view 'side' needs a z task axis; {robot.name} moves its tool along {', '.join(axes)}")
    x, y = P[:, axes.index("x")], P[:, axes.index("y")]
    if view == "top":
        labels = ("x (mm)", "y (mm)")
    else:
        x, y, labels = np.hypot(x, y), P[:, axes.index("z")], ("radius (mm)", "z (mm)")
    ax.scatter(x * 1000, y * 1000, s=2, alpha=0.4)
    ax.set_title(f"{robot.name}: {n} reachable tool positions ({view} view)")
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])


def _samples(robot, ax, n, seed, view, resolution):
    """``n`` tool positions from the model's own ``sample_workspace`` (the desktop arm's keep its gripper level)."""
    _scatter(robot, ax, robot.sample_workspace(n, seed=seed), n, view)


def _joints(robot, ax, n, seed, view, resolution):
    """Tool positions of ``n`` configurations drawn uniformly inside ``qlim`` (+-pi where unlimited)."""
    rng = np.random.default_rng(seed)
    lo, hi = np.asarray(robot.qlim, dtype=float)
    lo, hi = np.where(np.isfinite(lo), lo, -np.pi), np.where(np.isfinite(hi), hi, np.pi)
    _scatter(robot, ax, robot.tool_position(lo + (hi - lo) * rng.random((int(n), robot.n))), n, view)


#: the workspace plots a :data:`labkit.robots.MODELS` entry's ``views["workspace"]`` may name
WORKSPACES = {"five_bar": _five_bar, "samples": _samples, "joints": _joints}


def plot_workspace(robot, ax=None, n=3000, seed=0, view="top", resolution=0.002):
    """The reachable workspace of ``robot``, drawn as its :data:`labkit.robots.MODELS` entry names.

    Parameters
    ----------
    robot : RobotModel or Chain
        ``"five_bar"`` (the SCARA): the exact map of :meth:`ParallelScara.workspace_map` (reachable,
        inside the motor ranges and collision margins), with the motor axes. ``"samples"`` (the desktop
        arm): ``n`` positions from the model's ``sample_workspace`` (gripper link horizontal).
        ``"joints"`` (other chains): tool positions of ``n`` random configurations inside ``qlim``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new 5 x 4 in figure).
    n : int
        Number of sampled positions (not the five-bar map).
    seed : int
        Seed of the sampling (not the five-bar map).
    view : {"top", "side"}
        Sampled workspaces: x-y plane ("top") or radius-z ("side", needs a z task axis).
    resolution : float
        Five-bar grid step, metres.

    Returns
    -------
    matplotlib.axes.Axes
        The axes, in millimetres, equal aspect.

    Raises
    ------
    InputError
        If ``view`` is neither "top" nor "side" or the tool has no z axis for "side" (sampled
        workspaces), or the model's views name a plot :data:`WORKSPACES` lacks.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from labkit.robots import ParallelScara, desktop_arm
    >>> from labkit.viz import plot_workspace
    >>> ax = plot_workspace(ParallelScara(), resolution=0.005)
    >>> ax.get_title(), ax.get_xlabel()
    ('parallel SCARA: workspace', 'x (mm)')
    >>> ax = plot_workspace(desktop_arm(), n=500, view="side", ax=plt.figure().add_subplot())
    >>> ax.get_title(), len(ax.collections[0].get_offsets())
    ('desktop arm: 500 reachable tool positions (side view)', 500)
    >>> plt.close("all")
    """
    kind = views_of(robot).get("workspace")
    if kind not in WORKSPACES:
        raise InputError(f"cannot plot the workspace of {robot!r}: its views name {kind!r}; "
                         f"labkit.viz.plots.WORKSPACES holds {', '.join(WORKSPACES)}")
    ax = _axes(ax)
    WORKSPACES[kind](robot, ax, n, seed, view, resolution)
    ax.set_aspect("equal")
    return ax


def plot_joint_trajectory(t, q, ax=None, qlim=None, labels=None, degrees=True):
    """Joint values over time: ``t`` (N,) seconds, ``q`` (N, n) rad; dashed lines at ``qlim`` (2, n).

    Parameters
    ----------
    t : array_like, shape (N,)
        Times, seconds.
    q : array_like, shape (N, n)
        Joint values, rad (or metres for prismatic joints with ``degrees=False``).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).
    qlim : array_like, shape (2, n), optional
        Lower and upper limits, drawn dashed in each joint's colour (infinite ones skipped).
    labels : sequence of str, optional
        Legend entries (default ``q1``, ``q2``, ...).
    degrees : bool
        Plot degrees (default) or the raw values.

    Returns
    -------
    matplotlib.axes.Axes
        The axes.

    Raises
    ------
    InputError
        If ``q`` is not (N, n) with N = ``len(t)``.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> from labkit.robots import desktop_arm
    >>> from labkit.viz import plot_joint_trajectory
    >>> arm = desktop_arm()
    >>> t = np.linspace(0, 2, 21)                                  # s
    >>> q = np.linspace(arm.qr, arm.qr + [0.5, 0.2, -0.2, 0.0], 21)  # (21, 4) rad
    >>> ax = plot_joint_trajectory(t, q, qlim=arm.qlim)
    >>> ax.get_ylabel(), round(float(ax.get_lines()[0].get_ydata()[-1]), 2)   # 0.5 rad in degrees
    ('joint angle (deg)', 28.65)
    >>> plt.close(ax.figure)
    """
    t, q = np.asarray(t, dtype=float), np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[0] != t.shape[0]:
        raise InputError(f"q must be (N, n) with N = len(t) = {t.shape[0]}; got {q.shape}")
    ax = _axes(ax)
    k = np.degrees if degrees else (lambda v: v)
    labels = labels or [f"q{j + 1}" for j in range(q.shape[1])]
    for j in range(q.shape[1]):
        (line,) = ax.plot(t, k(q[:, j]), label=labels[j])
        if qlim is not None:
            for v in np.asarray(qlim)[:, j]:
                if np.isfinite(v):
                    ax.axhline(k(v), color=line.get_color(), ls="--", lw=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("joint angle (deg)" if degrees else "joint value (rad)")
    ax.legend()
    return ax


def plot_cartesian_trajectory(p, t=None, ax=None, plane=None):
    """Tool positions ``p`` (N, 2) or (N, 3) metres: over time ``t`` (N,) s, or as a path in ``plane``.

    ``plane`` 'xy', 'xz' or 'yz' draws the path in that plane (start o, end x);
    with ``t`` and no plane, each coordinate is drawn against time.

    Parameters
    ----------
    p : array_like, shape (N, 2) or (N, 3)
        Positions, metres (plotted in millimetres).
    t : array_like, shape (N,), optional
        Times, seconds.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).
    plane : {"xy", "xz", "yz"}, optional
        Draw the path in this plane (default "xy" when ``t`` is None).

    Returns
    -------
    matplotlib.axes.Axes
        The axes.

    Raises
    ------
    InputError
        If ``p`` is not (N, 2) or (N, 3), or ``plane`` names a missing coordinate.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> from labkit.viz import plot_cartesian_trajectory
    >>> s = np.linspace(0, 2 * np.pi, 40)
    >>> p = np.column_stack([0.30 + 0.04 * np.cos(s), 0.04 * np.sin(s), 0.2 + 0 * s])   # (40, 3) m
    >>> ax = plot_cartesian_trajectory(p, plane="xy")
    >>> ax.get_xlabel(), [line.get_label() for line in ax.get_lines()][1:]
    ('x (mm)', ['start', 'end'])
    >>> ax = plot_cartesian_trajectory(p, t=np.linspace(0, 4, 40))    # x, y, z against time
    >>> [line.get_label() for line in ax.get_lines()]
    ['x', 'y', 'z']
    >>> plt.close("all")
    """
    p = np.asarray(p, dtype=float)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise InputError(f"p must be (N, 2) or (N, 3) in metres; got {p.shape}")
    ax = _axes(ax)
    names = "xyz"[: p.shape[1]]
    if plane is None and t is not None:
        for k, c in enumerate(names):
            ax.plot(t, p[:, k] * 1000, label=c)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("position (mm)")
        ax.legend()
        return ax
    plane = plane or "xy"
    if len(plane) != 2 or any(c not in names for c in plane):
        raise InputError(f"plane must name two of {names!r}; got {plane!r}")
    i, j = names.index(plane[0]), names.index(plane[1])
    ax.plot(p[:, i] * 1000, p[:, j] * 1000, "-")
    ax.plot(p[0, i] * 1000, p[0, j] * 1000, "o", label="start")
    ax.plot(p[-1, i] * 1000, p[-1, j] * 1000, "x", label="end")
    ax.set_xlabel(f"{plane[0]} (mm)")
    ax.set_ylabel(f"{plane[1]} (mm)")
    ax.set_aspect("equal")
    ax.legend()
    return ax


def plot_frame_2d(T, ax=None, length=0.05, label=None, color=None):
    """A 2-D frame: ``T`` (3, 3) planar homogeneous or (4, 4) (x-y part used); x axis solid, y dashed.

    Parameters
    ----------
    T : array_like, shape (3, 3) or (4, 4)
        The frame's pose, metres.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).
    length : float
        Drawn axis length, in the plot's units.
    label : str, optional
        Written as ``{label}`` next to the origin.
    color : str, optional
        One colour for both axes (default x red, y green).

    Returns
    -------
    matplotlib.axes.Axes
        The axes.

    Raises
    ------
    InputError
        If ``T`` is not (3, 3) or (4, 4).

    Examples
    --------
    Frame {1} turned 90 deg and moved to (0.1, 0.05) m, next to the world frame {0}:

    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> from labkit.viz import plot_frame_2d
    >>> T = np.array([[0.0, -1.0, 0.1], [1.0, 0.0, 0.05], [0.0, 0.0, 1.0]])
    >>> ax = plot_frame_2d(np.eye(3), label="0")
    >>> ax = plot_frame_2d(T, ax=ax, label="1")
    >>> len(ax.patches), [text.get_text() for text in ax.texts]        # two arrows per frame
    (4, ['{0}', '{1}'])
    >>> plt.close(ax.figure)
    """
    T = np.asarray(T, dtype=float)
    if T.shape == (4, 4):
        T = T[np.ix_([0, 1, 3], [0, 1, 3])]
    if T.shape != (3, 3):
        raise InputError(f"T must be a (3, 3) or (4, 4) homogeneous transform; got {T.shape}")
    ax = _axes(ax)
    o = T[:2, 2]
    ex, ey = T[:2, 0] * length, T[:2, 1] * length
    kw = {"head_width": 0.15 * length, "length_includes_head": True}
    ax.arrow(o[0], o[1], ex[0], ex[1], color=color or "tab:red", **kw)
    ax.arrow(o[0], o[1], ey[0], ey[1], color=color or "tab:green", ls="--", **kw)
    if label:
        ax.annotate(f"{{{label}}}", o, textcoords="offset points", xytext=(-12, -12))
    ax.update_datalim(np.array([o, o + ex, o + ey]))
    ax.set_aspect("equal")
    ax.autoscale_view()
    return ax
