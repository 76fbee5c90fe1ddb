"""Safe states: what every output is driven to when a program stops, and the pulls that hold it afterwards.

Everything that can hold current (a driver's coils, a magnet, a servo) has a
``release()`` method that drives its pins to the safe levels of
:data:`~labkit.hardware.failsafe.SAFE_LEVELS`: A4988 ENABLE high (disabled) and STEP low, DIR held;
ULN2003 IN1-IN4 low (coils off); magnet off; servo pulses stopped (line low).
:class:`Safety` keeps a robot's devices and releases them

- when a move raises (e-stop, KeyboardInterrupt, a pin error: ``Robot.run``),
- on ``Robot.close()`` and ``with robot:``, which then *park* the pins: they
  stay outputs at the safe levels (:func:`labkit.hardware.pins.park`) instead
  of gpiozero's floating inputs,
- at interpreter exit (:mod:`atexit`: every robot still open is closed), and
- on SIGTERM and SIGHUP: :func:`guard_signals` (called by ``load_robot`` in
  the main thread) installs a handler that releases every open robot at once,
  then chains the handler that was there before (a Python callable is called;
  the default action becomes ``SystemExit(128 + signal)``, so ``with`` blocks,
  ``finally`` and the exit hook still run and the exit status is the shell's
  128 + N). A signal set to SIG_IGN (``nohup``) stays ignored. When the last
  robot closes, the previous handlers come back.

After the process ends the kernel frees the GPIO lines. Raspberry Pi OS's
kernel keeps a released output driven at its last level, on every model
(``persist_gpio_outputs``, on by default: raspberrypi/linux PRs 6117 and
6150), unless config.txt has ``dtparam=strict_gpiod``, which returns released
lines to inputs. Without it, the safe levels stay after a clean exit, but the
*last* levels stay after SIGKILL or a crash (drivers enabled, a coil or the
magnet on); with it, every released line is an input, where only a pull
resistor decides, as at boot before labkit runs. :mod:`labkit.hardware.failsafe` lists those
resistors (:func:`~labkit.hardware.failsafe.required_pulls`) and the
config.txt lines; :func:`drive_safe` drives a robot's outputs to the safe
levels from a fresh process (e.g. a systemd ``ExecStopPost=`` after a crash).

The software e-stop (:mod:`labkit.hardware.estop`) releases the same way; it
is a watched input, not a safety function.
"""

import atexit
import contextlib
import signal
import threading
import weakref

# these lived here before labkit.hardware.failsafe; they stay importable from this module
from labkit.hardware.failsafe import (SAFE_LEVELS, Pull, SafeLevel, pin_kinds, required_pulls,  # noqa: F401
                                      safe_levels, wiring_requirements)
from labkit.hardware.motion import EStopError
from labkit.hardware.pins import PinBank, make_factory

__all__ = ["Safety", "EStopError", "release_all", "install_sigterm", "guard_signals", "unguard_signals",
           "GUARDED_SIGNALS", "signals_deferred", "drive_safe"]

#: the signals whose arrival releases every open robot (SIGINT already raises KeyboardInterrupt)
GUARDED_SIGNALS = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n))

# -- releasing ------------------------------------------------------------------------------------

_LIVE = weakref.WeakSet()   # plain Safety objects (context managers), released at exit
_OPEN = []                  # robots' Safety objects with an on_exit (strong: an open robot lives until closed)
_HOOKED = False


def _hook_exit():
    """Register :func:`release_all` once, after gpiozero's own exit hook (atexit runs last-in first-out)."""
    global _HOOKED
    if not _HOOKED:
        import gpiozero  # noqa: F401 - lazy: its atexit hook is registered on import; ours must come later
        atexit.register(release_all)
        _HOOKED = True


class Safety:
    """Releases a set of devices; context manager; registered for interpreter exit.

    Parameters
    ----------
    devices : iterable
        Objects with a ``release()`` method.
    on_exit : callable, optional
        What interpreter exit calls instead of :meth:`release` (a robot passes its ``close``, which also
        parks the pins). A Safety with ``on_exit`` is kept alive until :meth:`detach`.

    Attributes
    ----------
    errors : list of (device, exception)
        Failures of ``release()`` calls (never raised: one failing device must not keep the others on).
    tripped : str or None
        The name of the signal that released the devices during the current move (``Robot.run`` clears it).

    Examples
    --------
    Leaving the ``with`` block, normally or by an exception, releases every device:

    >>> from labkit.hardware import Electromagnet, FakeClock, PinBank, Safety, make_factory
    >>> bank = PinBank(make_factory("mock", FakeClock()))
    >>> magnet = Electromagnet(bank.output(26))
    >>> try:
    ...     with Safety([magnet]):
    ...         magnet.grip()
    ...         raise KeyboardInterrupt      # Ctrl-C in the middle of a pick
    ... except KeyboardInterrupt:
    ...     pass
    >>> magnet.state
    'off'
    """

    def __init__(self, devices=(), on_exit=None):
        self.devices = list(devices)
        self.errors = []
        self.on_exit = on_exit
        self.tripped = None
        if on_exit is None:
            _LIVE.add(self)
        else:
            _OPEN.append(self)
        _hook_exit()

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

    def trip(self, reason):
        """Release everything now and remember ``reason`` (a signal name) for the move in progress."""
        self.tripped = reason
        self.release()

    def detach(self):
        """Stop tracking (the robot closed): exit and signals no longer touch these devices."""
        if self in _OPEN:
            _OPEN.remove(self)
        _LIVE.discard(self)

    def exit(self):
        """What interpreter exit does: ``on_exit()`` (a robot's close) or :meth:`release`."""
        try:
            (self.on_exit or self.release)()
        except Exception as exc:  # noqa: BLE001
            self.errors.append((None, exc))
            self.release()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.release()
        return False


def release_all():
    """Close every open robot and release every other live :class:`Safety` (what the atexit hook runs).

    Failures are collected in each Safety's ``errors``; nothing is raised.

    Examples
    --------
    >>> from labkit.hardware import Electromagnet, FakeClock, PinBank, Safety, make_factory, release_all
    >>> bank = PinBank(make_factory("mock", FakeClock()))
    >>> magnet = Electromagnet(bank.output(26))
    >>> guard = Safety([magnet])
    >>> magnet.grip(); magnet.state
    'on'
    >>> release_all(); magnet.state         # as at interpreter exit
    'off'
    """
    for s in _OPEN[::-1]:          # a copy: closing removes each from _OPEN
        s.exit()
    for s in list(_LIVE):
        s.release()


# -- signals --------------------------------------------------------------------------------------

_PREVIOUS = {}   # signum -> the handler that was installed before ours
_GUARDS = 0      # how many robots asked for the guard
_DEFER = 0       # > 0 while a robot is closing: a signal's chained handler waits until the pins are parked
_PENDING = []    # (signum, frame, previous handler) deferred meanwhile


def _chain(signum, frame, prev):
    if callable(prev):
        return prev(signum, frame)
    raise SystemExit(128 + signum)   # the default action (terminate), through Python's clean-up


def _on_signal(signum, frame):
    name = signal.Signals(signum).name
    for s in list(_OPEN):          # first the hardware, before anything else can run
        s.trip(name)
    for s in list(_LIVE):
        s.release()
    prev = _PREVIOUS.get(signum)
    if _DEFER:
        _PENDING.append((signum, frame, prev))
        return None
    return _chain(signum, frame, prev)


@contextlib.contextmanager
def signals_deferred():
    """Within this block a guarded signal releases the hardware at once but its chained handler (or the
    exit it stands for) runs only at the end: ``Robot.close()`` parks every pin before a SIGTERM can end
    the program half-way (which would leave the rest to gpiozero's floating close)."""
    global _DEFER
    _DEFER += 1
    try:
        yield
    finally:
        _DEFER -= 1
        if not _DEFER and _PENDING:
            signum, frame, prev = _PENDING[0]
            _PENDING.clear()
            _chain(signum, frame, prev)


def guard_signals():
    """Install the SIGTERM/SIGHUP handler (once per process; counted per robot). Returns True if installed.

    Only the main thread may set signal handlers: elsewhere this returns
    False and installs nothing (the exit hook and ``close()`` still apply).
    A signal currently set to SIG_IGN is left ignored.
    """
    global _GUARDS
    if threading.current_thread() is not threading.main_thread():
        return False
    if _GUARDS == 0:
        for sig in GUARDED_SIGNALS:
            prev = signal.getsignal(sig)
            if prev == signal.SIG_IGN or prev is _on_signal:
                continue
            try:
                signal.signal(sig, _on_signal)
            except (ValueError, OSError):   # not the main interpreter
                continue
            _PREVIOUS[sig] = prev
    _GUARDS += 1
    return True


def unguard_signals():
    """Undo one :func:`guard_signals`; the last one puts the previous handlers back (if ours is still set)."""
    global _GUARDS
    if _GUARDS == 0:
        return
    _GUARDS -= 1
    if _GUARDS == 0:
        for sig, prev in list(_PREVIOUS.items()):
            try:
                if signal.getsignal(sig) is _on_signal:
                    signal.signal(sig, prev if prev is not None else signal.SIG_DFL)
            except (ValueError, OSError):
                pass
        _PREVIOUS.clear()


def install_sigterm():
    """Turn SIGTERM into KeyboardInterrupt so ``with`` blocks and atexit release the hardware.

    ``load_robot`` already guards SIGTERM and SIGHUP (:func:`guard_signals`);
    this is for a program that wants SIGTERM to behave like Ctrl-C. Installed
    before ``load_robot``, the robot's handler releases first and then calls it.
    Outside the main thread it does nothing.

    Examples
    --------
    >>> import signal
    >>> from labkit.hardware import install_sigterm
    >>> previous = signal.getsignal(signal.SIGTERM)
    >>> install_sigterm()
    >>> handler = signal.getsignal(signal.SIGTERM)
    >>> try:
    ...     handler(signal.SIGTERM, None)             # what a `kill` would run
    ... except KeyboardInterrupt as exc:
    ...     print("KeyboardInterrupt:", exc)
    KeyboardInterrupt: signal 15
    >>> _ = signal.signal(signal.SIGTERM, previous)             # put the old handler back
    """
    def _handler(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")
    try:
        signal.signal(signal.SIGTERM, _handler)
    except ValueError:  # not the main thread
        pass


# -- after a crash --------------------------------------------------------------------------------

def drive_safe(robot, backend=None, factory=None):
    """Drive every moving or gripping output of ``robot`` to its safe level from a fresh process, and keep it.

    For a systemd unit's ``ExecStopPost=`` or a shell after ``kill -9``: a
    kernel that keeps freed outputs driven (Pi 5; ``persist_gpio_outputs``)
    would otherwise leave the last levels of a crashed program (drivers
    enabled, a coil or the magnet on). Pins whose safe level is "held" (DIR,
    MS1-MS3) and inputs are not touched. The pins stay parked as outputs until
    this process ends.

    Parameters
    ----------
    robot : str, Path, dict or Robot
        As :mod:`labkit.hardware.failsafe`'s functions take it.
    backend, factory : optional
        As for ``load_robot``.

    Returns
    -------
    dict of int to int
        ``{bcm: level}`` (0 or 1) driven.

    Examples
    --------
    On the mock: the A4988 ENABLE goes high (drivers off), STEP and the servo line stay low:

    >>> from labkit.hardware import FakeClock, drive_safe, make_factory
    >>> factory = make_factory("mock", FakeClock())
    >>> drive_safe("desktop_arm", factory=factory)
    {4: 1, 12: 0, 17: 0, 22: 0, 24: 0}
    >>> factory.timeline.level_at(4)
    1.0
    """
    levels = {p: 1 if lv == "high" else 0 for p, lv in safe_levels(robot).items() if lv != "held"}
    bank = PinBank(factory if factory is not None else make_factory(backend))
    try:
        for p, lv in levels.items():
            bank.output(p, initial=bool(lv)).value = lv
    finally:
        bank.close()
    return levels
