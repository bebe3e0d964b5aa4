"""What a TOSSIM 1.x mica receiver reads beyond the per-byte statistics: its acquisition of a frame
(motesim/radio/mica_acquisition.py), early finishers' zero acks on BER-0 links and over the receiver's own corrected
errors, and collided frames passing the CRC-16 (motesim/radio/mica_rx.py), against the recorded real TOSSIM 1.x."""

from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import poisson

from motesim import AM_BROADCAST_ADDR, SUCCESS, Simulation
from motesim.radio import medium, mica_acquisition, mica_rx, secded
from motesim.radio.lossychannel import LossyChannel
from motesim.radio.nss import LossyTopology
from motesim.radio.profiles import effective_ber
from probe import ProbeAppC, probe

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))
import compare_tossim1 as compare  # noqa: E402
import tossim1_reference  # noqa: E402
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
    real_passes = sum(run["unmatched"] for seed, run in json.loads((DATA / "reference.json").read_text())["cnt"]
                      ["runs"].items() if int(seed) < 21)  # seeds 21-25: the L100F judgement, kept out as before it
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


def _channel_monitor(ber: float, trials: int, phase: int, rng: np.random.Generator) -> np.ndarray:
    """A bit-for-bit replica of ChannelMonC's idle and start-symbol states (tos/platform/pc/ChannelMonC.nc) over the
    start bytes and then silence, ``trials`` receivers at once: the sample each detected the start symbol at (-1:
    none). Sample j reads bit 2j + ``phase``; each bit of the start bytes arrives flipped with ``ber``."""
    bits = np.zeros(200, dtype=np.int64)
    bits[:96] = mica_acquisition.start_bits()
    heard = bits ^ (rng.random((trials, len(bits))) < ber) * (np.arange(len(bits)) < 96)
    rows = np.arange(trials)
    state = np.zeros(trials, dtype=np.int8)  # 0 idle, 1 start-symbol search, 2 detected
    search = np.zeros((trials, 2), dtype=np.int64)  # CM_search[0], CM_search[1]
    last = rng.integers(0, 2, trials)  # CM_lastBit, never reset
    budget = np.zeros(trials, dtype=np.int64)
    detected = np.full(trials, -1)
    for j in range(90):
        sample = heard[:, 2 * j + phase]
        idle, searching = state == 0, state == 1
        search[idle, 0] = (search[idle, 0] << 1 | sample[idle]) & 0xFFFF
        preamble = idle & ((search[:, 0] & 0x777) == 0x707)
        budget[searching] -= 1
        gave_up = searching & (budget == 0)
        current = (search[rows, last] << 1 | sample) & 0x1FF
        hit = searching & ~gave_up & (current == 0x135)
        shift = searching & ~gave_up & ~hit
        search[rows[shift], last[shift]] = current[shift]
        last[shift] ^= 1
        state[gave_up] = 0
        state[hit], detected[hit] = 2, j
        state[preamble], budget[preamble] = 1, 30
        search[preamble] = 0
    return detected


@pytest.mark.parametrize("ber", [0.03, 0.1])
def test_acquisition_is_the_exact_chance_of_channel_monitor_detecting_where_the_bit_clock_aligns(ber: float) -> None:
    """The Markov chain's acquisition probability agrees (4 standard errors) with a bit-for-bit replica of
    ChannelMonC detecting the start symbol at sample 42 or 43, at both sample phases."""
    rng = np.random.default_rng(7)
    expected = float(mica_acquisition.acquisition_probability(np.array(ber)))
    for phase in (0, 1):
        detected = _channel_monitor(ber, 6000, phase, rng)
        got = float(np.isin(detected, mica_acquisition.ALIGNED_SAMPLES).mean())
        assert abs(got - expected) <= 4 * math.sqrt(expected * (1 - expected) / 6000), (phase, got, expected)


def test_the_bit_clock_reads_the_first_coded_bit_only_after_a_detection_at_sample_42_or_43() -> None:
    """RadioTimingC's wait and window put the first read on bit 96 (the first coded bit) after a detection at sample
    42 or 43 at every phase off the bit edges, after sample 41 only for a tenth of the phases, never after another."""
    bits = np.concatenate([mica_acquisition.start_bits(), np.zeros(64, dtype=np.uint8)])
    aligned = {phase: [j for j in range(60) if mica_acquisition.read_start(j, phase, bits) == 96]
               for phase in range(1, 200) if phase != 100}
    assert all(set(samples) - {41} == set(mica_acquisition.ALIGNED_SAMPLES) for samples in aligned.values())
    assert sum(41 in samples for samples in aligned.values()) == 19


def test_stored_acquisition_coefficients_are_the_markov_chains_and_exact_between_nodes() -> None:
    """The stored Chebyshev coefficients are those the Markov chain gives, and evaluated off the interpolation nodes
    they equal the chain's own acquisition probability (1 at BER 0, below 10^-6 past BER 0.5)."""
    assert np.allclose(mica_acquisition.chebyshev_coefficients(), mica_acquisition._COEFFICIENTS, atol=1e-14, rtol=0)
    ber = np.array([0.0, 0.0021, 0.0472, 0.123, 0.5, 0.77])
    exact = mica_acquisition.detection_distribution(ber)[list(mica_acquisition.ALIGNED_SAMPLES)].sum(axis=0)
    assert np.allclose(mica_acquisition.acquisition_probability(ber), exact, atol=1e-12, rtol=0)
    assert exact[0] == 1.0 and exact[-1] < 1e-6


def test_acquisition_matches_the_real_star_and_the_old_eight_bit_rule_does_not() -> None:
    """On the recorded real star (mote 0 hearing 99 senders over links of BER 0.05-0.3 and nothing else) the start
    symbols mote 0 detected per frame agree with the exact acquisition probability (4 standard errors) in every
    group; (1 - b)^8 is 4 standard errors off in at least one."""
    star = json.loads((DATA / "reference.json").read_text())["acquisition_star"]
    old_off = False
    for ber, (frames, detected, _) in star["by_ber"].items():
        flip = effective_ber(np.array(float(ber)))
        exact = float(mica_acquisition.acquisition_probability(flip))
        assert abs(detected - frames * exact) <= 4 * math.sqrt(frames * exact * (1 - exact)) + 1, (ber, detected)
        old = float((1 - flip) ** 8)
        old_off |= abs(detected - frames * old) > 4 * math.sqrt(frames * old * (1 - old))
    assert old_off


def test_a_receivers_own_corrected_errors_decide_whether_an_early_finishers_one_spoils_its_frame() -> None:
    """A single 1 OR-ed onto a read 0 bit of a coded byte is corrected when the receiver had no error of its own in
    that byte, and spoils the frame (CRC failure) when it had a harmless one there."""
    frame = bytes(range(12)) + b"\x00\x01\x02\x03" + b"\x00\x00"
    coded = secded.encode(mica_rx.tos1_bytes(frame, 4))
    where = slice(6, 9)  # the type byte's three coded bytes
    zeros = [m for m in secded.harmless_errors()[1] if not (coded[where] & m).any()]  # single errors on read 0s
    one, own = np.zeros_like(coded), np.zeros_like(coded)
    one[where] = zeros[0]
    sent = secded.decode(coded[where])
    own[where] = next(m for m in zeros[1:] if secded.decode(coded[where] ^ (m | zeros[0])) != sent)
    assert mica_rx._overlaid(frame, 4, coded, one, np.zeros_like(coded))[0] is frame
    spoiled, wrong = mica_rx._overlaid(frame, 4, coded, one, own)
    assert spoiled != frame and wrong > 0


def test_own_errors_given_an_intact_reception_decode_right_with_the_conditional_weights() -> None:
    """The errors drawn for an intact reception never change a decoded byte, and their mean weight per byte is
    the harmless patterns' conditional mean at that BER (within 5 %)."""
    rng = np.random.default_rng(3)
    coded = secded.encode(bytes(range(40)))
    ber = 0.04
    weights = np.array([len(t) * ber**w * (1 - ber) ** (13 - w) for w, t in enumerate(secded.harmless_errors())])
    expected = float((weights * np.arange(14)).sum() / weights.sum()) * 40
    drawn = [mica_rx._own_errors(coded, ber, rng) for _ in range(300)]
    assert all(secded.decode(coded ^ e) == secded.decode(coded) for e in drawn)
    mean = np.mean([int(np.unpackbits(e).sum()) for e in drawn])
    assert abs(mean - expected) <= 0.05 * expected


def test_early_finishers_over_own_errors_match_the_real_overlay_run() -> None:
    """On the recorded real overlay run (senders heard by 60 lossy motes at BER 0.1 and by 30 more at BER 0 or
    0.04, the 60 heard by the 30 at BER 0.03), motesim's PRR at the BER-0.04 and the BER-0 receivers, one 60-s run,
    is within 3 standard errors of the real one's."""
    real = json.loads((DATA / "reference.json").read_text())["overlay"]["by_ber"]
    links = tossim1_reference.overlay_links()
    result = compare.run_motesim(LossyTopology(100, links), "LinkProbe", 60.0, seed=1)
    for ber, receivers in tossim1_reference.OVERLAY_CLASSES.items():
        if ber == "0.1":
            continue
        sent = sum(result.links[(s, r)][0] for s in range(10) for r in receivers)
        got = sum(result.links[(s, r)][1] for s in range(10) for r in receivers)
        real_sent, real_got = real[ber]
        pooled = (got + real_got) / (sent + real_sent)
        error = math.sqrt(pooled * (1 - pooled) * (1 / sent + 1 / real_sent))
        assert abs(got / sent - real_got / real_sent) <= 3 * error, (ber, got / sent, real_got / real_sent)
