"""The compiler: a checked :class:`~motesim.lang.model.Program` becomes a rule-engine component (nesC-like) and
its dispatch tables. Expressions and actions compile to Python closures over the syntax tree (never eval/exec);
the run time is :mod:`motesim.lang.runtime`, the wiring :mod:`motesim.lang.wiring`.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass, field
from typing import Any, Callable, assert_never, cast

from motesim.lang import ast as A
from motesim.lang.builtins import reversed_gradient
from motesim.lang.errors import RuleFault
from motesim.lang.model import (CONVERT, INFINITY, LOCAL_WRAP, NO_ROUTE_RETRY_DEFAULT, SEND_QUEUE_DEFAULT, UNIT_SCALE,
                                WRAP, Program, convert_array, no_route_retry, send_queue_size, zero)
from motesim.lang.runtime import ReceivePlan, RuleEngineC
from motesim.radio.message import AM_BROADCAST_ADDR
from motesim.lang.values import BINARY, address, div, mul, norm, show, vec
from motesim.robot.interfaces import HeatSourceDetector, Motor
from motesim.nesc import Status
from motesim.tos import AMSend, Boot, Leds, Notify, PacketAcknowledgements, Read, Receive, SplitControl, Timer

Fn = Callable[[RuleEngineC, dict[str, Any]], Any]


_COMPARE: dict[str, Callable[[Any, Any], Any]] = {"=": operator.eq, "!=": operator.ne, "<": operator.lt,
                                                   "<=": operator.le, ">": operator.gt, ">=": operator.ge}
_SCALAR_ARITHMETIC: dict[str, Callable[[Any, Any], Any]] = {"+": operator.add, "-": operator.sub, "*": operator.mul}


class _Compiler:
    """One ``match`` per purpose: :meth:`expr` turns an expression into a closure, :meth:`action` an action."""

    def __init__(self, program: Program) -> None:
        self.program = program

    def expr(self, e: A.Expr, rule: CompiledRule) -> Fn:
        match e:
            case A.Num(value=number, unit=unit):
                scaled = number * UNIT_SCALE[unit]
                return lambda eng, loc: scaled
            case A.Bool(value=truth):
                return lambda eng, loc: truth
            case A.Infinity():
                return lambda eng, loc: INFINITY
            case A.Name(name=n):
                if n in rule.local_names:
                    return lambda eng, loc: loc[n]
                if n in self.program.states:
                    return lambda eng, loc: eng.vars[n]
                param = self.program.params[n]
                return lambda eng, loc: param
            case A.Dotted(base=base, fields=fields):
                fld = fields[0]
                if base in rule.local_names:
                    return lambda eng, loc: loc[base][fld]
                return lambda eng, loc: eng.vars[base][fld]
            case A.Mine():
                mine = rule.message or ""
                return lambda eng, loc: eng.vars[mine]
            case A.Received(field=received):
                key = "@" + rule.field_of(received)
                return lambda eng, loc: loc[key]
            case A.MyId():
                return lambda eng, loc: eng.mote.id
            case A.StatusCode(name=code):
                status = int(Status[code])
                return lambda eng, loc: status
            case A.SendStatus():
                return lambda eng, loc: loc.get("@sent", 0)
            case A.StoreStatus():
                return lambda eng, loc: loc.get("@stored", 0)
            case A.Reading(sensor=sensor):
                return lambda eng, loc: eng.sensor_values.get(sensor, 0)
            case A.Now():
                return lambda eng, loc: eng.mote.kernel.now // eng.mote.sim.timer_tick
            case A.Index(base=base, index=i_expr, field=fld):
                array = self._array_of(base, rule)
                index = self.expr(i_expr, rule)
                if base in rule.local_names:
                    return _element(lambda eng, loc: loc[base], index, fld, base, e.span)
                return _element(lambda eng, loc: eng.vars[base], index, fld, base, e.span)
            case A.Convert(type=kind, operand=operand):
                conv, inner = CONVERT[kind], self.expr(operand, rule)
                return lambda eng, loc: conv(inner(eng, loc))
            case A.Norm(operand=operand):
                inner = self.expr(operand, rule)
                if self._scalar(operand, rule):  # norm of a number is its absolute value
                    return lambda eng, loc: abs(inner(eng, loc))
                return lambda eng, loc: norm(inner(eng, loc))
            case A.Tuple(items=items):
                parts = [self.expr(x, rule) for x in items]
                return lambda eng, loc: tuple(f(eng, loc) for f in parts)
            case A.Sensed():
                return self._sensed(e, rule)
            case A.Unary(op=op, operand=operand):
                inner = self.expr(operand, rule)
                if op == "not":
                    return lambda eng, loc: not inner(eng, loc)
                if op == "-":
                    return lambda eng, loc: mul(-1, inner(eng, loc))
                if op == "half":
                    return lambda eng, loc: div(inner(eng, loc), 2)
                return lambda eng, loc: eng.jitter(inner(eng, loc))
            case A.Binary(op=op, left=l_expr, right=r_expr):
                left, right = self.expr(l_expr, rule), self.expr(r_expr, rule)
                if op == "and":
                    return lambda eng, loc: bool(left(eng, loc)) and bool(right(eng, loc))
                if op == "or":
                    return lambda eng, loc: bool(left(eng, loc)) or bool(right(eng, loc))
                binary = self._operator(op, l_expr, r_expr, rule)
                known = self._constant(r_expr, rule)
                if known and not (op in ("/", "%") and not known[0]):  # the common ``X <= 1``, ``mine - 2``: the
                    c = known[0]  # constant captured, one closure call less (a division by a constant 0 faults)
                    if op == "<=":
                        return lambda eng, loc: left(eng, loc) <= c
                    if op == ">=":
                        return lambda eng, loc: left(eng, loc) >= c
                    return lambda eng, loc: binary(left(eng, loc), c)
                if op == "<=":
                    return lambda eng, loc: left(eng, loc) <= right(eng, loc)
                if op == ">=":
                    return lambda eng, loc: left(eng, loc) >= right(eng, loc)
                if op in ("/", "%"):
                    return _located(binary, left, right, r_expr.span)
                return lambda eng, loc: binary(left(eng, loc), right(eng, loc))
            case A.TableEntry() | A.Field() | A.TableSize() | A.Member() | A.TableIs():
                return self._table_expr(e, rule)
            case A.TimerRunning(timer=timer):
                port = f"NamedTimer_{timer}"
                return lambda eng, loc: bool(getattr(eng, port).isRunning())
        assert_never(e)

    def _array_of(self, name: str, rule: CompiledRule) -> A.FieldDef | None:
        """The declaration of the array ``name`` names in ``rule`` (a state variable, or a local bound to a received
        array field), None when unknown here (a local copy of an array made by ``let``)."""
        if name in rule.local_names:
            return rule.arrays.get(name)
        var = self.program.states.get(name)
        return var.type.fields[0] if var is not None and var.type.kind == "array" else None

    # ---- specialisation: what the compiler knows of an expression before it runs ------------------------------
    def _constant(self, e: A.Expr, rule: CompiledRule) -> tuple[Any] | None:
        """``(value,)`` when ``e`` is the same on every evaluation (a number, INFINITY, TRUE/FALSE, a parameter)."""
        match e:
            case A.Num(value=number, unit=unit):
                return (number * UNIT_SCALE[unit],)
            case A.Infinity():
                return (INFINITY,)
            case A.Bool(value=truth):
                return (truth,)
            case A.Name(name=n) if n not in rule.local_names and n not in self.program.states:
                return (self.program.params[n],)
        return None

    def _scalar(self, e: A.Expr, rule: CompiledRule) -> bool:
        """Whether ``e`` is always a number (never a vector: a pair or a struct), so that the arithmetic of
        :mod:`motesim.lang.values` reduces to Python's operators."""
        match e:
            case A.Num() | A.Infinity() | A.Norm():
                return True
            case A.Received(field=received) if rule.message in self.program.messages:
                name = rule.field_of(received)
                fields = self.program.messages[rule.message].fields  # type: ignore[index]
                return any(f.name == name and f.type in CONVERT for f in fields)
            case A.Mine() if rule.message in self.program.states:
                return self.program.states[rule.message].type.kind in CONVERT  # type: ignore[index]
            case A.Name(name=n) if n not in rule.local_names:
                if n in self.program.states:
                    return self.program.states[n].type.kind in CONVERT
                return not isinstance(self.program.params.get(n), (tuple, dict))
            case A.Binary(op="+" | "-" | "*", left=l_expr, right=r_expr):
                return self._scalar(l_expr, rule) and self._scalar(r_expr, rule)
        return False

    def _operator(self, op: str, l_expr: A.Expr, r_expr: A.Expr, rule: CompiledRule) -> Callable[[Any, Any], Any]:
        """The function of a binary operator: Python's own for +, - and * of two numbers and for comparisons
        (the same results as :data:`~motesim.lang.values.BINARY`, without its vector checks), else BINARY's."""
        if op in _COMPARE:
            return _COMPARE[op]
        if op in _SCALAR_ARITHMETIC and self._scalar(l_expr, rule) and self._scalar(r_expr, rule):
            return _SCALAR_ARITHMETIC[op]
        return BINARY[op]

    # ---- tables -------------------------------------------------------------------------------------------
    def _key(self, table: str, key: A.Expr, rule: CompiledRule) -> Fn:
        """The key expression, wrapped to the key field's width (a key is stored that way)."""
        ref = self.program.states[table].type
        wrap = WRAP[next(f.type for f in ref.fields if f.name == ref.key)]
        inner = self.expr(key, rule)
        return lambda eng, loc: wrap(inner(eng, loc))

    def _table_expr(self, e: A.TableEntry | A.Field | A.TableSize | A.Member | A.TableIs, rule: CompiledRule) -> Fn:
        match e:
            case A.TableEntry(table=table, key=None, order=order, by=by):
                span = e.span
                return lambda eng, loc: dict(eng.best(table, order or "least", by or "", span))
            case A.TableEntry(table=table, key=k_expr):  # a missing key: a fresh zero entry, to fill and store
                key = self._key(table, k_expr, rule)  # type: ignore[arg-type]
                return lambda eng, loc: dict(eng.vars[table].get(key(eng, loc)) or eng.zero_entry(table))
            case A.Field(of=A.TableEntry(table=table, key=None, order=order, by=by), field=fld):
                span = e.span
                return lambda eng, loc: eng.best(table, order or "least", by or "", span)[fld]
            case A.Field(of=A.TableEntry(table=table, key=k_expr), field=fld):
                return _entry(table, self._key(table, k_expr, rule), fld, e.span)  # type: ignore[arg-type]
            case A.TableSize(table=table) if table in rule.local_names:
                return lambda eng, loc: len(loc[table])
            case A.TableSize(table=table):
                return lambda eng, loc: len(eng.vars[table])
            case A.Member(key=k_expr, table=table):
                key = self._key(table, k_expr, rule)
                return lambda eng, loc: key(eng, loc) in eng.vars[table]
            case A.TableIs(table=A.Name(name=table), what="full"):
                capacity = self.program.states[table].type.capacity
                return lambda eng, loc: len(eng.vars[table]) >= capacity
            case A.TableIs(table=A.Name(name=table)):
                return lambda eng, loc: not eng.vars[table]
        raise TypeError(f"cannot compile table expression {e!r}")

    def _store(self, a: A.Store, rule: CompiledRule) -> Fn:
        ref = self.program.states[a.table].type
        table, evict = a.table, a.evict
        if isinstance(a.item, A.Tuple):
            fields = [(f.name, CONVERT[f.type], self.expr(x, rule)) for f, x in zip(ref.fields, a.item.items)]
            return lambda eng, loc: eng.store(table, {n: conv(f(eng, loc)) for n, conv, f in fields}, evict, loc)
        entry = self.expr(a.item, rule)
        return lambda eng, loc: eng.store(table, dict(entry(eng, loc)), evict, loc)

    def _sensed(self, e: A.Sensed, rule: CompiledRule) -> Fn:
        s = e.sensor
        if e.op == "nonzero" or e.value is None:
            return lambda eng, loc: bool(eng.sensor_values.get(s, 0))
        limit = self.expr(e.value, rule)
        if e.op == "above":
            return lambda eng, loc: eng.sensor_values.get(s, None) is not None and eng.sensor_values[s] > limit(eng, loc)
        return lambda eng, loc: eng.sensor_values.get(s, None) is not None and eng.sensor_values[s] < limit(eng, loc)

    # ---- actions ----------------------------------------------------------------------------------------
    def body(self, actions: tuple[A.Action, ...], rule: CompiledRule) -> list[Fn]:
        """A rule body as one flat list: branches become jumps (a step returning ``("jump", pc)``), so a waiting
        action inside a branch resumes where it stopped."""
        out: list[Fn] = []
        self._emit(actions, rule, out)
        return out

    def _emit(self, actions: tuple[A.Action, ...], rule: CompiledRule, out: list[Fn]) -> None:
        for a in actions:
            match a:
                case A.Block(actions=inner):
                    self._emit(inner, rule, out)
                case A.ForEach(var=var, table=table, body=body) if self._array_of(table, rule) is not None:
                    snap, pos = f"@each{len(out)}", f"@at{len(out)}"
                    out.append(_array_start(_local(table) if table in rule.local_names else _state(table), snap, pos))
                    test_at = len(out)
                    out.append(_jump(0))  # placeholder, replaced below
                    self._emit((body,), rule, out)
                    out.append(_jump(test_at))
                    out[test_at] = _each_next(var, snap, pos, len(out))
                case A.ForEach(var=var, table=table, body=body):
                    # the loop's snapshot and position live in the rule's locals, so a wait in the body resumes
                    rule.entry_tables[var] = table
                    snap, pos = f"@each{len(out)}", f"@at{len(out)}"
                    out.append(_each_start(table, snap, pos))
                    test_at = len(out)
                    out.append(_jump(0))  # placeholder, replaced below
                    self._emit((body,), rule, out)
                    out.append(_jump(test_at))
                    out[test_at] = _each_next(var, snap, pos, len(out))
                case A.If(condition=c_expr, then=then, otherwise=otherwise):
                    cond = self.expr(c_expr, rule)
                    test_at = len(out)
                    out.append(cond)  # placeholder, replaced below
                    self._emit((then,), rule, out)
                    if otherwise is not None:
                        skip_at = len(out)
                        out.append(cond)
                        self._emit((otherwise,), rule, out)
                        out[skip_at] = _jump(len(out))
                    out[test_at] = _jump_unless(cond, skip_at + 1 if otherwise is not None else len(out))
                case A.Nothing():  # no step at all: ``do nothing`` (Ignore, Impassable) fires and ends at once
                    pass
                case _:
                    out.append(self.action(a, rule))

    def action(self, a: A.Action, rule: CompiledRule) -> Fn:
        match a:
            case A.Nothing():
                return lambda eng, loc: None
            case A.Assign(target=target, value=v_expr, index=i_expr) if i_expr is not None:
                value, index = self.expr(v_expr, rule), self.expr(i_expr, rule)
                fld = target[1] if len(target) > 1 else None
                name, span = target[0], a.span
                if name in rule.local_names:
                    array = rule.arrays[name]
                    conv = CONVERT[next(x.type for x in array.fields if x.name == fld) if fld else array.type]
                    return _set_local_element(name, index, fld, conv, value, span)
                return lambda eng, loc: eng.assign_index(name, index(eng, loc), fld, value(eng, loc), loc, span)
            case A.Assign(target=target, value=v_expr):
                value = self.expr(v_expr, rule)
                if len(target) == 1 and target[0] in rule.local_names:
                    return _set_local(target[0], value, rule.local_kinds.get(target[0]))
                if target[0] in rule.local_names:  # a field of a local entry
                    ref = self.program.states[rule.entry_tables[target[0]]].type
                    conv = CONVERT[next(f.type for f in ref.fields if f.name == target[1])]
                    return _set_local_field(target[0], target[1], conv, value)
                return lambda eng, loc: eng.assign(target, value(eng, loc), loc)
            case A.Let(name=local, value=v_expr, type=kind):
                # which table a local entry belongs to, as the checker scoped it: emission follows the text, so a
                # name bound again in another branch is resolved there
                if isinstance(v_expr, A.TableEntry):
                    rule.entry_tables[local] = v_expr.table
                elif isinstance(v_expr, A.Name) and v_expr.name in rule.entry_tables:
                    rule.entry_tables[local] = rule.entry_tables[v_expr.name]
                if kind is None:
                    rule.local_kinds.pop(local, None)
                else:
                    rule.local_kinds[local] = kind
                copied = self._array_of(v_expr.name, rule) if isinstance(v_expr, A.Name) else None
                if copied is not None:  # a local copy of an array
                    rule.arrays[local] = copied
                    return _set_local(local, _copy_array(copied, self.expr(v_expr, rule)), None)
                rule.arrays.pop(local, None)
                return _set_local(local, self.expr(v_expr, rule), kind)
            case A.Send():
                return self._send(a, rule)
            case A.Activate(rule=activated, args=()):
                return lambda eng, loc: eng.activate(activated)
            case A.Activate(rule=activated, args=args):
                binds = [(name, _param_conversion(kind), self.expr(x, rule))
                         for (name, kind), x in zip(self.program.rule(activated).rule.params, args)]
                return lambda eng, loc: eng.activate(activated, {n: conv(f(eng, loc)) for n, conv, f in binds})
            case A.Wait(kind="converge", duration=d_expr, limit=l_expr) if l_expr is not None:
                duration, limit = self.expr(d_expr, rule), self.expr(l_expr, rule)
                return lambda eng, loc: ("converge", max(0, int(duration(eng, loc))), max(0, int(limit(eng, loc))))
            case A.Wait(kind=wait_kind, duration=d_expr):
                duration = self.expr(d_expr, rule)
                kind = "converge" if wait_kind == "converge" else "timer"
                return lambda eng, loc: (kind, max(0, int(duration(eng, loc))))
            case A.Gradient():
                return self._gradient(a)
            case A.EscapeVector(target=escape):
                return lambda eng, loc: ("heat", escape)
            case A.MoveStep(force=force):
                if force in rule.local_names:
                    return lambda eng, loc: ("move", vec(loc[force]))
                return lambda eng, loc: ("move", vec(eng.vars[force]))
            case A.StopMotor():
                return lambda eng, loc: eng.stop_motor()
            case A.ClearList(name=cleared, kind="table"):
                return lambda eng, loc: eng.clear_table(cleared, loc)
            case A.ClearList(name=cleared):
                return lambda eng, loc: eng.assign((cleared,), [], loc)
            case A.Append(item=item, name=listed):
                fields = [(f.name, CONVERT[f.type], self.expr(x, rule))
                          for f, x in zip(self.program.states[listed].type.fields, item.items)]
                return lambda eng, loc: eng.append(listed, {k: conv(f(eng, loc)) for k, conv, f in fields}, loc)
            case A.Store():
                return self._store(a, rule)
            case A.StartTimer(timer=timer, period=p_expr, periodic=periodic):
                period = self.expr(p_expr, rule)
                return lambda eng, loc: eng.start_timer(timer, period(eng, loc), periodic)
            case A.StopTimer(timer=timer):
                port = f"NamedTimer_{timer}"
                return lambda eng, loc: getattr(eng, port).stop()
            case A.Remove(key=k_expr, table=table):
                key = self._key(table, k_expr, rule)
                return lambda eng, loc: eng.remove(table, key(eng, loc), loc)
            case A.If() | A.Block() | A.ForEach():
                raise TypeError(f"branches are compiled by body(), not as one action: {a!r}")
            case A.SetLeds(value=v_expr):
                leds = self.expr(v_expr, rule)
                return lambda eng, loc: eng.set_leds(int(leds(eng, loc)))
            case A.ToggleLed(led=led):
                bit = 1 << led
                return lambda eng, loc: eng.set_leds(eng.mote.leds ^ bit)
            case A.Dbg(channel=channel, text=text, args=args):
                shown = [self.expr(x, rule) for x in args]
                return lambda eng, loc: eng.mote.dbg(channel, " ".join([text] + [show(f(eng, loc)) for f in shown]) + "\n")
        assert_never(a)

    def _send(self, a: A.Send, rule: CompiledRule) -> Fn:
        message = self.program.messages[a.message]
        values: Fn
        if a.value is None:
            names = [f.name for f in message.fields]
            arrays = [(i, f) for i, f in enumerate(message.fields) if f.length]
            values = lambda eng, loc: [eng.vars[n] for n in names]
            if arrays:  # an array state variable goes as a copy
                values = _copying(values, arrays)
        else:  # each value stored into its field: integers wrap to the field's width (what travels, and is recorded)
            items = [(_store_into(f), self.expr(x, rule)) for f, x in zip(
                message.fields, a.value.items if isinstance(a.value, A.Tuple) else (a.value,))]
            values = lambda eng, loc: [conv(f(eng, loc)) for conv, f in items]
        dest: Fn
        if a.dest == "vicinity":
            dest = lambda eng, loc: AM_BROADCAST_ADDR
        elif a.dest == "myself":
            dest = lambda eng, loc: eng.mote.id
        elif isinstance(a.dest, str):
            raise TypeError(f"cannot compile destination {a.dest!r}")
        else:
            dest = self.expr(a.dest, rule)
        name = a.message
        if not (a.ack or a.retries or a.queued or a.late or a.delay is not None or a.computed):  # the paper's sends
            return lambda eng, loc: eng.send(name, address(dest(eng, loc)), values(eng, loc), loc)
        ack, queued = a.ack, a.queued
        retries = int(self.program.params[a.retries]) if isinstance(a.retries, str) else a.retries
        delay = self.expr(a.delay, rule) if a.delay is not None else None
        computed = self._computed(a, rule) or None
        if a.late:  # resolved by the send queue, each time the message is handed to the radio
            return lambda eng, loc: eng.send(name, -1, values(eng, loc), loc, ack, retries, queued, dest, delay,
                                             computed)
        return lambda eng, loc: eng.send(name, address(dest(eng, loc)), values(eng, loc), loc, ack, retries, queued,
                                         None, delay, computed)

    def _computed(self, a: A.Send, rule: CompiledRule) -> list[tuple[int, Callable[[Any], Any], Fn]]:
        """The fields ``computed at send``: (position, the store into the field, its value), evaluated by the send
        queue each time the message is handed to the radio."""
        fields = self.program.messages[a.message].fields
        items = a.value.items if isinstance(a.value, A.Tuple) else (a.value,) if a.value is not None else None
        out = []
        for name in a.computed:
            i = next(j for j, f in enumerate(fields) if f.name == name)
            value = self.expr(items[i], rule) if items is not None else _state(name)
            out.append((i, _STORE.get(fields[i].type, _same), value))
        return out

    def _gradient(self, a: A.Gradient) -> Fn:
        guides, target = a.guides, a.target
        equation = int(self.program.params[a.equation]) if isinstance(a.equation, str) else a.equation

        def gradient(eng: RuleEngineC, loc: dict[str, Any]) -> None:
            items = eng.vars[guides]
            nbrs = [g["nbr"] for g in items] if items and "nbr" in items[0] else None
            loc[target] = reversed_gradient([g["aoa"] for g in items], [g["hopcount"] for g in items],
                                            eng.vars["hopcount"], equation, nbrs)
        return gradient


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
    entry_tables: dict[str, str] = field(default_factory=dict)  # local entry -> its table (filled while compiling)
    local_kinds: dict[str, str] = field(default_factory=dict)  # typed local -> its type (filled while compiling)
    condition: Callable[["RuleEngineC", dict], bool] | None = None
    actions: list[Fn] = field(default_factory=list)
    sensors: tuple[str, ...] = ()
    needs_timer: bool = False
    binds: bool = False  # binds names of its own (fields, sender, angle) on top of the received fields
    status: str | None = None  # a send outcome's bound status and number of attempts (``sender`` is its dest)
    attempts: str | None = None
    arrays: dict[str, A.FieldDef] = field(default_factory=dict)
    """Locals bound to an array (a received array field, a parameter-free ``let`` of one): its declaration."""
    edge: tuple[str, str, Fn] | None = None
    """``when sensed S rises above E`` / ``falls below E``: (sensor, "rises" or "falls", E)."""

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
    engine_class: type[RuleEngineC]
    field_keys: dict[str, tuple[str, ...]] = field(default_factory=dict)
    outcome_keys: frozenset[tuple[Any, ...]] = frozenset()
    """The send outcomes some rule waits for, ``("sent", message, "ok" | "fails")``: only these are dispatched."""
    acked: frozenset[str] = frozenset()
    """Message types some send asks to be acknowledged (their engine ports include ``Acks_<type>``)."""
    snooped: frozenset[str] = frozenset()
    """Message types some rule snoops (their engine ports include ``Snoop_<type>``)."""
    send_queue: int = SEND_QUEUE_DEFAULT
    no_route_retry: int = NO_ROUTE_RETRY_DEFAULT
    """ms a message whose destination ``named by E`` is no address waits at the head before E is evaluated again."""
    edges: dict[str, list[CompiledRule]] = field(default_factory=dict)
    """Per sensor, the rules with an edge trigger on it (``when sensed S rises above E``), in file order."""


def _sensors_in(e: Any) -> list[str]:
    return [x.sensor for x in A.walk_expr(e) if isinstance(x, (A.Sensed, A.Reading))]


def compile_program(program: Program) -> CompiledProgram:
    """Compile once per program (cached on it)."""
    if program._compiled is not None:
        return program._compiled  # type: ignore[no-any-return]
    compiler = _Compiler(program)
    rules: list[CompiledRule] = []
    for index, spec in enumerate(program.rules):
        rule = spec.rule
        terms = rule.condition
        trigger = next((t for t in terms or () if isinstance(t, A.TRIGGERS)), None)
        kind, key = _dispatch_key(rule, trigger)
        cr = CompiledRule(index, rule.name, kind, key)
        for pname, pkind in rule.params:
            cr.local_names.add(pname)
            if pkind is not None:
                cr.local_kinds[pname] = pkind
        if isinstance(trigger, A.SensorEdge):
            cr.edge = (trigger.sensor, trigger.op, compiler.expr(trigger.value, cr))
        if isinstance(trigger, A.ReceiveTrigger):
            message = program.messages[trigger.message]
            cr.message = trigger.message
            cr.fields = tuple(f.name for f in message.fields)
            cr.binders, cr.sender, cr.angle = trigger.binders, trigger.sender, trigger.angle
            cr.arrays.update((b, f) for b, f in zip(trigger.binders, message.fields) if f.length)
            cr.local_names |= set(trigger.binders) | {n for n in (trigger.sender, trigger.angle) if n}
            cr.binds = bool(trigger.binders or trigger.sender or trigger.angle)
        elif isinstance(trigger, A.SentTrigger):
            cr.message = trigger.message
            cr.fields = tuple(f.name for f in program.messages[trigger.message].fields)
            cr.binders, cr.sender = trigger.binders, trigger.dest
            cr.status, cr.attempts = trigger.status, trigger.attempts
            cr.local_names |= set(trigger.binders) | {n for n in (trigger.dest, trigger.status, trigger.attempts) if n}
        for a in A.walk_actions(rule.actions):
            if isinstance(a, (A.Gradient, A.EscapeVector)):
                cr.local_names.add(a.target)
            if isinstance(a, A.Let):
                cr.local_names.add(a.name)
            if isinstance(a, A.ForEach):
                cr.local_names.add(a.var)
            if isinstance(a, A.Wait):
                cr.needs_timer = True
        tests: list[Callable[[RuleEngineC, dict], Any]] = []
        for t in terms or ():
            if isinstance(t, A.UpdatedTrigger) and t.to is not None:
                tests.append(_updated_to(compiler.expr(t.to, cr)))
            elif not isinstance(t, A.TRIGGERS):
                tests.append(compiler.expr(t, cr))
        if not tests:
            cr.condition = None
        elif len(tests) == 1:
            cr.condition = tests[0]
        else:
            cr.condition = lambda eng, loc, tests=tests: all(f(eng, loc) for f in tests)
        cr.sensors = tuple(dict.fromkeys(s for t in terms or () for s in _sensors_in(t)))
        cr.actions = compiler.body(rule.actions, cr)
        rules.append(cr)
    guards = [r for r in rules if r.is_guard]
    keys = {r.key for r in rules if r.trigger not in ("guard", "activate")}
    candidates = {key: [r for r in rules if r.key == key or r.is_guard] for key in keys}
    updated_watch = {r.key[1] for r in rules if r.trigger == "updated"}
    for name in program.messages:
        candidates.setdefault(("receive", name), list(guards))
    sends = [a for spec in program.rules for a in A.walk_actions(spec.rule.actions) if isinstance(a, A.Send)]
    acked = frozenset(a.message for a in sends if a.ack)
    timed = frozenset(a.message for a in sends if a.late or a.delay is not None)
    snooped = frozenset(r.key[1] for r in rules if r.trigger == "snoop")
    field_keys = {name: tuple("@" + f.name for f in m.fields) for name, m in program.messages.items()}
    plans = {(kind, name): ReceivePlan(name, m, m.length, field_keys[name], candidates[(kind, name)])
             for name, m in program.messages.items() for kind in ("receive", "snoop") if (kind, name) in candidates}
    compiled = CompiledProgram(program, rules, {r.name: r for r in rules}, candidates, guards, updated_watch,
                               _engine_class(program, rules, acked, snooped, timed, plans), field_keys,
                               frozenset(r.key for r in rules if r.trigger == "sent"), acked, snooped,
                               send_queue_size(program.params), no_route_retry(program.params))
    for r in rules:
        if r.edge is not None:
            compiled.edges.setdefault(r.edge[0], []).append(r)
    program._compiled = compiled
    return compiled


_STORE = {**WRAP, "bool": bool}


def _same(value: Any) -> Any:
    return value


def _copying(values: Fn, arrays: list[tuple[int, A.FieldDef]]) -> Fn:
    def copy(eng: RuleEngineC, loc: dict[str, Any]) -> list[Any]:
        out = values(eng, loc)
        for i, f in arrays:
            out[i] = convert_array(f, out[i])
        return out  # type: ignore[no-any-return]
    return copy


def _store_into(f: A.FieldDef) -> Callable[[Any], Any]:
    """How a value is stored into a message field: integers wrap to its width; an array is copied, element by
    element converted."""
    if f.length:
        return lambda v: convert_array(f, v)
    return _STORE.get(f.type, _same)


def _element(array: Fn, index: Fn, fld: str | None, name: str, span: A.Span) -> Fn:
    """``a[i]`` / ``a[i].q``: an index outside the array is a fault of the program."""
    def element(eng: RuleEngineC, loc: dict[str, Any]) -> Any:
        items, i = array(eng, loc), index(eng, loc)
        if i.__class__ is not int or not 0 <= i < len(items):
            raise RuleFault(f"index {i} is outside {name}[0..{len(items) - 1}]", span)
        return items[i] if fld is None else items[i][fld]
    return element


def _set_local_element(name: str, index: Fn, fld: str | None, conv: Callable[[Any], Any], value: Fn,
                       span: A.Span) -> Fn:
    def set_element(eng: RuleEngineC, loc: dict[str, Any]) -> None:
        items, i = loc[name], index(eng, loc)
        if i.__class__ is not int or not 0 <= i < len(items):
            raise RuleFault(f"index {i} is outside {name}[0..{len(items) - 1}]", span)
        if fld is None:
            items[i] = conv(value(eng, loc))
        else:
            items[i] = dict(items[i])
            items[i][fld] = conv(value(eng, loc))
    return set_element


def _array_start(source: Fn, snap: str, pos: str) -> Fn:
    def start(eng: RuleEngineC, loc: dict[str, Any]) -> None:
        loc[snap] = [dict(e) if isinstance(e, dict) else e for e in source(eng, loc)]
        loc[pos] = 0
    return start


def _copy_array(array: A.FieldDef, value: Fn) -> Fn:
    return lambda eng, loc: convert_array(array, value(eng, loc))


def _local(name: str) -> Fn:
    return lambda eng, loc: loc[name]


def _state(name: str) -> Fn:
    return lambda eng, loc: eng.vars[name]


def _param_conversion(kind: str | None) -> Callable[[Any], Any]:
    """How an argument of ``activate rule X(...)`` is stored into its parameter: as into a local of the parameter's
    type (integers wrap to its width), and an untyped one as an untyped local (a 64-bit integer)."""
    if kind is not None:
        return CONVERT[kind]
    return lambda v: LOCAL_WRAP(v) if v.__class__ is int else v


def _set_local(name: str, value: Fn, kind: str | None = None) -> Fn:
    """A local takes its value: converted to its stated type (integers wrap) when it has one; else a local
    integer is 64-bit (it wraps there, so no loop grows it without bound)."""
    if kind is not None:
        conv = CONVERT[kind]

        def set_typed(eng: RuleEngineC, loc: dict[str, Any]) -> None:
            loc[name] = conv(value(eng, loc))
        return set_typed

    def set_local(eng: RuleEngineC, loc: dict[str, Any]) -> None:
        v = value(eng, loc)
        loc[name] = LOCAL_WRAP(v) if v.__class__ is int else v
    return set_local


def _set_local_field(name: str, fld: str, conv: Callable[[Any], Any], value: Fn) -> Fn:
    def set_field(eng: RuleEngineC, loc: dict[str, Any]) -> None:
        loc[name][fld] = conv(value(eng, loc))
    return set_field


def _each_start(table: str, snap: str, pos: str) -> Fn:
    def start(eng: RuleEngineC, loc: dict[str, Any]) -> None:
        loc[snap] = [dict(e) for e in eng.vars[table].values()]
        loc[pos] = 0
    return start


def _each_next(var: str, snap: str, pos: str, end: int) -> Fn:
    """The head of a ``for each`` loop: bind the next entry, or jump past the body when none is left."""
    def step(eng: RuleEngineC, loc: dict[str, Any]) -> tuple[str, int] | None:
        entries, i = loc[snap], loc[pos]
        if i >= len(entries):
            return ("jump", end)
        loc[var] = entries[i]
        loc[pos] = i + 1
        return None
    return step


def _entry(table: str, key: Fn, fld: str, span: A.Span) -> Fn:
    """``the F of entry K in T``: reading a field of an entry that is not there is a fault of the program (test
    ``K is in T`` first)."""
    def lookup(eng: RuleEngineC, loc: dict[str, Any]) -> Any:
        k = key(eng, loc)
        entry = eng.vars[table].get(k)
        if entry is None:
            raise RuleFault(f"table {table} has no entry {k}", span)
        return entry[fld]
    return lookup


def _located(binary: Callable[[Any, Any], Any], left: Fn, right: Fn, span: A.Span) -> Fn:
    """``a / b`` or ``a % b``: a division by zero is a fault of the program, located at the divisor."""
    def divide(eng: RuleEngineC, loc: dict[str, Any]) -> Any:
        try:
            return binary(left(eng, loc), right(eng, loc))
        except RuleFault as fault:
            if fault.span is not None:  # an inner division's
                raise
            raise RuleFault(str(fault), span) from None
    return divide


def _jump(target: int) -> Fn:
    return lambda eng, loc: ("jump", target)


def _jump_unless(cond: Fn, target: int) -> Fn:
    return lambda eng, loc: None if cond(eng, loc) else ("jump", target)


def _dispatch_key(rule: A.Rule, trigger: A.Term | None) -> tuple[str, tuple[str, ...]]:
    """The kind of event a rule waits for and the key of its candidate list."""
    if rule.condition is None:
        return "activate", ("activate", rule.name)
    match trigger:
        case A.BootTrigger():
            return "boot", ("boot",)
        case A.OwnerTrigger(ceased=True):
            return "unowned", ("unowned",)
        case A.OwnerTrigger():
            return "owner", ("owner",)
        case A.ReceiveTrigger(message=message, snoop=snoop):
            return ("snoop", ("snoop", message)) if snoop else ("receive", ("receive", message))
        case A.SentTrigger(message=message, outcome=outcome):
            return "sent", ("sent", message, {"fails": "fails", "not acknowledged": "noack"}.get(outcome, "ok"))
        case A.UpdatedTrigger(variable=variable):
            return "updated", ("updated", variable)
        case A.TimerTrigger(timer=timer):
            return "timer", ("timer", timer)
        case A.SensorEdge():
            return "edge", ("edge", rule.name)
    return "guard", ("guard",)


def _updated_to(to: Fn) -> Fn:
    """The test of ``my X is updated to E``: the new value equals E."""
    return lambda eng, loc: loc["@value"] == to(eng, loc)


def _engine_class(program: Program, rules: list[CompiledRule], acked: frozenset[str], snooped: frozenset[str],
                  timed: frozenset[str], plans: dict[tuple[str, str], ReceivePlan]) -> type[RuleEngineC]:
    uses: dict[str, type] = {"Boot": Boot, "Leds": Leds}
    if program.messages:
        uses["RadioControl"] = SplitControl
    for name in program.messages:
        uses[f"Send_{name}"] = AMSend
        uses[f"Receive_{name}"] = Receive
        if name in acked:
            uses[f"Acks_{name}"] = PacketAcknowledgements
        if name in snooped:
            uses[f"Snoop_{name}"] = Receive
        if name in timed:  # a retry delay or a destination named by E: the queue head may wait for this timer
            uses[f"RetryTimer_{name}"] = Timer
    for r in rules:
        if r.needs_timer:
            uses[f"Timer_{r.name}"] = Timer
    for s, spec in program.sensors.items():
        uses[f"Sensor_{s}"] = Read
        if spec.period_ms:
            uses[f"SensorTimer_{s}"] = Timer
    for t in program.timers:
        uses[f"NamedTimer_{t}"] = Timer
    actions = [a for spec in program.rules for a in A.walk_actions(spec.rule.actions)]
    terms = [t for spec in program.rules for t in spec.rule.condition or ()]
    if any(isinstance(t, A.OwnerTrigger) and not t.ceased for t in terms):
        uses["Owner"] = Notify
    if any(isinstance(t, A.OwnerTrigger) and t.ceased for t in terms):
        uses["Unowned"] = Notify
    if any(isinstance(a, (A.MoveStep, A.StopMotor)) for a in actions):
        uses["Motor"] = Motor
    if any(isinstance(a, A.EscapeVector) for a in actions):
        uses["Heat"] = HeatSourceDetector
    # event handlers are methods of the generated class (no per-mote closures): <port>_<event>
    ns: dict[str, Any] = {"uses": uses}
    for name in program.messages:
        ns[f"Receive_{name}_receive"] = lambda self, msg, payload, length, _p=plans[("receive", name)]: \
            self._receive(_p, msg, payload, length)
        ns[f"Send_{name}_sendDone"] = lambda self, msg, error, _n=name: self._sent(_n, msg, error)
        if name in timed:
            ns[f"RetryTimer_{name}_fired"] = lambda self, _n=name: self._retry(_n)
        if name in snooped:
            ns[f"Snoop_{name}_receive"] = lambda self, msg, payload, length, _p=plans[("snoop", name)]: \
                self._receive(_p, msg, payload, length)
    for r in rules:
        if r.needs_timer:
            ns[f"Timer_{r.name}_fired"] = lambda self, _i=r.index: self._timer(self._instances[_i])
    for t in program.timers:
        ns[f"NamedTimer_{t}_fired"] = lambda self, _key=("timer", t): self.dispatch(_key, "timer", {})
    for s, spec in program.sensors.items():
        ns[f"Sensor_{s}_readDone"] = lambda self, error, value, _s=s: self._sensor(_s, error, value)
        if spec.period_ms:
            ns[f"SensorTimer_{s}_fired"] = lambda self, _s=s: getattr(self, f"Sensor_{_s}").read()
    return cast(type[RuleEngineC], type("RuleEngineC", (RuleEngineC,), ns))
