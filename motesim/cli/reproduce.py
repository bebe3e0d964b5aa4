"""``motesim reproduce``: run every experiment of the paper (and the ablations behind the trajectory gap) over many
seeds and write a report with a verdict per claim.

    motesim reproduce --out repro/                       # 20 seeds, all cores
    motesim reproduce --seeds 2 --only fig3 fig6a --out smoke/
    motesim reproduce --scheduler tcp://host:8786 --out repro/
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from motesim.cli.arguments import check_out_dir, positive_float, positive_int, seed
from motesim.cli.errors import UsageError


def register(subparsers: Any) -> None:
    from motesim.experiments.reproduce import FAMILIES, family, names

    families = "; ".join(f"{name} = {', '.join(e.name for e in family(name))}" for name in FAMILIES)
    parser = subparsers.add_parser(
        "reproduce", help="run the paper's experiments over many seeds; a report with a verdict per claim",
        description="Run every experiment of the paper's Sections IV-VI (Fig. 3 with and without Pull, node "
                    "degree, Figs. 9-12, Fig. 8, Fig. 6(a)/(b), Eq. (1) vs (2), step size vs messages) and the "
                    "ablations, each condition over seeds 1..N, as one sweep (finished runs are skipped on a rerun). "
                    "Writes DIR/report.md and DIR/report.html (figures inline), DIR/results.sqlite and "
                    "DIR/results.csv. Every verdict is computed from the data by the rule printed beside it. "
                    f"Experiments: {', '.join(names())} (a family's name runs all of it: {families})")
    parser.add_argument("--seeds", type=positive_int, default=20, metavar="N", help="seeds per condition (default 20)")
    parser.add_argument("--seed-start", type=seed, default=1, metavar="S",
                        help="first seed; the seeds are S, S+1, ..., S+N-1 (default 1; the held-out judgement is "
                             "--seed-start 21 --seeds 40, settings being chosen on seeds 1-20)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="a scenario parameter for every condition, before the condition's own, e.g. "
                             "--set radio.profile=cc2420 (repeatable)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--jobs", type=positive_int, default=None, metavar="J",
                       help="local worker processes (default: one per core)")
    where.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="a Dask distributed scheduler, e.g. tcp://host:8786 (pip install 'motesim[cluster]')")
    parser.add_argument("--only", nargs="+", default=[], metavar="NAME", help="run only these experiments (or families)")
    parser.add_argument("--out", type=Path, default=Path("out"), metavar="DIR",
                        help="folder for the report and results (default: ./out)")
    parser.add_argument("--timeout", type=positive_float, default=None, metavar="SECONDS",
                        help="wall-clock seconds a run may take before it is recorded as crashed (default: none)")
    parser.add_argument("--no-figures", action="store_true", help="skip the figures (tables and verdicts only)")
    parser.add_argument("--dry-run", action="store_true",
                        help="say how many runs the experiments need and how many are already stored; run nothing")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar (it is off when not a terminal)")
    parser.add_argument("--json", action="store_true",
                        help="print the outcome (claims, verdict counts, report paths) as JSON")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from motesim.experiments.reproduce import by_table, counts_line, names, reproduce, summary_counts
    from motesim.experiments.spec import SweepError
    from motesim.scenarios import ScenarioError

    known = names()
    unknown = [name for name in args.only if name not in known]
    if unknown:
        raise UsageError(f"motesim reproduce: unknown experiment {unknown[0]!r} (known: {', '.join(known)})")
    check_out_dir(args.out, "motesim reproduce")
    options = {"seeds": args.seeds, "seed_start": args.seed_start, "only": args.only, "overrides": args.overrides}
    try:
        if args.dry_run:
            from motesim.experiments.reproduce import plan

            runs, todo = plan(args.out, **options)
            if args.json:
                print(json.dumps({"runs": runs, "todo": todo, "done": runs - todo, "seeds": args.seeds,
                                  "store": str(args.out / "results.sqlite")}))
            else:
                print(f"{runs} runs ({args.seeds} seeds per condition): {todo} to do, {runs - todo} already in "
                      f"{args.out / 'results.sqlite'}")
            return 0
        report = reproduce(args.out, jobs=args.jobs, scheduler=args.scheduler, timeout=args.timeout,
                           progress=not args.no_progress and sys.stderr.isatty(), figures=not args.no_figures,
                           **options)
    except (SweepError, ScenarioError) as exc:
        raise UsageError(f"motesim reproduce: {exc}") from None
    counts = summary_counts(report.claims)
    tables = by_table(report.claims)
    if args.json:
        print(json.dumps({"claims": len(report.claims), **counts, "seeds": report.seeds, "seed_start": args.seed_start,
                          "small_sample": report.small,
                          "tables": {title: summary_counts(claims) for title, claims in tables},
                          "report": str(args.out / "report.md"), "html": str(args.out / "report.html")}, indent=2))
    else:
        parts = [f"{title.split(' (')[0]} {len(claims)}: {counts_line(claims)}" for title, claims in tables]
        print(f"{len(report.claims)} claims: {'; '.join(parts)}; report: {args.out / 'report.md'} and "
              f"{args.out / 'report.html'}")
    if report.small:
        print(f"warning: {report.small_note()}", file=sys.stderr)
    return 0
