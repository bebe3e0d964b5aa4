"""What a TOSSIM 1.x mica receiver makes of an overlap it does not read (the start bytes, the strength pulse) and of
two frames starting together (one start pattern: a lock onto garbage), in motesim/radio/medium.py, with frames put
on the air at chosen ticks: mote 0 sends the frame under test to mote 2, mote 1 the interfering signal."""

from __future__ import annotations

from motesim import AM_BROADCAST_ADDR, Simulation
from motesim.kernel.core import Priority
from motesim.radio.lossychannel import LossyChannel
from motesim.radio.medium import ACK_AIR_TIME, ACK_AM_TYPE, ACK_FRAME, NEARLY_ALIGNED_BITS
from motesim.radio.message import Message
from motesim.radio.nss import LossyTopology
from probe import ProbeAppC, probe

TRIALS = 40


def _frame(sim: Simulation, source: int) -> tuple[bytes, int]:
    message = Message()
    message.set_header(dest=AM_BROADCAST_ADDR, src=source, am_type=5)
    message.payload_length = 4
    wire = sim.profile.to_air(message.to_frame())
    return wire, sim.profile.air_time(len(wire))


def _trials(interferer: str, offset_bits: int, ber_1_to_2: float = 0.0) -> tuple[int, int]:
    """Mote 0's frame reaches mote 2 over a BER-0 link; mote 1's ``interferer`` (``"ack"``: 0x55 bytes, ending
    ``offset_bits`` into the frame if positive, starting ``-offset_bits`` before its end if negative; ``"data"``: a
    frame starting ``offset_bits`` after it) reaches mote 2 at ``ber_1_to_2`` and nobody else. Over TRIALS such
    pairs: how many of mote 0's frames mote 2 received, and how many zero acks it sent."""
    links = {(0, 2): 0.0, (1, 2): ber_1_to_2}
    sim = Simulation(seed=8, channel=LossyChannel(LossyTopology(3, links)), profile="mica")
    for i in range(3):
        sim.add_mote(i, 0.0, 0.0, ProbeAppC((5,), (5,)))
    zero_acks = []
    sim.bus.subscribe("radio.tx", lambda r: zero_acks.append(r) if r.mote == 2 and r.am_type == ACK_AM_TYPE else None)
    sim.run(0.01)
    medium, bit = sim.medium, sim.profile.bit_time
    frame, air = _frame(sim, 0)
    other, other_air = _frame(sim, 1)
    for trial in range(TRIALS):
        t0 = sim.kernel.now + 1000
        sim.kernel.push(t0, Priority.RADIO, medium.put_on_air, (0, frame, air))
        if interferer == "ack":
            start = t0 + offset_bits * bit - ACK_AIR_TIME if offset_bits > 0 else t0 + air + offset_bits * bit
            sim.kernel.push(start, Priority.RADIO, medium.put_ack_on_air, (1, ACK_FRAME, ACK_AIR_TIME, -1))
        else:
            sim.kernel.push(t0 + offset_bits * bit, Priority.RADIO, medium.put_on_air, (1, other, other_air))
        sim.run(0.1)
    received = sum(1 for _, src, _, _ in probe(sim, 2).received if src == 0)
    return received, len(zero_acks)


def test_a_signal_ending_within_the_start_bytes_leaves_the_frame_receivable() -> None:
    """An ack that ends 24 bits into a frame (in its four start bytes, which ChannelMonC's search does not need)
    leaves it received nearly always; one that ends 48 bits in (past the start bytes) loses every frame."""
    assert _trials("ack", 24)[0] >= TRIALS - 4
    assert _trials("ack", 48)[0] == 0


def test_a_signal_starting_in_the_strength_pulse_does_not_spoil_the_frame() -> None:
    """An ack that starts 8 bits before a frame ends (over the strength pulse, after the CRC) spoils nothing; one
    that starts 40 bits before the end (over the CRC) spoils every frame."""
    assert _trials("ack", -8)[0] >= TRIALS - 4
    assert _trials("ack", -40)[0] == 0


def test_two_frames_starting_together_make_the_receiver_lock_onto_garbage_and_send_a_zero_ack() -> None:
    """A second data frame starting one bit after the first over a lossy link is read with it as one start
    pattern: the receiver gets neither and sends a zero ack nearly every time; starting past NEARLY_ALIGNED_BITS,
    or over a noise link (random bits: no start pattern), it makes a plain collision with no zero ack."""
    received, zero_acks = _trials("data", 1)
    assert received == 0 and zero_acks >= TRIALS - 4
    assert _trials("data", NEARLY_ALIGNED_BITS + 6) == (0, 0)
    assert _trials("data", 1, ber_1_to_2=0.5) == (0, 0)
