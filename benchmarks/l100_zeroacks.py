"""Zero acks per run by their delay after the start of the frame the acker was last hearing: the real TOSSIM 1.x
(an instrumented run's output) against motesim (docs/radio.md, "Overlaps under load").

    python benchmarks/l100_zeroacks.py real /tmp/l100/real1/out.txt
    python benchmarks/l100_zeroacks.py motesim 1
"""
import bisect
import sys
from collections import Counter, defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import l100_classify as c  # noqa: E402


def histogram(run: c.Run, links: dict) -> Counter:
    heard_by = defaultdict(list)
    for (a, b) in links:
        heard_by[b].append(a)
    starts = defaultdict(list)
    for s, t0, _ in run.frames:
        starts[s].append(t0)
    out = Counter()
    for m, t0, t1, zero in run.acks:
        if not zero or not 10.5 <= t0 < 59.5:
            continue
        latest = -1.0
        for u in heard_by[m]:
            k = bisect.bisect_right(starts[u], t0 - 0.0025) - 1
            if k >= 0:
                latest = max(latest, starts[u][k])
        out[min(int((t0 - latest) * 1000), 30) if latest > 0 else -1] += 1
    return out


def main() -> None:
    links = c.links_of()
    for s in range(100):
        c.receivers_at_sender.setdefault(s, [])
    if sys.argv[1] == "real":
        run, _ = c.parse_real(Path(sys.argv[2]))
    else:
        run = c.run_motesim(int(sys.argv[2]), 40.0)
    h = histogram(run, links)
    print(sys.argv[1], sys.argv[2], "zero acks", sum(h.values()))
    print(" ms after the latest audible frame start:", " ".join(f"{k}:{v}" for k, v in sorted(h.items())))


if __name__ == "__main__":
    main()
