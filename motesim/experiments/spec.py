"""What one run of an experiment is: a small, picklable, hashable :class:`RunSpec`, and :func:`expand` to build the
cross product of a parameter grid and seeds.

A spec names a scenario (packaged name or path), ``--set`` style overrides, a seed and a kind. Its
:meth:`RunSpec.key` is a content hash (the scenario file's text, a topology file it reads, the overrides, the seed,
the kind, the motesim version and :func:`code_digest`), so a results store can tell a finished run from one whose
inputs or code have changed since.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import itertools
import json
import math
import re
import shlex
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Iterable, Iterator, Mapping, Sequence

from motesim._version import __version__
from motesim.errors import MotesimError
from motesim.safeio import InputFileError, exists, read_bytes, read_text
from motesim.scenarios import EMPTY, ScenarioError, load

KINDS = ("mission", "flood")
"""``mission``: flood then robot navigation; ``flood``: the static network's hop-count flood only."""


class SweepError(MotesimError, ValueError):
    """A sweep cannot be defined or run as asked (bad grid, seeds, store or executor); the message says why."""


MAX_SEED = 2**63 - 1
"""The largest seed: a signed 64-bit integer, what the results store's ``seed`` column (SQLite) holds."""
MAX_RUNS = 10_000_000
"""The most runs one sweep may expand to (its specs are built in memory to run); a larger one is refused, while
``--dry-run`` counts a sweep of any size without building it."""


_KEY = re.compile(r"[A-Za-z_][\w\-]*(\.[\w\-]+)+")


def split_override(item: str) -> tuple[str, str]:
    """``"radio.k = 1.3"`` -> ``("radio.k", "1.3")``; refuses an item without ``=`` or with a bad key."""
    if "=" not in item:
        raise SweepError(f"override {item!r}: expected KEY=VALUE, e.g. radio.k=1.3")
    key, value = (part.strip() for part in item.split("=", 1))
    if not _KEY.fullmatch(key):
        raise SweepError(f"override {item!r}: the key must be a dotted path such as robot.step or radio.k")
    return key, value


def parse_value(raw: str) -> Any:
    """An override's value as the scenario loader reads it: a TOML value, else the bare word as a string.
    Lists and tables stay as their text, so columns hold scalars."""
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        return raw
    return value if isinstance(value, (bool, int, float, str)) else raw


@dataclass(frozen=True)
class RunSpec:
    """One run: ``scenario`` (packaged name or path to a ``.toml``) with ``overrides`` (``"key=value"`` strings, applied
    in the order given), run with ``seed``; ``kind`` is ``"mission"`` or ``"flood"``. The seed is the run's only
    source of randomness."""

    scenario: str
    overrides: tuple[str, ...] = ()
    seed: int = 1
    kind: str = "mission"

    def __post_init__(self) -> None:
        if not isinstance(self.scenario, str) or not self.scenario:
            raise SweepError(f"RunSpec.scenario must be a scenario name or path, got {self.scenario!r}")
        if isinstance(self.overrides, str) or not all(isinstance(o, str) for o in self.overrides):
            raise SweepError(f"RunSpec.overrides must be a sequence of 'key=value' strings, got {self.overrides!r}")
        canonical = tuple("=".join(split_override(o)) for o in self.overrides)
        object.__setattr__(self, "overrides", canonical)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or not 0 <= self.seed <= MAX_SEED:
            raise SweepError(f"RunSpec.seed must be an integer from 0 to 2**63 - 1 (a 64-bit store column), got "
                             f"{str(self.seed)[:40]}")
        if self.kind not in KINDS:
            raise SweepError(f"RunSpec.kind must be one of {', '.join(KINDS)}, got {self.kind!r}")

    def key(self) -> str:
        """A stable hash of everything that determines this run's result (hex, 32 characters): the scenario's
        content, the overrides, the seed, the kind, and the motesim version and :func:`code_digest`."""
        payload = {"scenario": _scenario_name(self.scenario), "content": _content_digest(self.scenario),
                   "overrides": list(self.overrides), "seed": self.seed, "kind": self.kind, "version": __version__,
                   "code": code_digest()}
        text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:32]

    def params(self) -> dict[str, Any]:
        """Each override as its own column (``{"radio.k": 1.3}``), the value parsed as the loader parses it; a key set
        twice keeps its last value, as in the scenario."""
        return {key: parse_value(value) for key, value in map(split_override, self.overrides)}

    def label(self) -> str:
        """A short human-readable name: ``rect-grid radio.k=1.3 seed 4``."""
        parts = [self.scenario, *self.overrides, f"seed {self.seed}"]
        return " ".join(parts if self.kind == "mission" else [*parts, f"({self.kind})"])

    def as_dict(self) -> dict[str, Any]:
        """The spec's fields as flat JSON-able columns (overrides joined as a shell-quoted string)."""
        return {"scenario": self.scenario, "overrides": shlex.join(self.overrides), "seed": self.seed,
                "kind": self.kind}

    def check(self) -> None:
        """Load the scenario with the overrides, raising :class:`~motesim.scenarios.ScenarioError` if it is
        unusable."""
        load(self.scenario, self.overrides)


_CODE_PACKAGES = (("motesim", "motesim"), ("motesim.firmware", "firmware"), ("motesim.rules", "rules"))
"""(package, the name its files are hashed under; the names the digest has always used)."""
_NOT_RESULT_CODE = ("motesim/cli/", "motesim/experiments/", "motesim/trace/", "motesim/testing/", "motesim/plot.py")
"""Code that does not change a run's metrics: the command line, the sweep machinery (but for its runner), traces,
the pytest plugin and the figures."""


@functools.lru_cache(maxsize=1)
def code_digest() -> str:
    """sha256 (16 hex digits) of the source that computes a run: the simulator, firmware, rule files, packaged
    data and scenarios, and ``motesim/experiments/runner.py``. Part of every :meth:`RunSpec.key`, so a fix to the
    simulator makes the runs new, while edits to the CLI, the sweep machinery, traces or plotting do not."""
    digest = hashlib.sha256()
    roots: dict[str, Path] = {}
    for package, label in _CODE_PACKAGES:
        spec = importlib.util.find_spec(package)
        if spec is not None and spec.submodule_search_locations:
            roots[label] = Path(next(iter(spec.submodule_search_locations))).resolve()
    for package, root in roots.items():
        # motesim.firmware and motesim.rules are folders of motesim in a wheel and beside it in a checkout: each
        # file is hashed once, under the same name either way.
        inner = [other for other in roots.values() if other != root and other.is_relative_to(root)]
        for path in sorted(p for p in root.rglob("*") if p.is_file() and "__pycache__" not in p.parts
                           and not any(p.is_relative_to(other) for other in inner)):
            relative = f"{package}/{path.relative_to(root).as_posix()}"
            if path.suffix in (".pyc", ".pyo") or (relative.startswith(_NOT_RESULT_CODE)
                                                    and relative != "motesim/experiments/runner.py"):
                continue
            digest.update(relative.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


def _is_path(scenario: str) -> bool:
    return scenario.endswith(".toml") or "/" in scenario or exists(scenario)


def _scenario_name(scenario: str) -> str:
    return Path(scenario).stem if _is_path(scenario) else scenario


_DIGESTS: dict[tuple[str, int, int], str] = {}
"""sha256 of a file's bytes by (path, mtime_ns, size): keys of many specs read each file once."""


def _file_digest(path: Path) -> str:
    try:
        stat = path.stat()
    except OSError:
        return "unreadable"
    signature = (str(path.resolve()), stat.st_mtime_ns, stat.st_size)
    if signature not in _DIGESTS:
        try:
            _DIGESTS[signature] = hashlib.sha256(read_bytes(path, "scenario input")).hexdigest()
        except InputFileError:
            return "unreadable"
    return _DIGESTS[signature]


def _topology_file(path: Path) -> Path | None:
    """The topology file a scenario names (relative to the scenario's folder), if any."""
    try:
        topo = tomllib.loads(read_text(path, "scenario file")).get("topology", {}).get("file", "")
    except (InputFileError, tomllib.TOMLDecodeError, AttributeError, RecursionError, ValueError):
        return None
    if not isinstance(topo, str) or not topo:
        return None
    return Path(topo) if Path(topo).is_absolute() else path.parent / topo


_TOPOLOGY: dict[str, tuple[str, Path | None]] = {}


def _content_digest(scenario: str) -> str:
    """Digest of the scenario's text plus that of the topology file it names (the run reads both); an unreadable
    file digests as ``unreadable`` (the run itself reports why)."""
    if scenario == EMPTY:
        return "defaults"
    if _is_path(scenario):
        path = Path(scenario)
    else:
        path = Path(str(resources.files("motesim.scenarios") / f"{scenario}.toml"))
    digest = _file_digest(path)
    if _TOPOLOGY.get(str(path), ("",))[0] != digest:
        _TOPOLOGY[str(path)] = (digest, _topology_file(path))
    topology = _TOPOLOGY[str(path)][1]
    return digest if topology is None else f"{digest}+{_file_digest(topology)}"


def _as_text(value: Any) -> str:
    """A grid value as override text: strings as given, Python booleans and numbers as TOML writes them."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value).strip()


def _check_value(scenario: str, base: Sequence[str], key: str, value: str) -> None:
    try:
        load(scenario, (*base, f"{key}={value}"))
    except ScenarioError as exc:
        message = str(exc).removeprefix(f"--set {key}={value}: ").removeprefix(f"--set {key}: ")
        raise ScenarioError(f"grid {key}={value}: {message}") from None


@dataclass(frozen=True)
class SweepPlan:
    """A sweep before it is built: the grid axes (``key=value`` texts), the seeds (a ``range`` stays lazy) and
    the base overrides; :attr:`runs` counts it in constant memory, :meth:`specs` yields its runs one by one."""

    scenario: str
    axes: tuple[tuple[str, ...], ...]
    seeds: Sequence[int]
    base: tuple[str, ...]
    kind: str

    @property
    def cells(self) -> int:
        return math.prod(len(axis) for axis in self.axes)

    @property
    def seed_count(self) -> int:
        seeds = self.seeds
        return (seeds.stop - seeds.start) // seeds.step if isinstance(seeds, range) else len(seeds)

    @property
    def runs(self) -> int:
        return self.cells * self.seed_count

    def contains(self, spec: RunSpec) -> bool:
        """Whether ``spec`` is one of this sweep's runs (in constant time)."""
        cell = spec.overrides[len(self.base):]
        return (spec.scenario == self.scenario and spec.kind == self.kind and spec.seed in self.seeds
                and spec.overrides[:len(self.base)] == self.base and len(cell) == len(self.axes)
                and all(value in axis for value, axis in zip(cell, self.axes)))

    def specs(self) -> Iterator[RunSpec]:
        for cell in itertools.product(*self.axes):
            overrides = (*self.base, *cell)
            for seed in self.seeds:
                yield RunSpec(self.scenario, overrides, seed, self.kind)


def _checked_seeds(seeds: Sequence[int] | Iterable[int]) -> Sequence[int]:
    """The seeds, a ``range`` kept lazy; each an integer from 0 to :data:`MAX_SEED`, none twice."""
    if isinstance(seeds, range):
        if not seeds:
            raise SweepError("a sweep needs at least one seed")
        low, high = min(seeds[0], seeds[-1]), max(seeds[0], seeds[-1])
        if low < 0 or high > MAX_SEED:
            raise SweepError(f"seeds must be integers from 0 to 2**63 - 1 (a 64-bit store column), got "
                             f"{str(low if low < 0 else high)[:40]}")
        return seeds
    listed = list(seeds)
    if not listed:
        raise SweepError("a sweep needs at least one seed")
    for seed in listed:
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
            raise SweepError(f"seeds must be integers from 0 to 2**63 - 1 (a 64-bit store column), got "
                             f"{str(seed)[:40]}")
    if len(set(listed)) != len(listed):
        seen: set[int] = set()
        repeated = next(s for s in listed if s in seen or seen.add(s))  # type: ignore[func-returns-value]
        raise SweepError(f"seed {repeated} is listed twice; each seed runs once per cell")
    return listed


def plan(scenario: str, grid: Mapping[str, Sequence[Any]], seeds: Sequence[int] | Iterable[int],
         base: Sequence[str] = (), kind: str = "mission", check: bool = True) -> SweepPlan:
    """The sweep :func:`expand` builds, checked but not built: with ``check`` the scenario with the ``base``
    overrides and each grid value on its own are loaded (once per value, not per cell)."""
    seeds = _checked_seeds(seeds)
    base_keys = [split_override(item)[0] for item in base]
    if "run.seed" in (*base_keys, *grid):
        raise SweepError("run.seed cannot be set in a sweep: each run's seed is its spec's; give the seeds instead "
                         "(--seeds N --seed-start S)")
    if check:
        load(scenario, base)  # the scenario and the fixed overrides, before any grid value
    axes: list[tuple[str, ...]] = []
    for key, values in grid.items():
        if not isinstance(key, str) or not _KEY.fullmatch(key):
            raise SweepError(f"grid key {key!r} must be a dotted path such as robot.step or radio.k")
        if isinstance(values, str):
            raise SweepError(f"grid {key}: give a list of values, got the string {values!r}")
        values = [_as_text(v) for v in values]
        if not values or any(not v for v in values):
            raise SweepError(f"grid {key}: needs one or more non-empty values, got {list(values)!r}")
        if len(set(values)) != len(values):
            twice = next(v for v in values if values.count(v) > 1)
            raise SweepError(f"grid {key}: value {twice!r} is listed twice")
        if key in base_keys:
            raise SweepError(f"{key} is both a grid axis and a fixed override; give it once")
        if check:
            for value in values:
                _check_value(scenario, base, key, value)
        axes.append(tuple(f"{key}={value}" for value in values))
    if kind not in KINDS:
        raise SweepError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
    return SweepPlan(scenario, tuple(axes), seeds, tuple(base), kind)


def expand(scenario: str, grid: Mapping[str, Sequence[Any]], seeds: Sequence[int] | Iterable[int],
           base: Sequence[str] = (), kind: str = "mission", check: bool = True) -> list[RunSpec]:
    """The runs of a sweep: every combination of ``grid`` values (keys in the order given, the last varying fastest)
    times every seed (fastest of all), each with the ``base`` overrides first, then the cell's.

    ``expand("rect-grid", {"radio.k": ["1", "1.15", "1.3"]}, range(1, 21))`` is 60 specs (values may also be
    Python numbers or booleans). With ``check`` every cell
    is loaded once, so a bad key or value is refused (:class:`~motesim.scenarios.ScenarioError`) before anything
    runs. A sweep of more than :data:`MAX_RUNS` runs is refused (:func:`plan` counts it without building it)."""
    sweep = plan(scenario, grid, seeds, base, kind, check)
    if sweep.runs > MAX_RUNS:
        raise SweepError(f"the sweep has {sweep.runs} runs ({sweep.cells} grid cells x {sweep.seed_count} seeds), "
                         f"more than the {MAX_RUNS} one sweep may run; split it (fewer --seeds or --grid values)")
    if check:
        for cell in itertools.product(*sweep.axes):
            try:
                load(scenario, (*sweep.base, *cell))
            except ScenarioError as exc:
                where = f" (grid cell {' '.join(cell)})" if cell else ""
                raise ScenarioError(f"{exc}{where}") from None
    return list(sweep.specs())


__all__ = ["KINDS", "MAX_RUNS", "MAX_SEED", "RunSpec", "SweepError", "SweepPlan", "code_digest", "expand",
           "parse_value", "plan", "split_override"]
