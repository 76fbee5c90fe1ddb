"""matplotlib helpers for the labs: workspace maps, joint and Cartesian trajectories, 2-D frames.

matplotlib is imported inside each function. Every function draws into
``ax`` (a new figure's axes when omitted) and returns the axes. Plots show
millimetres and degrees (what students read off the papers); inputs stay SI.
"""

import numpy as np

from labkit.errors import InputError

__all__ = ["plot_workspace", "plot_joint_trajectory", "plot_cartesian_trajectory", "plot_frame_2d"]


def _axes(ax, projection=None):
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(5, 4))
    return fig.add_subplot(111, projection=projection)


def plot_workspace(robot, ax=None, n=3000, seed=0, view="top", resolution=0.002):
    """The reachable workspace of ``robot``.

    Parameters
    ----------
    robot : ParallelScara, DesktopArm or Chain
        SCARA: the exact map of :meth:`ParallelScara.workspace_map` (reachable,
        inside the motor ranges and collision margins), with the motor axes.
        Desktop arm: ``n`` sampled gripper positions with the gripper link
        horizontal. Other chains: tool positions of ``n`` random configurations.
    view : {"top", "side"}
        Sampled workspaces: x-y plane ("top") or radius-z ("side").
    resolution : float
        SCARA grid step, metres.
    """
    from labkit.robots import ParallelScara

    ax = _axes(ax)
    if isinstance(robot, ParallelScara):
        X, Y, inside = robot.workspace_map(resolution=resolution)
        ax.contourf(X * 1000, Y * 1000, inside.astype(float), levels=[0.5, 1.5], colors=["#7fb3e6"])
        ax.contour(X * 1000, Y * 1000, inside.astype(float), levels=[0.5], colors=["#1f4e8c"])
        ax.plot([-robot.e * 1000, robot.e * 1000], [0, 0], "ko", label="motor axes")
        ax.set_title(f"{robot.name}: workspace")
        ax.legend(loc="lower right")
    else:
        if hasattr(robot, "sample_workspace"):
            P = robot.sample_workspace(n, seed=seed)
        else:
            P = robot.fkine(robot.random_q(n, seed=seed))[:, :3, 3]
        if view == "top":
            x, y, labels = P[:, 0], P[:, 1], ("x (mm)", "y (mm)")
        elif view == "side":
            x, y, labels = np.hypot(P[:, 0], P[:, 1]), P[:, 2], ("radius (mm)", "z (mm)")
        else:
            raise InputError(f"view must be 'top' or 'side'; got {view!r}")
        ax.scatter(x * 1000, y * 1000, s=2, alpha=0.4)
        ax.set_title(f"{robot.name}: {n} reachable tool positions ({view} view)")
        ax.set_xlabel(labels[0])
        ax.set_ylabel(labels[1])
    if isinstance(robot, ParallelScara):
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
    ax.set_aspect("equal")
    return ax


def plot_joint_trajectory(t, q, ax=None, qlim=None, labels=None, degrees=True):
    """Joint values over time: ``t`` (N,) seconds, ``q`` (N, n) rad; dashed lines at ``qlim`` (2, n)."""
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
    """A 2-D frame: ``T`` (3, 3) planar homogeneous or (4, 4) (x-y part used); x axis solid, y dashed."""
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
