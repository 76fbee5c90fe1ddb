"""matplotlib helpers draw without a display and return their axes."""

import numpy as np
import pytest

from labkit.errors import InputError
from labkit.robots import ParallelScara, desktop_arm, panda

mpl = pytest.importorskip("matplotlib")
mpl.use("Agg")

from labkit.viz import plot_cartesian_trajectory, plot_frame_2d, plot_joint_trajectory, plot_workspace  # noqa: E402


def test_plots_draw_and_return_axes():
    import matplotlib.pyplot as plt

    for robot, kw in ((ParallelScara(), {"resolution": 0.005}), (desktop_arm(), {"n": 200, "view": "side"}),
                      (panda(), {"n": 200})):
        ax = plot_workspace(robot, **kw)
        assert ax.get_title()
    arm = desktop_arm()
    t = np.linspace(0, 2, 30)
    q = arm.random_q(30, seed=0)
    ax = plot_joint_trajectory(t, q, qlim=arm.qlim)
    assert len(ax.lines) == 4 + 8
    p = arm.fkine(q)[:, :3, 3]
    assert plot_cartesian_trajectory(p, t=t).get_xlabel() == "t (s)"
    assert plot_cartesian_trajectory(p, plane="xz").get_ylabel() == "z (mm)"
    ax = plot_frame_2d(np.eye(3), label="0")
    plot_frame_2d(arm.fkine(arm.qr), ax=ax, label="tool")
    with pytest.raises(InputError):
        plot_frame_2d(np.eye(2))
    with pytest.raises(InputError):
        plot_cartesian_trajectory(p, plane="xq")
    plt.close("all")
