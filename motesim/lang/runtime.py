"""The rule engine at run time, one component per mote (docs/rule-language.md has the full story):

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

from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Callable, NamedTuple, cast

from motesim.events import RuleFailure, RuleFired
from motesim.kernel.core import Priority
from motesim.lang.errors import RuleFault
from motesim.lang.guards import MAX_ACTIVATION_DEPTH, Watchdog
from motesim.lang.model import CONVERT, MAX_PERIOD, MAX_RETRY_DELAY, array_zero, constant, convert_array, to_int, zero
from motesim.lang.values import ListView, TableView, address, entry_copies, public, status_name, vec
from motesim.nesc import EBUSY, ECANCEL, ENOACK, SUCCESS, Component, Status
from motesim.radio.message import Message

if TYPE_CHECKING:
    from motesim.lang.compiler import CompiledProgram, CompiledRule


class _Pending:
    """A send held by the mote: waiting in its type's outbox, on the radio, or at the head of its queue for its
    retry delay or for a route (attempts so far). ``route`` (a destination ``named by E``) gives ``dest`` anew
    each time the send is handed to the radio; ``delay`` the wait before each retry."""

    __slots__ = ("name", "dest", "payload", "values", "ack", "retries", "attempts", "waiter", "route", "delay",
                 "computed")

    def __init__(self, name: str, dest: int, payload: bytes, values: tuple[Any, ...], ack: bool, retries: int,
                 route: Callable[[Any, dict], Any] | None = None, delay: Callable[[Any, dict], Any] | None = None,
                 computed: list[tuple[int, Callable[[Any], Any], Callable[[Any, dict], Any]]] | None = None
                 ) -> None:
        self.name = name
        self.dest = dest
        self.payload = payload
        self.values = values
        self.ack = ack
        self.retries = retries
        self.attempts = 0
        self.waiter: tuple[_Instance, int] | None = None  # the rule suspended until this send is handed over
        self.route = route
        self.delay = delay
        self.computed = computed  # fields ``computed at send``: (position, store, value), at each hand-over


class SendOutcome(NamedTuple):
    """How a send ended: ``status`` SUCCESS (acknowledged, when asked), ENOACK, EBUSY (the queue was full), ECANCEL
    (withdrawn by a restart, or the radio stopped), EOFF, EINVAL, ESIZE or FAIL; ``time`` in seconds."""

    time: float
    message: str
    dest: int
    values: tuple[Any, ...]
    status: str
    attempts: int


LOG_LIMIT = 10000  # records kept (at least) in each of an engine's send logs


class _Log:
    """The last :data:`LOG_LIMIT` records of one kind, ``width`` fields each, stored flat in one list: in a large
    flood every mote logs a few sends, and a ``deque(maxlen=...)`` of tuples per mote and log cost about a kilobyte
    per mote before the first record."""

    __slots__ = ("width", "items")

    def __init__(self, width: int) -> None:
        self.width = width
        self.items: list[Any] = []

    def add(self, *fields: Any) -> None:
        items = self.items
        items.extend(fields)
        if len(items) >= 2 * LOG_LIMIT * self.width:
            del items[: LOG_LIMIT * self.width]

    def records(self) -> list[tuple[Any, ...]]:
        items, width = self.items[-LOG_LIMIT * self.width :], self.width
        return [tuple(items[i : i + width]) for i in range(0, len(items), width)]


class ReceivePlan(NamedTuple):
    """What a reception of one message type needs, fixed by the compiled program: the type (``name``, its
    declaration and payload length), the locals its fields bind (``@field``) and the rules offered it, in order."""

    name: str
    message: Any
    length: int
    keys: tuple[str, ...]
    rules: list[CompiledRule]


# A rule instance that is not running holds no bindings: the last firing's locals (a dictionary of 200 bytes or
# so per rule, ~800 bytes per mote in a flood) are dropped when it ends. Read-only, so a write fails loudly.
_NO_LOCALS = cast("dict[str, Any]", MappingProxyType({}))


class _Instance:
    __slots__ = ("rule", "gen", "pc", "locals", "running", "waiting", "quiet", "until")

    def __init__(self, rule: CompiledRule) -> None:
        self.rule = rule
        self.gen = 0
        self.pc = 0
        self.locals: dict[str, Any] = _NO_LOCALS
        self.running = False
        self.waiting: str | None = None
        self.quiet = 0
        self.until: int | None = None
        """A bounded converge wait (``quiet for D, at most L``): its end on the rule timer's clock (binary ms)."""


class RuleEngineC(Component):
    """Runs one compiled program on one mote. Ports are made per program by :func:`compile_program`."""

    # Slots, not the instance dictionary: with its ports, an engine has over 30 attributes, past what a shared-key
    # dictionary holds, and every engine would get a private dictionary (docs/performance.md, memory per mote).
    __slots__ = ("compiled", "program", "vars", "sensor_values", "_instances", "_executing", "_msgs", "_inflight",
                 "_outbox", "_holding", "_held", "_radio_ready", "_rng", "_fired", "_guard_truth", "_motor_waiter", "_cancels",
                 "_heat_waiter", "_converging", "_sent_log", "_refused_log", "_outcome_log", "table_refused",
                 "_failed", "_watchdog")

    def __init__(self, mote: Any, compiled: CompiledProgram) -> None:
        super().__init__(mote, "RuleEngineC")
        self.compiled = compiled
        self.program = compiled.program
        self.vars: dict[str, Any] = {}
        self.sensor_values: dict[str, Any] = {}
        self._instances = [_Instance(r) for r in compiled.rules]
        self._executing = 0  # the rules running now (on the call stack), one bit per rule: an empty set is 216 B
        self._msgs: dict[str, Message] = {}
        self._inflight: dict[str, _Pending | None] = {}  # per message type: the send its AMSenderC holds
        self._outbox: dict[str, list[_Pending]] = {}  # per message type: sends waiting for that sender (a list:
        # short, bounded by the send queue, 56 bytes empty against a deque's 760)
        self._holding: dict[str, str] = {}  # per message type whose head send waits for its RetryTimer: why ("retry"
        # delay, or "no route"); that send keeps its type's sender (``_inflight``) until the timer fires
        self._held = 0  # sends held by the mote (waiting or on the radio), at most compiled.send_queue
        self._radio_ready = False  # RadioControl.startDone(SUCCESS) seen: sends before it wait in the queue
        self._rng = mote.rng("app")
        self._fired = mote.kernel.bus.topic("rule.fired", RuleFired)
        self._failed = mote.kernel.bus.topic("rule.error", RuleFailure)
        self._guard_truth: dict[int, bool] = {}
        self._motor_waiter: tuple[_Instance, int] | None = None
        self._cancels = 0
        self._heat_waiter: tuple[_Instance, int] | None = None
        self._converging: list[_Instance] = []
        self._sent_log: _Log | None = None  # the send logs, made on their first record (see the properties)
        self._refused_log: _Log | None = None
        self._outcome_log: _Log | None = None
        self.table_refused: dict[str, int] = {}  # entries a full table did not take, per table
        self._watchdog = Watchdog(mote.id)  # firings per instant, activation depth (motesim.lang.guards)
        for name in self.program.messages:
            self._msgs[name] = Message(mote.sim.data_length)
            self._inflight[name] = None
            self._outbox[name] = []

    # ---- the send logs, for tests and scripts (the last LOG_LIMIT records each) -------------------------------
    @property
    def sent(self) -> list[tuple[float, str, int, tuple[Any, ...]]]:
        """Each accepted send's first attempt: (time in s, message, destination, values)."""
        return self._sent_log.records() if self._sent_log is not None else []

    @property
    def refused(self) -> list[tuple[float, str, int, tuple[Any, ...], str]]:
        """Each send the queue or the radio refused: (time in s, message, destination, values, status)."""
        return self._refused_log.records() if self._refused_log is not None else []

    @property
    def pending(self) -> list[tuple[str, int, tuple[Any, ...], str]]:
        """The sends the mote holds now, in queue order per message type: (message, destination, values, where),
        ``where`` one of ``radio`` (on the air or waiting for its sendDone), ``retry`` (waiting for its retry
        delay), ``no route`` (its destination ``named by`` is no mote address) or ``queued`` (behind others; the
        destination of a send ``named by`` is -1 until it is resolved)."""
        held = []
        for name in self._outbox:
            head = self._inflight[name]
            if head is not None:
                held.append((name, head.dest, head.values, self._holding.get(name, "radio")))
            held.extend((name, p.dest, p.values, "queued") for p in self._outbox[name])
        return held

    @property
    def outcomes(self) -> list[SendOutcome]:
        """Every send's final outcome."""
        return [SendOutcome(*r) for r in self._outcome_log.records()] if self._outcome_log is not None else []

    def _log(self, name: str, width: int, *fields: Any) -> None:
        log = getattr(self, name)
        if log is None:
            log = _Log(width)
            setattr(self, name, log)
        log.add(*fields)

    # ---- boot ------------------------------------------------------------------------------------------
    def Boot_booted(self) -> None:
        params = self.program.params
        for name, var in self.program.states.items():
            kind = var.type.kind
            if kind == "list":
                value: Any = []
            elif kind == "table":
                value = {}
            elif kind == "struct":
                value = {f.name: zero(f.type) for f in var.type.fields}
            elif kind == "array":
                value = array_zero(var.type.fields[0])
            else:
                value = CONVERT[kind](constant(var.init, params) if var.init is not None else 0)
            self.vars[name] = value
            if kind == "table":
                self.mote.state[name] = TableView(value)
                self._table_changed(name, {})
            else:
                self.mote.set_state(name, public(value))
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
            return
        self._radio_ready = True
        for name in self._outbox:
            self._drain(name)

    def RadioControl_stopDone(self, error: Status) -> None:
        pass

    def Owner_notify(self, value: Any) -> None:
        self.dispatch(("owner",), "owner", {})

    def Unowned_notify(self, value: Any) -> None:
        self.dispatch(("unowned",), "unowned", {})

    # ---- events ----------------------------------------------------------------------------------------
    def dispatch(self, key: tuple[Any, ...], trigger: str, base: dict, make: Callable[[CompiledRule], dict] | None = None
                 ) -> CompiledRule | None:
        """Offer an event to the candidate rules in file order; fire the first whose condition holds."""
        for rule in self.compiled.candidates.get(key, self.compiled.guards):
            loc = make(rule) if make is not None else dict(base)
            cond = rule.condition
            try:
                if cond is None or cond(self, loc):
                    self._fire(rule, loc, trigger)
                    return rule
            except RuleFault as fault:  # in the condition: the event goes to no rule
                self._fault(rule, fault)
                return None
        return None

    def _receive(self, plan: ReceivePlan, msg: Message, payload: memoryview, length: int) -> Message:
        """Receive.receive (or Snoop.receive) for the message type of ``plan``: decode, then offer it to the rules
        in file order."""
        message = plan.message
        if length < plan.length:
            return msg
        values = message.decode(payload)
        src = msg.src
        me = self.mote.id
        if src != me and message.ranged:  # a frame from the air; the loop-back to myself is not one
            bad = message.out_of_range(values)
            if bad is not None:
                self.mote.reject(f"{plan.name} from {src}: {bad} outside its declared range")
                return msg
        if self._converging:
            for inst in self._converging:
                if inst.waiting == "converge":
                    timer = getattr(self, f"Timer_{inst.rule.name}")
                    if inst.until is None:
                        timer.startOneShot(inst.quiet)
                    else:
                        timer.startOneShot(max(0, min(inst.quiet, inst.until - timer.getNow())))
        base = dict(zip(plan.keys, values))
        if src != me:
            base["@src"] = src
        for rule in plan.rules:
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
            try:
                if cond is None or cond(self, loc):
                    self._fire(rule, loc, "receive")  # base is this reception's own: the rule may keep it
                    break
            except RuleFault as fault:  # in the condition: no rule takes the message
                self._fault(rule, fault)
                break
        return msg

    def _updated(self, name: str, value: Any) -> None:
        self.dispatch(("updated", name), "updated", {"@value": value})

    def _sensor(self, sensor: str, error: Status, value: Any) -> None:
        """Read.readDone of a declared sensor: store it; a guard condition turning true is a sensor event."""
        self.sensor_values[sensor] = reading = value if error == SUCCESS else 0
        rose = False
        for rule in self.compiled.guards:
            if sensor in rule.sensors and rule.condition is not None:
                try:
                    now = bool(rule.condition(self, {}))
                except RuleFault as fault:
                    self._fault(rule, fault)
                    now = False
                if now and not self._guard_truth.get(rule.index, False):
                    rose = True
                self._guard_truth[rule.index] = now
        if rose:
            self.dispatch(("sensor", sensor), "sensor", {})
        edges = self.compiled.edges.get(sensor)
        if edges:
            self._edges(edges, reading)

    def _edges(self, rules: list[CompiledRule], reading: Any) -> None:
        """The edge triggers on a sensor that got a reading: each rule whose ``rises above E`` (``falls below E``)
        became true with it is offered its own event (with the guards, in file order)."""
        crossed = []
        for rule in rules:
            _, op, limit = rule.edge  # type: ignore[misc]
            try:
                now = bool(reading > limit(self, {}) if op == "rises" else reading < limit(self, {}))
            except RuleFault as fault:
                self._fault(rule, fault)
                now = False
            if now and not self._guard_truth.get(rule.index, False):
                crossed.append(rule)
            self._guard_truth[rule.index] = now
        for rule in crossed:
            self.dispatch(rule.key, "sensor", {})

    # ---- running rules ---------------------------------------------------------------------------------
    def _fire(self, rule: CompiledRule, loc: dict, trigger: str) -> None:
        if self._fired.active:
            bindings = {(k[1:] if k.startswith("@") else k): public(v) for k, v in loc.items() if k != "@value"}
            if "src" in bindings:
                bindings["sender"] = bindings.pop("src")
            if "@value" in loc:
                bindings["value"] = public(loc["@value"])
            self._fired.publish(RuleFired(self.mote.kernel.now, self.mote.id, rule.name, trigger, bindings))
        self._watchdog.fired(rule.name, self.mote.kernel.now)
        inst = self._instances[rule.index]
        if not rule.actions and inst.waiting is None:
            # ``do nothing`` (a flood's Ignore, most firings): what _start then _run leave, without the two calls
            inst.gen += 1
            inst.pc = 0
            inst.running = False
            inst.locals = _NO_LOCALS
            return
        self._start(inst, loc)

    def _start(self, inst: _Instance, loc: dict) -> None:
        inst.gen += 1
        if inst.waiting == "send":
            self._withdraw(inst)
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
        if not actions:  # ``do nothing``: the most common firing of a flood (Ignore)
            inst.running = False
            inst.locals = _NO_LOCALS
            return
        bit = 1 << inst.rule.index
        self._executing |= bit
        gen = inst.gen
        try:
            while inst.pc < len(actions):
                act = actions[inst.pc]
                inst.pc += 1
                request = act(self, inst.locals)
                if inst.gen != gen:  # restarted by its own action (deferred activations make this rare)
                    return
                if request is not None:
                    if request[0] == "jump":
                        inst.pc = request[1]
                        continue
                    self._suspend(inst, request)
                    return
            inst.running = False
            inst.locals = _NO_LOCALS
        except RuleFault as fault:  # a run-time error of the program: this firing ends here, the mote goes on
            if inst.gen == gen:
                inst.running = False
                inst.locals = _NO_LOCALS
            self._fault(inst.rule, fault)
        finally:
            self._executing &= ~bit

    def _fault(self, rule: CompiledRule | str, fault: RuleFault) -> None:
        """A run-time error of the program in ``rule`` (or in what a send evaluates when it leaves, ``send of M``):
        counted (``mote.rule_errors``, ``Simulation.stats()["rule_errors"]``), published on ``rule.error``, told
        on dbg channel ``rules``."""
        name = rule if isinstance(rule, str) else rule.name
        where = str(fault.span) if fault.span is not None else ""
        self.mote.rule_errors += 1
        self.mote.dbg("rules", f"{name}: {where + ': ' if where else ''}{fault}\n")
        if self._failed.active:
            self._failed.publish(RuleFailure(self.mote.kernel.now, self.mote.id, name, str(fault), where))

    def _suspend(self, inst: _Instance, request: tuple[Any, ...]) -> None:
        kind = request[0]
        if kind in ("timer", "converge"):
            inst.waiting = kind
            timer = getattr(self, f"Timer_{inst.rule.name}")
            if kind == "converge":
                inst.quiet = request[1]
                inst.until = timer.getNow() + request[2] if len(request) > 2 else None
                self._converging.append(inst)
            timer.startOneShot(request[1] if len(request) == 2 else min(request[1], request[2]))
        elif kind == "send":
            inst.waiting = "send"
            request[1].waiter = (inst, inst.gen)
        elif kind == "move":
            dx, dy = request[1]
            inst.waiting = "move"
            self._motor_waiter = (inst, inst.gen)
            status = self.Motor.move(float(dx), float(dy))
            if status != SUCCESS:
                self.mote.dbg("rules", f"{inst.rule.name}: Motor.move({dx:g}, {dy:g}) returned {status_name(status)}\n")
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
                self.mote.dbg("rules", f"{inst.rule.name}: HeatSourceDetector.read() returned {status_name(status)}\n")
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
    def activate(self, name: str, args: dict[str, Any] | None = None) -> None:
        """``activate rule X`` (``args``: the values of X's parameters, ``activate rule X(a, b)``)."""
        inst = self._instances[self.compiled.by_name[name].index]
        guard = self._watchdog
        if self._executing >> inst.rule.index & 1 or guard.depth >= MAX_ACTIVATION_DEPTH:
            self.mote.schedule(0, self._activate_now, inst, args, priority=Priority.TASK)
        else:
            guard.depth += 1
            try:
                self._activate_now(inst, args)
            finally:
                guard.depth -= 1

    def _activate_now(self, inst: _Instance, args: dict[str, Any] | None = None) -> None:
        self._fire(inst.rule, dict(args) if args else {}, "activate")

    def assign(self, target: tuple[str, ...], value: Any, loc: dict) -> None:
        name = target[0]
        var = self.program.states[name]
        kind = var.type.kind
        if len(target) > 1:
            new = dict(self.vars[name])
            new[target[1]] = CONVERT[next(f.type for f in var.type.fields if f.name == target[1])](value)
            value = new
        elif kind == "struct":
            x, y = vec(value)
            a, b = var.type.fields[:2]
            value = {a.name: CONVERT[a.type](x), b.name: CONVERT[b.type](y)}
        elif kind == "array":
            value = convert_array(var.type.fields[0], value)  # a copy, each element converted
        elif kind == "list":
            value = list(value)  # the variable's own list: append changes it in place
        else:
            value = CONVERT[kind](value)  # integers wrap to their width (two's complement)
        old = self.vars.get(name)
        self.vars[name] = value
        if old == value and kind != "list":
            return
        src = loc.get("@src")
        self.mote.set_state(name, public(value), src)
        if name == self.program.leds:
            self.Leds.set(int(value) & 0x7)
        if name in self.compiled.updated_watch:
            self.mote.schedule(0, self._updated, name, value, priority=Priority.TASK)

    def assign_index(self, name: str, index: Any, fld: str | None, value: Any, loc: dict, span: Any) -> None:
        """``a[i] := E`` / ``a[i].q := E`` on an array state variable: an index outside it is a fault; else the
        array with that element changed is assigned (published, update events) as a whole."""
        items = self.vars[name]
        if index.__class__ is not int or not 0 <= index < len(items):
            raise RuleFault(f"index {index} is outside {name}[0..{len(items) - 1}]", span)
        new = list(items)
        if fld is None:
            new[index] = value
        else:
            new[index] = dict(new[index])
            new[index][fld] = value
        self.assign((name,), new, loc)

    def append(self, name: str, item: dict[str, Any], loc: dict) -> None:
        """``append <...> to L list``: in place, in constant time; ``mote.state`` holds a live
        :class:`~motesim.lang.values.ListView` of the list, copied only for a ``mote.state`` subscriber."""
        items = self.vars[name]
        items.append(item)
        view = self.mote.state.get(name)
        if not isinstance(view, ListView) or not view.views(items):
            self.mote.state[name] = ListView(items)
        self.mote.state_changed_in_place(name, loc.get("@src"), lambda: public(items))
        if name in self.compiled.updated_watch:
            self.mote.schedule(0, self._updated, name, list(items), priority=Priority.TASK)

    # ---- tables ----------------------------------------------------------------------------------------
    def store(self, name: str, entry: dict[str, Any], evict: tuple[str, str] | None, loc: dict) -> None:
        """Insert or replace the entry with ``entry``'s key. A full table with no entry of that key evicts the
        entry with the least/greatest field named by ``evict``, or (without ``evict``) keeps what it holds: the
        entry is not stored, counted in ``table_refused`` and told on dbg channel ``rules``. The status (``the
        store status``, ``loc["@stored"]``) is SUCCESS when the entry is in the table afterwards, else ENOMEM."""
        table = self.vars[name]
        ref = self.program.states[name].type
        key = entry[ref.key]  # type: ignore[index]
        loc["@stored"] = 0
        if key not in table and len(table) >= ref.capacity:
            if evict is None:
                loc["@stored"] = int(Status.ENOMEM)
                self.table_refused[name] = self.table_refused.get(name, 0) + 1
                self.mote.dbg("rules", f"table {name} is full ({ref.capacity} entries): entry {key} not stored\n")
                return
            del table[self.best(name, evict[0], evict[1])[ref.key]]  # type: ignore[index]
        if table.get(key) == entry:
            return
        table[key] = entry
        self._table_changed(name, loc)

    def remove(self, name: str, key: Any, loc: dict) -> None:
        if self.vars[name].pop(key, None) is not None:
            self._table_changed(name, loc)

    def clear_table(self, name: str, loc: dict) -> None:
        if self.vars[name]:
            self.vars[name].clear()
            self._table_changed(name, loc)

    def best(self, name: str, order: str, by: str, span: Any = None) -> dict[str, Any]:
        """The entry with the least (greatest) ``by``, the first in table order among equals; an empty table has
        none, a fault of the program (``span`` where it was read)."""
        table = self.vars[name]
        if not table:
            raise RuleFault(f"table {name} is empty: it has no entry with the {order} {by}", span)
        entries = iter(table.values())
        found = next(entries)
        for entry in entries:
            if (entry[by] < found[by]) if order == "least" else (entry[by] > found[by]):
                found = entry
        return found  # type: ignore[no-any-return]

    def zero_entry(self, name: str) -> dict[str, Any]:
        return {f.name: zero(f.type) for f in self.program.states[name].type.fields}

    def _table_changed(self, name: str, loc: dict) -> None:
        """Publish a table that changed: its ``mote.state`` value is a :class:`TableView` of the live table, so the
        entries are copied only for a ``mote.state`` subscriber."""
        table = self.vars[name]
        self.mote.state_changed_in_place(name, loc.get("@src"), lambda: entry_copies(table))

    # ---- timers ----------------------------------------------------------------------------------------
    def start_timer(self, name: str, period: Any, periodic: bool) -> None:
        """Timer.startPeriodic / startOneShot of a named timer, the period in binary ms: truncated to an integer
        and kept within what a 32-bit timer takes (a periodic timer at least 1 ms, a one-shot at least 0; NaN
        is 0), so no value a rule computes stops the mote or its clock."""
        dt = min(MAX_PERIOD, max(1 if periodic else 0, to_int(period)))
        timer = getattr(self, f"NamedTimer_{name}")
        if periodic:
            timer.startPeriodic(dt)
        else:
            timer.startOneShot(dt)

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

    # ---- sends: the mote's send queue, acknowledgements, retries, outcomes --------------------------------
    def send(self, name: str, dest: int, values: list[Any], loc: dict, ack: bool = False, retries: int = 0,
             queued: bool = False, route: Callable[[Any, dict], Any] | None = None,
             delay: Callable[[Any, dict], Any] | None = None,
             computed: list[tuple[int, Callable[[Any], Any], Callable[[Any, dict], Any]]] | None = None
             ) -> tuple[Any, ...] | None:
        """Hand a message to the mote's send queue. It goes to its AMSenderC at once when that is free and the
        radio has started; else it waits in the queue, and a ``send`` (not ``queue``) suspends the rule until it has
        been handed over. A full queue refuses the send with EBUSY (a failed outcome, never silent). The status the
        action got is ``loc["@sent"]`` (``the send status``; for a waiting send, set when it is handed over).
        ``route`` (a destination ``named by E``) replaces ``dest``: it is evaluated at each hand-over."""
        pending = _Pending(name, dest, self.program.messages[name].encode(values), tuple(values), ack, retries,
                           route, delay, computed)
        if self._held >= self.compiled.send_queue:
            if route is not None:
                pending.dest = address(self._late(pending, route, -1))  # where it would have gone, for the record
            self._log("_refused_log", 5, self.mote.sim.now, name, pending.dest, pending.values, "EBUSY")
            self._finish(pending, EBUSY, held=False)
            loc["@sent"] = int(EBUSY)
            return None
        self._held += 1
        if self._inflight[name] is None and self._radio_ready:
            loc["@sent"] = int(self._hand_over(pending))
            return None
        self._outbox[name].append(pending)
        loc["@sent"] = 0
        return None if queued else ("send", pending)

    def _hand_over(self, pending: _Pending) -> Status:
        """AMSend.send (after PacketAcknowledgements.requestAck/noAck where the type uses acks); only an accepted
        send is recorded as sent. A refusal (a radio still off answers EOFF, an address outside 16 bits EINVAL) is
        the send's final outcome. A destination ``named by E`` is evaluated now; when it is no mote address (a
        parent of -1: no route) the send stays at the head of its queue, holding its type's sender, and E is
        evaluated again after ``no_route_retry`` ms (SUCCESS: the send is not refused)."""
        name = pending.name
        if pending.computed is not None:
            try:
                values = list(pending.values)
                for i, store, value in pending.computed:
                    values[i] = store(value(self, {}))
            except RuleFault as fault:  # the message goes as it was last computed
                self._fault(f"send of {name}", fault)
            else:
                pending.values = tuple(values)
                pending.payload = self.program.messages[name].encode(values)
        if pending.route is not None:
            pending.dest = address(self._late(pending, pending.route, -1))
            if not 0 <= pending.dest <= 0xFFFF:
                self.mote.dbg("rules", f"{name} to {pending.dest}: no route, evaluated again in "
                              f"{self.compiled.no_route_retry} ms\n")
                self._hold(pending, "no route", self.compiled.no_route_retry)
                return SUCCESS
        msg = self._msgs[name]
        sender = getattr(self, f"Send_{name}")
        payload = pending.payload
        view = sender.getPayload(msg, len(payload))
        view[:] = payload
        if name in self.compiled.acked:
            acks = getattr(self, f"Acks_{name}")
            acks.requestAck(msg) if pending.ack else acks.noAck(msg)
        status = sender.send(pending.dest, msg, len(payload))
        pending.attempts += 1
        if status == SUCCESS:
            self._inflight[name] = pending
            if pending.attempts == 1:
                self._log("_sent_log", 4, self.mote.sim.now, name, pending.dest, pending.values)
            return SUCCESS
        self._log("_refused_log", 5, self.mote.sim.now, name, pending.dest, pending.values, status_name(status))
        self._finish(pending, status)
        return status

    def _late(self, pending: _Pending, value: Callable[[Any, dict], Any], otherwise: Any) -> Any:
        """An expression a send evaluates when it leaves (``named by E``, a retry delay): a fault there is reported
        and ``otherwise`` taken (a destination: no route, -1; a delay: 0)."""
        try:
            return value(self, {})
        except RuleFault as fault:
            self._fault(f"send of {pending.name}", fault)
            return otherwise

    def _hold(self, pending: _Pending, why: str, delay: Any) -> None:
        """Keep ``pending`` at the head of its type's queue (its sender stays taken) until RetryTimer fires after
        ``delay`` ms (0..65535, truncated; NaN is 0)."""
        self._inflight[pending.name] = pending
        self._holding[pending.name] = why
        getattr(self, f"RetryTimer_{pending.name}").startOneShot(min(MAX_RETRY_DELAY, max(0, to_int(delay))))

    def _retry(self, name: str) -> None:
        """RetryTimer.fired: the held head send is handed to the radio again (its destination evaluated anew);
        when that ends it, the next waiting send of its type goes."""
        pending = self._inflight[name]
        if self._holding.pop(name, None) is None or pending is None:
            return
        self._inflight[name] = None
        if self._hand_over(pending) != SUCCESS:
            self._drain(name)

    def _sent(self, name: str, msg: Message, error: Status) -> None:
        """AMSend.sendDone: retry a failed attempt while retries are left (no ack when one was asked for is a
        failure, offered as a ``not acknowledged`` event where a rule waits for one) — at once, or after the send's
        retry delay — else settle the outcome; then the next waiting send of this type goes to the sender."""
        pending, self._inflight[name] = self._inflight[name], None
        if pending is not None:
            acked = pending.ack and getattr(self, f"Acks_{name}").wasAcked(msg)
            ok = error == SUCCESS and (acked or not pending.ack)
            noack = ("sent", name, "noack")
            if error == SUCCESS and pending.ack and not acked and noack in self.compiled.outcome_keys:
                self.mote.schedule(0, self._outcome, noack, pending, ENOACK, pending.dest, pending.attempts,
                                   priority=Priority.TASK)  # before a delayed retry leaves: it may re-route it
            if ok:
                self._finish(pending, SUCCESS)
            elif pending.attempts <= pending.retries:
                if pending.delay is not None:
                    self._hold(pending, "retry", self._late(pending, pending.delay, 0))
                    return
                if self._hand_over(pending) == SUCCESS:
                    return
            else:
                self._finish(pending, ENOACK if error == SUCCESS else error)
        self._drain(name)

    def _drain(self, name: str) -> None:
        """Hand the sends waiting for message type ``name`` to its sender until one is accepted."""
        outbox = self._outbox[name]
        while outbox and self._inflight[name] is None:
            waiting = outbox.pop(0)
            status = self._hand_over(waiting)
            waiter, waiting.waiter = waiting.waiter, None
            if waiter is not None and waiter[0].gen == waiter[1] and waiter[0].waiting == "send":
                waiter[0].waiting = None
                waiter[0].locals["@sent"] = int(status)
                self._run(waiter[0])

    def _withdraw(self, inst: _Instance) -> None:
        """A rule restarted while its send waited: that message is withdrawn (outcome ECANCEL)."""
        for outbox in self._outbox.values():
            for pending in outbox:
                if pending.waiter is not None and pending.waiter[0] is inst:
                    outbox.remove(pending)
                    self._finish(pending, ECANCEL)
                    return

    def _finish(self, pending: _Pending, status: Status, held: bool = True) -> None:
        """A send's final outcome: logged in ``outcomes``, and offered to the rules when one waits for it."""
        if held:
            self._held -= 1
        self._log("_outcome_log", 6, self.mote.sim.now, pending.name, pending.dest, pending.values, status_name(status),
                  pending.attempts)
        key = ("sent", pending.name, "ok" if status == SUCCESS else "fails")
        if key in self.compiled.outcome_keys:
            self.mote.schedule(0, self._outcome, key, pending, status, pending.dest, pending.attempts,
                               priority=Priority.TASK)

    def _outcome(self, key: tuple[str, str, str], pending: _Pending, status: Status, dest: int, attempts: int
                 ) -> None:
        """Offer a send's outcome (or one unacknowledged attempt's) to the rules, with the destination and the
        number of attempts as they were when it happened."""
        base = dict(zip(self.compiled.field_keys[pending.name], pending.values))
        base.update({"@dest": dest, "@status": int(status), "@attempts": attempts})

        def bind(rule: CompiledRule) -> dict:
            loc = dict(base)
            loc.update(zip(rule.binders, pending.values))
            for local, value in ((rule.sender, dest), (rule.status, int(status)), (rule.attempts, attempts)):
                if local:
                    loc[local] = value
            return loc
        self.dispatch(key, "sent", base, bind)
