"""Record the real TOSSIM 1.x reference of tests/data/tossim1 (the exact commands are in its SOURCES.md).

    python benchmarks/tossim1_reference.py --real DIR linkprobe --seeds 1 2 3 4 5 --seconds 300
    python benchmarks/tossim1_reference.py --real DIR cnt --seeds 1 2 3 --seconds 60
    python benchmarks/tossim1_reference.py --real DIR acquisition --motes 10 --seconds 600
    python benchmarks/tossim1_reference.py --real DIR star --seconds 60 --seed 3
    python benchmarks/tossim1_reference.py --real DIR overlay --seconds 60 --seed 4
    python benchmarks/tossim1_reference.py --real DIR cpu --seconds 30    # and --seconds 60
    python benchmarks/tossim1_reference.py --real DIR airtime
    python benchmarks/tossim1_reference.py summary         # per-distance tables of the recorded CSVs (no build needed)

Each experiment writes its per-link CSVs (``src,dst,sent,received``) into ``--out`` (default tests/data/tossim1)
and merges its scalar figures into ``--out/reference.json`` under the experiment's name (further seeds with the same
settings join the runs recorded before):

* ``linkprobe``: LinkProbe (-b=0) on grid5x5-10ft-seed1.nss (``--grid 10``: grid10x10-10ft-seed1.nss, recorded
  under "linkprobe10"; ``--length n``: the LinkProbe-L<n> build, recorded under "linkprobe_L<n>"), one CSV per seed;
* ``cnt``: CntToLedsAndRfm (TOSSIM's default boot, -b=10) on grid10x10-10ft-seed1.nss, one CSV per seed
  (``--grid 5``: grid5x5-10ft-seed1.nss, recorded under "cnt5");
* ``acquisition``: LinkProbe on a clique whose every link has BER 0: the share of (frame, receiver) pairs with
  no start symbol detected, and with a start symbol but no reception (bit-clock or byte misalignment);
* ``star``: LinkProbe on a star: mote 0 hears motes 1-99 (groups of 24-25 at BER 0.05, 0.1, 0.2, 0.3), no other
  link, so nothing but its own bit errors touches a frame at mote 0: per BER the frames, start symbols detected
  at mote 0 and frames received (the acquisition probability measured alone, docs/tossim1.md);
* ``overlay``: LinkProbe where early finishers abound: senders 0-9 each heard by motes 10-69 at BER 0.1 and by
  70-84 at BER 0 and 85-99 at BER 0.04, motes 10-69 heard by 70-99 at BER 0.03, no other link: per class of
  receiver (BER 0.1, 0, 0.04) the frames of senders 0-9 sent and received (early finishers' zero acks over the
  receivers' own corrected errors, docs/radio.md);
* ``cpu``: CPU seconds per simulated second of the unmodified CntToLedsAndRfm, DBG=none, 100 motes (10 x 10) and
  400 motes (20 x 20), recorded as "cpu_<seconds>s";
* ``airtime``: the air time of every LinkProbe build (payload lengths), from DBG=radio;
* ``summary``: prints, from the recorded CSVs only, the per-distance PRR pooled over seeds next to EmpiricalModel's
  success formula for the real frame (``(1-b)^9 ((1-b)^8 + 8b(1-b)^12)^(length+7)``, mean over the links), the
  run-to-run spread (mean |PRR(seed a) - PRR(seed b)| over links and seed pairs) and the loss on BER-0 links.

Receptions that match no send (a corrupted frame that passed the CRC) are counted per experiment as
``unmatched`` next to ``receptions``; their ratio is the CRC false-pass rate per reception.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import json
import math
import os
import re
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tossim1_real as real  # noqa: E402

from motesim.errors import MotesimError  # noqa: E402

HERE = Path(__file__).resolve().parent
DATA = HERE.parent / "tests" / "data" / "tossim1"
GRID5 = DATA / "grid5x5-10ft-seed1.nss"
GRID10 = DATA / "grid10x10-10ft-seed1.nss"
GRID20 = DATA / "grid20x20-10ft-seed2.nss.gz"
_PROBE = re.compile(r"^(\d+): LP (TXSTART|RXSTART|SEND|RECV)\b(.*)$")


def _merge(out: Path, name: str, figures: dict[str, Any]) -> None:
    """Record ``figures`` under ``name``; new seeds of an experiment recorded before with the same settings join its
    ``runs`` (a seed recorded again is replaced)."""
    path = out / "reference.json"
    data: dict[str, Any] = json.loads(path.read_text(encoding="utf-8")) if path.exists() else {}
    old = data.get(name)
    if isinstance(old, dict) and "runs" in figures and {k: v for k, v in old.items() if k != "runs"} == {
            k: v for k, v in figures.items() if k != "runs"}:
        figures = {**figures, "runs": {**old["runs"], **figures["runs"]}}
    data[name] = figures
    path.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    print(f"{name}: {json.dumps(figures, sort_keys=True)}")


def _per_link(args: argparse.Namespace, app: str, nss: Path, stem: str, spread: int | None) -> dict[str, Any]:
    runs: dict[str, Any] = {}
    for seed in args.seeds:
        result, parsed = real.run_real_parsed(args.real, app, nss, args.seconds, seed, spread)
        real.write_links_csv(result, args.out / f"{stem}-seed{seed}.csv")
        runs[str(seed)] = {
            "sends": result.sends,
            "receptions": result.receptions,
            "unmatched": parsed.unmatched,
            "cpu_s": round(result.cpu_s, 2),
            "sim_s": result.sim_s,
            "last_boot_s": max(parsed.boots.values()) / real.TICKS_PER_S,
            "airtime_s": {str(k): v for k, v in result.airtime_s.items()},
        }
    return {"nss": nss.name, "app": app, "seconds": args.seconds, "boot_spread": spread, "runs": runs}


STAR_BERS = (0.05, 0.1, 0.2, 0.3)
"""The star's BER groups: senders 1-24, 25-49, 50-74, 75-99."""


def star_links() -> dict[tuple[int, int], float]:
    """The star of the ``star`` experiment: sender s -> mote 0 at the BER of its group, nothing else."""
    return {(s, 0): STAR_BERS[min(3, s // 25)] for s in range(1, 100)}


def _run_probe(real_dir: Path, links: dict[tuple[int, int], float], motes: int, seconds: int,
               seed: int) -> tuple[list[str], float]:
    """LinkProbe (-b=0) on ``links`` (written to a temporary .nss file) with DBG=usr1: its lines and CPU seconds."""
    exe = real.app_executable(real_dir, real.PROBE_APP)
    with tempfile.TemporaryDirectory(prefix="tossim1-probe-") as tmp:
        workdir = Path(tmp)
        nss = workdir / "links.nss"
        nss.write_text("".join(f"{i}:{j}:{ber}\n" for (i, j), ber in links.items()), encoding="ascii")
        output = workdir / "stdout.txt"
        cpu_s = real._execute(
            exe, [f"-t={seconds}", "-b=0", f"-seed={seed}", f"-rf={nss}", str(motes)], "usr1", workdir, output, 3600.0
        )
        return output.read_text(encoding="ascii", errors="replace").splitlines(), cpu_s


@dataclass(frozen=True)
class _Frames:
    """Per frame sent in the window, (sender, TXSTART tick): who detected its start symbol (RXSTART, with the tick
    after TXSTART) and who received it (RECV), attributed to the last frame begun before the line."""

    frames: list[tuple[int, int]]
    detected: dict[tuple[int, int, int], int]
    received: set[tuple[int, int, int]]
    unmatched: int


def _frames(lines: list[str], seconds: int) -> _Frames:
    parsed = real.parse_output(lines, seconds)
    start = max(parsed.boots.values()) + round(real.MARGIN_S * real.TICKS_PER_S)
    end = round((seconds - real.MARGIN_S) * real.TICKS_PER_S)
    current: tuple[int, int] | None = None  # (sender, tick of its TXSTART)
    frames: list[tuple[int, int]] = []
    detected: dict[tuple[int, int, int], int] = {}
    received: set[tuple[int, int, int]] = set()
    for line in lines:
        match = _PROBE.match(line)
        if match is None:
            continue
        mote, kind = int(match.group(1)), match.group(2)
        tick = int(match.group(3).rsplit("t=", 1)[1])
        if kind == "TXSTART":
            current = (mote, tick)
            if start < tick < end:
                frames.append(current)
        elif current is not None and start < current[1] < end:
            if kind == "RXSTART":
                detected[(current[0], current[1], mote)] = tick - current[1]
            elif kind == "RECV":
                received.add((current[0], current[1], mote))
    return _Frames(frames, detected, received, parsed.unmatched)


def acquisition(real_dir: Path, motes: int, seconds: int) -> dict[str, Any]:
    """LinkProbe on a BER-0 clique: per (frame, receiver) whether a start symbol was detected and the frame received."""
    lines, cpu_s = _run_probe(real_dir, {(i, j): 0.0 for i in range(motes) for j in range(motes) if i != j},
                              motes, seconds, 1)
    seen = _frames(lines, seconds)
    pairs = len(seen.frames) * (motes - 1)
    by_offset: dict[str, list[int]] = {}  # detection offset (ticks after TXSTART) -> [detected, received]
    for key, offset in sorted(seen.detected.items(), key=lambda item: item[1]):
        counts = by_offset.setdefault(str(offset), [0, 0])
        counts[0] += 1
        counts[1] += key in seen.received
    return {
        "detected_by_offset_ticks": by_offset,
        "motes": motes,
        "seconds": seconds,
        "frames": len(seen.frames),
        "frame_receiver_pairs": pairs,
        "start_symbol_missed": pairs - len(seen.detected),
        "detected_not_received": len(set(seen.detected) - seen.received),
        "received": len(seen.received),
        "loss_rate": round(1 - len(seen.received) / pairs, 5),
        "unmatched": seen.unmatched,
        "cpu_s": round(cpu_s, 2),
    }


OVERLAY_CLASSES = {"0.1": range(10, 70), "0.0": range(70, 85), "0.04": range(85, 100)}
"""The overlay experiment's receivers of senders 0-9, by the BER they hear those senders at."""


def overlay_links() -> dict[tuple[int, int], float]:
    """The topology of the ``overlay`` experiment (module docstring)."""
    links = {(s, r): float(ber) for s in range(10) for ber, receivers in OVERLAY_CLASSES.items() for r in receivers}
    links.update({(e, r): 0.03 for e in OVERLAY_CLASSES["0.1"] for r in range(70, 100)})
    return links


def overlay(real_dir: Path, seconds: int, seed: int) -> dict[str, Any]:
    """LinkProbe on :func:`overlay_links`: per receiver class, frames of senders 0-9 sent to it and received."""
    lines, cpu_s = _run_probe(real_dir, overlay_links(), 100, seconds, seed)
    parsed = real.parse_output(lines, seconds)
    classes = {ber: [sum(parsed.sent.get(s, 0) for s in range(10) for _ in receivers),
                     sum(parsed.received.get((s, r), 0) for s in range(10) for r in receivers)]
               for ber, receivers in OVERLAY_CLASSES.items()}
    return {"seconds": seconds, "seed": seed, "by_ber": classes, "columns": ["sent", "received"],
            "unmatched": parsed.unmatched, "cpu_s": round(cpu_s, 2)}


def star(real_dir: Path, seconds: int, seed: int) -> dict[str, Any]:
    """LinkProbe on :func:`star_links`: per BER group, frames to mote 0, start symbols it detected, frames it got."""
    links = star_links()
    lines, cpu_s = _run_probe(real_dir, links, 100, seconds, seed)
    seen = _frames(lines, seconds)
    groups: dict[str, list[int]] = {str(ber): [0, 0, 0] for ber in STAR_BERS}
    for sender, tick in seen.frames:
        if (sender, 0) not in links:
            continue  # mote 0's own frames reach nobody
        counts = groups[str(links[(sender, 0)])]
        counts[0] += 1
        counts[1] += (sender, tick, 0) in seen.detected
        counts[2] += (sender, tick, 0) in seen.received
    return {"seconds": seconds, "seed": seed, "by_ber": groups, "columns": ["frames", "start_symbols", "received"],
            "unmatched": seen.unmatched, "cpu_s": round(cpu_s, 2)}


def _grid_distance(src: int, dst: int, grid_y: int, spacing: float = 10.0) -> float:
    """Feet between two LossyBuilder grid motes (id = i*gridY + j at x = 10 + i*s, y = 10 + j*s)."""
    return math.hypot((src // grid_y - dst // grid_y) * spacing, (src % grid_y - dst % grid_y) * spacing)


def _formula_prr(ber: float, length: int) -> float:
    """EmpiricalModel's packet success formula (its comment) for a frame of ``length + 7`` coded bytes."""
    good = 1.0 - ber
    return good**9 * (good**8 + 8 * ber * good**12) ** (length + 7)


def summary(out: Path, stem: str, nss: Path, grid_y: int, length: int = real.CNT_PAYLOAD) -> None:
    """Print the per-distance table, run-to-run spread and BER-0 loss of the recorded ``stem-seedN.csv`` files."""
    links = real.read_nss(nss).links
    runs: list[dict[tuple[int, int], tuple[int, int]]] = []
    for path in sorted(out.glob(f"{stem}-seed*.csv")):
        with path.open(encoding="ascii") as handle:
            runs.append({(int(r["src"]), int(r["dst"])): (int(r["sent"]), int(r["received"]))
                         for r in csv.DictReader(handle)})
    if not runs:
        raise real.RealTossimError(f"no recorded {stem}-seedN.csv in {out}")
    by_distance: dict[float, list[tuple[int, int]]] = {}
    for run in runs:
        for pair, pair_counts in run.items():
            by_distance.setdefault(round(_grid_distance(*pair, grid_y), 1), []).append(pair_counts)
    print(f"{stem}: {len(runs)} runs on {nss.name}")
    print(" dist  links    sent    recv     PRR  formula")
    for distance, counts in sorted(by_distance.items()):
        pairs = [p for p in links if round(_grid_distance(*p, grid_y), 1) == distance]
        formula = sum(_formula_prr(links[p], length) for p in pairs) / len(pairs)
        sent, received = sum(c[0] for c in counts), sum(c[1] for c in counts)
        print(f"{distance:5.1f} {len(pairs):6d} {sent:7d} {received:7d} {received / max(1, sent):7.4f} {formula:8.4f}")
    spread = [abs(a[p][1] / a[p][0] - b[p][1] / b[p][0]) for a, b in itertools.combinations(runs, 2)
              for p in a if a[p][0] and b[p][0]]
    if spread:
        print(f"run-to-run spread: mean |PRR_a - PRR_b| = {sum(spread) / len(spread):.4f} over {len(spread)} pairs")
    zero = [p for p, ber in links.items() if ber == 0.0]
    sent = sum(run[p][0] for run in runs for p in zero)
    received = sum(run[p][1] for run in runs for p in zero)
    print(f"BER-0 links: {len(zero)}, {sent} frames, {received} received, loss {1 - received / max(1, sent):.4f}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--real", type=Path, help="folder holding the built apps (every experiment but summary)")
    parser.add_argument("--out", type=Path, default=DATA)
    sub = parser.add_subparsers(dest="experiment", required=True)
    for name, seconds in (("linkprobe", 300), ("cnt", 60)):
        command = sub.add_parser(name)
        command.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
        command.add_argument("--seconds", type=int, default=seconds)
        command.add_argument("--grid", type=int, choices=(5, 10), default=5 if name == "linkprobe" else 10,
                             help="grid5x5 or grid10x10")
        if name == "linkprobe":
            command.add_argument("--length", type=int, default=4, help="payload bytes (a LinkProbe-L<n> build)")
    command = sub.add_parser("acquisition")
    command.add_argument("--motes", type=int, default=10)
    command.add_argument("--seconds", type=int, default=600)
    command = sub.add_parser("star")
    command.add_argument("--seconds", type=int, default=60)
    command.add_argument("--seed", type=int, default=3)
    command = sub.add_parser("overlay")
    command.add_argument("--seconds", type=int, default=60)
    command.add_argument("--seed", type=int, default=4)
    command = sub.add_parser("cpu")
    command.add_argument("--seconds", type=int, default=30)
    command.add_argument("--seed", type=int, default=1)
    sub.add_parser("airtime")
    sub.add_parser("summary")
    args = parser.parse_args(argv)
    if args.real is None and args.experiment != "summary":
        parser.error(f"--real is required for {args.experiment}")
    try:
        match args.experiment:
            case "linkprobe":
                grid, key = (GRID5, "linkprobe") if args.grid == 5 else (GRID10, "linkprobe10")
                stem = f"linkprobe-grid{args.grid}x{args.grid}"
                app = real.PROBE_APP
                if args.length != 4:
                    app, key, stem = f"LinkProbe-L{args.length}", f"{key}_L{args.length}", f"{stem}-L{args.length}"
                _merge(args.out, key, _per_link(args, app, grid, stem, 0))
            case "cnt":
                grid, key = (GRID10, "cnt") if args.grid == 10 else (GRID5, "cnt5")
                _merge(args.out, key, _per_link(args, real.CNT_APP, grid, f"cnt-grid{args.grid}x{args.grid}", None))
            case "acquisition":
                _merge(args.out, "acquisition", acquisition(args.real, args.motes, args.seconds))
            case "star":
                _merge(args.out, "acquisition_star", star(args.real, args.seconds, args.seed))
            case "overlay":
                _merge(args.out, "overlay", overlay(args.real, args.seconds, args.seed))
            case "cpu":
                figures: dict[str, Any] = {}
                for nss, motes in ((GRID10, 100), (GRID20, 400)):
                    cpu_s = real.time_real(args.real, nss, args.seconds, args.seed, None)
                    figures[str(motes)] = {"nss": nss.name, "seconds": args.seconds, "cpu_s": round(cpu_s, 2),
                                           "cpu_per_sim_s": round(cpu_s / args.seconds, 3)}
                _merge(args.out, f"cpu_{args.seconds}s", figures)
            case "airtime":
                airtimes: dict[str, Any] = {}
                for name in real._probe_builds(args.real):
                    for length, air_s in real.measure_airtime(real.app_executable(args.real, name)).items():
                        airtimes[str(length)] = air_s
                _merge(args.out, "airtime_s", airtimes)
            case "summary":
                summary(args.out, "linkprobe-grid5x5", GRID5, 5)
                if any(args.out.glob("linkprobe-grid10x10-seed*.csv")):
                    summary(args.out, "linkprobe-grid10x10", GRID10, 10)
                if any(args.out.glob("linkprobe-grid5x5-L29-seed*.csv")):
                    summary(args.out, "linkprobe-grid5x5-L29", GRID5, 5, length=29)
                summary(args.out, "cnt-grid10x10", GRID10, 10)
                if any(args.out.glob("cnt-grid5x5-seed*.csv")):
                    summary(args.out, "cnt-grid5x5", GRID5, 5)
            case other:
                raise AssertionError(other)
    except MotesimError as error:
        print(f"tossim1_reference: {error}", file=sys.stderr)
        return error.exit_status
    return 0


if __name__ == "__main__":
    sys.exit(main())
