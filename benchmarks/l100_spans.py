"""Survival of overlapped 40-ft frames by what overlaps them, from l100_classify.py --spans files (docs/radio.md, "Overlaps under load").

    python benchmarks/l100_spans.py /tmp/l100/spans-real /tmp/l100/spans-ms
"""
import glob
import sys
from collections import defaultdict

TAIL = 360  # from this bit on: the strength pulse (harmless; the real's own acks start there)


def kind(spans: list[tuple[str, str, int, int]]) -> str:
    core = [x for x in spans if x[2] < TAIL]
    if not core:
        return "tail-only"
    if any(w == "D" and b > 24 for w, _, _, b in core):
        longest = max(min(b, TAIL) - a for w, _, a, b in core if w == "D")
        return "data>head" + (" (<=48 bits)" if longest <= 48 else "")
    if any(w == "D" for w, _, _, _ in core):
        return "data in head only" + ("" if all(w == "D" for w, *_ in core) else " (+acks)")
    first = min(a for _, _, a, _ in core)
    end = max(b for _, _, _, b in core)
    where = "head" if end <= 24 else "start bytes" if end <= 96 else "coded body"
    noise = "noise links" if all(ber == "n" for _, ber, _, _ in core) else "some lossy link"
    return f"acks only, up to the {where} ({noise})" + (" from bit 0" if first == 0 else "")


def table(prefix: str) -> tuple[dict[str, list[int]], int]:
    files = sorted(glob.glob(prefix + "*.txt"))
    pairs: dict[tuple[int, int, int], list] = defaultdict(list)
    got: dict[tuple[int, int, int], bool] = {}
    for n, path in enumerate(files):
        for line in open(path):
            i, r, what, ber, a, b, ok = line.split()
            key = (n, int(i), int(r))
            pairs[key].append((what, ber, int(a), int(b)))
            got[key] = ok == "True"
    out: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    for key, spans in pairs.items():
        k = kind(spans)
        out[k][0] += 1
        out[k][1] += got[key]
    return out, len(files)


def main() -> None:
    real, nr = table(sys.argv[1])
    mine, nm = table(sys.argv[2])
    print(f"{'overlap':58s} {'real n/run':>10s} {'got/run':>8s} {'PRR':>7s} | {'ms n/run':>9s} {'got/run':>8s} {'PRR':>7s}")
    for k in sorted(set(real) | set(mine)):
        a, b = real.get(k, [0, 0]), mine.get(k, [0, 0])
        print(f"{k:58s} {a[0] / nr:10.1f} {a[1] / nr:8.1f} {a[1] / max(1, a[0]):7.4f} | {b[0] / max(1, nm):9.1f} "
              f"{b[1] / max(1, nm):8.1f} {b[1] / max(1, b[0]):7.4f}")


if __name__ == "__main__":
    main()
