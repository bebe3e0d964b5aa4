"""The cc2420 link model: the 802.15.4 O-QPSK bit-error curve over log-normal path loss, measured on the medium."""

from __future__ import annotations

import math

import numpy as np
import pytest

from motesim import SUCCESS, Simulation
from motesim.radio.cc2420 import (CC2420Channel, expected_prr, frame_prr, noise_floor_dbm,
                                  oqpsk_ber)
from motesim.radio.channel import EmpiricalChannel
from motesim.radio.models import profile_model, radio_model
from motesim.radio.message import AM_BROADCAST_ADDR
from motesim.scenarios import ScenarioError, load
from motesim.mission.build import build_channel, build_world

from probe import ProbeAppC, probe

FRAME_BYTES = 12 + 4 + 2  # header, the 4-byte payload below, CRC: the bytes the raw error model flips


def test_ber_curve_and_noise_floor():
    """The curve is IEEE 802.15.4's (BER 1.6e-4 at 0 dB, falling steeply) and puts 1 % PER on 20-byte PSDUs at the
    data sheet's -95 dBm."""
    assert oqpsk_ber(0.0) == pytest.approx(1.6153e-4, rel=1e-3)
    assert oqpsk_ber(-30.0) > 0.45
    assert oqpsk_ber(3.0) < 1e-8
    snr = -95.0 - noise_floor_dbm()
    assert float(frame_prr(snr, 20)) == pytest.approx(0.99, abs=1e-6)
    assert noise_floor_dbm() == pytest.approx(-95.40, abs=0.01)


@pytest.mark.parametrize("distance", [10.0, 60.0, 80.0, 100.0, 150.0])
def test_drawn_links_follow_the_model(distance):
    """Over 400 links at one distance the mean frame PRR of the drawn BERs is the model's shadowing average
    (bound: 4 standard errors of the mean over links, plus 0.002 for the average's quadrature)."""
    n = 400
    angles = 2 * math.pi * np.arange(n) / n
    positions = np.vstack([[0.0, 0.0], np.column_stack([distance * np.cos(angles), distance * np.sin(angles)])])
    channel = CC2420Channel()
    channel.attach(positions, np.random.default_rng(4))
    receivers, ber = channel.audible(0)
    prr = np.zeros(n)
    prr[receivers[receivers > 0] - 1] = (1 - ber[receivers > 0]) ** (8 * FRAME_BYTES)
    expected = expected_prr(distance, FRAME_BYTES)
    assert abs(prr.mean() - expected) <= 4 * prr.std() / math.sqrt(n) + 0.002, (distance, prr.mean(), expected)


def _model_spread(distance: float, frame_bytes: int) -> float:
    """The model's standard deviation of one link's frame PRR over the shadowing at ``distance``."""
    from motesim.radio.cc2420 import CUTOFF_SNR_DB, SHADOWING_DB, mean_snr_db

    z = np.linspace(-6.0, 6.0, 401)
    weight = np.exp(-z * z / 2) / np.exp(-z * z / 2).sum()
    snr = float(mean_snr_db(distance)) + SHADOWING_DB * z
    prr = np.where(snr >= CUTOFF_SNR_DB, frame_prr(snr, frame_bytes), 0.0)
    return float(np.sqrt(np.sum(weight * prr**2) - np.sum(weight * prr) ** 2))


@pytest.mark.parametrize("distance", [10.0, 60.0, 100.0])
def test_measured_prr_over_distance(distance):
    """On the medium, 40 receivers on a ring hear 40 broadcasts each. Stated before running: the delivery ratio is
    within 4 binomial standard errors of the mean of the drawn links' PRRs; that mean is within 4 standard errors
    (the model's spread over 40 links) of the model's average; at 10 ft at least 99 % of frames arrive."""
    receivers, packets = 40, 40
    sim = Simulation(seed=7, channel=CC2420Channel(), profile="cc2420")
    sim.add_mote(0, 0.0, 0.0, ProbeAppC((5,), ()))
    for i in range(receivers):
        angle = 2 * math.pi * i / receivers
        sim.add_mote(i + 1, distance * math.cos(angle), distance * math.sin(angle), ProbeAppC((), (5,)))
    sim.run(0.01)
    for _ in range(packets):
        assert probe(sim, 0).send(5, AM_BROADCAST_ADDR, b"\x00\x01\x02\x03") == SUCCESS
        sim.run(0.05)
    delivered = sum(len(probe(sim, i).received) for i in range(1, receivers + 1))
    link = np.array([(1 - sim.channel.link_ber(0, i)) ** (8 * FRAME_BYTES) for i in range(1, receivers + 1)])
    measured = delivered / (receivers * packets)
    se = math.sqrt(max(np.mean(link * (1 - link)), 1e-6) / (receivers * packets))
    assert abs(measured - link.mean()) <= 4 * se, (measured, link.mean())
    expected = expected_prr(distance, FRAME_BYTES)
    spread = _model_spread(distance, FRAME_BYTES)
    assert abs(link.mean() - expected) <= 4 * spread / math.sqrt(receivers) + 0.002, (link.mean(), expected)
    if distance == 10.0:
        assert measured >= 0.99


def test_profile_selects_the_model():
    """radio.profile = "cc2420" picks the CC2420 model in scenarios and floods; radio.model = "empirical" keeps
    the mica table under cc2420 timing as a named option; a mismatched pair is refused."""
    scn = load("rect-grid", ["radio.profile=cc2420"])
    assert isinstance(build_channel(scn, build_world(scn)), CC2420Channel)
    scn = load("rect-grid", ["radio.profile=cc2420", "radio.model=empirical"])
    channel = build_channel(scn, build_world(scn))
    assert type(channel) is EmpiricalChannel
    assert type(build_channel(load("rect-grid"), build_world(load("rect-grid")))) is EmpiricalChannel
    with pytest.raises(ScenarioError, match="needs radio.profile = 'cc2420'"):
        scn = load("rect-grid", ["radio.model=cc2420"])
        build_channel(scn, build_world(scn))
    assert profile_model("cc2420") == "cc2420" and profile_model("mica") == "empirical"
    assert isinstance(radio_model(profile_model("cc2420")).channel, CC2420Channel)
    with pytest.raises(ValueError, match="option of the empirical model"):
        radio_model("cc2420", doi=0.1)


def test_links_are_symmetric_at_attach():
    """The shadowing is shared by the two directions of a pair, as in LinkLayerModel."""
    channel = CC2420Channel()
    rng = np.random.default_rng(1)
    channel.attach(rng.uniform(0, 200, size=(30, 2)), np.random.default_rng(2))
    pairs = [(i, j) for i in range(30) for j in range(30) if i != j]
    assert all(channel.link_ber(i, j) == channel.link_ber(j, i) for i, j in pairs)
    assert len({channel.link_ber(i, j) for i, j in pairs}) > 100


def test_walls_cut_cc2420_links_and_nothing_else():
    """A radio-blocking wall drops exactly the cc2420 links whose line crosses it (at attach and after a move),
    and every other link is drawn as without the wall; a corridors scenario on cc2420 builds with the walls."""
    from motesim.radio.obstruction import Obstruction

    positions = np.array([[0.0, 0.0], [30.0, 0.0], [0.0, 30.0], [30.0, 30.0]])
    wall = Obstruction((("rect", (12.0, -5.0, 18.0, 5.0)),))
    plain, walled = CC2420Channel(), CC2420Channel()
    walled.add_effect(wall)
    plain.attach(positions, np.random.default_rng(5))
    walled.attach(positions, np.random.default_rng(5))
    pairs = [(i, j) for i in range(4) for j in range(4) if i != j]
    crossing = {(0, 1), (1, 0)}
    assert all(plain.link_prr(i, j) > 0.0 for i, j in pairs)
    assert all(walled.link_prr(i, j) == 0.0 for i, j in crossing)
    assert all(walled.link_ber(i, j) == plain.link_ber(i, j) for i, j in pairs if (i, j) not in crossing)
    walled.move(2, 30.0, -3.0)  # now the wall stands between 0 and 2 ...
    assert walled.link_prr(0, 2) == 0.0 and walled.link_prr(2, 0) == 0.0
    walled.move(2, 0.0, 30.0)  # ... and no longer does
    assert walled.link_prr(0, 2) > 0.0
    scn = load("corridors-grid", ["radio.profile=cc2420"])
    channel = build_channel(scn, build_world(scn))
    assert isinstance(channel, CC2420Channel) and any(isinstance(e, Obstruction) for e in channel.effects)
