"""Real TOSSIM 1.x: how often a receiver locks onto (detects at the right time the start symbol of) a frame that
begins while another audible signal is on the air there, by what that signal is and when it ends (docs/radio.md, "Overlaps under load").

    python benchmarks/l100_lockrate.py /tmp/l100/real1/out.txt
"""
import bisect
import sys
from collections import Counter, defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import l100_classify as c  # noqa: E402


def main() -> None:
    links, run, events, heard_by, spans = c.real_signals(Path(sys.argv[1]))
    ssd = {r: sorted(t for t, k, _ in ev if k == "RXSTART") for r, ev in events.items()}
    n = Counter()
    locked = Counter()
    for s, t0, t1 in run.frames:
        if not 10.5 <= t0 < 59.5:
            continue
        for r in receivers_of[s]:
            if links[(s, r)] >= 0.5:
                continue
            ongoing = [(u1, what, "n" if links[(v, r)] >= 0.5 else "L")
                       for u1, what, v in c.ongoing_at(r, t0, s, links, heard_by, spans)]
            if not ongoing or r == s:
                continue
            end = max(u1 for u1, _, _ in ongoing)
            bits = (end - t0) / c.BIT
            b = "<32" if bits < 32 else "32-48" if bits < 48 else "48-96" if bits < 96 else ">=96"
            kinds = "+".join(sorted({w + l for _, w, l in ongoing}))
            key = (b, kinds if len(kinds) <= 8 else "several")
            n[key] += 1
            lst = ssd.get(r, [])
            k = bisect.bisect_left(lst, t0 + 8000 * c.TICK)
            if k < len(lst) and lst[k] <= t0 + 9000 * c.TICK:
                locked[key] += 1
    print(sys.argv[1], "lossy-link frame-receiver pairs whose frame began over another signal")
    for key in sorted(n):
        print(f"  ends {key[0]:>6s} bits in, {key[1]:10s} {n[key]:7d} pairs, {locked[key]:6d} locked "
              f"({locked[key] / n[key]:.3f})")
    print("  all", sum(n.values()), sum(locked.values()))


receivers_of: dict[int, list[int]] = defaultdict(list)
for (a, b) in c.links_of():
    receivers_of[a].append(b)

if __name__ == "__main__":
    main()
