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
