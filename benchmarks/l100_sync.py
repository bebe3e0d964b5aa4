"""CntToLedsAndRfm with every mote booted at tick i (``-b=0``): the 250-ms timers fire together, so the sends of a
round start within the MAC's 64 initial-backoff slots and many start on the same 50-µs sample, the workload where
the `mica` medium's locks onto aligned starts matter most (docs/radio.md, "Overlaps under load"). Runs both sides
on the 100-mote grid and prints per-distance PRR and receptions per send, pooled over the seeds of each side.

    python benchmarks/l100_sync.py --real DIR [--seeds 1 2 3] [--seconds 60]
"""
import argparse
import os
import sys
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_tossim1 as compare  # noqa: E402
import l100_dev  # noqa: E402
import tossim1_heldout as heldout  # noqa: E402
import tossim1_real as real_side  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--real", type=Path, required=True, help="folder of the real TOSSIM 1.x builds")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--seconds", type=float, default=60.0)
    args = parser.parse_args()
    config = heldout.config_named("L100")
    top = heldout.topology(config)
    nss = heldout.DATA / config.nss
    mine, real = [], []
    for seed in args.seeds:
        m = compare.run_motesim(top, "CntToLedsAndRfm", args.seconds, seed, boot_spread=0.0)
        r = real_side.run_real(args.real, "CntToLedsAndRfm", nss, args.seconds, seed, 0)
        print(f"seed {seed}: motesim {m.sends} sends, {m.receptions / m.sends:.3f} receptions/send, {m.cpu_s:.1f} "
              f"CPU-s; real {r.sends} sends, {r.receptions / r.sends:.3f} receptions/send, {r.cpu_s:.1f} CPU-s",
              file=sys.stderr)
        mine.append(m.links)
        real.append(r.links)
    print(f"CntToLedsAndRfm, -b=0, {args.seconds:g} s, seeds {args.seeds} on each side")
    l100_dev.print_pooled(top, mine, real)


if __name__ == "__main__":
    main()
