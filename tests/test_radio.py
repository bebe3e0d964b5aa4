"""The radio: the empirical channel against TOSSIM 1.x's table, asymmetry, k, collisions, CRC and half duplex."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import norm

from motesim import AM_BROADCAST_ADDR, SUCCESS, EmpiricalChannel, Simulation, UnitDiskChannel, disturbed_grid, grid
from motesim.radio.channel import empirical_tables
from motesim.radio.profiles import CC2420, MICA

from probe import ProbeAppC, probe


def clamped_mean(mean: float, std: float) -> float:
    """E[clip(X, 0, 1)] for X ~ N(mean, std): what the drawn PRRs average to at one table row."""
    if std < 1e-7:
        return min(1.0, max(0.0, mean))
    a, b = (0.0 - mean) / std, (1.0 - mean) / std
    inside = mean * (norm.cdf(b) - norm.cdf(a)) + std * (norm.pdf(a) - norm.pdf(b))
    return float(inside + (1.0 - norm.cdf(b)))


def ring(distance: float, receivers: int, seed: int, profile: str = "mica") -> Simulation:
    sim = Simulation(seed=seed, channel=EmpiricalChannel(k=1.0), profile=profile)
    sim.add_mote(0, 0.0, 0.0, ProbeAppC((5,), ()))
    for i in range(receivers):
        angle = 2 * math.pi * i / receivers
        sim.add_mote(i + 1, distance * math.cos(angle), distance * math.sin(angle), ProbeAppC((), (5,)))
    return sim


@pytest.mark.parametrize("distance", [2.0, 10.0, 14.0, 20.0, 24.0, 30.0])
def test_measured_prr_matches_the_table_mean(distance: float) -> None:
    """Under ``mica-padded`` (the 36-byte frame the loss-to-BER table was computed for) the delivery ratio over
    60 links x 40 packets at one distance matches the table row's (clamped) mean.

    Bound: 4 standard errors of the mean over links (std/sqrt(60)) and packets, plus 1 % because TOSSIM
    truncates the loss to a whole percent before mapping it to a bit-error rate.
    """
    links, packets = 60, 40
    sim = ring(distance, links, seed=11, profile="mica-padded")
    sim.run(0.01)
    sender = probe(sim, 0)
    for _ in range(packets):
        assert sender.send(5, AM_BROADCAST_ADDR, b"\x00\x01\x02\x03") == SUCCESS
        sim.run(0.2)
    delivered = sum(len(probe(sim, i).received) for i in range(1, links + 1))
    measured = delivered / (links * packets)
    t = empirical_tables()
    row = int(t.row_for(np.array([distance]))[0])
    expected = clamped_mean(t.prr_mean[row], t.prr_std[row])
    se = math.sqrt(t.prr_std[row] ** 2 / links + expected * (1 - expected) / (links * packets))
    assert abs(measured - expected) <= 4 * se + 0.01, (distance, measured, expected)


def test_links_are_asymmetric_and_drawn_independently() -> None:
    """On the paper's grid at 20 ft the two directions of a link are drawn independently (weak correlation)."""
    sim = Simulation(seed=5, channel=EmpiricalChannel(k=1.0))
    for node_id, x, y in grid(10, 10):
        sim.add_mote(node_id, x, y)
    sim.start()
    forward, backward = [], []
    for i in range(100):
        for j in range(i + 1, 100):
            if abs(math.dist(sim.positions[i], sim.positions[j]) - 20.0) < 1e-9:
                forward.append(sim.channel.link_prr(i, j))
                backward.append(sim.channel.link_prr(j, i))
    forward_a, backward_a = np.array(forward), np.array(backward)
    assert len(forward) > 100
    assert np.mean(np.abs(forward_a - backward_a) > 0.2) > 0.3
    assert abs(np.corrcoef(forward_a, backward_a)[0, 1]) < 0.25


def test_larger_k_lowers_the_mean_degree() -> None:
    """On a 30 x 30 disturbed grid the mean degree (PRR >= 0.5) falls as k grows, roughly as 1/k^2."""
    degrees = []
    for k in (1.0, 1.15, 1.3):
        sim = Simulation(seed=2, channel=EmpiricalChannel(k=k))
        for node_id, x, y in disturbed_grid(30, 30, 10.0, rng=np.random.default_rng(4)):
            sim.add_mote(node_id, x, y)
        sim.start()
        degrees.append(float(np.mean(sim.channel.degree(0.5))))
    assert degrees[0] > degrees[1] > degrees[2]
    assert degrees[2] / degrees[0] == pytest.approx(1 / 1.3**2, rel=0.15)


def three_in_a_row(spacing: float) -> Simulation:
    sim = Simulation(seed=9, channel=UnitDiskChannel(30), profile="cc2420")
    sim.add_mote(1, 0.0, 0.0, ProbeAppC((5,), ()))
    sim.add_mote(2, spacing, 0.0, ProbeAppC((), (5,)))
    sim.add_mote(3, 2 * spacing, 0.0, ProbeAppC((5,), ()))
    sim.run(0.01)
    return sim


def test_hidden_terminals_collide_at_a_shared_receiver() -> None:
    """Two senders out of each other's range transmitting at once both fail at the receiver between them."""
    sim = three_in_a_row(25.0)
    outcomes: list[str] = []
    sim.bus.subscribe("radio.rx", lambda r: outcomes.append(r.outcome) if r.mote == 2 else None)
    for _ in range(60):
        assert probe(sim, 1).send(5, AM_BROADCAST_ADDR, b"a" * 20) == SUCCESS
        assert probe(sim, 3).send(5, AM_BROADCAST_ADDR, b"c" * 20) == SUCCESS
        sim.run(0.05)
    # Initial backoffs are uniform over 620 symbols and a 35-byte frame lasts 82 symbols, so a round overlaps
    # with probability 1 - (1 - 82/620)^2 = 0.25: about 15 of 60 rounds (sd 3.3), each losing both frames.
    assert outcomes.count("collision") >= 16
    assert outcomes.count("collision") % 2 == 0
    assert len(probe(sim, 2).received) + outcomes.count("collision") == 120


def test_senders_in_range_defer_to_each_other() -> None:
    """When the two senders hear each other, CSMA serialises them and the receiver gets nearly every frame."""
    sim = three_in_a_row(10.0)
    for _ in range(20):
        probe(sim, 1).send(5, AM_BROADCAST_ADDR, b"a" * 20)
        probe(sim, 3).send(5, AM_BROADCAST_ADDR, b"c" * 20)
        sim.run(0.05)
    assert len(probe(sim, 2).received) >= 38


def test_noise_level_signal_still_collides() -> None:
    """A transmission heard only as noise (bit-error rate 0.5) still corrupts an overlapping good frame."""
    sim = three_in_a_row(25.0)
    sim.channel.set_link(2, 1, 0.5)  # mote 3 (index 2) reaches mote 2 (index 1) only as noise
    outcomes: list[str] = []
    sim.bus.subscribe("radio.rx", lambda r: outcomes.append(f"{r.src}:{r.outcome}") if r.mote == 2 else None)
    for _ in range(60):
        probe(sim, 1).send(5, AM_BROADCAST_ADDR, b"a" * 20)
        probe(sim, 3).send(5, AM_BROADCAST_ADDR, b"c" * 20)
        sim.run(0.05)
    assert outcomes.count("3:noise") == 60
    # same overlap odds as the hidden-terminal test: about 15 of 60 (sd 3.3)
    assert outcomes.count("1:collision") >= 6
    assert outcomes.count("1:ok") + outcomes.count("1:collision") == 60


def test_crc_drops_frames_hit_by_bit_errors() -> None:
    """At bit-error rate 0.01 on CC2420 most frames fail the CRC; every delivered payload is intact."""
    sim = Simulation(seed=4, channel=UnitDiskChannel(15), profile="cc2420")
    sim.add_mote(1, 0, 0, ProbeAppC((5,), ()))
    sim.add_mote(2, 10, 0, ProbeAppC((), (5,)))
    sim.run(0.01)
    sim.channel.set_link(0, 1, 0.01)
    for _ in range(200):
        probe(sim, 1).send(5, AM_BROADCAST_ADDR, b"payload!")
        sim.run(0.02)
    stats = sim.stats()
    received = probe(sim, 2).received
    # 22-byte frame, 176 bits: P(no error) = 0.99^176 = 0.17
    assert 10 <= len(received) <= 60
    assert stats["crc"] == 200 - len(received)
    assert all(data == b"payload!" for _, _, data, _ in received)


def test_a_transmitting_radio_hears_nothing() -> None:
    """Half duplex: a frame arriving while the receiver transmits is lost with outcome 'transmitting'."""
    sim = Simulation(seed=1, channel=UnitDiskChannel(15), profile="cc2420")
    sim.add_mote(1, 0, 0, ProbeAppC((5,), (5,)))
    sim.add_mote(2, 10, 0, ProbeAppC((5,), (5,)))
    sim.run(0.01)
    tx = sim.medium.put_on_air(0, b"\x00" * 30, 10_000_000)
    sim.medium.put_on_air(1, b"\x00" * 30, 10_000_000)
    outcomes: list[str] = []
    sim.bus.subscribe("radio.rx", lambda r: outcomes.append(r.outcome))
    sim.run(0.01)
    assert tx.outcome.tolist() and set(outcomes) == {"transmitting"}


def test_irregularity_model_follows_rim_constraints() -> None:
    """RIM coefficients start at 1, move by at most DOI per degree and close the circle within DOI."""
    from motesim.radio.channel import IrregularityModel

    model = IrregularityModel(0.05)
    model.draw(50, np.random.default_rng(1))
    k = model.coefficients
    assert np.all(k[:, 0] == 1.0)
    assert np.max(np.abs(np.diff(k, axis=1))) <= 0.05 + 1e-9
    assert np.max(np.abs(k[:, 0] - k[:, 359])) <= 0.05 + 1e-9
    assert np.std(k) > 0.01


def test_irregularity_makes_range_depend_on_direction() -> None:
    """With DOI 0.3 a sender's PRR towards receivers on a 20-ft ring varies with bearing far more than without."""
    spreads = []
    for doi in (0.0, 0.3):
        sim = Simulation(seed=3, channel=EmpiricalChannel(k=1.0, doi=doi))
        sim.add_mote(0, 0.0, 0.0)
        for i in range(72):
            angle = 2 * math.pi * i / 72
            sim.add_mote(i + 1, 16.0 * math.cos(angle), 16.0 * math.sin(angle))
        sim.start()
        rows = empirical_tables().row_for(
            np.array([16.0 / sim.channel.irregularity.factor(np.array([0]), np.array([math.cos(2 * math.pi * i / 72)]),
                                                              np.array([math.sin(2 * math.pi * i / 72)]))[0]
                      for i in range(72)]))
        spreads.append(len(set(rows.tolist())))
    assert spreads[0] == 1 and spreads[1] >= 3


def test_moving_a_mote_redraws_its_links_both_ways() -> None:
    """After a move a mote hears, and is heard by, exactly the motes within the interference range of its new spot."""
    sim = Simulation(seed=2, channel=EmpiricalChannel(k=1.0))
    for node_id, x, y in grid(10, 10):
        sim.add_mote(node_id, x, y)
    sim.add_mote(100, 5.0, 5.0)
    sim.start()
    channel = sim.channel
    for x, y in ((50.0, 50.0), (500.0, 500.0), (90.0, 10.0), (52.0, 47.0)):
        sim.move(100, x, y)
        expected = {i for i in range(100) if math.dist(sim.positions[i], (x, y)) <= channel.interference_range}
        assert set(channel.audible(100)[0].tolist()) == expected
        hearers = {i for i in range(100) if 100 in channel.audible(i)[0].tolist()}
        assert hearers == expected
        assert all(channel.link_ber(i, 100) <= 0.5 for i in expected)
    src, dst, _, _ = channel.links()
    assert np.count_nonzero(dst == 100) == len(expected) and np.count_nonzero(src == 100) == len(expected)


def test_a_second_mobile_mote_follows_its_links_after_the_first_moved_near_it() -> None:
    """Two motes that move (two robots): when one moves while the other has not yet, the other's link to it is kept
    apart; once the other moves too, what it sends reaches the motes around its new spot and no longer those around
    where it started (a stale view of its links froze a robot's queries where it had been)."""
    sim = Simulation(seed=2, channel=EmpiricalChannel(k=1.0))
    for node_id, x, y in grid(10, 10):
        sim.add_mote(node_id, x, y)
    sim.add_mote(100, 5.0, 5.0)
    sim.add_mote(101, 15.0, 5.0)
    sim.start()
    channel = sim.channel
    sim.move(101, 16.0, 6.0)            # the first robot moves: the second, still static, holds a link to it apart
    channel.audible(100)                # the second sends from its start (the medium asks for its links)
    for x, y in ((90.0, 90.0), (50.0, 50.0)):
        sim.move(100, x, y)
        receivers, ber = channel.audible(100)
        expected = {i for i in range(102) if i != 100 and math.dist(channel.positions[i], (x, y))
                    <= channel.interference_range}
        assert sorted(receivers.tolist()) == sorted(expected) and len(receivers) == len(set(receivers.tolist()))
        assert all(ber[j] == channel.link_ber(100, int(r)) for j, r in enumerate(receivers.tolist()))


def test_carrier_sense_sees_the_medium_after_attach_and_polls_reuse_one_heap_entry() -> None:
    """Radios made before Medium.attach read the very lists the medium fills (attach refills them in place), and
    a radio in congestion backoff re-polls with the heap entry that just ran: one Event object per send."""
    sim = three_in_a_row(10.0)
    sim.start()
    medium = sim.medium
    assert all(r._n_active is medium.n_active and r._quiet_since is medium.quiet_since for r in medium.radios)
    radio = medium.radios[0]
    medium.n_active[radio.index] = 1  # hold its channel busy
    assert radio.send(radio.profile.to_air(bytes(20)), lambda status, acked: None) == SUCCESS
    first = radio._event
    sim.run(0.05)
    assert radio._event is first and first is not None and first.pending and radio._in_backoff
    medium.n_active[radio.index] = 0
    sim.run(0.05)
    assert not radio._in_backoff and radio.sent == 1


def test_prr_links_reads_the_drawn_arrays_until_a_link_changes_and_agrees_with_links() -> None:
    """The link graph for the measures is the channel's own arrays (read-only) while no link has changed since
    the draw, and the same links as :meth:`links` before and after a link is set or a mote moves."""
    sim = Simulation(seed=3, channel=EmpiricalChannel(k=1.0))
    for node_id, x, y in grid(8, 8):
        sim.add_mote(node_id, x, y)
    sim.start()
    channel = sim.channel

    def agree() -> np.ndarray:
        src, dst, prr = channel.prr_links()
        all_src, all_dst, all_prr, _ = channel.links()
        assert src.dtype == dst.dtype == np.int32
        assert src.tolist() == all_src.tolist() and dst.tolist() == all_dst.tolist()
        assert prr.tolist() == all_prr.tolist()
        return dst

    dst = agree()
    assert not dst.flags.writeable and dst.base is channel.audible(0)[0].base
    channel.set_link(0, 63, 0.01)  # a new link: the arrays no longer hold every link
    assert agree().flags.writeable
    sim.move(5, 33.0, 41.0)
    agree()


@pytest.mark.parametrize("profile", [MICA, CC2420], ids=["mica", "cc2420"])
def test_gathered_error_rates_are_the_columns_of_the_full_matrix(profile) -> None:
    """What the medium gathers per frame from a sender's BER and codeword rates equals error_rates(ber)[:, positions]
    bit for bit, for float64 and float32 BER arrays alike."""
    rng = np.random.default_rng(5)
    for dtype in (np.float64, np.float32):
        ber = rng.uniform(0.0, 0.5, size=70).astype(dtype)
        positions = sorted(rng.choice(70, size=12, replace=False).tolist())
        gathered = profile.gather_rates(ber, profile.codeword_rates(ber), positions)
        full = profile.error_rates(ber)[:, positions]
        assert gathered.dtype == full.dtype and gathered.shape == full.shape
        assert gathered.tobytes() == full.tobytes()


def test_gain_medium_keeps_positions() -> None:
    """A simulation over a medium without a position-based channel still owns its motes' positions and moves."""
    from motesim.radio.models import radio_model

    sim = Simulation(seed=1, **radio_model("gain").simulation_kwargs())
    sim.add_mote(1, 3.0, 4.0)
    sim.add_mote(2, 5.0, 6.0)
    sim.run(0.01)
    assert sim.positions.tolist() == [[3.0, 4.0], [5.0, 6.0]]
    sim.move(2, 7.0, 8.0)
    assert (sim.mote(2).x, sim.mote(2).y) == (7.0, 8.0)


def test_radio_model_registry_names_the_known_models() -> None:
    """An unknown radio model name is refused with the known names; the known ones build their channel."""
    from motesim.radio.models import RADIO_MODELS, radio_model

    assert isinstance(radio_model("unit-disk", radius=20.0, k=2.0).channel, UnitDiskChannel)
    with pytest.raises(ValueError, match="known: " + ", ".join(RADIO_MODELS)):
        radio_model("lossy-ish")
