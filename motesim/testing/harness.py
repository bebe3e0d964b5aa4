"""Test harnesses for rule programs: one mote (:class:`RuleMote`) or a small network (:class:`RuleNetwork`).

    h = RuleMote.load("wavefront", "pull")       # stems of rules/*.rules, paths, or rule text
    h.boot()
    h.receive("hopcount", 3, sender=7)           # a real AM frame through ActiveMessageC
    h.run(1.0)
    h.assert_fired("Push", times=1)
    h.assert_state(hopcount=4)
    h.assert_sent("hopcount", (4,), count=2)

Failures say what happened instead (the rule firings and sends so far).

Times are seconds everywhere here: :class:`Fired` (a ``RuleFired`` record of the bus, whose ``time`` is kernel
ticks, converted), :class:`Sent` and :class:`Outcome`.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

from motesim.errors import MotesimError
from motesim.events import RuleFired
from motesim.kernel.clock import ticks_to_seconds
from motesim.lang import Program, load_program, paper_rules
from motesim.radio.message import AM_BROADCAST_ADDR, Message


def _resolve_sources(sources: Sequence[str | Path], workdir: Path | None = None) -> list[Path]:
    paths: list[Path] = []
    for i, source in enumerate(sources):
        text = str(source)
        if isinstance(source, str) and ("\n" in text or "defrule" in text or text.rstrip().endswith(".")) \
                and not text.endswith(".rules"):
            folder = workdir or Path(tempfile.mkdtemp(prefix="motesim-rules-"))
            path = folder / f"inline{i}.rules"
            path.write_text(text)
            paths.append(path)
        elif isinstance(source, Path) or "/" in text or text.endswith(".rules"):
            paths.append(Path(source))
        else:
            paths.append(paper_rules(text)[0])
    return paths


def program_from(sources: Sequence[str | Path | Program], overrides: Mapping[str, Any] | None = None,
                 workdir: Path | None = None) -> Program:
    """A program from rule-file stems (``"wavefront"``), paths, or inline rule text."""
    if len(sources) == 1 and isinstance(sources[0], Program):
        return sources[0].with_overrides(overrides) if overrides else sources[0]
    return load_program(_resolve_sources(sources, workdir), overrides)  # type: ignore[arg-type]


class HarnessError(MotesimError, LookupError):
    """A harness call that names something the program does not have (a message type, ...)."""


@dataclass(frozen=True)
class Fired:
    """A rule fired: ``time`` in seconds (``ticks`` the kernel time of the bus record it comes from)."""

    time: float
    mote: int
    rule: str
    trigger: str
    bindings: dict[str, Any]
    ticks: int

    @classmethod
    def of(cls, record: RuleFired) -> "Fired":
        return cls(ticks_to_seconds(record.time), record.mote, record.rule, record.trigger, record.bindings,
                   record.time)


@dataclass(frozen=True)
class Outcome:
    """How a send ended (the engine's ``outcomes``): ``status`` SUCCESS, ENOACK, EBUSY, ECANCEL, EOFF, EINVAL...,
    after ``attempts`` transmissions; ``time`` in seconds."""

    time: float
    mote: int
    message: str
    dest: int
    values: tuple[Any, ...]
    status: str
    attempts: int


@dataclass(frozen=True)
class Sent:
    time: float
    mote: int
    message: str
    dest: int
    values: tuple[Any, ...]

    def __str__(self) -> str:
        to = "vicinity" if self.dest == AM_BROADCAST_ADDR else f"mote {self.dest}"
        return f"t={self.time:.4f}s mote {self.mote} sent {self.message}{self.values} to {to}"


class _Observed:
    """Shared assertions over the rule firings and sends of the observed motes."""

    sim: Any
    fired: list[Fired]
    program: Program

    def _known_rule(self, rule: str, call: str) -> None:
        """Fail ``call`` at once when the program has no rule ``rule`` (it could never fire)."""
        __tracebackhide__ = True
        names = self.program.rule_names
        if rule not in names:
            import difflib

            close = difflib.get_close_matches(rule, names, n=1)
            hint = f"; did you mean {close[0]}?" if close else ""
            raise AssertionError(f"{call}: the program has no rule {rule!r} (its rules: {', '.join(names)}){hint}")

    def _observe(self) -> None:
        self.fired = []
        self.sim.bus.subscribe("rule.fired", lambda record: self.fired.append(Fired.of(record)))

    def _engine(self, mote_id: int) -> Any:
        from motesim.lang.runtime import RuleEngineC

        mote = self.sim.mote(mote_id)
        for component in mote.wiring.components if mote.wiring else ():
            if isinstance(component, RuleEngineC):
                return component
        raise AssertionError(f"mote {mote_id} runs no rule program")

    def _engines(self, mote_id: int | None) -> Iterable[tuple[int, Any]]:
        for mote in self.sim:
            if mote_id is not None and mote.id != mote_id or not mote.on:
                continue
            try:
                yield mote.id, self._engine(mote.id)
            except AssertionError:
                continue

    def sends(self, mote_id: int | None = None) -> list[Sent]:
        """The sends accepted by the AM layer (a retransmission is part of its send, not another one)."""
        out = [Sent(t, node, name, dest, values) for node, engine in self._engines(mote_id)
               for t, name, dest, values in engine.sent]
        return sorted(out, key=lambda s: s.time)

    def outcomes(self, mote_id: int | None = None, status: str | None = None) -> list[Outcome]:
        """How sends ended (with ``status`` only those), in time order."""
        out = [Outcome(o.time, node, o.message, o.dest, o.values, o.status, o.attempts)
               for node, engine in self._engines(mote_id) for o in engine.outcomes
               if status is None or o.status == status]
        return sorted(out, key=lambda o: o.time)

    def firings(self, rule: str | None = None, mote_id: int | None = None) -> list[Fired]:
        return [f for f in self.fired if (rule is None or f.rule == rule) and (mote_id is None or f.mote == mote_id)]

    def _story(self) -> str:
        lines = [f"  t={f.time:.4f}s mote {f.mote} fired {f.rule} ({f.trigger}) {f.bindings}"
                 for f in self.fired[-20:]] or ["  (no rule fired)"]
        sends = [f"  {s}" for s in self.sends()[-10:]] or ["  (nothing sent)"]
        return "rule firings so far:\n" + "\n".join(lines) + "\nsends so far:\n" + "\n".join(sends)

    def assert_fired(self, rule: str, times: int | None = None, mote: int | None = None,
                     bindings: Mapping[str, Any] | None = None) -> list[Fired]:
        """Assert ``rule`` fired (exactly ``times`` times, with these bindings among its firings)."""
        __tracebackhide__ = True  # pytest shows the test's line, not the harness's
        self._known_rule(rule, "assert_fired")
        found = self.firings(rule, mote)
        if bindings is not None:
            found = [f for f in found if all(f.bindings.get(k) == v for k, v in bindings.items())]
        ok = bool(found) if times is None else len(found) == times
        if not ok:
            want = "at least once" if times is None else f"{times} time(s)"
            extra = f" with bindings {dict(bindings)}" if bindings else ""
            raise AssertionError(f"expected rule {rule} to fire {want}{extra}, it fired {len(found)} time(s)\n"
                                 + self._story())
        return found

    def assert_not_fired(self, rule: str, mote: int | None = None) -> None:
        """Assert ``rule`` (a rule of the program) never fired."""
        __tracebackhide__ = True
        self._known_rule(rule, "assert_not_fired")
        found = self.firings(rule, mote)
        if found:
            raise AssertionError(f"expected rule {rule} not to fire, it fired {len(found)} time(s)\n" + self._story())

    def assert_sent(self, message: str, values: Sequence[Any] | None = None, count: int | None = None,
                    dest: int | None = None, mote: int | None = None) -> list[Sent]:
        """Assert the AM layer accepted sends of ``message`` (with these values, exactly ``count`` of them)."""
        __tracebackhide__ = True
        if message not in self.program.messages:
            raise AssertionError(f"assert_sent: the program has no message type {message!r} (its messages: "
                                 f"{', '.join(self.program.messages) or 'none'})")
        found = [s for s in self.sends(mote) if s.message == message
                 and (values is None or tuple(s.values) == tuple(values)) and (dest is None or s.dest == dest)]
        ok = bool(found) if count is None else len(found) == count
        if not ok:
            want = "at least one" if count is None else str(count)
            raise AssertionError(f"expected {want} send(s) of {message}{tuple(values) if values is not None else ''}"
                                 f", found {len(found)}\n" + self._story())
        return found


class RuleMote(_Observed):
    """One mote (id 1 at the origin) running a rule program, with a silent radio neighbourhood."""

    def __init__(self, program: Program, robot: bool = False, seed: int = 0, mote_id: int = 1,
                 sensors: Mapping[str, float] | None = None, devices: Mapping[str, Any] | None = None) -> None:
        from motesim.radio.channel import UnitDiskChannel
        from motesim.simulation import Simulation

        self.program = program
        self.sim = Simulation(seed=seed, channel=UnitDiskChannel(15.0))
        self.id = mote_id
        if robot:
            from motesim.firmware.rule_robot import RuleRobotAppC
            from motesim.testing.fakes import FakeHeatSourceDetectorC, FakeMotorC

            devices = dict(devices or {})
            firmware: Any = RuleRobotAppC(program, motor=devices.get("motor", FakeMotorC),
                                          heat_detector=devices.get("heat_detector", FakeHeatSourceDetectorC),
                                          heat_args=devices.get("heat_args", ()))
        else:
            from motesim.firmware.rule_sensor import RuleSensorAppC

            firmware = RuleSensorAppC(program)
        self.mote = self.sim.add_mote(mote_id, 0.0, 0.0, firmware, boot_at=0.0)
        for name, value in (sensors or {}).items():
            self.set_sensor(name, value)
        self._observe()
        self.states: list[Any] = []
        self.sim.bus.subscribe("mote.state", self.states.append)

    @classmethod
    def load(cls, *sources: str | Path | Program, overrides: Mapping[str, Any] | None = None, **kw: Any) -> "RuleMote":
        return cls(program_from(sources, overrides), **kw)

    @property
    def engine(self) -> Any:
        return self._engine(self.id)

    def set_sensor(self, name: str, value: float) -> None:
        """Fix the reading of sensor ``name`` (SensorC(name)) on this mote."""
        _set_sensor(self.mote, name, value)

    def boot(self, settle: float = 0.01) -> "RuleMote":
        self.sim.run(settle)
        return self

    def run(self, seconds: float) -> "RuleMote":
        self.sim.run(seconds)
        return self

    def owner(self) -> "RuleMote":
        """Make this mote the event owner now (ExternalEventC("owner"))."""
        self.sim.inject(self.id, "owner")
        self.sim.run(0.0)
        return self

    def receive(self, message: str, *values: Any, sender: int = 2, aoa: float | None = None,
                dest: int = AM_BROADCAST_ADDR) -> "RuleMote":
        """Deliver a message of type ``message`` with ``values`` from mote ``sender`` now, through the AM layer."""
        __tracebackhide__ = True
        from motesim.tos import ActiveMessageC

        spec = _injected(self.program, message, values)
        msg = Message(self.sim.data_length)
        payload = spec.encode(values)
        msg.payload(len(payload))[:] = payload
        msg.payload_length = len(payload)
        msg.set_header(dest=dest, src=sender, am_type=spec.am_type, group=self.sim.am_group)
        am = self.mote.singleton(ActiveMessageC)
        am._dispatch(msg.to_frame(), 0.0, aoa)
        return self

    def state(self, name: str) -> Any:
        """The current value of state variable ``name`` (as the program holds it)."""
        return _state(self.engine, name, self.id)

    def assert_state(self, **expected: Any) -> None:
        """Assert the state variables named have these values."""
        __tracebackhide__ = True
        actual = {k: self.state(k) for k in expected}
        if actual != expected:
            raise AssertionError(f"expected state {expected}, found {actual}\n" + self._story())


def _injected(program: Program, message: str, values: Sequence[Any]) -> Any:
    """The message type of an injected frame, after checking its values: one per field, each of the field's kind
    (an integer for an integer field, a number for a double, a bool for a bool); else a RuleTypeError naming the
    message and the field."""
    from motesim.lang.errors import RuleTypeError

    spec = program.messages.get(message)
    if spec is None:
        raise HarnessError(f"receive({message!r}, ...): the program has no message type {message!r}; its "
                           f"messages: {', '.join(program.messages) or 'none'}")
    shown = "<" + ", ".join(f"{f.type} {f.name}" for f in spec.fields) + ">"
    if len(values) != len(spec.fields):
        raise RuleTypeError(f"receive({message!r}, ...): message {message} {shown} has {len(spec.fields)} field(s), "
                            f"{len(values)} value(s) given", hint="give one value per field, in order")
    for f, v in zip(spec.fields, values):
        if not f.length:
            _check_value(message, f"field {f.name}", f.type, v)
            continue
        if not isinstance(v, (list, tuple)) or len(v) != f.length:
            raise RuleTypeError(f"receive({message!r}, ...): field {f.name} of message {message} is an array of "
                                f"{f.length}, so it takes a list of {f.length} values, not {v!r}")
        for i, item in enumerate(v):
            if f.type != "struct":
                _check_value(message, f"field {f.name}[{i}]", f.type, item)
            elif not isinstance(item, dict) or sorted(item) != sorted(x.name for x in f.fields):
                raise RuleTypeError(f"receive({message!r}, ...): field {f.name}[{i}] of message {message} takes a "
                                    f"dict of {', '.join(x.name for x in f.fields)}, not {item!r}")
            else:
                for x in f.fields:
                    _check_value(message, f"field {f.name}[{i}].{x.name}", x.type, item[x.name])
    return spec


def _check_value(message: str, where: str, kind: str, v: Any) -> None:
    from motesim.lang.errors import RuleTypeError

    ok = isinstance(v, bool) if kind == "bool" else (isinstance(v, (int, float)) and not isinstance(v, bool)) \
        if kind == "double" else (isinstance(v, int) and not isinstance(v, bool))
    if not ok:
        what = "a bool" if kind == "bool" else "a number" if kind == "double" else "an integer"
        raise RuleTypeError(f"receive({message!r}, ...): {where} of message {message} is {kind}, so it takes {what}, "
                            f"not {v!r}")


def _set_sensor(mote: Any, name: str, value: Any) -> None:
    """Fix a sensor's reading: a number, or a callable ``f(mote) -> number`` read at every ``read()``."""
    mote.sensors[name] = value if callable(value) else (lambda mote, v=value: v)


def _state(engine: Any, name: str, mote_id: int) -> Any:
    """A copy of a state variable: a table as a dict from key to entry (a dict of its fields) in table order, a list
    as a list of dicts, a struct as a dict."""
    from motesim.lang.values import public

    if name not in engine.vars:
        known = ", ".join(engine.vars) or "none"
        raise KeyError(f"mote {mote_id} has no state variable {name!r} (its state: {known})")
    return public(engine.vars[name])


class RuleNetwork(_Observed):
    """A small network: rule program(s) on every mote of a topology over a channel.

    ``sensors`` fixes sensor readings: ``{"temperature": 20.0}`` on every mote, a callable ``f(mote)`` read at each
    ``read()``, or per mote ``{3: {"temperature": 95.0}}`` (mote ids as keys). ``profile`` is the radio profile,
    ``mica-padded`` by default: the rule-language tests' timings and ack losses were written against it (its acks
    are not on the air and its frames never miss acquisition); pass ``"mica"`` for TOSSIM 1.x's radio.
    """

    def __init__(self, program: Program, topology: Iterable[tuple[int, float, float]], channel: Any = None,
                 seed: int = 0, sensors: Mapping[Any, Any] | None = None, profile: str = "mica-padded") -> None:
        from motesim.firmware.rule_sensor import RuleSensorAppC
        from motesim.radio.channel import UnitDiskChannel
        from motesim.simulation import Simulation

        self.program = program
        self.sim = Simulation(seed=seed, channel=channel if channel is not None else UnitDiskChannel(15.0),
                              profile=profile)
        for node_id, x, y in topology:
            mote = self.sim.add_mote(node_id, x, y, RuleSensorAppC(program))
            for key, value in (sensors or {}).items():
                if isinstance(key, str):
                    _set_sensor(mote, key, value)
                elif key == node_id:
                    for name, reading in value.items():
                        _set_sensor(mote, name, reading)
        unknown = {k for k in (sensors or {}) if not isinstance(k, str)} - {m.id for m in self.sim}
        if unknown:
            raise ValueError(f"sensors given for motes {sorted(unknown)}, which are not in the topology")
        self._observe()

    def owner(self, mote_id: int, at: float | None = None) -> "RuleNetwork":
        """Make mote ``mote_id`` the event owner (ExternalEventC("owner")) now, or at ``at`` seconds."""
        self.sim.inject(mote_id, "owner", at=at)
        return self

    def run(self, seconds: float) -> "RuleNetwork":
        self.sim.run(seconds)
        return self

    def hopcounts(self, state: str | None = None) -> dict[int, Any]:
        """Every mote's hop count, by mote id: state variable ``state``, by default the one the program's
        ``leds display`` shows, else the one a message carries, else ``hopcount`` (an error when none fits)."""
        from motesim.experiments.flood import hop_count_state

        name = hop_count_state(self.program, state, option="hopcounts(state=...)")
        return {m.id: m.state.get(name) for m in self.sim}

    def state(self, mote_id: int, name: str) -> Any:
        """State variable ``name`` of one mote, as its program holds it now (a copy; a table as key -> entry)."""
        return _state(self._engine(mote_id), name, mote_id)

    def engine(self, mote_id: int) -> Any:
        """The ``RuleEngineC`` running on one mote (its ``pending``, ``outcomes``, ``table_refused``, ...)."""
        return self._engine(mote_id)

    def pending(self, mote_id: int) -> list[Any]:
        """What one mote's send queue holds now: ``(message, dest, values, where)`` per message, ``where`` one of
        ``radio``, ``retry``, ``no route``, ``queued``."""
        return list(self._engine(mote_id).pending)

    def states(self, name: str) -> dict[int, Any]:
        """State variable ``name`` of every mote that is on, by mote id."""
        return {node: _state(engine, name, node) for node, engine in self._engines(None)}
