"""Delivery of isolated frames over BER-0 links under load, real TOSSIM 1.x against motesim (docs/radio.md, L25).

    DBG=usr1 unshare -n $WORK/apps/CntToLedsAndRfmTx/build/pc/main.exe -t=60 -b=10 -seed=1 \\
        -rf=tests/data/tossim1/grid5x5-10ft-seed1.nss 25 > real-seed1.txt
    python benchmarks/tossim1_isolated.py --real real-seed1.txt --motesim 1 2

A frame is *isolated* when no other frame starts within its air time plus 2 ms on either side (nothing else but
acks and zero acks can be on the air during it); counted from 12 s to 58 s of a 60-s CntToLedsAndRfm run on
``grid5x5-10ft-seed1.nss``. For every isolated frame and every receiver over a BER-0 link the script prints the
share that received it. The real side reads the ``CL TXSTART`` and ``CL RECV`` lines of ``CntToLedsAndRfmTx``
(``benchmarks/tossim1/``), the motesim side the bus's ``radio.tx`` and ``radio.rx`` records; without bit errors
on the link and with no other frame about, a loss there comes from the receiver's own state (deaf, reading on, or
hit by another receiver's zero ack).
"""

from __future__ import annotations

import argparse
import bisect
import os
import re
import sys
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_tossim1 as compare  # noqa: E402
import tossim1_heldout as heldout  # noqa: E402

from motesim.events import PacketReception, PacketSent  # noqa: E402
from motesim.kernel.clock import TICKS_PER_SECOND  # noqa: E402

TOSSIM_HZ = 4_000_000
AIR = 37_650  # a 4-byte payload's frame, in TOSSIM ticks (9.4125 ms)
GUARD = 8_000  # 2 ms
WINDOW = (12 * TOSSIM_HZ, 58 * TOSSIM_HZ)
_LINE = re.compile(r"^(\d+): CL (TXSTART|RECV) (?:src=(\d+) .*)?t=(\d+)")
Frames = list[tuple[int, int, int]]  # start (TOSSIM ticks), sender, frame id
Got = set[tuple[int, int]]  # (frame id, receiver)


def real_side(path: Path) -> tuple[Frames, Got]:
    """Frames and receptions of one real run: a reception belongs to its sender's last frame start before it."""
    frames: Frames = []
    starts: dict[int, list[tuple[int, int]]] = defaultdict(list)
    receptions = []
    with open(path, encoding="ascii", errors="replace") as handle:
        for line in handle:
            match = _LINE.match(line)
            if match is None:
                continue
            mote, kind, time = int(match.group(1)), match.group(2), int(match.group(4))
            if kind == "TXSTART":
                starts[mote].append((time, len(frames)))
                frames.append((time, mote, len(frames)))
            else:
                receptions.append((int(match.group(3)), mote, time))
    got: Got = set()
    for src, dst, time in receptions:
        k = bisect.bisect_right(starts[src], (time, len(frames))) - 1
        if k >= 0 and time - starts[src][k][0] <= AIR + 40_000:
            got.add((starts[src][k][1], dst))
    return frames, got


def motesim_side(seed: int) -> tuple[Frames, Got]:
    """Frames and intact receptions of one motesim run of the same configuration."""
    frames: Frames = []
    got: Got = set()

    def on_tx(record: PacketSent) -> None:
        if record.am_type == compare.AM_INTMSG:
            frames.append((record.time * TOSSIM_HZ // TICKS_PER_SECOND, record.mote, record.seq))

    def on_rx(record: PacketReception) -> None:
        if record.outcome == "ok" and not record.bit_errors:
            got.add((record.seq, record.mote))

    config = heldout.config_named("L25")
    compare.run_motesim(heldout.topology(config), config.app, config.seconds, seed,
                        listeners={"radio.tx": on_tx, "radio.rx": on_rx})
    return frames, got


def isolated_delivery(frames: Frames, got: Got, ber: dict[tuple[int, int], float]) -> tuple[int, int, int]:
    """(isolated frames, BER-0 frame-receiver pairs among them, of those received)."""
    frames = sorted(frames)
    times = [start for start, _, _ in frames]
    receivers = sorted({dst for _, dst in ber})
    isolated = pairs = received = 0
    for start, sender, frame in frames:
        if not WINDOW[0] <= start < WINDOW[1]:
            continue
        others = bisect.bisect_right(times, start + AIR + GUARD) - bisect.bisect_left(times, start - AIR - GUARD) - 1
        if others:
            continue
        isolated += 1
        for receiver in receivers:
            if receiver != sender and ber.get((sender, receiver), 1.0) == 0.0:
                pairs += 1
                received += (frame, receiver) in got
    return isolated, pairs, received


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--real", type=Path, nargs="*", default=[], help="DBG=usr1 outputs of CntToLedsAndRfmTx")
    parser.add_argument("--motesim", type=int, nargs="*", default=[], help="motesim seeds")
    args = parser.parse_args(argv)
    ber = heldout.topology(heldout.config_named("L25")).ber
    runs = [(f"real {path.name}", real_side(path)) for path in args.real]
    runs += [(f"motesim seed {seed}", motesim_side(seed)) for seed in args.motesim]
    for name, (frames, got) in runs:
        isolated, pairs, received = isolated_delivery(frames, got, ber)
        print(f"{name:24s} frames {len(frames):5d}  isolated {isolated:5d}  BER-0 pairs {pairs:5d}  "
              f"received {received / pairs:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
