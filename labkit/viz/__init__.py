"""3-D robot views (meshcat, live or offline HTML), URDF export, matplotlib plots.

Each view draws a model as its :data:`labkit.robots.MODELS` entry names (``views_of``); the teach
pendant, a controller, lives with the cells (:mod:`labkit.cells.pendant`).

Importing this package is light: meshcat, matplotlib and ipywidgets are
imported only inside the functions and classes that use them (extra ``viz``).
"""

from labkit.viz.backend import Backend, RecordingBackend
from labkit.viz.demo import demo_html
from labkit.viz.html import html_export_problem, network_references, scene_html
from labkit.viz.plots import (
    plot_cartesian_trajectory, plot_frame_2d, plot_joint_trajectory, plot_workspace,
)
from labkit.viz.urdf import chain_to_urdf, robot_to_urdf, scara_joint_values, scara_to_urdf, write_urdfs
from labkit.viz.viewer import Viewer, viewer_mode
from labkit.viz.visuals import ChainVisual, ScaraVisual, visual_for

__all__ = [
    "Viewer", "viewer_mode", "Backend", "RecordingBackend", "scene_html", "network_references", "html_export_problem",
    "ChainVisual", "ScaraVisual", "visual_for", "demo_html",
    "chain_to_urdf", "scara_to_urdf", "scara_joint_values", "robot_to_urdf", "write_urdfs",
    "plot_workspace", "plot_joint_trajectory", "plot_cartesian_trajectory", "plot_frame_2d",
]
