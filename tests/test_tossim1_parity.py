"""The faithful ``mica`` against the recorded real TOSSIM 1.x reference (tests/data/tossim1/, its SOURCES.md), with
the statistics and margins of docs/radio.md ("Side by side with the real TOSSIM 1.x")."""

from __future__ import annotations

import dataclasses
import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from motesim.radio.lossybuilder import square_grid_positions
from motesim.radio.nss import read_nss

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))
import compare_tossim1 as compare  # noqa: E402
import tossim1_heldout as heldout  # noqa: E402

DATA = Path(__file__).parent / "data" / "tossim1"
Links = dict[tuple[int, int], tuple[int, int]]


def _real(name: str) -> Links:
    return heldout.read_links(DATA / name)


def _topology(name: str):  # type: ignore[no-untyped-def]
    topology = read_nss(DATA / name)
    return topology.with_positions(square_grid_positions(topology.n, 10.0))


@pytest.fixture(scope="module")
def c25() -> list[Links]:
    """motesim's held-out LinkProbe runs on the 5 x 5 grid (seeds 11-15, 300 s each)."""
    return heldout.motesim_runs(heldout.config_named("C25"))


def test_collision_free_prr_by_distance_matches_the_real(c25: list[Links]) -> None:
    """The per-distance target on the held-out runs (docs/radio.md): LinkProbe on the 5 x 5 grid, motesim seeds 11-15
    against real seeds 11-15 pooled, the chi-square over every distance has p > 0.05."""
    config = heldout.config_named("C25")
    chi2 = heldout.judge(config, c25, heldout.real_runs(config)).chi2
    assert chi2 is not None and chi2[1] >= 8 and chi2[2] > 0.05, chi2


def test_per_link_difference_within_the_real_run_to_run_spread(c25: list[Links]) -> None:
    """The per-link target as pre-registered (docs/radio.md, "The held-out judgement"): over the held-out seeds 11-15
    of both sides on the 5 x 5 grid, the 95 % bootstrap interval of D_m / D_r ends at or below 1.10."""
    config = heldout.config_named("C25")
    ratio = heldout.judge(config, c25, heldout.real_runs(config)).ratio
    assert ratio is not None and ratio[4] <= heldout.RATIO_MARGIN, ratio


def test_air_time_per_payload_length_is_the_real_one() -> None:
    """Air time of a LinkProbe frame of 4, 12 and 29 payload bytes within one byte time (200 us) of the real's."""
    real = json.loads((DATA / "reference.json").read_text())["airtime_s"]
    mine = compare.airtime()
    assert all(abs(mine[int(length)] - seconds) <= 200e-6 for length, seconds in real.items())


def _first_seed(name: str) -> heldout.HeldOut:
    config = heldout.config_named(name)
    return dataclasses.replace(config, seeds=config.seeds[:1])


def test_loaded_cnt_to_leds_and_rfm_matches_the_real_at_every_distance() -> None:
    """A pin of the loaded target with its margins on the first seed of the L100F judgement only (one 60-s motesim
    run, for speed; docs/radio.md judges all five): CntToLedsAndRfm on the 100-mote grid, boot spread 10 s, motesim
    seed 21 against the real seeds 21-25 pooled: receptions per send within 5 % and the PRR within 10 % at each of
    the 13 distances with at least 100 links, 40 ft included (the overlaps a receiver does not read, and its locks
    onto aligned starts, decide that one)."""
    config = _first_seed("L100F")
    verdicts = heldout.judge(config, heldout.motesim_runs(config), heldout.real_runs(heldout.config_named("L100F")))
    assert len(verdicts.loaded_rows) == 13, verdicts.loaded_rows
    assert verdicts.met, verdicts


def test_loaded_clique_receptions_per_send_match_the_real() -> None:
    """The loaded target on the 25-mote grid (a near-clique with the channel saturated, where late finishers and the
    send countdown stopping during receptions matter most) on the first held-out seed only: motesim seed 11
    against the real seeds 11-15 pooled, receptions per send within 5 %."""
    config = _first_seed("L25")
    verdicts = heldout.judge(config, heldout.motesim_runs(config), heldout.real_runs(heldout.config_named("L25")))
    assert verdicts.per_send is not None
    assert verdicts.met, verdicts


def test_link_spread_ratio_tells_an_offset_model_from_a_faithful_one() -> None:
    """The held-out per-link statistic on synthetic binomial runs: a model drawn like the real one gives an interval
    around 1 that ends below 1.10, one whose every link is off by 0.15 in PRR an interval above 1.10."""
    rng = np.random.default_rng(3)
    pairs = [(s, d) for s in range(30) for d in range(30) if s != d]
    prr = rng.uniform(0.2, 0.8, len(pairs))

    def runs(p: np.ndarray, k: int) -> list[Links]:
        got = rng.binomial(50, p, (k, len(pairs)))
        return [{pair: (50, int(got[i, j])) for j, pair in enumerate(pairs)} for i in range(k)]

    real = runs(prr, 5)
    *_, low, high = compare.link_spread_ratio(runs(prr, 5), real)
    assert low <= 1.0 <= high <= heldout.RATIO_MARGIN, (low, high)
    *_, low, _ = compare.link_spread_ratio(runs(np.clip(prr + 0.15, 0, 1), 5), real)
    assert low > heldout.RATIO_MARGIN, low
