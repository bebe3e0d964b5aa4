"""The held-out judgement of the per-link and loaded TOSSIM 1.x targets (docs/radio.md, "The held-out judgement").

    python benchmarks/tossim1_heldout.py power              # interval widths from the earlier recorded seeds only
    python benchmarks/tossim1_heldout.py judge [C25 C100 L100 L25 C100F L100F] [--cache DIR]  # motesim vs the real runs

``judge`` runs motesim on each configuration's seeds and compares them with the real TOSSIM 1.x's runs on the
same seeds, recorded in tests/data/tossim1/ (``tossim1_reference.py``; SOURCES.md), with the pre-registered
statistics and margins; it prints the per-seed figures, the pooled ones and each verdict. ``power`` draws, from
the PRR and frame count of every link in the runs recorded before the held-out ones, binomial runs for both sides
of a motesim identical in distribution to the real one (and of one off by a fixed amount per link), and prints
how the per-link ratio's bootstrap interval falls: the figures the margins and seed counts were chosen from.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_tossim1 as compare  # noqa: E402

from motesim.radio.lossybuilder import square_grid_positions  # noqa: E402
from motesim.radio.nss import LossyTopology, read_nss  # noqa: E402

DATA = compare.REFERENCE
Links = dict[tuple[int, int], tuple[int, int]]
SEEDS = (11, 12, 13, 14, 15)
RATIO_MARGIN = 1.10  # the per-link target: the 95 % interval's upper end of D_m / D_r at most this
LOADED_MARGIN = 0.10  # relative, per distance with at least LOADED_MIN_LINKS links
LOADED_MIN_LINKS = 100
PER_SEND_MARGIN = 0.05
DISTANCE_P = 0.05  # the by-distance chi-square is met when p exceeds this


@dataclass(frozen=True)
class HeldOut:
    """One pre-registered configuration: the application, the topology, the run length and the seeds of each side."""

    name: str
    app: str
    nss: str
    stem: str  # the real runs are DATA / f"{stem}-seed{N}.csv"
    seconds: float
    seeds: tuple[int, ...]
    by_distance_judged: bool = False
    """The chi-square by distance is a judged target here (C100F), not only reported."""

    @property
    def loaded(self) -> bool:
        return self.app == "CntToLedsAndRfm"


CONFIGS = (
    HeldOut("C25", "LinkProbe", "grid5x5-10ft-seed1.nss", "linkprobe-grid5x5", 300.0, SEEDS),
    HeldOut("C100", "LinkProbe", "grid10x10-10ft-seed1.nss", "linkprobe-grid10x10", 300.0, SEEDS[:3]),
    HeldOut("L100", "CntToLedsAndRfm", "grid10x10-10ft-seed1.nss", "cnt-grid10x10", 60.0, SEEDS),
    HeldOut("L25", "CntToLedsAndRfm", "grid5x5-10ft-seed1.nss", "cnt-grid5x5", 60.0, SEEDS),
    HeldOut("C100F", "LinkProbe", "grid10x10-10ft-seed1.nss", "linkprobe-grid10x10", 300.0, (16, 17, 18),
            by_distance_judged=True),
    HeldOut("L100F", "CntToLedsAndRfm", "grid10x10-10ft-seed1.nss", "cnt-grid10x10", 60.0, (21, 22, 23, 24, 25)),
)


def config_named(name: str) -> HeldOut:
    for config in CONFIGS:
        if config.name == name:
            return config
    raise ValueError(f"no held-out configuration {name!r} (known: {', '.join(c.name for c in CONFIGS)})")


def read_links(path: Path) -> Links:
    """A recorded ``src,dst,sent,received`` CSV."""
    with open(path, encoding="ascii") as handle:
        return {(int(r["src"]), int(r["dst"])): (int(r["sent"]), int(r["received"])) for r in csv.DictReader(handle)}


def topology(config: HeldOut) -> LossyTopology:
    grid = read_nss(DATA / config.nss)
    return grid.with_positions(square_grid_positions(grid.n, 10.0))


def real_runs(config: HeldOut, seeds: tuple[int, ...] | None = None) -> list[Links]:
    return [read_links(DATA / f"{config.stem}-seed{seed}.csv") for seed in (seeds or config.seeds)]


def motesim_runs(config: HeldOut, cache: Path | None = None) -> list[Links]:
    """motesim's runs of ``config``; with ``cache``, each run's per-link CSV is read from there if present, else
    written there (``motesim-{stem}-seed{N}.csv``)."""
    top = topology(config)
    runs = []
    for seed in config.seeds:
        path = None if cache is None else cache / f"motesim-{config.stem}-seed{seed}.csv"
        if path is not None and path.exists():
            runs.append(read_links(path))
            continue
        result = compare.run_motesim(top, config.app, config.seconds, seed)
        print(f"motesim {config.name} seed {seed}: {result.cpu_s:.2f} CPU-s", file=sys.stderr)
        if path is not None:
            compare.write_csv(result, path)
        runs.append(result.links)
    return runs


@dataclass(frozen=True)
class Verdicts:
    """What ``judge`` decides for one configuration (None: not judged there)."""

    ratio: tuple[float, float, float, float, float] | None  # D_m, D_r, R, interval low, high
    loaded_rows: list[tuple[float, float, float, bool]]  # distance, PRR_m, PRR_r, within the margin
    per_send: tuple[float, float] | None  # motesim, real (pooled)
    chi2: tuple[float, int, float] | None  # X, df, p
    chi2_judged: bool = False

    @property
    def met(self) -> bool:
        ok = self.ratio is None or self.ratio[4] <= RATIO_MARGIN
        if self.chi2_judged:
            ok &= self.chi2 is not None and self.chi2[2] > DISTANCE_P
        ok &= all(good for *_, good in self.loaded_rows)
        if self.per_send is not None:
            ok &= abs(self.per_send[0] / self.per_send[1] - 1) <= PER_SEND_MARGIN
        return ok


def per_send(runs: list[Links]) -> float:
    totals = [compare.sends_and_receptions(run) for run in runs]
    return sum(r for _, r in totals) / sum(s for s, _ in totals)


def judge(config: HeldOut, mine: list[Links], real: list[Links]) -> Verdicts:
    """The pre-registered statistics of ``config`` on these runs."""
    top = topology(config)
    dist = compare.distances(top.positions, list(top.ber))
    mine_d, real_d = compare.by_distance(compare.pooled(mine), dist), compare.by_distance(compare.pooled(real), dist)
    if config.loaded:
        rows = compare.loaded_test(mine_d, real_d, LOADED_MIN_LINKS)
        return Verdicts(None, rows, (per_send(mine), per_send(real)), None)
    x, df, p, _ = compare.distance_test(mine_d, real_d)
    return Verdicts(compare.link_spread_ratio(mine, real), [], None, (x, df, p), config.by_distance_judged)


def _print(config: HeldOut, mine: list[Links], real: list[Links], verdicts: Verdicts) -> None:
    top = topology(config)
    dist = compare.distances(top.positions, list(top.ber))
    print(f"\n== {config.name}: {config.app} on {config.nss}, {config.seconds:g} s, seeds "
          f"{config.seeds[0]}-{config.seeds[-1]} on each side")
    per_seed = [(compare.by_distance(run, dist), per_send([run])) for run in mine + real]
    distances = list(per_seed[0][0])
    print("per seed (PRR by distance; receptions per send)")
    print("      side seed " + " ".join(f"{d:7.2f}" for d in distances) + "  per send")
    for i, (rows, ratio) in enumerate(per_seed):
        side, seed = ("motesim", config.seeds[i]) if i < len(mine) else ("real", config.seeds[i - len(mine)])
        print(f"{side:>10s} {seed:4d} " + " ".join(f"{rows[d][2] / rows[d][1]:7.4f}" if d in rows and rows[d][1]
                                                    else "      -" for d in distances) + f"  {ratio:8.3f}")
    mine_d, real_d = compare.by_distance(compare.pooled(mine), dist), compare.by_distance(compare.pooled(real), dist)
    print("pooled  distance  links   PRR motesim   PRR real   relative")
    for d in distances:
        pm, pr = mine_d[d][2] / mine_d[d][1], real_d[d][2] / real_d[d][1]
        print(f"        {d:8.2f}  {real_d[d][0]:5d}   {pm:11.4f}  {pr:9.4f}   " +
              (f"{(pm - pr) / pr * 100:+7.1f} %" if pr else "      -"))
    if verdicts.ratio is not None:
        d_m, d_r, ratio, low, high = verdicts.ratio
        print(f"per link: D_m {d_m:.4f}, D_r {d_r:.4f}, R = {ratio:.3f}, 95 % interval [{low:.3f}, {high:.3f}]  ->  "
              f"{'MET' if high <= RATIO_MARGIN else 'NOT MET'} (upper end <= {RATIO_MARGIN})"
              + ("; excess detected (lower end > 1)" if low > 1 else ""))
    if verdicts.chi2 is not None:
        x, df, p = verdicts.chi2
        kind = "judged" if verdicts.chi2_judged else "also reported"
        print(f"by distance ({kind}): X = {x:.2f}, {df} df, p = {p:.3g}  ->  "
              f"{'met' if p > DISTANCE_P else 'not met'} (p > {DISTANCE_P})")
    for d, pm, pr, good in verdicts.loaded_rows:
        print(f"loaded PRR at {d:5.2f} ft: motesim {pm:.4f}, real {pr:.4f}  ->  {'met' if good else 'NOT MET'} "
              f"({LOADED_MARGIN:.0%})")
    if config.loaded and not verdicts.loaded_rows:
        print(f"loaded PRR by distance: no distance with {LOADED_MIN_LINKS} links (not judged)")
    if verdicts.per_send is not None:
        m, r = verdicts.per_send
        print(f"receptions per send: motesim {m:.3f}, real {r:.3f} ({(m / r - 1) * 100:+.1f} %)  ->  "
              f"{'met' if abs(m / r - 1) <= PER_SEND_MARGIN else 'NOT MET'} ({PER_SEND_MARGIN:.0%})")
    print(f"{config.name}: {'MET' if verdicts.met else 'NOT MET'}")


def power(replicates: int = 150, seed: int = 0) -> None:
    """The interval of R for a motesim identical in distribution to the real one and for one off by ±delta per
    link, from the runs recorded before the held-out ones (C25: seeds 1-5; C100: seed 1)."""
    rng = np.random.default_rng(seed)
    for name, seeds, ks in (("C25", (1, 2, 3, 4, 5), (3, 5)), ("C100", (1,), (3,))):
        runs = real_runs(config_named(name), seeds)
        pairs = sorted(runs[0])
        sent = np.array([sum(run[p][0] for run in runs) for p in pairs])
        prr = np.array([sum(run[p][1] for run in runs) for p in pairs]) / sent
        frames = np.maximum(1, np.round(sent / len(runs))).astype(int)

        def draw(p: np.ndarray, k: int) -> list[Links]:
            got = rng.binomial(frames, p, (k, len(pairs)))
            return [{pair: (int(frames[j]), int(got[i, j])) for j, pair in enumerate(pairs)} for i in range(k)]

        print(f"{name}: {len(pairs)} links, {frames.mean():.1f} frames per link and run")
        if len(runs) > 1:
            observed = compare.link_spread_ratio(runs[:1], runs)[1]
            binomial = compare.link_spread_ratio(draw(prr, 1), draw(prr, len(runs)))[1]
            print(f"  real spread over the recorded seeds {observed:.4f}; binomial draws at the pooled PRRs "
                  f"{binomial:.4f}")
        for k in ks:
            highs = np.array([compare.link_spread_ratio(draw(prr, k), draw(prr, k))[4] for _ in range(replicates)])
            print(f"  K = {k}, identical: upper end median {np.median(highs):.3f}, <= {RATIO_MARGIN} in "
                  f"{np.mean(highs <= RATIO_MARGIN):.0%} of {replicates}")
        k = ks[-1]
        live = (prr > 0.01) & (prr < 0.99)
        for delta in (0.03, 0.05):
            ratios = []
            for _ in range(40):
                shifted = np.clip(prr + np.where(live, rng.choice([-delta, delta], len(prr)), 0.0), 0.0, 1.0)
                ratios.append(compare.link_spread_ratio(draw(shifted, k), draw(prr, k), resamples=10)[2])
            print(f"  K = {k}, motesim off by ±{delta} per link: mean R {np.mean(ratios):.3f}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("power")
    command = sub.add_parser("judge")
    command.add_argument("configs", nargs="*", metavar="CONFIG", help=", ".join(c.name for c in CONFIGS) + " (default: all)")
    command.add_argument("--cache", type=Path, help="folder to keep motesim's per-link CSVs in and reuse them from")
    command.add_argument("--motesim-only", action="store_true", help="only run (and cache) the motesim side")
    args = parser.parse_args(argv)
    if args.command == "power":
        power()
        return 0
    try:
        configs = [config_named(name) for name in args.configs] or list(CONFIGS)
    except ValueError as error:
        parser.error(str(error))
    ok = True
    for config in configs:
        mine = motesim_runs(config, args.cache)
        if args.motesim_only:
            continue
        real = real_runs(config)
        verdicts = judge(config, mine, real)
        _print(config, mine, real, verdicts)
        ok &= verdicts.met
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
