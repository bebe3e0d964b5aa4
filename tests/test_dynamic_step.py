"""The dynamic step size (robot.step_rule = "dynamic", rules/dynamic-step.rules and the reference robot)."""

from __future__ import annotations

import math

import pytest

from motesim.mission import Mission


@pytest.mark.parametrize("firmware", ["rules", "reference"])
def test_the_step_shrinks_on_a_sharp_turn_and_grows_while_estimates_agree(firmware: str) -> None:
    """Each force after the first (an Escape's too: it turns the robot) multiplies the step by 0.5 when it turns by
    more than 30 degrees (its bearing in the robot frame, which faces the previous force) and by 1.5 otherwise,
    within 5..20 ft; a gradient step is that long, an Escape keeps its own escape_step; a step with no upstream guide
    heard (the rules' zero force, the reference's inertia: the previous force again) is no estimate and leaves the
    step alone; both firmwares follow the rule and both change the step at least once each way."""
    m = Mission.from_scenario("fire-building", 1, ["robot.step_rule=dynamic", f"robot.firmware={firmware}",
                                                   "robot.escape_step=7"])
    forces: list[tuple[str, float, float]] = []
    m.sim.bus.subscribe("robot.force", lambda r: forces.append(
        (r.kind, math.hypot(r.dx, r.dy), abs(math.degrees(math.atan2(r.dy, r.dx))))))
    assert m.run().arrived
    step, lengths, seen, previous = 10.0, [], False, 0.0
    for i, (kind, length, turn) in enumerate(forces):
        if kind == "inertia" or (kind == "gradient" and length == 0.0):
            assert length == pytest.approx(previous if kind == "inertia" else 0.0), (i, kind)
            continue
        if seen:
            step = max(5.0, step * 0.5) if turn > 30.0 else min(20.0, step * 1.5)
        seen, previous = True, length
        assert length == pytest.approx(step if kind == "gradient" else 7.0), (i, kind)
        if kind == "gradient":
            lengths.append(length)
    assert any(b < a for a, b in zip(lengths, lengths[1:])) and any(b > a for a, b in zip(lengths, lengths[1:]))


def test_the_step_bounds_are_checked() -> None:
    """robot.step_min above robot.step_max is refused with both values named."""
    from motesim.scenarios import ScenarioError, load

    with pytest.raises(ScenarioError, match=r"robot\.step_min \(30\)"):
        load("fire-building", ["robot.step_min=30"])
