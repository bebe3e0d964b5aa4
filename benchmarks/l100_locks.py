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
    links = c.links_of()
    for s in range(100):
        c.receivers_at_sender.setdefault(s, [])
    run, events = c.parse_real(Path(sys.argv[1]))
    heard_by = defaultdict(list)
    for (a, b) in links:
        heard_by[b].append(a)
    starts = defaultdict(list)
    for i, (s, t0, _) in enumerate(run.frames):
        starts[s].append((t0, i))
    spans = defaultdict(list)  # receiver-independent: every signal interval by sender
    for s, t0, t1 in run.frames:
        spans[s].append((t0, t1, "D"))
    for s, t0, t1, zero in run.acks:
        spans[s].append((t0, t1, "Z" if zero else "A"))
    for s in spans:
        spans[s].sort()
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
            busy = False
            for v in heard_by[r]:
                if v == u:
                    continue
                lst = spans[v]
                k = bisect.bisect_right(lst, (t0, 1e9, "~")) - 1
                for (a, b, what) in lst[max(0, k - 3):k + 1]:
                    if a <= t0 < b and (what != "Z" or links[(v, r)] >= 0.5):
                        busy = True
                        break
                if busy:
                    break
            out[("right", "noise" if links[(u, r)] >= 0.5 else "lossy", "overlapped at its start" if busy
                 else "quiet start")] += 1
    total = sum(out.values())
    print(sys.argv[1], "start-symbol detections in the window:", total)
    for k, n in sorted(out.items()):
        print(f"  {' / '.join(k):50s} {n:7d}")


if __name__ == "__main__":
    main()
