"""Behaviour fingerprint: run a few flood configurations and hash every record published on the event bus.

A performance change must leave, for a fixed seed, the sequence of bus records (events, order and values) and the
number of kernel events exactly as they were. Save a reference before the change and check against it after:

    python benchmarks/check_identical.py --save /tmp/ref.json     # before
    python benchmarks/check_identical.py --check /tmp/ref.json    # after: exit status 1 on any difference

Each configuration reports a SHA-256 over ``repr((topic, record))`` of every record, the record count and
``kernel.events_run``. Publishing is skipped when nobody listens, so each configuration also runs a second time with
no listener and reports ``quiet``: a SHA-256 over what that run leaves behind (every mote's state, parents and radio
counters, the medium's outcome counts, the kernel's clock and event count), which must match too. ``--only`` picks
cases; the largest (``rules-mica-1000``) is the benchmarks' default flood at 1 000 motes. The ``mica`` cases run
TOSSIM 1.x's mica (docs/radio.md); ``mica-padded`` keeps the model they ran before it, with the same fingerprints.

The ``tython-*`` cases build a network as a Tython script's ``sim.exec(app, n, args)`` does (random places, a
grid, ``-s``, ``-r=simple``, ``-rf``, ``-r=lossy``) and the ``tossim2-*`` cases as a TOSSIM 2 driver does (gains,
noise readings, thresholds, MAC settings, boot times, an injected packet); they report the same fields, with
``quiet`` a digest of the state the listened run leaves behind and of its dbg output.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
import time
from dataclasses import dataclass
from typing import Any, Callable

from motesim.firmware.wavefront import FloodAppC
from motesim.firmware.rule_sensor import RuleSensorAppC
from motesim.experiments.flood import build_flood, default_owner, make_topology, run_flood
from motesim.simulation import Simulation


@dataclass(frozen=True)
class Case:
    name: str
    firmware: str  # "hand" or "rules"
    profile: str
    motes: int
    seed: int
    limit: float = 60.0
    scenario: str = ""  # "", "move" (a mote walks across the field) or "power" (motes power-cycle)


CASES = (
    Case("hand-mica-100", "hand", "mica", 100, 1),
    Case("hand-cc2420-100", "hand", "cc2420", 100, 2),
    Case("rules-mica-100", "rules", "mica", 100, 3),
    Case("rules-cc2420-100", "rules", "cc2420", 100, 4),
    Case("hand-mica-400", "hand", "mica", 400, 5),
    Case("hand-cc2420-400", "hand", "cc2420", 400, 6),
    Case("rules-mica-400", "rules", "mica", 400, 7),
    Case("hand-mica-100-move", "hand", "mica", 100, 8, scenario="move"),
    Case("rules-mica-100-move", "rules", "mica", 100, 9, scenario="move"),
    Case("hand-mica-100-power", "hand", "mica", 100, 10, scenario="power"),
    Case("rules-mica-1000", "rules", "mica", 1000, 1),
    Case("hand-mica-padded-100", "hand", "mica-padded", 100, 1),
    Case("rules-mica-padded-100", "rules", "mica-padded", 100, 3),
)


def _firmware(kind: str) -> Callable[[], Any]:
    if kind == "hand":
        return FloodAppC
    return RuleSensorAppC.paper


def _scripted(case: Case) -> Callable[[Simulation], None] | None:
    """Mid-run disturbances: a mote walking across the grid, or motes switched off and on again."""
    if case.scenario == "move":
        def on_start(sim: Simulation) -> None:
            mover = sim.mote_at_index(len(sim) // 2).id
            for step in range(40):
                sim.call_at(0.45 + 0.05 * step, sim.move, mover, 5.0 + 2.5 * step, 3.0 + 1.5 * step, 0.6)
        return on_start
    if case.scenario == "power":
        def on_start(sim: Simulation) -> None:
            for i, index in enumerate(range(3, len(sim), 7)):
                mote = sim.mote_at_index(index)
                sim.call_at(0.5 + 0.013 * i, mote.turn_off)
                sim.call_at(0.9 + 0.017 * i, mote.turn_on)
        return on_start
    return None


def _build(case: Case) -> tuple[Any, Simulation]:
    topology = make_topology("disturbed-grid", case.motes, seed=case.seed)
    return topology, build_flood(topology, _firmware(case.firmware), k=1.0, seed=case.seed, profile=case.profile)


def quiet_fingerprint(case: Case) -> dict[str, Any]:
    """The same run with nobody listening on the bus: a digest of the state it leaves behind."""
    topology, sim = _build(case)
    result = run_flood(sim, default_owner(topology), limit=case.limit, on_start=_scripted(case))
    digest = hashlib.sha256()
    for mote in sim:
        radio = mote.radio
        digest.update(repr((mote.id, sorted(mote.state.items()), sorted(mote.parents.items()), mote.rejected,
                            radio.sent, radio.received, radio.crc_errors)).encode())
    digest.update(repr((sim.stats(), sim.kernel.now, sim.kernel.last_event_time, result.hopcounts,
                        result.convergence_time)).encode())
    return {"quiet": digest.hexdigest(), "quiet_events": sim.kernel.events_run}


def _record_digest(bus: Any) -> tuple[Any, list[int]]:
    """A SHA-256 fed every record the bus publishes from now on, and the count of them."""
    digest = hashlib.sha256()
    count = [0]

    def listen(topic: str, record: Any) -> None:
        digest.update(repr((topic, record)).encode())
        digest.update(b"\n")
        count[0] += 1

    bus.subscribe_all(listen)
    return digest, count


def fingerprint(case: Case) -> dict[str, Any]:
    topology, sim = _build(case)
    digest, count = _record_digest(sim.bus)
    result = run_flood(sim, default_owner(topology), limit=case.limit, on_start=_scripted(case))
    return {"sha256": digest.hexdigest(), "records": count[0], "events": sim.kernel.events_run,
            "coverage": result.coverage, **quiet_fingerprint(case)}


@dataclass(frozen=True)
class CompatCase:
    """A network built through ``tossim_compat``: ``sim.exec(app, motes, args)`` (``tython``) or a TOSSIM 2
    driver (``tossim2``, ``motes`` a count of node ids spread by ``args``' stride)."""

    name: str
    kind: str  # "tython" or "tossim2"
    app: str
    motes: int
    args: str = ""
    limit: float = 12.0
    nss: int = 0  # tython: write a LossyBuilder grid of this many motes, named by -rf=FILE or as lossy.nss


COMPAT_CASES = (
    CompatCase("tython-random-k", "tython", "CntToLedsAndRfm", 20, "-seed=3 -k=1.15 -b=2"),
    CompatCase("tython-grid-s", "tython", "CntToLedsAndRfm", 16, "-seed=4 -grid=12 -s=10 -b=1"),
    CompatCase("tython-simple", "tython", "CntToRfm", 10, "-seed=7 -r=simple -b=1"),
    CompatCase("tython-rf-grid", "tython", "CntToLedsAndRfm", 12, "-seed=5 -rf={nss} -grid=8 -b=1", nss=16),
    CompatCase("tython-lossy", "tython", "CntToLedsAndRfm", 9, "-seed=6 -r=lossy -b=1", nss=9),
    CompatCase("tossim2-gains-noise", "tossim2", "RadioCountToLeds", 10, "stride=1"),
    CompatCase("tossim2-sparse-ids", "tossim2", "BlinkToRadio", 5, "stride=3"),
)


def _state_digest(sim: Simulation, dbg: str) -> str:
    digest = hashlib.sha256()
    for mote in sim:
        radio = mote.radio
        digest.update(repr((mote.id, mote.position, mote.on, sorted(mote.state.items()), radio.sent,
                            getattr(radio, "received", None), getattr(radio, "crc_errors", None))).encode())
    digest.update(repr((sim.stats(), sim.kernel.now, sim.kernel.last_event_time, dbg)).encode())
    return digest.hexdigest()


def _tython(case: CompatCase, workdir: str) -> dict[str, Any]:
    import io
    import os

    from motesim.radio.lossybuilder import build as lossybuilder
    from motesim.radio.nss import write_nss
    from tossim_compat.sim_exec import load_image

    args = case.args
    cwd = os.getcwd()
    if case.nss:
        side = max(1, math.isqrt(case.nss - 1) + 1)
        spacing = 8.0 if "-grid=8" in args else 10.0
        path = os.path.join(workdir, "lossy.nss")
        write_nss(lossybuilder("grid", -(-case.nss // side), side, spacing, seed=case.nss), path)
        args = args.format(nss=path)
    os.chdir(workdir)  # -r=lossy reads lossy.nss in the working directory
    try:
        image = load_image(f"apps/{case.app}/build/pc/main.exe", case.motes, args)
    finally:
        os.chdir(cwd)
    sim = image.simulation
    digest, count = _record_digest(sim.bus)
    out = io.StringIO()
    sim.add_channel("LedsC", out)
    sim.run(case.limit)
    return {"sha256": digest.hexdigest(), "records": count[0], "events": sim.kernel.events_run,
            "quiet": _state_digest(sim, out.getvalue()), "quiet_events": sim.kernel.events_run}


def _tossim2(case: CompatCase) -> dict[str, Any]:
    import io

    from tossim_compat.data import open_data
    from tossim_compat.TOSSIM import Tossim

    stride = int(case.args.removeprefix("stride="))
    ids = [2 + stride * i for i in range(case.motes)]
    t = Tossim([], app=case.app)
    t.randomSeed(11 + stride)
    r = t.radio()
    for a in ids:
        for b in ids:
            if a != b and abs(a - b) <= 3 * stride:
                r.add(a, b, -52.0 - 6.5 * abs(a - b) / stride - 0.25 * (a % 3))
    with open_data("meyer-heavy.txt") as noise:
        readings = [int(line) for line in noise.read().split()[:400]]
    for k, node in enumerate(ids):
        mote = t.getNode(node)
        for value in readings[k * 7:k * 7 + 300]:
            mote.addNoiseTraceReading(value)
        mote.createNoiseModel()
        mote.bootAtTime(1_000_000_000 + 123_456_789 * k)
    r.setThreshold(-80.0, ids[1])
    t.mac().setInitHigh(t.mac().initHigh() + 32)
    out = io.StringIO()
    t.addChannel("RadioCountToLedsC,BlinkToRadioC,LedsC,Boot", out)
    sim = t.simulation
    digest, count = _record_digest(sim.bus)
    packet = t.newPacket()
    packet.setType(6)
    packet.setData(b"\x00\x07")
    packet.deliver(ids[0], 3 * t.ticksPerSecond())
    while t.time() < case.limit * t.ticksPerSecond() and t.runNextEvent():
        pass
    return {"sha256": digest.hexdigest(), "records": count[0], "events": sim.kernel.events_run,
            "quiet": _state_digest(sim, out.getvalue()), "quiet_events": sim.kernel.events_run}


def compat_fingerprint(case: CompatCase) -> dict[str, Any]:
    import tempfile

    if case.kind == "tossim2":
        got = _tossim2(case)
    else:
        with tempfile.TemporaryDirectory() as workdir:
            got = _tython(case, workdir)
    return {**got, "coverage": None}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--save", metavar="JSON", help="write the fingerprints to this file")
    parser.add_argument("--check", metavar="JSON", help="compare with fingerprints saved earlier")
    parser.add_argument("--only", metavar="NAME", action="append", help="run only these cases")
    args = parser.parse_args()
    reference = json.loads(open(args.check).read()) if args.check else {}
    results: dict[str, Any] = {}
    failed = 0
    for case in (*CASES, *COMPAT_CASES):
        if args.only and case.name not in args.only:
            continue
        t0 = time.process_time()
        got = fingerprint(case) if isinstance(case, Case) else compat_fingerprint(case)
        results[case.name] = got
        verdict = ""
        if args.check:
            want = reference.get(case.name)
            keys = ("sha256", "records", "events", "quiet", "quiet_events")
            same = want is not None and all(want.get(k) == got[k] for k in keys)
            verdict = "identical" if same else f"DIFFERENT (want {want})"
            failed += not same
        print(f"{case.name:<22} {got['sha256'][:16]} records {got['records']:>8} events {got['events']:>8} "
              f"quiet {got['quiet'][:8]} "
              f"({time.process_time() - t0:.1f} s cpu) {verdict}", flush=True)
    if args.save:
        with open(args.save, "w") as out:
            json.dump(results, out, indent=1)
    if failed:
        print(f"{failed} configuration(s) differ")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
