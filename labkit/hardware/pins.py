"""Pin backends: gpiozero's lgpio factory on a Pi, a recording mock everywhere else.

Which backend (:func:`choose_backend`):

1. ``LABKIT_GPIO=mock`` or ``LABKIT_GPIO=lgpio`` forces one;
2. else ``GPIOZERO_PIN_FACTORY`` is honoured (``mock`` -> labkit's recording
   mock; ``lgpio`` or another gpiozero factory name -> that factory;
   ``rpigpio`` is refused: RPi.GPIO does not work on a Pi 5);
3. else lgpio on a Raspberry Pi (``/proc/device-tree/model``), the mock off it.

The mock is gpiozero's :class:`~gpiozero.pins.mock.MockFactory` with a pin
class that writes every change to a :class:`~labkit.hardware.timeline.Timeline`
stamped by the robot's clock (see :mod:`labkit.hardware.clock`).

Closing keeps the safe levels driven (:func:`park`). gpiozero has no "close
but keep the level": ``GPIODevice.close()`` calls ``Pin.close()``, and on the
lgpio factory that re-claims the line as an input with no pull
(``LGPIOPin.close``: ``gpio_claim_input(..., SET_PULL_NONE)``), so an A4988
ENABLE, a ULN2003 input or a magnet's switch would float while the program
still runs. :meth:`PinBank.close` instead parks every output: the device lets
go of the pin, the pin stays an output at its level, and a later device on the
same factory takes it over without a gap (the lgpio factory is shared per
process for that, :func:`make_factory`). When the process ends the kernel frees
the lines: Raspberry Pi OS keeps them driven at their last level unless
config.txt has ``dtparam=strict_gpiod``, which returns them to inputs; that, a
crash and the boot are why :mod:`labkit.hardware.failsafe` lists the pull
resistors the wiring needs and the config.txt lines.
"""

import getpass
import importlib.util
import os

from gpiozero import AngularServo, Device, DigitalInputDevice, DigitalOutputDevice
from gpiozero.pins.mock import MockFactory, MockPWMPin

from labkit.errors import ConfigError, HardwareError
from labkit.hardware.clock import MonotonicClock
from labkit.hardware.timeline import Timeline

__all__ = ["TimelinePin", "TimelineFactory", "choose_backend", "make_factory", "is_raspberry_pi",
           "lgpio_status", "probe_real_backend", "RealPinProbe", "validate_pins", "PinBank", "USABLE_BCM", "park",
           "pin_state"]

#: BCM numbers a robot may use: GPIO 2-27 on the 40-pin header (0 and 1 are the HAT ID EEPROM bus)
USABLE_BCM = range(2, 28)


class TimelinePin(MockPWMPin):
    """A gpiozero mock pin (PWM-capable) that records each change on ``factory.timeline``."""

    def __init__(self, factory, info):
        self.bcm = int(info.name[4:]) if info.name.startswith("GPIO") else info.number
        super().__init__(factory, info)

    def _change_state(self, value):
        if self._state != value:
            t = self.factory.clock.now()
            self._state = value
            self._last_change = t
            self.factory.timeline.record(t, self.bcm, value)
            return True
        return False

    def clear_states(self):
        self._last_change = self.factory.clock.now()
        self.states = []


class TimelineFactory(MockFactory):
    """gpiozero's MockFactory whose pins record into ``self.timeline``, stamped by ``self.clock``.

    Parameters
    ----------
    clock : object with ``now()``, optional
        The clock that stamps events (default: the real monotonic clock).

    Examples
    --------
    >>> from gpiozero import DigitalOutputDevice
    >>> from labkit.hardware import FakeClock, TimelineFactory
    >>> clock = FakeClock()
    >>> factory = TimelineFactory(clock)
    >>> led = DigitalOutputDevice(17, pin_factory=factory)
    >>> led.on(); clock.sleep(0.5); led.off()
    >>> factory.timeline, factory.timeline.t, factory.timeline.level
    (<Timeline 2 events on pins [17]>, [0.0, 0.5], [1.0, 0.0])
    >>> led.close()
    """

    def __init__(self, clock=None):
        self.clock = clock if clock is not None else MonotonicClock()
        self.timeline = Timeline()
        super().__init__(pin_class=TimelinePin)


def is_raspberry_pi():
    """True when ``/proc/device-tree/model`` names a Raspberry Pi (False also when it cannot be read).

    Returns
    -------
    bool

    Examples
    --------
    >>> from labkit.hardware import choose_backend, is_raspberry_pi
    >>> on_pi = is_raspberry_pi()              # False on a laptop or a CI runner
    >>> choose_backend({})[0] == ("lgpio" if on_pi else "mock")
    True
    """
    try:
        with open("/proc/device-tree/model", "rb") as fh:
            return fh.read().startswith(b"Raspberry Pi")
    except OSError:
        return False


def lgpio_status():
    """``(state, detail)`` of the lgpio Python module.

    Returns
    -------
    state : str
        "ok", "missing", "broken" (the import fails) or "empty": PyPI's ``lgpio`` 0.0.0.2 wheel, a
        placeholder with no functions (Raspberry Pi OS's ``python3-lgpio`` is the real one).
    detail : str
        One line for a maker: the version and path, or what to install.

    Examples
    --------
    >>> from labkit.hardware import lgpio_status
    >>> state, detail = lgpio_status()         # "missing" off a Pi
    >>> state in ("ok", "missing", "empty", "broken")
    True
    """
    if importlib.util.find_spec("lgpio") is None:
        return "missing", "lgpio is not importable (apt install python3-lgpio; venv with --system-site-packages)"
    try:
        import lgpio  # lazy: lgpio (Raspberry Pi OS apt package)
    except Exception as exc:  # noqa: BLE001 - report whatever a broken build raises
        return "broken", f"import lgpio failed: {type(exc).__name__}: {exc}"
    if not hasattr(lgpio, "gpiochip_open"):
        return "empty", (f"lgpio at {getattr(lgpio, '__file__', '?')} has no gpiochip_open: the empty PyPI "
                         "placeholder (0.0.0.2); pip uninstall lgpio, then apt install python3-lgpio")
    version = getattr(lgpio, "LGPIO_PY_VERSION", None) or getattr(lgpio, "__version__", "?")
    return "ok", f"lgpio {version} at {getattr(lgpio, '__file__', '?')}"


def choose_backend(environ=None):
    """``(backend, reason)`` in the module docstring's order of precedence; HardwareError for a bad choice.

    Parameters
    ----------
    environ : mapping, optional
        The environment to read (default ``os.environ``).

    Returns
    -------
    backend : str
        "mock", "lgpio" or the gpiozero factory name given.
    reason : str
        Why, e.g. ``"LABKIT_GPIO=mock"`` or ``"not a Raspberry Pi"``.

    Examples
    --------
    >>> from labkit.hardware import choose_backend
    >>> choose_backend({"LABKIT_GPIO": "mock"})
    ('mock', 'LABKIT_GPIO=mock')
    >>> choose_backend({"GPIOZERO_PIN_FACTORY": "rpigpio"})
    Traceback (most recent call last):
    ...
    labkit.errors.HardwareError: GPIOZERO_PIN_FACTORY=rpigpio is refused: RPi.GPIO does not work on a Pi 5; ...
    """
    env = os.environ if environ is None else environ
    forced = env.get("LABKIT_GPIO", "").strip().lower()
    if forced:
        if forced not in ("mock", "lgpio", "auto"):
            raise HardwareError(f"LABKIT_GPIO={forced!r} is not a backend; allowed: mock, lgpio, auto")
        if forced != "auto":
            return forced, f"LABKIT_GPIO={forced}"
    gz = env.get("GPIOZERO_PIN_FACTORY", "").strip().lower()
    if gz:
        if gz in ("rpigpio", "rpi.gpio", "rpi"):
            raise HardwareError("GPIOZERO_PIN_FACTORY=rpigpio is refused: RPi.GPIO does not work on a Pi 5; "
                                "use lgpio (apt install python3-lgpio) or mock")
        return gz, f"GPIOZERO_PIN_FACTORY={gz}"
    if is_raspberry_pi():
        return "lgpio", "running on a Raspberry Pi"
    return "mock", "not a Raspberry Pi"


_LGPIO = None   # the process's shared LGPIOFactory


def make_factory(backend=None, clock=None):
    """A gpiozero pin factory for ``backend``: a fresh :class:`TimelineFactory` for the mock.

    The lgpio factory is one per process (see :func:`park`); HardwareError if the backend cannot
    load (lgpio missing or the empty placeholder).

    Parameters
    ----------
    backend : str, optional
        "mock", "lgpio" or another gpiozero factory name (None: :func:`choose_backend`).
    clock : clock, optional
        Stamps the mock's timeline (default: the real monotonic clock); real factories ignore it.

    Returns
    -------
    gpiozero.Factory

    Examples
    --------
    >>> from labkit.hardware import FakeClock, make_factory
    >>> factory = make_factory("mock", FakeClock())
    >>> type(factory).__name__, factory.timeline
    ('TimelineFactory', <Timeline 0 events on pins []>)
    """
    if backend is None:
        backend, _ = choose_backend()
    if backend == "mock":
        return TimelineFactory(clock)
    if backend == "lgpio":
        global _LGPIO
        state, detail = lgpio_status()
        if state != "ok":
            raise HardwareError(f"cannot use the lgpio pin backend: {detail}; set LABKIT_GPIO=mock to simulate")
        # one factory (one gpiochip handle) per process: a robot loaded again after close() takes over the
        # lines the first one parked at their safe levels; a second handle would get "GPIO busy"
        if _LGPIO is None or getattr(_LGPIO, "_handle", None) is None:
            from gpiozero.pins.lgpio import LGPIOFactory  # lazy: lgpio (Raspberry Pi OS apt package)
            _LGPIO = LGPIOFactory()
        return _LGPIO
    os.environ["GPIOZERO_PIN_FACTORY"] = backend
    try:
        return Device._default_pin_factory()
    except Exception as exc:  # noqa: BLE001
        raise HardwareError(f"gpiozero pin factory {backend!r} failed to load: {exc}") from exc


#: problems :func:`probe_real_backend` names (``RealPinProbe.problem``)
PROBE_PROBLEMS = ("not-pi", "lgpio-missing", "lgpio-empty", "lgpio-broken", "no-gpiochip", "permission",
                  "factory")


class RealPinProbe:
    """What :func:`probe_real_backend` found: ``ok``, ``problem`` (None or one of :data:`PROBE_PROBLEMS`),
    ``message`` (one line for a maker), ``model`` (the board name or None), ``chips``, ``container``."""

    def __init__(self, problem, message, model=None, chips=(), container=None):
        self.problem, self.message, self.model = problem, message, model
        self.chips, self.container = tuple(chips), container
        self.ok = problem is None

    def __repr__(self):
        return f"RealPinProbe({'ok' if self.ok else self.problem!r}: {self.message})"


def _in_container(root, environ):
    """A short name of the container this process runs in ("docker", "podman", ...), or None."""
    if environ.get("container"):
        return environ["container"]
    if os.path.exists(os.path.join(root, ".dockerenv")):
        return "docker"
    if os.path.exists(os.path.join(root, "run", ".containerenv")):
        return "podman"
    try:
        with open(os.path.join(root, "proc", "1", "cgroup"), encoding="utf-8", errors="replace") as fh:
            text = fh.read()
    except OSError:
        return None
    for name in ("docker", "kubepods", "lxc", "containerd"):
        if name in text:
            return name
    return None


def probe_real_backend(root="/", environ=None, lgpio_state=None, factory_class=None):
    """Check that gpiozero's real pin factory (lgpio) can run here: open it, claim no line, close it.

    In order: a Raspberry Pi (``/proc/device-tree/model``), lgpio importable and
    not the empty PyPI placeholder, a ``/dev/gpiochip*``, read-write access to
    every chip, and finally :class:`gpiozero.pins.lgpio.LGPIOFactory` built and
    closed again (the process's shared factory of :func:`make_factory`, when
    already open, counts as built and is left open). Nothing is driven.

    Parameters
    ----------
    root : str
        The filesystem root to look in (tests pass a fake one).
    environ : mapping, optional
        Environment (default ``os.environ``), for the ``container`` variable.
    lgpio_state, factory_class : callable, optional
        Replace :func:`lgpio_status` and ``LGPIOFactory``.

    Returns
    -------
    RealPinProbe
        ``ok`` True, or ``problem`` naming the first failure and ``message`` saying what to do.
    """
    env = os.environ if environ is None else environ
    container = _in_container(root, env)
    where = f" (inside a {container} container)" if container else ""
    try:
        with open(os.path.join(root, "proc", "device-tree", "model"), "rb") as fh:
            model = fh.read().rstrip(b"\0\n").decode("ascii", "replace")
    except OSError:
        model = None
    if not model or not model.startswith("Raspberry Pi"):
        seen = f"/proc/device-tree/model says {model!r}" if model else "no /proc/device-tree/model"
        return RealPinProbe("not-pi", f"not a Raspberry Pi ({seen}){where}; real pins need the robot's Pi, "
                            "use the mock here (LABKIT_GPIO=mock)", model, container=container)
    state, detail = (lgpio_state or lgpio_status)()
    if state != "ok":
        return RealPinProbe(f"lgpio-{state}", f"lgpio {state}: {detail}", model, container=container)
    dev = os.path.join(root, "dev")
    try:
        chips = sorted(n for n in os.listdir(dev) if n.startswith("gpiochip"))
    except OSError:
        chips = []
    if not chips:
        hint = (f"inside a {container} container: pass the chips in (docker run --device /dev/gpiochip0 "
                "--device /dev/gpiochip4 ...) or run on the Pi itself" if container else
                "the kernel exposes no GPIO character device (Raspberry Pi OS Bookworm has /dev/gpiochip0)")
        return RealPinProbe("no-gpiochip", f"no /dev/gpiochip* on this {model}: {hint}", model, container=container)
    for name in chips:
        path = os.path.join(dev, name)
        try:
            os.close(os.open(path, os.O_RDWR))
        except PermissionError:
            user = getpass.getuser()
            hint = (f"; inside a {container} container also map the gpio group (--group-add gpio)"
                    if container else "")
            return RealPinProbe("permission", f"no permission to open /dev/{name}: user {user!r} is not in group "
                                "gpio (sudo usermod -aG gpio $USER, then log out and in)" + hint,
                                model, chips, container)
        except OSError as exc:
            return RealPinProbe("permission", f"cannot open /dev/{name}: {exc}", model, chips, container)
    if _LGPIO is not None and getattr(_LGPIO, "_handle", None) is not None and factory_class is None:
        return RealPinProbe(None, f"lgpio factory open on gpiochip{_LGPIO.chip} ({model})", model, chips, container)
    try:
        if factory_class is None:
            from gpiozero.pins.lgpio import LGPIOFactory as factory_class  # lazy: lgpio (Raspberry Pi OS apt package)
        factory = factory_class()
    except Exception as exc:  # noqa: BLE001 - name whatever gpiozero/lgpio raise (PinUnknownPi, lgpio.error)
        return RealPinProbe("factory", f"gpiozero's LGPIOFactory failed on this {model}: "
                            f"{type(exc).__name__}: {exc}", model, chips, container)
    chip = getattr(factory, "chip", "?")
    try:
        factory.close()
    except Exception:  # noqa: BLE001 - the probe claimed nothing; a failing close is not the user's problem
        pass
    return RealPinProbe(None, f"lgpio factory opened and closed on gpiochip{chip} ({model}; chips: "
                        f"{', '.join(chips)})", model, chips, container)


def validate_pins(uses, where="config"):
    """``{bcm: role}`` of every pin, in the order given, checked before anything is driven.

    A pin that is not an int in GPIO 2-27, or is used twice, is a ConfigError naming the pin and
    role(s); a pin shared on purpose appears once in ``uses``.

    Parameters
    ----------
    uses : iterable of (pin, role)
        Every pin the robot will claim, with a human-readable role ("joints.base.step_pin").
    where : str, optional
        Where the pins come from (a config file name), to start each message.

    Returns
    -------
    dict of int to str

    Examples
    --------
    >>> from labkit.hardware import validate_pins
    >>> validate_pins([(17, "joints.base.step_pin"), (27, "joints.base.dir_pin")])
    {17: 'joints.base.step_pin', 27: 'joints.base.dir_pin'}
    >>> validate_pins([(17, "base.step_pin"), (17, "magnet.pin")], where="scara.toml")
    Traceback (most recent call last):
    ...
    labkit.errors.ConfigError: scara.toml: BCM pin 17 is used twice: by base.step_pin and by magnet.pin
    """
    seen = {}
    for pin, role in uses:
        if isinstance(pin, bool) or not isinstance(pin, int):
            raise ConfigError(f"{where}: {role} = {pin!r} is not a BCM pin number; use an integer in 2..27")
        if pin not in USABLE_BCM:
            raise ConfigError(f"{where}: {role} = {pin} is not a usable BCM pin; allowed: 2..27 "
                              "(GPIO 0/1 are reserved for the HAT ID EEPROM)")
        if pin in seen:
            raise ConfigError(f"{where}: BCM pin {pin} is used twice: by {seen[pin]} and by {role}")
        seen[pin] = role
    return seen


def _gpio_parts(device):
    """The single-pin gpiozero devices inside ``device`` (itself, or a Servo's ``pwm_device``)."""
    if hasattr(device, "_pin"):
        return [device]
    return [d for d in getattr(device, "_all", ()) if hasattr(d, "_pin")]


def park(device):
    """Let a gpiozero output ``device`` (or a servo's composite) go of its pins, each still driving its level.

    A PWM pin (a servo) stops its pulses first and is held low: a steady low is no
    servo pulse. The pins' reservations are released, so a new device on the same
    factory may claim them without the line floating (gpiozero's own ``close()``
    would make it an input: the module docstring); the device reads as closed.
    Returns ``{bcm: pin}`` of the parked pins.
    """
    out = {}
    for dev in _gpio_parts(device):
        pin = dev._pin
        if pin is None:
            continue
        stop = getattr(dev, "_stop_blink", None)
        if stop is not None:
            stop()
        if pin.frequency is not None:
            pin.frequency = None
            pin.state = 0
        dev.pin_factory.release_pins(dev, pin.info.name)
        dev._pin = None          # what GPIODevice.close() does, minus Pin.close()
        out[_bcm(pin)] = pin
    return out


def _bcm(pin):
    name = pin.info.name
    return int(name[4:]) if name.startswith("GPIO") else pin.info.number


def pin_state(pin):
    """``(function, level)`` of a gpiozero pin: "output"/"input" and 0.0/1.0 (a PWM duty in between).

    Reads the pin itself (the mock's state, lgpio's ``gpio_get_mode``/``gpio_read``), not a device's
    idea of it; ``pin`` from any factory (``PinBank.pins()`` values).
    """
    return pin.function, float(pin.state)


class PinBank:
    """Creates and remembers the gpiozero devices of one robot (one device per BCM pin).

    ``output(pin)`` returns a :class:`gpiozero.DigitalOutputDevice` (cached, so
    shared pins such as a common A4988 ENABLE give the same device);
    ``button(pin)`` an input with pull-up (a contact to GND reads low while closed; the e-stop's
    NC contact, :mod:`labkit.hardware.estop`; no gpiozero Button, whose hold thread costs a second at close).

    Parameters
    ----------
    factory : gpiozero.Factory
        The pin factory every device is built on (:func:`make_factory`).

    Examples
    --------
    >>> from labkit.hardware import FakeClock, PinBank, make_factory
    >>> bank = PinBank(make_factory("mock", FakeClock()))
    >>> enable = bank.output(22, initial=True)
    >>> bank.output(22) is enable                  # a shared ENABLE is one device
    True
    >>> button = bank.button(4)
    >>> button.value                               # pulled up: open
    0
    >>> bank.factory.pin(4).drive_low(); button.value  # closed to GND
    1
    >>> bank.states()
    {4: ('input', 0.0), 22: ('output', 1.0)}
    >>> bank.close(); bank.closed, bank.states()   # outputs stay parked at their level
    (True, {22: ('output', 1.0)})
    """

    def __init__(self, factory):
        self.factory = factory
        self.devices = {}
        #: ``{bcm: pin}`` of the outputs :meth:`close` parked (still driven at their last level)
        self.parked = {}
        self.closed = False

    @property
    def timeline(self):
        """The mock's timeline, or None on real pins."""
        return getattr(self.factory, "timeline", None)

    def _open(self):
        if self.closed:
            raise HardwareError("this robot's pins are closed (parked at their safe levels); load the robot again")

    def output(self, pin, initial=False):
        """The :class:`gpiozero.DigitalOutputDevice` on BCM ``pin``, created driving ``initial`` on first use.

        The same device on every later call; HardwareError after :meth:`close`.
        """
        self._open()
        if pin not in self.devices:
            self.devices[pin] = DigitalOutputDevice(pin, initial_value=initial, pin_factory=self.factory)
            self.parked.pop(pin, None)
        return self.devices[pin]

    def button(self, pin):
        """A :class:`gpiozero.DigitalInputDevice` with pull-up on BCM ``pin`` (1 when pulled to GND); cached."""
        self._open()
        if pin not in self.devices:
            self.devices[pin] = DigitalInputDevice(pin, pull_up=True, pin_factory=self.factory)
        return self.devices[pin]

    def servo(self, pin, **kw):
        """A :class:`gpiozero.AngularServo` (PWM) on BCM ``pin``, ``**kw`` passed to it, cached like :meth:`output`."""
        self._open()
        if pin not in self.devices:
            self.devices[pin] = AngularServo(pin, pin_factory=self.factory, **kw)
            self.parked.pop(pin, None)
        return self.devices[pin]

    def pins(self):
        """``{bcm: gpiozero pin}`` of every pin this bank drives or parked, sorted by BCM number."""
        out = dict(self.parked)
        for dev in self.devices.values():
            for part in _gpio_parts(dev):
                if part._pin is not None:
                    out[_bcm(part._pin)] = part._pin
        return dict(sorted(out.items()))

    def states(self):
        """``{bcm: (function, level)}`` of :meth:`pins` (see :func:`pin_state`)."""
        return {bcm: pin_state(pin) for bcm, pin in self.pins().items()}

    def close(self):
        """Close every device; outputs are parked at their present level (see :func:`park`), inputs closed.

        Drive the safe levels first (:meth:`labkit.hardware.safety.Safety.release`). A second call does nothing.
        """
        for dev in self.devices.values():
            try:
                if not isinstance(dev, DigitalInputDevice):
                    self.parked.update(park(dev))
                dev.close()
            except Exception:  # noqa: BLE001 - closing must not mask the original error
                pass
        self.devices.clear()
        self.closed = True
