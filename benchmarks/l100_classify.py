"""Classify every loaded (CntToLedsAndRfm, 10 x 10 grid) frame-receiver pair at one distance, in the real TOSSIM 1.x
and in motesim, by what happened around the frame at that receiver (docs/radio.md, "Overlaps under load").

    python benchmarks/l100_classify.py real OUT.txt [--dist 40]        # an instrumented real run's output
    python benchmarks/l100_classify.py motesim SEED [--dist 40]         # a motesim run (60 s, the L100 setup)

The real side is ``$WORK/apps-l100/CntInstr`` (``benchmarks/tossim1/instr/build_instr.sh``) (CntToLedsAndRfmTx with local copies of SpiByteFifoC,
MicaHighSpeedRadioM and ChannelMonC printing, on DBG_USR2, every on-air interval ``I X1``/``I X0``, every preamble
match ``I PRE`` and search timeout ``I PREX``, every channel-monitor restart ``I CMS``, every CRC decision ``I CRC``
and every end of an ack slot ``I RXD``), run with ``DBG=usr1,usr2 ... -t=60 -seed=N -rf=grid10x10-10ft-seed1.nss
100``. Its per-link counts are those of the unmodified app (the prints draw no random numbers).

Common classes (from on-air intervals and receptions only, the same rule on both sides), per data frame f of
sender s on the air in the window and receiver r at the chosen distance:

* ``rx-tx``: r itself had a data frame on the air overlapping f;
* ``rx-ack``: r sent an ack (0x55 or zero ack) overlapping f;
* ``ovl-before``: another data frame audible at r (an .nss link to r) started before f and overlaps it;
* ``ovl-after``: one started during f (none before);
* ``ack-ovl``: only an audible 0x55 ack of another mote overlaps f;
* ``zack-ovl``: only an audible zero ack (of a mote that failed a CRC) overlaps f;
* ``clean``: nothing of the above.
"""

from __future__ import annotations

import argparse
import bisect
import re
import sys
from collections import defaultdict
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
NSS = HERE.parent / "tests" / "data" / "tossim1" / "grid10x10-10ft-seed1.nss"
TICK = 1 / 4_000_000
MARGIN = 0.5
BIT = 100 * TICK
REGIONS = (("head", 0, 24), ("pre", 24, 96), ("body", 96, 360), ("tail", 360, 377))
"""A 4-byte frame's bits: the first 3 start bytes (before the samples ChannelMonC's preamble test reads), the
rest of the 12 start bytes, the 33 coded bytes, the strength pulse (and the last bit's extra half)."""
READ_END = 0.0006
"""Overlap counts over [start, end - 0.6 ms]: the receivers' own acks of a frame start 831 ticks before its last
bit (TOSSIM 1.x), over the strength pulse."""
SECONDS = 60


def links_of(nss: Path = NSS) -> dict[tuple[int, int], float]:
    links = {}
    for word in nss.read_text().split():
        a, b, ber = word.split(":")
        if a != b:
            links[(int(a), int(b))] = float(ber)
    return links


def distance(a: int, b: int) -> float:
    return round(((a // 10 - b // 10) ** 2 + (a % 10 - b % 10) ** 2) ** 0.5 * 10, 1)


class Run:
    """frames: (sender, start, end) in seconds; acks: (sender, start, end, zero); got: {(frame index, receiver)};
    state: optional {(frame index, receiver): receiver-state label}; fate: optional {(frame index, receiver): label}."""

    def __init__(self) -> None:
        self.frames: list[tuple[int, float, float]] = []
        self.acks: list[tuple[int, float, float, bool]] = []
        self.got: set[tuple[int, int]] = set()
        self.window = (0.0, float(SECONDS))
        self.state: dict[tuple[int, int], str] = {}
        self.fate: dict[tuple[int, int], str] = {}
        self.ack_ssd: list[float] = []
        """Real side, per ack: when its sender last detected a start symbol (the frame it acks or zero-acks)."""
        self.early_acks = False
        """True where early finishers' zero acks are among ``acks`` (the real side)."""


_ILINE = re.compile(r"^(\d+): (?:I|CL) (\w+)(.*)$")


def parse_real(path: Path) -> tuple[Run, dict[int, list[tuple[float, str, dict[str, str]]]]]:
    run = Run()
    boots: dict[int, float] = {}
    open_tx: dict[int, float] = {}
    last_crc: dict[int, bool] = {}
    events: dict[int, list[tuple[float, str, dict[str, str]]]] = defaultdict(list)
    last_frame: dict[int, int] = {}
    last_ssd: dict[int, float] = {}
    recvs: list[tuple[int, int]] = []
    with path.open() as handle:
        for line in handle:
            m = _ILINE.match(line)
            if m is None:
                continue
            mote = int(m.group(1))
            kind = m.group(2)
            fields = dict(item.split("=") for item in m.group(3).split())
            t = int(fields["t"]) * TICK
            if kind == "BOOT":
                boots[mote] = t
            elif kind == "X1":
                open_tx[mote] = t
            elif kind == "X0":
                t0 = open_tx.pop(mote)
                if t - t0 > 0.005:
                    last_frame[mote] = len(run.frames)
                    run.frames.append((mote, t0, t))
                else:
                    run.acks.append((mote, t0, t, not last_crc.get(mote, False)))
                    run.ack_ssd.append(last_ssd.get(mote, -1.0))
            elif kind == "RXSTART":
                last_ssd[mote] = t
            elif kind == "CRC":
                last_crc[mote] = fields["ok"] == "1"
            elif kind == "RECV":
                src = int(fields["src"])
                # the sender's frame on the air now (its X0 comes after the receivers' CRC) or its latest one
                index = (len(run.frames) if src in open_tx else last_frame.get(src, -1) + 1) - 1
                if src in open_tx:
                    index = -1 - src  # resolved at the sender's X0 below
                recvs.append((index, mote))
            if kind in ("PRE", "PREX", "CMS", "RXSTART", "CRC", "RXD", "X1", "X0", "TXSTART", "MD"):
                events[mote].append((t, kind, fields))
    # resolve receptions of frames still on the air when the receiver printed RECV: that sender's next frame
    starts: dict[int, list[tuple[float, int]]] = defaultdict(list)
    for i, (s, t0, _) in enumerate(run.frames):
        starts[s].append((t0, i))
    fixed = set()
    for index, mote in recvs:
        if index < -0.5 and index <= -1:
            src = -1 - index
            # the last frame of src: RECV came during its ack wait, i.e. the latest frame started before now
            index = starts[src][-1][1] if starts[src] else -1
        fixed.add((index, mote))
    run.got = fixed
    run.window = (10.0 + MARGIN, SECONDS - MARGIN)  # the same window on both sides
    return run, events


def real_receptions_fix(run: Run, path: Path) -> None:
    """Attribute each RECV to the sender's frame whose interval holds it or most recently ended before it."""
    starts: dict[int, list[float]] = defaultdict(list)
    idx: dict[int, list[int]] = defaultdict(list)
    for i, (s, t0, _) in enumerate(run.frames):
        starts[s].append(t0)
        idx[s].append(i)
    got = set()
    with path.open() as handle:
        for line in handle:
            if " CL RECV " not in line:
                continue
            m = _ILINE.match(line)
            assert m is not None
            fields = dict(item.split("=") for item in m.group(3).split())
            t = int(fields["t"]) * TICK
            src = int(fields["src"])
            k = bisect.bisect_right(starts[src], t) - 1
            if k >= 0:
                got.add((idx[src][k], int(m.group(1))))
    run.got = got


def real_states(run: Run, events: dict[int, list[tuple[float, str, dict[str, str]]]], pairs: set[int]) -> None:
    """Per (frame, receiver at the distance): the receiver's channel-monitor state at the frame's first bit and
    what it did with the frame (start symbol at the right time or not)."""
    times = {m: [e[0] for e in ev] for m, ev in events.items()}
    lo, hi = run.window
    for i, (s, t0, t1) in enumerate(run.frames):
        if not lo <= t0 < hi:
            continue
        for r in pairs_of(s, pairs):
            ev = events.get(r, [])
            k = bisect.bisect_right(times.get(r, []), t0) - 1
            state = "boot"
            j = k
            while j >= 0:
                kind = ev[j][1]
                if kind in ("CMS", "PREX"):
                    state = "idle"
                elif kind == "PRE":
                    state = "search"
                elif kind == "RXSTART":
                    state = "reading"
                elif kind == "CRC":
                    state = "ackslot"
                elif kind == "RXD":
                    state = "rxdone"
                elif kind == "X1":
                    state = "tx"
                else:  # X0, MD, TXSTART: not a state change of the receive path
                    j -= 1
                    continue
                break
            # MD just before while idle: macDelay set CM_search[0] = 0xff
            md = any(ev[q][1] == "MD" and t0 - ev[q][0] < 0.0015 for q in range(max(0, k - 3), k + 1))
            if state == "idle" and md:
                state = "idle-md"
            run.state[(i, r)] = state
            # fate: the first RXSTART at r in [t0, t1]
            fate = "no-ssd"
            q = k + 1
            while q < len(ev) and ev[q][0] <= t1:
                if ev[q][1] == "RXSTART":
                    off = (ev[q][0] - t0) / TICK
                    fate = "ssd-right" if 8000 <= off <= 9000 else ("ssd-early" if off < 8000 else "ssd-late")
                    # its CRC result
                    for q2 in range(q + 1, min(len(ev), q + 40)):
                        if ev[q2][1] == "CRC":
                            fate += "/crc-ok" if ev[q2][2]["ok"] == "1" else "/crc-bad"
                            break
                    break
                q += 1
            run.fate[(i, r)] = fate


_PAIRS: dict[tuple[int, float], list[int]] = {}
span_log: list[tuple[int, int, str, str, int, int, bool]] = []
"""Every interfering span at a lossy-link receiver: frame, receiver, D(ata)/A(ck)/Z(ero ack), its link's BER
('n': 0.5), first and last bit of f it covers, f received there."""


def pairs_of(s: int, receivers_at: set[int]) -> list[int]:
    return [r for r in receivers_at_sender[s]]


receivers_at_sender: dict[int, list[int]] = {}


def real_signals(path: Path) -> tuple[dict[tuple[int, int], float], Run, dict[int, list[tuple[float, str, dict[str, str]]]],
                                     dict[int, list[int]], dict[int, list[tuple[float, float, str]]]]:
    """An instrumented real run's output, read for the lock scripts: the links, the run and its events, the senders
    each receiver hears, and every signal's interval by sender (data "D", ack "A", zero ack "Z"), sorted."""
    links = links_of()
    for s in range(100):
        receivers_at_sender.setdefault(s, [])
    run, events = parse_real(path)
    heard_by: dict[int, list[int]] = defaultdict(list)
    for (a, b) in links:
        heard_by[b].append(a)
    spans: dict[int, list[tuple[float, float, str]]] = defaultdict(list)
    for s, t0, t1 in run.frames:
        spans[s].append((t0, t1, "D"))
    for s, t0, t1, zero in run.acks:
        spans[s].append((t0, t1, "Z" if zero else "A"))
    for s in spans:
        spans[s].sort()
    return links, run, events, heard_by, spans


def ongoing_at(r: int, t0: float, sender: int, links: dict[tuple[int, int], float], heard_by: dict[int, list[int]],
               spans: dict[int, list[tuple[float, float, str]]]) -> list[tuple[float, str, int]]:
    """The signals on the air at receiver ``r`` at time ``t0`` from senders other than ``sender`` (end, kind,
    sender); zero acks count over noise links only (a few 1s elsewhere), as in motesim's medium."""
    found = []
    for v in heard_by[r]:
        if v == sender:
            continue
        lst = spans[v]
        k = bisect.bisect_right(lst, (t0, 1e9, "~")) - 1
        for (u0, u1, what) in lst[max(0, k - 3):k + 1]:
            if u0 <= t0 < u1 and (what != "Z" or links[(v, r)] >= 0.5):
                found.append((u1, what, v))
    return found


def run_motesim(seed: int, dist: float) -> Run:
    """motesim's run of the L100 configuration for ``seed``, with every signal on the air, the receivers' state at
    each frame's start and each frame's fate recorded by wrapping the medium's methods (restored afterwards)."""
    import compare_tossim1 as compare
    from motesim.radio import medium as medium_module
    from motesim.radio.nss import read_nss
    from motesim.radio.outcomes import OUTCOMES

    run = Run()
    frames_by_seq: dict[int, int] = {}
    original_put = medium_module.Medium.put_on_air
    original_ack = medium_module.Medium.put_ack_on_air
    original_settle = medium_module.Medium._settle

    def put_on_air(self, sender, frame, air_time):  # type: ignore[no-untyped-def]
        now = self.kernel.now
        deaf = list(self.deaf_until)
        n_active = list(self.n_active)
        tx = original_put(self, sender, frame, air_time)
        s = self.radios[sender].mote.id
        index = len(run.frames)
        frames_by_seq[tx.seq] = index
        run.frames.append((s, tx.start / tps, tx.end / tps))
        for pos, r_idx in enumerate(tx.receiver_list):
            r = self.radios[r_idx].mote.id
            if r in receivers_at_sender.get(s, ()):
                if self.transmitting[r_idx] and r_idx != sender:
                    st = "tx"
                elif deaf[r_idx] > now:
                    st = "deaf"
                elif n_active[r_idx]:
                    st = "busy"
                else:
                    st = "idle"
                run.state[(index, r)] = st
        return tx

    def put_ack_on_air(self, sender, frame, air_time, listener, noise_only=False):  # type: ignore[no-untyped-def]
        tx = original_ack(self, sender, frame, air_time, listener, noise_only)
        run.acks.append((self.radios[sender].mote.id, tx.start / tps, tx.end / tps, bool(noise_only)))
        return tx

    def settle(self, tx):  # type: ignore[no-untyped-def]
        original_settle(self, tx)
        index = frames_by_seq.get(tx.seq)
        if index is None:
            return
        s = run.frames[index][0]
        for pos, r_idx in enumerate(tx.receiver_list):
            r = self.radios[r_idx].mote.id
            if r in receivers_at_sender.get(s, ()):
                run.fate[(index, r)] = OUTCOMES[tx.codes[pos]]
                if tx.codes[pos] == OUTCOMES.index("ok"):
                    run.got.add((index, r))

    from motesim.kernel.clock import TICKS_PER_SECOND as tps  # noqa: N811
    medium_module.Medium.put_on_air = put_on_air  # type: ignore[method-assign]
    medium_module.Medium.put_ack_on_air = put_ack_on_air  # type: ignore[method-assign]
    medium_module.Medium._settle = settle  # type: ignore[method-assign]
    try:
        topology = read_nss(NSS)
        compare.run_motesim(topology, "CntToLedsAndRfm", SECONDS, seed)
    finally:
        medium_module.Medium.put_on_air = original_put  # type: ignore[method-assign]
        medium_module.Medium.put_ack_on_air = original_ack  # type: ignore[method-assign]
        medium_module.Medium._settle = original_settle  # type: ignore[method-assign]
    run.window = (10.0 + MARGIN, SECONDS - MARGIN)  # motesim's harness boots every mote within the first 10 s
    return run


def classify(run: Run, links: dict[tuple[int, int], float], dist: float) -> dict[str, list[int]]:
    """{class: [pairs, received]} over the frames in the window and receivers at ``dist``."""
    by_sender_frames: dict[int, list[tuple[float, float]]] = defaultdict(list)
    for s, t0, t1 in run.frames:
        by_sender_frames[s].append((t0, t1))
    by_sender_acks: dict[int, list[tuple[float, float, bool]]] = defaultdict(list)
    for k, (s, t0, t1, zero) in enumerate(run.acks):
        by_sender_acks[s].append((t0, t1, zero, run.ack_ssd[k] if run.ack_ssd else -1.0))
    heard_by: dict[int, list[int]] = defaultdict(list)  # receiver -> senders it hears
    for (a, b) in links:
        heard_by[b].append(a)
    # sorted interval lists for quick overlap queries
    fs = {s: (sorted(v), [x[0] for x in sorted(v)]) for s, v in by_sender_frames.items()}
    acks = {s: (sorted(v), [x[0] for x in sorted(v)]) for s, v in by_sender_acks.items()}

    def overlaps(table, s, t0, t1):  # type: ignore[no-untyped-def]
        if s not in table:
            return []
        items, starts = table[s]
        k = bisect.bisect_left(starts, t1)
        out = []
        j = k - 1
        while j >= 0 and j > k - 4:
            it = items[j]
            if it[1] > t0:
                out.append(it)
            j -= 1
        return out

    counts: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    lo, hi = run.window
    for i, (s, t0, t1full) in enumerate(run.frames):
        if not lo <= t0 < hi:
            continue
        t1 = t1full - READ_END  # what matters is energy while the receiver reads, not over the strength pulse
        for r in receivers_at_sender[s]:
            own = [x for x in overlaps(fs, r, t0, t1)]
            if own:
                cls = "rx-tx"
            elif overlaps(acks, r, t0, t1):
                cls = "rx-ack"
            else:
                before = after = False
                a55 = z = False
                zsub = set()
                for u in heard_by[r]:
                    if u == s:
                        continue
                    for (u0, u1) in overlaps(fs, u, t0, t1):
                        if u0 <= t0:
                            before = True
                        else:
                            after = True
                    for (u0, u1, zero, _) in overlaps(acks, u, t0, t1):
                        if zero:
                            z = True
                            where = "pre" if u0 - t0 < 0.0024 else "body"
                            zsub.add(("zn" if links[(u, r)] >= 0.5 else "zl") + "-" + where)
                        else:
                            a55 = True
                cls = ("ovl-before" if before else "ovl-after" if after else "ack-ovl" if a55
                       else "zack-ovl" if z else "clean")
                if cls == "zack-ovl":
                    cls += "[" + ",".join(sorted(zsub)) + "]"  # the zero acks' links to r and where they start
            got = (i, r) in run.got
            link = "noise" if links[(s, r)] >= 0.5 else "lossy"
            regions = set()
            zl = False

            def early_finisher(ssd: float, u0: float) -> bool:
                # a co-receiver that detected f's start symbol at its right time and zero-acks before f ends: its
                # length byte read short (motesim models these inside the reception, mica_rx.early_finishers)
                return run.early_acks and 8000 * TICK <= ssd - t0 <= 9000 * TICK and u0 < t1full
            if cls != "rx-tx" and cls != "rx-ack":
                for u in heard_by[r]:
                    if u == s:
                        continue
                    spans = [(u0, u1, "D") for (u0, u1) in overlaps(fs, u, t0, t1full)]
                    spans += [(u0, u1, ("Z" if links[(u, r)] >= 0.5 else "z") if zero else "A")
                              for (u0, u1, zero, ssd) in overlaps(acks, u, t0, t1full)
                              if not (zero and early_finisher(ssd, u0))]
                    for (u0, u1, what) in spans:
                        a = max(u0, t0) - t0
                        b = min(u1, t1full) - t0
                        if b <= a:
                            continue
                        if what == "z":  # a zero ack over a lossy link: a few 1s (motesim leaves them out)
                            if a < 360 * BIT:
                                zl = True
                            continue
                        span_log.append((i, r, what, "n" if links[(u, r)] >= 0.5 else f"{links[(u, r)]:g}",
                                         round(a / BIT), round(b / BIT), (i, r) in run.got))
                        for name, lo_bit, hi_bit in REGIONS:
                            if a < hi_bit * BIT and b > lo_bit * BIT:
                                regions.add(name)
            rkey = "R:" + ("+".join(n for n, _, _ in REGIONS if n in regions) or "none") + ("+zl" if zl else "")
            if cls in ("rx-tx", "rx-ack"):
                rkey = "R:" + cls
            for key in (f"{link}:{rkey}", f"{link}:{rkey}|st={run.state.get((i, r), '-')}",
                        f"{link}:{rkey}|fate={run.fate.get((i, r), '-')}",
                        f"{link}:{rkey}|st={run.state.get((i, r), '-')}|fate={run.fate.get((i, r), '-')}"):
                counts[key][0] += 1
                counts[key][1] += got
            for key in (cls, "all", f"{link}:{cls}", f"{link}:all", f"{link}:{cls}|st={run.state.get((i, r), '-')}",
                        f"{link}:{cls}|fate={run.fate.get((i, r), '-')}", f"{cls}|st={run.state.get((i, r), '-')}", f"st={run.state.get((i, r), '-')}",
                        f"{cls}|fate={run.fate.get((i, r), '-')}"):
                counts[key][0] += 1
                counts[key][1] += got
    return counts


def report(counts: dict[str, list[int]], label: str) -> None:
    total = counts["all"][0]
    print(f"== {label}: {total} pairs, {counts['all'][1]} received (PRR {counts['all'][1] / max(1, total):.4f})")
    for key in sorted(counts):
        n, g = counts[key]
        print(f"{key:40s} {n:7d} {n / max(1, total):7.4f} {g:6d} {g / max(1, n):7.4f}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("side", choices=("real", "motesim"))
    parser.add_argument("what")
    parser.add_argument("--dist", type=float, default=40.0)
    parser.add_argument("--spans", help="write every interfering span at a lossy-link receiver here")
    args = parser.parse_args(argv)
    links = links_of()
    for (a, b) in links:
        if distance(a, b) == args.dist:
            receivers_at_sender.setdefault(a, []).append(b)
    for s in range(100):
        receivers_at_sender.setdefault(s, [])
    if args.side == "real":
        path = Path(args.what)
        run, events = parse_real(path)
        real_receptions_fix(run, path)
        real_states(run, events, set())
        run.early_acks = True
        label = f"real {path}"
    else:
        run = run_motesim(int(args.what), args.dist)
        label = f"motesim seed {args.what}"
    report(classify(run, links, args.dist), label + f" at {args.dist} ft")
    if args.spans:
        with open(args.spans, "w") as out:
            for row in span_log:
                if links[(run.frames[row[0]][0], row[1])] < 0.5:
                    print(*row, file=out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
