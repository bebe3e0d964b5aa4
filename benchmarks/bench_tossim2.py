"""Issue 11's measurement of the real TOSSIM 2, run against motesim: receptions per send, CPU time, noise memory.

RadioCountToLeds, 60 simulated seconds, 15-15-medium-mica2-grid.txt, meyer-heavy.txt (every mote the same
readings), boot uniform in [0, 1) s; (a) the first 1 000 readings on all 225 motes, (b) the full trace on motes
0-99. Each run is a fresh process running benchmarks/tossim2_driver.py (the driver as a TOSSIM user writes it).
The real TOSSIM 2's figures (issue 11, same machine, tinyos-main c4fcab7, -O0) are printed beside ours.

    python benchmarks/bench_tossim2.py [--seeds 1 2 3 4 5] [--seconds 60] [--only a|b]
"""

from __future__ import annotations

import argparse
import ast
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REAL = {"a": ("5.93-6.02", "49-55 s (47.5 s quiet)", "0.52 MB"), "b": ("2.84-2.87", "-", "97.4 MB")}


def run(seed: int, readings: int, seconds: int, motes: int) -> dict:
    env = dict(os.environ, PYTHONPATH=os.path.dirname(HERE))
    out = subprocess.run([sys.executable, os.path.join(HERE, "tossim2_driver.py"), str(seed), str(readings),
                          str(seconds), str(motes)], env=env, capture_output=True, text=True, check=True).stdout
    return ast.literal_eval(out.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--seconds", type=int, default=60)
    ap.add_argument("--only", choices=["a", "b"])
    args = ap.parse_args()
    configs = {"a": (1000, 225), "b": (196608, 100)}
    for key, (readings, motes) in configs.items():
        if args.only and key != args.only:
            continue
        print(f"({key}) {readings} readings, {motes} motes, {args.seconds} s")
        print(f"{'seed':>5} {'sends':>7} {'recv':>8} {'recv/send':>9} {'CPU s':>7} {'run CPU':>8} {'models CPU':>10} "
              f"{'noise/mote':>11} {'peak RSS':>9}")
        per = []
        for seed in args.seeds:
            r = run(seed, readings, args.seconds, motes)
            per.append(r["per_send"])
            print(f"{seed:>5} {r['sent']:>7} {r['received']:>8} {r['per_send']:>9.3f} {r['cpu']:>7.1f} "
                  f"{r['cpu_run']:>8.1f} {r['cpu_create_models']:>10.2f} "
                  f"{r['noise_bytes_per_mote'] / 1e6:>8.3f} MB {r['peak_rss_mb']:>6.0f} MB", flush=True)
            if seed == args.seeds[0]:
                first = r
        bins = "  ".join(f"[{lo},{lo + 5}) {p:.3f} ({n})" for lo, (p, n) in sorted(first["prr_by_gain"].items()))
        print(f"  per-link PRR by gain (dB; mean over links, seed {args.seeds[0]}; links): {bins}")
        real = REAL[key]
        print(f"  motesim receptions/send {min(per):.3f}-{max(per):.3f}; real TOSSIM 2: {real[0]}, CPU {real[1]}, "
              f"noise model {real[2]} per mote\n")


if __name__ == "__main__":
    main()
