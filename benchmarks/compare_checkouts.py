"""Benchmark two checkouts side by side: one command, run in interleaved pairs, and the ratio of a figure it prints.

Each pair runs ``python ARGS...`` once in this checkout and once in the other (``cwd`` and ``PYTHONPATH`` the
checkout's, so each imports its own motesim), the order alternating from pair to pair so that a drift of the
machine's load falls on both; ``--metric`` is a regular expression whose first group is the figure (default: the
child's CPU seconds, imports and build included). Prints every pair, then the median of this/other:

    python benchmarks/compare_checkouts.py /tmp/base --pairs 6 --metric '([0-9.]+) us per poll' \\
        -- benchmarks/bench_poll.py 1000 --active 1000

The other checkout needs ``motesim/firmware`` and ``motesim/rules`` to resolve from its own tree (links to
``../firmware`` and ``../rules``, as this one has).
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent


def run(checkout: Path, args: list[str], metric: re.Pattern[str] | None) -> float:
    """One run of ``python args`` in ``checkout``: the figure ``metric`` finds in its output, or its CPU seconds."""
    env = dict(os.environ, PYTHONPATH=str(checkout))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run([sys.executable, *args], cwd=checkout, env=env, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode:
        raise SystemExit(f"{checkout}: python {' '.join(args)} failed:\n{done.stderr[-2000:]}")
    if metric is None:
        return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    found = metric.findall(done.stdout)
    if not found:
        raise SystemExit(f"{checkout}: no {metric.pattern!r} in the output:\n{done.stdout[-2000:]}")
    return sum(float(v) for v in found)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("other", type=Path, help="the other checkout (the base of the ratio)")
    parser.add_argument("--pairs", type=int, default=6)
    parser.add_argument("--metric", default=None, help="regex; its first group is the figure (summed if repeated)")
    parser.add_argument("args", nargs="+", help="python's arguments, after --")
    ns = parser.parse_args()
    metric = re.compile(ns.metric, re.M) if ns.metric else None
    ratios = []
    print(f"{'pair':>4} {'this':>10} {'other':>10} {'this/other':>10}   ({HERE} against {ns.other})", flush=True)
    for i in range(ns.pairs):
        first, second = (HERE, ns.other) if i % 2 == 0 else (ns.other, HERE)
        got = {first: run(first, ns.args, metric)}
        got[second] = run(second, ns.args, metric)
        ratio = got[HERE] / got[ns.other]
        ratios.append(ratio)
        print(f"{i + 1:>4} {got[HERE]:>10.3f} {got[ns.other]:>10.3f} {ratio:>10.3f}", flush=True)
    print(f"median this/other {statistics.median(ratios):.3f} (min {min(ratios):.3f}, max {max(ratios):.3f}, "
          f"{ns.pairs} pairs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
