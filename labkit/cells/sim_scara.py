"""A pure-kinematic simulated parallel SCARA with the robot protocol of :mod:`labkit.cells.pickplace`.

It speaks the verbs of ``labkit.hardware.load_robot("parallel_scara")``'s SCARA with the same
arguments (``move_to(x, y)``, ``move_joints(q)``, ``pick``/``place(x=None, y=None)`` for the magnet,
``home()``, ``release()``; ``q``, ``position``, ``model``), so pick-and-place and the sorting cell
run on either without an adapter. It can carry the imperfections that [ParallelScara]'s correction
(eq 5, Fig 10) compensates: a constant motor-angle offset (assembly error), gear backlash (the
output lags by half the backlash, against the last direction of motion) and a TCP offset. Given a
:class:`~labkit.vision.scene.Scene`, it moves the TCP marker and carries the parts under the magnet.
"""

import numpy as np

from labkit.errors import HardwareError, InputError
from labkit.printing import rounded
from labkit.robots import ParallelScara

__all__ = ["SimScara", "part_under"]


def part_under(parts, tcp, radius):
    """The part a magnet at ``tcp`` (x, y) m lifts: the nearest of ``parts`` whose centre is within ``radius`` m, or
    None.

    Examples
    --------
    >>> from labkit.cells.sim_scara import part_under
    >>> from labkit.vision import worktable
    >>> parts = worktable(2, seed=0).parts
    >>> part_under(parts, parts[1].position, 0.004) is parts[1], part_under(parts, (0.5, 0.5), 0.004)
    (True, None)
    """
    tcp = np.asarray(tcp, dtype=float)
    best = min(parts, key=lambda q: np.hypot(*(np.asarray(q.position) - tcp)), default=None)
    return best if best is not None and np.hypot(*(np.asarray(best.position) - tcp)) <= radius else None


class SimScara:
    """[ParallelScara]'s SCARA, simulated (metres, radians); it starts at the model's ``home_p``.

    Parameters
    ----------
    model : labkit.robots.ParallelScara, optional
        The kinematics it moves by; default ``ParallelScara()``.
    scene : Scene, optional
        Its marker follows the TCP; its parts can be picked and placed.
    joint_offset : (2,) rad
        Assembly error added to both motor angles.
    backlash : float or (2,) rad
        Total backlash of each gear train.
    tcp_offset : (2,) m
        Offset of the real TCP from where the kinematics put it (e.g. bent arm).
    pick_radius : float
        The magnet lifts a part whose centre is within this distance, m.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.cells import SimScara
    >>> robot = SimScara(backlash=np.radians(1.0))     # 1 deg of play in each gear train
    >>> robot.move_to(0.0, 0.10)
    >>> rounded(robot.position * 1e3, 2), rounded((robot.tcp - robot.position) * 1e3, 2)   # model; real - model, mm
    (array([  0., 100.]), array([ 0.  , -1.16]))
    """

    def __init__(self, model=None, scene=None, joint_offset=(0.0, 0.0), backlash=0.0, tcp_offset=(0.0, 0.0),
                 pick_radius=0.004):
        if model is None:
            model = ParallelScara()
        self.model = model
        self.scene = scene
        self.joint_offset = np.asarray(joint_offset, float).reshape(2)
        self.backlash = np.broadcast_to(np.asarray(backlash, float), (2,)).copy()
        if (self.backlash < 0).any():
            raise InputError(f"backlash must be >= 0 rad; got {backlash!r}")
        self.tcp_offset = np.asarray(tcp_offset, float).reshape(2)
        self.pick_radius = float(pick_radius)
        self.magnet = False
        self.holding = None
        self.log = []
        self._dir = np.ones(2)
        self.phi = np.asarray(model.ikine_geometric(model.home_p), float)
        self._start = self.phi.copy()
        self._update()

    def __repr__(self):
        return f"SimScara(tcp={rounded(self.tcp * 1e3, 2).tolist()} mm, magnet={'on' if self.magnet else 'off'})"

    # -- state ------------------------------------------------------------------
    @property
    def q(self):
        """Commanded motor angles (2,) rad, as :attr:`labkit.hardware.Robot.q`."""
        return np.array(self.phi, dtype=float)

    @property
    def position(self):
        """Where the kinematic model puts the TCP (2,) m, as :attr:`labkit.hardware.Robot.position`."""
        return self.commanded_tcp

    @property
    def actual_phi(self):
        """Motor output angles after assembly offset and backlash (rad)."""
        return self.phi + self.joint_offset - self._dir * self.backlash / 2

    @property
    def tcp(self):
        """Where the TCP really is (m)."""
        return self.model.fkine(self.actual_phi) + self.tcp_offset

    @property
    def commanded_tcp(self):
        """Where the kinematic model says the TCP is (m)."""
        return self.model.fkine(self.phi)

    def _update(self):
        if self.scene is not None and self.scene.marker is not None:
            self.scene.marker.position = tuple(self.tcp)
        if self.holding is not None:
            self.holding.position = tuple(self.tcp)

    # -- protocol ---------------------------------------------------------------
    def move_joints(self, phi):
        """Command motor angles ``phi`` (2,) rad; outside the motor ranges it raises
        :class:`~labkit.errors.HardwareError` and does not move.

        Examples
        --------
        >>> from labkit.cells import SimScara
        >>> SimScara().move_joints([0.0, 0.5])
        Traceback (most recent call last):
        ...
        labkit.errors.HardwareError: motor angles [0.0, 0.5] rad are outside the ranges [[0.62, 3.87], [-0.73, 2.51]]; the move was not made
        """
        phi = np.asarray(phi, float).reshape(2)
        lo, hi = self.model.qlim
        if (phi < lo - 1e-9).any() or (phi > hi + 1e-9).any():
            raise HardwareError(f"motor angles {rounded(phi, 4).tolist()} rad are outside the ranges "
                                f"{rounded(self.model.qlim.T, 3).tolist()}; the move was not made")
        d = np.sign(phi - self.phi)
        self._dir = np.where(d != 0, d, self._dir)
        self.phi = phi
        self.log.append(("move_joints", tuple(np.round(phi, 6))))
        self._update()

    def move_to(self, x, y):
        """Move the TCP to (x, y) m by eq 1's IK (which raises for an unreachable target).

        Examples
        --------
        >>> from labkit.cells import SimScara
        >>> robot = SimScara()
        >>> robot.move_to(0.02, 0.08)
        >>> robot, robot.log
        (SimScara(tcp=[20.0, 80.0] mm, magnet=off), [('move_to', (0.02, 0.08))])
        """
        phi = self.model.ikine_geometric(np.array([x, y], float))
        self.move_joints(phi)
        self.log[-1] = ("move_to", (float(x), float(y)))

    def pick(self, x=None, y=None):
        """(Move to (x, y) m and) magnet on; returns the part lifted (nearest within ``pick_radius`` of the real
        TCP), the one held, or None.

        Examples
        --------
        >>> from labkit.cells import SimScara
        >>> from labkit.vision import worktable
        >>> scene = worktable(1, seed=0)
        >>> part = scene.parts[0]
        >>> robot = SimScara(scene=scene)
        >>> robot.pick(*part.position) is part, robot.magnet
        (True, True)
        """
        if x is not None:
            self.move_to(x, y)
        self.magnet = True
        self.log.append(("pick", ()))
        if self.scene is not None and self.holding is None:
            self.holding = part_under(self.scene.parts, self.tcp, self.pick_radius)
        return self.holding

    def place(self, x=None, y=None):
        """(Move to (x, y) m and) magnet off; returns the part dropped at the TCP, or None.

        Examples
        --------
        >>> from labkit import rounded
        >>> from labkit.cells import SimScara
        >>> from labkit.vision import worktable
        >>> scene = worktable(1, seed=0)
        >>> part = scene.parts[0]
        >>> robot = SimScara(scene=scene)
        >>> _ = robot.pick(*part.position)
        >>> robot.place(0.0, 0.12) is part, rounded(part.position, 3)
        (True, array([0.  , 0.12]))
        """
        if x is not None:
            self.move_to(x, y)
        self.magnet = False
        self.log.append(("place", ()))
        part, self.holding = self.holding, None
        return part

    def release(self):
        """What the real robot does on an error: magnet off (the part drops where it is), motors unpowered."""
        if self.magnet:
            self.place()

    def home(self):
        """Back to the paper's initial TCP position (0, 29.3 mm).

        Examples
        --------
        >>> from labkit import rounded
        >>> from labkit.cells import SimScara
        >>> robot = SimScara()
        >>> robot.move_to(0.03, 0.12)
        >>> robot.home()
        >>> rounded(robot.position * 1e3, 1), robot.log[-1]     # mm
        (array([ 0. , 29.3]), ('home', ()))
        """
        self.move_to(*self.model.home_p)
        self.log[-1] = ("home", ())

    def joint_path(self, since=0, step=np.deg2rad(1.5), pause=6):
        """:attr:`log`'s moves from entry ``since`` on as motor angles (N, 2) rad, for
        :meth:`labkit.viz.Viewer.animate`.

        Each move turns both motors linearly together ([ParallelScara]'s motorSync) by at most ``step`` rad
        a frame; a pick or place holds still ``pause`` frames. The last row is :attr:`q`.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.cells import SimScara
        >>> robot = SimScara()
        >>> robot.move_to(0.03, 0.10); robot.pick(); robot.home()
        >>> path = robot.joint_path()
        >>> bool(np.allclose(path[0], path[-1])), bool(np.abs(np.diff(path, axis=0)).max() <= np.deg2rad(1.5))
        (True, True)
        """
        if not (np.isfinite(step) and step > 0):
            raise InputError(f"step must be a positive angle in radians; got {step!r}")
        phi, first = [self._start.copy()], None
        for k, (verb, args) in enumerate(self.log):
            if k == since:
                first = len(phi) - 1
            if verb in ("move_to", "home", "move_joints"):
                goal = (np.asarray(args, float) if verb == "move_joints" else
                        np.asarray(self.model.ikine_geometric(self.model.home_p if verb == "home" else args), float))
                n = max(1, int(np.ceil(np.abs(goal - phi[-1]).max() / step)))
                phi += list(phi[-1] + np.linspace(0, 1, n + 1)[1:, None] * (goal - phi[-1]))
            else:
                phi += [phi[-1]] * int(pause)
        return np.array(phi[len(phi) - 1 if first is None else first:])
