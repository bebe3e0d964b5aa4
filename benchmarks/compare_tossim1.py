"""motesim's `mica` radio side by side with the real TOSSIM 1.x on the same `.nss` topology and applications.

    python benchmarks/compare_tossim1.py --nss FILE --app LinkProbe --seconds 60 --seed 1 --csv OUT
    python benchmarks/compare_tossim1.py --nss FILE --app CntToLedsAndRfm --seconds 60 --real DIR
    python benchmarks/compare_tossim1.py --cpu 20 --real DIR      # CntToLedsAndRfm at 100 and 400 motes

The motesim side always runs; ``--real DIR`` adds the real TOSSIM 1.x (``benchmarks/tossim1_real.py``'s
``run_real``, builds as in docs/tossim1.md). Motes sit on LossyBuilder's square grid (``--spacing``, 10 ft by
default: mote ``i * gridY + j`` at ``(10 + i s, 10 + j s)``), which gives each link its distance. ``LinkProbe``
boots mote i at tick i (``-b=0``); CntToLedsAndRfm boots uniformly in the first ``--boot`` seconds (10, as
TOSSIM's ``-b``). Per link it counts the frames the source sent after the last boot + 0.5 s and before the end −
0.5 s and how many the destination received intact; ``--csv`` writes them as ``src,dst,sent,received``.

It prints per-distance and per-link PRR, air time per payload length, sends, receptions and CPU for each side,
and the tests of docs/radio.md ("Side by side with the real TOSSIM 1.x") with their verdicts.
"""

from __future__ import annotations

import argparse
import csv
import gzip
import math
import os
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path
from typing import Any, Callable

import numpy as np
from scipy.stats import chi2

from motesim.errors import MotesimError
from motesim.events import PacketReception, PacketSent
from motesim.firmware.tinyos1 import AM_LINKPROBEMSG, LinkProbeAppC
from motesim.kernel.clock import TICKS_PER_SECOND
from motesim.radio.lossybuilder import square_grid_positions
from motesim.radio.lossychannel import LossyChannel
from motesim.radio.nss import LossyTopology, read_nss
from motesim.radio.profiles import profile_named
from motesim.simulation import Simulation
from motesim.firmware.tinyos1 import AM_INTMSG, CntToLedsAndRfmAppC

MARGIN_S = 0.5
TOSSIM1_TICK_S = 1 / 4_000_000
APPS = ("LinkProbe", "CntToLedsAndRfm")
AIRTIME_LENGTHS = (4, 12, 29)  # the real side's LinkProbe builds (LinkProbe, -L12, -L29)
REFERENCE = Path(__file__).resolve().parent.parent / "tests" / "data" / "tossim1"


sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from tossim1_real import RealResult as SideResult  # noqa: E402  # one result type for both sides

def run_motesim(topology: LossyTopology, app: str, seconds: float, seed: int, boot_spread: float | None = None,
                profile: str = "mica", count: bool = True,
                listeners: "dict[str, Callable[[Any], None]] | None" = None) -> SideResult:
    """Run ``app`` on every mote of ``topology`` for ``seconds`` and count its frames per link (``count=False``:
    only the run's cost, with nobody listening to the bus); ``listeners``: more bus subscribers, by topic."""
    if app not in APPS:
        raise ValueError(f"unknown application {app!r} (known: {', '.join(APPS)})")
    spread = (0.0 if app == "LinkProbe" else 10.0) if boot_spread is None else boot_spread
    sim = Simulation(seed=seed, channel=LossyChannel(topology), profile=profile, boot_spread=0.0)
    rng = sim.kernel.random.for_model("tossim1-boot")
    boots = []
    for i in range(topology.n):
        boot = i * TOSSIM1_TICK_S + (float(rng.uniform(0.0, spread)) if spread > 0 else 0.0)
        boots.append(boot)
        firmware = LinkProbeAppC() if app == "LinkProbe" else CntToLedsAndRfmAppC()
        sim.add_mote(i, 0.0, 0.0, firmware, boot_at=boot)
    am_type = AM_LINKPROBEMSG if app == "LinkProbe" else AM_INTMSG
    start, end = (max(boots) + MARGIN_S) * TICKS_PER_SECOND, (seconds - MARGIN_S) * TICKS_PER_SECOND
    counted: dict[int, int] = {}  # frame seq -> sender, for the frames sent in the window
    sent: dict[int, int] = defaultdict(int)
    got: dict[tuple[int, int], int] = defaultdict(int)
    false_passes = [0]

    def on_tx(record: PacketSent) -> None:
        if record.am_type == am_type and start <= record.time < end:
            counted[record.seq] = record.mote
            sent[record.mote] += 1

    def on_rx(record: PacketReception) -> None:
        if record.outcome == "ok" and record.seq in counted:
            if record.bit_errors:
                false_passes[0] += 1
            else:
                got[(record.src, record.mote)] += 1

    if count:
        sim.bus.subscribe("radio.tx", on_tx)
        sim.bus.subscribe("radio.rx", on_rx)
    for topic, listener in (listeners or {}).items():
        sim.bus.subscribe(topic, listener)
    cpu = time.process_time()
    sim.run(until=seconds)
    cpu = time.process_time() - cpu
    links = {pair: (sent[pair[0]], got[pair]) for pair in topology.ber}
    receptions = sum(got.values())
    return SideResult(links, sum(sent.values()), receptions, airtime(profile), cpu, seconds, false_passes[0])


def airtime(profile: str = "mica", lengths: tuple[int, ...] = AIRTIME_LENGTHS) -> dict[int, float]:
    """Seconds on the air of one LinkProbe frame per payload length, measured on a two-mote run's ``radio.tx``."""
    out: dict[int, float] = {}
    for length in lengths:
        sim = Simulation(seed=1, channel=LossyChannel(LossyTopology(2, {(0, 1): 0.0, (1, 0): 0.0})),
                         profile=profile_named(profile), data_length=29)
        sim.add_mote(0, 0.0, 0.0, LinkProbeAppC(length), boot_at=0.0)
        sim.add_mote(1, 0.0, 0.0, LinkProbeAppC(length), boot_at=0.0)
        seen: list[int] = []
        sim.bus.subscribe("radio.tx", lambda r: seen.append(r.air_time) if r.am_type == AM_LINKPROBEMSG else None)
        sim.run(until=0.2)
        out[length] = seen[0] / TICKS_PER_SECOND
    return out


# -- statistics -------------------------------------------------------------------------------------------------
def distances(positions: np.ndarray, pairs: list[tuple[int, int]]) -> dict[tuple[int, int], float]:
    """Each link's distance in feet, rounded to 0.01 ft (the grid's distinct distances)."""
    return {(s, d): round(float(np.hypot(*(positions[d] - positions[s]))), 2) for s, d in pairs}


def by_distance(links: dict[tuple[int, int], tuple[int, int]], dist: dict[tuple[int, int], float]
                ) -> dict[float, tuple[int, int, int]]:
    """Per distance: (links, frames sent, frames received), pooled over the links with any frame sent."""
    out: dict[float, list[int]] = defaultdict(lambda: [0, 0, 0])
    for pair, (sent, received) in links.items():
        if sent:
            row = out[dist[pair]]
            row[0] += 1
            row[1] += sent
            row[2] += received
    return {d: (r[0], r[1], r[2]) for d, r in sorted(out.items())}


def two_proportion_z(r1: int, n1: int, r2: int, n2: int) -> float:
    """The two-proportion z score of r1/n1 against r2/n2 (pooled variance); 0 when both are 0 or 1."""
    pooled = (r1 + r2) / (n1 + n2)
    var = pooled * (1 - pooled) * (1 / n1 + 1 / n2)
    return 0.0 if var <= 0 else (r1 / n1 - r2 / n2) / math.sqrt(var)


def distance_test(mine: dict[float, tuple[int, int, int]], real: dict[float, tuple[int, int, int]]
                  ) -> tuple[float, int, float, dict[float, float]]:
    """Σ z² over the distances both sides measured with a pooled PRR strictly between 0 and 1 (elsewhere z is 0 by
    construction and carries no information), its degrees of freedom, its chi-square p-value, and each z."""
    zs = {d: two_proportion_z(mine[d][2], mine[d][1], real[d][2], real[d][1]) for d in mine
          if d in real and 0 < mine[d][2] + real[d][2] < mine[d][1] + real[d][1]}
    x = sum(z * z for z in zs.values())
    return x, len(zs), float(chi2.sf(x, len(zs))) if zs else 1.0, zs


def mean_abs_link_difference(a: dict[tuple[int, int], tuple[int, int]], b: dict[tuple[int, int], tuple[int, int]]
                             ) -> float:
    """Mean over links with frames on both sides of |PRR_a − PRR_b|."""
    diffs = [abs(a[p][1] / a[p][0] - b[p][1] / b[p][0]) for p in a if p in b and a[p][0] and b[p][0]]
    return float(np.mean(diffs)) if diffs else 0.0


def pooled(runs: list[dict[tuple[int, int], tuple[int, int]]]) -> dict[tuple[int, int], tuple[int, int]]:
    """Per link (sent, received) summed over runs."""
    out: dict[tuple[int, int], tuple[int, int]] = {}
    for run in runs:
        for pair, (sent, received) in run.items():
            s, r = out.get(pair, (0, 0))
            out[pair] = (s + sent, r + received)
    return out


def sends_and_receptions(links: dict[tuple[int, int], tuple[int, int]]) -> tuple[int, int]:
    """(frames sent in the window, their receptions at any receiver) from one run's per-link counts."""
    sent: dict[int, int] = {}
    for (src, _), (count, _) in links.items():
        sent[src] = count
    return sum(sent.values()), sum(received for _, received in links.values())


def link_spread_ratio(mine: list[dict[tuple[int, int], tuple[int, int]]],
                      real: list[dict[tuple[int, int], tuple[int, int]]], resamples: int = 2000, seed: int = 0
                      ) -> tuple[float, float, float, float, float]:
    """The per-link target on several runs a side (docs/radio.md, "The held-out judgement"): (D_m, D_r, R = D_m /
    D_r, the 95 % percentile bootstrap interval of R over senders). D_m is the mean over links of the mean
    |PRR_m - PRR_r| over every (motesim, real) run pair, D_r the same over every pair of distinct real runs; links
    are those with frames sent in every run."""
    if len(real) < 2 or not mine:
        raise ValueError("the per-link spread needs at least one motesim run and two real runs")
    runs = mine + real
    pairs = sorted(p for p in real[0] if all(p in run and run[p][0] for run in runs))
    prr = np.array([[run[p][1] / run[p][0] for p in pairs] for run in runs])
    m, r = prr[:len(mine)], prr[len(mine):]
    d_m = np.abs(m[:, None, :] - r[None, :, :]).mean(axis=(0, 1))
    upper = np.triu_indices(len(real), 1)
    d_r = np.abs(r[:, None, :] - r[None, :, :])[upper].mean(axis=0)
    senders, index = np.unique([p[0] for p in pairs], return_inverse=True)
    sum_m = np.bincount(index, d_m, len(senders))
    sum_r = np.bincount(index, d_r, len(senders))
    draws = np.random.default_rng(seed).integers(0, len(senders), (resamples, len(senders)))
    ratios = sum_m[draws].sum(axis=1) / sum_r[draws].sum(axis=1)
    low, high = np.percentile(ratios, [2.5, 97.5])
    return float(d_m.mean()), float(d_r.mean()), float(d_m.sum() / d_r.sum()), float(low), float(high)


def loaded_test(mine: dict[float, tuple[int, int, int]], real: dict[float, tuple[int, int, int]],
                min_links: int = 100) -> list[tuple[float, float, float, bool]]:
    """Per distance with at least ``min_links`` links on the real side: (distance, PRR_m, PRR_r, within 10 %)."""
    rows = []
    for d, (links, sent, received) in real.items():
        if links >= min_links and d in mine and sent and mine[d][1]:
            prr_r, prr_m = received / sent, mine[d][2] / mine[d][1]
            rows.append((d, prr_m, prr_r, abs(prr_m - prr_r) <= 0.10 * prr_r))
    return rows


# -- output -------------------------------------------------------------------------------------------------------
def write_csv(result: Any, path: Path) -> None:
    with open(path, "w", newline="", encoding="ascii") as handle:
        out = csv.writer(handle)
        out.writerow(["src", "dst", "sent", "received"])
        for (src, dst), (sent, received) in sorted(result.links.items()):
            out.writerow([src, dst, sent, received])


def _side_line(name: str, r: Any) -> str:
    per_send = r.receptions / r.sends if r.sends else 0.0
    return (f"{name:8s} sends {r.sends:7d}  receptions {r.receptions:8d}  per send {per_send:6.3f}  "
            f"CRC false passes {r.false_passes:3d}  "
            f"CPU {r.cpu_s:8.2f} s for {r.sim_s:g} s simulated ({r.cpu_s / r.sim_s:.3f} CPU-s per s)")


def report(app: str, topology: LossyTopology, mine: SideResult, reals: list[Any]) -> bool:
    """Print both sides and the tests; True when every test that could be run passed."""
    dist = distances(topology.positions if topology.positions is not None else np.zeros((topology.n, 2)),
                     list(topology.ber))
    m_d = by_distance(mine.links, dist)
    r_d = by_distance(reals[0].links, dist) if reals else {}
    print(f"{app} on {topology.n} motes, {len(topology.ber)} links")
    print(_side_line("motesim", mine))
    for i, r in enumerate(reals):
        print(_side_line(f"real#{i + 1}", r))
    print("\nair time per payload length (ms):  " + "  ".join(
        f"L={L}: {mine.airtime_s[L] * 1e3:.3f}" + (f" / real {reals[0].airtime_s[L] * 1e3:.3f}"
                                                  if reals and L in reals[0].airtime_s else "")
        for L in sorted(mine.airtime_s)))
    print("\ndistance ft  links  PRR motesim" + ("   PRR real      z" if reals else ""))
    for d, (links, sent, received) in m_d.items():
        line = f"{d:10.2f}  {links:5d}  {received / sent:11.4f}"
        if d in r_d:
            rl, rs, rr = r_d[d]
            line += f"  {rr / rs:10.4f}  {two_proportion_z(received, sent, rr, rs):+6.2f}"
        print(line)
    ok = True
    if not reals:
        return ok
    if app == "LinkProbe":
        x, df, p, _ = distance_test(m_d, r_d)
        verdict = p > 0.05
        ok &= verdict
        print(f"\nper-distance PRR: X = {x:.2f}, {df} df, p = {p:.3f}  ->  {'PASS' if verdict else 'FAIL'} (p > 0.05)")
        d_m = mean_abs_link_difference(mine.links, reals[0].links)
        if len(reals) > 1:
            d_r = mean_abs_link_difference(reals[1].links, reals[0].links)
            verdict = d_m <= d_r
            ok &= verdict
            print(f"per-link mean |diff|: motesim-real {d_m:.4f}, real-real {d_r:.4f}  ->  "
                  f"{'PASS' if verdict else 'FAIL'} (motesim <= real's own spread)")
        else:
            print(f"per-link mean |diff|: motesim-real {d_m:.4f} (one real run: no spread to compare with)")
    else:
        rows = loaded_test(m_d, r_d)
        for d, pm, pr, good in rows:
            ok &= good
            print(f"loaded PRR at {d:.2f} ft: motesim {pm:.4f}, real {pr:.4f}, "
                  f"{(pm - pr) / pr * 100 if pr else 0.0:+.1f} %  ->  {'PASS' if good else 'FAIL'} (10 %)")
        per_m = mine.receptions / mine.sends if mine.sends else 0.0
        per_r = reals[0].receptions / reals[0].sends if reals[0].sends else 0.0
        good = bool(per_r > 0 and abs(per_m / per_r - 1) <= 0.05)
        ok &= good
        print(f"receptions per send: motesim {per_m:.3f}, real {per_r:.3f} "
              f"({(per_m / per_r - 1) * 100 if per_r else 0:+.1f} %)  "
              f"->  {'PASS' if good else 'FAIL'} (5 %)")
    for L in sorted(mine.airtime_s):
        if L in reals[0].airtime_s:
            diff = abs(mine.airtime_s[L] - reals[0].airtime_s[L])
            good = bool(diff <= 200e-6 + 1e-9)
            ok &= good
            print(f"air time L={L}: |diff| {diff * 1e6:.0f} us  ->  {'PASS' if good else 'FAIL'} (one byte, 200 us)")
    return ok


def _real_module() -> Any:
    import tossim1_real  # the real side: benchmarks/tossim1_real.py (its folder is on sys.path, above)

    return tossim1_real


def cpu_benchmark(seconds: float, seed: int, real_dir: Path | None) -> bool:
    """CntToLedsAndRfm at 100 (10 x 10) and 400 (20 x 20) motes, 10 ft, both sides: the CPU ratio target, on the
    recorded reference's topologies (tests/data/tossim1/). Neither side counts links: motesim runs with nobody
    listening to its bus, the real one with its usual DBG=usr1 lines."""
    ok = True
    with tempfile.TemporaryDirectory(prefix="tossim1-cpu-") as tmp:
        for name in ("grid10x10-10ft-seed1.nss", "grid20x20-10ft-seed2.nss.gz"):
            path = REFERENCE / name
            if name.endswith(".gz"):
                path = Path(tmp) / name[:-3]
                path.write_bytes(gzip.decompress((REFERENCE / name).read_bytes()))
            topology = read_nss(path)
            mine = run_motesim(topology, "CntToLedsAndRfm", seconds, seed, count=False)
            line = f"{topology.n:4d} motes, {seconds:g} s: motesim {mine.cpu_s:.2f} CPU-s"
            if real_dir is not None:
                real = _real_module().run_real(real_dir, "CntToLedsAndRfm", path, seconds, seed, 10)
                ratio = mine.cpu_s / real.cpu_s
                good = ratio <= 0.10
                ok &= good
                line += f", real {real.cpu_s:.2f} CPU-s, ratio {ratio:.3f}  ->  {'PASS' if good else 'FAIL'} (<= 0.10)"
            print(line)
    return ok


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--nss", type=Path, help="a LossyBuilder .nss topology (src:dst:BER lines)")
    parser.add_argument("--app", choices=APPS, default="LinkProbe")
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--spacing", type=float, default=10.0, help="LossyBuilder grid spacing in feet (default 10)")
    parser.add_argument("--boot", type=float, default=None, help="boot spread in seconds (default: 0 for "
                        "LinkProbe, 10 for CntToLedsAndRfm)")
    parser.add_argument("--profile", default="mica", help="motesim radio profile (default mica)")
    parser.add_argument("--csv", type=Path, help="write motesim's per-link counts (src,dst,sent,received)")
    parser.add_argument("--real", type=Path, help="folder of the real TOSSIM 1.x builds (docs/tossim1.md)")
    parser.add_argument("--runs", type=int, default=2, help="real runs for the run-to-run spread (default 2)")
    parser.add_argument("--cpu", type=float, metavar="SECONDS",
                        help="only the CPU benchmark: CntToLedsAndRfm at 100 and 400 motes for SECONDS")
    args = parser.parse_args(argv)
    if args.cpu is not None:
        return 0 if cpu_benchmark(args.cpu, args.seed, args.real) else 1
    if args.nss is None:
        parser.error("--nss FILE is required (or --cpu SECONDS)")
    topology = read_nss(args.nss)
    topology = topology.with_positions(square_grid_positions(topology.n, args.spacing))
    mine = run_motesim(topology, args.app, args.seconds, args.seed, args.boot, args.profile)
    if args.csv:
        write_csv(mine, args.csv)
    reals = []
    if args.real is not None:
        real = _real_module()
        spread = (0 if args.app == "LinkProbe" else 10) if args.boot is None else args.boot
        runs = args.runs if args.app == "LinkProbe" else 1
        reals = [real.run_real(args.real, args.app, args.nss, args.seconds, args.seed + i, spread) for i in range(runs)]
    return 0 if report(args.app, topology, mine, reals) else 1


if __name__ == "__main__":
    try:
        sys.exit(main())
    except MotesimError as error:  # a bad .nss file, a missing real build: one paragraph, exit 2
        print(f"compare_tossim1: {error}", file=sys.stderr)
        sys.exit(2)
