"""L100 and C100 on the development seeds only (motesim seeds 1-3 against the recorded real dev runs), per distance:
the check of a candidate change for the loaded 40-ft shortfall (docs/radio.md, "Overlaps under load").

    python benchmarks/l100_dev.py L100 [--seeds 1 2 3] [--real-seeds 1 2 3 11 12 13 14 15] [--out DIR]  # default real 1-3
    python benchmarks/l100_dev.py C100 [--seeds 1 2 3] [--out DIR]   # real dev seed 1 (linkprobe-grid10x10-seed1.csv)
    python benchmarks/l100_dev.py L25 [--seeds 1 2 3] [--out DIR]    # real dev seeds 1-5 (cnt-grid5x5-seedN.csv)
"""
import argparse
import os
import sys
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_tossim1 as compare  # noqa: E402
import tossim1_heldout as heldout  # noqa: E402

DEV = {"L100": ("CntToLedsAndRfm", "cnt-grid10x10", 60.0, (1, 2, 3)),
       "C100": ("LinkProbe", "linkprobe-grid10x10", 300.0, (1,)),
       "L25": ("CntToLedsAndRfm", "cnt-grid5x5", 60.0, (1, 2, 3, 4, 5))}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("config", choices=sorted(DEV))
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--real-seeds", type=int, nargs="+", help="the recorded real runs to compare with")
    parser.add_argument("--out", type=Path, help="keep motesim's per-link CSVs here (motesim-STEM-seedN.csv)")
    args = parser.parse_args()
    app, stem, seconds, real_seeds = DEV[args.config]
    side = 5 if args.config == "L25" else 10
    config = heldout.HeldOut(args.config, app, f"grid{side}x{side}-10ft-seed1.nss", stem, seconds, tuple(args.seeds))
    top = heldout.topology(config)
    real_seeds = tuple(args.real_seeds or real_seeds)
    real = [heldout.read_links(heldout.DATA / f"{stem}-seed{s}.csv") for s in real_seeds]
    mine = []
    for seed in args.seeds:
        result = compare.run_motesim(top, app, seconds, seed)
        if args.out is not None:
            args.out.mkdir(parents=True, exist_ok=True)
            compare.write_csv(result, args.out / f"motesim-{stem}-seed{seed}.csv")
        mine.append(result.links)
        print(f"motesim seed {seed}: {result.cpu_s:.1f} CPU-s, {result.receptions / result.sends:.3f} receptions/send",
              file=sys.stderr)
    print(f"{args.config}: motesim seeds {args.seeds} vs real dev seeds {list(real_seeds)}")
    print_pooled(top, mine, real)


def print_pooled(top: "heldout.LossyTopology", mine: list[heldout.Links], real: list[heldout.Links]) -> None:
    """Per distance, the PRR pooled over each side's runs, their relative difference and two-proportion z; then the
    receptions per send of each side."""
    dist = compare.distances(top.positions, list(top.ber))
    m = compare.by_distance(compare.pooled(mine), dist)
    r = compare.by_distance(compare.pooled(real), dist)
    print(f"{'dist':>6s} {'links':>5s} {'PRR_m':>8s} {'PRR_r':>8s} {'rel':>7s} {'z':>6s}")
    for d in sorted(r):
        _, sm, gm = m[d]
        lr, sr, gr = r[d]
        pm, pr = gm / max(1, sm), gr / max(1, sr)
        z = compare.two_proportion_z(gm, sm, gr, sr) if 0 < gm + gr < sm + sr else 0.0
        rel = f"{(pm / pr - 1) * 100:+6.1f}%" if pr else "      -"
        print(f"{d:6.1f} {lr:5d} {pm:8.4f} {pr:8.4f} {rel} {z:+6.2f}")
    pm, pr = heldout.per_send(mine), heldout.per_send(real)
    print(f"receptions per send: motesim {pm:.4f}, real {pr:.4f} ({(pm / pr - 1) * 100:+.1f}%)")


if __name__ == "__main__":
    main()
