"""benchmarks/tossim1_real.py without a TOSSIM 1.x build: .nss reading, log parsing and windowing, errors."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))
import tossim1_real as real  # type: ignore[import-not-found]  # noqa: E402

DATA = Path(__file__).parent / "data" / "tossim1"
S = real.TICKS_PER_S


def test_read_nss_drops_self_pairs_and_counts_motes() -> None:
    """A LossyBuilder file's self pairs are dropped (as TOSSIM's lossy_init does) and motes = highest id + 1."""
    topology = real.read_nss(DATA / "grid5x5-10ft-seed1.nss")
    assert topology.motes == 25
    assert (0, 0) not in topology.links
    assert topology.links[(0, 1)] == pytest.approx(0.002653)
    assert len(topology.links) == 621 - 25  # 621 lines, 25 of them self pairs


def test_read_nss_names_file_line_and_column(tmp_path: Path) -> None:
    """A malformed link is refused with the file, line and column of the bad word."""
    bad = tmp_path / "bad.nss"
    bad.write_text("0:1:0.0\n1:0:0.0 2:x:0.1\n", encoding="ascii")
    with pytest.raises(real.RealTossimError, match=r"bad\.nss:2:9: '2:x:0\.1'"):
        real.read_nss(bad)


def test_run_real_without_a_build_fails_clearly(tmp_path: Path) -> None:
    """Calling run_real on a folder with no main.exe names the missing build and how to make it."""
    with pytest.raises(real.RealTossimError, match="no real TOSSIM 1.x build of LinkProbe"):
        real.run_real(tmp_path, "LinkProbe", DATA / "grid5x5-10ft-seed1.nss", 60.0, 1, 0.0)
    with pytest.raises(real.RealTossimError, match="unknown TOSSIM 1.x application 'Blink'"):
        real.run_real(tmp_path, "Blink", DATA / "grid5x5-10ft-seed1.nss", 60.0, 1, 0.0)


def test_parse_output_counts_only_frames_sent_inside_the_window() -> None:
    """Sends before the last boot + 0.5 s or after the end - 0.5 s, and their receptions, are not counted."""
    lines = [
        "0: LP BOOT t=0",
        f"1: LP BOOT t={S}",  # the last boot: the window opens at 1.5 s
        f"0: LP SEND src=0 seq=0 len=4 t={int(1.4 * S)}",
        f"1: LP RECV src=0 dst=1 seq=0 len=4 bad=0 t={int(1.41 * S)}",
        f"0: LP SEND src=0 seq=1 len=4 t={int(2.0 * S)}",
        f"1: LP RECV src=0 dst=1 seq=1 len=4 bad=0 t={int(2.01 * S)}",
        f"1: LP SEND src=1 seq=0 len=4 t={int(2.5 * S)}",
        f"0: LP RECV src=1 dst=0 seq=7 len=4 bad=0 t={int(2.51 * S)}",  # no such send: a false CRC pass
        f"1: LP RECV src=0 dst=1 seq=0 len=4 bad=0 t={int(2.52 * S)}",  # not src 0's latest send: also false
        f"0: LP SEND src=0 seq=2 len=4 t={int(9.6 * S)}",  # after the end - 0.5 s of a 10 s run
        f"1: LP RECV src=0 dst=1 seq=2 len=4 bad=0 t={int(9.61 * S)}",
    ]
    parsed = real.parse_output(lines, 10.0)
    assert parsed.sent == {0: 1, 1: 1}
    assert parsed.received == {(0, 1): 1}
    assert parsed.unmatched == 2
    assert parsed.lengths == frozenset({4})


def test_parse_output_matches_a_repeated_counter_value_to_its_latest_send() -> None:
    """CntToLedsAndRfm re-sends a value after a failed send; a reception belongs to the latest such send."""
    lines = [
        "0: CL BOOT t=0",
        "1: CL BOOT t=1",
        f"0: CL SEND src=0 val=3 t={int(0.2 * S)}",  # outside the window
        f"0: CL SEND src=0 val=3 t={int(1.0 * S)}",  # inside
        f"1: CL RECV src=0 dst=1 val=3 t={int(1.01 * S)}",
    ]
    parsed = real.parse_output(lines, 10.0)
    assert parsed.received == {(0, 1): 1}
    assert parsed.sent == {0: 1}


def test_frames_on_air_measures_each_run_of_sent_bits() -> None:
    """A run of sent bits lasts from its first bit to the mote's next SPI event without a bit (the withdrawal)."""
    lines = [
        "1: RADIO: Spi Byte event handled for mote 1 at 0:0:0.00002500 with interval of 100.",  # tick 100
        "1: RFM: Mote 1 sent bit 1",
        "1: RADIO: Spi Byte event handled for mote 1 at 0:0:0.00005000 with interval of 100.",  # tick 200
        "1: RFM: Mote 1 sent bit 0",
        "1: RADIO: Spi Byte event handled for mote 1 at 0:0:0.00008750 with interval of 100.",  # tick 350
        "1: RFM: Mote 1 got bit 0",
    ]
    assert real.frames_on_air(lines) == [(1, 250, "10")]


def test_run_arguments_must_be_whole_seconds() -> None:
    """TOSSIM 1.x's -t and -b take integers, so fractional seconds are refused instead of truncated."""
    with pytest.raises(real.RealTossimError, match="seconds must be a whole number"):
        real._check_run_arguments(60.5, 1, None)
    with pytest.raises(real.RealTossimError, match="boot_spread must be a whole number"):
        real._check_run_arguments(60.0, 1, 0.5)
    assert real._check_run_arguments(60.0, 1, 10.0) == (60, 10)


def test_recorded_linkprobe_reference_is_consistent() -> None:
    """Each recorded LinkProbe CSV covers exactly the .nss pairs, and its totals are those in reference.json."""
    import csv
    import json

    reference = json.loads((DATA / "reference.json").read_text(encoding="utf-8"))["linkprobe"]
    pairs = set(real.read_nss(DATA / reference["nss"]).links)
    for seed, run in reference["runs"].items():
        with (DATA / f"linkprobe-grid5x5-seed{seed}.csv").open(encoding="ascii") as handle:
            rows = list(csv.DictReader(handle))
        assert {(int(r["src"]), int(r["dst"])) for r in rows} == pairs
        assert sum(int(r["received"]) for r in rows) == run["receptions"]
        sent = {int(r["src"]): int(r["sent"]) for r in rows}
        assert sum(sent.values()) == run["sends"]
        assert all(int(r["received"]) <= int(r["sent"]) for r in rows)


def test_recording_more_seeds_joins_the_runs_recorded_with_the_same_settings(tmp_path: Path) -> None:
    """tossim1_reference's reference.json keeps the seeds recorded before when new seeds of the same experiment
    and settings are recorded, and replaces the entry when the settings differ."""
    import tossim1_reference as reference  # type: ignore[import-not-found]

    settings = {"nss": "a.nss", "app": "LinkProbe", "seconds": 300, "boot_spread": 0}
    reference._merge(tmp_path, "linkprobe", {**settings, "runs": {"1": {"sends": 1}}})
    reference._merge(tmp_path, "linkprobe", {**settings, "runs": {"11": {"sends": 2}}})
    data = json.loads((tmp_path / "reference.json").read_text(encoding="utf-8"))
    assert data["linkprobe"]["runs"] == {"1": {"sends": 1}, "11": {"sends": 2}}
    reference._merge(tmp_path, "linkprobe", {**settings, "seconds": 60, "runs": {"12": {"sends": 3}}})
    data = json.loads((tmp_path / "reference.json").read_text(encoding="utf-8"))
    assert data["linkprobe"]["runs"] == {"12": {"sends": 3}}
