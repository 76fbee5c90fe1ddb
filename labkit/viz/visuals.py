"""Robot visuals built from each robot's kinematic model.

A visual lists the static objects of a robot (``objects()``: path relative to
the robot's root node, geometry, material, transform relative to the node's
parent) and the moving nodes' transforms for a batch of joint values
(``poses(q)``: path -> (N, 4, 4), relative to the robot root). The viewer puts
the robot root at ``/labkit/<name>``.

Serial chains (:class:`ChainVisual`): node ``frame{j}`` carries frame j of
``fkine_all`` (``frame0`` the base), node ``tool`` the tool pose of
``fkine``. Each DH link is drawn as two cylinders sized from its parameters:
the ``d`` offset along the joint axis and the ``a`` offset along the common
normal (standard DH: the d part in frame j-1, the a part in frame j;
modified DH: the a part in frame j-1, the d part in frame j), a dark
cylinder marks each joint axis, optional triads show the frames.

The parallel SCARA (:class:`ScaraVisual`) draws its closed five-bar chain
from the model's own ``elbows`` and ``fkine``, so both distal arms end exactly
at the TCP the model computes.
"""

import numpy as np

from labkit._checks import as_point_batch
from labkit.errors import InputError
from labkit.robots import views_of
from labkit.viz import shapes

__all__ = ["ChainVisual", "ScaraVisual", "VISUALS", "visual_for", "segment"]


def _slug(name):
    s = "".join(c if c.isalnum() else "_" for c in str(name).strip().lower()).strip("_")
    return s or "robot"


def _T(p=(0.0, 0.0, 0.0), R=None):
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    return T


def _rot_z_to(v):
    """A rotation matrix taking the z axis onto the unit vector ``v`` (3,)."""
    z = np.array([0.0, 0.0, 1.0])
    c = float(np.dot(z, v))
    if c > 1 - 1e-12:
        return np.eye(3)
    if c < -1 + 1e-12:
        return np.diag([1.0, -1.0, -1.0])
    k = np.cross(z, v)
    s = np.linalg.norm(k)
    k = k / s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * K + (1 - c) * K @ K


def segment(p0, p1, radius):
    """Cylinder from point ``p0`` to ``p1`` (metres): ``(geometry, T)`` or None if shorter than 1 micron.

    Parameters
    ----------
    p0, p1 : array_like, shape (3,)
        End points, metres.
    radius : float
        Cylinder radius, metres.

    Returns
    -------
    tuple or None
        ``(geometry, T)``: a :func:`labkit.viz.shapes.cylinder` and its (4, 4)
        pose (centre at the midpoint, z along ``p1 - p0``).
    """
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    v = p1 - p0
    length = float(np.linalg.norm(v))
    if length < 1e-6:
        return None
    return shapes.cylinder(length, radius), _T((p0 + p1) / 2, _rot_z_to(v / length))


class ChainVisual:
    """Links, joints, frames and gripper of a serial :class:`~labkit.kinematics.Chain`.

    Parameters
    ----------
    chain : Chain
        The serial chain to draw (``desktop_arm()``, ``panda()`` or any labkit Chain).
    radius : float, optional
        Link radius in metres; default 3 % of the chain's total length (sum of |a|, |d| and the tool offset).
    frames : bool
        Draw a triad (x red, y green, z blue) at every frame and the tool.
    gripper : {"auto", "claw", "hand", "magnet", "sphere", None}
        "auto": the ``"gripper"`` its :data:`labkit.robots.MODELS` entry names (the desktop arm's
        claw, the Panda's hand; a sphere for a chain no entry names).

    Raises
    ------
    InputError
        For an unknown ``gripper``.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.robots import desktop_arm
    >>> from labkit.viz import ChainVisual
    >>> arm = desktop_arm()
    >>> vis = ChainVisual(arm)
    >>> vis.name, vis.gripper, round(vis.radius, 4)        # radius: 3 % of 0.473 m
    ('desktop_arm', 'claw', 0.0142)
    >>> poses = vis.poses(arm.qr)                          # node -> (1, 4, 4)
    >>> sorted(poses)
    ['frame0', 'frame1', 'frame2', 'frame3', 'frame4', 'tool']
    >>> bool(np.allclose(poses["tool"][0], arm.fkine(arm.qr)))
    True
    """

    def __init__(self, chain, radius=None, frames=False, gripper="auto"):
        self.robot = chain
        self.name = _slug(chain.name)
        self.n = chain.n
        total = sum(abs(l.a) + abs(l.d) for l in chain.links) + float(np.linalg.norm(chain.tool[:3, 3]))
        self.reach = total
        self.radius = float(radius) if radius else 0.03 * total
        self.frames = frames
        if gripper == "auto":
            gripper = views_of(chain).get("gripper", "sphere")
        if gripper not in ("claw", "hand", "magnet", "sphere", None):
            raise InputError(f"gripper must be auto, claw, hand, magnet, sphere or None; got {gripper!r}")
        self.gripper = gripper

    def q_batch(self, q):
        """``q`` as (N, n) plus a flag telling whether a single configuration was given.

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            Joint values, rad.

        Returns
        -------
        qa : ndarray, shape (N, n)
            The configurations as a batch.
        single : bool
            True when ``q`` was one configuration (n,).

        Raises
        ------
        InputError
            If the last axis is not the chain's joint count.
        """
        return as_point_batch(q, "q", self.n)

    def objects(self):
        """Static objects: list of (path, geometry, material, T) relative to the robot root."""
        r = self.radius
        out = [("base/plate", shapes.box((5 * r, 5 * r, r)), shapes.material("base"), _T((0, 0, -r / 2)))]
        for j, link in enumerate(self.robot.links, start=1):
            color = shapes.material("link" if j % 2 else "link_alt")
            d_frame, a_frame = (j, j - 1) if link.mdh else (j - 1, j)
            if link.mdh:
                parts = [(a_frame, "a", (0, 0, 0), (link.a, 0, 0)), (d_frame, "d", (0, 0, -link.d), (0, 0, 0))]
                axis_frame = j
            else:
                parts = [(d_frame, "d", (0, 0, 0), (0, 0, link.d)), (a_frame, "a", (-link.a, 0, 0), (0, 0, 0))]
                axis_frame = j - 1
            for frame, tag, p0, p1 in parts:
                seg = segment(p0, p1, r)
                if seg:
                    out.append((f"frame{frame}/link{j}_{tag}", seg[0], color, seg[1]))
            out.append((f"frame{axis_frame}/joint{j}", shapes.cylinder(2.6 * r, 1.25 * r),
                        shapes.material("joint"), np.eye(4)))
        stem = segment((0, 0, 0), self.robot.tool[:3, 3], 0.8 * r)
        if stem:
            out.append((f"frame{self.n}/tool_stem", stem[0], shapes.material("tool"), stem[1]))
        out += _gripper(self.gripper, r)
        if self.frames:
            for j in range(self.n + 1):
                out.append((f"frame{j}/triad", shapes.triad(4 * r), shapes.material(kind="line"), np.eye(4)))
            out.append(("tool/triad", shapes.triad(4 * r), shapes.material(kind="line"), np.eye(4)))
        return out

    def poses(self, q):
        """Moving nodes for joint values ``q`` (n,) or (N, n): {path: (N, 4, 4)} relative to the robot root."""
        qa, _ = self.q_batch(q)
        F = self.robot.fkine_all(qa)
        out = {f"frame{j}": F[:, j] for j in range(self.n + 1)}
        out["tool"] = F[:, -1] @ self.robot.tool
        return out

    def tool_positions(self, q):
        """Tool positions (N, 3) for ``q``, metres (for traces).

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            Joint values, rad.

        Returns
        -------
        ndarray, shape (N, 3)
            Tool positions relative to the robot's base, metres.
        """
        return self.poses(q)["tool"][:, :3, 3]


def _gripper(kind, r):
    """Gripper objects in the ``tool`` node (claw: opens along y, points along x; hand: along z)."""
    steel, dark = shapes.material("tool"), shapes.material("joint")
    if kind == "claw":
        return [("tool/gripper/palm", shapes.box((0.6 * r, 3.2 * r, 1.4 * r)), dark, _T((-1.6 * r, 0, 0))),
                ("tool/gripper/finger_l", shapes.box((2.8 * r, 0.5 * r, 1.1 * r)), steel, _T((0, 1.2 * r, 0))),
                ("tool/gripper/finger_r", shapes.box((2.8 * r, 0.5 * r, 1.1 * r)), steel, _T((0, -1.2 * r, 0)))]
    if kind == "hand":
        return [("tool/gripper/palm", shapes.box((1.2 * r, 4.6 * r, 1.4 * r)), steel, _T((0, 0, 0.7 * r))),
                ("tool/gripper/finger_l", shapes.box((0.5 * r, 0.5 * r, 1.6 * r)), dark, _T((0, 1.3 * r, 2.2 * r))),
                ("tool/gripper/finger_r", shapes.box((0.5 * r, 0.5 * r, 1.6 * r)), dark, _T((0, -1.3 * r, 2.2 * r)))]
    if kind == "magnet":
        return [("tool/gripper/magnet", shapes.cylinder(2 * r, 1.2 * r), shapes.material("magnet"),
                 _T((0, 0, -r)))]
    if kind == "sphere":
        return [("tool/gripper/ball", shapes.sphere(r), steel, np.eye(4))]
    return []


class ScaraVisual:
    """[ParallelScara]'s parallel five-bar SCARA: motors, proximal and distal arms, electromagnet.

    The arm plane lies ``height`` metres above the table (z = 0); the proximal
    arms at that height, the left and right distal arms ``thickness`` and
    ``2 * thickness`` below it, pinned together at the TCP. Node transforms
    (relative to the robot root) come straight from ``robot.elbows(phi)`` and
    ``robot.fkine(phi)``.

    Parameters
    ----------
    scara : ParallelScara
        The model (its l1, l2 and e set the bar lengths and motor positions).
    height : float
        Height of the arm plane above the table, metres.
    width : float
        Width of the drawn bars, metres.
    thickness : float
        Thickness of the drawn bars, metres.
    frames : bool
        Draw a triad at the TCP.

    Examples
    --------
    The TCP node sits where the model's FK puts it, ``height - 2 * thickness`` above the table:

    >>> from labkit import rounded
    >>> from labkit.robots import ParallelScara
    >>> from labkit.viz import ScaraVisual
    >>> scara = ParallelScara()
    >>> vis = ScaraVisual(scara)
    >>> phi = scara.ikine_geometric([[0.0, 0.12], [0.02, 0.10]])      # (2, 2) motor angles, rad
    >>> rounded(vis.tool_positions(phi), 4)                          # metres
    array([[0.   , 0.12 , 0.032],
           [0.02 , 0.1  , 0.032]])
    >>> sorted(vis.poses(phi))
    ['distal_L', 'distal_R', 'proximal_L', 'proximal_R', 'tcp']
    """

    def __init__(self, scara, height=0.04, width=0.008, thickness=0.004, frames=False):
        self.robot = scara
        self.name = _slug(scara.name)
        self.n = 2
        self.height, self.width, self.thickness = float(height), float(width), float(thickness)
        self.reach = scara.l1 + scara.l2 + scara.e
        self.frames = frames

    def q_batch(self, phi):
        """Motor angles ``phi`` (2,) or (N, 2) as (N, 2), plus True when one pair was given.

        Parameters
        ----------
        phi : array_like, shape (2,) or (N, 2)
            Left and right motor angles, rad.

        Returns
        -------
        pa : ndarray, shape (N, 2)
            The angles as a batch.
        single : bool
            True when ``phi`` was one pair.
        """
        return as_point_batch(phi, "phi", 2)

    def objects(self):
        """Static objects: list of (path, geometry, material, T) relative to the robot root.

        Returns
        -------
        list of tuple
            Base and motors, the four bars with their elbow pins, the TCP pin and the magnet.
        """
        sc, h, w, t = self.robot, self.height, self.width, self.thickness
        base, dark = shapes.material("base"), shapes.material("joint")
        out = [("base/body", shapes.box((2 * sc.e + 0.04, 0.035, h - 0.02)), base,
                _T((0, -0.012, (h - 0.02) / 2))),
               ("base/motor_L", shapes.cylinder(0.019, 0.014), dark, _T((-sc.e, 0, h - 0.0125))),
               ("base/motor_R", shapes.cylinder(0.019, 0.014), dark, _T((sc.e, 0, h - 0.0125)))]
        for side, color in (("L", "link"), ("R", "link_alt")):
            mat = shapes.material(color)
            out.append((f"proximal_{side}/bar", shapes.box((sc.l1, w, t)), mat, _T((sc.l1 / 2, 0, 0))))
            out.append((f"proximal_{side}/elbow", shapes.cylinder(3 * t, 0.3 * w), dark,
                        _T((sc.l1, 0, -t / 2))))
            out.append((f"distal_{side}/bar", shapes.box((sc.l2, w, t)), mat, _T((sc.l2 / 2, 0, 0))))
        out.append(("tcp/pin", shapes.cylinder(3 * t, 0.3 * w), dark, _T((0, 0, t))))
        mag_len = h - 3 * t - 0.002
        out.append(("tcp/gripper/magnet", shapes.cylinder(mag_len, 0.006), shapes.material("magnet"),
                    _T((0, 0, -t / 2 - mag_len / 2))))
        if self.frames:
            out.append(("tcp/triad", shapes.triad(0.03), shapes.material(kind="line"), np.eye(4)))
        return out

    def poses(self, phi):
        """{path: (N, 4, 4)} for motor angles ``phi`` (2,) or (N, 2), rad."""
        sc, h, t = self.robot, self.height, self.thickness
        pa, _ = self.q_batch(phi)
        AL, AR = sc.elbows(pa)
        P = sc.fkine(pa)
        N = len(pa)

        def planar(origin_xy, angle, z):
            T = np.tile(np.eye(4), (N, 1, 1))
            c, s = np.cos(angle), np.sin(angle)
            T[:, 0, 0], T[:, 0, 1], T[:, 1, 0], T[:, 1, 1] = c, -s, s, c
            T[:, :2, 3] = origin_xy
            T[:, 2, 3] = z
            return T

        OL = np.tile([-sc.e, 0.0], (N, 1))
        OR = np.tile([sc.e, 0.0], (N, 1))
        dL, dR = P - AL, P - AR
        return {
            "proximal_L": planar(OL, pa[:, 0], h),
            "proximal_R": planar(OR, pa[:, 1], h),
            "distal_L": planar(AL, np.arctan2(dL[:, 1], dL[:, 0]), h - t),
            "distal_R": planar(AR, np.arctan2(dR[:, 1], dR[:, 0]), h - 2 * t),
            "tcp": planar(P, np.zeros(N), h - 2 * t),
        }

    def tool_positions(self, phi):
        """TCP positions (N, 3) for motor angles ``phi`` (2,) or (N, 2), metres (z: the drawn TCP height).

        Parameters
        ----------
        phi : array_like, shape (2,) or (N, 2)
            Motor angles, rad.

        Returns
        -------
        ndarray, shape (N, 3)
            x, y from the model's ``fkine``; z = ``height - 2 * thickness``.
        """
        return self.poses(phi)["tcp"][:, :3, 3]


#: the visuals a :data:`labkit.robots.MODELS` entry's ``views["visual"]`` may name
VISUALS = {"chain": ChainVisual, "scara": ScaraVisual}


def visual_for(robot, **kwargs):
    """The visual for ``robot``: the one its :data:`labkit.robots.MODELS` entry names in :data:`VISUALS`.

    Parameters
    ----------
    robot : RobotModel, Chain or a visual
        A robot model (a chain no entry names is drawn as a :class:`ChainVisual`); a visual (anything
        with ``objects()`` and ``poses(q)``) is returned as it is.
    **kwargs
        Passed to the visual's constructor (``frames``, ``radius``, ``gripper``;
        SCARA: ``height``, ``width``, ``thickness``, ``frames``).

    Returns
    -------
    ChainVisual, ScaraVisual or another registered visual
        The visual.

    Raises
    ------
    InputError
        If the registry has no views for ``robot``, or they name a visual :data:`VISUALS` lacks.

    Examples
    --------
    >>> from labkit.robots import ParallelScara, panda
    >>> from labkit.viz import visual_for
    >>> type(visual_for(panda())).__name__, visual_for(panda()).gripper
    ('ChainVisual', 'hand')
    >>> visual_for(ParallelScara(), height=0.05).height
    0.05
    """
    if callable(getattr(robot, "objects", None)) and callable(getattr(robot, "poses", None)):
        return robot
    kind = views_of(robot).get("visual")
    if kind not in VISUALS:
        raise InputError(f"cannot draw {robot!r}: its views name visual {kind!r}; labkit.viz.visuals.VISUALS "
                         f"holds {', '.join(VISUALS)}")
    return VISUALS[kind](robot, **kwargs)
