"""The software e-stop: the mushroom's normally-closed contact on a GPIO, watched all the time.

The input is wired GPIO -> the mushroom's second NC contact -> GND, with the
pin's internal pull-up. While the contact is closed the pin reads **low**: run.
Pressing the mushroom opens the contact, and so does a cut wire, a broken
solder joint or an unplugged connector: the pull-up takes the pin **high**:
stop. A fault in the wiring therefore reads as a press, never as "not pressed"
(which is what a normally-open contact to GND would read).

:class:`EStop` watches the input between moves too: gpiozero's edge callback
(``when_deactivated``: with a pull-up the closed contact is the "active"
state) trips it the moment the contact opens, and every move reads the level
again before its first pulse and before each step. A trip **latches**: it
calls ``on_trip`` (the robot releases drivers, coils and gripper), and every
later move is refused with :class:`~labkit.errors.EStopError` until
:meth:`EStop.reset` is called with the contact closed again. Twisting the
mushroom free therefore does not restart anything by itself.

It is still no safety function: the mushroom's other NC contact, in the motor
supply, is (it cuts the motors' power whatever the software does).

On gpiozero's mock pins the closed contact is modelled by driving the input
low when it is set up; a test presses the mushroom (or cuts the wire) with
``pin.drive_high()``.
"""

from gpiozero.pins.mock import MockFactory

from labkit.errors import EStopError
from labkit.hardware.header import physical_pin

__all__ = ["EStop"]


class EStop:
    """The e-stop input of one robot, NC contact from BCM ``pin`` to GND: watched and latching (the module docstring).

    Parameters
    ----------
    bank : PinBank
        The robot's pins; the input is ``bank.button(pin)`` (internal pull-up).
    pin : int
        BCM number (the config's ``robot.estop_pin``).
    on_trip : callable, optional
        Called once per trip with the reason, first: from the pin's callback thread when the contact
        opens while idle, or from the move that found it open.
    name : str
        The robot's name, for the messages.

    Attributes
    ----------
    device : gpiozero.DigitalInputDevice
        The input.
    latched : str or None
        Why it tripped, until :meth:`reset`.

    Examples
    --------
    On mock pins (the contact starts closed): a cut wire trips it while nothing moves, and it stays
    tripped until the wire is mended and it is reset.

    >>> from labkit.hardware import FakeClock, PinBank, make_factory
    >>> from labkit.hardware.estop import EStop
    >>> bank = PinBank(make_factory("mock", FakeClock()))
    >>> stop = EStop(bank, 26, on_trip=lambda why: print("released:", why), name="demo")
    >>> bank.factory.pin(26).drive_high()          # the wire is cut: the pull-up wins
    released: the e-stop input GPIO26 (pin 37) opened: the mushroom was pressed, or its NC wire is cut or unplugged
    >>> stop.check()
    Traceback (most recent call last):
    ...
    labkit.errors.EStopError: demo: e-stop tripped (the e-stop input GPIO26 (pin 37) opened: ...); no step was sent. ...
    >>> bank.factory.pin(26).drive_low()           # mended: still latched until reset
    >>> stop.latched is not None, stop.reset(), stop.latched
    (True, True, None)
    >>> bank.close()
    """

    def __init__(self, bank, pin, on_trip=None, name="robot"):
        self.pin, self.name, self.on_trip = int(pin), str(name), on_trip
        self.latched = None
        self.device = bank.button(self.pin)
        if isinstance(bank.factory, MockFactory):
            self.device.pin.drive_low()        # the mock's contact is closed, as wired
        self.device.when_deactivated = self._opened
        if self.is_open():
            self.trip(f"the e-stop input {self.where} reads open (high) at start-up: the mushroom is pressed, or "
                      "its NC wire is cut or unplugged")

    @property
    def where(self):
        """``"GPIO<bcm> (pin <physical>)"``: the input, as the messages name it."""
        return f"GPIO{self.pin} (pin {physical_pin(self.pin)})"

    def is_open(self):
        """True while the input reads high now: the contact is open (pressed, a cut wire, unplugged; a closed device
        too)."""
        pin = self.device.pin
        return pin is None or bool(pin.state)

    def _opened(self):
        self.trip(f"the e-stop input {self.where} opened: the mushroom was pressed, or its NC wire is cut or "
                  "unplugged")

    def trip(self, reason):
        """Latch with ``reason`` (what refusals quote) and call ``on_trip``; True if this call latched it, a second
        trip does nothing."""
        if self.latched is not None:
            return False
        self.latched = str(reason)
        if self.on_trip is not None:
            self.on_trip(self.latched)
        return True

    def poll(self):
        """True when a move must stop: latched, or the input reads open now (which trips it)."""
        if self.latched is None and self.is_open():
            self.trip(f"the e-stop input {self.where} reads open (high): the mushroom is pressed, or its NC wire "
                      "is cut or unplugged")
        return self.latched is not None

    def check(self):
        """Raise :class:`~labkit.errors.EStopError` (why it tripped, how to reset) if :meth:`poll` is True."""
        if self.poll():
            raise EStopError(f"{self.name}: e-stop tripped ({self.latched}); no step was sent. Twist the "
                             f"mushroom free (or mend the NC wire from {self.where} to GND), then reset_estop() "
                             "(key r in labkit jog)")

    def reset(self):
        """Clear the latch once the contact is closed again: True if it was tripped, False if nothing to reset.

        While the input still reads open it raises :class:`~labkit.errors.EStopError` and stays latched.
        """
        if self.is_open():
            if self.latched is None:
                self.poll()
            raise EStopError(f"{self.name}: the e-stop input {self.where} still reads open (high): the mushroom "
                             "is pressed, or its NC wire is cut or unplugged; it stays tripped")
        was, self.latched = self.latched is not None, None
        return was
