"""A trace is one MCAP file: appended bytes and damage after DataEnd are detected by the reader and --verify."""

from __future__ import annotations

import random
import struct
from pathlib import Path

import pytest
from mcap.opcode import Opcode

from motesim.cli.main import main
from motesim.trace.reader import CorruptTrace, TraceError, parse_trace

SAMPLE = Path(__file__).resolve().parents[1] / "traces" / "flood-grid-k1.mcap"


@pytest.mark.parametrize("extra", [b"garbage", b"\x00" * 100, None])
def test_trailing_bytes_are_refused(tmp_path: Path, extra: bytes | None, capsys: pytest.CaptureFixture[str]) -> None:
    """Garbage after the closing magic, or a second trace appended, is a CorruptTrace; --verify exits 2."""
    data = SAMPLE.read_bytes()
    damaged = data + (data if extra is None else extra)
    with pytest.raises(CorruptTrace, match="follow the end of the trace"):
        parse_trace(damaged)
    path = tmp_path / "two.mcap"
    path.write_bytes(damaged)
    assert main(["replay", "--verify", str(path)]) == 2
    assert "OK" not in capsys.readouterr().out


def test_flips_after_data_end_are_detected() -> None:
    """Each of 100 single-bit flips in the summary section (DataEnd to the end) makes the file corrupt or
    incomplete; none reads as a complete, intact trace (the footer's summary CRC-32 is checked)."""
    data = SAMPLE.read_bytes()
    pos, data_end = 8, None
    while pos < len(data) - 8:
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        if data[pos] == Opcode.DATA_END:
            data_end = pos
        pos += 9 + length
    assert data_end is not None
    rng = random.Random(7)
    for _ in range(100):
        damaged = bytearray(data)
        damaged[rng.randrange(data_end, len(data))] ^= 1 << rng.randrange(8)
        try:
            trace = parse_trace(bytes(damaged))
        except TraceError:
            continue
        assert not trace.complete and trace.problem
