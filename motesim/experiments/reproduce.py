"""``motesim reproduce``: every experiment of the paper's Sections IV-VI, and the ablations behind the trajectory
gap, run as one sweep and judged claim by claim.

An :class:`Experiment` names its runs (a scenario, conditions as ``--set`` overrides, a kind) and a judge that turns
the rows into :class:`Claim` s: the paper's words, motesim's figure, and a verdict computed by a rule of
:mod:`motesim.experiments.claims`. :func:`reproduce` runs all runs through :func:`~motesim.experiments.sweep.run_sweep`
(so a rerun skips finished runs and a cluster can share the work) and writes ``report.md`` and ``report.html``
with the figures.
"""

from __future__ import annotations

import base64
import html
import io
import math
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Sequence

from motesim.experiments import claims as C
from motesim.experiments.spec import RunSpec
from motesim.experiments.store import ResultStore
from motesim.experiments.sweep import run_sweep
from motesim.safeio import open_output, write_bytes, write_text

K_VALUES = ("1.0", "1.15", "1.3")
PAPER_DEGREE = {"1.0": 12.56, "1.15": 10.9, "1.3": 7.44}
Rows = dict[str, dict[int, dict[str, Any]]]
"""Condition label -> seed -> row."""


PAPER, STRICT, ABLATION, BEYOND = "paper", "strict", "ablation", "beyond"
TABLES = {PAPER: "The paper's claims", STRICT: "motesim's stricter checks (tests the paper does not make)",
          ABLATION: "Ablations (explanations, not claims)",
          BEYOND: "Beyond the paper (questions it leaves open; not its claims)"}


@dataclass(frozen=True)
class Claim:
    experiment: str
    paper: str
    verdict: C.Verdict
    table: str = PAPER
    """:data:`PAPER` (the paper's words), :data:`STRICT` (motesim's own stricter test) or :data:`ABLATION`."""


def _holm(claims: list[Claim]) -> list[Claim]:
    """Holm-Bonferroni across one claim's conditions (:func:`motesim.experiments.claims.holm`)."""
    adjusted = C.holm([c.verdict for c in claims])
    return [Claim(c.experiment, c.paper, v, c.table) for c, v in zip(claims, adjusted)]


@dataclass(frozen=True)
class Experiment:
    """Runs: ``conditions`` maps a label to (scenario, overrides, kind); ``judge`` makes the claims."""

    name: str
    title: str
    conditions: Mapping[str, tuple[str, tuple[str, ...], str]]
    judge: Callable[[Rows], list[Claim]]
    metrics: tuple[str, ...] = ()
    ablation: bool = False
    panels: tuple[str, ...] | None = None
    """The conditions drawn as paper-style figures (seed 1); None: the first condition."""

    def panel_labels(self) -> list[str]:
        return list(self.panels) if self.panels is not None else list(self.conditions)[:1]

    @property
    def short_title(self) -> str:
        """The title before its ``--`` (``Figs. 9-10``)."""
        return self.title.split(" -- ")[0]

    def specs(self, seeds: Sequence[int]) -> list[tuple[str, RunSpec]]:
        return [(label, RunSpec(scn, overrides, seed, kind)) for label, (scn, overrides, kind) in
                self.conditions.items() for seed in seeds]


def drop_reason(row: dict[str, Any]) -> str | None:
    """Why a run is left out of every test, or None: it did not finish, or it is a mission whose robot never heard
    the flood (no trajectory and no routing path)."""
    status = row.get("status", "ok")
    if status != "ok":
        return f"{status}: {row.get('error') or 'no result'}"
    if "l_t" in row and not row.get("l_t") and not row.get("l_r"):
        return "the robot never heard the flood (l_t = l_r = 0)"
    return None


def _col(rows: Rows, label: str, metric: str) -> dict[int, float | None]:
    return {seed: (row.get(metric) if drop_reason(row) is None else None)
            for seed, row in rows.get(label, {}).items()}


def _count(rows: Rows, label: str, test: Callable[[dict[str, Any]], bool]) -> tuple[int, int]:
    done = [row for row in rows.get(label, {}).values() if drop_reason(row) is None]
    return sum(1 for row in done if test(row)), len(done)


# -- the experiments ----------------------------------------------------------------------------------------
def _fig3(rows: Rows) -> list[Claim]:
    out = _holm([Claim("fig3", f"Pull reduces backward links, Fig. 3(b) vs 3(a) (regular grid, k = {k})",
                       C.paired_less(_col(rows, f"pull k={k}", "backward_links"),
                                     _col(rows, f"no pull k={k}", "backward_links"),
                                     "backward links, with Pull - without")) for k in K_VALUES])
    for k in K_VALUES:
        n_full, n = _count(rows, f"pull k={k}", lambda r: r["coverage"] >= 1.0)
        out.append(Claim("fig3", f"with Pull the flood covers every reachable sensor (k = {k})",
                         C.proportion_at_least(n_full, n, 1.0, "runs with full coverage")))
    return out


DEGREE_DECLARED = "mean_degree_symmetric_interior"
"""The degree the verdict is on (docs/reproduction.md): links of PRR >= 0.5 both ways ("the symmetric topology"),
motes 25 ft or more inside the border (πr²D has no edge effect)."""
DEGREE_ALSO = (("all motes", "mean_degree"), ("interior", "mean_degree_interior"),
               ("symmetric", "mean_degree_symmetric"))


def _degree(rows: Rows) -> list[Claim]:
    out = []
    falls = []
    for grid in ("rect-grid", "rect-disturbed"):
        for k in K_VALUES:
            label = f"{grid} k={k}"
            values = [v for v in _col(rows, label, DEGREE_DECLARED).values() if v is not None]
            also = "; ".join(f"{name} {C.mean_interval(list(_col(rows, label, metric).values()))}"
                             for name, metric in DEGREE_ALSO)
            out.append(Claim("degree", f"node degree d = πr²D = {PAPER_DEGREE[k]} at k = {k} ({grid})",
                             C.within(values, PAPER_DEGREE[k], 0.15,
                                      "mean degree over symmetric links (PRR >= 0.5 both ways) of the motes 25 ft "
                                      "or more inside the border", also)))
        falls.append(Claim("degree", f"degree falls as k grows ({grid}, k = 1.3 vs 1)",
                           C.paired_less(_col(rows, f"{grid} k=1.3", DEGREE_DECLARED),
                                         _col(rows, f"{grid} k=1.0", DEGREE_DECLARED), "degree, k=1.3 - k=1")))
    return out + _holm(falls)


SHARE_BOUND = 0.9
""""Constantly": the share of runs in which the trajectory is the shorter, at least this."""


EQ1 = " eq1"
"""The label suffix of a trajectory condition run with Eq. (1) (``robot.gradient=1``) instead of the paper's Eq. (2)."""


def _trajectory_conditions(grids: Sequence[str], *extra: str) -> dict[str, tuple[str, tuple[str, ...], str]]:
    """Each grid at each k with Eq. (2) (the paper's, ``{grid} k={k}``) and with Eq. (1) (``{grid} k={k} eq1``)."""
    conditions = {f"{g} k={k}": _mission(g, f"radio.k={k}", *extra) for g in grids for k in K_VALUES}
    conditions.update({f"{g} k={k}{EQ1}": _mission(g, f"radio.k={k}", *extra, "robot.gradient=1")
                       for g in grids for k in K_VALUES})
    return conditions


def _both_equations(rows: Rows, grids: Sequence[str], shorter: bool, name: str) -> list[Claim]:
    """The paper's claims of Figs. 9-12 judged on Eq. (2), the equation of its experiments (its table); the same
    claims by the same rules on Eq. (1) (motesim's stricter checks, their own Holm families); and Eq. (2)'s
    trajectory against Eq. (1)'s, paired by seed (stricter checks, Holm across the conditions)."""
    out = _smooth(rows, grids, shorter, name)
    for c in _smooth(rows, grids, shorter, name, EQ1):
        assert c.paper.endswith(")"), c.paper
        out.append(Claim(c.experiment, c.paper[:-1] + ", Eq. (1))", c.verdict, STRICT))
    out += _holm([Claim(name, f"Eq. (2)'s trajectory is shorter than Eq. (1)'s ({grid}, k = {k})",
                        C.paired_less(_col(rows, f"{grid} k={k}", "l_t"), _col(rows, f"{grid} k={k}{EQ1}", "l_t"),
                                      "l_t, Eq. (2) - Eq. (1) (ft)"), STRICT) for grid in grids for k in K_VALUES])
    return out


def _smooth(rows: Rows, grids: Sequence[str], shorter: bool, name: str, suffix: str = "") -> list[Claim]:
    """The claims of Figs. 9-10 (``shorter``) or 11-12 on the conditions ``{grid} k={k}{suffix}``."""
    labels = [(grid, k, f"{grid} k={k}{suffix}") for grid in grids for k in K_VALUES]
    if not shorter:
        return _corridors(rows, labels, name)
    means = _holm([Claim(name, "", C.paired_less(_col(rows, label, "l_t"), _col(rows, label, "l_r"),
                                                  "l_t - l_r (ft)")) for _, _, label in labels])
    out = []
    for (grid, k, label), mean in zip(labels, means):
        share = C.share_less(_col(rows, label, "l_t"), _col(rows, label, "l_r"), SHARE_BOUND,
                             "runs with l_t < l_r")
        out.append(Claim(name, f"our trajectories are constantly shorter than the routing path ({grid}, k = {k})",
                         C.constantly_less(mean.verdict, share)))
    out += _holm([Claim(name, f"... counted to the same end: l_t + distance left to the owner vs l_r ({grid}, "
                              f"k = {k})",
                        C.paired_less(_col(rows, label, "l_t_owner"), _col(rows, label, "l_r"),
                                      "l_t_owner - l_r (ft)"), STRICT) for grid, k, label in labels])
    out += _holm([Claim(name, f"... shorter than the shortest path over reliable links, ETX ({grid}, k = {k})",
                        C.paired_less(_col(rows, label, "l_t_owner"), _col(rows, label, "l_etx"),
                                      "l_t_owner - l_etx (ft)"), STRICT) for grid, k, label in labels])
    sensitive = []
    for grid in grids:
        hi, lo = f"{grid} k=1.3{suffix}", f"{grid} k=1.0{suffix}"
        feet = C.sensitive(_col(rows, hi, "l_r"), _col(rows, lo, "l_r"), 0.10, "l_r, k=1.3 - k=1 (ft)")
        hops = C.sensitive(_col(rows, hi, "route_hops"), _col(rows, lo, "route_hops"), 0.10,
                           "routing path hops, k=1.3 - k=1")
        sensitive.append(Claim(name, f"the routing path's length is sensitive to k ({grid}, k = 1.3 vs 1)",
                               C.Verdict(feet.verdict, feet.rule, f"{feet.figure}; in hops: {hops.figure} "
                                         f"({hops.verdict})", feet.p_for, feet.p_against)))
    out += _holm(sensitive)
    out += _holm([Claim(name, f"our trajectories are not sensitive to k ({grid}, k = 1.3 vs 1)",
                        C.equivalent(_col(rows, f"{grid} k=1.3{suffix}", "l_t"),
                                     _col(rows, f"{grid} k=1.0{suffix}", "l_t"), 0.10, "l_t, k=1.3 - k=1 (ft)"))
                  for grid in grids])
    return out


def _corridors(rows: Rows, labels: Sequence[tuple[str, str, str]], name: str) -> list[Claim]:
    out = []
    for grid, k, label in labels:
        ratio = [v for v in _col(rows, label, "ratio").values() if v is not None]
        out.append(Claim(name, f"in twisted corridors our trajectories are a little longer than the routing paths "
                               f"({grid}, k = {k})", _little_longer(ratio)))
    for grid, k, label in labels:
        clear, n = _count(rows, label, lambda r: (r.get("min_clearance") or 0.0) > 0.0)
        out.append(Claim(name, f"... and keep a decent distance from the obstacles ({grid}, k = {k})",
                         C.proportion_at_least(clear, n, SHARE_BOUND, "runs whose trajectory never enters an "
                                               "obstacle (own minimum clearance > 0 ft)")))
    out += _holm([Claim(name, f"... more clearance than the routing path ({grid}, k = {k})",
                        C.paired_less(_col(rows, label, "route_clearance"), _col(rows, label, "min_clearance"),
                                      "routing-path clearance - trajectory clearance (ft)"), STRICT)
                  for grid, k, label in labels])
    return out


def _little_longer(ratio: list[float]) -> C.Verdict:
    m = C.mean_interval(ratio)
    rule = "95 % CI of l_t / l_r within (1, 1.15]"
    figure = f"l_t / l_r: {m}"
    if m.low is None or m.high is None:
        return C.Verdict(C.INCONCLUSIVE, rule, figure)
    if m.low > 1.0 and m.high <= 1.15:
        return C.Verdict(C.REPRODUCED, rule, figure)
    if m.high <= 1.0 or m.low > 1.15:
        return C.Verdict(C.REFUTED, rule, figure + (" -- shorter, not longer" if m.high <= 1 else " -- much longer"))
    return C.Verdict(C.INCONCLUSIVE, rule, figure)


def _fig8(rows: Rows) -> list[Claim]:
    return [
        Claim("fig8", "in a narrow corridor the robot oscillates at the corner; in a broad one it turns smoothly",
              C.paired_less(_col(rows, "broad", "oscillation_step"), _col(rows, "narrow", "oscillation_step"),
                            "heading change per step, broad - narrow (deg)")),
        Claim("fig8", "the broad corridor shortens the time to arrive",
              C.paired_less(_col(rows, "broad", "time_to_arrive"), _col(rows, "narrow", "time_to_arrive"),
                            "time to arrive, broad - narrow (s)")),
    ]


def _fig6a(rows: Rows) -> list[Claim]:
    k80, n80 = _count(rows, "alert 80", lambda r: r["collisions"] > 0)
    k100, n100 = _count(rows, "alert 100", lambda r: r["collisions"] > 0)
    e100, m100 = _count(rows, "alert 100", lambda r: r["collisions"] > 0 and bool(r["arrived"]))
    return [
        Claim("fig6a", "alert threshold 80: the robot predicts the collision and never enters the fire",
              C.proportion_at_most(k80, n80, 0.0, "runs entering impassable space")),
        Claim("fig6a", "alert threshold 100: the robot enters the fire, detects it and escapes",
              C.proportion_at_least(k100, n100, 0.5, "runs entering impassable space")),
        Claim("fig6a", "... and having entered, it escapes and completes the mission",
              C.proportion_at_least(e100, k100, SHARE_BOUND, "of the runs that entered, those that arrived")),
    ]


def _fig6b(rows: Rows) -> list[Claim]:
    kf, nf = _count(rows, "field", lambda r: bool(r["arrived"]))
    kb, nb = _count(rows, "band", lambda r: bool(r["arrived"]))
    return [
        Claim("fig6b", "a robot carried off course returns through the DH-APF field",
              C.proportion_at_least(kf, nf, 0.9, "field runs arriving")),
        Claim("fig6b", "the field mitigates out-of-field better than the navigation band",
              C.proportions_differ(kf, nf, kb, nb, "arrivals, field vs band")),
    ]


def _equations(rows: Rows) -> list[Claim]:
    scenarios = ("corridors-grid", "narrow-corridor")
    out = _holm([Claim("equations", f"Eq. (2) is more accurate than Eq. (1) when turning around corners ({scn})",
                       C.paired_less(_col(rows, f"{scn} eq2", "corner_direction_error"),
                                     _col(rows, f"{scn} eq1", "corner_direction_error"),
                                     "direction error within 15 ft of a corner, Eq. (2) - Eq. (1) (deg)"))
                 for scn in scenarios])
    out += _holm([Claim("equations", f"... and its trajectory is shorter ({scn})",
                        C.paired_less(_col(rows, f"{scn} eq2", "l_t"), _col(rows, f"{scn} eq1", "l_t"),
                                      "l_t, Eq. (2) - Eq. (1) (ft)"), STRICT) for scn in scenarios])
    return out


def _steps(rows: Rows) -> list[Claim]:
    a20, n20 = _count(rows, "step 20", lambda r: bool(r["arrived"]))
    return [
        Claim("steps", "a larger step size saves the static sensors' energy (20 ft vs 5 ft)",
              C.paired_less(_col(rows, "step 20", "nav_messages"), _col(rows, "step 5", "nav_messages"),
                            "replies to the robot, 20 ft - 5 ft")),
        Claim("steps", "... without losing the navigation's reliability (20-ft steps arrive)",
              C.proportion_at_least(a20, n20, 0.9, "20-ft runs arriving")),
    ]


ABLATIONS = {
    "baseline": (),
    "ideal channel (unit disk)": ("radio.model=unit-disk", "radio.radius=20.0"),
    "exact AoA": ("robot.aoa_error=0.0",),
    "fixed collection 1 s": ("robot.collection=fixed", "robot.collect=1.0"),
    "fixed collection 3 s": ("robot.collection=fixed", "robot.collect=3.0"),
    "guides within 15 ft (oracle)": ("robot.guide_range=15.0",),
    "guides within 20 ft (oracle)": ("robot.guide_range=20.0",),
    "Eq. (1)": ("robot.gradient=1",),
    "backoff window 512 ms, collect 3 s": ("sensors.window_ms=512", "robot.collection=fixed", "robot.collect=3.0"),
    "unit disk, window 1024 ms, collect 3 s": ("radio.model=unit-disk", "radio.radius=20.0", "sensors.window_ms=1024",
                                               "robot.collection=fixed", "robot.collect=3.0"),
    "20-ft steps": ("robot.step=20.0",),
}


def _ablations(rows: Rows) -> list[Claim]:
    out = []
    for label in ABLATIONS:
        if label == "baseline":
            continue
        out.append(Claim("ablations", f"{label} shortens the trajectory against the baseline (rect-grid, k = 1)",
                         C.paired_less(_col(rows, label, "l_t"), _col(rows, "baseline", "l_t"),
                                       "l_t, ablation - baseline (ft)"), ABLATION))
        out.append(Claim("ablations", f"{label} brings the step direction nearer the owner",
                         C.paired_less(_col(rows, label, "direction_error"), _col(rows, "baseline", "direction_error"),
                                       "direction error, ablation - baseline (deg)"), ABLATION))
    return out


def _mission(scn: str, *overrides: str) -> tuple[str, tuple[str, ...], str]:
    return scn, tuple(overrides), "mission"


def _flood(scn: str, *overrides: str) -> tuple[str, tuple[str, ...], str]:
    return scn, tuple(overrides), "flood"


REFERENCE = ("robot.firmware=reference",)
SPREAD = ("sensors.window_ms=512", "robot.collection=fixed", "robot.collect=3.0")
"""The ablation that closes the trajectory gap: replies to the robot's query spread over a longer window."""

EXPERIMENTS: tuple[Experiment, ...] = (
    Experiment("fig3", "Fig. 3 -- the Pull rule and backward links",
               {f"{p} k={k}": _flood("rect-grid", f"radio.k={k}", f"sensors.pull={'true' if p == 'pull' else 'false'}")
                for p in ("pull", "no pull") for k in K_VALUES}, _fig3, ("backward_links", "coverage", "messages")),
    Experiment("degree", "Section VI-A -- node degree d = πr²D",
               {f"{g} k={k}": _flood(g, f"radio.k={k}") for g in ("rect-grid", "rect-disturbed") for k in K_VALUES},
               _degree, (DEGREE_DECLARED, "mean_degree_interior", "mean_degree", "mean_degree_symmetric")),
    Experiment("fig9-10", "Figs. 9-10 -- trajectory vs routing path in rectangular fields, Eq. (2) and Eq. (1)",
               _trajectory_conditions(("rect-grid", "rect-disturbed")),
               lambda rows: _both_equations(rows, ("rect-grid", "rect-disturbed"), True, "fig9-10"),
               ("l_t", "l_r", "ratio", "l_t_owner", "ratio_owner", "l_r_hop1", "l_etx", "final_distance",
                "direction_error", "arrived"),
               panels=tuple(f"{g} k={k}" for g in ("rect-grid", "rect-disturbed") for k in K_VALUES)),
    Experiment("fig9-10-spread", "Figs. 9-10 with the replies spread (Propagate window 512 ms, collection 3 s)",
               {f"{g} k={k}": _mission(g, f"radio.k={k}", *SPREAD) for g in ("rect-grid", "rect-disturbed")
                for k in K_VALUES},
               lambda rows: _smooth(rows, ("rect-grid", "rect-disturbed"), True, "fig9-10-spread"),
               ("l_t", "l_r", "ratio", "l_t_owner", "ratio_owner", "l_etx", "direction_error", "lost_reliable",
                "arrived"), panels=("rect-grid k=1.0", "rect-disturbed k=1.0")),
    Experiment("fig11-12", "Figs. 11-12 -- twisted corridors, Eq. (2) and Eq. (1)",
               _trajectory_conditions(("corridors-grid", "corridors-disturbed")),
               lambda rows: _both_equations(rows, ("corridors-grid", "corridors-disturbed"), False, "fig11-12"),
               ("l_t", "l_r", "ratio", "min_clearance", "route_clearance", "arrived"),
               panels=tuple(f"{g} k={k}" for g in ("corridors-grid", "corridors-disturbed") for k in K_VALUES)),
    Experiment("fig8", "Fig. 8 -- oscillation in narrow vs broad corridors",
               {"narrow": _mission("narrow-corridor"), "broad": _mission("broad-corridor")}, _fig8,
               ("oscillation_step", "oscillation", "time_to_arrive", "arrived")),
    Experiment("fig6a", "Fig. 6(a) -- Escape: alert 80 vs 100",
               {"alert 80": _mission("fire-escape", "robot.alert=80.0"),
                "alert 100": _mission("fire-escape", "robot.alert=100.0")}, _fig6a,
               ("collisions", "escapes", "min_clearance", "arrived")),
    Experiment("fig6b", "Fig. 6(b) -- straying: the field vs the navigation band",
               {"field": _mission("stray", *REFERENCE), "band": _mission("stray", "navigation.guide=band")}, _fig6b,
               ("arrived", "out_of_field", "l_t")),
    Experiment("equations", "Eq. (1) vs Eq. (2) at corners",
               {f"{s} eq{e}": _mission(s, *REFERENCE, f"robot.gradient={e}") for s in ("corridors-grid",
                                                                                     "narrow-corridor")
                for e in (1, 2)}, _equations, ("corner_direction_error", "l_t", "arrived", "oscillation_step",
                                               "collisions")),
    Experiment("steps", "Step size vs the static sensors' messages",
               {f"step {s}": _mission("rect-grid", f"robot.step={s}.0") for s in (5, 10, 15, 20)}, _steps,
               ("nav_messages", "messages", "l_t", "arrived", "steps")),
    Experiment("ablations", "Ablations: where the trajectory gap comes from (rect-grid, k = 1, reference robot)",
               {label: _mission("rect-grid", *REFERENCE, *extra) for label, extra in ABLATIONS.items()},
               _ablations, ("l_t", "direction_error", "ratio", "ratio_owner", "l_r", "l_etx", "guides_per_step",
                            "upstream_per_step", "misleading_share", "lost_reliable", "reliable_per_step",
                            "final_distance", "arrived"), ablation=True),
)
FAMILIES = {"beyond": "motesim.experiments.beyond"}
"""Experiment families kept apart from the paper's: each module's ``EXPERIMENTS`` run only when named, the whole
family by its name (``--only beyond``) or one of its experiments by its own (``--only beyond-step``)."""


def family(name: str) -> tuple[Experiment, ...]:
    """The experiments of a family of :data:`FAMILIES`."""
    import importlib

    experiments: tuple[Experiment, ...] = importlib.import_module(FAMILIES[name]).EXPERIMENTS
    return experiments


def names() -> tuple[str, ...]:
    """Every name ``--only`` takes: the paper's experiments, each family, then each family's experiments."""
    return (tuple(e.name for e in EXPERIMENTS) + tuple(FAMILIES)
            + tuple(e.name for name in FAMILIES for e in family(name)))


SMALL_N = 10
"""Below this many seeds per condition a verdict is marked as indicative only: the intervals behind it are wide and
the Student-t and exact intervals rest on very few runs (the default is 20 seeds)."""


@dataclass(frozen=True)
class Figure:
    """A figure of the report and its caption."""

    path: Path
    caption: str


def with_base(e: Experiment, base: Sequence[str]) -> Experiment:
    """``e`` with the ``base`` overrides before each condition's own."""
    if not base:
        return e
    from dataclasses import replace

    return replace(e, conditions={label: (scn, tuple(base) + overrides, kind)
                                  for label, (scn, overrides, kind) in e.conditions.items()})


@dataclass
class Report:
    claims: list[Claim] = field(default_factory=list)
    tables: dict[str, list[tuple[str, dict[str, C.Interval]]]] = field(default_factory=dict)
    figures: dict[str, list[Figure]] = field(default_factory=dict)
    seeds: int = 0
    first_seed: int = 1
    dropped: list[tuple[str, str, int, str]] = field(default_factory=list)
    """Runs left out of every test: (experiment, condition, seed, reason)."""
    radio: list[str] = field(default_factory=list)
    """The table of :func:`radio_lines`: what the robot's radio lost, and why."""
    base: tuple[str, ...] = ()
    """Overrides applied to every condition (:func:`reproduce`)."""

    def seed_note(self) -> str:
        """Which seeds chose the settings and which judged them (docs/reproduction.md, "Pre-registered rules")."""
        last = self.first_seed + self.seeds - 1
        note = (f"Settings chosen on seeds {CHOOSING_SEEDS[0]}-{CHOOSING_SEEDS[1]}; judged on seeds "
                f"{self.first_seed}-{last}.")
        if self.first_seed <= CHOOSING_SEEDS[1]:
            note += " The judged seeds include the choosing ones: these verdicts are not held-out."
        if self.base:
            note += f" Every condition with {' '.join(self.base)}."
        return note

    @property
    def small(self) -> bool:
        """Whether the verdicts rest on fewer than :data:`SMALL_N` seeds per condition."""
        return self.seeds < SMALL_N

    def small_note(self) -> str:
        return (f"only {self.seeds} seed{'s' if self.seeds != 1 else ''} per condition (fewer than {SMALL_N}): "
                f"every verdict is indicative only; run with --seeds {SMALL_N} or more (default 20) to decide")


CHOOSING_SEEDS = (1, 20)
"""The seeds on which any setting chosen from results was chosen; the held-out judgement starts after them."""


def _labelled(seeds: int, seed_start: int, only: Sequence[str],
              overrides: Sequence[str]) -> tuple[list[Experiment], list[tuple[Experiment, str, RunSpec]]]:
    """The chosen experiments and every (experiment, condition, run) of them; ``overrides`` come before each
    condition's own."""
    named = [e for e in EXPERIMENTS if not only or e.name in only]
    named += [e for name in FAMILIES for e in family(name) if name in only or e.name in only]
    chosen = [with_base(e, overrides) for e in named]
    seed_list = list(range(seed_start, seed_start + seeds))
    return chosen, [(e, label, spec) for e in chosen for label, spec in e.specs(seed_list)]


def plan(out: Path, seeds: int = 20, seed_start: int = 1, only: Sequence[str] = (),
         overrides: Sequence[str] = ()) -> tuple[int, int]:
    """(runs the experiments need, runs of them not yet in ``out``'s store); writes nothing."""
    _, labelled = _labelled(seeds, seed_start, only, overrides)
    keys = {spec.key() for _, _, spec in labelled}
    path = out / "results.sqlite"
    if not path.exists():
        return len(keys), len(keys)
    with ResultStore(path) as store:
        return len(keys), len(keys - store.done(("ok", "error", "crashed")))


def reproduce(out: Path, seeds: int = 20, jobs: int | None = None, scheduler: str | None = None,
              only: Sequence[str] = (), progress: bool = True, figures: bool = True, seed_start: int = 1,
              overrides: Sequence[str] = (), timeout: float | None = None) -> Report:
    """Run the experiments (``only``: a subset of :func:`names`) over seeds ``seed_start`` ..
    ``seed_start + seeds - 1``, every condition with the ``overrides`` first (``radio.profile=cc2420``: the whole
    reproduction on another radio; a condition's own overrides win); write the report."""
    chosen, labelled = _labelled(seeds, seed_start, only, overrides)
    if overrides:  # a bad override is refused before any run, not recorded as 2 000 failed runs
        from motesim.scenarios import load

        for e in chosen:
            for scn, own, _ in e.conditions.values():
                load(scn, list(own))
    out.mkdir(parents=True, exist_ok=True)
    with ResultStore(out / "results.sqlite", root=out) as store:
        rows = run_sweep([spec for _, _, spec in labelled], store, jobs=jobs, scheduler=scheduler,
                         progress=progress, timeout=timeout)
        store.to_csv(out / "results.csv", root=out)
    report = Report(seeds=seeds, first_seed=seed_start, base=tuple(overrides))
    by_experiment: dict[str, Rows] = {}
    for (e, label, spec), row in zip(labelled, rows):
        by_experiment.setdefault(e.name, {}).setdefault(label, {})[spec.seed] = row
        reason = drop_reason(row)
        if reason is not None:
            report.dropped.append((e.name, label, spec.seed, reason))
    for e in chosen:
        data = by_experiment.get(e.name, {})
        report.claims.extend(e.judge(data))
        report.tables[e.name] = [(label, {m: C.mean_interval(_numbers(_col(data, label, m).values()))
                                          for m in e.metrics}) for label in e.conditions]
    report.radio = radio_lines(by_experiment)
    if figures:
        with _drawing(chosen, progress) as drawn:
            for e in chosen:
                report.figures[e.name] = _figures(e, by_experiment.get(e.name, {}), out, overrides, seed_start)
                drawn(e)
    write_markdown(report, chosen, out / "report.md")
    claims_md = [report.seed_note(), ""]
    for title, claims in by_table(report.claims):
        claims_md += [f"**{title}**: {counts_line(claims)}.", ""] + condensed_table(claims) + [""]
    write_text(out / "claims.md", "\n".join(claims_md), out)
    write_html(report, chosen, out / "report.html")
    return report


def _numbers(values: Any) -> list[float]:
    return [v for v in map(_num, values) if v is not None]


def _num(value: Any) -> float | None:
    if value is None or isinstance(value, str):
        return None
    value = float(value)
    return value if math.isfinite(value) else None


UNITS = {"l_t": "ft", "l_r": "ft", "l_t_owner": "ft", "l_r_hop1": "ft", "l_etx": "ft", "final_distance": "ft",
         "min_clearance": "ft", "route_clearance": "ft", "oscillation": "ft", "direction_error": "°",
         "time_to_arrive": "s", "coverage": "fraction of motes", "messages": "frames", "nav_messages": "frames",
         "mean_degree": "links", "mean_degree_interior": "links", "backward_links": "motes",
         "ratio": "l_t / l_r", "ratio_owner": "l_t_owner / l_r"}
"""The unit of each metric drawn in the distribution plots."""


def _values(data: Rows, label: str, metric: str) -> list[float]:
    return [v for v in (_num(x) for x in _col(data, label, metric).values()) if v is not None]


def distribution_figure(e: Experiment, data: Rows) -> tuple[Any, str]:
    """The distribution plot of an experiment across seeds and its caption: l_t and l_r side by side on one axis
    in feet where the experiment has both (with their ratio and the ratio-1 line beside), else its first metrics,
    each with its unit."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = list(e.conditions)
    n = max((len(v) for v in data.values()), default=0)
    metrics = [m for m in e.metrics if m != "arrived"]
    paired = "l_t" in metrics and "l_r" in metrics
    panels: list[str | tuple[str, str]] = [("l_t", "l_r")] if paired else []
    panels += [m for m in metrics if not paired or m not in ("l_t", "l_r")][:3 - len(panels)]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 3.8), squeeze=False)
    where = list(range(1, len(labels) + 1))
    for ax, panel in zip(axes[0], panels):
        if isinstance(panel, tuple):
            for offset, metric, colour in ((-0.18, panel[0], "tab:red"), (0.18, panel[1], "tab:blue")):
                box = ax.boxplot([_values(data, label, metric) for label in labels], showmeans=True, widths=0.3,
                                 positions=[x + offset for x in where], patch_artist=True)
                for patch in box["boxes"]:
                    patch.set_facecolor(colour)
                    patch.set_alpha(0.35)
                ax.plot([], [], color=colour, linewidth=6, alpha=0.35, label=f"{metric} (ft)")
            ax.set_ylabel("length (ft)")
            ax.set_title("trajectory l_t and routing path l_r", fontsize=9)
            ax.legend(fontsize=7)
        else:
            ax.boxplot([_values(data, label, panel) for label in labels], showmeans=True, positions=where)
            unit = UNITS.get(panel)
            ax.set_ylabel(f"{panel} ({unit})" if unit else panel)
            ax.set_title(panel, fontsize=9)
            if panel.startswith("ratio"):
                ax.axhline(1.0, color="black", linestyle="--", linewidth=0.9, label="ratio 1 (equal lengths)")
                ax.legend(fontsize=7)
        ax.set_xticks(where, labels, rotation=35, ha="right", fontsize=7)
        ax.grid(alpha=0.3)
    fig.suptitle(f"{e.title} (n = {n} seeds per condition)", fontsize=9)
    fig.tight_layout()
    names = ", ".join("l_t and l_r (ft, on one axis)" if isinstance(p, tuple) else
                      (f"{p} ({UNITS[p]})" if p in UNITS else p) for p in panels)
    seeds = sorted({seed for by_seed in data.values() for seed in by_seed})
    span = f"seeds {seeds[0]}-{seeds[-1]}" if seeds else "no seeds"
    caption = (f"{e.short_title}: distribution over {span} of {names}, per condition ({', '.join(labels)}); "
               "boxes span the quartiles, the line is the median, the triangle the mean"
               + ("; the dashed line is ratio 1, where the trajectory is as long as the routing path."
                  if any(isinstance(p, str) and p.startswith("ratio") for p in panels) else "."))
    return fig, caption


@contextmanager
def _drawing(chosen: Sequence[Experiment], progress: bool) -> Iterator[Callable[[Experiment], None]]:
    """The report's last step: a "drawing figures" bar over the experiments on stderr when ``progress`` (the
    seed-1 figures re-run their missions, some seconds each); ``drawn(e)`` after each experiment."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    console = Console(stderr=True)
    if not progress or not console.is_terminal:
        yield lambda e: None
        return
    with Progress(TextColumn("[bold]drawing figures[/bold]"), BarColumn(), MofNCompleteColumn(),
                  TextColumn("{task.fields[name]}"), TimeElapsedColumn(), console=console, transient=True) as bar:
        task = bar.add_task("figures", total=len(chosen), name=chosen[0].name if chosen else "")

        def drawn(e: Experiment) -> None:
            following = chosen[min(len(chosen) - 1, list(chosen).index(e) + 1)].name
            bar.update(task, advance=1, name=following)
        yield drawn


def _figures(e: Experiment, data: Rows, out: Path, overrides: Sequence[str] = (), seed: int = 1) -> list[Figure]:
    """The distribution plot of the experiment's metrics across seeds, and for mission experiments the
    paper-style figure of seed 1 of each of its panel conditions, each with its caption."""
    import matplotlib.pyplot as plt

    fig, caption = distribution_figure(e, data)
    path = out / f"{e.name}-distribution.png"
    image = io.BytesIO()
    fig.savefig(image, format="png", dpi=90)
    write_bytes(path, image.getvalue(), out, "figure")
    plt.close(fig)
    figures = [Figure(path, caption)]
    if next(iter(e.conditions.values()))[2] == "mission":
        from motesim.plot import write_figure
        from motesim.mission import Mission
        from motesim.scenarios import load

        for label in e.panel_labels():
            scn, cond_overrides, _ = e.conditions[label]
            mission = Mission(load(scn, [*overrides, *cond_overrides]), seed)
            mission.run()
            path = out / f"{e.name}-{_slug(label)}-seed{seed}.png"
            title = write_figure(mission, path, condition=f"{e.short_title}, {label}")
            figures.append(Figure(path, f"{title}. Sensors coloured by their final hop count with arrows to "
                                        "their parents, the robot's trajectory (red, l_t) and the reversed routing "
                                        "path (blue dotted, l_r); fires and obstacles as drawn."))
            write_steps(mission, out / f"{e.name}-{_slug(label)}-seed{seed}-steps.csv")
    return figures


def write_steps(mission: Any, path: Path) -> None:
    """The per-step diagnostics of :func:`motesim.mission.metrics.step_table` as CSV."""
    import csv

    from motesim.mission.metrics import step_table

    rows = step_table(mission.built, mission.observer)
    with open_output(path, path.parent, what="steps CSV") as handle:
        if rows:
            writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() or c in "-._" else "-" for c in text).strip("-")


def by_table(claims: Sequence[Claim]) -> list[tuple[str, list[Claim]]]:
    """The claims split into :data:`TABLES` (paper, stricter checks, ablations), empty tables left out."""
    return [(TABLES[key], [c for c in claims if c.table == key]) for key in TABLES
            if any(c.table == key for c in claims)]


def counts_line(claims: Sequence[Claim]) -> str:
    counts = summary_counts(claims)
    return (f"{counts[C.REPRODUCED]} reproduced, {counts[C.REFUTED]} refuted, {counts[C.INCONCLUSIVE]} "
            f"inconclusive")


def dropped_lines(report: Report) -> list[str]:
    """The runs left out of every test, with the reason."""
    if not report.dropped:
        return ["No run was dropped."]
    lines = ["| experiment | condition | seed | reason |", "|---|---|---|---|"]
    lines += [f"| {e} | {label} | {seed} | {reason} |" for e, label, seed, reason in report.dropped]
    return lines


RX_FATES = (("decoded", "rx_ok"), ("CSMA race", "rx_race"), ("hidden terminal", "rx_hidden"), ("loss", "rx_loss"),
            ("out of range", "rx_weak"), ("robot busy", "rx_busy"))


def radio_lines(by_experiment: dict[str, Rows]) -> list[str]:
    """Per mission condition, the static sensors' frames at the robot's radio during the mission by fate, as
    shares of all of them (summed over seeds), and the CSMA races' share of the collisions."""
    lines = ["| experiment | condition | frames | " + " | ".join(name for name, _ in RX_FATES) +
             " | races of collisions |", "|---" * (len(RX_FATES) + 4) + "|"]
    for name, rows in by_experiment.items():
        for label, seeds in rows.items():
            kept = [row for row in seeds.values() if drop_reason(row) is None and "rx_ok" in row]
            totals = {m: sum(int(row.get(m) or 0) for row in kept) for _, m in RX_FATES}
            frames = sum(totals.values())
            if not frames:
                continue
            collisions = totals["rx_race"] + totals["rx_hidden"]
            cells = " | ".join(f"{totals[m] / frames:.0%}" for _, m in RX_FATES)
            races = f"{totals['rx_race'] / collisions:.0%}" if collisions else "–"
            lines.append(f"| {name} | {label} | {frames} | {cells} | {races} |")
    return lines if len(lines) > 2 else []


def summary_counts(claims: Sequence[Claim]) -> dict[str, int]:
    counts = {C.REPRODUCED: 0, C.REFUTED: 0, C.INCONCLUSIVE: 0}
    for claim in claims:
        counts[claim.verdict.verdict] += 1
    return counts


SMALL_MARK = " (small n: indicative only)"


def claims_table(claims: Sequence[Claim], small: bool = False) -> list[str]:
    """The claims as a Markdown table; ``small``: each verdict marked as resting on a small sample."""
    lines = ["| experiment | the paper says | motesim measures | verdict | rule |", "|---|---|---|---|---|"]
    mark = SMALL_MARK if small else ""
    for c in claims:
        lines.append(f"| {c.experiment} | {c.paper} | {c.verdict.figure} | **{c.verdict.verdict}**{mark} | "
                     f"{c.verdict.rule} |")
    return lines


def condensed_table(claims: Sequence[Claim]) -> list[str]:
    """The claims table folded by claim: one row per statement, the verdict of each condition (the claim's last
    parenthesis: grid and k) side by side. ``motesim reproduce`` writes it as ``claims.md``; the README shows it."""
    import re

    families: dict[tuple[str, str], list[tuple[str, Claim]]] = {}
    for c in claims:
        match = re.fullmatch(r"(.*?)\s*\(([^()]*(?:\([^()]*\)[^()]*)*)\)", c.paper)
        head, condition = (match.group(1), match.group(2)) if match and c.paper.endswith(")") else (c.paper, "")
        families.setdefault((c.experiment, head), []).append((condition, c))
    short = {C.REPRODUCED: "reproduced", C.REFUTED: "**refuted**", C.INCONCLUSIVE: "inconclusive"}
    lines = ["| experiment | claim | verdicts (condition: verdict) |", "|---|---|---|"]
    for (experiment, head), items in families.items():
        cells = "; ".join(f"{cond + ': ' if cond else ''}{short[c.verdict.verdict]}" for cond, c in items)
        lines.append(f"| {experiment} | {head} | {cells} |")
    return lines


def write_markdown(report: Report, chosen: Sequence[Experiment], path: Path) -> None:
    lines = [f"# motesim reproduce: the paper's claims, {report.seeds} seeds per condition", ""]
    if report.small:
        lines += [f"> **Small sample:** {report.small_note()}.", ""]
    lines += [report.seed_note() + " Figures are mean ± 95 % CI (Student t) with n; verdicts are computed from the "
              "data by the rule in the last column (see `motesim/experiments/claims.py`), never written by hand.", ""]
    for title, claims in by_table(report.claims):
        lines += [f"## {title}: {counts_line(claims)}", ""] + claims_table(claims, small=report.small) + [""]
    lines += ["## Dropped runs", ""] + dropped_lines(report) + [""]
    if report.radio:
        lines += ["## What the robot's radio lost", "",
                  "Static sensors' frames at the robot during the mission, summed over seeds, by fate: a CSMA race "
                  "is a collision with a frame started less than 1 ms from it, a hidden terminal any other "
                  "collision (`motesim/mission/observer.py`).", ""] + report.radio + [""]
    for e in chosen:
        lines += [f"## {e.title}", ""]
        table = report.tables.get(e.name, [])
        if table:
            metrics = list(table[0][1])
            lines.append("| condition | " + " | ".join(metrics) + " |")
            lines.append("|---" * (len(metrics) + 1) + "|")
            for label, stats in table:
                lines.append(f"| {label} | " + " | ".join(str(stats[m]) for m in metrics) + " |")
            lines.append("")
        for figure in report.figures.get(e.name, []):
            lines += [f"![{figure.caption}]({figure.path.name})", "", f"*{figure.caption}*", ""]
        lines.append("")
    write_text(path, "\n".join(lines) + "\n", path.parent, "report")


def write_html(report: Report, chosen: Sequence[Experiment], path: Path) -> None:
    esc = html.escape
    parts = ["<!doctype html><html><head><meta charset='utf-8'><title>motesim reproduce</title><style>"
             "body{font-family:sans-serif;max-width:1200px;margin:auto}table{border-collapse:collapse;font-size:13px}"
             "td,th{border:1px solid #bbb;padding:3px 6px}.reproduced{background:#dfd}.refuted{background:#fdd}"
             ".inconclusive{background:#ffd}img{max-width:100%}</style></head><body>",
             f"<h1>motesim reproduce: {report.seeds} seeds per condition</h1>",
             *([f"<p class='small'><b>Small sample:</b> {esc(report.small_note())}.</p>"] if report.small else []),
             f"<p>{esc(report.seed_note())} Mean ± 95 % CI with n; verdicts computed by the stated rule.</p>"]
    for title, claims in by_table(report.claims):
        parts += [f"<h2>{esc(title)}: {counts_line(claims)}</h2>",
                  "<table><tr><th>experiment</th><th>the paper says</th><th>motesim measures</th><th>verdict</th>"
                  "<th>rule</th></tr>"]
        for c in claims:
            v = c.verdict
            parts.append(f"<tr class='{v.verdict}'><td>{esc(c.experiment)}</td><td>{esc(c.paper)}</td>"
                         f"<td>{esc(v.figure)}</td><td><b>{v.verdict}</b>{SMALL_MARK if report.small else ''}</td>"
                         f"<td>{esc(v.rule)}</td></tr>")
        parts.append("</table>")
    parts.append("<h2>Dropped runs</h2><p>" + "<br>".join(esc(line) for line in dropped_lines(report)) + "</p>")
    for e in chosen:
        parts.append(f"<h2>{esc(e.title)}</h2>")
        table = report.tables.get(e.name, [])
        if table:
            metrics = list(table[0][1])
            parts.append("<table><tr><th>condition</th>" + "".join(f"<th>{esc(m)}</th>" for m in metrics) + "</tr>")
            for label, stats in table:
                parts.append(f"<tr><td>{esc(label)}</td>" + "".join(f"<td>{esc(str(stats[m]))}</td>"
                                                                  for m in metrics) + "</tr>")
            parts.append("</table>")
        for figure in report.figures.get(e.name, []):
            data = base64.b64encode(figure.path.read_bytes()).decode()
            parts.append(f"<figure><img alt='{esc(figure.caption)}' src='data:image/png;base64,{data}'>"
                         f"<figcaption>{esc(figure.caption)}</figcaption></figure>")
    parts.append("</body></html>")
    write_text(path, "\n".join(parts), path.parent, "report")
