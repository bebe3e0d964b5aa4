"""The compiler: a checked :class:`~motesim.lang.program.Program` becomes a rule-engine component (nesC-like) and
the wiring that connects it to Timer, AMSend/Receive, Leds, sensors, the owner event and the robot's devices.

Expressions and actions compile to Python closures over the syntax tree (never eval/exec). The run-time model
(docs/rule-language.md has the full story):

* every event (boot, owner, a received message, a state variable updated, a sensor condition becoming true) is
  offered to the rules in file order; the candidates are the rules triggered by that kind of event plus the *guards*
  (rules whose condition has no event trigger, e.g. Impassable); the first whose condition holds fires;
* a firing publishes ``RuleFired`` on ``rule.fired`` and runs the body until its first waiting action, which arms the
  rule's own one-shot timer (or a split-phase call: Motor.move, HeatSourceDetector.read) and suspends the rule;
* a rule that fires or is activated while it is still running restarts from its first action (the pending wait is
  cancelled, like restarting a nesC one-shot timer); an activation of a rule that is executing right now (on the
  call stack) is deferred to a task;
* assigning a state variable a new value publishes it on ``mote.state`` (with the sender of the triggering message
  as ``parent``) and, when some rule waits for "my X is updated", posts an update event.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Callable

from motesim.events import RuleFired
from motesim.kernel.core import Priority
from motesim.lang import ast as A
from motesim.lang.builtins import reversed_gradient
from motesim.lang.program import INFINITY, UNIT_SCALE, Program, _walk_actions, constant
from motesim.nesc import EBUSY, ECANCEL, SUCCESS, Component, Status, Wiring
from motesim.radio.message import AM_BROADCAST_ADDR, Message
from motesim.robot.interfaces import HeatSourceDetector, Motor
from motesim.tos import (
    AMReceiverC,
    AMSend,
    AMSenderC,
    ActiveMessageC,
    Boot,
    ExternalEventC,
    Leds,
    LedsC,
    MainC,
    Notify,
    Read,
    Receive,
    SensorC,
    SplitControl,
    Timer,
    TimerMilliC,
)

Fn = Callable[["RuleEngineC", dict], Any]
TRIGGERS = (A.BootTrigger, A.OwnerTrigger, A.ReceiveTrigger, A.UpdatedTrigger)


# ---- expressions -----------------------------------------------------------------------------------------
def _vec(v: Any) -> tuple[float, float]:
    if isinstance(v, dict):
        a, b = list(v.values())[:2]
        return (float(a), float(b))
    return v  # type: ignore[no-any-return]


def _is_vec(v: Any) -> bool:
    return isinstance(v, (tuple, dict))


def _div(a: Any, b: Any) -> Any:
    if _is_vec(a):
        x, y = _vec(a)
        return (x / b, y / b) if b else (0.0, 0.0)
    if not b:
        return 0
    if isinstance(a, int) and isinstance(b, int) and not isinstance(a, bool):
        q = abs(a) // abs(b)
        return q if (a >= 0) == (b >= 0) else -q
    return a / b


def _mul(a: Any, b: Any) -> Any:
    if _is_vec(a):
        x, y = _vec(a)
        return (x * b, y * b)
    if _is_vec(b):
        x, y = _vec(b)
        return (a * x, a * y)
    return a * b


def _add(a: Any, b: Any) -> Any:
    if _is_vec(a):
        (x, y), (u, v) = _vec(a), _vec(b)
        return (x + u, y + v)
    return a + b


def _sub(a: Any, b: Any) -> Any:
    if _is_vec(a):
        (x, y), (u, v) = _vec(a), _vec(b)
        return (x - u, y - v)
    return a - b


def _norm(a: Any) -> Any:
    if _is_vec(a):
        x, y = _vec(a)
        return math.hypot(x, y)
    return abs(a)


_BINARY: dict[str, Callable[[Any, Any], Any]] = {
    "+": _add, "-": _sub, "*": _mul, "/": _div,
    "=": lambda a, b: a == b, "!=": lambda a, b: a != b, "<": lambda a, b: a < b, "<=": lambda a, b: a <= b,
    ">": lambda a, b: a > b, ">=": lambda a, b: a >= b,
}


class _Compiler:
    def __init__(self, program: Program) -> None:
        self.program = program

    def expr(self, e: A.Expr, rule: "CompiledRule") -> Fn:
        params = self.program.params
        if isinstance(e, A.Num):
            value = e.value * UNIT_SCALE[e.unit]
            return lambda eng, loc: value
        if isinstance(e, A.Bool):
            b = e.value
            return lambda eng, loc: b
        if isinstance(e, A.Infinity):
            return lambda eng, loc: INFINITY
        if isinstance(e, A.Name):
            n = e.name
            if n in rule.local_names:
                return lambda eng, loc: loc[n]
            if n in self.program.states:
                return lambda eng, loc: eng.vars[n]
            constant = params[n]
            return lambda eng, loc: constant
        if isinstance(e, A.Dotted):
            base, fld = e.base, e.fields[0]
            return lambda eng, loc: eng.vars[base][fld]
        if isinstance(e, A.Mine):
            n = rule.message or ""
            return lambda eng, loc: eng.vars[n]
        if isinstance(e, A.Received):
            key = "@" + rule.field_of(e.field)
            return lambda eng, loc: loc[key]
        if isinstance(e, A.Norm):
            inner = self.expr(e.operand, rule)
            return lambda eng, loc: _norm(inner(eng, loc))
        if isinstance(e, A.Tuple):
            items = [self.expr(x, rule) for x in e.items]
            return lambda eng, loc: tuple(f(eng, loc) for f in items)
        if isinstance(e, A.Sensed):
            s = e.sensor
            if e.op == "nonzero":
                return lambda eng, loc: bool(eng.sensor_values.get(s, 0))
            limit = self.expr(e.value, rule)  # type: ignore[arg-type]
            if e.op == "above":
                return lambda eng, loc: eng.sensor_values.get(s, None) is not None and eng.sensor_values[s] > limit(eng, loc)
            return lambda eng, loc: eng.sensor_values.get(s, None) is not None and eng.sensor_values[s] < limit(eng, loc)
        if isinstance(e, A.Unary):
            inner = self.expr(e.operand, rule)
            if e.op == "not":
                return lambda eng, loc: not inner(eng, loc)
            if e.op == "-":
                return lambda eng, loc: _mul(-1, inner(eng, loc))
            if e.op == "half":
                return lambda eng, loc: _div(inner(eng, loc), 2)
            return lambda eng, loc: eng.jitter(inner(eng, loc))
        if isinstance(e, A.Binary):
            left, right = self.expr(e.left, rule), self.expr(e.right, rule)
            if e.op == "and":
                return lambda eng, loc: bool(left(eng, loc)) and bool(right(eng, loc))
            if e.op == "or":
                return lambda eng, loc: bool(left(eng, loc)) or bool(right(eng, loc))
            if e.op == "<=":
                return lambda eng, loc: left(eng, loc) <= right(eng, loc)
            if e.op == ">=":
                return lambda eng, loc: left(eng, loc) >= right(eng, loc)
            op = _BINARY[e.op]
            return lambda eng, loc: op(left(eng, loc), right(eng, loc))
        raise TypeError(f"cannot compile {e!r}")

    # ---- actions ----------------------------------------------------------------------------------------
    def action(self, a: A.Action, rule: "CompiledRule") -> Fn:
        if isinstance(a, A.Nothing):
            return lambda eng, loc: None
        if isinstance(a, A.Assign):
            value = self.expr(a.value, rule)
            target = a.target
            return lambda eng, loc: eng.assign(target, value(eng, loc), loc)
        if isinstance(a, A.Send):
            message = self.program.messages[a.message]
            if a.value is None:
                names = [f.name for f in message.fields]
                values: Fn = lambda eng, loc: [eng.vars[n] for n in names]
            elif isinstance(a.value, A.Tuple):
                items = [self.expr(x, rule) for x in a.value.items]
                values = lambda eng, loc: [f(eng, loc) for f in items]
            else:
                one = self.expr(a.value, rule)
                values = lambda eng, loc: [one(eng, loc)]
            if a.dest == "vicinity":
                dest: Fn = lambda eng, loc: AM_BROADCAST_ADDR
            elif a.dest == "myself":
                dest = lambda eng, loc: eng.mote.id
            else:
                dest = self.expr(a.dest, rule)  # type: ignore[arg-type]
            name = a.message
            return lambda eng, loc: eng.send(name, _address(dest(eng, loc)), values(eng, loc))
        if isinstance(a, A.Activate):
            target = a.rule
            return lambda eng, loc: eng.activate(target)
        if isinstance(a, A.Wait):
            duration = self.expr(a.duration, rule)
            kind = "converge" if a.kind == "converge" else "timer"
            return lambda eng, loc: (kind, max(0, int(duration(eng, loc))))
        if isinstance(a, A.Gradient):
            guides, target = a.guides, a.target
            equation = int(self.program.params[a.equation]) if isinstance(a.equation, str) else a.equation

            def gradient(eng: "RuleEngineC", loc: dict) -> None:
                items = eng.vars[guides]
                nbrs = [g["nbr"] for g in items] if items and "nbr" in items[0] else None
                loc[target] = reversed_gradient([g["aoa"] for g in items], [g["hopcount"] for g in items],
                                                eng.vars["hopcount"], equation, nbrs)
            return gradient
        if isinstance(a, A.EscapeVector):
            target = a.target
            return lambda eng, loc: ("heat", target)
        if isinstance(a, A.MoveStep):
            force = a.force
            if force in rule.local_names:
                return lambda eng, loc: ("move", _vec(loc[force]))
            return lambda eng, loc: ("move", _vec(eng.vars[force]))
        if isinstance(a, A.StopMotor):
            return lambda eng, loc: eng.stop_motor()
        if isinstance(a, A.ClearList):
            name = a.name
            return lambda eng, loc: eng.assign((name,), [], loc)
        if isinstance(a, A.Append):
            fields = [f.name for f in self.program.states[a.name].type.fields]
            items = [self.expr(x, rule) for x in a.item.items]
            name = a.name
            return lambda eng, loc: eng.assign(
                (name,), eng.vars[name] + [{k: f(eng, loc) for k, f in zip(fields, items)}], loc)
        if isinstance(a, A.If):
            cond, then = self.expr(a.condition, rule), self.action(a.then, rule)
            return lambda eng, loc: then(eng, loc) if cond(eng, loc) else None
        if isinstance(a, A.SetLeds):
            value = self.expr(a.value, rule)
            return lambda eng, loc: eng.set_leds(int(value(eng, loc)))
        if isinstance(a, A.ToggleLed):
            bit = 1 << a.led
            return lambda eng, loc: eng.set_leds(eng.mote.leds ^ bit)
        if isinstance(a, A.Dbg):
            channel, text = a.channel, a.text
            args = [self.expr(x, rule) for x in a.args]
            return lambda eng, loc: eng.mote.dbg(channel, " ".join([text] + [_show(f(eng, loc)) for f in args]) + "\n")
        raise TypeError(f"cannot compile {a!r}")


def _show(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


# ---- compiled program ------------------------------------------------------------------------------------
@dataclass
class CompiledRule:
    index: int
    name: str
    trigger: str  # boot owner receive updated sensor activate guard
    key: tuple[Any, ...]
    message: str | None = None
    fields: tuple[str, ...] = ()
    binders: tuple[str, ...] = ()
    sender: str | None = None
    angle: str | None = None
    local_names: set[str] = field(default_factory=set)
    condition: Callable[["RuleEngineC", dict], bool] | None = None
    actions: list[Fn] = field(default_factory=list)
    sensors: tuple[str, ...] = ()
    needs_timer: bool = False
    binds: bool = False  # binds names of its own (fields, sender, angle) on top of the received fields

    @property
    def is_guard(self) -> bool:
        return self.trigger == "guard"

    def field_of(self, name: str) -> str:
        return name if name in self.fields else (self.fields[0] if self.fields else name)


@dataclass
class CompiledProgram:
    program: Program
    rules: list[CompiledRule]
    by_name: dict[str, CompiledRule]
    candidates: dict[tuple[Any, ...], list[CompiledRule]]
    guards: list[CompiledRule]
    updated_watch: set[str]
    engine_class: type
    field_keys: dict[str, tuple[str, ...]] = field(default_factory=dict)


def _sensors_in(e: Any) -> list[str]:
    found: list[str] = []
    if isinstance(e, A.Sensed):
        found.append(e.sensor)
    for name in getattr(e, "__dataclass_fields__", {}):
        value = getattr(e, name)
        if isinstance(value, tuple):
            for v in value:
                found.extend(_sensors_in(v))
        elif hasattr(value, "__dataclass_fields__") and not isinstance(value, A.Span):
            found.extend(_sensors_in(value))
    return found


def compile_program(program: Program) -> CompiledProgram:
    """Compile once per program (cached on it)."""
    if program._compiled is not None:
        return program._compiled  # type: ignore[no-any-return]
    compiler = _Compiler(program)
    rules: list[CompiledRule] = []
    for index, spec in enumerate(program.rules):
        rule = spec.rule
        terms = rule.condition
        trigger = next((t for t in terms or () if isinstance(t, TRIGGERS)), None)
        if terms is None:
            kind, key = "activate", ("activate", rule.name)
        elif isinstance(trigger, A.BootTrigger):
            kind, key = "boot", ("boot",)
        elif isinstance(trigger, A.OwnerTrigger):
            kind, key = "owner", ("owner",)
        elif isinstance(trigger, A.ReceiveTrigger):
            kind, key = "receive", ("receive", trigger.message)
        elif isinstance(trigger, A.UpdatedTrigger):
            kind, key = "updated", ("updated", trigger.variable)
        else:
            kind, key = "guard", ("guard",)
        cr = CompiledRule(index, rule.name, kind, key)
        if isinstance(trigger, A.ReceiveTrigger):
            message = program.messages[trigger.message]
            cr.message = trigger.message
            cr.fields = tuple(f.name for f in message.fields)
            cr.binders, cr.sender, cr.angle = trigger.binders, trigger.sender, trigger.angle
            cr.local_names |= set(trigger.binders) | {n for n in (trigger.sender, trigger.angle) if n}
            cr.binds = bool(trigger.binders or trigger.sender or trigger.angle)
        for a in _walk_actions(rule.actions):
            if isinstance(a, (A.Gradient, A.EscapeVector)):
                cr.local_names.add(a.target)
            if isinstance(a, A.Wait):
                cr.needs_timer = True
        tests: list[Callable[[RuleEngineC, dict], Any]] = []
        for t in terms or ():
            if isinstance(t, A.UpdatedTrigger) and t.to is not None:
                to = compiler.expr(t.to, cr)
                tests.append(lambda eng, loc, to=to: loc["@value"] == to(eng, loc))
            elif not isinstance(t, TRIGGERS):
                tests.append(compiler.expr(t, cr))
        if not tests:
            cr.condition = None
        elif len(tests) == 1:
            cr.condition = tests[0]
        else:
            cr.condition = lambda eng, loc, tests=tests: all(f(eng, loc) for f in tests)
        cr.sensors = tuple(dict.fromkeys(s for t in terms or () for s in _sensors_in(t)))
        cr.actions = [compiler.action(a, cr) for a in rule.actions]
        rules.append(cr)
    guards = [r for r in rules if r.is_guard]
    keys = {r.key for r in rules if r.trigger not in ("guard", "activate")}
    candidates = {key: [r for r in rules if r.key == key or r.is_guard] for key in keys}
    updated_watch = {r.key[1] for r in rules if r.trigger == "updated"}
    for name in program.messages:
        candidates.setdefault(("receive", name), list(guards))
    compiled = CompiledProgram(program, rules, {r.name: r for r in rules}, candidates, guards, updated_watch,
                               _engine_class(program, rules),
                               {name: tuple("@" + f.name for f in m.fields) for name, m in program.messages.items()})
    program._compiled = compiled
    return compiled


def _engine_class(program: Program, rules: list[CompiledRule]) -> type:
    uses: dict[str, type] = {"Boot": Boot, "Leds": Leds}
    if program.messages:
        uses["RadioControl"] = SplitControl
    for name in program.messages:
        uses[f"Send_{name}"] = AMSend
        uses[f"Receive_{name}"] = Receive
    for r in rules:
        if r.needs_timer:
            uses[f"Timer_{r.name}"] = Timer
    for s, spec in program.sensors.items():
        uses[f"Sensor_{s}"] = Read
        if spec.period_ms:
            uses[f"SensorTimer_{s}"] = Timer
    actions = [a for spec in program.rules for a in _walk_actions(spec.rule.actions)]
    terms = [t for spec in program.rules for t in spec.rule.condition or ()]
    if any(isinstance(t, A.OwnerTrigger) for t in terms):
        uses["Owner"] = Notify
    if any(isinstance(a, (A.MoveStep, A.StopMotor)) for a in actions):
        uses["Motor"] = Motor
    if any(isinstance(a, A.EscapeVector) for a in actions):
        uses["Heat"] = HeatSourceDetector
    # event handlers are methods of the generated class (no per-mote closures): <port>_<event>
    ns: dict[str, Any] = {"uses": uses}
    for name in program.messages:
        ns[f"Receive_{name}_receive"] = lambda self, msg, payload, length, _n=name: self._receive(_n, msg, payload,
                                                                                                   length)
        ns[f"Send_{name}_sendDone"] = lambda self, msg, error, _n=name: self._sent(_n, msg, error)
    for r in rules:
        if r.needs_timer:
            ns[f"Timer_{r.name}_fired"] = lambda self, _i=r.index: self._timer(self._instances[_i])
    for s, spec in program.sensors.items():
        ns[f"Sensor_{s}_readDone"] = lambda self, error, value, _s=s: self._sensor(_s, error, value)
        if spec.period_ms:
            ns[f"SensorTimer_{s}_fired"] = lambda self, _s=s: getattr(self, f"Sensor_{_s}").read()
    return type("RuleEngineC", (RuleEngineC,), ns)


# ---- the run time ----------------------------------------------------------------------------------------
class _Instance:
    __slots__ = ("rule", "gen", "pc", "locals", "running", "waiting", "quiet")

    def __init__(self, rule: CompiledRule) -> None:
        self.rule = rule
        self.gen = 0
        self.pc = 0
        self.locals: dict = {}
        self.running = False
        self.waiting: str | None = None
        self.quiet = 0


class RuleEngineC(Component):
    """Runs one compiled program on one mote. Ports are made per program by :func:`compile_program`."""

    uses: dict = {}

    def __init__(self, mote: Any, compiled: CompiledProgram) -> None:
        super().__init__(mote, "RuleEngineC")
        self.compiled = compiled
        self.program = compiled.program
        self.vars: dict[str, Any] = {}
        self.sensor_values: dict[str, Any] = {}
        self._instances = [_Instance(r) for r in compiled.rules]
        self._executing: set[int] = set()
        self._msgs: dict[str, Message] = {}
        self._busy: dict[str, bool] = {}
        self._queue: dict[str, list[tuple[Any, ...]]] = {}
        self._senders: dict[str, Any] = {}
        self._rng = mote.rng("app")
        self._fired = mote.kernel.bus.topic("rule.fired", RuleFired)
        self._guard_truth: dict[int, bool] = {}
        self._motor_waiter: tuple[_Instance, int] | None = None
        self._cancels = 0
        self._heat_waiter: tuple[_Instance, int] | None = None
        self._converging: list[_Instance] = []
        self.sent: deque[tuple[float, str, int, tuple[Any, ...]]] = deque(maxlen=10000)  # for tests and scripts
        self.refused: deque[tuple[float, str, int, tuple[Any, ...], str]] = deque(maxlen=10000)  # (..., status)
        for name in self.program.messages:
            self._msgs[name] = Message(mote.sim.data_length)
            self._busy[name] = False
            self._queue[name] = []

    # ---- boot ------------------------------------------------------------------------------------------
    def Boot_booted(self) -> None:
        params = self.program.params
        for name, var in self.program.states.items():
            kind = var.type.kind
            if kind == "list":
                value: Any = []
            elif kind == "struct":
                value = {f.name: (0.0 if f.type == "double" else 0) for f in var.type.fields}
            else:
                value = constant(var.init, params) if var.init is not None else 0
                value = bool(value) if kind == "bool" else (float(value) if kind == "double" else int(value))
            self.vars[name] = value
            self.mote.set_state(name, _public(value))
        if self.program.messages:
            self.RadioControl.start()
        for s, spec in self.program.sensors.items():
            getattr(self, f"Sensor_{s}").read()
            if spec.period_ms:
                getattr(self, f"SensorTimer_{s}").startPeriodic(spec.period_ms)
        self.dispatch(("boot",), "boot", {})

    def RadioControl_startDone(self, error: Status) -> None:
        if error != SUCCESS:
            self.RadioControl.start()

    def RadioControl_stopDone(self, error: Status) -> None:
        pass

    def Owner_notify(self, value: Any) -> None:
        self.dispatch(("owner",), "owner", {})

    # ---- events ----------------------------------------------------------------------------------------
    def dispatch(self, key: tuple[Any, ...], trigger: str, base: dict, make: Callable[[CompiledRule], dict] | None = None
                 ) -> CompiledRule | None:
        """Offer an event to the candidate rules in file order; fire the first whose condition holds."""
        for rule in self.compiled.candidates.get(key, self.compiled.guards):
            loc = make(rule) if make is not None else dict(base)
            cond = rule.condition
            if cond is None or cond(self, loc):
                self._fire(rule, loc, trigger)
                return rule
        return None

    def _receive(self, name: str, msg: Message, payload: memoryview, length: int) -> Message:
        """Receive.receive for message type ``name``: decode, then offer it to the rules in file order."""
        message = self.program.messages[name]
        if length < message.length:
            return msg
        values = message.decode(payload)
        src = msg.src
        if src != self.mote.id and message.ranged:  # a frame from the air; the loop-back to myself is not one
            bad = message.out_of_range(values)
            if bad is not None:
                self.mote.reject(f"{name} from {src}: {bad} outside its declared range")
                return msg
        for inst in self._converging:
            if inst.waiting == "converge":
                getattr(self, f"Timer_{inst.rule.name}").startOneShot(inst.quiet)
        base = dict(zip(self.compiled.field_keys[name], values))
        if src != self.mote.id:
            base["@src"] = src
        for rule in self.compiled.candidates[("receive", name)]:
            if rule.binds:
                loc = dict(base)
                for b, v in zip(rule.binders, values):
                    loc[b] = v
                if rule.sender:
                    loc[rule.sender] = src
                if rule.angle:
                    loc[rule.angle] = msg.aoa if msg.aoa is not None else 0.0
            else:
                loc = base
            cond = rule.condition
            if cond is None or cond(self, loc):
                self._fire(rule, loc if loc is not base else dict(base), "receive")
                break
        return msg

    def _updated(self, name: str, value: Any) -> None:
        self.dispatch(("updated", name), "updated", {"@value": value})

    def _sensor(self, sensor: str, error: Status, value: Any) -> None:
        """Read.readDone of a declared sensor: store it; a guard condition turning true is a sensor event."""
        self.sensor_values[sensor] = value if error == SUCCESS else 0
        rose = False
        for rule in self.compiled.guards:
            if sensor in rule.sensors and rule.condition is not None:
                now = bool(rule.condition(self, {}))
                if now and not self._guard_truth.get(rule.index, False):
                    rose = True
                self._guard_truth[rule.index] = now
        if rose:
            self.dispatch(("sensor", sensor), "sensor", {})

    # ---- running rules ---------------------------------------------------------------------------------
    def _fire(self, rule: CompiledRule, loc: dict, trigger: str) -> None:
        if self._fired.active:
            bindings = {(k[1:] if k.startswith("@") else k): _public(v) for k, v in loc.items() if k != "@value"}
            if "src" in bindings:
                bindings["sender"] = bindings.pop("src")
            if "@value" in loc:
                bindings["value"] = _public(loc["@value"])
            self._fired.publish(RuleFired(self.mote.kernel.now, self.mote.id, rule.name, trigger, bindings))
        self._start(self._instances[rule.index], loc)

    def _start(self, inst: _Instance, loc: dict) -> None:
        inst.gen += 1
        if inst.waiting is not None:
            if inst.rule.needs_timer:
                getattr(self, f"Timer_{inst.rule.name}").stop()
            if inst in self._converging:
                self._converging.remove(inst)
        inst.waiting = None
        inst.pc = 0
        inst.locals = loc
        inst.running = True
        self._run(inst)

    def _run(self, inst: _Instance) -> None:
        actions = inst.rule.actions
        index = inst.rule.index
        self._executing.add(index)
        gen = inst.gen
        try:
            while inst.pc < len(actions):
                act = actions[inst.pc]
                inst.pc += 1
                request = act(self, inst.locals)
                if inst.gen != gen:  # restarted by its own action (deferred activations make this rare)
                    return
                if request is not None:
                    self._suspend(inst, request)
                    return
            inst.running = False
        finally:
            self._executing.discard(index)

    def _suspend(self, inst: _Instance, request: tuple[Any, ...]) -> None:
        kind = request[0]
        if kind in ("timer", "converge"):
            inst.waiting = kind
            if kind == "converge":
                inst.quiet = request[1]
                self._converging.append(inst)
            getattr(self, f"Timer_{inst.rule.name}").startOneShot(request[1])
        elif kind == "send":
            inst.waiting = "send"
            self._queue[request[1]].append((inst, inst.gen) + tuple(request[2:]))
        elif kind == "move":
            dx, dy = request[1]
            inst.waiting = "move"
            self._motor_waiter = (inst, inst.gen)
            status = self.Motor.move(float(dx), float(dy))
            if status != SUCCESS:
                self.mote.dbg("rules", f"{inst.rule.name}: Motor.move({dx:g}, {dy:g}) returned {_name(status)}\n")
                self._motor_waiter = None
                inst.waiting = None
                self.mote.schedule(0, self._resume, inst, inst.gen, priority=Priority.TASK)
        elif kind == "heat":
            inst.waiting = "heat"
            inst.locals["@heat"] = request[1]
            self._heat_waiter = (inst, inst.gen)
            status = self.Heat.read()
            if status == EBUSY:
                return  # a reading is already on its way: this rule takes it
            if status != SUCCESS:
                self.mote.dbg("rules", f"{inst.rule.name}: HeatSourceDetector.read() returned {_name(status)}\n")
                self._heat_waiter = None
                inst.locals[request[1]] = (0.0, 0.0)
                self.mote.schedule(0, self._resume, inst, inst.gen, priority=Priority.TASK)

    def _resume(self, inst: _Instance, gen: int) -> None:
        if inst.gen == gen:
            inst.waiting = None
            self._run(inst)

    def _timer(self, inst: _Instance) -> None:
        """The rule's own timer fired: a timed wait is over."""
        if inst.waiting in ("timer", "converge"):
            if inst in self._converging:
                self._converging.remove(inst)
            inst.waiting = None
            self._run(inst)

    def Motor_moveDone(self, error: Status) -> None:
        if error == ECANCEL and self._cancels:
            self._cancels -= 1  # the answer to our own stop: its rule has already ended
            return
        waiter, self._motor_waiter = self._motor_waiter, None
        if waiter is not None and waiter[0].gen == waiter[1] and waiter[0].waiting == "move":
            waiter[0].waiting = None
            if error == ECANCEL:  # somebody else stopped the motor: the rule driving it ends
                waiter[0].running = False
                return
            self._run(waiter[0])

    def Heat_readDone(self, error: Status, vector: Any) -> None:
        waiter, self._heat_waiter = self._heat_waiter, None
        if waiter is not None and waiter[0].gen == waiter[1] and waiter[0].waiting == "heat":
            inst = waiter[0]
            ex, ey = vector if error == SUCCESS and vector is not None else (0.0, 0.0)
            inst.locals[inst.locals.pop("@heat")] = (float(ex), float(ey))
            inst.waiting = None
            self._run(inst)

    # ---- effects ---------------------------------------------------------------------------------------
    def activate(self, name: str) -> None:
        inst = self._instances[self.compiled.by_name[name].index]
        if inst.rule.index in self._executing:
            self.mote.schedule(0, self._activate_now, inst, priority=Priority.TASK)
        else:
            self._activate_now(inst)

    def _activate_now(self, inst: _Instance) -> None:
        self._fire(inst.rule, {}, "activate")

    def assign(self, target: tuple[str, ...], value: Any, loc: dict) -> None:
        name = target[0]
        var = self.program.states[name]
        kind = var.type.kind
        if len(target) > 1:
            new = dict(self.vars[name])
            new[target[1]] = value
            value = new
        elif kind == "struct":
            x, y = _vec(value)
            a, b = (f.name for f in var.type.fields[:2])
            value = {a: x, b: y}
        elif kind in ("integer", "long"):
            value = int(value)
        elif kind == "double":
            value = float(value)
        elif kind == "bool":
            value = bool(value)
        old = self.vars.get(name)
        self.vars[name] = value
        if old == value and kind != "list":
            return
        src = loc.get("@src")
        self.mote.set_state(name, _public(value), src)
        if name == self.program.leds:
            self.Leds.set(int(value) & 0x7)
        if name in self.compiled.updated_watch:
            self.mote.schedule(0, self._updated, name, value, priority=Priority.TASK)

    def jitter(self, bound: Any) -> int:
        return int(self._rng.integers(0, max(1, int(bound))))

    def set_leds(self, value: int) -> None:
        self.Leds.set(value & 0x7)

    def stop_motor(self) -> None:
        """``stop the motor engine``: the rule waiting for the step ends now; the ECANCEL that follows is ignored."""
        waiter, self._motor_waiter = self._motor_waiter, None
        if waiter is not None:
            if waiter[0].gen == waiter[1] and waiter[0].waiting == "move":
                waiter[0].waiting = None
                waiter[0].running = False
            self._cancels += 1
        self.Motor.stop()

    def send(self, name: str, dest: int, values: list[Any]) -> tuple[Any, ...] | None:
        """Send now, or, while this message type's sender is busy, suspend the rule until it is free."""
        payload = self.program.messages[name].encode(values)
        if self._busy[name]:
            return ("send", name, dest, payload, tuple(values))
        self._transmit(name, dest, payload, tuple(values))
        return None

    def _transmit(self, name: str, dest: int, payload: bytes, values: tuple[Any, ...]) -> None:
        """AMSend.send; only an accepted send is recorded as sent (a radio still off answers EOFF, an address
        outside 16 bits EINVAL: the message is dropped, as a TinyOS application ignoring the status would)."""
        msg = self._msgs[name]
        sender = getattr(self, f"Send_{name}")
        view = sender.getPayload(msg, len(payload))
        view[:] = payload
        status = sender.send(dest, msg, len(payload))
        if status == SUCCESS:
            self._busy[name] = True
            self.sent.append((self.mote.sim.now, name, dest, values))
        else:
            self.refused.append((self.mote.sim.now, name, dest, values, _name(status)))

    def _sent(self, name: str, msg: Message, error: Status) -> None:
        """AMSend.sendDone: the sender is free; a rule waiting to send goes next."""
        self._busy[name] = False
        queue = self._queue[name]
        while queue:
            inst, gen, dest, payload, values = queue.pop(0)
            if inst.gen == gen and inst.waiting == "send":
                self._transmit(name, dest, payload, values)
                inst.waiting = None
                self._run(inst)
                break


def _address(value: Any) -> int:
    """A computed destination as an integer; NaN and infinities are no address (-1: the send fails with EINVAL)."""
    if isinstance(value, float) and not math.isfinite(value):
        return -1
    return int(value)


def _name(status: Any) -> str:
    return getattr(status, "name", str(status))


def _public(value: Any) -> Any:
    """A JSON-serialisable copy (lists of dicts, tuples as lists)."""
    if isinstance(value, dict):
        return {k: _public(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_public(v) for v in value]
    return value


# ---- wiring ----------------------------------------------------------------------------------------------
def wire_program(w: Wiring, program: Program, motor: type | None = None, heat_detector: type | None = None,
                 motor_args: tuple[Any, ...] = (), heat_args: tuple[Any, ...] = ()) -> RuleEngineC:
    """Instantiate the rule engine for ``program`` on the mote being wired and connect every port it uses."""
    compiled = compile_program(program)
    engine: RuleEngineC = w.new(compiled.engine_class, compiled)
    uses = compiled.engine_class.uses
    w.connect(engine.Boot, w.singleton(MainC).Boot)
    w.connect(engine.Leds, w.singleton(LedsC).Leds)
    if "RadioControl" in uses:
        w.connect(engine.RadioControl, w.singleton(ActiveMessageC).SplitControl)
    for name, message in program.messages.items():
        w.connect(getattr(engine, f"Send_{name}"), w.new(AMSenderC, message.am_type).AMSend)
        w.connect(getattr(engine, f"Receive_{name}"), w.new(AMReceiverC, message.am_type).Receive)
    for port in uses:
        if port.startswith("Timer_") or port.startswith("SensorTimer_"):
            w.connect(getattr(engine, port), w.new(TimerMilliC).Timer)
    for s in program.sensors:
        w.connect(getattr(engine, f"Sensor_{s}"), w.new(SensorC, s).Read)
    if "Owner" in uses:
        w.connect(engine.Owner, w.new(ExternalEventC, "owner").Notify)
    if "Motor" in uses:
        if motor is None:
            from motesim.nesc import WiringError

            raise WiringError("this rule program moves the robot: give RuleRobotAppC a motor component class")
        w.connect(engine.Motor, _provided(w.new(motor, *motor_args), Motor))
    if "Heat" in uses:
        if heat_detector is None:
            from motesim.nesc import WiringError

            raise WiringError("this rule program reads the heat-source detector: give RuleRobotAppC a "
                              "heat_detector component class")
        w.connect(engine.Heat, _provided(w.new(heat_detector, *heat_args), HeatSourceDetector))
    return engine


def _provided(component: Component, interface: type) -> Any:
    """The port of ``component`` that provides ``interface`` (whatever the provider named it)."""
    for name, iface in component.provides.items():
        if iface is interface:
            return component.port(name)
    from motesim.nesc import WiringError

    raise WiringError(f"{component.label} provides no {interface.__name__}")
