"""The verdict rules of motesim reproduce decide from data, in both directions, and say inconclusive when the
data cannot decide."""

from __future__ import annotations

import numpy as np

from motesim.experiments import claims as C


def _seeds(values: np.ndarray) -> dict[int, float | None]:
    return {i + 1: float(v) for i, v in enumerate(values)}


def test_paired_less_reproduces_refutes_and_abstains() -> None:
    """A clearly smaller A reproduces "A < B", a clearly larger one refutes it, noise around 0 is inconclusive."""
    rng = np.random.default_rng(4)
    b = rng.normal(150, 10, 20)
    assert C.paired_less(_seeds(b - 10 + rng.normal(0, 2, 20)), _seeds(b), "x").verdict == C.REPRODUCED
    assert C.paired_less(_seeds(b + 10 + rng.normal(0, 2, 20)), _seeds(b), "x").verdict == C.REFUTED
    assert C.paired_less(_seeds(b + rng.normal(0, 5, 20)), _seeds(b), "x").verdict == C.INCONCLUSIVE
    assert C.paired_less({1: 1.0}, {1: 2.0}, "x").verdict == C.INCONCLUSIVE  # one pair decides nothing


def test_pairs_are_matched_by_seed_and_missing_values_skipped() -> None:
    """Only seeds present on both sides with values form pairs."""
    assert C.paired({1: 3.0, 2: None, 3: 5.0}, {1: 1.0, 2: 1.0, 4: 1.0}) == [2.0]


def test_equivalence_needs_a_tight_interval_inside_the_margin() -> None:
    """Equal means with little noise are equivalent within 10 %; a 30 % shift is refuted; few noisy pairs abstain."""
    rng = np.random.default_rng(7)
    b = rng.normal(150, 10, 20)
    assert C.equivalent(_seeds(b + rng.normal(0, 3, 20)), _seeds(b), 0.10, "x").verdict == C.REPRODUCED
    assert C.equivalent(_seeds(b * 1.3), _seeds(b), 0.10, "x").verdict == C.REFUTED
    assert C.equivalent(_seeds(b[:3] + rng.normal(0, 40, 3)), _seeds(b[:3]), 0.10, "x").verdict == C.INCONCLUSIVE


def test_proportions_use_exact_intervals() -> None:
    """0/20 is "never" and 2/20 refutes it; 20/20 is "always"; 19/20 reaches at-least-80 % only if the exact lower
    bound does; 3/20 against at-most-20 % cannot decide."""
    assert C.proportion_at_most(0, 20, 0.0, "x").verdict == C.REPRODUCED
    assert C.proportion_at_most(2, 20, 0.0, "x").verdict == C.REFUTED
    assert C.proportion_at_most(3, 20, 0.2, "x").verdict == C.INCONCLUSIVE
    assert C.proportion_at_most(15, 20, 0.2, "x").verdict == C.REFUTED
    assert C.proportion_at_least(20, 20, 1.0, "x").verdict == C.REPRODUCED
    assert C.proportion_at_least(19, 20, 0.8, "x").verdict == C.INCONCLUSIVE  # lower bound 75 %
    assert C.proportion_at_least(2, 20, 0.9, "x").verdict == C.REFUTED


def test_fisher_test_compares_two_rates() -> None:
    """20/20 against 1/20 arrivals is a real difference; 10/20 against 9/20 is not."""
    assert C.proportions_differ(20, 20, 1, 20, "x").verdict == C.REPRODUCED
    assert C.proportions_differ(10, 20, 9, 20, "x").verdict == C.INCONCLUSIVE
    assert C.proportions_differ(1, 20, 20, 20, "x").verdict == C.REFUTED


def test_equivalence_is_decided_by_the_interval_not_the_mean() -> None:
    """A mean difference beyond the margin with an interval across the margin's edge is inconclusive, not refuted;
    an interval wholly beyond it refutes."""
    rng = np.random.default_rng(11)
    b = rng.normal(100, 5, 20)
    noisy = _seeds(b + 12 + rng.normal(0, 15, 20))  # mean ~12 against a margin of ~10, wide interval
    assert C.equivalent(noisy, _seeds(b), 0.10, "x").verdict == C.INCONCLUSIVE
    assert C.equivalent(_seeds(b + 30 + rng.normal(0, 2, 20)), _seeds(b), 0.10, "x").verdict == C.REFUTED


def test_sensitivity_is_testable_both_ways() -> None:
    """"A is sensitive to X" is reproduced by a difference beyond the margin, refuted by equality within it and
    inconclusive when the interval straddles the margin."""
    rng = np.random.default_rng(5)
    b = rng.normal(150, 10, 20)
    assert C.sensitive(_seeds(b * 1.3), _seeds(b), 0.10, "x").verdict == C.REPRODUCED
    assert C.sensitive(_seeds(b + rng.normal(0, 3, 20)), _seeds(b), 0.10, "x").verdict == C.REFUTED
    assert C.sensitive(_seeds(b[:4] + rng.normal(15, 40, 4)), _seeds(b[:4]), 0.10, "x").verdict == C.INCONCLUSIVE


def test_holm_adjusts_across_conditions() -> None:
    """Three conditions each at p = 0.03 reproduce alone but not together (Holm: 0.09); a tiny p survives, and a
    refutation stays a refutation."""
    weak = C.Verdict(C.REPRODUCED, "r", "f", 0.03, 0.97)
    strong = C.Verdict(C.REPRODUCED, "r", "f", 1e-6, 1.0)
    against = C.Verdict(C.REFUTED, "r", "f", 1.0, 1e-6)
    out = C.holm([weak, weak, weak])
    assert [v.verdict for v in out] == [C.INCONCLUSIVE] * 3
    out = C.holm([strong, weak, against])
    assert [v.verdict for v in out] == [C.REPRODUCED, C.INCONCLUSIVE, C.REFUTED]
    assert C.holm([weak]) == [weak]  # one condition: nothing to adjust


def test_proportion_claims_state_the_runs_needed() -> None:
    """A >= 90 % claim needs 36 runs to be decidable at n/n; 20/20 is inconclusive and says so, 40/40 decides."""
    assert C.runs_to_decide(0.9) == 36
    v = C.proportion_at_least(20, 20, 0.9, "x")
    assert v.verdict == C.INCONCLUSIVE and "n = 36" in v.figure
    assert C.proportion_at_least(40, 40, 0.9, "x").verdict == C.REPRODUCED
    assert C.proportion_at_least(39, 40, 0.9, "x").verdict == C.INCONCLUSIVE


def test_constantly_needs_the_mean_and_the_share_of_runs() -> None:
    """"Constantly shorter" is reproduced only when the mean and the per-run share both are; refuted when either
    is; otherwise inconclusive."""
    rng = np.random.default_rng(9)
    b = _seeds(rng.normal(150, 10, 40))
    shorter = {s: v - 20 for s, v in b.items() if v is not None}
    mostly = {s: (v - 20 if s % 3 else v + 5) for s, v in b.items() if v is not None}  # 2/3 of runs shorter
    longer = {s: v + 20 for s, v in b.items() if v is not None}
    for a, expected in ((shorter, C.REPRODUCED), (mostly, C.REFUTED), (longer, C.REFUTED)):
        verdict = C.constantly_less(C.paired_less(a, b, "x"), C.share_less(a, b, 0.9, "y"))
        assert verdict.verdict == expected
    few = {s: b[s] - 20 for s in range(1, 21)}  # 20/20 shorter: the mean decides, the share cannot
    assert C.constantly_less(C.paired_less(few, b, "x"), C.share_less(few, b, 0.9, "y")).verdict == C.INCONCLUSIVE


def test_the_paper_value_band_can_return_each_verdict() -> None:
    """A tight mean inside ±15 % reproduces, one far outside refutes, a wide interval across the edge abstains."""
    rng = np.random.default_rng(2)
    assert C.within(list(rng.normal(12.5, 0.3, 20)), 12.56, 0.15, "d").verdict == C.REPRODUCED
    assert C.within(list(rng.normal(8.0, 0.3, 20)), 12.56, 0.15, "d").verdict == C.REFUTED
    assert C.within(list(rng.normal(10.7, 3.0, 6)), 12.56, 0.15, "d").verdict == C.INCONCLUSIVE


def test_seeds_needed_names_a_count_or_says_none_would_do() -> None:
    """An undecided difference gets the seed count that would decide it, and a nil one (two conditions that ran
    identically, a float-rounding mean) says no feasible count would, instead of a 33-digit number."""
    assert "about 17 seeds" in C.seeds_needed(C.Interval(1.0, -1.0, 3.0, 4))
    nil = C.seeds_needed(C.Interval(-2e-15, -4.2, 4.2, 40))
    assert "not even 1,000,000 seeds" in nil and "about" not in nil
