"""Print a syntax tree back as rule-language text, in a canonical core form.

``parse_text(print_file(tree)) == tree`` for every tree the parser produces (spans aside): the property tests in
tests/test_lang_properties.py check it on generated programs. Sugar is printed in core form (``update my hopcount as
E`` prints as ``hopcount := E``), except the phrases that have no core spelling (``my vicinity is not suitable for
passage``, ``choose a backoff (...)`` and the other waiting actions).
"""

from __future__ import annotations

from motesim.lang import ast as A

_PRECEDENCE = {"or": 1, "and": 2, "=": 4, "!=": 4, "<": 4, "<=": 4, ">": 4, ">=": 4, "+": 5, "-": 5, "*": 6, "/": 6, "%": 6}


def print_expr(e: A.Expr, parent: int = 0) -> str:
    """An expression, parenthesised where the grammar's precedence needs it."""
    if isinstance(e, A.Num):
        value = e.value
        text = repr(float(value)) if isinstance(value, float) else str(value)
        if "e" in text or "inf" in text or "nan" in text:
            text = f"{value:.6f}"
        text = text + (f" {e.unit}" if e.unit else "")
        return f"({text})" if (isinstance(value, (int, float)) and value < 0 and parent > 0) else text
    if isinstance(e, A.Bool):
        return "TRUE" if e.value else "FALSE"
    if isinstance(e, A.Infinity):
        return "INFINITY"
    if isinstance(e, A.Name):
        return e.name
    if isinstance(e, A.Dotted):
        return ".".join((e.base,) + e.fields)
    if isinstance(e, A.Mine):
        return "mine"
    if isinstance(e, A.Received):
        return f"the received {e.field}"
    if isinstance(e, A.MyId):
        return "my id"
    if isinstance(e, A.StatusCode):
        return e.name
    if isinstance(e, A.SendStatus):
        return "the send status"
    if isinstance(e, A.StoreStatus):
        return "the store status"
    if isinstance(e, A.Now):
        return "the time"
    if isinstance(e, A.Index):
        return f"{e.base}[{print_expr(e.index)}]" + (f".{e.field}" if e.field else "")
    if isinstance(e, A.Convert):
        return f"{e.type}({print_expr(e.operand)})"
    if isinstance(e, A.Reading):
        return f"the {e.sensor} reading"
    if isinstance(e, A.Binary) and e.op in ("min", "max"):
        return f"{e.op}({print_expr(e.left)}, {print_expr(e.right)})"
    if isinstance(e, A.Norm):
        return f"|{print_expr(e.operand)}|"
    if isinstance(e, A.Tuple):
        return "<" + ", ".join(print_expr(x, 5) for x in e.items) + ">"
    if isinstance(e, A.Sensed):
        if e.op == "nonzero":
            text = "my vicinity is not suitable for passage"
        else:
            text = f"sensed {e.sensor} is {e.op} {print_expr(e.value, 5)}"  # type: ignore[arg-type]
        return f"({text})" if parent > 3 else text
    if isinstance(e, A.Unary):
        if e.op == "not":
            text = f"not {print_expr(e.operand, 3)}"
            return f"({text})" if parent > 3 else text
        prefix = {"-": "-", "half": "half of ", "jitter": "jitter up to "}[e.op]
        text = prefix + print_expr(e.operand, 7)
        return f"({text})" if parent >= 8 else text
    if isinstance(e, A.TableEntry):
        return f"the entry {print_expr(e.key, 5)} in {e.table}" if e.key is not None else \
            f"the entry with the {e.order} {e.by} in {e.table}"
    if isinstance(e, A.Field):
        return f"the {e.field} of entry {print_expr(e.of.key, 5)} in {e.of.table}" if e.of.key is not None else \
            f"the {e.field} of the entry with the {e.of.order} {e.of.by} in {e.of.table}"
    if isinstance(e, A.TimerRunning):
        text = f"timer {e.timer} is running"
        return f"({text})" if parent > 3 else text
    if isinstance(e, A.TableSize):
        return f"the size of {e.table}"
    if isinstance(e, A.Member):
        text = f"{print_expr(e.key, 5)} is in {e.table}"
        return f"({text})" if parent > 3 else text
    if isinstance(e, A.TableIs):
        text = f"{print_expr(e.table, 5)} is {e.what}"
        return f"({text})" if parent > 3 else text
    if isinstance(e, A.Binary):
        prec = _PRECEDENCE[e.op]
        if prec == 4:  # comparisons do not chain
            if parent >= 8:
                return f"({print_expr(e, 0)})"
            text = f"{print_expr(e.left, 5)} {e.op} {print_expr(e.right, 5)}"
        else:
            text = f"{print_expr(e.left, prec)} {e.op} {print_expr(e.right, prec + 1)}"
        return f"({text})" if prec < parent else text
    raise TypeError(f"not an expression: {e!r}")


def print_term(t: A.Term) -> str:
    if isinstance(t, A.BootTrigger):
        return "boot"
    if isinstance(t, A.OwnerTrigger):
        return "cease to be an event owner" if t.ceased else "become an event owner"
    if isinstance(t, A.ReceiveTrigger):
        text = f"{'snoop' if t.snoop else 'receive'} a {t.message}" + _binders(t.binders)
        if t.sender:
            text += f" from the neighbor {t.sender}"
        if t.angle:
            text += f" with angle {t.angle}"
        return text
    if isinstance(t, A.SentTrigger):
        return _sent_trigger(t)
    if isinstance(t, A.TimerTrigger):
        return f"timer {t.timer} fires"
    if isinstance(t, A.SensorEdge):
        return f"when sensed {t.sensor} {'rises above' if t.op == 'rises' else 'falls below'} {print_expr(t.value, 5)}"
    if isinstance(t, A.UpdatedTrigger):
        return f"my {t.variable} is updated" + (f" to {print_expr(t.to, 5)}" if t.to is not None else "")
    return print_expr(t, 3)


def _sent_trigger(t: A.SentTrigger) -> str:
    text = f"the send of a {t.message}" + _binders(t.binders)
    if t.dest:
        text += f" to the neighbor {t.dest}"
    text += f" is {t.outcome}" if t.outcome.endswith("acknowledged") else f" {t.outcome}"
    if t.status:
        text += f" with status {t.status}"
    if t.attempts:
        text += f" after {t.attempts} attempts"
    return text


def _binders(binders: tuple[str, ...]) -> str:
    if len(binders) == 1:
        return f" {binders[0]}"
    return " <" + ", ".join(binders) + ">" if binders else ""


def _send_options(a: A.Send) -> str:
    text = " with acknowledgement" if a.ack else ""
    if a.retries != 0 or a.delay is not None:
        text += f" retrying up to {a.retries} times"
    text += f" after {print_expr(a.delay, 5)}" if a.delay is not None else ""
    return text + "".join(f" with {name} computed at send" for name in a.computed)


def _dest(a: A.Send) -> str:
    d = a.dest
    if isinstance(d, str):
        return d
    return f"the neighbor named by {print_expr(d, 5)}" if a.late else f"neighbor {print_expr(d, 8)}"


def _dangles(a: A.Action) -> bool:
    """Whether ``a`` printed ends in an 'if' without 'else' (an 'else' after it would be taken as its own)."""
    return isinstance(a, A.If) and (a.otherwise is None or _dangles(a.otherwise))


def print_action(a: A.Action) -> str:
    if isinstance(a, A.Nothing):
        return "do nothing"
    if isinstance(a, A.Assign):
        if a.index is not None:
            field = f".{a.target[1]}" if len(a.target) > 1 else ""
            return f"{a.target[0]}[{print_expr(a.index)}]{field} := {print_expr(a.value)}"
        return f"{'.'.join(a.target)} := {print_expr(a.value)}"
    if isinstance(a, A.Let):
        return f"let {a.type + ' ' if a.type else ''}{a.name} := {print_expr(a.value)}"
    if isinstance(a, A.Send):
        verb = "queue" if a.queued else "resend" if a.resend else "send"
        if a.value is None:
            return f"{verb} my {a.message} to {_dest(a)}" + _send_options(a)
        if isinstance(a.value, A.Tuple) and not a.value.items:  # a signal: a message without fields
            return f"{verb} {a.message} to {_dest(a)}" + _send_options(a)
        return f"{verb} {print_expr(a.value, 5)} {a.message} to {_dest(a)}" + _send_options(a)
    if isinstance(a, A.Activate):
        args = f"({', '.join(print_expr(x) for x in a.args)})" if a.args else ""
        return f"activate rule {a.rule}{args}"
    if isinstance(a, A.Wait):
        d = print_expr(a.duration)
        if a.kind == "converge" and a.limit is not None:
            return f"wait still until flooding converges (quiet for {d}, at most {print_expr(a.limit)})"
        return {"backoff": f"choose a backoff ({d})", "wait": f"wait {d}",
                "still": f"stay still for a period of {d}",
                "converge": f"wait still until flooding converges (quiet for {d})"}[a.kind]
    if isinstance(a, A.Gradient):
        return f"calculate the reversed DH-APF gradient {a.target} from collected {a.guides} by equation {a.equation}"
    if isinstance(a, A.EscapeVector):
        return f"construct a vector {a.target} escaping from the fire detected by a coarse heat source detector"
    if isinstance(a, A.MoveStep):
        return f"move a step driven by the {a.force}"
    if isinstance(a, A.StopMotor):
        return "stop the motor engine"
    if isinstance(a, A.ClearList):
        return f"clear the {a.name} {a.kind}"
    if isinstance(a, A.StartTimer):
        return f"start timer {a.timer} {'every' if a.periodic else 'after'} {print_expr(a.period, 5)}"
    if isinstance(a, A.StopTimer):
        return f"stop timer {a.timer}"
    if isinstance(a, A.Store):
        evict = f" evicting the entry with the {a.evict[0]} {a.evict[1]}" if a.evict else ""
        return f"store {print_expr(a.item, 5)} in {a.table}{evict}"
    if isinstance(a, A.Remove):
        return f"remove entry {print_expr(a.key, 5)} from {a.table}"
    if isinstance(a, A.ForEach):
        body = a.body if isinstance(a.body, A.Block) else A.Block((a.body,))  # the body ends where its ')' does
        return f"for each {a.var} in {a.table} do {print_action(body)}"
    if isinstance(a, A.Append):
        return f"append {print_expr(a.item)} to {a.name} list"
    if isinstance(a, A.If):
        text = f"if {print_expr(a.condition)}, then "
        if a.otherwise is None:
            return text + print_action(a.then)
        then = A.Block((a.then,)) if _dangles(a.then) else a.then  # else the 'else' would join an inner 'if'
        return text + f"{print_action(then)} else {print_action(a.otherwise)}"
    if isinstance(a, A.Block):
        return "(" + "; ".join(print_action(x) for x in a.actions) + ")"
    if isinstance(a, A.SetLeds):
        return f"set leds to {print_expr(a.value)}"
    if isinstance(a, A.ToggleLed):
        return f"toggle led {a.led}"
    if isinstance(a, A.Dbg):
        return f'dbg "{a.channel}" "{a.text}"' + "".join(f", {print_expr(x)}" for x in a.args)
    raise TypeError(f"not an action: {a!r}")


def _field(f: A.FieldDef) -> str:
    if not f.length:
        return f"{f.type} {f.name}"
    element = f"struct {_fields(f.fields)}" if f.type == "struct" else f.type
    return f"{element} {f.name}[{f.length}]"


def _fields(fields: tuple[A.FieldDef, ...]) -> str:
    return "<" + ", ".join(_field(f) for f in fields) + ">"


def print_item(item: A.Item) -> str:
    if isinstance(item, A.StateDef):
        if item.type.kind == "array":
            return _field(item.type.fields[0]) + "."
        if item.type.kind == "struct":
            return f"struct {item.name} {_fields(item.type.fields)}."
        if item.type.kind == "list":
            return f"list {item.name} of struct {_fields(item.type.fields)}."
        if item.type.kind == "table":
            return (f"table {item.name} of struct {_fields(item.type.fields)} keyed by {item.type.key} holding at "
                    f"most {item.type.capacity}.")
        return f"{item.type.kind} {item.name} := {print_expr(item.init)}."  # type: ignore[arg-type]
    if isinstance(item, A.ParamDef):
        return f"parameter {item.name} := {print_expr(item.value)}."
    if isinstance(item, A.MessageDef):
        fields = f" {_fields(item.fields)}" if item.fields else ""
        return f"message {item.name}{fields} as AM type {item.am_type:#04x}."
    if isinstance(item, A.SensorDef):
        when = "at boot" if item.period is None else f"every {print_expr(item.period)}"
        return f"sensor {item.name} read {when}."
    if isinstance(item, A.Import):
        return f'import {item.kind} {", ".join(item.names)} from "{item.path}".'
    if isinstance(item, A.LedsDisplay):
        return f"leds display {item.variable}."
    if isinstance(item, A.TimerDef):
        return f"timer {item.name}."
    if isinstance(item, A.Rule):
        body = ";\n    ".join(print_action(a) for a in item.actions)
        params = "(" + ", ".join(f"{t} {n}" if t else n for n, t in item.params) + ")" if item.params else ""
        if item.condition is None:
            return f"defrule {item.name}{params} :\n    {body}."
        cond = " ^ ".join(print_term(t) for t in item.condition)
        return f"defrule {item.name}{params} :\n    {cond} =>\n    {body}."
    raise TypeError(f"not a definition: {item!r}")


def print_file(tree: A.RuleFile) -> str:
    """The whole file, one definition per paragraph."""
    return "\n".join(print_item(item) for item in tree.items) + "\n"
