"""A stepper joint: steps <-> angle, position tracking, soft limits.

Steps per radian of the joint ([DesktopArm] §3.2 for the arm, [ParallelScara] §3 motorSync
for the SCARA)::

    steps_per_rad = steps_per_rev * microsteps * gear_ratio / (2 pi)

with ``steps_per_rev`` full steps of the motor (200 for a 1.8 deg NEMA-17, 32
for a 28BYJ-48), ``microsteps`` per full step (A4988 Table 1 of [DesktopArm]; 2 for
half-step drive of a 28BYJ-48, giving [ParallelScara]'s st_rev = 64 half-steps per motor
revolution) and ``gear_ratio`` motor turns per joint turn ([DesktopArm]: nominal
5.18 and 19, measured 11:57 and 187:3591; [ParallelScara]: 64). A per-joint
``steps_per_deg`` calibration overrides the product: [DesktopArm] states "step
parameter 1024 <-> 18 deg", which does not follow from its own numbers
(1.8 deg, 1/16, 5.18 give 828.8 steps for 18 deg; with 19, 3040), so a real
arm is calibrated by measurement.
"""

import math
from fractions import Fraction

import numpy as np

from labkit.errors import ConfigError, JointLimitError

__all__ = ["parse_ratio", "steps_per_rad", "Stepper"]


def parse_ratio(spec):
    """Gear reduction, motor turns per output turn: ``5.18``, ``"1:5.18"``, ``"11:57"`` (57/11) or an (output,
    motor) pair.

    [DesktopArm] writes ratios as output:motor, e.g. "1:19", measured "187:3591".

    Parameters
    ----------
    spec : float, str or (output, motor) pair
        The reduction; it must be positive and finite.

    Returns
    -------
    float

    Examples
    --------
    >>> from labkit.hardware import parse_ratio
    >>> parse_ratio("1:19"), round(parse_ratio("11:57"), 4), parse_ratio((1, 64))
    (19.0, 5.1818, 64.0)
    >>> parse_ratio("0:5")
    Traceback (most recent call last):
    ...
    labkit.errors.ConfigError: gear_ratio = '0:5': write a number (5.18) or output:motor ('11:57')
    """
    if isinstance(spec, str):
        parts = spec.replace(" ", "").split(":")
        try:
            if len(parts) == 1:
                value = float(parts[0])
            elif len(parts) == 2:
                value = float(Fraction(parts[1]) / Fraction(parts[0]))
            else:
                raise ValueError
        except (ValueError, ZeroDivisionError):
            raise ConfigError(f"gear_ratio = {spec!r}: write a number (5.18) or output:motor ('11:57')") from None
    elif isinstance(spec, (list, tuple)) and len(spec) == 2:
        return parse_ratio(f"{spec[0]}:{spec[1]}")
    else:
        try:
            value = float(spec)
        except (TypeError, ValueError):
            raise ConfigError(f"gear_ratio = {spec!r}: write a number (5.18) or output:motor ('11:57')") from None
    if not (math.isfinite(value) and value > 0):
        raise ConfigError(f"gear_ratio = {spec!r} must be positive and finite")
    return value


def steps_per_rad(steps_per_rev, microsteps=1, gear_ratio=1.0):
    """(Micro)steps per radian of the output shaft, the module docstring's product; ``gear_ratio`` as
    :func:`parse_ratio`.

    Examples
    --------
    [ParallelScara]'s 28BYJ-48 in half-step drive (32 x 2 x 64 = 4096 steps a turn), and
    [DesktopArm]'s base (1.8 deg, 1/16, 5.18:1) for 18 deg:

    >>> import math
    >>> from labkit.hardware import steps_per_rad
    >>> round(steps_per_rad(32, 2, 64) * 2 * math.pi), round(steps_per_rad(200, 16, "1:5.18") * math.radians(18), 1)
    (4096, 828.8)
    """
    return steps_per_rev * microsteps * parse_ratio(gear_ratio) / (2 * math.pi)


class Stepper:
    """One joint driven by a stepper motor through a driver (rad; steps as the module docstring says).

    Parameters
    ----------
    driver : A4988 or ULN2003
        Takes the steps; its ``microsteps`` enters the steps per radian.
    steps_per_rev : int
        Full steps per motor revolution.
    gear_ratio : float or str
        Motor turns per joint turn (:func:`parse_ratio`).
    steps_per_deg : float, optional
        Calibrated (micro)steps per joint degree; overrides the product.
    limits : (float, float)
        Soft limits of the joint angle, low < high.
    position : float
        The joint angle at start-up, inside the limits (the robot starts at home).
    invert : bool
        Positive steps turn the joint negative (the motor's wiring).
    name : str
        Joint name, in messages and move plans.

    Examples
    --------
    [DesktopArm]'s base joint on mock pins, moved 10 deg:

    >>> import math
    >>> from labkit.hardware import A4988, FakeClock, PinBank, Stepper, execute, make_factory, plan_move
    >>> clock = FakeClock()
    >>> bank = PinBank(make_factory("mock", clock))
    >>> base = Stepper(A4988(bank.output(17), bank.output(27), clock=clock), steps_per_rev=200,
    ...                gear_ratio="1:5.18", limits=(-math.radians(135), math.radians(135)), name="base")
    >>> base
    Stepper('base', a4988, 46.0444 steps/deg, at 0.000 deg)
    >>> _ = execute(plan_move([base], [base.steps_to(math.radians(10))], rate_hz=2000), clock)
    >>> bank.timeline.net_steps(17, 27), round(math.degrees(base.angle), 3)   # 460 steps = 9.990 deg
    (460, 9.99)
    >>> base.steps_to(math.radians(140))
    Traceback (most recent call last):
    ...
    labkit.errors.JointLimitError: base: 140.000 deg is outside the soft limits [-135.000, 135.000] deg; ...
    """

    def __init__(self, driver, steps_per_rev=200, gear_ratio=1.0, steps_per_deg=None,
                 limits=(-math.pi, math.pi), position=0.0, invert=False, name="joint"):
        self.driver, self.name, self.invert = driver, name, bool(invert)
        self.steps_per_rev, self.gear_ratio = int(steps_per_rev), parse_ratio(gear_ratio)
        if steps_per_deg is not None:
            if not (np.isfinite(steps_per_deg) and steps_per_deg > 0):
                raise ConfigError(f"{name}: steps_per_deg = {steps_per_deg!r} must be positive")
            self.steps_per_rad = float(steps_per_deg) * 180.0 / math.pi
        else:
            self.steps_per_rad = steps_per_rad(self.steps_per_rev, driver.microsteps, self.gear_ratio)
        lo, hi = (float(v) for v in limits)
        if not lo < hi:
            raise ConfigError(f"{name}: limits ({lo}, {hi}) rad must satisfy low < high")
        self.limits = (lo, hi)
        self.home_steps = self.angle_to_steps(position)
        self.check(position)
        self.position_steps = self.home_steps

    def __repr__(self):
        return (f"Stepper({self.name!r}, {self.driver.kind}, {self.steps_per_rad * math.pi / 180:.4f} steps/deg, "
                f"at {math.degrees(self.angle):.3f} deg)")

    def angle_to_steps(self, angle):
        """Absolute step count for a joint angle (rad), rounded to the nearest step."""
        return int(np.round(float(angle) * self.steps_per_rad))

    def steps_to_angle(self, steps):
        """Joint angle (rad) for an absolute step count."""
        return steps / self.steps_per_rad

    @property
    def angle(self):
        """Current joint angle (rad) from the tracked step count."""
        return self.steps_to_angle(self.position_steps)

    @property
    def resolution(self):
        """Joint angle of one (micro)step, radians."""
        return 1.0 / self.steps_per_rad

    def check(self, angle):
        """Raise :class:`JointLimitError` if ``angle`` (rad) is outside the soft limits."""
        lo, hi = self.limits
        if not (lo - 1e-9 <= angle <= hi + 1e-9):
            raise JointLimitError(
                f"{self.name}: {math.degrees(angle):.3f} deg is outside the soft limits "
                f"[{math.degrees(lo):.3f}, {math.degrees(hi):.3f}] deg; no step was sent",
                value=angle, qlim=self.limits)

    def steps_to(self, angle):
        """Signed steps from the current position to ``angle`` (rad), after the limit check."""
        self.check(angle)
        return self.angle_to_steps(angle) - self.position_steps

    def check_steps(self, delta):
        """Raise :class:`JointLimitError` if moving ``delta`` steps would leave the limits."""
        self.check(self.steps_to_angle(self.position_steps + int(delta)))

    def advance(self, s):
        """Book one executed step ``s`` (+1/-1) in the position count."""
        self.position_steps += s
