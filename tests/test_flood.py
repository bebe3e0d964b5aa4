"""The hand-written flood (Table I, optionally with Table II's Pull) over the emulated radio."""

from __future__ import annotations

from motesim.firmware.wavefront import INFINITY, FloodAppC
from motesim import UnitDiskChannel, grid
from motesim.experiments.flood import bfs_hops, build_flood, make_topology, run_flood


def test_flood_gives_every_reachable_mote_its_bfs_hop_count_on_a_perfect_channel() -> None:
    """On a loss-free unit-disk grid every mote gets a hop count equal to its BFS hop distance from the owner."""
    topology = grid(8, 8, 10.0)
    sim = build_flood(topology, FloodAppC, channel=UnitDiskChannel(10.5), seed=3, profile="cc2420")
    result = run_flood(sim, owner=0)
    bfs = bfs_hops(sim, 0)
    assert result.coverage == 1.0
    assert all(result.hopcounts[m] == bfs[m] for m in bfs)
    assert result.hopcounts[63] == 14
    assert result.parents[0] is None and all(result.parents[m] is not None for m in range(1, 64))


def test_flood_covers_the_paper_grid_under_the_empirical_channel() -> None:
    """On the paper's 10 x 10 grid at k = 1 with the mica radio, every mote gets a hop count and the owner 0."""
    sim = build_flood(make_topology("grid", 100), FloodAppC, k=1.0, seed=1)
    result = run_flood(sim, owner=99)
    assert result.coverage == 1.0
    assert result.hopcounts[99] == 0
    assert max(result.hopcounts.values()) < 12
    assert result.convergence_time is not None and result.convergence_time < 20


def test_unreachable_motes_keep_infinity() -> None:
    """A mote out of everyone's range never gets a hop count and coverage reports it."""
    topology = grid(3, 1, 10.0)
    sim = build_flood(topology, FloodAppC, channel=UnitDiskChannel(10.5), seed=3)
    sim.add_mote(50, 500.0, 500.0, FloodAppC())
    result = run_flood(sim, owner=0)
    assert result.hopcounts[50] == INFINITY
    assert result.coverage == 0.75 and result.reachable == 3


def test_pull_rule_repairs_backward_links() -> None:
    """Over 6 seeds on the k = 1.15 grid, Pull leaves no more backward links than the plain wavefront."""
    plain, pulled = 0, 0
    for seed in range(6):
        for pull in (False, True):
            sim = build_flood(make_topology("grid", 100), lambda: FloodAppC(pull=pull), k=1.15, seed=seed)
            backward = run_flood(sim, owner=99).backward_links or 0
            if pull:
                pulled += backward
            else:
                plain += backward
    assert pulled <= plain


def test_a_run_in_progress_slices_has_the_same_events_and_result_as_one_piece() -> None:
    """run_flood with a progress callback runs the same kernel events and ends in the same state, and the callback
    sees simulated time, event counts and reached motes grow to the final figures."""
    plain = build_flood(make_topology("disturbed-grid", 64, seed=5), FloodAppC, k=1.0, seed=5)
    one = run_flood(plain, owner=63)
    seen: list[tuple[float, int, int]] = []
    sliced = build_flood(make_topology("disturbed-grid", 64, seed=5), FloodAppC, k=1.0, seed=5)
    two = run_flood(sliced, owner=63, progress=lambda t, e, r: seen.append((t, e, r)))
    assert one.metrics() == two.metrics() and one.hopcounts == two.hopcounts and one.parents == two.parents
    assert len(seen) > 10 and [s[0] for s in seen] == sorted(s[0] for s in seen)
    assert seen[-1][1] == two.events and seen[-1][2] == round(two.coverage * 64)


def test_flood_measures_agree_with_a_plain_breadth_first_search_of_the_link_graph() -> None:
    """run_flood's link-graph measures (read once as arrays) equal a dictionary BFS over link_graph on a lossy grid."""
    from collections import deque

    from motesim.experiments.flood import link_graph

    sim = build_flood(make_topology("disturbed-grid", 144, seed=2), FloodAppC, k=1.0, seed=2)
    result = run_flood(sim, owner=143)
    for min_prr in (0.0, 0.5):
        graph, hops, todo = link_graph(sim, min_prr), {143: 0}, deque([143])
        while todo:
            node = todo.popleft()
            for nxt in graph[node]:
                if nxt not in hops:
                    hops[nxt] = hops[node] + 1
                    todo.append(nxt)
        assert bfs_hops(sim, 143, min_prr) == hops
    strong, heard = link_graph(sim, 0.5), link_graph(sim, 0.0)
    assert result.reachable == len(bfs_hops(sim, 143, 0.0)) and result.reachable > 100
    assert result.mean_degree == sum(len(v) for v in strong.values()) / 144
    exact = sum(1 for m, h in bfs_hops(sim, 143).items() if result.hopcounts[m] == h)
    assert result.bfs_match == exact / len(bfs_hops(sim, 143))
    assert sum(len(v) for v in heard.values()) > sum(len(v) for v in strong.values())


def test_rule_flood_motes_keep_no_bindings_of_finished_rules_and_share_port_classes() -> None:
    """After a rule flood no finished rule instance keeps its last firing's bindings (they are a shared read-only
    empty mapping), and all motes' ports of one name are instances of one slot class with no dictionary."""
    import pytest

    from motesim.firmware.rule_sensor import RuleSensorAppC
    from motesim.lang.runtime import RuleEngineC

    program = RuleSensorAppC.paper().program
    sim = build_flood(grid(6, 6, 20.0), lambda: RuleSensorAppC(program), k=1.0, seed=2)
    assert run_flood(sim, owner=0).coverage == 1.0
    engines = [c for m in sim.motes.values() if m.wiring for c in m.wiring.components if isinstance(c, RuleEngineC)]
    finished = [i for e in engines for i in e._instances if not i.running]
    assert len(finished) == len(engines) * len(program.rules)
    assert len({id(i.locals) for i in finished}) == 1 and not finished[0].locals
    with pytest.raises(TypeError):
        finished[0].locals["x"] = 1  # type: ignore[index]
    ports = [e.Boot for e in engines]
    assert len({type(p) for p in ports}) == 1 and not hasattr(ports[0], "__dict__")
