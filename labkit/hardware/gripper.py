"""Grippers: an electromagnet ([ParallelScara]'s magOn/magOff) and a hobby-servo claw (PWM).

Both share one small interface: ``grip()``, ``ungrip()``, ``release()`` (the
safe state: magnet off, servo pulses stopped) and ``state``.
"""

from labkit.errors import ConfigError

__all__ = ["Electromagnet", "ServoClaw"]


class Electromagnet:
    """An electromagnet switched by one output (through a transistor/MOSFET module).

    ``grip()`` is [ParallelScara]'s magOn, ``ungrip()`` its magOff (§3, Fig A.1).

    Parameters
    ----------
    device : gpiozero.DigitalOutputDevice
        The output that switches the magnet's driver (high = magnet on).

    Examples
    --------
    >>> from labkit.hardware import Electromagnet, FakeClock, PinBank, make_factory
    >>> bank = PinBank(make_factory("mock", FakeClock()))
    >>> magnet = Electromagnet(bank.output(26))
    >>> magnet.grip(); magnet.state, magnet.energised
    ('on', True)
    >>> magnet.release(); magnet.state
    'off'
    >>> bank.timeline.pulse_count(26)       # one on/off pulse on GPIO 26
    1
    """

    kind = "magnet"

    def __init__(self, device):
        self.device = device

    def grip(self):
        """Magnet on (magOn)."""
        self.device.on()

    def ungrip(self):
        """Magnet off (magOff)."""
        self.device.off()

    def release(self):
        """Safe state: magnet off."""
        self.device.off()

    @property
    def state(self):
        """"on" or "off"."""
        return "on" if self.device.value else "off"

    @property
    def energised(self):
        """True while the magnet is switched on."""
        return bool(self.device.value)


class ServoClaw:
    """A hobby-servo claw on a PWM pin (50 Hz frames, 0.5-2.5 ms pulses by default).

    Parameters
    ----------
    servo : gpiozero.AngularServo
        Built with ``min_angle=0, max_angle=180`` and the pulse range of the servo.
    open_deg, closed_deg : float
        Servo angles of the open and the closed claw, degrees (0..180, else ConfigError).

    Examples
    --------
    >>> from labkit.hardware import FakeClock, PinBank, ServoClaw, make_factory
    >>> bank = PinBank(make_factory("mock", FakeClock()))
    >>> servo = bank.servo(12, min_angle=0, max_angle=180, min_pulse_width=0.5e-3, max_pulse_width=2.5e-3)
    >>> claw = ServoClaw(servo, open_deg=60, closed_deg=0)
    >>> claw.ungrip(); claw.state, round(servo.angle, 1)
    ('open', 60.0)
    >>> claw.grip(); claw.state, claw.energised
    ('closed', True)
    >>> claw.release(); claw.state, claw.energised      # no more pulses: the servo goes limp
    ('released', False)
    """

    kind = "servo"

    def __init__(self, servo, open_deg=60.0, closed_deg=0.0):
        for name, v in (("open_deg", open_deg), ("closed_deg", closed_deg)):
            if not 0 <= v <= 180:
                raise ConfigError(f"gripper {name} = {v} must be a servo angle in 0..180 deg")
        self.servo, self.open_deg, self.closed_deg = servo, float(open_deg), float(closed_deg)
        self._state = "released"

    def grip(self):
        """Close the claw."""
        self.servo.angle = self.closed_deg
        self._state = "closed"

    def ungrip(self):
        """Open the claw."""
        self.servo.angle = self.open_deg
        self._state = "open"

    def release(self):
        """Safe state: stop the PWM pulses (the servo goes limp)."""
        self.servo.detach()
        self._state = "released"

    @property
    def state(self):
        """"open", "closed" or "released"."""
        return self._state

    @property
    def energised(self):
        """True while the servo receives pulses (not detached)."""
        return self.servo.value is not None
