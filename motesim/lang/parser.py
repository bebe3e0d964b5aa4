"""Parse rule files: the grammar ``rules.lark`` (beside this module) built once as an LALR parser with lark's cache,
and a Transformer into the frozen dataclasses of :mod:`motesim.lang.ast`.

A file is split into definitions at lines that start (in column 0) with a definition keyword, and each definition
is parsed on its own, so one syntax error does not hide the next: :func:`parse_text` raises :class:`RuleErrors`
listing every definition that failed, each with ``file:line:col``, the source line, a caret and a hint.
"""

from __future__ import annotations

import difflib
import hashlib
import math
import os
import re
import stat
import sys
from dataclasses import replace
from functools import lru_cache
from importlib import resources
from typing import Any

import lark
from lark import Lark, Token, Transformer, Tree, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken, VisitError

from motesim.lang import ast as A
from motesim.lang.errors import RuleError, RuleErrors, RuleSyntaxError, RuleTypeError, attach_sources, did_you_mean
from motesim.lang.model import FIELD_FORMATS

DEFINITION_START = re.compile(
    r"^(defrule|import|integer|long|double|bool|int8|uint8|int16|uint16|int32|uint32|struct|list|table|timer|"
    r"parameter|message|sensor|leds)\b", re.MULTILINE)
UNICODE_OPERATORS = {"≥": ">=", "≤": "<=", "≠": "!=", "∧": "^", "⇒": "=>", "→": "=>", "−": "-", "×": "*",
                     "÷": "/", "“": '"', "”": '"'}
NUMBER_WORDS = {"zero": 0, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5}


@lru_cache(maxsize=1)
def get_parser() -> Lark:
    """The LALR parser, built once per process (190 ms), and kept between processes by lark's cache (25 ms to
    load) in a folder private to the user: loading lark's cache file can run code, so it is never in a shared
    folder such as /tmp."""
    grammar = resources.files("motesim.lang").joinpath("rules.lark").read_text()
    return Lark(grammar, parser="lalr", propagate_positions=True, maybe_placeholders=False,
                cache=private_cache_file(grammar) or False)


def private_cache_file(grammar: str) -> str | None:
    """``$XDG_CACHE_HOME/motesim/rules-<versions>-<grammar hash>.lark`` (default ``~/.cache``), the folder made
    with mode 0700; None (no cache) when that folder cannot be made or is not a real folder owned by this user and
    closed to everyone else."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    folder = os.path.join(base, "motesim")
    try:
        os.makedirs(folder, mode=0o700, exist_ok=True)
        info = os.lstat(folder)
    except (OSError, ValueError):
        return None
    if not stat.S_ISDIR(info.st_mode) or info.st_uid != os.getuid() or info.st_mode & 0o077:
        return None
    digest = hashlib.sha256(grammar.encode()).hexdigest()[:16]
    name = f"rules-lark{lark.__version__}-py{sys.version_info[0]}{sys.version_info[1]}-{digest}.lark"
    return os.path.join(folder, name)


@lru_cache(maxsize=1)
def _terminal_names() -> dict[str, str]:
    names: dict[str, str] = {}
    for terminal in get_parser().terminals:
        pattern = terminal.pattern
        if pattern.type == "str":
            names[terminal.name] = f"'{pattern.value}'"
    names.update({"NAME": "a name", "NUMBER": "a number", "STRING": "a string", "DOTTED": "a field (a.b)",
                  "$END": "end of file", "TRUE": "TRUE", "FALSE": "FALSE", "INFINITY": "INFINITY",
                  "INDEX_FIELD": "'].' and a field"})
    return names


@lru_cache(maxsize=1)
def _keywords() -> list[str]:
    """The language's keywords (the terminals that are words), made once."""
    return [v.strip("'") for v in _terminal_names().values() if v.startswith("'") and v[1:-1].isalpha()]


class _ToAst(Transformer[Token, Any]):
    """lark tree -> frozen dataclasses with spans."""

    def __init__(self, filename: str) -> None:
        super().__init__()
        self.filename = filename
        self.offset = 0  # lines before the definition being transformed (each is parsed on its own)

    def _span(self, meta: Any) -> A.Span:
        line = getattr(meta, "line", None)
        return A.Span(self.filename, (line or 1) + self.offset, getattr(meta, "column", 1) or 1)

    def _tspan(self, token: Token) -> A.Span:
        return A.Span(self.filename, (token.line or 1) + self.offset, token.column or 1)

    # ---- items -----------------------------------------------------------------------------------------
    def start(self, children: list[Any]) -> list[Any]:
        return children

    @v_args(meta=True)
    def state_def(self, meta: Any, c: list[Any]) -> A.StateDef:
        return A.StateDef(A.TypeRef(c[0]), str(c[1]), c[2], self._span(meta))

    @v_args(meta=True)
    def struct_def(self, meta: Any, c: list[Any]) -> A.StateDef:
        return A.StateDef(A.TypeRef("struct", tuple(c[1])), str(c[0]), None, self._span(meta))

    @v_args(meta=True)
    def array_def(self, meta: Any, c: list[Any]) -> A.StateDef:
        element = A.FieldDef(c[0], str(c[1]), self._span(meta), length=_length(c[2], self._tspan(c[2])))
        return A.StateDef(A.TypeRef("array", (element,)), str(c[1]), None, self._span(meta))

    @v_args(meta=True)
    def struct_array_def(self, meta: Any, c: list[Any]) -> A.StateDef:
        element = A.FieldDef("struct", str(c[1]), self._span(meta), length=_length(c[2], self._tspan(c[2])),
                             fields=tuple(c[0]))
        return A.StateDef(A.TypeRef("array", (element,)), str(c[1]), None, self._span(meta))

    @v_args(meta=True)
    def array_field(self, meta: Any, c: list[Any]) -> A.FieldDef:
        return A.FieldDef(c[0], str(c[1]), self._span(meta), length=_length(c[2], self._tspan(c[2])))

    @v_args(meta=True)
    def struct_array_field(self, meta: Any, c: list[Any]) -> A.FieldDef:
        return A.FieldDef("struct", str(c[1]), self._span(meta), length=_length(c[2], self._tspan(c[2])),
                          fields=tuple(c[0]))

    @v_args(meta=True)
    def index(self, meta: Any, c: list[Any]) -> A.Index:
        return A.Index(str(c[0]), c[1], None, self._tspan(c[0]))

    @v_args(meta=True)
    def index_field(self, meta: Any, c: list[Any]) -> A.Index:
        return A.Index(str(c[0]), c[1], str(c[2])[2:], self._tspan(c[0]))

    def index_target(self, c: list[Any]) -> A.Index:
        return A.Index(str(c[0]), c[1], None, self._tspan(c[0]))

    def index_field_target(self, c: list[Any]) -> A.Index:
        return A.Index(str(c[0]), c[1], str(c[2])[2:], self._tspan(c[0]))

    @v_args(meta=True)
    def list_def(self, meta: Any, c: list[Any]) -> A.StateDef:
        return A.StateDef(A.TypeRef("list", tuple(c[1])), str(c[0]), None, self._span(meta))

    @v_args(meta=True)
    def param_def(self, meta: Any, c: list[Any]) -> A.ParamDef:
        return A.ParamDef(str(c[0]), c[1], self._span(meta))

    @v_args(meta=True)
    def param_value(self, meta: Any, c: list[Any]) -> A.Num | A.Bool | A.Infinity:
        first = c[0]
        if isinstance(first, Token):
            if first.type == "TRUE":
                return A.Bool(True, self._tspan(first))
            if first.type == "FALSE":
                return A.Bool(False, self._tspan(first))
            return A.Infinity(self._tspan(first))
        unit = str(c[1]) if len(c) > 1 else None
        return A.Num(first, unit, self._span(meta))

    def signed_number(self, c: list[Any]) -> int | float:
        return _number(c[0])

    def neg_number(self, c: list[Any]) -> int | float:
        return -_number(c[0])

    @v_args(meta=True)
    def message_def(self, meta: Any, c: list[Any]) -> A.MessageDef:
        fields = tuple(c[1]) if len(c) == 3 else ()  # a message without fields is a signal
        return A.MessageDef(str(c[0]), fields, int(_number(c[-1])), self._span(meta))

    @v_args(meta=True)
    def sensor_once(self, meta: Any, c: list[Any]) -> A.SensorDef:
        return A.SensorDef(str(c[0]), None, self._span(meta))

    @v_args(meta=True)
    def sensor_every(self, meta: Any, c: list[Any]) -> A.SensorDef:
        return A.SensorDef(str(c[0]), c[1], self._span(meta))

    @v_args(meta=True)
    def import_def(self, meta: Any, c: list[Any]) -> A.Import:
        return A.Import(str(c[0]), tuple(c[1]), str(c[2])[1:-1], self._span(meta))

    def import_kind(self, c: list[Any]) -> str:
        return str(c[0])

    def name_list(self, c: list[Any]) -> list[str]:
        return [str(t) for t in c]

    @v_args(meta=True)
    def leds_def(self, meta: Any, c: list[Any]) -> A.LedsDisplay:
        return A.LedsDisplay(str(c[0]), self._span(meta))

    @v_args(meta=True)
    def rule_cond(self, meta: Any, c: list[Any]) -> A.Rule:
        params = tuple(c[1]) if len(c) == 4 else ()
        return A.Rule(str(c[0]), tuple(c[-2]), tuple(c[-1]), self._span(meta), params)

    @v_args(meta=True)
    def rule_plain(self, meta: Any, c: list[Any]) -> A.Rule:
        params = tuple(c[1]) if len(c) == 3 else ()
        return A.Rule(str(c[0]), None, tuple(c[-1]), self._span(meta), params)

    def rule_params(self, c: list[Any]) -> list[tuple[str, str | None]]:
        return list(c)

    def rule_param(self, c: list[Any]) -> tuple[str, str | None]:
        return (str(c[-1]), str(c[0]) if len(c) == 2 else None)

    def call_args(self, c: list[Any]) -> tuple[Any, ...]:
        return ("args", tuple(c))

    def field_list(self, c: list[Any]) -> list[A.FieldDef]:
        return list(c)

    @v_args(meta=True)
    def field(self, meta: Any, c: list[Any]) -> A.FieldDef:
        low, high = c[2] if len(c) > 2 else (None, None)
        return A.FieldDef(c[0], str(c[1]), self._span(meta), low, high)

    def field_range(self, c: list[Any]) -> tuple[int | float, int | float]:
        return tuple(A.INFINITY if isinstance(b, Token) and b.type == "INFINITY" else b for b in c)  # type: ignore[return-value]

    def scalar_type(self, c: list[Any]) -> str:
        return str(c[0])

    # ---- conditions -------------------------------------------------------------------------------------
    def condition(self, c: list[Any]) -> list[Any]:
        terms: list[Any] = []
        for term in c:
            terms.extend(term if isinstance(term, list) else [term])
        return terms

    @v_args(meta=True)
    def boot_trigger(self, meta: Any, c: list[Any]) -> A.BootTrigger:
        return A.BootTrigger(self._span(meta))

    @v_args(meta=True)
    def owner_trigger(self, meta: Any, c: list[Any]) -> A.OwnerTrigger:
        return A.OwnerTrigger(self._span(meta))

    @v_args(meta=True)
    def owner_end_trigger(self, meta: Any, c: list[Any]) -> A.OwnerTrigger:
        return A.OwnerTrigger(self._span(meta), ceased=True)

    @v_args(meta=True)
    def receive_trigger(self, meta: Any, c: list[Any]) -> list[Any]:
        return self._receive(meta, c, False)

    @v_args(meta=True)
    def snoop_trigger(self, meta: Any, c: list[Any]) -> list[Any]:
        return self._receive(meta, c, True)

    def _receive(self, meta: Any, c: list[Any], snoop: bool) -> list[Any]:
        c = [x for x in c if not (isinstance(x, str) and x in ("a", "an", "the") and not isinstance(x, Token))]
        message = str(c[0])
        binders: tuple[str, ...] = ()
        sender = angle = None
        hops: list[tuple[str, int, Any, A.Span]] = []
        for clause in c[1:]:
            tag = clause[0]
            if tag == "bind":
                binders = clause[1]
            elif tag == "from":
                sender = clause[1]
            elif tag == "angle":
                angle = clause[1]
            else:
                hops.append(clause[1:])
        span = self._span(meta)
        trigger = A.ReceiveTrigger(message, binders, sender, angle, span, snoop)
        subject: Any = A.Name(binders[0], span) if len(binders) == 1 else A.Received(message, span)
        return [trigger] + [_hop(kind, subject, n, rhs, where) for kind, n, rhs, where in hops]

    def article(self, c: list[Any]) -> str:
        return str(c[0])

    def bind_one(self, c: list[Any]) -> tuple[str, tuple[str, ...]]:
        return ("bind", (str(c[0]),))

    def bind_many(self, c: list[Any]) -> tuple[str, tuple[str, ...]]:
        return ("bind", tuple(str(t) for t in c))

    def recv_hop(self, c: list[Any]) -> tuple[Any, ...]:
        return ("hop",) + c[0]

    def recv_from(self, c: list[Any]) -> tuple[str, str]:
        return ("from", str(c[-1]))

    def recv_angle(self, c: list[Any]) -> tuple[str, str]:
        return ("angle", str(c[0]))

    @v_args(meta=True)
    def hop_within(self, meta: Any, c: list[Any]) -> tuple[Any, ...]:
        return ("within", c[0], c[-1], self._span(meta))

    @v_args(meta=True)
    def hop_smaller(self, meta: Any, c: list[Any]) -> tuple[Any, ...]:
        return ("smaller", c[0], c[-1], self._span(meta))

    @v_args(meta=True)
    def hop_larger(self, meta: Any, c: list[Any]) -> tuple[Any, ...]:
        return ("larger", c[0], c[-1], self._span(meta))

    def hop(self, c: list[Any]) -> str:
        return str(c[0])

    def count(self, c: list[Any]) -> int:
        value = c[0]
        if isinstance(value, A.Num):
            return int(value.value)
        return int(_number(value))

    @v_args(meta=True)
    def updated_trigger(self, meta: Any, c: list[Any]) -> A.UpdatedTrigger:
        return A.UpdatedTrigger(str(c[0]), None, self._span(meta))

    @v_args(meta=True)
    def updated_to_trigger(self, meta: Any, c: list[Any]) -> A.UpdatedTrigger:
        return A.UpdatedTrigger(str(c[0]), c[1], self._span(meta))

    # ---- actions ----------------------------------------------------------------------------------------
    def actions(self, c: list[Any]) -> list[Any]:
        return list(c)

    @v_args(meta=True)
    def nothing(self, meta: Any, c: list[Any]) -> A.Nothing:
        return A.Nothing(self._span(meta))

    @v_args(meta=True)
    def assign(self, meta: Any, c: list[Any]) -> A.Assign:
        if isinstance(c[0], A.Index):  # a[i] := E, a[i].q := E
            target = (c[0].base,) if c[0].field is None else (c[0].base, c[0].field)
            return A.Assign(target, c[1], self._span(meta), c[0].index)
        return A.Assign(c[0], c[1], self._span(meta))

    @v_args(meta=True)
    def update(self, meta: Any, c: list[Any]) -> A.Assign:
        return A.Assign((str(c[0]),), c[1], self._span(meta))

    def target(self, c: list[Any]) -> tuple[str, ...]:
        return tuple(str(c[0]).split("."))

    @v_args(meta=True)
    def send(self, meta: Any, c: list[Any]) -> A.Send:
        return _with_options(A.Send(str(c[1]), c[0], c[2], False, self._span(meta)), c[3:])

    @v_args(meta=True)
    def send_mine(self, meta: Any, c: list[Any]) -> A.Send:
        return _with_options(A.Send(str(c[0]), None, c[1], False, self._span(meta)), c[2:])

    @v_args(meta=True)
    def resend_mine(self, meta: Any, c: list[Any]) -> A.Send:
        return _with_options(A.Send(str(c[0]), None, c[1], True, self._span(meta)), c[2:])

    # ---- communication: queued sends, send options, outcomes, status codes ---------------------------------
    @v_args(meta=True)
    def queue_send(self, meta: Any, c: list[Any]) -> A.Send:
        return _with_options(A.Send(str(c[1]), c[0], c[2], False, self._span(meta), queued=True), c[3:])

    @v_args(meta=True)
    def queue_mine(self, meta: Any, c: list[Any]) -> A.Send:
        return _with_options(A.Send(str(c[0]), None, c[1], False, self._span(meta), queued=True), c[2:])

    def send_options(self, c: list[Any]) -> dict[str, Any]:
        options: dict[str, Any] = {"computed": ()}
        for key, value in c:
            if key == "computed":
                options[key] += (value,)
            else:
                options[key] = value
        return options

    def ack_option(self, c: list[Any]) -> tuple[str, Any]:
        return ("ack", True)

    def retry_option(self, c: list[Any]) -> tuple[str, Any]:
        bound = c[0]
        return ("retries", (str(bound) if isinstance(bound, Token) and bound.type == "NAME" else bound,
                            c[2] if len(c) > 2 else None))

    def retry_unit(self, c: list[Any]) -> str:
        return str(c[0])

    @v_args(meta=True)
    def sent_trigger(self, meta: Any, c: list[Any]) -> A.SentTrigger:
        c = [x for x in c if not (isinstance(x, str) and x in ("a", "an", "the") and not isinstance(x, Token))]
        clauses: dict[str, Any] = dict(c[1:])  # (tag, value) pairs: bind, to, outcome, status, attempts
        return A.SentTrigger(str(c[0]), clauses["outcome"], clauses.get("bind", ()), clauses.get("to"),
                             clauses.get("status"), clauses.get("attempts"), self._span(meta))

    def sent_to(self, c: list[Any]) -> tuple[str, str]:
        return ("to", str(c[-1]))

    def send_outcome(self, c: list[Any]) -> tuple[str, str]:
        return ("outcome", "not acknowledged" if len(c) == 3 else str(c[-1]))

    def sent_status(self, c: list[Any]) -> tuple[str, str]:
        return ("status", str(c[0]))

    def sent_attempts(self, c: list[Any]) -> tuple[str, str]:
        return ("attempts", str(c[0]))

    def status_code(self, c: list[Any]) -> A.StatusCode:
        return A.StatusCode(str(c[0]), self._tspan(c[0]))

    @v_args(meta=True)
    def send_status(self, meta: Any, c: list[Any]) -> A.SendStatus:
        return A.SendStatus(self._span(meta))

    @v_args(meta=True)
    def store_status(self, meta: Any, c: list[Any]) -> A.StoreStatus:
        return A.StoreStatus(self._span(meta))

    def dest_vicinity(self, c: list[Any]) -> str:
        return "vicinity"

    def dest_myself(self, c: list[Any]) -> str:
        return "myself"

    def dest_neighbor(self, c: list[Any]) -> Any:
        return c[0]

    def dest_named(self, c: list[Any]) -> Any:
        return ("late", c[-1])

    @v_args(meta=True)
    def activate(self, meta: Any, c: list[Any]) -> A.Activate:
        return A.Activate(str(c[0]), self._span(meta), c[1][1] if len(c) > 1 else ())

    @v_args(meta=True)
    def send_signal(self, meta: Any, c: list[Any]) -> A.Send:
        return _with_options(A.Send(str(c[0]), A.Tuple((), self._span(meta)), c[1], False, self._span(meta)), c[2:])

    @v_args(meta=True)
    def queue_signal(self, meta: Any, c: list[Any]) -> A.Send:
        return _with_options(A.Send(str(c[0]), A.Tuple((), self._span(meta)), c[1], False, self._span(meta),
                                    queued=True), c[2:])

    def computed_option(self, c: list[Any]) -> tuple[str, Any]:
        return ("computed", str(c[0]))

    @v_args(meta=True)
    def sensed_rises(self, meta: Any, c: list[Any]) -> A.SensorEdge:
        return A.SensorEdge(str(c[0]), "rises", c[1], self._span(meta))

    @v_args(meta=True)
    def sensed_falls(self, meta: Any, c: list[Any]) -> A.SensorEdge:
        return A.SensorEdge(str(c[0]), "falls", c[1], self._span(meta))

    @v_args(meta=True)
    def time_now(self, meta: Any, c: list[Any]) -> A.Now:
        return A.Now(self._span(meta))

    @v_args(meta=True)
    def convert(self, meta: Any, c: list[Any]) -> A.Convert:
        return A.Convert(str(c[0]), c[1], self._span(meta))

    @v_args(meta=True)
    def backoff(self, meta: Any, c: list[Any]) -> A.Wait:
        return A.Wait("backoff", c[0], self._span(meta))

    @v_args(meta=True)
    def wait(self, meta: Any, c: list[Any]) -> A.Wait:
        return A.Wait("wait", c[0], self._span(meta))

    @v_args(meta=True)
    def stay_still(self, meta: Any, c: list[Any]) -> A.Wait:
        return A.Wait("still", c[0], self._span(meta))

    @v_args(meta=True)
    def wait_converge(self, meta: Any, c: list[Any]) -> A.Wait:
        return A.Wait("converge", c[0], self._span(meta), c[1] if len(c) > 1 else None)

    @v_args(meta=True)
    def gradient(self, meta: Any, c: list[Any]) -> A.Gradient:
        names = [str(t) for t in c if isinstance(t, Token) and t.type == "NAME"]
        equation = str(c[-1]) if isinstance(c[-1], Token) and c[-1].type == "NAME" else int(c[-1])
        return A.Gradient(names[0], names[1], equation, self._span(meta))

    @v_args(meta=True)
    def escape_vector(self, meta: Any, c: list[Any]) -> A.EscapeVector:
        return A.EscapeVector(str(c[0]), self._span(meta))

    @v_args(meta=True)
    def move_step(self, meta: Any, c: list[Any]) -> A.MoveStep:
        return A.MoveStep(str(c[-1]), self._span(meta))

    @v_args(meta=True)
    def stop_motor(self, meta: Any, c: list[Any]) -> A.StopMotor:
        return A.StopMotor(self._span(meta))

    @v_args(meta=True)
    def clear_list(self, meta: Any, c: list[Any]) -> A.ClearList:
        return A.ClearList(str(c[-1]), self._span(meta), "list", self._tspan(c[-1]))

    @v_args(meta=True)
    def append_list(self, meta: Any, c: list[Any]) -> A.Append:
        return A.Append(c[0], str(c[1]), self._span(meta))

    @v_args(meta=True)
    def let(self, meta: Any, c: list[Any]) -> A.Let:
        return A.Let(str(c[-2]), c[-1], self._span(meta), str(c[0]) if len(c) == 3 else None)

    @v_args(meta=True)
    def if_then(self, meta: Any, c: list[Any]) -> A.If:
        return A.If(c[0], c[-1], self._span(meta))

    @v_args(meta=True)
    def if_then_else(self, meta: Any, c: list[Any]) -> A.If:
        return A.If(c[0], c[-2], self._span(meta), c[-1])

    @v_args(meta=True)
    def block(self, meta: Any, c: list[Any]) -> A.Action:
        actions = tuple(c[0])  # one bracketed action is that action: the brackets only group
        return actions[0] if len(actions) == 1 else A.Block(actions, self._span(meta))

    @v_args(meta=True)
    def set_leds(self, meta: Any, c: list[Any]) -> A.SetLeds:
        return A.SetLeds(c[0], self._span(meta))

    @v_args(meta=True)
    def toggle_led(self, meta: Any, c: list[Any]) -> A.ToggleLed:
        return A.ToggleLed(int(_number(c[0])), self._span(meta))

    @v_args(meta=True)
    def dbg(self, meta: Any, c: list[Any]) -> A.Dbg:
        return A.Dbg(str(c[0])[1:-1], str(c[1])[1:-1], tuple(c[2:]), self._span(meta))

    @v_args(meta=True)
    def tuple(self, meta: Any, c: list[Any]) -> A.Tuple:
        return A.Tuple(tuple(c), self._span(meta))

    # ---- tables ------------------------------------------------------------------------------------------
    @v_args(meta=True)
    def table_def(self, meta: Any, c: list[Any]) -> A.StateDef:
        capacity = _number(c[3])
        if not isinstance(capacity, int):
            raise RuleTypeError(f"table {c[0]} holds a whole number of entries, not {capacity}", self._tspan(c[3]))
        return A.StateDef(A.TypeRef("table", tuple(c[1]), str(c[2]), capacity), str(c[0]), None, self._span(meta))

    @v_args(meta=True)
    def store(self, meta: Any, c: list[Any]) -> A.Store:
        return A.Store(c[0], str(c[1]), None, self._span(meta), self._tspan(c[1]))

    @v_args(meta=True)
    def store_evict(self, meta: Any, c: list[Any]) -> A.Store:
        names = [x for x in c[1:] if isinstance(x, Token) and x.type == "NAME"]
        return A.Store(c[0], str(names[0]), (str(_order(c)), str(names[-1])), self._span(meta), self._tspan(names[0]))

    @v_args(meta=True)
    def remove_entry(self, meta: Any, c: list[Any]) -> A.Remove:
        return A.Remove(c[0], str(c[1]), self._span(meta), self._tspan(c[1]))

    @v_args(meta=True)
    def for_each(self, meta: Any, c: list[Any]) -> A.ForEach:
        return A.ForEach(str(c[0]), str(c[1]), c[-1], self._span(meta), self._tspan(c[1]))

    @v_args(meta=True)
    def clear_table(self, meta: Any, c: list[Any]) -> A.ClearList:
        return A.ClearList(str(c[-1]), self._span(meta), "table", self._tspan(c[-1]))

    @v_args(meta=True)
    def table_size(self, meta: Any, c: list[Any]) -> A.TableSize:
        return A.TableSize(str(c[0]), self._span(meta), self._tspan(c[0]))

    @v_args(meta=True)
    def entry_at(self, meta: Any, c: list[Any]) -> A.TableEntry:
        return A.TableEntry(str(c[1]), c[0], None, None, self._span(meta), self._tspan(c[1]))

    @v_args(meta=True)
    def entry_best(self, meta: Any, c: list[Any]) -> A.TableEntry:
        names = [x for x in c if isinstance(x, Token) and x.type == "NAME"]
        return A.TableEntry(str(names[1]), None, _order(c), str(names[0]), self._span(meta), self._tspan(names[1]))

    @v_args(meta=True)
    def field_at(self, meta: Any, c: list[Any]) -> A.Field:
        span = self._span(meta)
        return A.Field(A.TableEntry(str(c[2]), c[1], None, None, span, self._tspan(c[2])), str(c[0]), span)

    @v_args(meta=True)
    def field_best(self, meta: Any, c: list[Any]) -> A.Field:
        names = [x for x in c if isinstance(x, Token) and x.type == "NAME"]
        span = self._span(meta)
        return A.Field(A.TableEntry(str(names[2]), None, _order(c), str(names[1]), span, self._tspan(names[2])),
                       str(names[0]), span)

    @v_args(meta=True)
    def member(self, meta: Any, c: list[Any]) -> A.Member:
        return A.Member(c[0], str(c[1]), self._span(meta), self._tspan(c[1]))

    @v_args(meta=True)
    def not_member(self, meta: Any, c: list[Any]) -> A.Unary:
        span = self._span(meta)
        return A.Unary("not", A.Member(c[0], str(c[1]), span, self._tspan(c[1])), span)

    @v_args(meta=True)
    def table_full(self, meta: Any, c: list[Any]) -> A.TableIs:
        return A.TableIs(c[0], "full", self._span(meta))

    @v_args(meta=True)
    def table_empty(self, meta: Any, c: list[Any]) -> A.TableIs:
        return A.TableIs(c[0], "empty", self._span(meta))

    @v_args(meta=True)
    def table_not_full(self, meta: Any, c: list[Any]) -> A.Unary:
        span = self._span(meta)
        return A.Unary("not", A.TableIs(c[0], "full", span), span)

    @v_args(meta=True)
    def table_not_empty(self, meta: Any, c: list[Any]) -> A.Unary:
        span = self._span(meta)
        return A.Unary("not", A.TableIs(c[0], "empty", span), span)

    def order(self, c: list[Any]) -> str:
        return "order:" + str(c[0])

    # ---- timers ------------------------------------------------------------------------------------------
    @v_args(meta=True)
    def timer_def(self, meta: Any, c: list[Any]) -> A.TimerDef:
        return A.TimerDef(str(c[0]), self._span(meta))

    @v_args(meta=True)
    def timer_trigger(self, meta: Any, c: list[Any]) -> A.TimerTrigger:
        return A.TimerTrigger(str(c[-1]), self._span(meta), self._tspan(c[-1]))

    @v_args(meta=True)
    def timer_running(self, meta: Any, c: list[Any]) -> A.TimerRunning:
        return A.TimerRunning(str(c[0]), self._span(meta), self._tspan(c[0]))

    @v_args(meta=True)
    def start_periodic(self, meta: Any, c: list[Any]) -> A.StartTimer:
        return A.StartTimer(str(c[0]), c[1], True, self._span(meta), self._tspan(c[0]))

    @v_args(meta=True)
    def start_once(self, meta: Any, c: list[Any]) -> A.StartTimer:
        return A.StartTimer(str(c[0]), c[1], False, self._span(meta), self._tspan(c[0]))

    @v_args(meta=True)
    def stop_timer(self, meta: Any, c: list[Any]) -> A.StopTimer:
        return A.StopTimer(str(c[0]), self._span(meta), self._tspan(c[0]))

    # ---- expressions ------------------------------------------------------------------------------------
    @v_args(meta=True)
    def or_(self, meta: Any, c: list[Any]) -> A.Binary:
        return A.Binary("or", c[0], c[1], self._span(meta))

    @v_args(meta=True)
    def and_(self, meta: Any, c: list[Any]) -> A.Binary:
        return A.Binary("and", c[0], c[1], self._span(meta))

    @v_args(meta=True)
    def not_(self, meta: Any, c: list[Any]) -> A.Unary:
        return A.Unary("not", c[0], self._span(meta))

    @v_args(meta=True)
    def compare(self, meta: Any, c: list[Any]) -> A.Binary:
        return A.Binary(c[1], c[0], c[2], self._span(meta))

    def cmp_op(self, c: list[Any]) -> str:
        return str(c[0])

    def add_op(self, c: list[Any]) -> str:
        return {"plus": "+", "minus": "-"}.get(str(c[0]), str(c[0]))

    def mul_op(self, c: list[Any]) -> str:
        return {"·": "*"}.get(str(c[0]), str(c[0]))

    @v_args(meta=True)
    def hop_compare(self, meta: Any, c: list[Any]) -> A.Binary:
        kind, n, rhs, where = c[1]
        return _hop(kind, c[0], n, rhs, self._span(meta))

    @v_args(meta=True)
    def sensed_above(self, meta: Any, c: list[Any]) -> A.Sensed:
        return A.Sensed(str(c[0]), "above", c[1], self._span(meta))

    @v_args(meta=True)
    def sensed_below(self, meta: Any, c: list[Any]) -> A.Sensed:
        return A.Sensed(str(c[0]), "below", c[1], self._span(meta))

    @v_args(meta=True)
    def not_suitable(self, meta: Any, c: list[Any]) -> A.Sensed:
        return A.Sensed("impassable", "nonzero", None, self._span(meta))

    @v_args(meta=True)
    def binop(self, meta: Any, c: list[Any]) -> A.Binary:
        return A.Binary(c[1], c[0], c[2], self._span(meta))

    @v_args(meta=True)
    def neg(self, meta: Any, c: list[Any]) -> A.Expr:
        if isinstance(c[0], A.Num) and c[0].value >= 0:  # '-3 ms' is the number -3 ms
            return A.Num(-c[0].value, c[0].unit, self._span(meta))
        return A.Unary("-", c[0], self._span(meta))

    @v_args(meta=True)
    def half(self, meta: Any, c: list[Any]) -> A.Unary:
        return A.Unary("half", c[0], self._span(meta))

    @v_args(meta=True)
    def jitter(self, meta: Any, c: list[Any]) -> A.Unary:
        return A.Unary("jitter", c[0], self._span(meta))

    @v_args(meta=True)
    def number(self, meta: Any, c: list[Any]) -> A.Num:
        return A.Num(_number(c[0]), str(c[1]) if len(c) > 1 else None, self._span(meta))

    def unit(self, c: list[Any]) -> str:
        return str(c[0])

    @v_args(meta=True)
    def numword(self, meta: Any, c: list[Any]) -> A.Num:
        return A.Num(NUMBER_WORDS[str(c[0])], None, self._span(meta))

    def true(self, c: list[Any]) -> A.Bool:
        return A.Bool(True, self._tspan(c[0]))

    def false(self, c: list[Any]) -> A.Bool:
        return A.Bool(False, self._tspan(c[0]))

    def infinity(self, c: list[Any]) -> A.Infinity:
        return A.Infinity(self._tspan(c[0]))

    def name(self, c: list[Any]) -> A.Name:
        return A.Name(str(c[0]), self._tspan(c[0]))

    def dotted(self, c: list[Any]) -> A.Dotted:
        parts = str(c[0]).split(".")
        return A.Dotted(parts[0], tuple(parts[1:]), self._tspan(c[0]))

    @v_args(meta=True)
    def mine(self, meta: Any, c: list[Any]) -> A.Mine:
        return A.Mine(self._span(meta))

    @v_args(meta=True)
    def my_id(self, meta: Any, c: list[Any]) -> A.MyId:
        return A.MyId(self._span(meta))

    @v_args(meta=True)
    def reading(self, meta: Any, c: list[Any]) -> A.Reading:
        return A.Reading(str(c[0]), self._span(meta))

    @v_args(meta=True)
    def min_of(self, meta: Any, c: list[Any]) -> A.Expr:
        return _fold("min", c, self._span(meta))

    @v_args(meta=True)
    def max_of(self, meta: Any, c: list[Any]) -> A.Expr:
        return _fold("max", c, self._span(meta))

    @v_args(meta=True)
    def received(self, meta: Any, c: list[Any]) -> A.Received:
        return A.Received(str(c[-1]), self._span(meta))

    @v_args(meta=True)
    def norm(self, meta: Any, c: list[Any]) -> A.Norm:
        return A.Norm(c[0], self._span(meta))


def _with_options(send: A.Send, rest: list[Any]) -> A.Send:
    """A send with its destination resolved (``named by E``: late) and its ``with acknowledgement`` / ``retrying up
    to N times [after D]`` options (if any were written)."""
    if isinstance(send.dest, tuple):
        send = replace(send, dest=send.dest[1], late=True)
    if not rest:
        return send
    options = rest[0]
    retries, delay = options.get("retries", (0, None))
    return replace(send, ack=bool(options.get("ack", False)), retries=retries, delay=delay,
                   computed=options["computed"])


MAX_ARRAY = 255


def _length(token: Any, span: A.Span) -> int:
    """The N of ``T name[N]``: a whole number from 1 to MAX_ARRAY."""
    n = _number(token)
    if not isinstance(n, int) or not 1 <= n <= MAX_ARRAY:
        raise RuleTypeError(f"an array holds a whole number of elements from 1 to {MAX_ARRAY}, not {n}", span)
    return n


def _order(children: list[Any]) -> str:
    """The ``least``/``greatest`` of a table phrase (the ``order`` rule's result among the children)."""
    return next(str(x)[6:] for x in children if isinstance(x, str) and not isinstance(x, Token)
                and x.startswith("order:"))


def _fold(op: str, items: list[Any], span: A.Span) -> A.Expr:
    """``min(a, b, c)`` as ``min(min(a, b), c)``."""
    result: A.Expr = items[0]
    for item in items[1:]:
        result = A.Binary(op, result, item, span)
    return result


def _hop(kind: str, subject: Any, n: int, rhs: Any, span: A.Span) -> A.Binary:
    """The hop phrases as core comparisons: within -> |s - r| <= n; smaller -> s <= r - n; larger -> s >= r + n."""
    count = A.Num(n, None, span)
    if kind == "within":
        return A.Binary("<=", A.Norm(A.Binary("-", subject, rhs, span), span), count, span)
    if kind == "smaller":
        return A.Binary("<=", subject, A.Binary("-", rhs, count, span), span)
    return A.Binary(">=", subject, A.Binary("+", rhs, count, span), span)


class _BadNumber(ValueError):
    def __init__(self, message: str, token: Any) -> None:
        super().__init__(message)
        self.token = token


MAX_LITERAL = 2**63  # integer literals beyond 64 bits are refused (and Python's int() refuses > 4300 digits)


def _number(token: Any) -> int | float:
    if isinstance(token, (int, float)):
        return token
    text = str(token)
    shown = text if len(text) <= 30 else text[:27] + "..."
    try:
        value: int | float = int(text, 16) if text.startswith(("0x", "0X")) else \
            float(text) if "." in text or "e" in text.lower() else int(text)
    except ValueError:
        raise _BadNumber(f"the number {shown} cannot be represented ({len(text)} digits)", token) from None
    if isinstance(value, float) and not math.isfinite(value):
        raise _BadNumber(f"the number {shown} is out of range (larger than a double)", token)
    if isinstance(value, int) and abs(value) >= MAX_LITERAL:
        raise _BadNumber(f"the number {shown} is out of range (integer literals have at most 64 bits)", token)
    return value


MAX_DEPTH = 100


def _depth(tree: Tree[Any]) -> int:
    """The nesting depth of a parse tree, measured without recursion."""
    deepest, stack = 0, [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        stack.extend((child, depth + 1) for child in node.children if isinstance(child, Tree))
    return deepest


def _chunks(text: str) -> list[tuple[int, str]]:
    """Split a file into (first line, text) pieces: a piece starts at a column-0 line that begins with a definition
    keyword, or at any column-0 word once the text before it ends with '.' (so a misspelt keyword starts a piece of
    its own instead of hiding in the previous definition)."""
    starts = [0]
    offset = 0
    finished = True  # does the text so far end with a '.' (comments aside)?
    for line in text.splitlines(keepends=True):
        if line[:1].isalpha() or line[:1] == "_":
            if offset and (finished or DEFINITION_START.match(line)):
                starts.append(offset)
        code = line.split("#", 1)[0].strip()
        if code:
            finished = code.endswith(".")
        offset += len(line)
    pieces: list[tuple[int, str]] = []
    first_line = 1
    for i, start in enumerate(starts):
        end = starts[i + 1] if i + 1 < len(starts) else len(text)
        piece = text[start:end]
        pieces.append((first_line, piece))
        first_line += piece.count("\n")
    return pieces


_ACCEPTS: dict[tuple[int, ...], frozenset[str]] = {}
"""The terminals the parser accepts, by its LALR state stack: lark finds them by trying every terminal on a copy of
the parser, the most costly part of a syntax error; a file of many broken definitions hits the same few stacks."""


def _accepted(exc: UnexpectedInput) -> frozenset[str]:
    parser = getattr(exc, "interactive_parser", None)
    stack = getattr(getattr(parser, "parser_state", None), "state_stack", None)
    if stack is None:
        return frozenset(getattr(exc, "accepts", None) or getattr(exc, "expected", None) or ())
    key = tuple(stack)
    found = _ACCEPTS.get(key)
    if found is None:
        found = frozenset(getattr(exc, "accepts", None) or getattr(exc, "expected", None) or ())
        if len(_ACCEPTS) >= 4096:
            _ACCEPTS.clear()
        _ACCEPTS[key] = found
    return found


def _syntax_error(exc: UnexpectedInput, filename: str, piece: str) -> RuleSyntaxError:
    names = _terminal_names()
    line = getattr(exc, "line", None) or 1
    column = getattr(exc, "column", None) or 1
    hint: str | None
    if isinstance(exc, UnexpectedCharacters):
        char = exc.char
        if char in UNICODE_OPERATORS:
            hint = f"write {UNICODE_OPERATORS[char]} instead of {char}"
        elif char == '"':
            hint = "a string must end on the line it starts"
        else:
            hint = "only ASCII operators, names, numbers and \"strings\" are allowed"
        return RuleSyntaxError(f"unexpected character {char!r}", A.Span(filename, line, column), hint)
    token = getattr(exc, "token", None)
    expected = sorted(_accepted(exc))
    shown = [names[e] for e in expected if e in names] + [e.lower() for e in expected if e not in names
                                                          and not e.startswith("__")]
    is_end = token is None or token.type == "$END"
    hint = None
    if token is None or is_end:
        text_before = piece.rstrip()  # point just after the last text of the definition
        line = text_before.count("\n") + 1
        column = len(text_before.rsplit("\n", 1)[-1]) + 1
        what = "unexpected end of the definition"
    else:
        what = f"unexpected {names.get(token.type, repr(str(token))) if token.type != 'NAME' else repr(str(token))}"
        if token.type != "NAME" and names.get(token.type) is None:
            what = f"unexpected {str(token)!r}"
    if "DOT" in expected and (is_end or (token is not None and DEFINITION_START.match(str(token)))):
        hint = "'.' missing at the end of the definition"
    elif token is not None and str(token) == "=" and any(names.get(e) == "':='" for e in expected):
        hint = "':=' assigns; '=' compares"
    elif token is not None and str(token) == ">" and piece.split("\n")[line - 1][: column - 1].rstrip().endswith("<"):
        hint = "a message without fields is written without <>: message ping as AM type 0x20."
    elif [names.get(e) for e in expected] == ["'to'"]:
        hint = "send a value and a message type: 'send my hopcount to vicinity', 'send h + 1 hopcount to vicinity'"
    elif token is not None and token.type == "NAME" and (typed := _after_let(piece, line, column)) is not None:
        types = sorted(LOCAL_TYPES)
        closest = did_you_mean(typed, types)
        hint = (f"{typed} is not a type: a typed local is 'let TYPE NAME := E', TYPE one of {', '.join(types)}"
                + (f" ({closest})" if closest else ""))
    elif token is not None and token.type == "NAME":
        keywords = [names[e].strip("'") for e in expected if e in names and names[e].startswith("'")]
        hint = did_you_mean(str(token), keywords)
    if hint is None and not is_end:
        before = piece.split("\n")[line - 1][: column - 1]
        words = list(_WORDS.finditer(before))
        if words:
            word = words[-1].group()
            keywords = _keywords()
            if word not in keywords:
                fix = _misspelt_keyword(piece, line, words[-1].start(), word, keywords, (line, column))
                if fix is not None:  # the word before is the mistake: report it there
                    return RuleSyntaxError(f"unknown word {word!r}", A.Span(filename, line, words[-1].start() + 1),
                                           f"did you mean {fix}?")
    if hint is None and shown:
        hint = "expected " + (", ".join(shown[:8]) + (" ..." if len(shown) > 8 else ""))
    return RuleSyntaxError(what, A.Span(filename, line, column), hint)


_WORDS = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _misspelt_keyword(piece: str, line: int, start: int, word: str, keywords: list[str],
                      failed_at: tuple[int, int]) -> str | None:
    """The keyword ``word`` (at ``start`` of ``line`` in ``piece``) is a misspelling of, when writing that keyword
    instead lets the parser get past where it failed (``recieve a ping`` → ``receive``); None when no close keyword
    does. At most three candidates are tried, each one parse of the definition."""
    lines = piece.split("\n")
    for candidate in difflib.get_close_matches(word, sorted(set(keywords)), n=3, cutoff=0.6):
        text = lines[line - 1]
        fixed = "\n".join(lines[: line - 1] + [text[:start] + candidate + text[start + len(word):]] + lines[line:])
        try:
            get_parser().parse(fixed)
        except UnexpectedInput as exc:
            shift = len(candidate) - len(word)
            at = (getattr(exc, "line", None) or 1, (getattr(exc, "column", None) or 1) - (shift if
                  (getattr(exc, "line", None) or 1) == line else 0))
            if at <= failed_at:
                continue
        return candidate
    return None
LOCAL_TYPES = tuple(FIELD_FORMATS)  # the scalar types: every integer width, double, bool


def _after_let(piece: str, line: int, column: int) -> str | None:
    """The word between ``let`` and the unexpected name at (line, column), when that word is no type: ``let uint9 q``
    gives ``uint9``."""
    before = piece.split("\n")[line - 1][: column - 1].split()
    if len(before) >= 2 and before[-2] == "let" and before[-1] not in LOCAL_TYPES and _WORDS.fullmatch(before[-1]):
        return before[-1]
    return None


def _defined_names(piece: str) -> list[str]:
    """What a definition that failed to parse was about to define, read from its first words (``message hopcount
    <...``, a misspelt ``messge hopcount``, ``defrule Push :``, ``import state a, b from``): the checker does not
    report their uses as undefined, so one mistake is one error."""
    lines = [line.split("#", 1)[0] for line in piece.splitlines()]
    code = " ".join(lines)
    words = _WORDS.findall(code.split(":", 1)[0] if code.lstrip().startswith("defrule") else code)
    names: list[str] = []
    if len(words) >= 2:
        if words[0] == "import":
            imported = words[2:] if len(words) > 2 and words[1] in ("state", "rule") else words[1:]
            names = imported[: imported.index("from")] if "from" in imported else imported
        elif words[0] != "leds":
            names = [words[1]]
    for line in lines[1:]:  # a definition swallowed by this one (an indented line after a missing '.')
        inner = DEFINITION_START.match(line.lstrip())
        if inner is not None:
            found = _WORDS.findall(line.lstrip()[inner.end():])
            names.extend(found[:1] if inner.group(1) != "import" else [])
    return names


def parse_text(text: str, filename: str = "<string>") -> A.RuleFile:
    """Parse the text of one rule file; raises :class:`RuleErrors` listing every syntax error."""
    tree, errors = parse_partial(text, filename)
    if errors:
        raise RuleErrors(errors)
    return tree


def parse_partial(text: str, filename: str = "<string>") -> tuple[A.RuleFile, list[RuleError]]:
    """Parse what can be parsed: the definitions that are well formed, and the syntax errors of the others."""
    parser = get_parser()
    builder = _ToAst(filename)
    items: list[A.Item] = []
    errors: list[RuleError] = []
    broken: list[str] = []
    for first_line, piece in _chunks(text):
        offset = first_line - 1  # lark counts lines from the piece's start; spans count from the file's
        try:
            tree = parser.parse(piece)
        except UnexpectedInput as exc:
            error = _syntax_error(exc, filename, piece)
            if error.span is not None:
                error.span = replace(error.span, line=error.span.line + offset)
            errors.append(error)
            broken.extend(_defined_names(piece))
            continue
        depth = _depth(tree)
        if depth > MAX_DEPTH:  # later passes recurse over the tree: bound it here, with a message
            errors.append(RuleSyntaxError(f"this definition is nested too deeply ({depth} levels; the limit is "
                                          f"{MAX_DEPTH})", A.Span(filename, first_line, 1),
                                          "split long sums and chains of operators with intermediate state"))
            broken.extend(_defined_names(piece))
            continue
        builder.offset = offset
        try:
            items.extend(builder.transform(tree))
        except VisitError as exc:
            if isinstance(exc.orig_exc, _BadNumber):
                token = exc.orig_exc.token
                line = (getattr(token, "line", None) or 1) + offset
                errors.append(RuleSyntaxError(str(exc.orig_exc), A.Span(filename, line, getattr(token, "column", 1)
                                                                        or 1)))
            elif isinstance(exc.orig_exc, RuleError):
                errors.append(exc.orig_exc)
            else:  # a bug in the transformer must still not leak a lark traceback
                errors.append(RuleSyntaxError(f"cannot read this definition ({exc.orig_exc})",
                                              A.Span(filename, first_line, 1)))
    attach_sources(errors, {filename: text})
    return A.RuleFile(filename, tuple(items), A.Span(filename, 1, 1), tuple(dict.fromkeys(broken))), errors


def parse_expression(text: str) -> A.Expr:
    """Parse one expression (used for scenario overrides such as ``step_size=12``)."""
    tree = parse_text(f"parameter _ := 0.\ndefrule _X : {text} => do nothing.\n", "<expression>")
    rule = tree.items[1]
    assert isinstance(rule, A.Rule) and rule.condition is not None
    return rule.condition[0]  # type: ignore[return-value]
