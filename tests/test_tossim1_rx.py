"""What a TOSSIM 1.x mica receiver reads beyond the per-byte statistics (motesim/radio/mica_rx.py): early finishers'
zero acks on BER-0 links, and collided frames passing the CRC-16, against the recorded real TOSSIM 1.x."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import pytest
from scipy.stats import poisson

from motesim import AM_BROADCAST_ADDR, SUCCESS, Simulation
from motesim.radio import medium
from motesim.radio.lossychannel import LossyChannel
from motesim.radio.nss import LossyTopology
from probe import ProbeAppC, probe

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))
import compare_tossim1 as compare  # noqa: E402
from test_tossim1_parity import _real, _topology  # noqa: E402

DATA = Path(__file__).parent / "data" / "tossim1"


def _lost_by_mote_1(noise_to_1: float, frames: int = 300) -> int:
    """Mote 0 broadcasts ``frames`` 4-byte frames; mote 1 hears it at BER 0, motes 2..13 at BER 0.05, and mote 1
    hears each of those at ``noise_to_1``. How many of the frames mote 1 missed."""
    links = {(0, 1): 0.0}
    for q in range(2, 14):
        links[(0, q)] = 0.05
        links[(q, 1)] = noise_to_1
    sim = Simulation(seed=4, channel=LossyChannel(LossyTopology(14, links)), profile="mica")
    for i in range(14):
        sim.add_mote(i, 0.0, 0.0, ProbeAppC((5,), (5,)))
    sim.run(0.01)
    for _ in range(frames):
        assert probe(sim, 0).send(5, AM_BROADCAST_ADDR, b"\x00\x01\x02\x03") == SUCCESS
        sim.run(0.05)
    return frames - len(probe(sim, 1).received)


def test_early_finishers_lose_frames_on_a_ber_0_link_only_when_they_are_heard_with_errors() -> None:
    """A receiver on a BER-0 link loses frames when lossy co-receivers (whose length byte sometimes decodes short)
    reach it over noisy links, and none when those links are clean: the zero acks, not the clean link, lose them."""
    assert _lost_by_mote_1(0.5) >= 5
    assert _lost_by_mote_1(0.0) == 0


def test_a_clique_of_ber_0_links_loses_nothing_as_in_the_real() -> None:
    """The real TOSSIM 1.x lost none of 8 568 frame-receiver pairs in a 10-mote clique of BER-0 links
    (reference.json); motesim's LinkProbe on the same clique for 120 s loses none either."""
    reference = json.loads((DATA / "reference.json").read_text())["acquisition"]
    assert reference["received"] == reference["frame_receiver_pairs"]
    clique = LossyTopology(10, {(a, b): 0.0 for a in range(10) for b in range(10) if a != b})
    result = compare.run_motesim(clique, "LinkProbe", 120.0, seed=3)
    assert result.sends > 100 and all(sent == received for sent, received in result.links.values())


def test_collided_frames_pass_the_crc_at_a_rate_consistent_with_the_real(monkeypatch: pytest.MonkeyPatch) -> None:
    """CntToLedsAndRfm, 100 motes, 20 s: with every locked-and-collided IntMsg forced through (the pass chance set
    to 1) they show as good receptions with bit errors; their number per good reception times 2^-16, scaled to the
    real three runs' 102 835 receptions, makes the real's 2 false passes a likely count (two-sided Poisson p > 0.05)."""
    runs = [_real(f"cnt-grid10x10-seed{s}.csv") for s in range(1, 4)]
    real_receptions = sum(r for run in runs for _, r in run.values())
    real_passes = sum(run["unmatched"] for run in json.loads((DATA / "reference.json").read_text())["cnt"]["runs"]
                      .values())
    monkeypatch.setattr(medium, "FALSE_PASS", 1.0)
    result = compare.run_motesim(_topology("grid10x10-10ft-seed1.nss"), "CntToLedsAndRfm", 20.0, seed=2)
    assert result.false_passes > 1000
    expected = result.false_passes / result.receptions * 2.0**-16 * real_receptions
    p = 2 * min(poisson.cdf(real_passes, expected), poisson.sf(real_passes - 1, expected))
    assert p > 0.05, (expected, real_passes)


def test_late_finishers_stay_deaf_past_the_frame_for_at_most_the_full_tos_msg() -> None:
    """Lossy receivers whose length byte decodes long read on past a 4-byte frame's end: some are deaf after it
    ends, none longer than the 3 x 25 coded bytes a full 29-byte TOS_Msg adds (MicaHighSpeedRadioM's longest read)."""
    links = {(0, q): 0.05 for q in range(1, 13)}
    sim = Simulation(seed=5, channel=LossyChannel(LossyTopology(13, links)), profile="mica")
    for i in range(13):
        sim.add_mote(i, 0.0, 0.0, ProbeAppC((5,), (5,)))
    ends: list[int] = []
    sim.bus.subscribe("radio.tx", lambda record: ends.append(record.time + record.air_time)
                      if record.mote == 0 and record.am_type == 5 else None)
    sim.run(0.01)
    late = []
    for _ in range(200):
        assert probe(sim, 0).send(5, AM_BROADCAST_ADDR, b"\x00\x01\x02\x03") == SUCCESS
        sim.run(0.05)
        late.append(max(sim.medium.deaf_until) - ends[-1])
    coded_byte = 8 * sim.profile.bit_time
    assert sum(1 for d in late if d > 0) >= 10
    assert max(late) <= (3 * 25 - 2) * coded_byte
