"""Verdicts computed from data: the statistics behind ``motesim reproduce``.

Every verdict is one of ``reproduced``, ``refuted`` or ``inconclusive``, decided by a rule stated with it, never
written by hand:

* :func:`paired_less` -- a claim "A < B" on runs paired by seed: the 95 % Student-t confidence interval of the mean
  paired difference A - B lies below 0 (reproduced), above 0 (refuted), or contains 0 (inconclusive).
* :func:`equivalent` -- a claim "A is not sensitive to X": the 90 % interval of the mean paired difference lies
  within +-``margin`` of B's mean (reproduced, the two one-sided tests), or the 95 % interval excludes 0 and the
  difference exceeds the margin (refuted); otherwise inconclusive.
* :func:`proportion_at_most` / :func:`proportion_at_least` -- a claim about how often something happens: the exact
  (Clopper-Pearson) 95 % interval of the proportion against the claimed bound.
* :func:`proportions_differ` -- "A happens more often than B": Fisher's exact test, one-sided, at 5 %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from motesim.experiments.summary import format_number, mean_ci

REPRODUCED, REFUTED, INCONCLUSIVE = "reproduced", "refuted", "inconclusive"


@dataclass(frozen=True)
class Interval:
    """A mean (or proportion) with its confidence interval and sample size."""

    mean: float | None
    low: float | None
    high: float | None
    n: int

    def __str__(self) -> str:
        if self.mean is None:
            return "n/a (n = 0)"
        if self.low is None or self.high is None:
            return f"{format_number(self.mean)} (n = {self.n})"
        return f"{format_number(self.mean)} ± {format_number((self.high - self.low) / 2)} (n = {self.n})"


@dataclass(frozen=True)
class Verdict:
    """The verdict, the rule that decided it and the figure it was decided on."""

    verdict: str
    rule: str
    figure: str


def mean_interval(values: Sequence[float | None], confidence: float = 0.95) -> Interval:
    """Mean and Student-t interval of the finite values (:func:`motesim.experiments.summary.mean_ci`)."""
    e = mean_ci([v for v in values if v is not None and math.isfinite(float(v))], confidence)
    if e.mean is None or e.half_width is None:
        return Interval(e.mean, None, None, e.n)
    return Interval(e.mean, e.mean - e.half_width, e.mean + e.half_width, e.n)


def paired(a: dict[int, float | None], b: dict[int, float | None]) -> list[float]:
    """Differences a - b over the seeds both have a value for."""
    return [float(a[s]) - float(b[s]) for s in sorted(a) if s in b and a[s] is not None and b[s] is not None]  # type: ignore[arg-type]


def paired_less(a: dict[int, float | None], b: dict[int, float | None], what: str) -> Verdict:
    """Claim ``a < b`` (paired by seed)."""
    d = mean_interval(paired(a, b))
    rule = "95 % CI of the paired difference below 0"
    figure = f"{what}: mean difference {d}"
    if d.low is None or d.high is None:
        return Verdict(INCONCLUSIVE, rule, figure + " -- too few pairs")
    if d.high < 0:
        return Verdict(REPRODUCED, rule, figure)
    if d.low > 0:
        return Verdict(REFUTED, rule, figure + " -- the opposite holds")
    return Verdict(INCONCLUSIVE, rule, figure + " -- the interval contains 0" + seeds_needed(d))


def seeds_needed(d: Interval) -> str:
    """How many seeds would narrow the interval to exclude 0 if the observed mean and spread held: the interval's
    half-width shrinks as 1/sqrt(n)."""
    if d.mean is None or d.low is None or d.high is None or d.mean == 0:
        return ""
    half = (d.high - d.low) / 2
    needed = math.ceil(d.n * (half / abs(d.mean)) ** 2) + 1
    return f"; about {needed} seeds would decide it if this mean difference is real"


def equivalent(a: dict[int, float | None], b: dict[int, float | None], margin: float, what: str) -> Verdict:
    """Claim "``a`` is not sensitive to what separates it from ``b``": equal within ``margin`` (a fraction of b's
    mean)."""
    diffs = paired(a, b)
    d90 = mean_interval(diffs, 0.90)
    d95 = mean_interval(diffs)
    base = mean_interval([v for v in b.values() if v is not None])
    rule = f"90 % CI of the paired difference within ±{margin:.0%} of the mean (two one-sided tests)"
    if d90.low is None or d95.low is None or base.mean is None or d90.high is None or d95.high is None:
        return Verdict(INCONCLUSIVE, rule, f"{what}: too few pairs")
    bound = margin * abs(base.mean)
    figure = f"{what}: mean difference {d95} against a margin of ±{format_number(bound)}"
    if -bound < d90.low and d90.high < bound:
        return Verdict(REPRODUCED, rule, figure)
    if (d95.low > 0 or d95.high < 0) and abs(d95.mean or 0.0) > bound:
        return Verdict(REFUTED, rule, figure + " -- a real difference beyond the margin")
    return Verdict(INCONCLUSIVE, rule, figure)


def clopper_pearson(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    from scipy.stats import beta

    alpha = 1 - confidence
    low = 0.0 if k == 0 else float(beta.ppf(alpha / 2, k, n - k + 1))
    high = 1.0 if k == n else float(beta.ppf(1 - alpha / 2, k + 1, n - k))
    return low, high


def proportion_at_most(k: int, n: int, bound: float, what: str) -> Verdict:
    """Claim "it happens in at most ``bound`` of the runs" (``bound = 0``: never)."""
    low, high = clopper_pearson(k, n) if n else (0.0, 1.0)
    rule = f"exact 95 % CI of the proportion against {bound:.0%}: observed {'=' if bound == 0 else '<='} bound"
    figure = f"{what}: {k}/{n} (95 % CI {low:.0%}-{high:.0%})"
    if n == 0:
        return Verdict(INCONCLUSIVE, rule, figure)
    if (bound == 0 and k == 0) or (bound > 0 and high <= bound):
        return Verdict(REPRODUCED, rule, figure)
    if low > bound:
        return Verdict(REFUTED, rule, figure)
    return Verdict(INCONCLUSIVE, rule, figure)


def proportion_at_least(k: int, n: int, bound: float, what: str) -> Verdict:
    """Claim "it happens in at least ``bound`` of the runs" (``bound = 1``: always)."""
    low, high = clopper_pearson(k, n) if n else (0.0, 1.0)
    rule = f"exact 95 % CI of the proportion against {bound:.0%}"
    figure = f"{what}: {k}/{n} (95 % CI {low:.0%}-{high:.0%})"
    if n == 0:
        return Verdict(INCONCLUSIVE, rule, figure)
    if (bound == 1 and k == n) or (bound < 1 and low >= bound):
        return Verdict(REPRODUCED, rule, figure)
    if high < bound:
        return Verdict(REFUTED, rule, figure)
    return Verdict(INCONCLUSIVE, rule, figure)


def proportions_differ(k_a: int, n_a: int, k_b: int, n_b: int, what: str) -> Verdict:
    """Claim "A happens more often than B": one-sided Fisher exact test at 5 % (refuted when the other side is
    significant)."""
    from scipy.stats import fisher_exact

    rule = "one-sided Fisher exact test, p < 0.05"
    if not n_a or not n_b:
        return Verdict(INCONCLUSIVE, rule, f"{what}: no runs")
    table = [[k_a, n_a - k_a], [k_b, n_b - k_b]]
    p_more = float(fisher_exact(table, alternative="greater")[1])
    p_less = float(fisher_exact(table, alternative="less")[1])
    figure = f"{what}: {k_a}/{n_a} vs {k_b}/{n_b} (p = {p_more:.2g})"
    if p_more < 0.05:
        return Verdict(REPRODUCED, rule, figure)
    if p_less < 0.05:
        return Verdict(REFUTED, rule, figure + " -- the opposite holds")
    return Verdict(INCONCLUSIVE, rule, figure)


def within(values: Sequence[float], target: float, tolerance: float, what: str) -> Verdict:
    """Claim "the value is ``target``": the 95 % CI of the mean overlaps ``target`` ± ``tolerance`` (a fraction)."""
    m = mean_interval(values)
    rule = f"95 % CI of the mean overlaps the paper's value ±{tolerance:.0%}"
    figure = f"{what}: {m} against the paper's {format_number(target)}"
    if m.low is None or m.high is None:
        return Verdict(INCONCLUSIVE, rule, figure)
    lo, hi = target * (1 - tolerance), target * (1 + tolerance)
    if m.high >= lo and m.low <= hi:
        return Verdict(REPRODUCED, rule, figure)
    return Verdict(REFUTED, rule, figure)
