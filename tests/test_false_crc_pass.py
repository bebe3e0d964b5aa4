"""Corrupted frames that pass the CRC-16: they stay modelled, and the firmware drops the out-of-range ones.

The tests force the rare event (about 1 in 65 536 corrupted frames on real hardware): a wrapper around the radio
profile's ``corrupt`` rewrites every frame one sensor sends so that its hop count reads -4349, with a CRC that
matches, exactly what the issue's wrecked missions received.
"""

from __future__ import annotations

import struct
from typing import Any

import numpy as np
import pytest

from motesim.firmware.wavefront import INFINITY, FloodAppC
from motesim.firmware.rule_sensor import RuleSensorAppC
from motesim.experiments.flood import build_flood, make_topology, run_flood
from motesim.lang import load_program, paper_rules
from motesim.radio.message import HEADER_LENGTH, Message

FORGED = -4349


def forge_from(sim: Any, sender: int) -> list[int]:
    """Make every reception of ``sender``'s hop-count frames arrive with hop count FORGED and a valid CRC."""
    profile = sim.profile
    original = profile.corrupt
    forged: list[int] = []

    def corrupt(frame: bytes, ber: np.ndarray | None, rng: np.random.Generator,
                rates: np.ndarray | None = None) -> list[tuple[bytes | None, int]]:
        out = original(frame, ber, rng, rates)
        msg = Message.from_frame(profile.from_air(frame))
        if msg.src != sender or msg.am_type != 0x21:
            return out
        compact = bytearray(profile.from_air(frame))
        struct.pack_into("<h", compact, HEADER_LENGTH, FORGED)
        wire = profile.to_air(Message.from_frame(bytes(compact)).to_frame())
        assert profile.check(wire)  # the false pass: the CRC agrees with the corrupted bytes
        forged.append(len(out))
        return [(wire, 16) if data is not None else (data, errors) for data, errors in out]

    class Forging:  # the medium's view of the profile, with the forging corrupt()
        def __getattr__(self, name: str) -> Any:
            return getattr(profile, name)

    forging = Forging()
    forging.corrupt = corrupt  # type: ignore[attr-defined]
    sim.medium.profile = forging
    return forged


@pytest.mark.parametrize("kind", ["rules", "hand"])
def test_a_false_crc_pass_is_dropped_and_counted_and_the_flood_stays_sound(kind: str) -> None:
    """A hop count of -4349 that passed the CRC is rejected by every receiver (counted in stats()['rejected']),
    so no sensor ever holds a negative count and the owner stays the only zero."""
    if kind == "rules":
        program = load_program(paper_rules("wavefront", "pull"))
        firmware: Any = lambda: RuleSensorAppC(program)  # noqa: E731
    else:
        firmware = FloodAppC
    sim = build_flood(make_topology("grid", 100), firmware, k=1.0, seed=2)
    forged = forge_from(sim, sender=55)
    result = run_flood(sim, owner=99)
    assert forged, "mote 55 sent hop counts, all forged"
    stats = sim.stats()
    assert stats["rejected"] >= sum(forged) // 2  # most forged receptions reach a receiver's firmware
    assert min(result.hopcounts.values()) == 0 and list(result.hopcounts.values()).count(0) == 1
    assert all(h >= 0 for h in result.hopcounts.values())
    assert result.coverage == 1.0 and INFINITY not in result.hopcounts.values()


def test_without_a_declared_range_the_forged_count_would_spread() -> None:
    """Control: the same forged frames, on a message type declared without a range, do reach the rules and drive
    counts negative -- so the range, not luck, is what protects the flood."""
    import tempfile
    from pathlib import Path

    text = paper_rules("wavefront")[0].read_text().replace("<integer hopcount from 0 to INFINITY>",
                                                           "<integer hopcount>")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "wavefront.rules"
        path.write_text(text)
        program = load_program([path])
    sim = build_flood(make_topology("grid", 100), lambda: RuleSensorAppC(program), k=1.0, seed=2)
    forge_from(sim, sender=55)
    result = run_flood(sim, owner=99)
    assert sim.stats()["rejected"] == 0
    assert min(result.hopcounts.values()) < 0
