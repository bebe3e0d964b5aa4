"""Benchmark: a few experiment runs on the code of a base commit and on this checkout, side by side in one run.

For a performance change that must not change any result: each run (a ``motesim reproduce`` condition and seed)
runs once under ``--base``'s code (``git archive`` of that commit into a temporary folder) and once under this
checkout's, each version in a fresh process of its own, interleaved; prints each run's CPU seconds under both and
their ratio, and whether the two result rows (every metric, ``events`` and ``sim_time`` included) are identical;
exit status 1 if any row differs. The default runs are the slowest kind of ``motesim reproduce --set
radio.profile=cc2420`` (the guide-range oracles) beside ordinary cc2420 missions.

    nice -n 10 python benchmarks/compare_code.py --base a7c8428
    nice -n 10 python benchmarks/compare_code.py --base HEAD~1 --run "rect-grid|radio.profile=cc2420|22"
"""

from __future__ import annotations

import argparse
import io
import json
import os
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RUNS = (
    "rect-grid|radio.profile=cc2420,robot.firmware=reference,robot.guide_range=15.0|21",
    "rect-grid|radio.profile=cc2420,robot.firmware=reference,robot.guide_range=20.0|30",
    "rect-grid|radio.profile=cc2420,radio.k=1.0|22",
    "rect-disturbed|radio.profile=cc2420,radio.k=1.3,robot.gradient=1|23",
    "fire-escape|radio.profile=cc2420,robot.alert=100.0|24",
)
"""``scenario|override,override|seed``."""

CHILD = """
import json, sys, time
import motesim
from motesim.experiments.runner import run_spec
from motesim.experiments.spec import RunSpec
scenario, overrides, seed = sys.argv[1].split("|")
spec = RunSpec(scenario, tuple(o for o in overrides.split(",") if o), int(seed), "mission")
c0 = time.process_time()
row = run_spec(spec)
print(json.dumps({"cpu": time.process_time() - c0, "row": row, "file": motesim.__file__}, sort_keys=True))
"""


def run_in(tree: Path, run: str) -> dict:
    """One run in a fresh interpreter that imports motesim from ``tree``."""
    env = dict(os.environ, PYTHONPATH=str(tree), PYTHONHASHSEED="0")
    out = subprocess.run([sys.executable, "-c", CHILD, run], env=env, cwd=tree, check=True, capture_output=True,
                         text=True).stdout
    result: dict = json.loads(out.strip().splitlines()[-1])
    if not Path(result["file"]).resolve().is_relative_to(tree.resolve()):
        raise SystemExit(f"the run imported motesim from {result['file']}, not from {tree}")
    return result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--base", required=True, help="the commit to compare against (e.g. a7c8428, HEAD~1)")
    parser.add_argument("--run", action="append", default=[], metavar="SCENARIO|OVERRIDES|SEED",
                        help="a run (repeatable); default: cc2420 oracles and missions")
    args = parser.parse_args()
    runs = args.run or list(RUNS)
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", args.base], check=True, capture_output=True).stdout
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp)
        with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
            tar.extractall(base, filter="tar")
        print(f"{'run':78} {'base CPU s':>10} {'this CPU s':>10} {'ratio':>6}  rows")
        total = {"base": 0.0, "this": 0.0}
        differ = 0
        for run in runs:
            before, after = run_in(base, run), run_in(ROOT, run)
            same = json.dumps(before["row"], sort_keys=True) == json.dumps(after["row"], sort_keys=True)
            differ += not same
            total["base"] += before["cpu"]
            total["this"] += after["cpu"]
            print(f"{run:78} {before['cpu']:10.2f} {after['cpu']:10.2f} {after['cpu'] / before['cpu']:6.2f}  "
                  f"{'identical' if same else 'DIFFER'}")
        print(f"{'all':78} {total['base']:10.2f} {total['this']:10.2f} {total['this'] / total['base']:6.2f}  "
              f"{len(runs) - differ}/{len(runs)} identical")
    return 1 if differ else 0


if __name__ == "__main__":
    raise SystemExit(main())
