"""A sweep's rows grouped by grid cell: per cell the number of runs, failures, arrivals, and the mean and 95 %
confidence interval (Student's t) of chosen metrics.

    cells = summarize(rows, metrics=["l_t", "l_r", "ratio"])
    cells[0].params, cells[0].n, cells[0].estimates["ratio"].mean, cells[0].estimates["ratio"].half_width
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Sequence

from motesim.experiments.store import RUN_COLUMNS, SPEC_COLUMNS, TIMING_COLUMNS, override_keys

KEY_METRICS = ("l_t", "l_r", "ratio", "messages")
"""Shown by default when the rows have them (else the first few numeric metrics)."""

_NOT_METRICS = {*SPEC_COLUMNS, *RUN_COLUMNS, *TIMING_COLUMNS, "owner", "gradient"}


@dataclass(frozen=True)
class Estimate:
    """Mean of ``n`` values and the half-width of its ``confidence`` interval (None for fewer than two values)."""

    mean: float | None
    half_width: float | None
    n: int
    confidence: float = 0.95

    def __str__(self) -> str:
        if self.mean is None:
            return "-"
        if self.half_width is None:
            return format_number(self.mean)
        return f"{format_number(self.mean)} ± {format_number(self.half_width)}"

    def as_dict(self) -> dict[str, Any]:
        return {"mean": self.mean, "ci95": self.half_width, "n": self.n}


def format_number(value: float) -> str:
    """A figure with the digits its size deserves: 151, 14.4, 2.65."""
    magnitude = abs(value)
    if magnitude >= 100:
        return f"{value:.0f}"
    if magnitude >= 10:
        return f"{value:.1f}"
    return f"{value:.2f}"


def mean_ci(values: Iterable[float | int | bool | None], confidence: float = 0.95) -> Estimate:
    """Mean and Student-t confidence half-width of the values that are not None (booleans count as 0/1)."""
    data = [float(v) for v in values if v is not None]
    n = len(data)
    if n == 0:
        return Estimate(None, None, 0, confidence)
    mean = math.fsum(data) / n
    if n < 2:
        return Estimate(mean, None, n, confidence)
    from scipy.stats import t

    sd = math.sqrt(math.fsum((x - mean) ** 2 for x in data) / (n - 1))
    return Estimate(mean, float(t.ppf(0.5 + confidence / 2, n - 1)) * sd / math.sqrt(n), n, confidence)


@dataclass
class Cell:
    """One grid cell: the runs sharing scenario, kind and overrides (they differ only in seed)."""

    scenario: str
    kind: str
    params: dict[str, Any]
    n: int = 0
    failed: int = 0
    arrived: int | None = None
    estimates: dict[str, Estimate] = field(default_factory=dict)
    errors: list[str] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return {"scenario": self.scenario, "kind": self.kind, "params": self.params, "n": self.n,
                "failed": self.failed, "arrived": self.arrived,
                "metrics": {name: e.as_dict() for name, e in self.estimates.items()}, "errors": self.errors}


def numeric_metrics(rows: Iterable[Mapping[str, Any]]) -> list[str]:
    """Columns that hold numbers (not booleans) in some ok row and are neither spec, override nor timing columns."""
    names: dict[str, None] = {}
    for row in rows:
        if row.get("status") != "ok":
            continue
        params = set(override_keys(row))
        for name, value in row.items():
            if (name not in _NOT_METRICS and name not in params and isinstance(value, (int, float))
                    and not isinstance(value, bool)):
                names[name] = None
    return list(names)


def default_metrics(rows: Sequence[Mapping[str, Any]], count: int = 4) -> list[str]:
    """:data:`KEY_METRICS` that the rows have, else their first ``count`` numeric metrics."""
    available = numeric_metrics(rows)
    chosen = [name for name in KEY_METRICS if name in available]
    return chosen or available[:count]


def _number(value: Any) -> float | None:
    return float(value) if isinstance(value, (int, float)) else None


def summarize(rows: Iterable[Mapping[str, Any]], metrics: Sequence[str] | None = None) -> list[Cell]:
    """Group ``rows`` by (scenario, kind, overrides), in order of first appearance, and estimate ``metrics``
    (default :func:`default_metrics`) over each cell's ok runs."""
    rows = list(rows)
    chosen = list(metrics) if metrics is not None else default_metrics(rows)
    groups: dict[tuple[str, str, str], list[Mapping[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row["scenario"], row["kind"], row["overrides"]), []).append(row)
    cells = []
    for (scenario, kind, _), members in groups.items():
        params = {name: members[0].get(name) for name in override_keys(members[0])}
        ok = [row for row in members if row.get("status") == "ok"]
        cell = Cell(scenario, kind, params, n=len(members), failed=len(members) - len(ok))
        if any("arrived" in row for row in ok):
            cell.arrived = sum(1 for row in ok if row.get("arrived") is True)
        cell.estimates = {name: mean_ci(_number(row.get(name)) for row in ok) for name in chosen}
        cell.errors = sorted({str(row.get("error")) for row in members if row.get("status") != "ok"})
        cells.append(cell)
    return cells


__all__ = ["Cell", "Estimate", "KEY_METRICS", "default_metrics", "mean_ci", "numeric_metrics", "summarize"]
