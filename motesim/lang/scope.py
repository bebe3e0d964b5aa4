"""Scopes: what each rule file sees (its own definitions, the state and rules it imports by name, and every
message, parameter, sensor and ``leds display`` of the files it imports, transitively)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from motesim.lang import ast as A
from motesim.lang.errors import RuleError, RuleImportError, RuleNameError, did_you_mean


def display_path(path: str) -> str:
    """``path`` relative to the working folder when it lies inside it (how errors and program files name it)."""
    try:
        return str(Path(path).relative_to(Path.cwd()))
    except ValueError:
        return path


@dataclass
class SourceFile:
    path: str
    tree: A.RuleFile | None
    text: str
    imports: list[tuple[A.Import, str | None]] = field(default_factory=list)  # (import, resolved path)


@dataclass
class Scope:
    """What one file sees. Values are (definition, origin path)."""

    states: dict[str, tuple[A.StateDef, str]] = field(default_factory=dict)
    rules: dict[str, tuple[A.Rule, str]] = field(default_factory=dict)
    messages: dict[str, tuple[A.MessageDef, str]] = field(default_factory=dict)
    params: dict[str, tuple[A.ParamDef, str]] = field(default_factory=dict)
    sensors: dict[str, tuple[A.SensorDef, str]] = field(default_factory=dict)
    leds: list[tuple[A.LedsDisplay, str]] = field(default_factory=list)
    broken: frozenset[str] = frozenset()
    """Names that definitions which failed to parse (in any loaded file) would have defined."""
    undefined: dict[str, RuleError] = field(default_factory=dict)
    """The error reported for each undefined name so far (the checker reports a name once per file)."""
    timers: dict[str, tuple[A.TimerDef, str]] = field(default_factory=dict)


class ScopeBuilder:
    def __init__(self, files: dict[str, SourceFile], errors: list[RuleError]) -> None:
        self.files = files
        self.errors = errors
        self.scopes: dict[str, Scope] = {}
        self.globals_cache: dict[str, Scope] = {}

    def _globals(self, path: str, seen: frozenset[str] = frozenset()) -> Scope:
        """Messages, parameters, sensors and leds of a file and of everything it imports."""
        if path in self.globals_cache:
            return self.globals_cache[path]
        scope = Scope()
        entry = self.files.get(path)
        if entry is None or entry.tree is None or path in seen:
            return scope
        for _, target in entry.imports:
            if target is not None and target not in seen:
                inner = self._globals(target, seen | {path})
                for kind in ("messages", "params", "sensors", "timers"):
                    for name, value in getattr(inner, kind).items():
                        getattr(scope, kind).setdefault(name, value)
                for value in inner.leds:
                    if value not in scope.leds:
                        scope.leds.append(value)
        for item in entry.tree.items:
            match item:
                case A.MessageDef():
                    scope.messages[item.name] = (item, path)
                case A.ParamDef():
                    scope.params[item.name] = (item, path)
                case A.SensorDef():
                    scope.sensors[item.name] = (item, path)
                case A.TimerDef():
                    scope.timers[item.name] = (item, path)
                case A.LedsDisplay():
                    scope.leds.append((item, path))
        self.globals_cache[path] = scope
        return scope

    def scope(self, path: str, seen: frozenset[str] = frozenset()) -> Scope:
        if path in self.scopes:
            return self.scopes[path]
        entry = self.files.get(path)
        scope = Scope()
        if entry is None or entry.tree is None or path in seen:
            return scope
        g = self._globals(path)
        scope.messages, scope.params, scope.sensors, scope.leds = dict(g.messages), dict(g.params), \
            dict(g.sensors), list(g.leds)
        scope.timers = dict(g.timers)
        own: dict[str, A.Item] = {}
        for item in entry.tree.items:
            if isinstance(item, (A.StateDef, A.Rule, A.MessageDef, A.ParamDef, A.SensorDef, A.TimerDef)):
                name_kind = {A.Rule: "rule", A.MessageDef: "message", A.SensorDef: "sensor",
                             A.TimerDef: "timer"}.get(type(item), "value")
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
            table: dict[str, Any] = inner.states if imp.kind == "state" else inner.rules
            mine: dict[str, Any] = scope.states if imp.kind == "state" else scope.rules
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
