"""nesC's component model in Python: interfaces, modules that provide and use them, and explicit wiring.

An :class:`Interface` names its commands (called by users, implemented by providers) and its events (signalled by
providers, handled by users). A :class:`Module` declares ``provides`` and ``uses`` as ``{instance name: Interface}``.
Implementations follow nesC's naming with ``_`` for ``.``:

* a provided command ``Timer.startOneShot`` is the method ``Timer_startOneShot``;
* a handled event ``Timer0.fired`` of a used interface is the method ``Timer0_fired``.

A module calls a command of a used interface as ``self.Timer0.startOneShot(250)`` and signals an event of a provided
interface as ``self.Timer.fired()``. Wiring (:class:`Wiring.connect`) binds those attributes to the other side's
bound methods, so a call across an interface costs one attribute lookup. Events of a provided interface fan out to
every user wired to it, in wiring order; an event with no user is a no-op (nesC's ``default`` handler). A command
of a used interface must be wired exactly once unless the interface is listed in ``optional`` (then calling it is
an error at run time). Wiring mistakes raise :class:`WiringError` when the configuration is built, never later.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, ClassVar, Protocol

import numpy as np

from motesim.errors import EX_SOFTWARE, MotesimError

if TYPE_CHECKING:
    from motesim.kernel.core import Event, Kernel
    from motesim.nesc.status import Status


class ComponentMote(Protocol):
    """What a component may use of the mote it runs on (``Component.mote``; :class:`motesim.mote.Mote` is one):
    its id and clock, its random streams, timers that a power cycle drops, tasks, LEDs, sensors, dbg lines, the
    firmware's state, and its radio and simulation (typed in the layers above: ``Any`` here)."""

    id: int
    index: int
    kernel: "Kernel"
    sim: Any
    radio: Any
    wiring: "Wiring | None"
    on: bool
    booted: bool
    leds: int
    heading: float
    state: dict[str, Any]
    tags: dict[str, Any]
    sensors: dict[str, Any]
    rule_errors: int

    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def position(self) -> tuple[float, float]: ...
    def rng(self, purpose: str) -> np.random.Generator: ...
    def schedule(self, delay: int, callback: Callable[..., Any], *args: Any, priority: int = ...) -> "Event": ...
    def schedule_at(self, time: int, callback: Callable[..., Any], *args: Any, priority: int = ...) -> "Event": ...
    def post(self, task: Callable[[], Any]) -> "Status": ...
    def singleton(self, component_type: "type[Component]") -> Any: ...
    def turn_on(self, delay: int = 0) -> None: ...
    def turn_off(self) -> None: ...
    def set_leds(self, value: int) -> None: ...
    def read_sensor(self, name: str) -> float | None: ...
    def register_external(self, name: str, handler: Callable[[Any], None]) -> None: ...
    def dbg(self, channel: str, text: str) -> None: ...
    def dbg_wanted(self, channel: str) -> bool: ...
    def reject(self, reason: str) -> None: ...
    def set_state(self, name: str, value: Any, parent: int | None = None) -> None: ...
    def state_changed_in_place(self, name: str, parent: int | None, snapshot: Callable[[], Any]) -> None: ...


class WiringError(MotesimError):
    """A configuration is wired wrongly: unwired or doubly wired used interface, type mismatch, unknown port."""

    exit_status = EX_SOFTWARE  # a programming error: in a motesim command, motesim's own


class Interface:
    """Declare an interface by subclassing and listing the names of its commands and events."""

    commands: ClassVar[tuple[str, ...]] = ()
    events: ClassVar[tuple[str, ...]] = ()


def _no_op(*args: Any) -> None:
    return None


class _FanOut:
    __slots__ = ("handlers",)

    def __init__(self, handlers: list[Callable[..., Any]]) -> None:
        self.handlers = handlers

    def __call__(self, *args: Any) -> Any:
        result = None
        for handler in self.handlers:
            result = handler(*args)
        return result


class _Unwired:
    __slots__ = ("where",)

    def __init__(self, where: str) -> None:
        self.where = where

    def __call__(self, *args: Any) -> Any:
        raise WiringError(f"{self.where} is called but its interface is not wired")


class Port:
    """One side of an interface instance on a component: ``component.Name``. Its attributes are the callables.

    Wiring sets a provided port's event handlers; until then its events are no-ops. A wired used port binds each
    command to the provider's implementation on its first call (a Timer has ten commands, a user calls two), an
    unwired one raises WiringError (looked up lazily, so an unwired port costs nothing to create).

    Every port is an instance of a subclass made once per interface, side and port name (:func:`_port_class`):
    the name, interface and side are class attributes, and the slots are the component, the provider a used
    port is wired to, and the interface's commands (a used port) or events (a provided port), where the wired
    callables live. A network has some twenty ports per mote, so each port's size counts (docs/performance.md,
    memory per mote).
    """

    __slots__ = ("_component", "_peer")
    _name: ClassVar[str] = ""
    _interface: ClassVar[type[Interface]] = Interface
    _provided: ClassVar[bool] = False

    def __init__(self, component: "Component") -> None:
        self._component = component
        self._peer: Port | None = None  # a used port's provider, once wired

    def __getattr__(self, attribute: str) -> Any:
        if attribute.startswith("_"):  # a slot not set yet (a copy being made): never an interface's name
            raise AttributeError(attribute)
        interface = self._interface
        if self._provided and attribute in interface.events:
            return _no_op
        if not self._provided and attribute in interface.commands:
            provider = self._peer
            if provider is not None:  # wired: bind the provider's implementation on first call (most never are)
                implementation = getattr(provider._component, f"{provider._name}_{attribute}")
                setattr(self, attribute, implementation)
                return implementation
            return _Unwired(f"{self._component.label}.{self._name}.{attribute}")
        side = "events" if self._provided else "commands"
        raise AttributeError(f"{self._component.label}.{self._name} ({interface.__name__}) has no {attribute!r}; "
                             f"its {side} are {', '.join(getattr(interface, side)) or 'none'}")

    @property
    def component(self) -> "Component":
        return self._component

    @property
    def interface(self) -> type[Interface]:
        return self._interface

    @property
    def name(self) -> str:
        return self._name

    @property
    def provided(self) -> bool:
        return self._provided

    def __repr__(self) -> str:
        side = "provides" if self._provided else "uses"
        return f"<{self._component.label}.{self._name}: {side} {self._interface.__name__}>"


class Component:
    """Base of modules (and of the built-in system components). One instance lives on one mote.

    ``self.mote`` is the mote, giving ``post`` (tasks), ``dbg``, the clock and the random streams.
    """

    provides: ClassVar[dict[str, type[Interface]]] = {}
    uses: ClassVar[dict[str, type[Interface]]] = {}
    optional: ClassVar[frozenset[str]] = frozenset()
    signals_boot: ClassVar[bool] = False
    """True for a component that signals the mote's boot (TinyOS 2's MainC): its wiring lists it in
    :attr:`Wiring.booting`, and the mote calls its :meth:`signal_boot` once every component's ``init`` has run."""

    def __init__(self, mote: ComponentMote, label: str | None = None) -> None:
        self.mote = mote
        self.label = label or type(self).__name__
        cls = type(self)
        # the class's own declarations (not an instance's): reading ``self.__dict__`` would give every component
        # a dictionary object of its own, 64 bytes
        shared = self.provides is cls.provides and self.uses is cls.uses
        specs = _PORT_SPECS.get(cls) if shared else None
        if specs is None:
            specs = _port_specs(self.provides, self.uses)
            if shared:
                _PORT_SPECS[cls] = specs
        for name, port_class in specs:
            setattr(self, name, port_class(self))

    def port(self, name: str) -> Port:
        """The port called ``name``; a WiringError naming the component's ports if there is none."""
        port = getattr(self, name, None) if name in self.provides or name in self.uses else None
        if not isinstance(port, Port):
            known = ", ".join(dict.fromkeys([*self.provides, *self.uses])) or "none"
            raise WiringError(f"{self.label} has no interface {name!r} (it has: {known})")
        return port

    def init(self) -> None:
        """SoftwareInit: called once at boot, before ``Boot.booted``, in wiring order."""

    def signal_boot(self) -> None:
        """Signal that the mote has booted (components with :attr:`signals_boot` implement it)."""
        raise NotImplementedError(f"{self.label} sets signals_boot but does not implement signal_boot")

    def post(self, task: Callable[[], Any]) -> int:
        """Post a task on this mote; returns SUCCESS, or FAIL when it is already posted."""
        return self.mote.post(task)

    def __repr__(self) -> str:
        return f"<{self.label} on mote {self.mote.id}>"

    if TYPE_CHECKING:  # the ports named in provides/uses are attributes set in __init__ (Port objects)
        def __getattr__(self, name: str) -> Any: ...


Module = Component

_PortSpec = tuple[str, type[Port]]
_PORT_SPECS: dict[type, tuple[_PortSpec, ...]] = {}
_PORT_CLASSES: dict[tuple[type[Interface], bool, str], type[Port]] = {}


def _port_specs(provides: dict[str, type[Interface]], uses: dict[str, type[Interface]]) -> tuple[_PortSpec, ...]:
    """What a component's ``__init__`` makes: (attribute, port class), provided ports first (a name both provided
    and used ends up as the used port, set last)."""
    return (tuple((name, _port_class(iface, True, name)) for name, iface in provides.items())
            + tuple((name, _port_class(iface, False, name)) for name, iface in uses.items()))


def _port_class(interface: type[Interface], provided: bool, name: str) -> type[Port]:
    """The :class:`Port` subclass of one interface, side and port name, with a slot for each event (provided) or
    command (used) the wiring may set; made once."""
    key = (interface, provided, name)
    cls = _PORT_CLASSES.get(key)
    if cls is None:
        reserved = set(dir(Port))
        names = interface.events if provided else interface.commands
        slots = tuple(n for n in dict.fromkeys(names) if n not in reserved)
        side = "provides" if provided else "uses"
        cls = type(f"Port[{side} {interface.__name__} {name}]", (Port,),
                   {"__slots__": slots, "_name": name, "_interface": interface, "_provided": provided})
        _PORT_CLASSES[key] = cls
    return cls


class Wiring:
    """Builds one mote's component graph: ``new`` instantiates, ``singleton`` shares, ``connect`` wires."""

    def __init__(self, mote: ComponentMote) -> None:
        self.mote = mote
        self.components: list[Component] = []
        self.booting: list[Component] = []
        """The components that signal the boot (:attr:`Component.signals_boot`), in wiring order."""
        self._singletons: dict[type, Component] = {}

    def new(self, component_type: type[Component], *args: Any, **kwargs: Any) -> Any:
        """Instantiate a (generic) component for this mote, like nesC's ``components new X(args)``."""
        component = component_type(self.mote, *args, **kwargs)
        self.components.append(component)
        if component_type.signals_boot:
            self.booting.append(component)
        return component

    def singleton(self, component_type: type[Component]) -> Any:
        """The one instance of a singleton component (MainC, LedsC, ActiveMessageC ...) on this mote."""
        component = self._singletons.get(component_type)
        if component is None:
            component = self.new(component_type)
            self._singletons[component_type] = component
        return component

    def connect(self, user: Port, provider: Port) -> None:
        """Wire ``user -> provider`` (nesC's ``User.I -> Provider.I``)."""
        if not isinstance(user, Port) or not isinstance(provider, Port):
            raise WiringError(f"connect() takes two ports, got {user!r} and {provider!r}")
        if user._provided:
            raise WiringError(f"{user!r} is provided; the left side of a wire must be a used interface")
        if not provider._provided:
            raise WiringError(f"{provider!r} is used; the right side of a wire must be a provided interface")
        interface = user._interface
        if interface is not provider._interface:
            raise WiringError(
                f"cannot wire {user!r} to {provider!r}: interface {interface.__name__} "
                f"is not {provider._interface.__name__}"
            )
        if user._peer is not None:
            raise WiringError(f"{user!r} is wired twice (already to {user._peer!r})")
        user._peer = provider
        implementer = provider._component
        for _, method in _method_names(provider._name, interface.commands):  # bound on first call (Port)
            if not hasattr(implementer, method):
                raise WiringError(f"{implementer.label} provides {provider._name} but has no {method}")
        handlers = user._component
        for event, method in _method_names(user._name, interface.events):
            handler = getattr(handlers, method, None)
            if handler is None:
                continue
            current = getattr(provider, event)  # _no_op while unset
            if current is _no_op:
                setattr(provider, event, handler)
            elif isinstance(current, _FanOut):
                current.handlers.append(handler)
            else:
                setattr(provider, event, _FanOut([current, handler]))

    def check(self) -> None:
        """Raise WiringError for any used interface left unwired (unless optional)."""
        missing = [
            f"{component.label}.{name}"
            for component in self.components
            for name in component.uses
            if component.port(name)._peer is None and name not in component.optional
        ]
        if missing:
            raise WiringError(f"unwired used interface(s) on mote {self.mote.id}: {', '.join(missing)}")


_METHOD_NAMES: dict[tuple[str, tuple[str, ...]], tuple[tuple[str, str], ...]] = {}


def _method_names(port: str, names: tuple[str, ...]) -> tuple[tuple[str, str], ...]:
    """``(name, "<port>_<name>")`` for each command or event name: the method implementing or handling it
    (memoised, since every mote wires the same ports)."""
    key = (port, names)
    pairs = _METHOD_NAMES.get(key)
    if pairs is None:
        pairs = tuple((name, f"{port}_{name}") for name in names)
        _METHOD_NAMES[key] = pairs
    return pairs


class Configuration:
    """A firmware image: subclass and implement :meth:`wire`, which builds components and connects them.

    Parameters passed to the constructor (e.g. ``FloodAppC(pull=True)``) are available as ``self.params``.
    """

    def __init__(self, **params: Any) -> None:
        self.params = params

    def wire(self, w: Wiring) -> None:
        raise NotImplementedError

    def build(self, mote: ComponentMote) -> Wiring:
        """Instantiate and wire the components for ``mote``; raises WiringError on mistakes."""
        w = Wiring(mote)
        self.wire(w)
        w.check()
        return w

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return f"{type(self).__name__}({args})"
