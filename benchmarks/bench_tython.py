"""Benchmark: the cost of Tython's layer on the paper's mission, measured side by side in one run.

Runs the ``fire-building`` mission (fixed seed) three ways, alternating, ``--repeat`` times each:

* ``plain``: ``Mission.run()``;
* ``tython``: the same mission loaded with ``sim.exec`` and run with ``sim.run()`` (packet history kept, sensor
  readings wrapped for ADCDataReadyEvent, no handlers);
* ``handlers``: as ``tython`` with a catch-all handler and a 0.25 s ``Periodic`` (every event built and delivered).

Prints median wall and CPU seconds, kernel events per wall second and each way's ratio to ``plain``, and checks
that all three runs end identically (same events, same arrival time).

    python benchmarks/bench_tython.py [--repeat 3] [--scenario fire-building]
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any, Callable


def plain(scenario: str) -> tuple[int, Any]:
    from motesim.mission import Mission

    mission = Mission.from_scenario(scenario)
    metrics = mission.run()
    return mission.sim.kernel.events_run, metrics.time_to_arrive


def tython(scenario: str, handlers: bool = False) -> tuple[int, Any]:
    from tossim_compat import Tython, simtime
    from tossim_compat.simutil import Periodic

    t = Tython()
    t.sim.exec(scenario)
    if handlers:
        seen = [0]
        t.interp.addEventHandler(lambda ev: seen.__setitem__(0, seen[0] + 1))
        Periodic(simtime.onesec // 4, lambda ev: None, tython=t)
    t.sim.run()
    metrics = t.mission.metrics()
    return t.require().kernel.events_run, metrics.time_to_arrive


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--scenario", default="fire-building")
    args = parser.parse_args()
    ways: dict[str, Callable[[], tuple[int, Any]]] = {
        "plain": lambda: plain(args.scenario), "tython": lambda: tython(args.scenario),
        "handlers": lambda: tython(args.scenario, handlers=True)}
    wall: dict[str, list[float]] = {k: [] for k in ways}
    cpu: dict[str, list[float]] = {k: [] for k in ways}
    outcome: dict[str, tuple[int, Any]] = {}
    for _ in range(args.repeat):
        for name, fn in ways.items():
            w0, c0 = time.perf_counter(), time.process_time()
            outcome[name] = fn()
            wall[name].append(time.perf_counter() - w0)
            cpu[name].append(time.process_time() - c0)
    base = statistics.median(wall["plain"])
    print(f"{'way':10} {'wall s':>8} {'cpu s':>8} {'events':>8} {'events/s':>10} {'ratio':>6}")
    for name in ways:
        w = statistics.median(wall[name])
        events = outcome[name][0]
        print(f"{name:10} {w:8.3f} {statistics.median(cpu[name]):8.3f} {events:8d} {events / w:10.0f} {w / base:6.2f}")
    print(f"plain and tython: same events and arrival: {outcome['plain'] == outcome['tython']}; with handlers: "
          f"same arrival ({outcome['handlers'][1]} s), {outcome['handlers'][0] - outcome['plain'][0]} script events "
          f"added: {outcome['plain'][1] == outcome['handlers'][1]}")


if __name__ == "__main__":
    main()
