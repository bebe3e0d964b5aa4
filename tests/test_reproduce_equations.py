"""Figs. 9-12 run with both equations: every trajectory condition has an Eq. (1) twin, the paper's table judges
Eq. (2) only, and the Eq. (1) claims (same rules) and the paired Eq. (2) vs Eq. (1) comparison are stricter checks."""

from __future__ import annotations

import pytest

from motesim.experiments import claims as C
from motesim.experiments.reproduce import EQ1, EXPERIMENTS, K_VALUES, PAPER, STRICT
from motesim.mission.firmware_choice import robot_firmware_name
from motesim.scenarios import load

BY_NAME = {e.name: e for e in EXPERIMENTS}
GRIDS = {"fig9-10": ("rect-grid", "rect-disturbed"), "fig11-12": ("corridors-grid", "corridors-disturbed")}


@pytest.mark.parametrize("name", sorted(GRIDS))
def test_every_trajectory_condition_has_an_eq1_twin(name: str) -> None:
    """Each grid and k runs with Eq. (2) on the rules robot and with Eq. (1) on the reference robot, the overrides
    otherwise the same."""
    conditions = BY_NAME[name].conditions
    assert len(conditions) == 2 * len(GRIDS[name]) * len(K_VALUES)
    for grid in GRIDS[name]:
        for k in K_VALUES:
            scn2, own2, kind2 = conditions[f"{grid} k={k}"]
            scn1, own1, kind1 = conditions[f"{grid} k={k}{EQ1}"]
            assert (scn1, kind1) == (scn2, kind2) == (grid, "mission")
            assert own1 == (*own2, "robot.gradient=1") and not any("gradient" in o for o in own2)
            eq2, eq1 = load(scn2, list(own2)), load(scn1, list(own1))
            assert (eq2["robot.gradient"], robot_firmware_name(eq2)) == (2, "rules")
            assert (eq1["robot.gradient"], robot_firmware_name(eq1)) == (1, "reference")
    assert all(EQ1 not in label for label in BY_NAME[name].panel_labels())


def _rows(eq2_shorter: bool, eq1_shorter: bool) -> dict[str, dict[int, dict[str, object]]]:
    """Constructed rect rows: 40 seeds per condition, l_t 20-ft below (or above) l_r with a little spread."""
    rows: dict[str, dict[int, dict[str, object]]] = {}
    for grid in GRIDS["fig9-10"]:
        for k in K_VALUES:
            for suffix, shorter in (("", eq2_shorter), (EQ1, eq1_shorter)):
                rows[f"{grid} k={k}{suffix}"] = {
                    s: {"status": "ok", "l_r": 150.0 + s % 3, "l_t": 150.0 + (-20.0 if shorter else 20.0) + s % 5,
                        "l_t_owner": 160.0 + s % 5, "l_etx": 160.0, "route_hops": 9 + s % 2}
                    for s in range(21, 61)}
    return rows


def test_the_paper_table_judges_eq2_and_eq1_is_a_stricter_check() -> None:
    """With Eq. (2) constantly shorter and Eq. (1) constantly longer, the paper's "constantly shorter" rows are
    reproduced and name no equation; the same rows on Eq. (1) are refuted in the stricter table; Eq. (2)'s
    trajectory is shorter than Eq. (1)'s by the paired rule."""
    claims = BY_NAME["fig9-10"].judge(_rows(True, False))
    paper = [c for c in claims if c.table == PAPER and "constantly shorter" in c.paper]
    eq1 = [c for c in claims if c.table == STRICT and "constantly shorter" in c.paper]
    assert len(paper) == len(eq1) == 6
    assert all("Eq. (1)" not in c.paper and c.verdict.verdict == C.REPRODUCED for c in paper)
    assert all(c.paper.endswith(", Eq. (1))") and c.verdict.verdict == C.REFUTED for c in eq1)
    versus = [c for c in claims if c.paper.startswith("Eq. (2)'s trajectory is shorter")]
    assert len(versus) == 6 and all(c.table == STRICT and c.verdict.verdict == C.REPRODUCED for c in versus)
    assert not any(c.table == PAPER and "Eq. (1)" in c.paper for c in claims)
    swapped = BY_NAME["fig9-10"].judge(_rows(False, True))
    assert all(c.verdict.verdict == C.REFUTED for c in swapped if c.paper.startswith("Eq. (2)'s trajectory"))
