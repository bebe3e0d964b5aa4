"""Mutation fuzzing: feed N damaged inputs per format to motesim and count the exceptions outside the error family.

    python benchmarks/fuzz.py                          # 100 000 inputs per format (takes hours: see the rates)
    python benchmarks/fuzz.py --count 2000 --seed 5    # a quick pass
    python benchmarks/fuzz.py --formats rules trace

Formats (motesim.testing.fuzz): rule files (check + compile), scenarios (TOML + --set, loaded), missions (the same,
built), topology files, MCAP traces (read, every event decoded, summarised). Prints, per format, the inputs tried,
the rate, and the count of exceptions that are not a motesim.MotesimError (the target is 0), with the first
example of each kind. Exit status 1 when any was found.
"""

from __future__ import annotations

import argparse
import collections
import random
import sys
import time

from motesim.testing.fuzz import FORMATS, run_one, scratch


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=100_000, help="inputs per format (default 100 000)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--formats", nargs="+", default=list(FORMATS), choices=list(FORMATS))
    args = parser.parse_args()
    folder = scratch()
    total = 0
    print(f"{'format':<10} {'inputs':>8} {'inputs/s':>9} {'outside family':>15}")
    for fmt in args.formats:
        rng = random.Random(f"{args.seed}-{fmt}")
        kinds: collections.Counter[str] = collections.Counter()
        examples: dict[str, object] = {}
        start = time.perf_counter()
        for _ in range(args.count):
            escaped = run_one(fmt, rng, folder)
            if escaped is not None:
                kind = f"{type(escaped).__name__}: {str(escaped)[:120]}"
                kinds[kind] += 1
                examples.setdefault(kind, getattr(escaped, "fuzz_input", None))
        wall = time.perf_counter() - start
        found = sum(kinds.values())
        total += found
        print(f"{fmt:<10} {args.count:>8} {args.count / wall:>9.0f} {found:>15}", flush=True)
        for kind, n in kinds.most_common(10):
            print(f"    {n} x {kind}\n        first input: {repr(examples[kind])[:300]}")
    return 1 if total else 0


if __name__ == "__main__":
    sys.exit(main())
