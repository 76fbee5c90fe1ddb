"""Stepper drivers: A4988 (STEP/DIR/EN/MS1-MS3) and ULN2003 (four coils, 28BYJ-48).

A driver turns "one step in direction d" into pin changes. It knows nothing
about angles or limits (that is :class:`~labkit.hardware.stepper.Stepper`);
the move executor calls ``set_direction`` once per move, then ``step_start`` /
``step_end`` per step, and ``release`` when anything goes wrong.

Timing margins (A4988 datasheet, Allegro): STEP high and low at least 1 us,
DIR set-up 200 ns before the STEP rising edge, 1 ms wake-up after ENABLE.
labkit holds STEP high for ``pulse_width_s`` (default 2 us) and waits
``dir_setup_s`` (default 1 us) after a DIR change; both are deadlines on the
robot's clock, so the fake clock records them exactly.
"""

from labkit.errors import ConfigError, HardwareError
from labkit.hardware.timeline import FULL_STEP, HALF_STEP

__all__ = ["MICROSTEP_TABLE", "microstep_pins", "microsteps_from_pins", "A4988", "ULN2003"]

#: [DesktopArm] Table 1 (A4988 MS1, MS2, MS3 levels -> microstep resolution):
#: steps per full step -> (MS1, MS2, MS3)
MICROSTEP_TABLE = {
    1: (0, 0, 0),    # full step
    2: (1, 0, 0),    # half step
    4: (0, 1, 0),    # quarter step
    8: (1, 1, 0),    # eighth step
    16: (1, 1, 1),   # sixteenth step
}
_FROM_PINS = {v: k for k, v in MICROSTEP_TABLE.items()}


def microstep_pins(microsteps):
    """(MS1, MS2, MS3) levels, 0 or 1, for 1, 2, 4, 8 or 16 microsteps per full step ([DesktopArm] Table 1).

    Parameters
    ----------
    microsteps : int
        The resolution; the A4988 has no other (no 1/3 or 1/32).

    Returns
    -------
    tuple of 3 int

    Examples
    --------
    >>> from labkit.hardware import microstep_pins
    >>> microstep_pins(16), microstep_pins(4)          # [DesktopArm] ties all three high
    ((1, 1, 1), (0, 1, 0))
    """
    try:
        return MICROSTEP_TABLE[int(microsteps)]
    except (KeyError, TypeError, ValueError):
        raise ConfigError(f"microsteps = {microsteps!r} is not an A4988 mode; allowed: 1, 2, 4, 8, 16 "
                          "([DesktopArm] Table 1)") from None


def microsteps_from_pins(ms1, ms2, ms3):
    """The microstep resolution of MS1-MS3 levels (truthy = high): :func:`microstep_pins`' inverse.

    Combinations Table 1 does not list (L L H, H L H, L H H) raise :class:`~labkit.errors.ConfigError`.

    Parameters
    ----------
    ms1, ms2, ms3 : int or bool
        The pins' levels.

    Returns
    -------
    int

    Examples
    --------
    >>> from labkit.hardware import microstep_pins, microsteps_from_pins
    >>> all(microsteps_from_pins(*microstep_pins(m)) == m for m in (1, 2, 4, 8, 16))
    True
    """
    key = (int(bool(ms1)), int(bool(ms2)), int(bool(ms3)))
    if key not in _FROM_PINS:
        raise ConfigError(f"MS1-MS3 = {key} is not a valid A4988 combination; valid: "
                          + ", ".join(f"{v}->1/{k}" for k, v in MICROSTEP_TABLE.items()))
    return _FROM_PINS[key]


class A4988:
    """One A4988 carrier: STEP and DIR pins, optional (shareable) ENABLE and MS1-MS3 (timings as the module docstring).

    Parameters
    ----------
    step, dir : gpiozero.DigitalOutputDevice
        STEP (one microstep per rising edge) and DIR (high = positive direction).
    enable : DigitalOutputDevice, optional
        The active-low ENABLE pin; several drivers may share it.
    ms : sequence of 3 DigitalOutputDevice, optional
        MS1-MS3; None when hard-wired ([DesktopArm] ties all three high: 1/16), ``microsteps`` then
        states the wiring.
    microsteps : int
        1, 2, 4, 8 or 16.
    clock : clock
        See :mod:`labkit.hardware.clock`.
    pulse_width_s, dir_setup_s, wake_s : float, optional
        STEP high time (default 2 us, >= 1 us), wait after a DIR change (1 us, >= 200 ns) and after
        ENABLE goes low (1 ms), s.

    Examples
    --------
    Three microsteps on the mock pins, read back from the timeline:

    >>> import numpy as np
    >>> from labkit.hardware import A4988, FakeClock, PinBank, make_factory
    >>> clock = FakeClock()
    >>> bank = PinBank(make_factory("mock", clock))
    >>> drv = A4988(bank.output(17), bank.output(27), enable=bank.output(22, initial=True), clock=clock)
    >>> drv.enable(); drv.set_direction(+1)
    >>> for _ in range(3):
    ...     drv.step_start(); clock.sleep(drv.pulse_width_s); drv.step_end(); clock.sleep(1e-3)
    >>> bank.timeline.net_steps(17, 27), np.round(bank.timeline.pulse_widths(17) * 1e6, 3)   # steps, us
    (3, array([2., 2., 2.]))
    >>> drv.release(); drv.energised
    False
    """

    kind = "a4988"

    def __init__(self, step, dir, enable=None, ms=None, microsteps=16, clock=None,
                 pulse_width_s=2e-6, dir_setup_s=1e-6, wake_s=1e-3):
        if pulse_width_s < 1e-6:
            raise ConfigError(f"pulse_width_s = {pulse_width_s} s is below the A4988's 1 us minimum STEP pulse")
        if dir_setup_s < 2e-7:
            raise ConfigError(f"dir_setup_s = {dir_setup_s} s is below the A4988's 200 ns DIR set-up time")
        if ms is not None and len(ms) != 3:
            raise ConfigError(f"an A4988 has three MS pins (MS1, MS2, MS3); got {len(ms)}")
        self.step_dev, self.dir_dev, self.enable_dev, self.ms = step, dir, enable, ms
        self.clock = clock
        self.pulse_width_s, self.dir_setup_s, self.wake_s = pulse_width_s, dir_setup_s, wake_s
        self.direction = None
        self.enabled = enable is None
        self.set_microsteps(microsteps)

    @property
    def pins(self):
        """``{role: pin name}`` of the pins this driver drives ("step", "dir", "enable" -> "GPIO17", ...)."""
        out = {"step": self.step_dev.pin.info.name, "dir": self.dir_dev.pin.info.name}
        if self.enable_dev is not None:
            out["enable"] = self.enable_dev.pin.info.name
        return out

    def set_microsteps(self, microsteps):
        """Set MS1-MS3 for ``microsteps`` (or check it against hard-wired pins)."""
        levels = microstep_pins(microsteps)
        if self.ms is not None:
            for dev, lv in zip(self.ms, levels):
                dev.value = lv
        self.microsteps = int(microsteps)

    def read_microsteps(self):
        """Microsteps the MS pins currently select (raises on an invalid combination)."""
        if self.ms is None:
            return self.microsteps
        return microsteps_from_pins(*(dev.value for dev in self.ms))

    def enable(self):
        """Energise the coils (ENABLE low) and wait the wake-up time."""
        if self.enable_dev is not None and not self.enabled:
            self.enable_dev.off()
            self.clock.sleep_until(self.clock.now() + self.wake_s)
        self.enabled = True

    def set_direction(self, d):
        """DIR high for ``d > 0``, low for ``d < 0``; waits the set-up time after a change."""
        want = d > 0
        if self.direction is not want:
            self.dir_dev.value = want
            self.direction = want
            self.clock.sleep_until(self.clock.now() + self.dir_setup_s)

    def step_start(self):
        """STEP rising edge: the driver takes one microstep."""
        self.step_dev.on()

    def step_end(self):
        """STEP falling edge (call no earlier than ``pulse_width_s`` after ``step_start``)."""
        self.step_dev.off()

    def release(self):
        """STEP low and, where an ENABLE pin is wired, disable the driver (coils unpowered)."""
        self.step_dev.off()
        if self.enable_dev is not None:
            self.enable_dev.on()
            self.enabled = False

    @property
    def energised(self):
        """True while the coils may carry current (ENABLE low or not wired)."""
        return self.enable_dev is None or not self.enable_dev.value


class ULN2003:
    """A ULN2003 board driving a 28BYJ-48's four coils (IN1..IN4).

    Switching phases turns the new coil on before the old one off, so a full-step transition passes
    through three coils on (never another valid phase) and a half-step is a single pin change.

    Parameters
    ----------
    coils : sequence of 4 DigitalOutputDevice
        IN1, IN2, IN3, IN4.
    mode : {"half", "full"}
        [ParallelScara]'s 8-phase half-step sequence (stepCount = 8), or two-phase-on full steps
        (more torque, half the resolution).
    clock : clock, optional
        The robot's clock; :meth:`enable` stamps ``last_step_t`` on it, so a move's first step keeps
        one step interval.

    Examples
    --------
    Two half-steps on the mock, decoded from the coil timeline:

    >>> from labkit.hardware import ULN2003, FakeClock, PinBank, make_factory
    >>> clock = FakeClock()
    >>> bank = PinBank(make_factory("mock", clock))
    >>> uln = ULN2003([bank.output(p) for p in (5, 6, 13, 19)], mode="half", clock=clock)
    >>> uln.enable(); uln.set_direction(+1)
    >>> for _ in range(2):
    ...     clock.sleep(2e-3); uln.step_start()
    >>> uln.phase, [c.value for c in uln.coils]           # phase 2 of HALF_STEP: IN2 only
    (2, [0, 1, 0, 0])
    >>> t, s = bank.timeline.coil_steps([5, 6, 13, 19], mode="half")
    >>> t.tolist(), s.tolist()
    ([0.002, 0.004], [1, 1])
    """

    kind = "uln2003"

    def __init__(self, coils, mode="half", clock=None):
        if len(coils) != 4:
            raise ConfigError(f"a ULN2003/28BYJ-48 needs four coil pins IN1..IN4; got {len(coils)}")
        if mode not in ("half", "full"):
            raise ConfigError(f"mode = {mode!r}; allowed: 'half' (8 phases, [ParallelScara]) or 'full' (4 phases)")
        self.coils, self.mode, self.clock = list(coils), mode, clock
        self.sequence = HALF_STEP if mode == "half" else FULL_STEP
        self.microsteps = 2 if mode == "half" else 1
        self.phase = 0
        self.direction = 1
        self.pulse_width_s = 0.0
        self.enabled = False

    @property
    def pins(self):
        """``{role: pin name}`` of the four coil pins ("in1".."in4" -> "GPIO5", ...)."""
        return {f"in{i + 1}": c.pin.info.name for i, c in enumerate(self.coils)}

    def _apply(self, pattern):
        for c, lv in zip(self.coils, pattern):  # on first ...
            if lv:
                c.on()
        for c, lv in zip(self.coils, pattern):  # ... then off
            if not lv:
                c.off()

    def enable(self):
        """Energise the current phase (holding torque); the next step waits one step interval."""
        if not self.enabled:
            self._apply(self.sequence[self.phase])
            if self.clock is not None:
                self.last_step_t = self.clock.now()
        self.enabled = True

    def set_direction(self, d):
        """Step forward through the phase sequence for ``d > 0``, backward otherwise (no pin changes)."""
        self.direction = 1 if d > 0 else -1

    def step_start(self):
        """Advance one phase in the current direction."""
        if not self.enabled:
            raise HardwareError("ULN2003 stepped while released; call enable() first")
        self.phase = (self.phase + self.direction) % len(self.sequence)
        self._apply(self.sequence[self.phase])

    def step_end(self):
        """Nothing to do: a coil driver has no pulse to end (kept for the executor's interface)."""

    def release(self):
        """All four coils off (the 28BYJ-48 gets warm if left energised)."""
        for c in self.coils:
            c.off()
        self.enabled = False

    @property
    def energised(self):
        """True while any of the four coils is on."""
        return any(c.value for c in self.coils)
