"""Verdicts computed from data: the statistics behind ``motesim reproduce``, the rules pre-registered in
docs/reproduction.md ("Pre-registered rules").

Every verdict is one of ``reproduced``, ``refuted`` or ``inconclusive``, decided by a rule stated with it, never
written by hand; α = 0.05 throughout:

* :func:`paired_less` -- "A < B" on runs paired by seed: one-sided paired t-tests both ways (p(A < B) < α:
  reproduced; p(A > B) < α: refuted; neither: inconclusive).
* :func:`equivalent` -- "A is not sensitive to X": two one-sided tests against ±``margin`` of B's mean; the 90 % CI
  inside the margin reproduces, wholly outside it refutes, straddling an edge is inconclusive. :func:`sensitive` is
  its mirror ("A is sensitive to X").
* :func:`holm` -- Holm-Bonferroni across the conditions of one claim: the verdicts above re-decided on adjusted
  p-values.
* :func:`proportion_at_most` / :func:`proportion_at_least` -- how often something happens: the exact
  (Clopper-Pearson, :func:`scipy.stats.binomtest`) 95 % interval of the proportion against the bound; an undecided
  one says how many runs would decide it.
* :func:`share_less` / :func:`constantly_less` -- "A is constantly below B": the share of runs with A < B (its
  exact interval against 90 %) beside the mean difference.
* :func:`proportions_differ` -- "A happens more often than B": Fisher's exact test, one-sided both ways.
* :func:`within` -- "the value is the paper's": the 95 % CI of the mean inside, wholly outside, or across the
  paper's value ± a tolerance.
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
    """The verdict, the rule that decided it and the figure it was decided on; ``p_for`` / ``p_against`` are the
    one-sided p-values of the claim and of its opposite where the rule has them (what :func:`holm` adjusts)."""

    verdict: str
    rule: str
    figure: str
    p_for: float | None = None
    p_against: float | None = None


ALPHA = 0.05


def _decide(p_for: float, p_against: float, alpha: float = ALPHA) -> str:
    if p_for < alpha:
        return REPRODUCED
    if p_against < alpha:
        return REFUTED
    return INCONCLUSIVE


def mean_interval(values: Sequence[float | None], confidence: float = 0.95) -> Interval:
    """Mean and Student-t interval of the finite values (:func:`motesim.experiments.summary.mean_ci`)."""
    e = mean_ci([v for v in values if v is not None and math.isfinite(float(v))], confidence)
    if e.mean is None or e.half_width is None:
        return Interval(e.mean, None, None, e.n)
    return Interval(e.mean, e.mean - e.half_width, e.mean + e.half_width, e.n)


def paired(a: dict[int, float | None], b: dict[int, float | None]) -> list[float]:
    """Differences a - b over the seeds both have a value for."""
    return [float(a[s]) - float(b[s]) for s in sorted(a) if s in b and a[s] is not None and b[s] is not None]  # type: ignore[arg-type]


def _one_sided(diffs: Sequence[float], shift: float, alternative: str) -> float:
    """p-value of the one-sample t-test that the mean of ``diffs`` is ``alternative`` than ``shift``; a sample
    without spread decides by its mean alone."""
    from scipy.stats import ttest_1samp

    if len(set(diffs)) <= 1:
        m = diffs[0] if diffs else 0.0
        return 0.0 if (m < shift if alternative == "less" else m > shift) else 1.0
    return float(ttest_1samp(diffs, shift, alternative=alternative).pvalue)


def paired_less(a: dict[int, float | None], b: dict[int, float | None], what: str) -> Verdict:
    """Claim ``a < b`` (paired by seed): one-sided paired t-tests both ways."""
    diffs = paired(a, b)
    d = mean_interval(diffs)
    rule = "one-sided paired t-tests, p < 0.05"
    figure = f"{what}: mean difference {d}"
    if d.low is None or d.high is None:
        return Verdict(INCONCLUSIVE, rule, figure + " -- too few pairs")
    p_less, p_more = _one_sided(diffs, 0.0, "less"), _one_sided(diffs, 0.0, "greater")
    verdict = _decide(p_less, p_more)
    figure += f" (p = {p_less:.2g})"
    if verdict == REFUTED:
        figure += " -- the opposite holds"
    elif verdict == INCONCLUSIVE:
        figure += seeds_needed(d)
    return Verdict(verdict, rule, figure, p_less, p_more)


MAX_SEEDS_NEEDED = 1_000_000
"""Beyond this many seeds :func:`seeds_needed` says no feasible number would decide a claim."""


def seeds_needed(d: Interval) -> str:
    """How many seeds would narrow the interval to exclude 0 if the observed mean and spread held: the interval's
    half-width shrinks as 1/sqrt(n)."""
    if d.mean is None or d.low is None or d.high is None:
        return ""
    half = (d.high - d.low) / 2
    if abs(d.mean) * MAX_SEEDS_NEEDED ** 0.5 <= half * d.n ** 0.5:
        return f"; not even {MAX_SEEDS_NEEDED:,} seeds would decide it (the mean difference is nil beside its spread)"
    needed = math.ceil(d.n * (half / abs(d.mean)) ** 2) + 1
    return f"; about {needed} seeds would decide it if this mean difference is real"


def _margin_test(a: dict[int, float | None], b: dict[int, float | None], margin: float, what: str,
                 claim_inside: bool) -> Verdict:
    """Two one-sided tests of the paired difference against ±``margin`` of B's mean: the claim is "inside the
    margin" (``claim_inside``) or "outside it"; the 90 % CI on the claimed side reproduces it, wholly on the other
    refutes it, across an edge is inconclusive."""
    side = "within" if claim_inside else "wholly outside"
    rule = f"90 % CI of the paired difference {side} ±{margin:.0%} of the mean (two one-sided tests)"
    diffs = paired(a, b)
    d90 = mean_interval(diffs, 0.90)
    base = mean_interval([v for v in b.values() if v is not None])
    if d90.low is None or d90.high is None or base.mean is None:
        return Verdict(INCONCLUSIVE, rule, f"{what}: too few pairs")
    bound = margin * abs(base.mean)
    p_inside = max(_one_sided(diffs, -bound, "greater"), _one_sided(diffs, bound, "less"))
    p_outside = min(_one_sided(diffs, bound, "greater"), _one_sided(diffs, -bound, "less"))
    figure = (f"{what}: mean difference {format_number(d90.mean or 0.0)}, 90 % CI [{format_number(d90.low)}, "
              f"{format_number(d90.high)}] (n = {d90.n}) against a margin of ±{format_number(bound)}")
    p_for, p_against = (p_inside, p_outside) if claim_inside else (p_outside, p_inside)
    verdict = _decide(p_for, p_against)
    if verdict == REFUTED:
        figure += " -- a real difference beyond the margin" if claim_inside else " -- equal within the margin"
    return Verdict(verdict, rule, figure, p_for, p_against)


def equivalent(a: dict[int, float | None], b: dict[int, float | None], margin: float, what: str) -> Verdict:
    """Claim "``a`` is not sensitive to what separates it from ``b``": the 90 % CI of the paired difference inside
    ±``margin`` (a fraction of b's mean) reproduces it, wholly outside refutes it, across an edge is inconclusive."""
    return _margin_test(a, b, margin, what, True)


def sensitive(a: dict[int, float | None], b: dict[int, float | None], margin: float, what: str) -> Verdict:
    """Claim "``a`` is sensitive to what separates it from ``b``": the mirror of :func:`equivalent` (the 90 % CI
    wholly outside ±``margin`` reproduces it, inside refutes it)."""
    return _margin_test(a, b, margin, what, False)


def holm(verdicts: Sequence[Verdict], alpha: float = ALPHA) -> list[Verdict]:
    """Holm-Bonferroni across one claim's conditions: each side's p-values adjusted (step-down, monotone) over the
    verdicts that have them, each verdict re-decided on its adjusted pair; verdicts without p-values pass
    unchanged."""
    tested = [i for i, v in enumerate(verdicts) if v.p_for is not None and v.p_against is not None]
    m = len(tested)
    if m <= 1:
        return list(verdicts)

    def adjust(ps: list[float]) -> list[float]:
        order = sorted(range(m), key=ps.__getitem__)
        out, running = [0.0] * m, 0.0
        for rank, i in enumerate(order):
            running = max(running, min(1.0, (m - rank) * ps[i]))
            out[i] = running
        return out

    p_for = adjust([float(verdicts[i].p_for) for i in tested])  # type: ignore[arg-type]
    p_against = adjust([float(verdicts[i].p_against) for i in tested])  # type: ignore[arg-type]
    out = list(verdicts)
    for j, i in enumerate(tested):
        v = verdicts[i]
        verdict = _decide(p_for[j], p_against[j], alpha)
        out[i] = Verdict(verdict, v.rule + f"; Holm-Bonferroni over {m} conditions",
                         v.figure + f"; Holm-adjusted p = {p_for[j]:.2g} (against: {p_against[j]:.2g})",
                         p_for[j], p_against[j])
    return out


def clopper_pearson(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """The exact (Clopper-Pearson) interval of ``k`` successes in ``n`` runs."""
    from scipy.stats import binomtest

    ci = binomtest(k, n).proportion_ci(confidence, method="exact")
    return float(ci.low), float(ci.high)


def runs_to_decide(bound: float, confidence: float = 0.95) -> int | None:
    """The fewest runs whose exact interval can clear ``bound`` at all: n/n reaching it from below (``bound`` < 1),
    or 0/n from above (``bound`` > 0, for "at most"); None for the bounds an all-or-nothing result decides."""
    if bound <= 0 or bound >= 1:
        return None
    tail = (1 - confidence) / 2
    return math.floor(math.log(tail) / math.log(bound)) + 1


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
    needed = runs_to_decide(1 - bound)
    return Verdict(INCONCLUSIVE, rule, figure + (f"; 0/n decides it from n = {needed}" if needed else ""))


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
    needed = runs_to_decide(bound)
    return Verdict(INCONCLUSIVE, rule, figure + (f"; n/n decides it from n = {needed}" if needed else ""))


def share_less(a: dict[int, float | None], b: dict[int, float | None], bound: float, what: str) -> Verdict:
    """Per run: the share of seeds with ``a < b`` against ``bound`` (:func:`proportion_at_least`)."""
    diffs = paired(a, b)
    return proportion_at_least(sum(1 for d in diffs if d < 0), len(diffs), bound, what)


def constantly_less(mean: Verdict, share: Verdict) -> Verdict:
    """"A is constantly below B": the mean difference's verdict (after :func:`holm`) and the per-run share's side by
    side; reproduced when both are, refuted when either is, else inconclusive."""
    verdicts = {mean.verdict, share.verdict}
    verdict = REFUTED if REFUTED in verdicts else REPRODUCED if verdicts == {REPRODUCED} else INCONCLUSIVE
    return Verdict(verdict, f"{mean.rule}; and per run: {share.rule}", f"{mean.figure}; per run: {share.figure}",
                   mean.p_for, mean.p_against)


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


def within(values: Sequence[float], target: float, tolerance: float, what: str, also: str = "") -> Verdict:
    """Claim "the value is ``target``": the 95 % CI of the mean inside ``target`` ± ``tolerance`` (a fraction)
    reproduces it, wholly outside refutes it, across an edge is inconclusive. ``also``: other definitions of the
    value, reported beside it."""
    m = mean_interval(values)
    rule = f"95 % CI of the mean against the paper's value ±{tolerance:.0%}"
    figure = f"{what}: {m} against the paper's {format_number(target)}" + (f" ({also})" if also else "")
    if m.low is None or m.high is None:
        return Verdict(INCONCLUSIVE, rule, figure)
    lo, hi = target * (1 - tolerance), target * (1 + tolerance)
    if lo <= m.low and m.high <= hi:
        return Verdict(REPRODUCED, rule, figure)
    if m.high < lo or m.low > hi:
        return Verdict(REFUTED, rule, figure)
    return Verdict(INCONCLUSIVE, rule, figure)
