"""Pool l100_classify.py outputs over seeds and print real vs motesim side by side (docs/radio.md, "Overlaps under load").

    python benchmarks/l100_pool.py PREFIX_REAL PREFIX_MOTESIM [FILTER]    # e.g. /tmp/l100/cls-real /tmp/l100/cls-ms lossy:
"""
import glob
import sys
from collections import defaultdict


def pool(prefix: str) -> tuple[dict[str, list[int]], int]:
    table: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    files = sorted(glob.glob(prefix + "*.txt"))
    for path in files:
        for line in open(path):
            if line.startswith("=="):
                continue
            parts = line.split()
            key, n, g = parts[0], int(parts[1]), int(parts[3])
            table[key][0] += n
            table[key][1] += g
    return table, len(files)


def main() -> None:
    real, nr = pool(sys.argv[1])
    mine, nm = pool(sys.argv[2])
    want = sys.argv[3] if len(sys.argv) > 3 else ""
    skip = sys.argv[4].split(",") if len(sys.argv) > 4 else []
    print(f"real: {nr} runs, motesim: {nm} runs; per run: pairs, share of all pairs, received, PRR")
    print(f"{'class':44s} {'real n':>8s} {'share':>7s} {'got':>6s} {'PRR':>7s} | {'ms n':>8s} {'share':>7s} {'got':>6s} {'PRR':>7s}")
    ar, am = real["all"][0], mine["all"][0]
    for key in sorted(set(real) | set(mine)):
        if not key.startswith(want) or any(s in key for s in skip):
            continue
        a, b = real.get(key, [0, 0]), mine.get(key, [0, 0])
        print(f"{key:44s} {a[0] / nr:8.1f} {a[0] / ar:7.4f} {a[1] / nr:6.1f} {a[1] / max(1, a[0]):7.4f} | "
              f"{b[0] / nm:8.1f} {b[0] / am:7.4f} {b[1] / nm:6.1f} {b[1] / max(1, b[0]):7.4f}")


if __name__ == "__main__":
    main()
