"""Which firmware a scenario's static sensors and robot run: the rule-compiled tables or the hand-written ones."""

from __future__ import annotations

import math
from typing import Any

from motesim.nesc.component import Configuration
from motesim.scenarios import Scenario, ScenarioError


def _rules_error(what: str, exc: Exception) -> ScenarioError:
    return ScenarioError(f"{what} firmware 'rules' could not be built ({type(exc).__name__}: {exc}); "
                         f"use the hand-written 'reference' firmware")


def is_anycast(scn: Scenario) -> bool:
    """Whether the scenario lists owners or robots (``[[anycast.owners]]``, ``[[anycast.robots]]``): its sensors
    run rules/anycast.rules and its robots add rules/anycast-robot.rules (docs/anycast.md)."""
    return bool(scn["anycast.owners"] or scn["anycast.robots"])


def assigns(scn: Scenario) -> bool:
    """Whether the anycast scenario assigns owners to robots (``anycast.assign = "claims"``): its sensors run
    rules/anycast-assign.rules and its robots load rules/anycast-assign-robot.rules first (docs/anycast.md,
    "Assignment")."""
    if scn["anycast.assign"] == "none":
        return False
    if not is_anycast(scn):
        raise ScenarioError(f"anycast.assign = {scn['anycast.assign']!r} needs [[anycast.owners]] or "
                            "[[anycast.robots]]: assignment shares owners out between robots")
    return True


def sensor_firmware(scn: Scenario, cache: dict[str, Any] | None = None) -> Configuration:
    """The static sensors' firmware: ``reference`` = :class:`motesim.firmware.wavefront.FloodAppC` (Tables I + II by hand),
    ``rules`` = the rule-compiled wavefront.rules + pull.rules (``sensors.pull = false``: Table I alone); an anycast
    scenario (:func:`is_anycast`) runs anycast.rules, or anycast-assign.rules when it :func:`assigns`."""
    s = scn.section("sensors")
    pull = bool(s["pull"])
    if is_anycast(scn):
        if s["firmware"] != "rules" or not pull:
            raise ScenarioError("[[anycast.owners]] and [[anycast.robots]] need sensors.firmware = 'rules' and "
                                "sensors.pull = true: the anycast field is rules/anycast.rules (Pull included)")
        cache = {} if cache is None else cache
        if "sensor" not in cache:
            from motesim.firmware.rule_sensor import RuleSensorAppC
            from motesim.lang import load_program, paper_rules

            stem = "anycast-assign" if assigns(scn) else "anycast"
            cache["sensor"] = RuleSensorAppC(load_program(paper_rules(stem), {"window": f"{s['window_ms']} ms"}))
        anycast: Configuration = cache["sensor"]
        return anycast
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
    from motesim.firmware.wavefront import FloodAppC

    return FloodAppC(pull=pull, window_ms=s["window_ms"])


HOPCOUNT_FRAME = 16
"""Bytes of a hop-count frame: the 12-byte header, the int16 count, the CRC-16 (:mod:`motesim.radio.message`)."""
EXPECTED_NEIGHBOURS = 13
"""D in the collection bound: the paper's πr²D = 12.56 at k = 1, rounded up."""


def collection_ms(scn: Scenario) -> tuple[int, int]:
    """The robot's guides collection after a step as (quiet gap, longest period), in binary ms: the scenario's
    ``robot.collection``. ``fixed``: ``robot.collect`` both (the gap never ends it early). ``quiet`` (the rule
    pre-registered in docs/reproduction.md): gap ``G = 2 W + 2 (T_air + B_max)``, the longest silence before a reply
    still due (the robot's and the neighbour's backoffs up to W each, the query and the reply on the air, the
    radio's largest initial CSMA backoff); period ``M = 4 W + 4 D T_air``, the four backoffs of the two queries and
    two replies, and two replies to each of two queries from D neighbours carried back to back. W is
    ``sensors.window_ms``; T_air and B_max are the radio profile's."""
    r = scn.section("robot")
    if r["collection"] == "fixed":
        fixed = round(r["collect"] * 1024)
        return fixed, fixed
    from motesim.kernel.clock import TICKS_PER_SECOND
    from motesim.radio.profiles import profile_named

    profile = profile_named(scn["radio.profile"])
    per_ms = TICKS_PER_SECOND / 1024
    air = profile.air_time(HOPCOUNT_FRAME) / per_ms
    backoff = profile.init_backoff[1] * profile.backoff_unit / per_ms
    window = int(scn["sensors.window_ms"])
    return (math.ceil(2 * window + 2 * (air + backoff)),
            math.ceil(4 * window + 4 * EXPECTED_NEIGHBOURS * air))


def robot_settings(scn: Scenario, robot: dict[str, Any] | None = None) -> dict[str, Any]:
    """The ``[robot]`` section with one ``[[anycast.robots]]`` item's own keys over it."""
    r = dict(scn.section("robot"))
    if robot is not None:
        r.update({k: v for k, v in robot.items() if k in r})
    return r


def robot_firmware_name(scn: Scenario, robot: dict[str, Any] | None = None) -> str:
    """``robot.firmware`` resolved: ``auto`` is ``rules`` unless the scenario asks for what the rule files do not
    express (Eq. (1), the navigation band), then ``reference``."""
    r = robot_settings(scn, robot)
    if r["firmware"] != "auto":
        return str(r["firmware"])
    if r["gradient"] != 2 or scn["navigation.guide"] != "field" or r["guide_range"] > 0:
        return "reference"
    return "rules"


def dynamic_step(r: dict[str, Any]) -> dict[str, float] | None:
    """``robot.step_rule = "dynamic"``: the dynamic step's parameters (feet, the turn threshold as the chord
    ``2 sin(threshold / 2)`` between unit vectors), else None."""
    if r["step_rule"] != "dynamic":
        return None
    return {"first_step": float(r["step"]), "step_min": float(r["step_min"]), "step_max": float(r["step_max"]),
            "turn_chord": 2 * math.sin(math.radians(r["turn_threshold"]) / 2), "step_shrink": float(r["step_shrink"]),
            "step_grow": float(r["step_grow"])}


def robot_firmware(scn: Scenario, cache: dict[str, Any] | None = None,
                   robot: dict[str, Any] | None = None) -> Configuration:
    """The robot's firmware: ``rules`` = the rule-compiled robot.rules + escape.rules (Eq. (2) only; with
    dynamic-step.rules between them for ``robot.step_rule = "dynamic"``; in an anycast scenario anycast-robot.rules
    after them, or anycast-assign-robot.rules before them when it :func:`assigns`), ``reference`` =
    :class:`motesim.firmware.robot_reference.RobotReferenceAppC` (Tables III + IV by hand; on the anycast field it
    hears the wave too); ``auto`` (default) picks by :func:`robot_firmware_name`. ``robot``: one
    ``[[anycast.robots]]`` item."""
    r = robot_settings(scn, robot)
    name = robot_firmware_name(scn, robot)
    dynamic = dynamic_step(r)
    assign = assigns(scn)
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
        quiet_ms, collect_ms = collection_ms(scn)
        try:
            from motesim.firmware.rule_robot import RuleRobotAppC, robot_program

            settings: dict[str, Any] = {
                "step_size": f"{r['step']} ft", "escaping_step_size": f"{r['escape_step']} ft",
                "alert_threshold": r["alert"], "converge_quiet": f"{r['converge']} s",
                "collect_quiet": f"{quiet_ms} ms", "collect_period": f"{collect_ms} ms",
                "window": f"{scn['sensors.window_ms']} ms"}
            if dynamic is None and not is_anycast(scn):
                return RuleRobotAppC(robot_program(True, settings))
            from motesim.lang import load_program, paper_rules

            files = ["robot"] + (["dynamic-step"] if dynamic is not None else []) + ["escape"]
            if assign:
                files.insert(0, "anycast-assign-robot")
            elif is_anycast(scn):
                files.append("anycast-robot")
            settings.update({k: (f"{v} ft" if k.startswith(("step_m", "first")) else v)
                             for k, v in (dynamic or {}).items()})
            return RuleRobotAppC(load_program(paper_rules(*files), settings))
        except Exception as exc:
            raise _rules_error("robot", exc) from None
    if assign:
        raise ScenarioError("anycast.assign = 'claims' needs robot.firmware = 'rules' (or 'auto' with Eq. (2) and "
                            "the field): the claims are rules/anycast-assign-robot.rules, the hand-written robot "
                            "follows the nearest owner only")
    from motesim.firmware.robot_reference import RobotReferenceAppC

    quiet_ms, collect_ms = collection_ms(scn)
    return RobotReferenceAppC(step=r["step"], escape_step=r["escape_step"], alert=r["alert"],
                              equation=r["gradient"], converge_ms=round(r["converge"] * 1024),
                              collect_ms=collect_ms, quiet_ms=quiet_ms, sample_ms=max(1, round(r["sample"] * 1024)),
                              window_ms=scn["sensors.window_ms"], max_steps=r["max_steps"], dynamic=dynamic,
                              **({"anycast": True} if is_anycast(scn) else {}))
