"""The faithful ``mica`` against the recorded real TOSSIM 1.x reference (tests/data/tossim1/, its SOURCES.md), with
the statistics and margins of docs/radio.md ("Side by side with the real TOSSIM 1.x")."""

from __future__ import annotations

import csv
import json
import math
import os
import sys
from pathlib import Path

import pytest

from motesim.radio.lossybuilder import square_grid_positions
from motesim.radio.nss import read_nss

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))
import compare_tossim1 as compare  # noqa: E402

DATA = Path(__file__).parent / "data" / "tossim1"
Links = dict[tuple[int, int], tuple[int, int]]


def _real(name: str) -> Links:
    with open(DATA / name, encoding="ascii") as handle:
        return {(int(r["src"]), int(r["dst"])): (int(r["sent"]), int(r["received"])) for r in csv.DictReader(handle)}


def _pooled(runs: list[Links]) -> Links:
    out: dict[tuple[int, int], tuple[int, int]] = {}
    for run in runs:
        for pair, (sent, received) in run.items():
            s, r = out.get(pair, (0, 0))
            out[pair] = (s + sent, r + received)
    return out


def _topology(name: str):  # type: ignore[no-untyped-def]
    topology = read_nss(DATA / name)
    return topology.with_positions(square_grid_positions(topology.n, 10.0))


@pytest.fixture(scope="module")
def probe_5x5() -> compare.SideResult:
    return compare.run_motesim(_topology("grid5x5-10ft-seed1.nss"), "LinkProbe", 300.0, seed=7)


def test_collision_free_prr_by_distance_matches_the_real(probe_5x5: compare.SideResult) -> None:
    """The target (docs/radio.md): LinkProbe on the 5 x 5 grid for 300 s against the real TOSSIM 1.x's five 300-s
    runs pooled: the chi-square over every distance, 10 ft included, has p > 0.05."""
    topology = _topology("grid5x5-10ft-seed1.nss")
    dist = compare.distances(topology.positions, list(topology.ber))
    real = compare.by_distance(_pooled([_real(f"linkprobe-grid5x5-seed{s}.csv") for s in range(1, 6)]), dist)
    x, df, p, _ = compare.distance_test(compare.by_distance(probe_5x5.links, dist), real)
    assert df >= 8 and p > 0.05, (x, df, p)


def test_per_link_difference_stays_near_the_real_run_to_run_spread(probe_5x5: compare.SideResult) -> None:
    """Regression pin, not the target (docs/radio.md: the target, no more than the real's own spread, is not met on
    this seed, 1.10 times): motesim's mean per-link |PRR difference| from a real run stays within 1.25 times that
    between two real runs."""
    first, second = _real("linkprobe-grid5x5-seed4.csv"), _real("linkprobe-grid5x5-seed5.csv")
    spread = compare.mean_abs_link_difference(second, first)
    assert compare.mean_abs_link_difference(probe_5x5.links, first) <= 1.25 * spread


def test_air_time_per_payload_length_is_the_real_one() -> None:
    """Air time of a LinkProbe frame of 4, 12 and 29 payload bytes within one byte time (200 us) of the real's."""
    real = json.loads((DATA / "reference.json").read_text())["airtime_s"]
    mine = compare.airtime()
    assert all(abs(mine[int(length)] - seconds) <= 200e-6 for length, seconds in real.items())


def test_loaded_cnt_to_leds_and_rfm_matches_the_real() -> None:
    """The loaded target: CntToLedsAndRfm on the 100-mote grid (boot spread 10 s) for 60 s: receptions per send
    within 5 % of the real TOSSIM 1.x's (three 60-s runs pooled), and the PRR within 10 % at every distance with at
    least 100 links where that margin is 3 standard errors wide, elsewhere within 3 standard errors. (The slowest
    test here, some 10 s: the target's own configuration.)"""
    topology = _topology("grid10x10-10ft-seed1.nss")
    mine = compare.run_motesim(topology, "CntToLedsAndRfm", 60.0, seed=5)
    runs = [_real(f"cnt-grid10x10-seed{s}.csv") for s in range(1, 4)]
    real = _pooled(runs)
    real_sends = sum(sum({s: v[0] for (s, _), v in run.items()}.values()) for run in runs)
    real_receptions = sum(r for _, r in real.values())
    per_send = mine.receptions / mine.sends
    assert abs(per_send / (real_receptions / real_sends) - 1) <= 0.05, per_send
    dist = compare.distances(topology.positions, list(topology.ber))
    mine_d, real_d = compare.by_distance(mine.links, dist), compare.by_distance(real, dist)
    rows = compare.loaded_test(mine_d, real_d)
    assert len(rows) >= 8, rows
    for d, prr_m, prr_r, good in rows:
        (_, n_m, r_m), (_, n_r, r_r) = mine_d[d], real_d[d]
        se = math.sqrt(prr_m * (1 - prr_m) / n_m + prr_r * (1 - prr_r) / n_r)
        # the 10 % margin where it is at least 3 standard errors wide; where it is narrower (40 ft: some 200
        # receptions a run) binomial noise alone breaks it, and the two sides must agree within 3 standard errors
        assert good if 0.10 * prr_r >= 3 * se else abs(prr_m - prr_r) <= 3 * se, (d, prr_m, prr_r, se)
