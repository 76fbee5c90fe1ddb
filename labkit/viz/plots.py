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
    """The reachable workspace of ``robot``, drawn as its :data:`labkit.robots.MODELS` entry names, in mm.

    ``"five_bar"`` (the SCARA): the exact :meth:`ParallelScara.workspace_map` on a ``resolution`` m
    grid (reach, motor ranges, collision margins) with the motor axes. ``"samples"`` (the desktop
    arm): ``n`` positions from its ``sample_workspace`` (gripper link horizontal). ``"joints"`` (other
    chains): tool positions of ``n`` random configurations in ``qlim``. Sampled workspaces (seeded by
    ``seed``) are drawn in the x-y plane (``view="top"``) or radius-z (``"side"``, needs a z axis).

    Parameters
    ----------
    robot : RobotModel or Chain
        The model.
    ax : matplotlib.axes.Axes, optional
        Where to draw (the module docstring's default).
    n, seed : int
        Samples and their seed.
    view : {"top", "side"}
        The plane of a sampled workspace.
    resolution : float
        Five-bar grid step, m.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from labkit.robots import ParallelScara, desktop_arm
    >>> from labkit.viz import plot_workspace
    >>> plot_workspace(ParallelScara(), resolution=0.005).get_title()
    'parallel SCARA: workspace'
    >>> plot_workspace(desktop_arm(), n=500, view="side").get_title()
    'desktop arm: 500 reachable tool positions (side view)'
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
    """Joint values ``q`` (N, n) rad against time ``t`` (N,) s, in degrees (``degrees=False``: as given), limits
    ``qlim`` (2, n) dashed.

    Parameters
    ----------
    t, q : array_like
        Times and joint values.
    ax : matplotlib.axes.Axes, optional
        Where to draw.
    qlim : array_like, shape (2, n), optional
        Limits, in each joint's colour (infinite ones skipped).
    labels : sequence of str, optional
        Legend entries (default ``q1``, ``q2``, ...).
    degrees : bool
        Convert radians to degrees.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> from labkit.robots import desktop_arm
    >>> from labkit.viz import plot_joint_trajectory
    >>> arm = desktop_arm()
    >>> q = np.linspace(arm.qr, arm.qr + [0.5, 0.2, -0.2, 0.0], 21)  # (21, 4) rad
    >>> ax = plot_joint_trajectory(np.linspace(0, 2, 21), q, qlim=arm.qlim)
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
    """Tool positions ``p`` (N, 2) or (N, 3) m, in mm: each coordinate against time ``t`` (N,) s, or the path in
    ``plane``.

    ``plane`` ("xy", the default without ``t``, "xz", "yz") draws the path, start o, end x.

    Parameters
    ----------
    p : array_like, shape (N, 2) or (N, 3)
        Positions.
    t : array_like, shape (N,), optional
        Times.
    ax : matplotlib.axes.Axes, optional
        Where to draw.
    plane : {"xy", "xz", "yz"}, optional
        The path's plane.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> from labkit.viz import plot_cartesian_trajectory
    >>> s = np.linspace(0, 2 * np.pi, 40)
    >>> p = np.column_stack([0.30 + 0.04 * np.cos(s), 0.04 * np.sin(s), 0.2 + 0 * s])   # (40, 3) m
    >>> [line.get_label() for line in plot_cartesian_trajectory(p, plane="xy").get_lines()][1:]
    ['start', 'end']
    >>> [line.get_label() for line in plot_cartesian_trajectory(p, t=np.linspace(0, 4, 40)).get_lines()]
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
    """A 2-D frame ``T``, (3, 3) planar or (4, 4) (its x-y part): x axis solid, y dashed, ``length`` long,
    ``{label}`` at the origin.

    Parameters
    ----------
    T : array_like, shape (3, 3) or (4, 4)
        The frame's pose, m.
    ax : matplotlib.axes.Axes, optional
        Where to draw.
    length : float
        Drawn axis length, in the plot's units.
    label : str, optional
        The frame's name.
    color : str, optional
        One colour for both axes (default x red, y green).

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    Frame {1} turned 90 deg and moved to (0.1, 0.05) m, next to the world frame {0}:

    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> from labkit.viz import plot_frame_2d
    >>> T = np.array([[0.0, -1.0, 0.1], [1.0, 0.0, 0.05], [0.0, 0.0, 1.0]])
    >>> ax = plot_frame_2d(T, ax=plot_frame_2d(np.eye(3), label="0"), label="1")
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
