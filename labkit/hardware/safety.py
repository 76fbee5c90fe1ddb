"""Safety: release everything on any exception, at interpreter exit, and on an e-stop.

Everything that can hold current (a driver's coils, a magnet, a servo) has a
``release()`` method. :class:`Safety` keeps a list of such devices and calls
``release()`` on each, never letting one failure stop the others. It is

- a context manager (``with robot:`` releases on exit, on any exception, on
  KeyboardInterrupt), and
- registered with :mod:`atexit` (weakly) so a script that forgets still leaves
  coils and magnet off when Python exits. ``install_sigterm()`` makes SIGTERM
  (``kill``, systemd stop) take the same path.

The e-stop is a normally-open button from a GPIO pin to GND (internal
pull-up): pressed reads low. The move executor polls it before every step.
"""

import atexit
import signal
import weakref

from labkit.hardware.motion import EStopError

__all__ = ["Safety", "EStopError", "release_all", "install_sigterm"]

_LIVE = weakref.WeakSet()


class Safety:
    """Releases a set of devices; context manager; registered for interpreter exit."""

    def __init__(self, devices=()):
        self.devices = list(devices)
        self.errors = []
        _LIVE.add(self)

    def add(self, device):
        """Track one more device with a ``release()`` method."""
        self.devices.append(device)
        return device

    def release(self):
        """Call ``release()`` on every device; failures are collected in ``errors``, not raised."""
        for dev in self.devices:
            try:
                dev.release()
            except Exception as exc:  # noqa: BLE001 - keep releasing the others
                self.errors.append((dev, exc))

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.release()
        return False


def release_all():
    """Release every live :class:`Safety` (what the atexit hook runs)."""
    for s in list(_LIVE):
        s.release()


atexit.register(release_all)


def install_sigterm():
    """Turn SIGTERM into KeyboardInterrupt so ``with`` blocks and atexit release the hardware."""
    def _handler(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")
    try:
        signal.signal(signal.SIGTERM, _handler)
    except ValueError:  # not the main thread
        pass
