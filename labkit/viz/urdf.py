"""URDF export of the course robots, generated from their kinematic models.

Serial chains (:func:`chain_to_urdf`): each DH link ``A_j = M_j Rz(q_j) K_j``
is split into the fixed part before the joint variable (``M_j``: identity in
standard DH; ``Rx(alpha) Tx(a) Rz(offset) Tz(d)`` in modified DH) and the one
after it (``K_j``: ``Rz(offset) Tz(d) Tx(a) Rx(alpha)`` in standard DH;
identity in modified DH). Joint ``joint{j}`` (revolute about z) turns link
``link{j}``; a fixed joint ``frame{j}_fixed`` with origin ``K_j`` then gives
link ``frame{j}``, whose pose equals ``chain.fkine_all(q)[j]`` (when ``K_j``
is the identity, the joint's child is named ``frame{j}`` directly). Link
``tool`` equals ``chain.fkine(q)``. Visuals are the same cylinders and boxes
the viewer draws.

The parallel SCARA (:func:`scara_to_urdf`) is a closed five-bar chain, which
URDF (a tree) cannot express. The choice made here: both branches are
written as serial sub-trees from ``base_link`` -- ``motor_L`` (actuated) ->
``elbow_L`` (passive) -> ``tcp``, and ``motor_R`` (actuated) -> ``elbow_R``
(passive) -> ``distal_R_end`` -- and the loop closure "``distal_R_end``
coincides with ``tcp``" is stated in a comment. The passive elbow angles are
nonlinear functions of both motor angles, so URDF's ``<mimic>`` (linear in
one joint) cannot tie them; :func:`scara_joint_values` computes them from the
model's FK, and with those values the URDF tree reproduces ``fkine`` on both
branches. Effort and velocity limits are placeholders (1.0), not from the papers.
"""

import os
import warnings
import xml.etree.ElementTree as ET

import numpy as np

from labkit.errors import InputError
from labkit.robots import MODELS, SteppedModel, robot_model, views_of
from labkit.viz.visuals import ChainVisual, ScaraVisual

__all__ = ["chain_to_urdf", "scara_to_urdf", "scara_joint_values", "dh_split", "URDF", "robot_to_urdf",
           "write_urdfs"]


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _tr(x=0.0, y=0.0, z=0.0):
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def dh_split(link):
    """``(M, K)``, each (4, 4): the fixed parts before and after the joint variable of a DH link.

    Parameters
    ----------
    link : Link
        A labkit DH link (standard or modified, revolute or prismatic).

    Returns
    -------
    M, K : ndarray, shape (4, 4)
        ``A(q) = M @ (joint motion about/along z) @ K`` (see the module docstring).
    """
    if link.mdh:
        pre = _rx(link.alpha) @ _tr(x=link.a)
        M = pre @ _rz(link.offset) @ _tr(z=link.d) if link.revolute else pre @ _rz(link.theta) @ _tr(z=link.offset)
        return M, np.eye(4)
    if link.revolute:
        return np.eye(4), _rz(link.offset) @ _tr(z=link.d) @ _tr(x=link.a) @ _rx(link.alpha)
    return _rz(link.theta) @ _tr(z=link.offset), _tr(x=link.a) @ _rx(link.alpha)


def _num(v):
    v = float(v)
    return "0" if abs(v) < 1e-12 else f"{v:.10g}"


def _origin(parent, T):
    from scipy.spatial.transform import Rotation  # lazy: scipy.spatial (0.5 s, 40 MB)

    with warnings.catch_warnings():  # at pitch +-90 deg scipy warns but still returns an exact decomposition
        warnings.simplefilter("ignore", UserWarning)
        rpy = Rotation.from_matrix(T[:3, :3]).as_euler("xyz")  # extrinsic x-y-z = URDF's roll, pitch, yaw
    ET.SubElement(parent, "origin", xyz=" ".join(_num(v) for v in T[:3, 3]), rpy=" ".join(_num(v) for v in rpy))


def _material_name(mat):
    return "c_" + "".join(f"{int(round(255 * c)):02x}" for c in mat["color"])


def _visual(link_el, geom, mat, T):
    vis = ET.SubElement(link_el, "visual")
    _origin(vis, T)
    g = ET.SubElement(vis, "geometry")
    kind = geom["kind"]
    if kind == "cylinder":
        ET.SubElement(g, "cylinder", radius=_num(max(geom["radius_top"], geom["radius_bottom"])),
                      length=_num(geom["length"]))
    elif kind == "box":
        ET.SubElement(g, "box", size=" ".join(_num(v) for v in geom["size"]))
    elif kind == "sphere":
        ET.SubElement(g, "sphere", radius=_num(geom["radius"]))
    else:  # lines and points have no URDF counterpart
        link_el.remove(vis)
        return
    ET.SubElement(vis, "material", name=_material_name(mat))


def _materials(robot_el, objects):
    seen = {}
    for _, geom, mat, _ in objects:
        if mat.get("kind") in ("phong", "basic"):
            seen.setdefault(_material_name(mat), mat["color"])
    for name, rgb in seen.items():
        m = ET.SubElement(robot_el, "material", name=name)
        ET.SubElement(m, "color", rgba=" ".join(_num(v) for v in rgb) + " 1")


def _joint(robot_el, name, kind, parent, child, T, axis=None, limit=None):
    j = ET.SubElement(robot_el, "joint", name=name, type=kind)
    _origin(j, T)
    ET.SubElement(j, "parent", link=parent)
    ET.SubElement(j, "child", link=child)
    if axis is not None:
        ET.SubElement(j, "axis", xyz=" ".join(_num(v) for v in axis))
    if limit is not None:
        ET.SubElement(j, "limit", lower=_num(limit[0]), upper=_num(limit[1]), effort="1.0", velocity="1.0")
    return j


def _text(robot_el, header):
    ET.indent(robot_el, space="  ")
    body = ET.tostring(robot_el, encoding="unicode")
    return f'<?xml version="1.0"?>\n<!-- {header} -->\n{body}\n'


def _links_with_visuals(robot_el, names, objects, node_to_link):
    els = {n: ET.SubElement(robot_el, "link", name=n) for n in names}
    for path, geom, mat, T in objects:
        node = path.split("/")[0]
        link = node_to_link.get(node)
        if link is not None:
            _visual(els[link], geom, mat, T)
    return els


def chain_to_urdf(chain, name=None, header=None):
    """URDF text of a serial :class:`~labkit.kinematics.Chain` (see the module docstring for the frames).

    Parameters
    ----------
    chain : Chain
        A labkit serial chain (standard or modified DH).
    name : str, optional
        The ``<robot name>`` (default from the chain's name).
    header : str, optional
        Text of the XML comment at the top (default: where the file comes from).

    Returns
    -------
    str
        The URDF document: one revolute (``qlim`` finite), continuous or
        prismatic joint per DH link, fixed joints for the DH parts after each
        joint variable and for the tool; visuals as drawn by the viewer.

    Examples
    --------
    >>> import xml.etree.ElementTree as ET
    >>> import numpy as np
    >>> from labkit.robots import desktop_arm
    >>> from labkit.viz import chain_to_urdf
    >>> root = ET.fromstring(chain_to_urdf(desktop_arm(), name="desktop_arm"))
    >>> [j.get("name") for j in root.iter("joint") if j.get("type") == "revolute"]
    ['joint1', 'joint2', 'joint3', 'joint4']
    >>> lim = root.find("joint[@name='joint2']/limit")
    >>> np.round(np.degrees([float(lim.get("lower")), float(lim.get("upper"))]), 1)   # [DesktopArm] Table 3
    array([-15.,  80.])
    """
    name = name or ChainVisual(chain).name
    vis = ChainVisual(chain)
    objects = vis.objects()
    robot = ET.Element("robot", name=name)
    _materials(robot, objects)
    splits = [dh_split(l) for l in chain.links]
    names, node_to_link = ["frame0"], {"frame0": "frame0", "base": "frame0", "tool": "tool"}
    for j, (M, K) in enumerate(splits, start=1):
        if not np.allclose(K, np.eye(4)):
            names.append(f"link{j}")
        names.append(f"frame{j}")
        node_to_link[f"frame{j}"] = f"frame{j}"
    names.append("tool")
    _links_with_visuals(robot, names, objects, node_to_link)
    K_prev = chain.base
    parent = "frame0"
    qlim = chain.qlim
    for j, ((M, K), link) in enumerate(zip(splits, chain.links), start=1):
        has_k = not np.allclose(K, np.eye(4))
        child = f"link{j}" if has_k else f"frame{j}"
        lim = qlim[:, j - 1] if np.isfinite(qlim[:, j - 1]).all() else None
        kind = ("revolute" if lim is not None else "continuous") if link.revolute else "prismatic"
        _joint(robot, f"joint{j}", kind, parent, child, K_prev @ M, axis=(0, 0, 1), limit=lim)
        if has_k:
            _joint(robot, f"frame{j}_fixed", "fixed", child, f"frame{j}", K)
        K_prev, parent = np.eye(4), f"frame{j}"
    _joint(robot, "tool_fixed", "fixed", parent, "tool", chain.tool)
    header = header or (f"{chain.name}: generated by labkit.viz.urdf.chain_to_urdf from labkit's DH model; "
                        "link frameJ equals fkine_all(q)[J], link tool equals fkine(q). Do not edit by hand.")
    return _text(robot, header)


def scara_joint_values(scara, phi):
    """URDF joint values (rad) for motor angles ``phi`` (2,): motors plus the passive elbows from FK.

    Parameters
    ----------
    scara : ParallelScara
        The model.
    phi : array_like, shape (2,)
        Left and right motor angles, rad.

    Returns
    -------
    dict of str to float
        ``motor_L``, ``motor_R`` (= ``phi``) and the passive ``elbow_L``,
        ``elbow_R`` (distal arm angle relative to its proximal arm, wrapped to
        [-pi, pi)), rad.

    Examples
    --------
    Walking the left branch with these values reaches the TCP of ``fkine``:

    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.robots import ParallelScara
    >>> from labkit.viz import scara_joint_values
    >>> scara = ParallelScara()
    >>> phi = scara.ikine_geometric([0.0, 0.12])
    >>> v = scara_joint_values(scara, phi)
    >>> {k: round(a, 4) for k, a in v.items()}
    {'motor_L': 2.2769, 'motor_R': 0.8647, 'elbow_L': -1.5528, 'elbow_R': 1.5528}
    >>> a, b = v["motor_L"], v["motor_L"] + v["elbow_L"]
    >>> p = [-scara.e + scara.l1 * np.cos(a) + scara.l2 * np.cos(b), scara.l1 * np.sin(a) + scara.l2 * np.sin(b)]
    >>> rounded(p, 4)                           # metres
    array([0.  , 0.12])
    """
    phi = np.asarray(phi, dtype=float)
    AL, AR = scara.elbows(phi)
    P = scara.fkine(phi)
    gL = np.arctan2(P[1] - AL[1], P[0] - AL[0])
    gR = np.arctan2(P[1] - AR[1], P[0] - AR[0])
    wrap = lambda a: (a + np.pi) % (2 * np.pi) - np.pi  # noqa: E731
    return {"motor_L": float(phi[0]), "motor_R": float(phi[1]),
            "elbow_L": float(wrap(gL - phi[0])), "elbow_R": float(wrap(gR - phi[1]))}


def scara_to_urdf(scara, name="parallel_scara", height=0.04, thickness=0.004):
    """URDF text of [ParallelScara]'s parallel SCARA: both branches as trees, loop closure as a comment.

    Parameters
    ----------
    scara : ParallelScara
        The model (l1, l2, e and the motor ranges ``qlim``).
    name : str
        The ``<robot name>``.
    height : float
        Height of the arm plane above the table, metres.
    thickness : float
        Bar thickness, metres (the distal arms sit one and two thicknesses lower).

    Returns
    -------
    str
        The URDF document (see the module docstring for the two branches and
        :func:`scara_joint_values` for the passive joints).

    Examples
    --------
    >>> import xml.etree.ElementTree as ET
    >>> from labkit.robots import ParallelScara
    >>> from labkit.viz import scara_to_urdf
    >>> text = scara_to_urdf(ParallelScara())
    >>> [(j.get("name"), j.get("type")) for j in ET.fromstring(text).iter("joint")][:3]
    [('motor_L', 'revolute'), ('elbow_L', 'revolute'), ('tcp_fixed', 'fixed')]
    >>> "Loop closure" in text
    True
    """
    vis = ScaraVisual(scara, height=height, thickness=thickness)
    objects = vis.objects()
    robot = ET.Element("robot", name=name)
    _materials(robot, objects)
    names = ["base_link", "proximal_L", "distal_L", "tcp", "proximal_R", "distal_R", "distal_R_end"]
    node_to_link = {"base": "base_link", "proximal_L": "proximal_L", "distal_L": "distal_L", "tcp": "tcp",
                    "proximal_R": "proximal_R", "distal_R": "distal_R"}
    _links_with_visuals(robot, names, objects, node_to_link)
    h, t, e, l1, l2 = height, thickness, scara.e, scara.l1, scara.l2
    ql = scara.qlim
    _joint(robot, "motor_L", "revolute", "base_link", "proximal_L", _tr(-e, 0, h), (0, 0, 1), ql[:, 0])
    _joint(robot, "elbow_L", "revolute", "proximal_L", "distal_L", _tr(l1, 0, -t), (0, 0, 1), (-np.pi, np.pi))
    _joint(robot, "tcp_fixed", "fixed", "distal_L", "tcp", _tr(l2, 0, -t))
    _joint(robot, "motor_R", "revolute", "base_link", "proximal_R", _tr(e, 0, h), (0, 0, 1), ql[:, 1])
    _joint(robot, "elbow_R", "revolute", "proximal_R", "distal_R", _tr(l1, 0, -2 * t), (0, 0, 1), (-np.pi, np.pi))
    _joint(robot, "distal_R_end_fixed", "fixed", "distal_R", "distal_R_end", _tr(l2, 0, 0))
    header = ("parallel SCARA ([ParallelScara]), generated by labkit.viz.urdf.scara_to_urdf. Do not edit by hand. "
              "Closed five-bar chain written as two serial branches: motor_L and motor_R are actuated, "
              "elbow_L and elbow_R are passive. Loop closure (not expressible in URDF, not a mimic: the "
              "passive angles are nonlinear in both motor angles): the origin of link distal_R_end coincides "
              "with the origin of link tcp. labkit.viz.urdf.scara_joint_values(scara, phi) gives the passive "
              f"angles. Arm plane {h * 1000:.0f} mm above the table (z = 0).")
    return _text(robot, header)


#: the URDF writers a :data:`labkit.robots.MODELS` entry's ``views["urdf"]`` may name
URDF = {"chain": chain_to_urdf, "scara": scara_to_urdf}


def robot_to_urdf(robot, name=None):
    """URDF text of ``robot``, written by the writer its :data:`labkit.robots.MODELS` entry names in :data:`URDF`.

    Parameters
    ----------
    robot : RobotModel or Chain
        The model (a chain no entry names is written as a chain).
    name : str, optional
        The ``<robot name>`` (default: its ``model_key``, else the writer's default).

    Returns
    -------
    str
        The URDF document.

    Raises
    ------
    InputError
        If the model's views name a writer :data:`URDF` lacks.

    Examples
    --------
    >>> import xml.etree.ElementTree as ET
    >>> from labkit.robots import robot_model
    >>> from labkit.viz.urdf import robot_to_urdf
    >>> ET.fromstring(robot_to_urdf(robot_model("panda"))).get("name")
    'panda'
    """
    kind = views_of(robot).get("urdf")
    if kind not in URDF:
        raise InputError(f"cannot write a URDF of {robot!r}: its views name {kind!r}; labkit.viz.urdf.URDF "
                         f"holds {', '.join(URDF)}")
    name = name or getattr(robot, "model_key", None)
    return URDF[kind](robot, name=name) if name else URDF[kind](robot)


def write_urdfs(folder):
    """Write ``<key>.urdf`` into ``folder`` for every :data:`labkit.robots.MODELS` entry labkit drives on motors.

    Those are the robots ``hardware/`` builds (each a :class:`~labkit.robots.SteppedModel`): today
    the desktop arm and the parallel SCARA.

    Parameters
    ----------
    folder : str or os.PathLike
        Created if missing; existing files of those names are overwritten.

    Returns
    -------
    list of str
        The paths written, in the registry's order.

    Examples
    --------
    >>> from labkit.viz import write_urdfs
    >>> write_urdfs("urdf")
    ['urdf/desktop_arm.urdf', 'urdf/parallel_scara.urdf']
    """
    os.makedirs(folder, exist_ok=True)
    out = []
    for key in MODELS:
        robot = robot_model(key)
        if not isinstance(robot, SteppedModel):
            continue
        path = os.path.join(folder, f"{key}.urdf")
        with open(path, "w", encoding="utf-8") as f:
            f.write(robot_to_urdf(robot, name=key))
        out.append(path)
    return out
