"""The checked program and its parts: message types (packed layouts, declared ranges), the integer types and their
wrap-around, state variables, sensors, rules, parameters (with overrides) and constant expressions. Built by
:mod:`motesim.lang.loader`, compiled by :mod:`motesim.lang.compiler`.
"""

from __future__ import annotations

import math
import re
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from motesim.lang import ast as A
from motesim.lang.errors import RuleError, RuleErrors, RuleNameError, RuleTypeError, did_you_mean

INFINITY = A.INFINITY
TICKS_PER_SECOND_MS = 1024  # TinyOS binary milliseconds per second
MAX_PAYLOAD = 28
INT_TYPES: dict[str, tuple[str, int, int]] = {  # integer type: (struct format, low, high)
    "int8": ("b", -0x80, 0x7F), "uint8": ("B", 0, 0xFF),
    "integer": ("h", -0x8000, 0x7FFF), "int16": ("h", -0x8000, 0x7FFF), "uint16": ("H", 0, 0xFFFF),
    "long": ("i", -0x80000000, 0x7FFFFFFF), "int32": ("i", -0x80000000, 0x7FFFFFFF), "uint32": ("I", 0, 0xFFFFFFFF),
}
"""The integer types the language states; ``integer`` is int16 and ``long`` int32 (as documented)."""
INT_RANGES = {name: (low, high) for name, (_, low, high) in INT_TYPES.items()}
FIELD_FORMATS = {**{name: fmt for name, (fmt, _, _) in INT_TYPES.items()}, "double": "f", "bool": "B"}
UNIT_SCALE = {None: 1, "ms": 1, "s": TICKS_PER_SECOND_MS, "ft": 1}


def field_format(f: A.FieldDef) -> str:
    """A field's ``struct`` format, packed little-endian: a scalar's, or an array's elements one after the other
    (a struct element's fields in order, no padding)."""
    if not f.length:
        return FIELD_FORMATS[f.type]
    element = "".join(FIELD_FORMATS[x.type] for x in f.fields) if f.type == "struct" else FIELD_FORMATS[f.type]
    return element * f.length


def _flat_store(f: A.FieldDef) -> Callable[[Any], Any]:
    """The store of one packed value of scalar type ``kind``: integers wrap, a bool is 0/1, a double float32."""
    wrap = WRAP.get(f.type)
    if wrap is not None:
        return wrap
    if f.type == "bool":
        return lambda v: 1 if v else 0
    return lambda v: (x if not math.isfinite(x := float(v)) or abs(x) <= FLOAT32_MAX else math.copysign(math.inf, x))


def array_zero(f: A.FieldDef) -> list[Any]:
    """An array field or state variable before anything is stored: every element 0 (a struct element all 0)."""
    if f.type == "struct":
        return [{x.name: zero(x.type) for x in f.fields} for _ in range(f.length)]
    return [zero(f.type)] * f.length


def convert_array(f: A.FieldDef, value: Any) -> list[Any]:
    """An array value stored into array ``f``: a copy, each element converted to its type (integers wrap)."""
    if f.type == "struct":
        return [{x.name: CONVERT[x.type](e[x.name]) for x in f.fields} for e in value]
    conv = CONVERT[f.type]
    return [conv(v) for v in value]


@dataclass(frozen=True)
class MessageType:
    """A message type: AM type id and packed little-endian layout (integer int16, long int32, int8/uint8/...
    as named, double float32, bool uint8) within the 28-byte payload."""

    name: str
    am_type: int
    fields: tuple[A.FieldDef, ...]
    layout: struct.Struct
    ranged: bool = field(init=False, compare=False)
    """Whether any field declares a range (received frames then get checked); fixed by the fields."""
    _has_bool: bool = field(init=False, compare=False, repr=False)
    _arrays: bool = field(init=False, compare=False, repr=False)
    _bounds: tuple[tuple[int, Any, Any], ...] = field(init=False, compare=False, repr=False)
    """(position, low, high) of every scalar field that declares a range."""

    def __post_init__(self) -> None:  # derived once: decode() and the range check run on every reception
        object.__setattr__(self, "ranged", any(f.low is not None for f in self.fields))
        object.__setattr__(self, "_bounds", tuple((i, f.low, f.high) for i, f in enumerate(self.fields)
                                                  if f.low is not None and f.length == 0))
        object.__setattr__(self, "_has_bool", any(f.type == "bool" for f in self.fields))
        object.__setattr__(self, "_arrays", any(f.length for f in self.fields))

    @property
    def length(self) -> int:
        return self.layout.size

    def encode(self, values: Sequence[Any]) -> bytes:
        """The payload: integers wrap to their field's width (two's complement, as a C assignment to an nx_int16_t
        does; see :func:`wrapper`), doubles beyond float32 become +-inf. An array field packs its elements in
        order (a struct element's fields in order)."""
        if self._arrays:
            return self.layout.pack(*self._flatten(values))
        packed: list[int | float] = []
        for f, v in zip(self.fields, values):
            wrap = WRAP.get(f.type)
            if wrap is not None:
                packed.append(wrap(v))
            elif f.type == "bool":
                packed.append(1 if v else 0)
            else:
                x = float(v)
                packed.append(x if not math.isfinite(x) or abs(x) <= FLOAT32_MAX else math.copysign(math.inf, x))
        return self.layout.pack(*packed)

    def out_of_range(self, values: Sequence[Any]) -> str | None:
        """The first field whose value lies outside its declared range, as ``name=value``; None when all fit."""
        for i, low, high in self._bounds:
            v = values[i]
            if not low <= v <= high:
                return f"{self.fields[i].name}={v}"
        return None

    def _flatten(self, values: Sequence[Any]) -> list[Any]:
        flat: list[Any] = []
        for f, v in zip(self.fields, values):
            if not f.length:
                flat.append(_flat_store(f)(v))
            elif f.type == "struct":
                stores = [(x.name, _flat_store(x)) for x in f.fields]
                flat.extend(store(e[name]) for e in v for name, store in stores)
            else:
                store = _flat_store(f)
                flat.extend(store(e) for e in v)
        return flat

    def _unflatten(self, flat: Sequence[Any]) -> tuple[Any, ...]:
        out: list[Any] = []
        at = 0
        for f in self.fields:
            if not f.length:
                out.append(bool(flat[at]) if f.type == "bool" else flat[at])
                at += 1
            elif f.type == "struct":
                items = []
                for _ in range(f.length):
                    items.append({x.name: bool(flat[at + j]) if x.type == "bool" else flat[at + j]
                                  for j, x in enumerate(f.fields)})
                    at += len(f.fields)
                out.append(items)
            else:
                out.append([bool(v) if f.type == "bool" else v for v in flat[at:at + f.length]])
                at += f.length
        return tuple(out)

    def decode(self, payload: bytes | memoryview) -> tuple[Any, ...]:
        values = self.layout.unpack_from(payload)
        if self._arrays:
            return self._unflatten(values)
        if not self._has_bool:
            return values  # type: ignore[no-any-return]
        return tuple(bool(v) if f.type == "bool" else v for f, v in zip(self.fields, values))


FLOAT32_MAX = 3.4028234663852886e38


def to_int(value: Any) -> int:
    """A number as an integer before wrapping: doubles truncate towards zero, NaN and infinities become 0."""
    if isinstance(value, float) and not math.isfinite(value):
        return 0
    return int(value)


def wrapper(low: int, high: int) -> Callable[[Any], int]:
    """The store into an integer of range low..high: two's complement wrap-around (``(v - low) mod 2^bits + low``),
    as C's conversion to a fixed-width integer does on every mote compiler."""
    mask = high - low

    def wrap(value: Any) -> int:
        if value.__class__ is not int:
            value = to_int(value)
        return ((value - low) & mask) + low
    return wrap


WRAP: dict[str, Callable[[Any], int]] = {name: wrapper(low, high) for name, (low, high) in INT_RANGES.items()}
"""Per integer type, the function storing a value into it (state, struct, list and table fields, message fields)."""
LOCAL_WRAP = wrapper(-2**63, 2**63 - 1)
"""A local integer (``let t := E``) is 64-bit signed: it holds every declared width exactly."""
CONVERT: dict[str, Callable[[Any], Any]] = {**WRAP, "double": float, "bool": bool}
"""Per scalar type, the conversion of a value stored into it."""


def zero(type_name: str) -> Any:
    """The value of a field before anything is stored: 0, 0.0 or FALSE."""
    return 0.0 if type_name == "double" else False if type_name == "bool" else 0


@dataclass(frozen=True)
class StateVar:
    name: str
    type: A.TypeRef
    init: A.Expr | None
    origin: str
    span: A.Span


@dataclass(frozen=True)
class SensorSpec:
    name: str
    period_ms: int | None  # None: read once at boot
    period: A.Expr | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class RuleSpec:
    rule: A.Rule
    origin: str

    @property
    def name(self) -> str:
        return self.rule.name


@dataclass
class Program:
    """A checked program: what the compiler (:mod:`motesim.lang.compiler`) turns into a rule-engine component."""

    files: list[str]
    states: dict[str, StateVar]
    messages: dict[str, MessageType]
    params: dict[str, Any]
    sensors: dict[str, SensorSpec]
    leds: str | None
    rules: list[RuleSpec]
    sources: dict[str, str] = field(default_factory=dict, repr=False)
    _compiled: Any = field(default=None, repr=False)
    timers: tuple[str, ...] = ()
    """The named timers (``timer beacon.``), in load order."""
    warnings: tuple[RuleError, ...] = ()
    """What the checker warned about (:class:`~motesim.lang.errors.RuleWarning`): the program loads all the same."""

    def __repr__(self) -> str:
        names = ", ".join(Path(f).name for f in self.files)
        return f"Program({names}: {len(self.rules)} rules, params={self.params})"

    def rule(self, name: str) -> RuleSpec:
        for spec in self.rules:
            if spec.name == name:
                return spec
        raise KeyError(f"no rule {name!r} (rules: {', '.join(r.name for r in self.rules)})")

    def robot_rule(self) -> str | None:
        """The first rule with an action only a robot can take (:data:`~motesim.lang.ast.ROBOT_ACTIONS`, nested ones
        included), or None: a program with one is robot firmware."""
        for spec in self.rules:
            if any(isinstance(a, A.ROBOT_ACTIONS) for a in A.walk_actions(spec.rule.actions)):
                return str(spec.name)
        return None

    @property
    def rule_names(self) -> list[str]:
        return [r.name for r in self.rules]

    def with_overrides(self, overrides: Mapping[str, Any]) -> "Program":
        """A copy with parameters replaced (names checked, values converted like in the rule files)."""
        params = dict(self.params)
        errors: list[RuleError] = []
        for name, value in overrides.items():
            if name not in params:
                errors.append(RuleNameError(f"unknown parameter {name!r} in overrides", None,
                                            did_you_mean(name, params) or f"parameters: {', '.join(params) or 'none'}"))
                continue
            try:
                params[name] = convert_parameter(value, params[name])
            except RuleTypeError as exc:
                errors.append(RuleTypeError(f"parameter {name}: {exc.message}", exc.span, exc.hint))
        for spec in self.rules:
            for a in A.walk_actions(spec.rule.actions):
                if isinstance(a, A.Send) and isinstance(a.retries, str):
                    retries = params.get(a.retries)
                    if isinstance(retries, bool) or not isinstance(retries, int) or not 0 <= retries <= 255:
                        errors.append(RuleTypeError(f"parameter {a.retries} is a number of retries, a whole number "
                                                    f"from 0 to 255; got {retries!r}", a.span))
                if isinstance(a, A.Gradient) and isinstance(a.equation, str) and params.get(a.equation) not in (1, 2):
                    errors.append(RuleTypeError(f"parameter {a.equation} must be 1 or 2 (the paper's equations), "
                                                f"got {params.get(a.equation)!r}", a.span))
        for check in (send_queue_size, no_route_retry):
            try:
                check(params)
            except RuleTypeError as exc:
                errors.append(exc)
        sensors = {}
        for name, s in self.sensors.items():
            try:
                sensors[name] = SensorSpec(name, sensor_period(s.period, params), s.period)
            except RuleError as exc:
                errors.append(exc)
        if errors:
            raise RuleErrors(errors)
        return Program(self.files, self.states, self.messages, params, sensors, self.leds, self.rules,
                       self.sources, timers=self.timers, warnings=self.warnings)


_VALUE = re.compile(r"^\s*(-?\d+(?:\.\d+)?)\s*(ms|s|ft)?\s*$")


def convert_parameter(value: Any, current: Any) -> Any:
    """Turn an override (number, bool, or text like ``"12 ft"`` / ``"2 s"`` / ``"TRUE"``) into a parameter value
    of the same kind as ``current``."""
    if isinstance(value, str):
        text = value.strip()
        if text in ("TRUE", "FALSE", "true", "false"):
            value = text.lower() == "true"
        elif text == "INFINITY":
            value = INFINITY
        else:
            match = _VALUE.match(text)
            if not match:
                raise RuleTypeError(f"cannot read parameter value {value!r}", None,
                                    "write a number with an optional unit (ms, s, ft), TRUE or FALSE")
            digits = match.group(1)
            if len(digits) > 30:
                raise RuleTypeError(f"parameter value {value[:30]!r}... is out of range ({len(digits)} digits)")
            number = float(digits) if "." in digits else int(digits)
            value = number * UNIT_SCALE[match.group(2)]
    if isinstance(value, float) and not math.isfinite(value):
        raise RuleTypeError(f"parameter value {value!r} is not a finite number")
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 2**63:
        raise RuleTypeError(f"parameter value {value!r} is out of range (at most 64 bits)")
    if isinstance(current, bool) != isinstance(value, bool):
        raise RuleTypeError(f"parameter value {value!r} is not of the parameter's kind ({type(current).__name__})")
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if isinstance(current, int) and float(value).is_integer():
            return int(value)
        return float(value) if isinstance(current, float) or isinstance(value, float) else int(value)
    return value


# ---- parameters and constant expressions -----------------------------------------------------------------
def param_value(value: A.Num | A.Bool | A.Infinity) -> Any:
    if isinstance(value, A.Bool):
        return value.value
    if isinstance(value, A.Infinity):
        return INFINITY
    scaled = value.value * UNIT_SCALE[value.unit]
    return scaled


def constant(e: A.Expr, params: Mapping[str, Any]) -> Any:
    """Evaluate a constant expression (state initial values, sensor periods)."""
    if isinstance(e, A.Num):
        return e.value * UNIT_SCALE[e.unit]
    if isinstance(e, A.Bool):
        return e.value
    if isinstance(e, A.Infinity):
        return INFINITY
    if isinstance(e, A.Name) and e.name in params:
        return params[e.name]
    if isinstance(e, A.Unary) and e.op == "-":
        return -constant(e.operand, params)
    if isinstance(e, A.Unary) and e.op == "half":
        v = constant(e.operand, params)
        return v // 2 if isinstance(v, int) else v / 2
    if isinstance(e, A.Binary) and e.op in "+-*/":
        a, b = constant(e.left, params), constant(e.right, params)
        if e.op == "+":
            return a + b
        if e.op == "-":
            return a - b
        if e.op == "*":
            return a * b
        if not b:
            raise RuleTypeError("division by zero in a constant", e.span)
        return a // b if isinstance(a, int) and isinstance(b, int) else a / b
    raise RuleTypeError("this must be a constant (numbers and parameters only)", e.span)


SEND_QUEUE = "send_queue"
SEND_QUEUE_DEFAULT = 12  # CTP's forwarding queue on most platforms (TinyOS tos/lib/net/ctp)
MAX_SEND_QUEUE = 255


def send_queue_size(params: Mapping[str, Any], span: A.Span | None = None) -> int:
    """How many sends a mote holds at once (waiting or on the radio): ``parameter send_queue := N.``, default 12."""
    value = params.get(SEND_QUEUE, SEND_QUEUE_DEFAULT)
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_SEND_QUEUE:
        raise RuleTypeError(f"parameter {SEND_QUEUE} is the size of the mote's send queue, a whole number from 1 to "
                            f"{MAX_SEND_QUEUE}; got {value!r}", span)
    return value


MAX_PERIOD = 2**32 - 1  # TinyOS timers count 32-bit binary milliseconds
MAX_RETRY_DELAY = 0xFFFF
"""The longest wait before a retry, in ms: CTP computes its retransmit delay in a uint16 (startRetxmitTimer)."""
NO_ROUTE_RETRY = "no_route_retry"
NO_ROUTE_RETRY_DEFAULT = 10000  # CTP's NO_ROUTE_RETRY (tos/lib/net/ctp/CtpForwardingEngine.h), in ms


def no_route_retry(params: Mapping[str, Any], span: A.Span | None = None) -> int:
    """How long a message whose destination ``named by E`` is no mote address waits at the head of its queue
    before E is evaluated again: ``parameter no_route_retry := D.``, default 10 000 ms (CTP's NO_ROUTE_RETRY)."""
    value = params.get(NO_ROUTE_RETRY, NO_ROUTE_RETRY_DEFAULT)
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_RETRY_DELAY:
        raise RuleTypeError(f"parameter {NO_ROUTE_RETRY} is how long a message without a route waits before its "
                            f"destination is evaluated again, a whole number of ms from 1 to {MAX_RETRY_DELAY}; "
                            f"got {value!r}", span)
    return value


def sensor_period(expr: A.Expr | None, params: Mapping[str, Any]) -> int | None:
    """A sensor's period in binary milliseconds (None: read once), checked: a constant from 1 ms to 2^32 - 1 ms."""
    if expr is None:
        return None
    value = constant(expr, params)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise RuleTypeError(f"the sensor period must be a finite time, got {value!r}", expr.span)
    period = int(value)
    if not 1 <= period <= MAX_PERIOD:
        raise RuleTypeError(f"the sensor period must be from 1 ms to {MAX_PERIOD} ms (32-bit timer), got {value!r}",
                            expr.span)
    return period
