"""``motesim reproduce --only beyond``: questions the paper leaves open, judged by the verdict machinery of
:mod:`motesim.experiments.claims` and kept apart from the paper's claims (their own table of the report, run only
when named). The rules were written down (docs/anycast.md, "Experiments") before any of these runs was looked at.

* ``beyond-fleet`` -- several robots and owners (Section III's "multiple owners and multiple robots, by
  incorporating the semantics of Anycast"): two fires and three robots in the corridors, and an owner that moves.
* ``beyond-step`` -- the dynamic step size (Section V-B3's future work) against fixed steps of 5, 10, 15 and 20 ft
  on the fields of Figs. 8(a) and 9.
"""

from __future__ import annotations

from motesim.experiments import claims as C
from motesim.experiments.reproduce import BEYOND, Claim, Experiment, Rows, _col, _count, _holm, _mission

FLEET_TARGET = 0.95
"""Issue 25's target: the 3-robot, 2-owner corridors mission completes (every robot arrives) on >= 95 % of seeds."""

STEP_FIELDS = ("rect-grid", "narrow-corridor")
"""The paper's fields of the step comparison: Fig. 9 (open) and Fig. 8(a) (a narrow corner, where the paper
proposes the dynamic step against oscillation); the twisted corridors of Fig. 11 are left out for time."""
FIXED_STEPS = (5, 10, 15, 20)
DYNAMIC = "robot.step_rule=dynamic"
"""The dynamic step at the scenario keys' defaults: first step 10 ft, 5..20 ft, x0.5 beyond a 30-degree turn,
x1.5 within it."""


def _fleet(rows: Rows) -> list[Claim]:
    out = []
    k, n = _count(rows, "corridors 3 robots 2 owners", lambda r: bool(r.get("all_arrived")))
    out.append(Claim("beyond-fleet", "three robots and two owners in the corridors: every robot arrives on at least "
                     "95 % of seeds (issue 25's target)",
                     C.proportion_at_least(k, n, FLEET_TARGET, "runs where all three robots arrived"), BEYOND))
    arrived = total = 0
    for row in rows.get("corridors 3 robots 2 owners", {}).values():
        if row.get("status", "ok") == "ok" and row.get("robots"):
            arrived += int(row["robots_arrived"])
            total += int(row["robots"])
    out.append(Claim("beyond-fleet", "each robot of the three arrives on at least 95 % of its missions",
                     C.proportion_at_least(arrived, total, FLEET_TARGET, "robots that arrived"), BEYOND))
    k, n = _count(rows, "spreading fire", lambda r: bool(r.get("arrived")))
    out.append(Claim("beyond-fleet", "the robot reaches an owner that moves (0.5 ft/s) on at least 95 % of seeds",
                     C.proportion_at_least(k, n, FLEET_TARGET, "runs where the robot arrived"), BEYOND))
    return out


def _step(rows: Rows) -> list[Claim]:
    out: list[Claim] = []
    tests = (("time_to_arrive", 10, "arrives sooner than the fixed 10-ft step", "time to arrive, dynamic - fixed (s)"),
             ("messages", 10, "costs the static sensors fewer messages than the fixed 10-ft step",
              "static messages in the mission, dynamic - fixed"),
             ("oscillation", 20, "oscillates less than the fixed 20-ft step",
              "oscillation, dynamic - fixed (deg/ft)"),
             ("l_t", 20, "drives a shorter trajectory than the fixed 20-ft step", "l_t, dynamic - fixed (ft)"))
    for metric, fixed, claim, what in tests:
        out += _holm([Claim("beyond-step", f"the dynamic step {claim} ({field})",
                            C.paired_less(_col(rows, f"{field} dynamic", metric),
                                          _col(rows, f"{field} step {fixed}", metric), what), BEYOND)
                      for field in STEP_FIELDS])
    for field in STEP_FIELDS:
        k, n = _count(rows, f"{field} dynamic", lambda r: bool(r.get("arrived")))
        out.append(Claim("beyond-step", f"the dynamic step arrives on at least 95 % of seeds ({field})",
                         C.proportion_at_least(k, n, FLEET_TARGET, "runs that arrived"), BEYOND))
    return out


def _step_conditions() -> dict[str, tuple[str, tuple[str, ...], str]]:
    conditions = {}
    for field in STEP_FIELDS:
        conditions[f"{field} dynamic"] = _mission(field, DYNAMIC)
        for step in FIXED_STEPS:
            conditions[f"{field} step {step}"] = _mission(field, f"robot.step={step}.0")
    return conditions


EXPERIMENTS: tuple[Experiment, ...] = (
    Experiment("beyond-fleet", "Beyond: several robots and owners -- anycast in the corridors, an owner that moves",
               {"corridors 3 robots 2 owners": _mission("corridors-anycast"),
                "spreading fire": _mission("spreading-fire")}, _fleet,
               ("all_arrived", "robots_arrived", "owners_reached", "r0_time_to_arrive", "r1_time_to_arrive",
                "r2_time_to_arrive", "r0_l_t", "r1_l_t", "r2_l_t", "time_to_arrive", "messages", "collisions"),
               panels=("corridors 3 robots 2 owners", "spreading fire")),
    Experiment("beyond-step", "Beyond: the dynamic step size vs fixed steps of 5-20 ft",
               _step_conditions(), _step,
               ("time_to_arrive", "l_t", "oscillation", "oscillation_step", "collisions", "messages",
                "nav_messages", "steps", "arrived", "static_energy_j"),
               panels=tuple(f"{field} dynamic" for field in STEP_FIELDS)),
)
