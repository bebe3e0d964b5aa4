"""Which firmware a scenario's static sensors and robot run: the rule-compiled tables or the hand-written ones."""

from __future__ import annotations

from typing import Any

from motesim.nesc.component import Configuration
from motesim.scenarios import Scenario, ScenarioError


def _rules_error(what: str, exc: Exception) -> ScenarioError:
    return ScenarioError(f"{what} firmware 'rules' could not be built ({type(exc).__name__}: {exc}); "
                         f"use the hand-written 'reference' firmware")


def sensor_firmware(scn: Scenario, cache: dict[str, Any] | None = None) -> Configuration:
    """The static sensors' firmware: ``reference`` = :class:`motesim.firmware.flood.FloodAppC` (Tables I + II by hand),
    ``rules`` = the rule-compiled wavefront.rules + pull.rules (``sensors.pull = false``: Table I alone)."""
    s = scn.section("sensors")
    pull = bool(s["pull"])
    if s["firmware"] == "rules":
        cache = {} if cache is None else cache
        try:
            if "sensor" not in cache:
                from motesim.firmware.rule_sensor import RuleSensorAppC
                from motesim.lang import load_program, paper_rules

                files = paper_rules("wavefront", "pull") if pull else paper_rules("wavefront")
                program = load_program(files, {"window": f"{s['window_ms']} ms"})
                cache["sensor"] = RuleSensorAppC(program)
            sensor: Configuration = cache["sensor"]
            return sensor
        except ScenarioError:
            raise
        except Exception as exc:  # the rule language reports its own errors; say which firmware failed
            raise _rules_error("sensors", exc) from None
    from motesim.firmware.flood import FloodAppC

    return FloodAppC(pull=pull, window_ms=s["window_ms"])


def robot_firmware_name(scn: Scenario) -> str:
    """``robot.firmware`` resolved: ``auto`` is ``rules`` unless the scenario asks for what the rule files do not
    express (Eq. (1), the navigation band), then ``reference``."""
    r = scn.section("robot")
    if r["firmware"] != "auto":
        return str(r["firmware"])
    if r["gradient"] != 2 or scn["navigation.guide"] != "field" or r["guide_range"] > 0:
        return "reference"
    return "rules"


def robot_firmware(scn: Scenario, cache: dict[str, Any] | None = None) -> Configuration:
    """The robot's firmware: ``rules`` = the rule-compiled robot.rules + escape.rules (Eq. (2) only),
    ``reference`` = :class:`motesim.firmware.robot_reference.RobotReferenceAppC` (Tables III + IV by hand); ``auto``
    (default) picks by :func:`robot_firmware_name`."""
    r = scn.section("robot")
    name = robot_firmware_name(scn)
    if name == "rules" and scn["navigation.guide"] != "field":
        raise ScenarioError("navigation.guide = 'band' needs robot.firmware = 'reference' (or 'auto'): the band "
                            "filter is part of the hand-written robot")
    if name == "rules":
        if r["guide_range"] > 0:
            raise ScenarioError("robot.guide_range (an oracle ablation) needs robot.firmware = 'reference' (or "
                                "'auto')")
        if r["gradient"] != 2:
            raise ScenarioError("robot.gradient = 1 (Eq. 1) needs robot.firmware = 'reference': robot.rules "
                                "computes the gradient by equation 2")
        try:
            from motesim.firmware.rule_robot import RuleRobotAppC, robot_program

            program = robot_program(True, {
                "step_size": f"{r['step']} ft", "escaping_step_size": f"{r['escape_step']} ft",
                "alert_threshold": r["alert"], "converge_quiet": f"{r['converge']} s",
                "collect_period": f"{r['collect']} s"})
            return RuleRobotAppC(program)
        except Exception as exc:
            raise _rules_error("robot", exc) from None
    from motesim.firmware.robot_reference import RobotReferenceAppC

    return RobotReferenceAppC(step=r["step"], escape_step=r["escape_step"], alert=r["alert"],
                              equation=r["gradient"], converge_ms=round(r["converge"] * 1024),
                              collect_ms=round(r["collect"] * 1024), sample_ms=max(1, round(r["sample"] * 1024)),
                              window_ms=scn["sensors.window_ms"], max_steps=r["max_steps"])
