"""Bad files: empty, not MCAP, foreign MCAP, corrupt and truncated traces give clear messages and exit status 2."""

from __future__ import annotations

from pathlib import Path

import pytest
from mcap.writer import Writer

from motesim.firmware.wavefront import FloodAppC
from motesim.cli.main import main
from motesim.radio.channel import EmpiricalChannel
from motesim.simulation import Simulation
from motesim.topology import grid
from motesim.trace import CorruptTrace, EmptyTrace, ForeignTrace, NotMcap, Recorder, open_trace


@pytest.fixture(scope="module")
def good(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A complete trace of a small flood, flushed every 0.5 simulated seconds (several chunks)."""
    path = tmp_path_factory.mktemp("files") / "good.mcap"
    sim = Simulation(seed=1, channel=EmpiricalChannel(k=1.0))
    for node, x, y in grid(5, 5):
        sim.add_mote(node, x, y, FloodAppC())
    sim.inject(0, "owner", at=0.5)
    recorder = Recorder(sim, path, argv=["test"], flush_every=0.5)
    sim.run(6.0)
    recorder.close(metrics={"ok": True})
    return path


def replay(path: Path, capsys: pytest.CaptureFixture[str], *extra: str) -> tuple[int, str, str]:
    """Run ``motesim replay`` in-process; (status, stdout, stderr)."""
    status = main(["replay", *extra, str(path)])
    out, err = capsys.readouterr()
    return status, out, err


def test_empty_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """An empty file is refused with a message naming it, exit 2, no traceback."""
    path = tmp_path / "empty.mcap"
    path.write_bytes(b"")
    with pytest.raises(EmptyTrace, match="empty"):
        open_trace(path)
    status, _, err = replay(path, capsys)
    assert status == 2 and "empty" in err and "Traceback" not in err


def test_not_an_mcap_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A text file is 'not an MCAP file'; a missing file is 'no such file'."""
    path = tmp_path / "notes.mcap"
    path.write_text("hello, this is not a trace\n")
    with pytest.raises(NotMcap, match="not an MCAP file"):
        open_trace(path)
    status, _, err = replay(path, capsys)
    assert status == 2 and "not an MCAP file" in err
    status, _, err = replay(tmp_path / "missing.mcap", capsys)
    assert status == 2 and "no such file" in err


def test_foreign_mcap_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A valid MCAP file written by another tool is recognised as not a motesim trace."""
    path = tmp_path / "ros.mcap"
    with path.open("wb") as stream:
        writer = Writer(stream)
        writer.start(profile="ros2", library="someone else")
        sid = writer.register_schema("std_msgs/String", "ros2msg", b"string data")
        cid = writer.register_channel("/chatter", "cdr", sid)
        writer.add_message(cid, 1, b"\x00\x01", 1)
        writer.finish()
    with pytest.raises(ForeignTrace, match="not a motesim trace"):
        open_trace(path)
    status, _, err = replay(path, capsys, "--verify")
    assert status == 2 and "not a motesim trace" in err


def record_offsets(data: bytes) -> list[tuple[int, int, int]]:
    """(offset, opcode, length) of each top-level MCAP record."""
    out, pos = [], 8
    while pos + 9 <= len(data):
        length = int.from_bytes(data[pos + 1:pos + 9], "little")
        out.append((pos, data[pos], length))
        pos += 9 + length
    return out


def test_corrupt_chunk(tmp_path: Path, good: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Bytes flipped inside a chunk are caught (CRC or decompression) and reported with the byte offset."""
    data = bytearray(good.read_bytes())
    chunks = [(pos, length) for pos, opcode, length in record_offsets(bytes(data)) if opcode == 0x06]
    assert len(chunks) >= 3
    pos, length = chunks[1]
    middle = pos + 9 + length // 2
    for i in range(middle, middle + 16):
        data[i] ^= 0x5A
    path = tmp_path / "corrupt.mcap"
    path.write_bytes(bytes(data))
    with pytest.raises(CorruptTrace, match=f"corrupt Chunk record at byte {pos}"):
        open_trace(path)
    status, _, err = replay(path, capsys)
    assert status == 2 and "corrupt" in err and "Traceback" not in err


def test_garbage_record_length_is_corruption(tmp_path: Path, good: Path) -> None:
    """A record length destroyed into an absurd value is corruption, not truncation."""
    data = bytearray(good.read_bytes())
    pos, _, _ = record_offsets(bytes(data))[2]
    data[pos + 1:pos + 9] = (0xDEADBEEFCAFE0000).to_bytes(8, "little")
    path = tmp_path / "garbage.mcap"
    path.write_bytes(bytes(data))
    with pytest.raises(CorruptTrace, match="absurd length"):
        open_trace(path)


def test_corrupt_opcode_is_not_mistaken_for_truncation(tmp_path: Path, good: Path) -> None:
    """A record whose opcode byte is destroyed is reported as corrupt."""
    data = bytearray(good.read_bytes())
    data[8] = 0x77  # the header record's opcode
    path = tmp_path / "bad-opcode.mcap"
    path.write_bytes(bytes(data))
    with pytest.raises(CorruptTrace, match="opcode 0x77"):
        open_trace(path)


@pytest.mark.parametrize("fraction", [0.5, 0.75, 0.97])
def test_truncated_file_is_read_as_far_as_it_goes(tmp_path: Path, good: Path, fraction: float,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    """A cut file yields the prefix of the original's messages, a warning with the recovered amount, and exit 2."""
    data = good.read_bytes()
    data_end = next(pos for pos, opcode, _ in record_offsets(data) if opcode == 0x0F)  # end of the data section
    path = tmp_path / "cut.mcap"
    path.write_bytes(data[: int(data_end * fraction)])
    whole = open_trace(good)
    cut = open_trace(path)
    assert whole.complete and not cut.complete
    assert 0 < len(cut.raw) < len(whole.raw)
    assert [m.data for m in cut.raw] == [m.data for m in whole.raw[: len(cut.raw)]]
    assert "recovered" in cut.warning and "records" in cut.warning
    assert cut.metrics is None and cut.argv == ["test"]
    status, out, err = replay(path, capsys)
    assert status == 2 and "INCOMPLETE" in out and "warning" in err and "recovered" in err


def test_file_cut_between_records_has_no_footer(tmp_path: Path, good: Path) -> None:
    """A file that stops cleanly after a record (a killed run between writes) keeps every message it holds."""
    data = good.read_bytes()
    data_end = next(pos for pos, opcode, _ in record_offsets(data) if opcode == 0x0F)
    path = tmp_path / "nofooter.mcap"
    path.write_bytes(data[:data_end])
    cut = open_trace(path)
    assert not cut.complete and "no footer" in cut.warning
    assert len(cut.raw) == len(open_trace(good).raw)


def test_header_only_file(tmp_path: Path, good: Path) -> None:
    """A file holding only the magic bytes is 'nothing to read'."""
    path = tmp_path / "magic.mcap"
    path.write_bytes(good.read_bytes()[:8])
    with pytest.raises(EmptyTrace, match="nothing to read"):
        open_trace(path)
