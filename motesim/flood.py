"""Run a hop-count flood (the paper's distributed wavefront) on a topology and measure it.

This is the library behind ``motesim flood`` and the flood benchmarks: build the network, make one mote the event
owner, run until the network falls quiet (or a time limit), and report coverage, node degree, radio counters,
convergence time, backward links and agreement with the true BFS hop distance.

The link graph of the measures has a directed edge j -> i when the drawn packet-reception rate of j -> i is at
least ``min_prr`` (0.5 by default); a hop count travels along such edges, so the BFS runs from the owner along them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from motesim.errors import MotesimError
from motesim.kernel.clock import seconds_to_ticks, ticks_to_seconds
from motesim.nesc.component import Configuration
from motesim.radio.models import profile_model, radio_model
from motesim.simulation import Simulation
from motesim.topology import Topology, TopologyError, square_side

INFINITY = 0x7FFF
TOPOLOGIES = {"grid": "grid", "disturbed": "disturbed", "random": "random", "disturbed-grid": "disturbed"}
"""Topology names of ``motesim flood`` and :func:`make_topology`: the scenario's ``topology.kind`` vocabulary, and
``disturbed-grid``, the documented alias of ``disturbed`` drawn from the legacy flood stream (``topology.draw =
"legacy"``): the draw ``motesim flood``, the benchmarks and ``benchmarks/check_identical.py`` have always made,
kept so that a seed's results stay as they were."""
TOPOLOGY_KINDS = tuple(TOPOLOGIES)


def topology_overrides(kind: str, motes: int = 100, spacing: float = 10.0) -> list[str]:
    """The scenario keys of a flood topology: ``motes`` on the smallest square grid at ``spacing`` (the first
    ``motes`` ids), disturbed, or uniform over the square the grid fills; or ``kind`` a path to an ``id x y`` file."""
    import json

    side = square_side(motes)
    items = [f"topology.spacing={float(spacing)!r}", f"field.width={side * spacing!r}",
             f"field.height={side * spacing!r}"]
    scenario_kind = TOPOLOGIES.get(kind)
    if scenario_kind is None:
        path = Path(kind)
        if not path.exists() and "/" not in kind and "." not in kind:
            raise TopologyError(f"Unknown topology {kind!r}: use one of {', '.join(TOPOLOGY_KINDS)} or a file of "
                                "'id x y' lines")
        return [*items, 'topology.kind="file"', f"topology.file={json.dumps(kind)}"]
    items += [f"topology.kind={json.dumps(scenario_kind)}", f"topology.motes={motes}", f"topology.columns={side}",
              f"topology.rows={side}"]
    return items + ['topology.draw="legacy"'] if kind == "disturbed-grid" else items


def make_topology(kind: str, motes: int = 100, spacing: float = 10.0, seed: int = 0) -> Topology:
    """The positions of :func:`topology_overrides`, as the scenario builder draws them for ``seed``."""
    from motesim.mission.build import build_topology
    from motesim.scenarios import ScenarioError, from_dict

    try:
        scenario = from_dict({}, "flood", "make_topology", overrides=[*topology_overrides(kind, motes, spacing),
                                                                      "robot.x=0", "robot.y=0", "phenomenon.x=0",
                                                                      "phenomenon.y=0"])
    except ScenarioError as exc:
        raise TopologyError(str(exc)) from None
    return build_topology(scenario, seed=seed)


@dataclass
class FloodResult:
    motes: int
    owner: int
    coverage: float
    reachable: int
    mean_degree: float
    messages_sent: int
    receptions: int
    crc_losses: int
    collisions: int
    noise: int
    convergence_time: float | None
    events: int
    sim_time: float
    hopcounts: dict[int, int] = field(default_factory=dict)
    parents: dict[int, int | None] = field(default_factory=dict)
    backward_links: int | None = None
    bfs_match: float | None = None

    def table(self) -> list[tuple[str, str]]:
        rows = [
            ("motes", str(self.motes)),
            ("owner", str(self.owner)),
            ("coverage", f"{self.coverage:.1%} ({round(self.coverage * self.motes)} motes got a hop count)"),
            ("reachable from owner", f"{self.reachable} motes (link graph, PRR > 0)"),
            ("mean node degree", f"{self.mean_degree:.2f} (links with drawn PRR >= 0.5)"),
            ("messages sent", str(self.messages_sent)),
            ("receptions", str(self.receptions)),
            ("CRC losses", str(self.crc_losses)),
            ("collisions", str(self.collisions)),
            ("noise-only receptions", str(self.noise)),
            ("time to converge", "n/a" if self.convergence_time is None else f"{self.convergence_time:.3f} s"),
        ]
        if self.backward_links is not None:
            rows.append(("backward links", str(self.backward_links)))
        if self.bfs_match is not None:
            rows.append(("hop count = BFS distance", f"{self.bfs_match:.1%} of the motes the owner reaches "
                                                     "(see below)"))
        rows.append(("kernel events", str(self.events)))
        return rows

    NOTE = ("hop count = BFS distance: the share of motes whose hop count equals their shortest hop distance from "
            "the owner over links with drawn PRR >= 0.5. A lossy flood rarely reaches it everywhere, and less so the "
            "larger the field: a mote keeps the count of the first frames that got through, often over a longer "
            "route or a weaker link (count below BFS), so a low share is expected on a lossy channel, not a failure; "
            "coverage and backward links say whether the flood worked.")
    """What the table's last measure means (printed under the table)."""

    def metrics(self) -> dict[str, Any]:
        """JSON-friendly summary (what a trace stores as the run's metrics)."""
        return {k: v for k, v in self.__dict__.items() if k not in ("hopcounts", "parents")}


def build_flood(topology: Topology, firmware: Callable[[], Configuration], *, k: float = 1.0, seed: int = 0,
                profile: str = "mica", boot_spread: float = 0.1, channel: Any = None) -> Simulation:
    """A Simulation with one mote per topology entry, each booting ``firmware()``; without ``channel``, the
    profile's own link model (:func:`~motesim.radio.models.profile_model`)."""
    if channel is None:
        channel = radio_model(profile_model(profile), k=k).channel
    sim = Simulation(seed=seed, channel=channel,
                     profile=profile, boot_spread=boot_spread)
    for node_id, x, y in topology:
        sim.add_mote(node_id, x, y, firmware())
    return sim


def link_graph(sim: Any, min_prr: float = 0.5) -> dict[int, list[int]]:
    """Mote id -> ids of the motes that hear it with PRR >= ``min_prr`` (``min_prr=0``: any PRR above 0)."""
    src, dst = _links(sim, min_prr)
    ids = [m.id for m in sim]
    out: dict[int, list[int]] = {i: [] for i in ids}
    for s, d in zip(src.tolist(), dst.tolist()):
        out[ids[s]].append(ids[d])
    return out


Links = tuple[np.ndarray, np.ndarray]
"""Sender and receiver radio indices (int32) of some links, grouped by sender in index order."""


def _links(sim: Any, min_prr: float) -> Links:
    """The links with PRR >= ``min_prr`` (``min_prr=0``: above 0)."""
    return _link_sets(sim, (min_prr,))[0]


def _link_sets(sim: Any, thresholds: tuple[float, ...]) -> list[Links]:
    """The links with PRR >= each of ``thresholds`` (0: above 0), from one read of the channel's link arrays."""
    channel = sim.channel
    if hasattr(channel, "prr_links"):
        src, dst, prr = channel.prr_links()
    else:
        src, dst, prr, _ = channel.links()
    src, dst = np.asarray(src, dtype=np.int32), np.asarray(dst, dtype=np.int32)
    masks = [prr >= min_prr if min_prr > 0 else prr > 0 for min_prr in thresholds]
    del prr  # before the copies: at 65 000 motes the PRRs alone are 35 MB
    return [(src, dst) if keep.all() else (src[keep], dst[keep]) for keep in masks]


def bfs_hops(sim: Any, owner: int, min_prr: float = 0.5, exclude: set[int] | None = None,
             links: Links | None = None) -> dict[int, int]:
    """True hop distance from ``owner`` to every reachable mote (``exclude``: motes that do not relay; ``links``:
    the links to walk, already read with :func:`_links`, instead of those with PRR >= ``min_prr``)."""
    ids = [m.id for m in sim]
    index = {mote_id: i for i, mote_id in enumerate(ids)}
    src, dst = links if links is not None else _links(sim, min_prr)
    if exclude:
        barred = np.zeros(len(ids), dtype=bool)
        barred[[index[i] for i in exclude if i in index and i != owner]] = True
        keep = ~barred[dst]
        src, dst = src[keep], dst[keep]
    hops = _hops(src, dst, len(ids), index[owner])
    reached = np.flatnonzero(hops >= 0)
    return {ids[i]: int(h) for i, h in zip(reached.tolist(), hops[reached].tolist())}


def _hops(src: np.ndarray, dst: np.ndarray, count: int, start: int) -> np.ndarray:
    """Hop distance from radio ``start`` along the links (-1: unreachable): the depth in the tree of one
    breadth-first search (scipy's csgraph) over a compressed sparse row matrix built straight from the
    sender-grouped arrays. At 65 000 motes and millions of links a Python dictionary of neighbour lists cost
    gigabytes; csgraph's ``shortest_path`` needs some 29 bytes per link, this 9 (the matrix's unit weights)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import breadth_first_order

    indptr = np.zeros(count + 1, dtype=np.int32)
    np.cumsum(np.bincount(src, minlength=count), out=indptr[1:])
    graph = csr_matrix((np.ones(len(dst)), dst, indptr), shape=(count, count))
    order, parent = breadth_first_order(graph, start, directed=True, return_predecessors=True)
    del graph
    hops = [-1] * count
    hops[start] = 0
    tree = parent.tolist()
    for node in order[1:].tolist():  # breadth-first: a parent's depth is known before its children's
        hops[node] = hops[tree[node]] + 1
    return np.array(hops, dtype=np.int32)


def _radio_index(sim: Any, mote_id: int) -> int:
    """The radio index of mote ``mote_id`` (its place in the simulation's order)."""
    return [m.id for m in sim].index(mote_id)


def _counts(sim: Any, name: str) -> np.ndarray:
    """Each mote's value of ``name`` by radio index (a float array; a missing or None value is INFINITY)."""
    values = [m.state.get(name, INFINITY) for m in sim]
    return np.array([INFINITY if v is None else v for v in values], dtype=float)


def hopcount_report(sim: Any, owner: int, min_prr: float = 0.5, name: str = "hopcount",
                    links: Links | None = None) -> dict[str, Any]:
    """Coverage and BFS agreement: ``connected`` (motes reachable in the link graph), ``covered`` (of those, with a
    finite hop count), ``exact`` (of those, equal to the BFS distance), and the fractions (``links``: as for
    :func:`bfs_hops`)."""
    src, dst = links if links is not None else _links(sim, min_prr)
    truth = _hops(src, dst, len(sim), _radio_index(sim, owner))
    counts = _counts(sim, name)
    connected = truth >= 0
    covered = connected & (counts != INFINITY)
    exact = connected & (counts == truth)
    shorter = covered & (counts < truth)
    n = int(np.count_nonzero(connected))
    c, e, s = (int(np.count_nonzero(a)) for a in (covered, exact, shorter))
    return {"connected": n, "covered": c, "exact": e, "shorter": s, "longer": c - e - s,
            "coverage": c / n if n else 0.0, "bfs_match": e / n if n else 0.0}


def backward_links(sim: Any, min_prr: float = 0.5, name: str = "hopcount", links: Links | None = None) -> list[int]:
    """Motes whose final hop count is more than one above the smallest count among the neighbours they hear
    (PRR >= ``min_prr``; ``links``: as for :func:`bfs_hops`): their parent arrow points the wrong way."""
    src, dst = links if links is not None else _links(sim, min_prr)
    counts = _counts(sim, name)
    finite = counts != INFINITY
    best = np.full(len(counts), np.inf)
    heard = finite[src]
    np.minimum.at(best, dst[heard], counts[src[heard]])
    wrong = finite & np.isfinite(best) & (counts > best + 1)
    ids = [m.id for m in sim]
    return sorted(ids[i] for i in np.flatnonzero(wrong).tolist())


Progress = Callable[[float, int, int], None]
"""``progress(simulated seconds, kernel events so far, motes with a hop count)``, called between slices of a run."""

PROGRESS_SLICE = 0.05  # simulated seconds between progress calls


def run_flood(sim: Simulation, owner: int, *, start: float = 0.5, limit: float = 120.0,
              on_start: Callable[[Simulation], None] | None = None,
              progress: Progress | None = None, state: str = "hopcount") -> FloodResult:
    """Make ``owner`` the event owner at ``start`` seconds and run until the network is quiet or ``limit``;
    ``state`` is the state variable that holds a mote's hop count (:func:`hop_count_state` reads it from a program).

    With ``progress``, the run goes in slices of :data:`PROGRESS_SLICE` simulated seconds and ``progress`` is called
    after each; the events and their order are the same as in one piece.
    """
    sim.start()
    if on_start is not None:
        on_start(sim)
    sim.inject(owner, "owner", at=start)
    last_change = [None]
    reached: set[int] = set()

    def changed(record: Any) -> None:
        if record.name == state:
            last_change[0] = record.time
            if record.value != INFINITY:
                reached.add(record.mote)

    unsubscribe = sim.bus.subscribe("mote.state", changed)
    if progress is None:
        sim.run(until=limit)
    else:
        _run_in_slices(sim, limit, lambda: progress(sim.now, sim.kernel.events_run, len(reached)))
    unsubscribe()
    hopcounts = {m.id: int(m.state.get(state, INFINITY)) for m in sim.motes.values()}
    parents = {m.id: m.parents.get(state) for m in sim.motes.values()}
    stats = sim.stats()
    heard, strong = _link_sets(sim, (0.0, 0.5))  # read once: at 65 000 motes each read is millions of links
    reach = int(np.count_nonzero(_hops(*heard, len(sim), _radio_index(sim, owner)) >= 0))
    del heard
    got = sum(1 for h in hopcounts.values() if h != INFINITY)
    degree = np.bincount(strong[0], minlength=len(sim)) if hasattr(sim.channel, "degree") else np.zeros(1)
    converge = None if last_change[0] is None else max(0.0, ticks_to_seconds(last_change[0]) - start)
    report = hopcount_report(sim, owner, min_prr=0.5, name=state, links=strong)
    return FloodResult(
        motes=len(sim), owner=owner, coverage=got / max(1, len(sim)), reachable=reach,
        mean_degree=float(np.mean(degree)) if len(degree) else 0.0, messages_sent=stats["transmissions"],
        receptions=stats["ok"], crc_losses=stats["crc"] + stats["sync"], collisions=stats["collision"],
        noise=stats["noise"], convergence_time=converge, events=stats["events"],
        sim_time=ticks_to_seconds(sim.kernel.last_event_time),
        hopcounts=hopcounts, parents=parents, backward_links=len(backward_links(sim, name=state, links=strong)),
        bfs_match=report["bfs_match"],
    )


INTEGER_KINDS = ("integer", "long", "int8", "uint8", "int16", "uint16", "int32", "uint32")


class HopCountStateError(MotesimError, ValueError):
    """A rule program in which no state variable (or not the one named) can hold the flood's hop count."""


def hop_count_state(program: Any, given: str | None = None, *, option: str = "--state") -> str:
    """The state variable of rule ``program`` that holds a mote's hop count: ``given`` (checked: an integer state
    variable), else the variable the program's ``leds display`` shows, else the one state variable a declared
    message carries, else ``hopcount``; a :class:`HopCountStateError` naming ``option`` when none fits."""
    integers = [name for name, var in program.states.items() if var.type.kind in INTEGER_KINDS]
    files = ", ".join(Path(f).name for f in program.files)
    if given is not None:
        if given not in program.states:
            raise HopCountStateError(f"{option} {given}: the rule files ({files}) have no state variable {given!r}; "
                                     f"their integer state variables: {', '.join(integers) or 'none'}")
        if given not in integers:
            raise HopCountStateError(f"{option} {given}: state variable {given!r} of {files} is a "
                                     f"{program.states[given].type.kind}, not an integer: it cannot hold a hop count")
        return given
    if program.leds in integers:
        return str(program.leds)
    carried = [name for name in integers
               if any(f.name == name for message in program.messages.values() for f in message.fields)]
    if len(carried) == 1:
        return carried[0]
    if "hopcount" in integers:
        return "hopcount"
    reason = (f"several state variables are carried by messages ({', '.join(carried)})" if carried
              else "none is shown by 'leds display' or carried by a message")
    raise HopCountStateError(f"cannot tell which state variable of {files} holds the hop count: {reason}; name it "
                             f"with {option} NAME (integer state variables: {', '.join(integers) or 'none'})")


def _run_in_slices(sim: Simulation, limit: float, report: Callable[[], None]) -> None:
    """``sim.run(until=limit)`` in slices, calling ``report()`` after each; stops early when nothing is left."""
    kernel = sim.kernel
    end = seconds_to_ticks(limit)
    step = max(1, seconds_to_ticks(PROGRESS_SLICE))
    sim.start()
    while kernel.now < end:
        kernel.run(until=min(end, kernel.now + step))
        report()
        if kernel.peek() is None:
            kernel.run(until=end)
            break
    report()


def default_owner(topology: Topology) -> int:
    """The mote farthest from the bottom-left corner (where the paper's robot starts)."""
    distance = np.hypot(topology.positions[:, 0], topology.positions[:, 1])
    return int(topology.ids[int(np.argmax(distance))])
