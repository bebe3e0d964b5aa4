"""The mission's measures of issue 9 on real runs: same-end lengths, the two routing paths, message attribution,
out-of-field counted once, per-step oscillation, and output names that carry the overrides."""

from __future__ import annotations

import json
import math

import pytest

from motesim.cli.main import main
from motesim.cli.run import output_stem
from motesim.mission import Mission
from motesim.scenarios import load


@pytest.fixture(scope="module")
def rect_run() -> tuple[Mission, object]:
    mission = Mission(load("rect-grid", ["robot.firmware=reference"]), seed=3)
    return mission, mission.run()


def test_lengths_to_the_same_end(rect_run) -> None:  # type: ignore[no-untyped-def]
    """l_t_owner adds the distance left to the owner; the routing path cut at its first hop-1 sensor is shorter."""
    mission, m = rect_run
    assert m.arrived
    assert m.l_t_owner == pytest.approx(m.l_t + m.final_distance)
    assert m.ratio_owner == pytest.approx(m.l_t_owner / m.l_r)
    assert 0 < m.l_r_hop1 < m.l_r
    ox, oy = mission.sim.motes[mission.owner].position
    assert m.final_distance == pytest.approx(math.hypot(mission.robot.x - ox, mission.robot.y - oy))


def test_the_etx_path_runs_from_the_trees_first_parent_to_the_owner(rect_run) -> None:  # type: ignore[no-untyped-def]
    """The ETX path exists, starts where the tree path starts (robot, then its first parent), ends at the owner."""
    mission, m = rect_run
    from motesim.mission.metrics import etx_path, routing_path

    etx = etx_path(mission.built, mission.observer)
    tree = routing_path(mission.built, mission.observer)
    assert etx is not None and etx[0] == tree[0] and etx[1][0] == tree[1][0] and etx[-1][0] == mission.owner
    assert m.l_etx is not None and m.l_etx > 0 and m.etx_hops == len(etx) - 1


def test_messages_split_into_replies_and_flood_traffic(rect_run) -> None:  # type: ignore[no-untyped-def]
    """Replies to the robot are part of the mission's messages; flood traffic counts the rest of the run."""
    _, m = rect_run
    assert 0 < m.nav_messages <= m.messages
    assert m.flood_messages >= m.flood_messages_before > 0
    assert m.flood_messages == m.flood_messages_before + (m.messages - m.nav_messages)


def test_oscillation_per_step_and_guide_diagnostics(rect_run) -> None:  # type: ignore[no-untyped-def]
    """Per-step oscillation is the per-foot index times feet per step; the guide counts are consistent."""
    _, m = rect_run
    moving = m.steps  # no escapes and no zero forces in an open field
    assert m.oscillation_step == pytest.approx(m.oscillation * m.l_t / (moving - 1))
    assert 0 < m.upstream_per_step <= m.guides_per_step
    assert 0 <= m.lost_reliable <= m.reliable_per_step
    assert m.misleading_share is not None and 0 <= m.misleading_share <= 1
    assert 0 <= m.direction_error <= 180


def test_out_of_field_is_counted_once_per_position() -> None:
    """A robot stranded outside the field drives its previous force with no guide: each such step is one event,
    not two (no guide heard and no link are the same position)."""
    mission = Mission(load("stray", ["robot.firmware=reference", "robot.stray_x=400.0", "robot.stray_y=5.0",
                                     "field.width=450.0", "run.max_time=200.0", "robot.max_steps=12"]), seed=1)
    m = mission.run()
    steps = mission.observer.mission_steps()
    uncovered = sum(1 for s in steps if not s.covered)
    assert uncovered > 0
    assert m.out_of_field == uncovered + (0 if mission.observer.covered() else 1)
    assert m.out_of_field <= m.steps + 1


def test_output_names_carry_the_overrides_and_nothing_else() -> None:
    """Figures of runs with different settings get different names; nothing in a name can leave the folder."""
    assert output_stem("rect-grid", ["radio.k=1.3", "robot.step = 15"], 4) == "rect-grid-radio.k=1.3-robot.step=15-seed4"
    assert output_stem("rect-grid", [], 1) == "rect-grid-seed1"
    assert "/" not in output_stem("../../etc", ["x.y=../z"], 1) and ".." not in output_stem("../x", [], 1)
    long = output_stem("s", [f"robot.step={i}" for i in range(40)], 2)
    assert len(long) < 120 and long.endswith("-seed2")


def test_flood_json_is_machine_readable(capsys: pytest.CaptureFixture[str]) -> None:
    """``motesim flood --json`` prints one JSON object with the measures and every mote's hop count."""
    assert main(["flood", "--json", "--seed", "2"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["coverage"] == 1.0 and data["rejected"] == 0 and len(data["hopcounts"]) == 100
    assert data["hopcounts"][str(data["owner"])] == 0


def test_the_mission_counts_frames_not_the_acks_mica_puts_on_the_air() -> None:
    """Under mica every receiver's ack is a radio.tx record (AM type -1); the mission's messages are the static
    sensors' frames alone, so they equal an independent count of non-ack frames inside the mission."""
    mission = Mission(load("rect-grid", ["robot.firmware=reference", "radio.profile=\"mica\""]), seed=3)
    sent: list[tuple[int, int, int]] = []
    mission.sim.bus.subscribe("radio.tx", lambda rec: sent.append((rec.time, rec.mote, rec.am_type)))
    m = mission.run()
    obs = mission.observer
    static = set(mission.static_ids)
    inside = [r for r in sent if r[1] in static and obs.start_time <= r[0] and r[0] < obs.end_time]
    assert any(am == -1 for _, _, am in inside)  # acks were on the air ...
    assert m.messages == sum(1 for _, _, am in inside if am != -1)  # ... and are not counted as messages
