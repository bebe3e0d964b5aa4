"""Several owners and robots (docs/anycast.md): the anycast field, the owners' schedule, per-robot results."""

from __future__ import annotations

import pytest

from motesim.lang.runtime import RuleEngineC
from motesim.mission import Mission
from motesim.mission.anycast import fleet_row
from motesim.scenarios import ScenarioError, from_dict

INFINITY = 0x7FFF


def _field(owners: list[dict], robots: list[dict] | None = None, **run: float) -> Mission:
    raw = {"run": {"max_time": 120.0, **run}, "field": {"width": 60.0, "height": 60.0},
           "topology": {"kind": "grid", "columns": 6, "rows": 6, "spacing": 10.0},
           "anycast": {"owners": owners, "robots": robots or [{"x": 55.0, "y": 55.0}]}}
    return Mission(from_dict(raw, "anycast-test"), seed=2)


def _sensors(m: Mission, name: str) -> dict[int, object]:
    return {i: m.sim.motes[i].state.get(name) for i in m.static_ids if m.sim.motes[i].on}


def test_sensors_keep_the_count_to_the_nearest_owner() -> None:
    """With two owners in opposite corners every sensor ends with a finite count leading to one of them, and the
    sensors next to each owner lead to that owner."""
    m = _field([{"x": 0.0, "y": 0.0}, {"x": 50.0, "y": 50.0}], [{"x": 25.0, "y": 1.0, "start": 200.0}])
    m.sim.run(until=30.0)
    a, b = m.owners
    nearest, counts = _sensors(m, "nearest"), _sensors(m, "hopcount")
    assert all(c != INFINITY for c in counts.values())
    assert set(nearest.values()) == {a, b}
    assert (counts[a], counts[b]) == (0, 0)
    assert nearest[1] == a and nearest[a + 6] == a and nearest[b - 1] == b and nearest[b - 6] == b


def test_a_later_owner_takes_over_the_sensors_nearer_to_it() -> None:
    """An owner that appears after the field settled lowers the counts around it (counts only fall within an
    epoch): the sensor next to it leads to it at count 1, with no new epoch."""
    m = _field([{"x": 0.0, "y": 0.0}, {"x": 50.0, "y": 50.0, "start": 25.0}],
               [{"x": 25.0, "y": 1.0, "start": 200.0}])
    m.sim.run(until=20.0)
    a, b = m.owners
    assert set(_sensors(m, "nearest").values()) == {a}
    m.sim.run(until=50.0)
    assert _sensors(m, "nearest")[b - 1] == b and _sensors(m, "hopcount")[b - 1] == 1
    assert set(_sensors(m, "epoch").values()) == {0}


def test_an_owner_that_ceases_starts_an_epoch_that_withdraws_its_counts() -> None:
    """When an owner ceases its counts cannot rise within the epoch: the next epoch replaces them, and afterwards
    every sensor is in epoch 1 and leads to the owner that remains."""
    m = _field([{"x": 0.0, "y": 0.0, "end": 20.0}, {"x": 50.0, "y": 50.0}], [{"x": 25.0, "y": 1.0, "start": 200.0}])
    m.sim.run(until=18.0)
    a, b = m.owners
    assert _sensors(m, "nearest")[1] == a
    m.sim.run(until=50.0)
    assert set(_sensors(m, "epoch").values()) == {1}
    assert set(_sensors(m, "nearest").values()) == {b}
    assert _sensors(m, "hopcount")[a] > 0


def test_a_moving_owner_hands_over_from_sensor_to_sensor() -> None:
    """A phenomenon moving along a row is owned in turn by the sensors nearest to it: the schedule alternates
    unowned/owner at each handover, and after the last one every sensor leads to the last owner."""
    m = _field([{"x": 50.0, "y": 50.0, "to_x": 30.0, "to_y": 50.0, "speed": 1.0}],
               [{"x": 25.0, "y": 1.0, "start": 200.0}])
    plan = m.built.plan
    assert plan is not None and [e[2] for e in plan.events] == ["owner", "unowned", "owner", "unowned", "owner"]
    m.sim.run(until=60.0)
    assert set(_sensors(m, "nearest").values()) == {plan.motes[-1]}
    assert set(_sensors(m, "epoch").values()) == {2}


def test_a_robots_query_repairs_counts_that_missed_the_wave() -> None:
    """Sensors whose counts stayed too high (they missed every copy of a wave, as in the corridors when a later
    owner's flood is lost) are corrected once a robot queries near them: a neighbour that overhears a reply two
    larger than its count announces its wave, and the stale sensors take it (without that they keep the count)."""
    m = _field([{"x": 0.0, "y": 0.0}], [{"x": 55.0, "y": 30.0, "start": 40.0}])
    m.sim.run(until=30.0)
    far = [i for i in m.static_ids if i % 6 >= 4]
    engines = {i: next(c for c in m.sim.motes[i].wiring.components if isinstance(c, RuleEngineC)) for i in far}
    truth = {i: e.vars["hopcount"] for i, e in engines.items()}
    for i, e in engines.items():
        e.vars["hopcount"] = truth[i] + 4                 # stale: no wave of the field will come again
    m.sim.run(until=39.0)
    assert all(e.vars["hopcount"] == truth[i] + 4 for i, e in engines.items())   # quiet until the robot queries
    m.sim.run(until=50.0)
    assert all(e.vars["hopcount"] <= truth[i] + 1 for i, e in engines.items())


def test_robots_pick_the_nearest_owner_and_report_per_robot_rows() -> None:
    """Two robots in opposite corners of a field with an owner in each corner go each to the owner on its side;
    the row has one set of columns per robot, and a robot that starts late still finds the field."""
    m = _field([{"x": 0.0, "y": 0.0}, {"x": 50.0, "y": 50.0}],
               [{"x": 5.0, "y": 20.0, "heading": 0.0}, {"x": 55.0, "y": 30.0, "start": 40.0}])
    m.run()
    a, b = m.owners
    row = fleet_row(m)
    assert row["robots"] == 2 and row["all_arrived"]
    assert (row["r0_owner"], row["r1_owner"]) == (a, b)
    assert row["r1_mission_start"] >= 40.0
    assert row["owners_reached"] == 2 and not row["shared_owner"]


def test_bad_anycast_items_are_refused() -> None:
    """An owner outside the field, a robot whose end precedes its start and an unknown key name the item."""
    with pytest.raises(ScenarioError, match=r"anycast\.owners\.0\.x"):
        from_dict({"anycast": {"owners": [{"x": 500.0}]}})
    with pytest.raises(ScenarioError, match=r"anycast\.robots\.0\.end"):
        from_dict({"anycast": {"robots": [{"start": 10.0, "end": 5.0}]}})
    with pytest.raises(ScenarioError, match="unknown key"):
        from_dict({"anycast": {"robots": [{"speed": 3.0}]}})


def test_cease_to_be_an_event_owner_is_the_unowned_event(rule_mote) -> None:  # type: ignore[no-untyped-def]
    """'cease to be an event owner' fires on the external event 'unowned' only, and prints back as written."""
    from motesim.lang.printer import print_term
    from motesim.lang import ast as A

    m = rule_mote("integer n := 0.\ndefrule On : become an event owner => n := 1.\n"
                  "defrule Off : cease to be an event owner => n := 2.\n")
    m.owner().assert_state(n=1)
    m.sim.inject(m.id, "unowned")
    m.sim.run(0.0)
    m.assert_state(n=2)
    assert print_term(A.OwnerTrigger(ceased=True)) == "cease to be an event owner"


def test_the_field_figure_draws_each_further_robot_in_its_own_colour() -> None:
    """Further robots' trajectories are drawn with their labels, in distinct colours none of which is the first
    robot's red."""
    from matplotlib.colors import to_rgb

    from motesim.plot import FieldFigure, plot_field

    figure = FieldFigure(ids=[0, 1], positions=[(0.0, 0.0), (10.0, 0.0)], trajectory=[(0.0, 0.0), (5.0, 5.0)],
                         trajectories=[("robot B", [(1.0, 1.0), (2.0, 3.0)]), ("robot C", [(4.0, 1.0), (2.0, 1.0)])])
    fig = plot_field(figure)
    lines = {line.get_label(): to_rgb(line.get_color()) for line in fig.axes[0].get_lines()}
    colours = {lines["robot trajectory"], lines["robot B"], lines["robot C"]}
    assert len(colours) == 3 and to_rgb("red") == lines["robot trajectory"]
