"""The Raspberry Pi's 40-pin header: which BCM GPIO sits on which physical pin.

The runtime names pins by header position in its messages (the e-stop's
"GPIO17 (pin 11)"); :mod:`labkit.maker.wiring` draws the same map.
"""

from labkit.errors import ConfigError

__all__ = ["HEADER", "physical_pin"]

#: The 40-pin header (J8) of the Pi 4B, 3B(+), Zero 2W and 5, by physical pin 1..40: a BCM GPIO number or a
#: power/ground name (odd pins are the row nearer the board's centre, pin 1 has the square pad)
HEADER = ("3V3", "5V", 2, "5V", 3, "GND", 4, 14, "GND", 15, 17, 18, 27, "GND", 22, 23, "3V3", 24, 10, "GND",
          9, 25, 11, 8, "GND", 7, 0, 1, 5, "GND", 6, 12, 13, "GND", 19, 16, 26, 20, "GND", 21)

#: what each kind of output does when it is held high while the Pi boots (before labkit claims the pin)


def physical_pin(bcm):
    """Physical header pin (1-40) of BCM GPIO ``bcm`` (0-27).

    Parameters
    ----------
    bcm : int
        BCM GPIO number.

    Returns
    -------
    int
        The physical pin number on the 40-pin header (J8), 1-40.

    Raises
    ------
    ConfigError
        For anything that is not a GPIO on the header (BCM 28 and up, a power pin name, a non-integer).

    Examples
    --------
    >>> from labkit.hardware.header import physical_pin
    >>> physical_pin(17), physical_pin(2)
    (11, 3)
    >>> physical_pin("GND")
    Traceback (most recent call last):
    ...
    labkit.errors.ConfigError: 'GND' is not a GPIO on the 40-pin header; allowed: BCM numbers 0..27 (5V, 3V3 and GND pins carry power and cannot be driven)
    """
    if isinstance(bcm, bool) or not isinstance(bcm, int) or bcm not in HEADER:
        raise ConfigError(f"{bcm!r} is not a GPIO on the 40-pin header; allowed: BCM numbers 0..27 "
                          "(5V, 3V3 and GND pins carry power and cannot be driven)")
    return HEADER.index(bcm) + 1
