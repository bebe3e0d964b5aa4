"""Loading rule files into a checked :class:`Program`: imports (with cycle detection), scopes, overrides, and the
checker (names, types, message layouts, activations, unreachable rules). Every problem found is collected; a load
that found any raises :class:`~motesim.lang.errors.RuleErrors` listing all of them.

Scoping: a file sees its own definitions, the state variables and rules it imports by name, and every message type,
parameter, sensor and ``leds display`` declaration of the files it imports (transitively): those are the shared
protocol. Loading several files into one program merges them in order; the same definition reached twice (e.g.
``Propagate`` defined in wavefront.rules and imported by pull.rules) is one definition, and rules keep the position
of their first appearance.
"""

from __future__ import annotations

import math
import re
import struct
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

from motesim.lang import ast as A
from motesim.lang.errors import (
    RuleError,
    RuleErrors,
    RuleImportError,
    RuleNameError,
    RuleStructureError,
    RuleTypeError,
    attach_sources,
    did_you_mean,
)
from motesim.lang.parser import parse_partial

INFINITY = A.INFINITY
TICKS_PER_SECOND_MS = 1024  # TinyOS binary milliseconds per second
MAX_PAYLOAD = 28
FIELD_FORMATS = {"integer": "h", "long": "i", "double": "f", "bool": "B"}
UNIT_SCALE = {None: 1, "ms": 1, "s": TICKS_PER_SECOND_MS, "ft": 1}
TRIGGERS = (A.BootTrigger, A.OwnerTrigger, A.ReceiveTrigger, A.UpdatedTrigger)


def rules_dir() -> Path:
    """The folder of the paper's rule files shipped with motesim (``rules/``)."""
    try:
        return Path(str(resources.files("motesim.rules")))
    except ModuleNotFoundError:  # an editable install made before rules/ became motesim.rules
        return Path(__file__).resolve().parents[2] / "rules"


def paper_rules(*names: str) -> list[Path]:
    """Paths of shipped rule files by stem: ``paper_rules("wavefront", "pull")``."""
    return [rules_dir() / (n if n.endswith(".rules") else f"{n}.rules") for n in names]


@dataclass(frozen=True)
class MessageType:
    """A message type: AM type id and packed little-endian layout (integer int16, long int32, double float32,
    bool uint8) within the 28-byte payload."""

    name: str
    am_type: int
    fields: tuple[A.FieldDef, ...]
    layout: struct.Struct

    @property
    def length(self) -> int:
        return self.layout.size

    def encode(self, values: Sequence[Any]) -> bytes:
        """The payload: integers saturate to int16 / int32 (NaN sends 0), doubles beyond float32 become +-inf."""
        packed: list[int | float] = []
        for f, v in zip(self.fields, values):
            if f.type == "integer":
                packed.append(_saturate(v, 0x7FFF))
            elif f.type == "long":
                packed.append(_saturate(v, 0x7FFFFFFF))
            elif f.type == "bool":
                packed.append(1 if v else 0)
            else:
                x = float(v)
                packed.append(x if not math.isfinite(x) or abs(x) <= FLOAT32_MAX else math.copysign(math.inf, x))
        return self.layout.pack(*packed)

    def out_of_range(self, values: Sequence[Any]) -> str | None:
        """The first field whose value lies outside its declared range, as ``name=value``; None when all fit."""
        for f, v in zip(self.fields, values):
            if f.low is not None and not f.low <= v <= f.high:  # type: ignore[operator]
                return f"{f.name}={v}"
        return None

    @property
    def ranged(self) -> bool:
        """Whether any field declares a range (received frames then get checked)."""
        return any(f.low is not None for f in self.fields)

    def decode(self, payload: bytes | memoryview) -> tuple[Any, ...]:
        values = self.layout.unpack_from(payload)
        if not any(f.type == "bool" for f in self.fields):
            return values  # type: ignore[no-any-return]
        return tuple(bool(v) if f.type == "bool" else v for f, v in zip(self.fields, values))


FLOAT32_MAX = 3.4028234663852886e38
INT_RANGES = {"integer": (-0x8000, 0x7FFF), "long": (-0x80000000, 0x7FFFFFFF)}


def _saturate(value: Any, high: int) -> int:
    if isinstance(value, float) and not math.isfinite(value):
        return 0 if math.isnan(value) else high if value > 0 else -high - 1
    return max(-high - 1, min(high, int(value)))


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
    """A checked program: what the compiler (:mod:`motesim.lang.engine`) turns into a rule-engine component."""

    files: list[str]
    states: dict[str, StateVar]
    messages: dict[str, MessageType]
    params: dict[str, Any]
    sensors: dict[str, SensorSpec]
    leds: str | None
    rules: list[RuleSpec]
    sources: dict[str, str] = field(default_factory=dict, repr=False)
    _compiled: Any = field(default=None, repr=False)

    def __repr__(self) -> str:
        names = ", ".join(Path(f).name for f in self.files)
        return f"Program({names}: {len(self.rules)} rules, params={self.params})"

    def rule(self, name: str) -> RuleSpec:
        for spec in self.rules:
            if spec.name == name:
                return spec
        raise KeyError(f"no rule {name!r} (rules: {', '.join(r.name for r in self.rules)})")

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
                errors.append(exc)
        for spec in self.rules:
            for a in _walk_actions(spec.rule.actions):
                if isinstance(a, A.Gradient) and isinstance(a.equation, str) and params.get(a.equation) not in (1, 2):
                    errors.append(RuleTypeError(f"parameter {a.equation} must be 1 or 2 (the paper's equations), "
                                                f"got {params.get(a.equation)!r}", a.span))
        sensors = {}
        for name, s in self.sensors.items():
            try:
                sensors[name] = SensorSpec(name, sensor_period(s.period, params), s.period)
            except RuleError as exc:
                errors.append(exc)
        if errors:
            raise RuleErrors(errors)
        return Program(self.files, self.states, self.messages, params, sensors, self.leds, self.rules,
                       self.sources)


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


# ---- loading ---------------------------------------------------------------------------------------------
@dataclass
class _File:
    path: str
    tree: A.RuleFile | None
    text: str
    imports: list[tuple[A.Import, str | None]] = field(default_factory=list)  # (import, resolved path)


class _Loader:
    def __init__(self) -> None:
        self.files: dict[str, _File] = {}
        self.errors: list[RuleError] = []
        self.broken: set[str] = set()

    def read(self, path: str, stack: tuple[str, ...] = (), at: A.Import | None = None,
             confine: Path | None = None) -> _File | None:
        """Read ``path`` and its imports; ``confine`` is the folder imports must stay in (the root file's)."""
        confine = confine if confine is not None else Path(path).parent
        if path in stack:
            chain = " -> ".join(Path(p).name for p in stack[stack.index(path):] + (path,))
            self.errors.append(RuleImportError(f"import cycle: {chain}", at.span if at else None,
                                               "move the shared definitions into a file both can import"))
            return None
        if path in self.files:
            return self.files[path]
        try:
            text = Path(path).read_text()
        except (OSError, UnicodeDecodeError) as exc:
            message = f"cannot read rule file {path}: {getattr(exc, 'strerror', None) or exc}"
            self.errors.append(RuleImportError(message, at.span if at else None))
            return None
        tree, syntax = parse_partial(text, _display(path))
        self.errors.extend(syntax)
        if syntax:
            self.broken.add(path)
        entry = _File(path, tree, text)
        self.files[path] = entry
        if tree is not None:
            for item in tree.items:
                if isinstance(item, A.Import):
                    target, problem = _resolve(item.path, path, confine)
                    if target is None:
                        self.errors.append(RuleImportError(problem or f"imported file {item.path!r} not found",
                                                           item.span, None if problem else
                                                           f"looked next to {_display(path)} and in {rules_dir()}"))
                        entry.imports.append((item, None))
                        continue
                    entry.imports.append((item, target))
                    self.read(target, stack + (path,), item, confine)
        return entry


def _display(path: str) -> str:
    try:
        return str(Path(path).relative_to(Path.cwd()))
    except ValueError:
        return path


MAX_PATH = 1024
MAX_NAME = 255


def rule_file_name_problem(name: str) -> str | None:
    """Why ``name`` cannot be the name of a rule file (None when it can): rule files are ``*.rules``, and a name
    with a NUL character or longer than the system allows is refused before any file is touched."""
    if "\0" in name:
        return "the file name contains a NUL character"
    if len(name) > MAX_PATH or any(len(part) > MAX_NAME for part in name.split("/")):
        return f"the file name is too long ({len(name)} characters)"
    if not name.endswith(".rules"):
        return "not a rule file (rule files are named NAME.rules)"
    return None


def _resolve(name: str, importer: str, tree: Path) -> tuple[str | None, str | None]:
    """The file an import names, looked up next to the importer and then in the shipped rules/, staying inside
    ``tree`` (the root file's folder) or rules/; or None and why."""
    problem = rule_file_name_problem(name)
    if problem is not None:
        return None, f"cannot import {_short(name)}: {problem}"
    allowed = [tree.resolve(), rules_dir().resolve()]
    outside = False
    for base in (Path(importer).parent, rules_dir()):
        try:
            candidate = (base / name).resolve()
            if not any(candidate.is_relative_to(root) for root in allowed):
                outside = True
                continue
            if candidate.is_file():
                return str(candidate), None
        except (OSError, ValueError):
            continue
    if outside:
        return None, (f"cannot import {_short(name)}: imports stay inside the folder of the file given "
                      f"({_display(str(tree))}) and the shipped rules/ folder")
    return None, None


def _short(name: str) -> str:
    return repr(name if len(name) <= 80 else name[:77] + "...")


# ---- scopes ----------------------------------------------------------------------------------------------
@dataclass
class _Scope:
    """What one file sees. Values are (definition, origin path)."""

    states: dict[str, tuple[A.StateDef, str]] = field(default_factory=dict)
    rules: dict[str, tuple[A.Rule, str]] = field(default_factory=dict)
    messages: dict[str, tuple[A.MessageDef, str]] = field(default_factory=dict)
    params: dict[str, tuple[A.ParamDef, str]] = field(default_factory=dict)
    sensors: dict[str, tuple[A.SensorDef, str]] = field(default_factory=dict)
    leds: list[tuple[A.LedsDisplay, str]] = field(default_factory=list)


class _Builder:
    def __init__(self, loader: _Loader) -> None:
        self.loader = loader
        self.errors = loader.errors
        self.scopes: dict[str, _Scope] = {}
        self.globals_cache: dict[str, _Scope] = {}

    def _globals(self, path: str, seen: frozenset[str] = frozenset()) -> _Scope:
        """Messages, parameters, sensors and leds of a file and of everything it imports."""
        if path in self.globals_cache:
            return self.globals_cache[path]
        scope = _Scope()
        entry = self.loader.files.get(path)
        if entry is None or entry.tree is None or path in seen:
            return scope
        for _, target in entry.imports:
            if target is not None and target not in seen:
                inner = self._globals(target, seen | {path})
                for kind in ("messages", "params", "sensors"):
                    for name, value in getattr(inner, kind).items():
                        getattr(scope, kind).setdefault(name, value)
                for value in inner.leds:
                    if value not in scope.leds:
                        scope.leds.append(value)
        for item in entry.tree.items:
            table = {A.MessageDef: scope.messages, A.ParamDef: scope.params, A.SensorDef: scope.sensors}.get(type(item))
            if table is not None:
                table[item.name] = (item, path)  # type: ignore[union-attr]
            elif isinstance(item, A.LedsDisplay):
                scope.leds.append((item, path))
        self.globals_cache[path] = scope
        return scope

    def scope(self, path: str, seen: frozenset[str] = frozenset()) -> _Scope:
        if path in self.scopes:
            return self.scopes[path]
        entry = self.loader.files.get(path)
        scope = _Scope()
        if entry is None or entry.tree is None or path in seen:
            return scope
        g = self._globals(path)
        scope.messages, scope.params, scope.sensors, scope.leds = dict(g.messages), dict(g.params), \
            dict(g.sensors), list(g.leds)
        own: dict[str, A.Item] = {}
        for item in entry.tree.items:
            if isinstance(item, (A.StateDef, A.Rule, A.MessageDef, A.ParamDef, A.SensorDef)):
                name_kind = {A.Rule: "rule", A.MessageDef: "message", A.SensorDef: "sensor"}.get(type(item), "value")
                previous = own.get(f"{name_kind}:{item.name}")
                if previous is not None:
                    self.errors.append(RuleNameError(
                        f"{item.name} is defined twice (first at line {previous.span.line})", item.span,  # type: ignore[union-attr]
                        "rename one of them"))
                    continue
                own[f"{name_kind}:{item.name}"] = item
            if isinstance(item, A.StateDef):
                scope.states[item.name] = (item, path)
            elif isinstance(item, A.Rule):
                scope.rules[item.name] = (item, path)
        for imp, target in entry.imports:
            if target is None:
                continue
            inner = self.scope(target, seen | {path})
            table = inner.states if imp.kind == "state" else inner.rules
            mine = scope.states if imp.kind == "state" else scope.rules
            for name in imp.names:
                if name not in table:
                    self.errors.append(RuleImportError(
                        f"{Path(target).name} defines no {imp.kind} {name}", imp.span,
                        did_you_mean(name, table) or f"its {imp.kind}s: {', '.join(table) or 'none'}"))
                    continue
                if name in mine and mine[name][1] != table[name][1]:
                    self.errors.append(RuleNameError(f"{imp.kind} {name} is imported but also defined here", imp.span))
                    continue
                mine[name] = table[name]
        scope.states = dict(sorted(scope.states.items(), key=lambda kv: kv[1][1] == path))  # imported first
        self.scopes[path] = scope
        return scope


# ---- the checker -----------------------------------------------------------------------------------------
NUMERIC = ("int", "double")


class _Checker:
    """Type and name checks of one rule in the scope of its file."""

    def __init__(self, scope: _Scope, errors: list[RuleError]) -> None:
        self.scope = scope
        self.errors = errors
        self.used_states: set[str] = set()

    def err(self, cls: type[RuleError], message: str, span: A.Span, hint: str | None = None) -> None:
        self.errors.append(cls(message, span, hint))

    def _all_names(self, locals_: dict[str, str]) -> list[str]:
        return list(locals_) + list(self.scope.states) + list(self.scope.params)

    def state_type(self, name: str) -> str:
        kind = self.scope.states[name][0].type.kind
        return {"integer": "int", "long": "int", "double": "double", "bool": "bool"}.get(kind, kind)

    def expr(self, e: A.Expr, locals_: dict[str, str], receive: A.MessageDef | None) -> str:
        """Check an expression; returns its type: int double bool vector struct list any."""
        if isinstance(e, A.Num):
            return "double" if isinstance(e.value, float) else "int"
        if isinstance(e, A.Bool):
            return "bool"
        if isinstance(e, A.Infinity):
            return "int"
        if isinstance(e, A.Name):
            if e.name in locals_:
                return locals_[e.name]
            if e.name in self.scope.states:
                self.used_states.add(e.name)
                kind = self.state_type(e.name)
                return "vector" if kind == "struct" and _is_vector(self.scope.states[e.name][0].type) else kind
            if e.name in self.scope.params:
                value = self.scope.params[e.name][0].value
                return "bool" if isinstance(value, A.Bool) else ("double" if isinstance(value, A.Num)
                                                                 and isinstance(value.value, float) else "int")
            self.err(RuleNameError, f"undefined name {e.name}", e.span,
                     did_you_mean(e.name, self._all_names(locals_)) or "define it as state, a parameter, or bind it")
            return "any"
        if isinstance(e, A.Dotted):
            if e.base not in self.scope.states:
                self.err(RuleNameError, f"undefined name {e.base}", e.span, did_you_mean(e.base, self._all_names(locals_)))
                return "any"
            self.used_states.add(e.base)
            ref = self.scope.states[e.base][0].type
            if ref.kind != "struct" or len(e.fields) != 1:
                self.err(RuleTypeError, f"{e.base} is not a struct with field {'.'.join(e.fields)}", e.span)
                return "any"
            for f in ref.fields:
                if f.name == e.fields[0]:
                    return {"integer": "int", "long": "int"}.get(f.type, f.type)
            self.err(RuleNameError, f"struct {e.base} has no field {e.fields[0]}", e.span,
                     did_you_mean(e.fields[0], [f.name for f in ref.fields]))
            return "any"
        if isinstance(e, A.Mine):
            if receive is None:
                self.err(RuleNameError, "'mine' only means something in a rule triggered by a received message", e.span)
                return "any"
            if receive.name not in self.scope.states:
                self.err(RuleNameError, f"'mine' needs a state variable named {receive.name}", e.span,
                         f"define or import state {receive.name}")
                return "any"
            self.used_states.add(receive.name)
            return self.state_type(receive.name)
        if isinstance(e, A.Received):
            if receive is None:
                self.err(RuleNameError, "'received' only means something in a rule triggered by a received message",
                         e.span)
                return "any"
            f = _message_field(receive, e.field)
            if f is None:
                self.err(RuleNameError, f"message {receive.name} has no field {e.field}", e.span,
                         did_you_mean(e.field, [x.name for x in receive.fields]))
                return "any"
            return {"integer": "int", "long": "int"}.get(f.type, f.type)
        if isinstance(e, A.Norm):
            t = self.expr(e.operand, locals_, receive)
            if t not in NUMERIC + ("vector", "any"):
                self.err(RuleTypeError, f"|...| needs a number or a vector, not {t}", e.span)
            return "int" if t == "int" else "double"
        if isinstance(e, A.Tuple):
            types = [self.expr(item, locals_, receive) for item in e.items]
            return "vector" if len(types) == 2 and all(t in NUMERIC + ("any",) for t in types) else "tuple"
        if isinstance(e, A.Sensed):
            if e.sensor not in self.scope.sensors:
                self.err(RuleNameError, f"sensor {e.sensor} is not declared", e.span,
                         did_you_mean(e.sensor, self.scope.sensors) or f"add: sensor {e.sensor} read at boot.")
            if e.value is not None:
                t = self.expr(e.value, locals_, receive)
                if t not in NUMERIC + ("any",):
                    self.err(RuleTypeError, f"a sensor reading is compared with a number, not {t}", e.value.span)
            return "bool"
        if isinstance(e, A.Unary):
            t = self.expr(e.operand, locals_, receive)
            if e.op == "not":
                if t not in ("bool", "any"):
                    self.err(RuleTypeError, f"'not' needs a truth value, not {t}", e.span)
                return "bool"
            if e.op == "jitter":
                if t not in NUMERIC + ("any",):
                    self.err(RuleTypeError, f"jitter needs a number, not {t}", e.span)
                return "int"
            if t not in NUMERIC + ("vector", "any"):
                self.err(RuleTypeError, f"'{e.op}' needs a number, not {t}", e.span)
            return t
        if isinstance(e, A.Binary):
            lt = self.expr(e.left, locals_, receive)
            rt = self.expr(e.right, locals_, receive)
            if "any" in (lt, rt):
                return "bool" if e.op in ("and", "or", "=", "!=", "<", "<=", ">", ">=") else "any"
            if e.op in ("and", "or"):
                if lt != "bool" or rt != "bool":
                    self.err(RuleTypeError, f"'{e.op}' needs truth values, not {lt} and {rt}", e.span)
                return "bool"
            if e.op in ("=", "!="):
                if (lt in NUMERIC) != (rt in NUMERIC) or ((lt not in NUMERIC) and lt != rt):
                    self.err(RuleTypeError, f"cannot compare {lt} with {rt}", e.span)
                return "bool"
            if e.op in ("<", "<=", ">", ">="):
                if lt not in NUMERIC or rt not in NUMERIC:
                    self.err(RuleTypeError, f"'{e.op}' compares numbers, not {lt} and {rt}", e.span)
                return "bool"
            if "vector" in (lt, rt):
                ok = (e.op in "+-" and lt == rt == "vector") or (e.op == "*" and {lt, rt} <= {"vector", "int", "double"}
                                                                  and not lt == rt == "vector") \
                    or (e.op == "/" and lt == "vector" and rt in NUMERIC)
                if not ok:
                    self.err(RuleTypeError, f"cannot apply '{e.op}' to {lt} and {rt}", e.span,
                             "vectors add to vectors and scale by numbers (g / |g| * step)")
                return "vector"
            if lt not in NUMERIC or rt not in NUMERIC:
                self.err(RuleTypeError, f"'{e.op}' needs numbers, not {lt} and {rt}", e.span)
                return "any"
            return "int" if lt == rt == "int" else "double"
        return "any"

    def assignable(self, target: str, value: str, span: A.Span) -> None:
        if value == "any" or target == "any":
            return
        if target == value or (target == "double" and value == "int") or (target == "vector" and value == "vector"):
            return
        self.err(RuleTypeError, f"cannot assign a {value} to a {target}", span,
                 "an integer takes no fractions; use a double" if (target, value) == ("int", "double") else None)


def _is_vector(ref: A.TypeRef) -> bool:
    return ref.kind == "struct" and len(ref.fields) == 2 and all(f.type in ("double", "integer", "long")
                                                                 for f in ref.fields)


def _message_field(message: A.MessageDef, name: str) -> A.FieldDef | None:
    for f in message.fields:
        if f.name == name:
            return f
    return message.fields[0] if name == message.name and message.fields else None


def _walk_actions(actions: Iterable[A.Action]) -> Iterable[A.Action]:
    for a in actions:
        yield a
        if isinstance(a, A.If):
            yield from _walk_actions([a.then])


def _check_rule(rule: A.Rule, scope: _Scope, errors: list[RuleError]) -> set[str]:
    """Check one rule; returns the state variables it uses."""
    c = _Checker(scope, errors)
    locals_: dict[str, str] = {}
    receive: A.MessageDef | None = None
    triggers = [t for t in (rule.condition or ()) if isinstance(t, TRIGGERS)]
    if len(triggers) > 1:
        c.err(RuleStructureError, f"rule {rule.name} has {len(triggers)} triggers; a rule reacts to one event",
              triggers[1].span, "split it into two rules")
    for term in rule.condition or ():
        if isinstance(term, A.ReceiveTrigger):
            if term.message not in scope.messages:
                c.err(RuleNameError, f"unknown message type {term.message}", term.span,
                      did_you_mean(term.message, scope.messages) or "declare it: message NAME <integer field> as AM type N.")
                continue
            receive = scope.messages[term.message][0]
            if len(term.binders) > len(receive.fields):
                c.err(RuleTypeError, f"message {receive.name} has {len(receive.fields)} field(s), "
                      f"{len(term.binders)} names bound", term.span)
            for b, f in zip(term.binders, receive.fields):
                locals_[b] = {"integer": "int", "long": "int"}.get(f.type, f.type)
            if term.sender:
                locals_[term.sender] = "int"
            if term.angle:
                locals_[term.angle] = "double"
        elif isinstance(term, A.UpdatedTrigger):
            if term.variable not in scope.states:
                c.err(RuleNameError, f"undefined state variable {term.variable}", term.span,
                      did_you_mean(term.variable, scope.states))
            else:
                c.used_states.add(term.variable)
                if term.to is not None:
                    c.expr(term.to, locals_, None)
    for term in rule.condition or ():
        if not isinstance(term, TRIGGERS):
            t = c.expr(term, locals_, receive)
            if t not in ("bool", "any"):
                c.err(RuleTypeError, f"a condition must be true or false, this is a {t}", term.span,
                      "compare it: x = 1, x > 0")
    for action in _walk_actions(rule.actions):
        _check_action(c, action, locals_, receive)
    return c.used_states


def _check_action(c: _Checker, a: A.Action, locals_: dict[str, str], receive: A.MessageDef | None) -> None:
    scope = c.scope
    if isinstance(a, A.Assign):
        value = c.expr(a.value, locals_, receive)
        base = a.target[0]
        if base in scope.params:
            c.err(RuleNameError, f"{base} is a parameter; parameters are constant", a.span,
                  "scenarios override parameters; use a state variable to change it at run time")
            return
        if base not in scope.states:
            c.err(RuleNameError, f"undefined state variable {base}", a.span,
                  did_you_mean(base, list(scope.states) + list(locals_)))
            return
        c.used_states.add(base)
        ref = scope.states[base][0].type
        if len(a.target) == 1:
            target = c.state_type(base)
            if target == "struct":
                target = "vector" if _is_vector(ref) else "struct"
            if target == "list":
                c.err(RuleTypeError, f"{base} is a list; use append and clear", a.span)
                return
            c.assignable(target, value, a.value.span)
        else:
            fields = {f.name: f.type for f in ref.fields}
            if ref.kind != "struct" or a.target[1] not in fields or len(a.target) > 2:
                c.err(RuleNameError, f"{base} has no field {'.'.join(a.target[1:])}", a.span,
                      did_you_mean(a.target[1], fields))
                return
            c.assignable({"integer": "int", "long": "int"}.get(fields[a.target[1]], fields[a.target[1]]), value,
                         a.value.span)
    elif isinstance(a, A.Send):
        if a.message not in scope.messages:
            c.err(RuleNameError, f"unknown message type {a.message}", a.span, did_you_mean(a.message, scope.messages))
            return
        message = scope.messages[a.message][0]
        if a.value is None:
            for f in message.fields:
                if f.name not in scope.states:
                    c.err(RuleNameError, f"'send my {a.message}' needs my state variable {f.name}", a.span,
                          did_you_mean(f.name, scope.states) or f"define or import state {f.name}")
                else:
                    c.used_states.add(f.name)
        else:
            items = a.value.items if isinstance(a.value, A.Tuple) else (a.value,)
            if len(items) != len(message.fields):
                c.err(RuleTypeError, f"message {a.message} has {len(message.fields)} field(s), {len(items)} given",
                      a.span)
            for item, f in zip(items, message.fields):
                t = c.expr(item, locals_, receive)
                c.assignable({"integer": "int", "long": "int"}.get(f.type, f.type), t, item.span)
        if not isinstance(a.dest, str):
            if c.expr(a.dest, locals_, receive) not in ("int", "any"):
                c.err(RuleTypeError, "a destination is a mote id (an integer)", a.span)
            elif isinstance(a.dest, A.Num) and not 0 <= a.dest.value <= 0xFFFF:
                c.err(RuleTypeError, f"mote {a.dest.value} is not an address: mote ids are 16-bit (0..65535)",
                      a.dest.span, "a send to a computed address outside 0..65535 fails at run time with EINVAL")
    elif isinstance(a, A.Activate):
        if a.rule not in scope.rules:
            c.err(RuleNameError, f"unknown rule {a.rule} in activate", a.span,
                  did_you_mean(a.rule, scope.rules) or "define it, or import rule NAME from \"file.rules\"")
        elif scope.rules[a.rule][0].condition is not None:
            c.err(RuleStructureError, f"rule {a.rule} has a condition; only rules without one can be activated",
                  a.span, "drop its condition, or move its body into a rule without one")
    elif isinstance(a, A.Wait):
        if c.expr(a.duration, locals_, receive) not in NUMERIC + ("any",):
            c.err(RuleTypeError, "a waiting time is a number of milliseconds", a.duration.span)
    elif isinstance(a, A.Gradient):
        _need_list(c, a.guides, a.span, ("hopcount", "aoa"))
        if "hopcount" not in scope.states:
            c.err(RuleNameError, "the reversed gradient needs my state variable hopcount", a.span)
        else:
            c.used_states.add("hopcount")
        if isinstance(a.equation, str):
            if a.equation not in scope.params:
                c.err(RuleNameError, f"undefined parameter {a.equation}", a.span,
                      did_you_mean(a.equation, scope.params) or "write 1 or 2, or a parameter holding one")
            elif param_value(scope.params[a.equation][0].value) not in (1, 2):
                c.err(RuleTypeError, f"parameter {a.equation} must be 1 or 2 (the paper's equations)", a.span)
        elif a.equation not in (1, 2):
            c.err(RuleTypeError, f"the paper has equations 1 and 2, not {a.equation}", a.span)
        locals_[a.target] = "vector"
    elif isinstance(a, A.EscapeVector):
        locals_[a.target] = "vector"
    elif isinstance(a, A.MoveStep):
        if a.force in locals_:
            if locals_[a.force] != "vector":
                c.err(RuleTypeError, f"{a.force} is not a vector", a.span)
        elif a.force not in scope.states:
            c.err(RuleNameError, f"undefined name {a.force}", a.span, did_you_mean(a.force, scope.states))
        else:
            c.used_states.add(a.force)
            if not _is_vector(scope.states[a.force][0].type):
                c.err(RuleTypeError, f"{a.force} must be a struct of two numbers (dx, dy)", a.span)
    elif isinstance(a, A.ClearList):
        _need_list(c, a.name, a.span, ())
    elif isinstance(a, A.Append):
        ref = _need_list(c, a.name, a.span, ())
        types = [c.expr(x, locals_, receive) for x in a.item.items]
        if ref is not None:
            if len(types) != len(ref.fields):
                c.err(RuleTypeError, f"list {a.name} holds <{', '.join(f.name for f in ref.fields)}>: "
                      f"{len(ref.fields)} values, {len(types)} given", a.item.span)
            for t, f, x in zip(types, ref.fields, a.item.items):
                c.assignable({"integer": "int", "long": "int"}.get(f.type, f.type), t, x.span)
    elif isinstance(a, A.If):
        if c.expr(a.condition, locals_, receive) not in ("bool", "any"):
            c.err(RuleTypeError, "the condition of 'if' must be true or false", a.condition.span)
    elif isinstance(a, A.SetLeds):
        if c.expr(a.value, locals_, receive) not in ("int", "any"):
            c.err(RuleTypeError, "the LEDs show an integer", a.value.span)
    elif isinstance(a, A.ToggleLed):
        if a.led not in (0, 1, 2):
            c.err(RuleTypeError, f"there are LEDs 0, 1 and 2, not {a.led}", a.span)
    elif isinstance(a, A.Dbg):
        for x in a.args:
            c.expr(x, locals_, receive)


def _need_list(c: _Checker, name: str, span: A.Span, fields: tuple[str, ...]) -> A.TypeRef | None:
    if name not in c.scope.states:
        c.err(RuleNameError, f"undefined list {name}", span, did_you_mean(name, c.scope.states))
        return None
    c.used_states.add(name)
    ref = c.scope.states[name][0].type
    if ref.kind != "list":
        c.err(RuleTypeError, f"{name} is not a list", span)
        return None
    names = [f.name for f in ref.fields]
    for needed in fields:
        if needed not in names:
            c.err(RuleTypeError, f"list {name} needs a field {needed} for the gradient", span)
    return ref


FIELD_LIMITS = {"integer": (-0x8000, 0x7FFF), "long": (-0x80000000, 0x7FFFFFFF)}


def _check_range(f: A.FieldDef, message: str, errors: list[RuleError]) -> None:
    """A message field's ``from LOW to HIGH``: numeric fields only, LOW <= HIGH, within the field's width."""
    if f.low is None or f.high is None:
        return
    if f.type == "bool":
        errors.append(RuleTypeError(f"field {f.name} of message {message} is a bool; a range needs a number", f.span))
        return
    if f.low > f.high:
        errors.append(RuleTypeError(f"field {f.name} of message {message}: the range {f.low} to {f.high} is empty",
                                    f.span, f"write from {f.high} to {f.low}"))
    lo, hi = FIELD_LIMITS.get(f.type, (-math.inf, math.inf))
    if f.type in FIELD_LIMITS and (not float(f.low).is_integer() or not float(f.high).is_integer()):
        errors.append(RuleTypeError(f"field {f.name} of message {message} is an {f.type}; its range needs whole "
                                    f"numbers, got {f.low} to {f.high}", f.span))
    elif f.low < lo or f.high > hi:
        errors.append(RuleTypeError(f"field {f.name} of message {message}: the range {f.low} to {f.high} exceeds "
                                    f"what an {f.type} holds ({lo} to {hi})", f.span))


def _check_definitions(entry: _File, scope: _Scope, errors: list[RuleError]) -> None:
    assert entry.tree is not None
    for item in entry.tree.items:
        if isinstance(item, A.MessageDef):
            size = sum(struct.calcsize("<" + FIELD_FORMATS[f.type]) for f in item.fields)
            if size > MAX_PAYLOAD:
                errors.append(RuleTypeError(f"message {item.name} needs {size} bytes; the payload holds {MAX_PAYLOAD}",
                                            item.span, "drop fields or use narrower types"))
            if not 0 <= item.am_type <= 255:
                errors.append(RuleTypeError(f"AM type {item.am_type} is outside 0..255", item.span))
            names = [f.name for f in item.fields]
            for f in item.fields:
                _check_range(f, item.name, errors)
            for f in item.fields:
                if names.count(f.name) > 1:
                    errors.append(RuleNameError(f"field {f.name} appears twice in message {item.name}", f.span))
                    break
        elif isinstance(item, A.StateDef):
            for f in item.type.fields:
                if f.low is not None:
                    errors.append(RuleTypeError(f"field {f.name} of {item.type.kind} {item.name} has a range; only "
                                                f"message fields declare one (what a received frame may carry)",
                                                f.span))
            if item.init is not None:
                c = _Checker(scope, errors)
                t = c.expr(item.init, {}, None)
                c.assignable({"integer": "int", "long": "int"}.get(item.type.kind, item.type.kind), t, item.init.span)
                bounds = INT_RANGES.get(item.type.kind)
                if bounds is not None and isinstance(item.init, A.Num) and not bounds[0] <= item.init.value <= bounds[1]:
                    errors.append(RuleTypeError(f"{item.init.value} does not fit in {item.type.kind} "
                                                f"({bounds[0]}..{bounds[1]})", item.init.span,
                                                "use long (32 bits) or double for larger values"))
        elif isinstance(item, A.SensorDef) and item.period is not None:
            _Checker(scope, errors).expr(item.period, {}, None)
        elif isinstance(item, A.LedsDisplay):
            if item.variable not in scope.states:
                errors.append(RuleNameError(f"undefined state variable {item.variable}", item.span,
                                            did_you_mean(item.variable, scope.states)))
    ams: dict[int, str] = {}
    for name, (message, _) in scope.messages.items():
        if message.am_type in ams and ams[message.am_type] != name:
            errors.append(RuleTypeError(f"messages {ams[message.am_type]} and {name} share AM type "
                                        f"{message.am_type:#04x}", message.span))
        ams[message.am_type] = name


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
        return (a // b if isinstance(a, int) and isinstance(b, int) else a / b) if b else 0
    raise RuleTypeError("this must be a constant (numbers and parameters only)", e.span)


MAX_PERIOD = 2**32 - 1  # TinyOS timers count 32-bit binary milliseconds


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


# ---- the program -----------------------------------------------------------------------------------------
def _build(paths: Sequence[str | Path], check_unreachable: bool = True) -> tuple[Program | None, list[RuleError],
                                                                                 dict[str, str]]:
    loader = _Loader()
    roots: list[str] = []
    for p in paths:
        problem = rule_file_name_problem(str(p))
        if problem is not None:
            loader.errors.append(RuleImportError(f"cannot read {_short(str(p))}: {problem}"))
            continue
        resolved = str(Path(p).resolve())
        if not resolved.endswith(".rules"):  # a link named x.rules to some other file
            loader.errors.append(RuleImportError(f"cannot read {_short(str(p))}: it links to {_short(resolved)}, "
                                                 "which is not a rule file (rule files are named NAME.rules)"))
            continue
        roots.append(resolved)
        loader.read(resolved)
    builder = _Builder(loader)
    errors = loader.errors
    used: dict[tuple[str, str], set[str]] = {}
    for path, entry in list(loader.files.items()):
        if entry.tree is None:
            continue
        scope = builder.scope(path)
        _check_definitions(entry, scope, errors)
        for item in entry.tree.items:
            if isinstance(item, A.Rule):
                used[(path, item.name)] = _check_rule(item, scope, errors)

    # merge in load order
    states: dict[str, StateVar] = {}
    messages: dict[str, tuple[A.MessageDef, str]] = {}
    params: dict[str, tuple[A.ParamDef, str]] = {}
    sensors: dict[str, tuple[A.SensorDef, str]] = {}
    leds: list[tuple[A.LedsDisplay, str]] = []
    rules: list[RuleSpec] = []
    rule_origin: dict[str, tuple[str, A.Rule]] = {}

    def add(table: dict[str, Any], name: str, value: Any, origin: str, span: A.Span, what: str) -> None:
        if name in table:
            known = table[name]
            known_origin = known.origin if isinstance(known, StateVar) else known[1]
            if known_origin != origin:
                errors.append(RuleNameError(f"{what} {name} is defined in both {Path(known_origin).name} and "
                                            f"{Path(origin).name}", span, "rename one, or import it instead"))
            return
        table[name] = value

    for root in roots:
        entry = loader.files.get(root)
        if entry is None or entry.tree is None:
            continue
        scope = builder.scope(root)
        for kind, table in (("messages", messages), ("params", params), ("sensors", sensors)):
            for name, (definition, origin) in getattr(scope, kind).items():
                add(table, name, (definition, origin), origin, definition.span, kind[:-1].replace("param", "parameter"))
        for value in scope.leds:
            if value not in leds:
                leds.append(value)
        order: list[tuple[str, str]] = []  # rules in position order, imports where they appear
        for item in entry.tree.items:
            if isinstance(item, A.Rule):
                order.append((item.name, root))
            elif isinstance(item, A.Import) and item.kind == "rule":
                for name in item.names:
                    if name in scope.rules:
                        order.append((name, scope.rules[name][1]))
        for name, (definition, origin) in scope.states.items():
            add(states, name, StateVar(name, definition.type, definition.init, origin, definition.span), origin,
                definition.span, "state variable")
        for name, origin in order:
            rule = scope.rules[name][0] if name in scope.rules else None
            if rule is None:
                continue
            if name in rule_origin:
                if rule_origin[name][0] != origin:
                    errors.append(RuleNameError(f"rule {name} is defined in both {Path(rule_origin[name][0]).name} "
                                                f"and {Path(origin).name}", rule.span))
                continue
            rule_origin[name] = (origin, rule)
            rules.append(RuleSpec(rule, origin))
    # imported rules must find their state variables
    for spec in rules:
        for state in sorted(used.get((spec.origin, spec.name), ())):
            if state not in states or states[state].origin != builder.scope(spec.origin).states[state][1]:
                errors.append(RuleImportError(
                    f"rule {spec.name} (from {Path(spec.origin).name}) uses state {state}, which is not loaded",
                    spec.rule.span, f"import state {state} from \"{Path(spec.origin).name}\"."))
    if len(leds) > 1:
        errors.append(RuleNameError("the LEDs can display one variable; several 'leds display' given", leds[1][0].span))

    if check_unreachable and not loader.broken:
        _check_reachability(rules, errors)

    sources = {_display(p): f.text for p, f in loader.files.items()}
    if errors:
        return None, errors, sources
    param_values = {name: param_value(d.value) for name, (d, _) in params.items()}
    message_types = {name: MessageType(name, d.am_type, d.fields,
                                       struct.Struct("<" + "".join(FIELD_FORMATS[f.type] for f in d.fields)))
                     for name, (d, _) in messages.items()}
    sensor_specs = {}
    for name, (d, _) in sensors.items():
        try:
            sensor_specs[name] = SensorSpec(name, sensor_period(d.period, param_values), d.period)
        except RuleError as exc:
            errors.append(exc)
    if errors:
        return None, errors, sources
    program = Program([_display(r) for r in roots], states, message_types, param_values, sensor_specs,
                      leds[0][0].variable if leds else None, rules, sources)
    return program, errors, sources


def _check_reachability(rules: list[RuleSpec], errors: list[RuleError]) -> None:
    activated = {a.rule for spec in rules for a in _walk_actions(spec.rule.actions) if isinstance(a, A.Activate)}
    seen: dict[tuple[Any, ...], str] = {}
    for spec in rules:
        rule = spec.rule
        if rule.condition is None:
            if rule.name not in activated:
                errors.append(RuleStructureError(f"rule {rule.name} has no condition and no rule activates it: "
                                                 "it can never run", rule.span,
                                                 f"add 'activate rule {rule.name}' somewhere, or give it a condition"))
            continue
        key = tuple(rule.condition)
        if key in seen:
            errors.append(RuleStructureError(f"rule {rule.name} can never fire: rule {seen[key]} has the same "
                                             "condition and comes first", rule.span))
        else:
            seen[key] = rule.name


def load_program(paths: Sequence[str | Path] | str | Path, overrides: Mapping[str, Any] | None = None) -> Program:
    """Load, check and merge rule files (in order) into one :class:`Program`, then apply parameter overrides.

    Raises :class:`RuleErrors` listing every problem (syntax, names, types, imports, unreachable rules).
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    program, errors, sources = _build(paths)
    if errors or program is None:
        attach_sources(errors, sources)
        raise RuleErrors(errors)
    return program.with_overrides(overrides) if overrides else program


def check_file(path: str | Path) -> list[RuleError]:
    """All problems of one rule file checked as a program of its own (with its imports); empty when clean."""
    _, errors, sources = _build([path])
    attach_sources(errors, sources)
    return sorted(errors, key=lambda e: (e.span.file, e.span.line, e.span.column) if e.span else ("", 0, 0))
