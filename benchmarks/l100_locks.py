"""Every start-symbol detection (lock) of an instrumented real TOSSIM 1.x run, by the frame it belongs to
(docs/radio.md, "Overlaps under load"): the audible frame that began 8000-9000 ticks before it ("right": its start symbol at samples
42-43), its link's BER, whether another audible signal was on the air at the receiver when that frame began;
else "wrong" (no frame starts there: a lock at a wrong sample, on noise or on the OR of overlapping signals).

    python benchmarks/l100_locks.py /tmp/l100/real1/out.txt
"""
import bisect
import sys
from collections import Counter, defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import l100_classify as c  # noqa: E402


def main() -> None:
    links, run, events, heard_by, spans = c.real_signals(Path(sys.argv[1]))
    starts = defaultdict(list)
    for i, (s, t0, _) in enumerate(run.frames):
        starts[s].append((t0, i))
    out = Counter()
    for r, ev in events.items():
        for t, kind, fields in ev:
            if kind != "RXSTART" or not 10.5 <= t < 59.5:
                continue
            found = None
            for u in heard_by[r]:
                lst = starts[u]
                k = bisect.bisect_right(lst, (t - 8000 * c.TICK, 1 << 30)) - 1
                if k >= 0 and t - lst[k][0] <= 9000 * c.TICK:
                    found = (u, lst[k][0], lst[k][1])
            if found is None:
                out[("wrong", "-", "-")] += 1
                continue
            u, t0, i = found
            busy = bool(c.ongoing_at(r, t0, u, links, heard_by, spans))
            out[("right", "noise" if links[(u, r)] >= 0.5 else "lossy", "overlapped at its start" if busy
                 else "quiet start")] += 1
    total = sum(out.values())
    print(sys.argv[1], "start-symbol detections in the window:", total)
    for k, n in sorted(out.items()):
        print(f"  {' / '.join(k):50s} {n:7d}")


if __name__ == "__main__":
    main()
