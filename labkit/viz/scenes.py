"""Ready-made 3-D scenes of the labs, built on :class:`labkit.viz.Viewer`.

``handover_view(h)``: [PandaHandover] ch. 6's pick-and-handover on the Panda, from a
:func:`labkit.motion.simulate_handover` run, with the stiffness stage in sight.
``table_texture(image, to_pixel, xlim, ylim)``: a camera frame re-sampled onto the table, the
texture :meth:`labkit.viz.Viewer.table` lays under a robot.
"""

import numpy as np

from labkit.errors import InputError
from labkit.robots import panda
from labkit.viz import shapes
from labkit.viz.viewer import Viewer

__all__ = ["handover_view", "still_keyframes", "table_texture"]

#: Franka Hand: flange to the point between the fingers (m)
PANDA_TCP = 0.1034
#: the gripper pointing down, fingers across the x-y diagonal
R_DOWN = np.array([[1, 1, 0], [1, -1, 0], [0, 0, -np.sqrt(2)]]) / np.sqrt(2)
#: path and lamp colours per stiffness level (N/m), as in [PandaHandover] Fig 6.4
STIFFNESS_COLOURS = {300.0: (0.1, 0.1, 0.1), 250.0: (0.55, 0.2, 0.75), 200.0: (0.1, 0.65, 0.2)}


def still_keyframes(times, positions):
    """Drop the frames inside still intervals of ``positions`` (F, 3) at ``times`` (F,) s.

    The viewer interpolates between key frames, so a still stretch needs only its
    two ends; a 10 s handover keeps a few hundred frames instead of every one.
    Returns ``(times, positions)`` of the kept frames.
    """
    times, positions = np.asarray(times, dtype=float), np.asarray(positions, dtype=float)
    if len(times) < 3:
        return times, positions
    still = np.all(positions[1:] == positions[:-1], axis=1)
    keep = np.r_[True, ~(still[1:] & still[:-1]), True]
    return times[keep], positions[keep]


def _lamp_track(times, lit, on, off):
    """A lamp at ``on`` while ``lit`` (F,) is True, else hidden at ``off``, switching within 1 ms."""
    switch = np.flatnonzero(np.diff(lit.astype(int))) + 1
    tt = np.sort(np.r_[times, times[switch] - 1e-3])
    state = lit[np.searchsorted(times, tt, side="right") - 1]
    return still_keyframes(tt, np.where(state[:, None], on, off))


def _at(p):
    T = np.eye(4)
    T[:3, 3] = p
    return T


def handover_view(h, frame_dt=0.1, fruit_mass=0.15, height=460, viewer=None):
    """The Panda doing the handover run ``h``: arm, TCP path coloured by stiffness, fruit, hand, stack light.

    Parameters
    ----------
    h : HandoverRun
        From :func:`labkit.motion.simulate_handover` (``t``, ``x``, ``target``, ``K``,
        ``step``, ``holding``).
    frame_dt : float
        Seconds between animation frames (0.1 s keeps the saved view near 0.5 MB).
    fruit_mass : float
        kg, for the weight arrow (N).
    height : int
        Pixel height of the notebook view.
    viewer : Viewer, optional
        Draw into this viewer instead of a new one.

    The arm follows the simulated TCP (flange ``PANDA_TCP`` above it, gripper down) by
    labkit's IK on the simulation's own clock, so printed event times can be found
    with the time slider. A stack light beside the robot shows the current stiffness
    level (lamps that are off wait inside the base plate).
    """

    t = np.asarray(h.t, dtype=float)
    if len(t) < 2 or not (np.isfinite(frame_dt) and frame_dt > 0):
        raise InputError(f"handover_view needs a run of 2+ samples and frame_dt > 0 s; got {len(t)} samples, "
                         f"frame_dt={frame_dt!r}")
    robot = panda()
    k = np.arange(0, len(t), max(1, int(round(frame_dt / (t[1] - t[0])))))
    tk = t[k]
    T = np.tile(np.eye(4), (len(k), 1, 1))
    T[:, :3, :3], T[:, :3, 3] = R_DOWN, h.x[k] + [0.0, 0.0, PANDA_TCP]
    ik = robot.ikine(T, q0=robot.qr, seed=0)
    if not np.all(ik.success):
        raise InputError(f"handover_view: IK failed at t = {tk[~ik.success]} s (a TCP position out of the "
                         "Panda's reach?)")
    view = viewer if viewer is not None else Viewer(height=height)
    view.look_at((1.3, 0.4, 0.7), (0.3, 0.0, 0.28))
    view.animate(robot, ik.q, dt=frame_dt)
    for s in np.unique(h.step):
        sel = np.flatnonzero(h.step == s)
        colour = STIFFNESS_COLOURS.get(float(h.K[sel[0]]), (0.8, 0.8, 0.2))
        view.polyline(h.x[np.append(sel[::20], sel[-1])], name=f"step{s}", color=colour)

    # the fruit: on its pedestal, in the gripper from the grasp to the release, then in the hand
    held = np.flatnonzero(h.holding)
    grasp, release = (held[0], held[-1]) if len(held) else (0, 0)
    fruit = h.x[np.clip(k, grasp, release)]
    hand_from = np.flatnonzero(h.step == 5)
    hand = h.target[np.clip(k, hand_from[0] if len(hand_from) else release, release)]
    view.table(size=(0.1, 0.1), center=h.x[grasp, :2], z=h.x[grasp, 2] - 0.03, name="pedestal")
    view.set_object("/labkit/scene/fruit", shapes.sphere(0.03), shapes.material((0.95, 0.45, 0.1)))
    view.set_object("/labkit/scene/hand", shapes.box((0.1, 0.08, 0.025)), shapes.material((0.9, 0.72, 0.6)))
    view.force(fruit[0], [0.0, 0.0, -fruit_mass * 9.81], name="weight", scale=0.08)
    view.animate_node("/labkit/scene/fruit", *still_keyframes(tk, fruit))
    view.animate_node("/labkit/scene/hand", *still_keyframes(tk, hand - [0.0, 0.0, 0.043]))  # palm under the fruit
    view.animate_node("/labkit/forces/weight", *still_keyframes(tk, fruit))

    tower = np.array([0.05, 0.45, 0.0])
    view.set_object("/labkit/scene/tower", shapes.cylinder(0.25, 0.008), shapes.material("base"),
                    T=_at(tower + [0, 0, 0.125]))
    for level, z in zip(sorted(STIFFNESS_COLOURS, reverse=True), (0.40, 0.34, 0.28)):
        name = f"{level:.0f}"
        view.set_object(f"/labkit/scene/housing_{name}", shapes.sphere(0.026),
                        shapes.material((1, 1, 1), opacity=0.3), T=_at(tower + [0, 0, z]))
        view.set_object(f"/labkit/scene/lamp_{name}", shapes.sphere(0.02), shapes.material(STIFFNESS_COLOURS[level]))
        view.animate_node(f"/labkit/scene/lamp_{name}",
                          *_lamp_track(tk, h.K[k] == level, tower + [0, 0, z], [0.0, 0.0, -0.021]))
    return view


def table_texture(image, to_pixel, xlim, ylim, res=0.0005, border=(180, 200, 210)):
    """A camera image re-sampled on the table: an RGB texture for :meth:`labkit.viz.Viewer.table`.

    Each texel is a point of the table grid (``res`` m apart over ``xlim`` x ``ylim``); ``to_pixel``
    says where the camera saw it, and ``cv2.remap`` reads the image there (bilinear). The result is
    a top-down, undistorted map in metres, whatever the camera's pose and lens.

    Parameters
    ----------
    image : ndarray, shape (H, W, 3), uint8
        The camera frame, BGR (OpenCV's order).
    to_pixel : callable
        Table points (..., 2) m -> pixels (..., 2): a calibration's or a camera model's
        ``table_to_pixel``.
    xlim, ylim : (float, float)
        The table area to cover, metres.
    res : float
        Texel size, metres.
    border : (int, int, int)
        BGR colour where the table lies outside the image.

    Returns
    -------
    ndarray, shape (ny, nx, 3), uint8
        RGB texture, first row at ``ylim[1]`` (the far edge), as :meth:`Viewer.table` expects.

    Raises
    ------
    InputError
        If ``image`` is not an (H, W, 3) image or a limit is empty.

    Examples
    --------
    >>> from labkit.vision import scara_camera, worktable
    >>> from labkit.viz.scenes import table_texture
    >>> cam = scara_camera()
    >>> frame = worktable(2, seed=0).render(cam, seed=0)[0]
    >>> tex = table_texture(frame, cam.table_to_pixel, (-0.10, 0.10), (-0.02, 0.16), res=0.001)
    >>> tex.shape, tex.dtype.name
    ((180, 200, 3), 'uint8')
    """
    import cv2   # lazy: OpenCV only for this texture, not for every 3-D view

    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] != 3:
        raise InputError(f"image must be an (H, W, 3) BGR image; got shape {image.shape}")
    if not (xlim[1] > xlim[0] and ylim[1] > ylim[0] and res > 0):
        raise InputError(f"need xlim and ylim as (low, high) with low < high and res > 0; got {xlim}, {ylim}, {res}")
    X, Y = np.meshgrid(np.arange(xlim[0], xlim[1] - res / 2, res) + res / 2,
                       np.arange(ylim[1], ylim[0] + res / 2, -res) - res / 2)
    uv = np.asarray(to_pixel(np.stack([X, Y], axis=-1)), dtype=np.float32)
    tex = cv2.remap(np.ascontiguousarray(image), uv[..., 0], uv[..., 1], cv2.INTER_LINEAR, borderValue=border)
    return tex[..., ::-1]
