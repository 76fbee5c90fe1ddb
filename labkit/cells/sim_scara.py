"""A pure-kinematic simulated parallel SCARA with the pick-and-place robot protocol.

It speaks the same four verbs as ``labkit.hardware``'s robot — ``move_to(x, y)``,
``pick()`` (electromagnet on), ``place()`` (magnet off), ``home()`` — plus
``move_joints(phi)`` for the visual TCP correction. It can carry the imperfections
that [ParallelScara]'s correction (eq 5, Fig 10) compensates: a constant motor-angle
offset (assembly error), gear backlash (the output lags the input by half the
backlash, against the last direction of motion) and an offset of the marker/TCP.
Given a :class:`~labkit.vision.scene.Scene`, it moves the TCP marker and carries
parts: ``pick()`` lifts the part under the magnet, ``place()`` drops it at the TCP.
"""

import numpy as np

from labkit.errors import HardwareError, InputError

__all__ = ["SimScara"]


class SimScara:
    """Simulated seed-002 SCARA (metres, radians).

    Parameters
    ----------
    model : labkit.robots.ParallelScara, optional
    scene : Scene, optional
        Its marker follows the TCP; its parts can be picked and placed.
    joint_offset : (2,) rad
        Assembly error added to both motor angles.
    backlash : float or (2,) rad
        Total backlash of each gear train.
    tcp_offset : (2,) m
        Offset of the real TCP from where the kinematics put it (e.g. bent arm).
    pick_radius : float
        The magnet lifts a part whose centre is within this distance (m).
    """

    def __init__(self, model=None, scene=None, joint_offset=(0.0, 0.0), backlash=0.0, tcp_offset=(0.0, 0.0),
                 pick_radius=0.004):
        if model is None:
            from labkit.robots import ParallelScara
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
        self.phi = np.asarray(model.ikine(model.home), float)
        self._update()

    def __repr__(self):
        return f"SimScara(tcp={np.round(self.tcp * 1e3, 2).tolist()} mm, magnet={'on' if self.magnet else 'off'})"

    # -- state ------------------------------------------------------------------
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
        """Command motor angles ``phi`` (2,) rad (checked against the motor ranges)."""
        phi = np.asarray(phi, float).reshape(2)
        lo, hi = self.model.qlim
        if (phi < lo - 1e-9).any() or (phi > hi + 1e-9).any():
            raise HardwareError(f"motor angles {np.round(phi, 4).tolist()} rad are outside the ranges "
                                f"{np.round(self.model.qlim.T, 3).tolist()}; the move was not made")
        d = np.sign(phi - self.phi)
        self._dir = np.where(d != 0, d, self._dir)
        self.phi = phi
        self.log.append(("move_joints", tuple(np.round(phi, 6))))
        self._update()

    def move_to(self, x, y):
        """Move the TCP to (x, y) m by inverse kinematics ([ParallelScara] eq 1); raises if unreachable."""
        phi = self.model.ikine(np.array([x, y], float))
        self.move_joints(phi)
        self.log[-1] = ("move_to", (float(x), float(y)))

    def pick(self):
        """Electromagnet on; lifts the scene's part under the TCP, if any. Returns the part or None."""
        self.magnet = True
        self.log.append(("pick", ()))
        if self.scene is not None and self.holding is None:
            tcp = self.tcp
            best = min(self.scene.parts, key=lambda p: np.hypot(*(np.asarray(p.position) - tcp)), default=None)
            if best is not None and np.hypot(*(np.asarray(best.position) - tcp)) <= self.pick_radius:
                self.holding = best
        return self.holding

    def place(self):
        """Electromagnet off; the part drops at the TCP. Returns the part or None."""
        self.magnet = False
        self.log.append(("place", ()))
        part, self.holding = self.holding, None
        return part

    def home(self):
        """Back to the paper's initial TCP position (0, 29.3 mm)."""
        self.move_to(*self.model.home)
        self.log[-1] = ("home", ())
