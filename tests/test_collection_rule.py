"""The robot's guides collection after a step: the pre-registered quiet rule's figures, the fixed period, and both
robots getting the scenario's Propagate window."""

from __future__ import annotations

from motesim.mission.firmware_choice import collection_ms, robot_firmware
from motesim.scenarios import load


def test_quiet_rule_figures_follow_window_and_radio() -> None:
    """The quiet gap and the longest period are docs/reproduction.md's: 290 / 949 ms on mica at W = 128 ms,
    1058 / 2485 ms at W = 512 ms, 278 / 548 ms on cc2420, 387 / 1866 ms on mica-padded."""
    assert collection_ms(load("rect-grid")) == (290, 949)
    assert collection_ms(load("rect-grid", ["sensors.window_ms=512"])) == (1058, 2485)
    assert collection_ms(load("rect-grid", ["radio.profile=cc2420"])) == (278, 548)
    assert collection_ms(load("rect-grid", ["radio.profile=mica-padded"])) == (387, 1866)


def test_fixed_collection_is_robot_collect() -> None:
    """``robot.collection = "fixed"`` collects for ``robot.collect`` whatever the air: the gap equals the period."""
    assert collection_ms(load("rect-grid", ["robot.collection=fixed", "robot.collect=3.0"])) == (3072, 3072)


def test_both_robots_get_the_scenario_window_and_collection() -> None:
    """The rules robot's imported Propagate uses ``sensors.window_ms`` and the quiet rule, as the reference robot."""
    scn = load("rect-grid", ["sensors.window_ms=512", "robot.firmware=rules"])
    params = robot_firmware(scn).program.params
    assert params["window"] == 512 and params["collect_quiet"] == 1058 and params["collect_period"] == 2485
    ref = robot_firmware(load("rect-grid", ["sensors.window_ms=512", "robot.firmware=reference"])).params
    assert ref["window_ms"] == 512 and ref["quiet_ms"] == 1058 and ref["collect_ms"] == 2485


def _report_gaps(*overrides: str) -> list[float]:
    from motesim.mission import Mission
    from motesim.scenarios import load as load_scenario

    mission = Mission(load_scenario("rect-grid", ("robot.firmware=reference", "run.max_time=40") + overrides), seed=1)
    times: list[int] = []
    mission.on("robot.guides", lambda rec: times.append(rec.time))
    mission.run()
    return [(b - a) / 1e10 for a, b in zip(times, times[1:])]


def test_reference_robot_quiet_collection_ends_early() -> None:
    """Between two steps' gradients the reference robot spends less time with the quiet collection than with a fixed
    period of the quiet rule's maximum: it stops collecting once the replies have died down. (On mica-padded, whose
    26-ms frames leave long quiet gaps; on the faithful mica, seed 1's replies go on to within ~50 ms of the
    maximum, so the margin there is too small to show.)"""
    quiet = _report_gaps("radio.profile=mica-padded")
    fixed = _report_gaps("radio.profile=mica-padded", "robot.collection=fixed", f"robot.collect={1866 / 1024}")
    assert quiet and fixed
    assert min(quiet) < min(fixed) - 0.3
