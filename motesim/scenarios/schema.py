"""The scenario schema: one table of typed parameter specs, the only place a scenario parameter is declared.

Every key of a scenario is one :class:`Param` row of :data:`PARAMS` (its dotted name, type, default, inclusive
range, allowed values and a one-line doc). The loader (:mod:`motesim.scenarios`), its error messages, ``--set
KEY=VALUE`` on every command and the parameter reference of ``docs/scenarios.md`` (``python -m motesim.scenarios
--doc``) are all read from it. Adding a parameter is one line here, plus the code that uses it::

    P("robot.step", float, 10.0, "step size (ft)", (1e-3, FEET), positive=True),

A list of tables (``[[world.fires]]``) is a row with ``items=True``; the rows under its key (``world.fires.x``)
are the fields of each item, addressed as ``world.fires.0.x``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from motesim.energy.model import PLATFORMS
from motesim.radio.models import POSITION_MODELS
from motesim.radio.profiles import PROFILES

FEET = 1e5  # 19 miles: beyond any sensor field
EVERYWHERE = 1e6  # a radio range beyond any two motes' distance (at most FEET * 2 ** 1.5 apart)
SECONDS = 1e7  # 116 days of simulated time
ABSOLUTE_ZERO = -273.15  # degrees Celsius
MAX_MOTES = 65534  # 16-bit AM addresses, 0xFFFF being broadcast
HOT = (ABSOLUTE_ZERO, 1e6)  # a temperature (°C)
PLACE = (-FEET, FEET)  # a coordinate (ft)
LENGTH = (0.0, FEET)  # a length (ft)
SMALL = (1e-3, FEET)  # a length that must be more than nothing (ft)


@dataclass(frozen=True)
class Param:
    """One scenario parameter: ``key`` (dotted; a list item's field without its index), ``type`` (bool, int,
    float, str or list), ``default``, ``range`` (inclusive bounds of a number), ``choices`` (the allowed values,
    empty for any), ``doc`` (one line of docs/scenarios.md), ``positive`` (a number above 0), ``items`` (a list
    of tables whose fields are the rows under this key) and ``file`` (the value names input files: a trace
    attaches them and its run spec refers to the attachments)."""

    key: str
    type: type
    default: Any
    doc: str
    range: tuple[float, float] | None = None
    choices: tuple[Any, ...] = ()
    positive: bool = False
    items: bool = False
    file: bool = False

    def __post_init__(self) -> None:
        assert "." in self.key, self.key
        if self.items:
            assert self.type is list and self.default == [], self.key
        elif self.type is float:
            assert isinstance(self.default, float), self.key
        else:
            assert type(self.default) is self.type, self.key
        assert not self.choices or self.default in self.choices, self.key

    @property
    def section(self) -> str:
        return self.key.split(".", 1)[0]

    @property
    def name(self) -> str:
        return self.key.rsplit(".", 1)[1]


P = Param

PARAMS: tuple[Param, ...] = (
    P("scenario.name", str, "", "label and output file stem (default: the file's stem); letters, digits, `_ - . +`"),
    P("scenario.description", str, "", "one line saying what the scenario is"),
    P("scenario.figure", str, "", "the paper's figure it reproduces"),
    P("run.seed", int, 1, "seed (`--seed` wins)", (0, 2**63 - 1)),
    P("run.max_time", float, 900.0, "simulated seconds before giving up", (0.0, SECONDS), positive=True),
    P("run.flood_start", float, 1.0, "when the owner is told about the event (s)", (0.0, SECONDS)),
    P("run.boot_spread", float, 0.0, "the motes boot at uniform random times over the first this many seconds",
      (0.0, SECONDS)),
    P("run.booted", int, -1, "how many static motes boot by themselves, the first this many of the topology (-1: "
      "all); the others stay off until switched on (Tython's `-s=N`; a TOSSIM 2 driver boots its motes, 0)",
      (-1, MAX_MOTES)),
    P("field.width", float, 100.0, "the region's width (ft)", LENGTH, positive=True),
    P("field.height", float, 100.0, "the region's height (ft)", LENGTH, positive=True),
    P("topology.kind", str, "grid", "`grid`, `disturbed` (every sensor moved by up to `disturbance` x spacing), "
      "`random` (uniform over the field), `file` (an `id x y` file), `nss` (a TOSSIM 1.x lossy topology, below), "
      "`ids` (the motes `topology.ids` names, all at (0, 0): links that are not drawn from positions, as "
      "`radio.model = \"gain\"`'s)",
      choices=("grid", "disturbed", "random", "file", "nss", "ids")),
    P("topology.columns", int, 10, "grid columns; ids row by row from the bottom-left", (1, MAX_MOTES),
      positive=True),
    P("topology.rows", int, 10, "grid rows", (1, MAX_MOTES), positive=True),
    P("topology.spacing", float, 10.0, "grid spacing (ft)", LENGTH, positive=True),
    P("topology.origin", str, "centred", "where the grid kinds start: `centred` (the first mote half a spacing in "
      "from the field's corner, so a 10 x 10 grid at 10 ft fills 100 x 100 ft) or `corner` (at (0, 0), as "
      "Tython's `-grid=SPACING`)", choices=("centred", "corner")),
    P("topology.motes", int, 0, "how many motes (0: columns x rows): the first this many of the grid kinds' ids, "
      "this many `random` motes, the run's motes of an `nss` file (links of motes past them are unused)",
      (0, MAX_MOTES)),
    P("topology.draw", str, "kernel", "where `disturbed` and `random` draw positions: `kernel` (the run's "
      "`topology` stream), `legacy` (the stream `motesim flood --topology disturbed-grid` draws from, kept so "
      "its seeds give the positions they always gave) or `tython` (the run's `tython-placement` stream, each "
      "mote's x then its y, as Tython's `sim.exec` places motes)", choices=("kernel", "legacy", "tython")),
    P("topology.disturbance", float, 0.3, "disturbed grid: max offset in x and y, as a fraction of the spacing "
      "(< 0.5)"),
    P("topology.file", str, "", "`id x y` file (relative to the scenario file) for `kind = \"file\"`; the `.nss` "
      "file for `kind = \"nss\"`", file=True),
    P("topology.positions", str, "", "`kind = \"nss\"` only: an `id x y` file placing its motes (default: "
      "LossyBuilder's grid rule)", file=True),
    P("topology.exclude", list, [], "mote ids to leave out"),
    P("topology.ids", list, [], "`kind = \"ids\"`: the motes' ids, in this order (a TOSSIM 2 driver's nodes)"),
    P("radio.model", str, "auto", "`auto` (the profile's own: `empirical` for `mica`, `cc2420` for `cc2420`), "
      "`empirical` (TOSSIM 1.x's empirical bit-error model), `cc2420` (the CC2420 link model, "
      "[radio.md](radio.md#the-cc2420-link-model-motesimradiocc2420py); needs `radio.profile = \"cc2420\"`) or "
      "`unit-disk`; `gain` (TOSSIM 2's gain table and CPM noise, [tossim2.md](tossim2.md); needs `radio.profile = "
      "\"cc2420\"`), only for a TOSSIM 2 driver's network: its links and noise are the driver's "
      "(`tossim_compat.TOSSIM`), so a scenario run refuses it", choices=("auto", *POSITION_MODELS, "gain")),
    P("radio.k", float, 1.0, "range scaling factor (the paper's k: 1, 1.15, 1.3; larger is shorter)", (1e-3, 1e3),
      positive=True),
    P("radio.profile", str, "mica", "`mica` (TOSSIM 1.x as `make pc` builds it, the paper), `cc2420` (802.15.4 "
      "timing; its own link model unless `radio.model` says otherwise) or `mica-padded` (docs/radio.md)",
      choices=tuple(PROFILES)),
    P("radio.doi", float, 0.0, "degree of irregularity (direction-dependent range)", (0.0, 0.999)),
    P("radio.radius", float, 15.0, "unit-disk radius (ft, divided by k); up to 1e6 ft, beyond any field (every "
      "mote hears every other: Tython's `-r=simple`)", (0.0, EVERYWHERE), positive=True),
    P("radio.unnamed", str, "empirical", "`kind = \"nss\"`: the links of motes the file does not name (the "
      "robot's): `empirical` (drawn from positions) or `none` (they hear nothing, as in TOSSIM 1.x)",
      choices=("empirical", "none")),
    P("radio.lpl_ms", float, 0.0, "low-power listening (B-MAC preamble sampling, [energy.md](energy.md#low-power-"
      "listening)): the check interval and every frame's preamble (ms); 0: the radio listens all the time",
      (0.0, 60_000.0)),
    P("radio.lpl_check_ms", float, 11.0, "low-power listening: how long one channel check keeps the radio on (ms, "
      "shorter than `radio.lpl_ms`)", (1e-3, 60_000.0), positive=True),
    P("energy.platform", str, "auto", "the energy model ([energy.md](energy.md)): `auto` (the profile's chip: "
      "`mica2` for the mica profiles, `telosb` for `cc2420`), `mica2`, `telosb`, or `off` (no accounting)",
      choices=("auto", "off", *PLATFORMS)),
    P("sensors.firmware", str, "rules", "`rules` (wavefront.rules + pull.rules) or `reference` "
      "(`motesim.firmware.wavefront.FloodAppC`)", choices=("reference", "rules")),
    P("sensors.window_ms", int, 128, "Propagate's backoff window (TinyOS ms)", (1, 2**16 - 1), positive=True),
    P("sensors.pull", bool, True, "run Table II's Pull rule on the static sensors (false: Table I alone, Fig. 3(a))"),
    P("sensors.rules", list, [], "flood runs (`motesim flood --rules`, `kind = \"flood\"`): rule files every static "
      "sensor runs instead of the paper's (relative to the scenario file; they keep their own window)", file=True),
    P("sensors.params", list, [], "flood runs: rule-file parameters, `\"NAME=VALUE\"` strings (`--set rules.NAME=VALUE`)"),
    P("sensors.state", str, "", "flood runs: the rule files' state variable holding the hop count (empty: the one "
      "`leds display` shows, else the one a message carries, else `hopcount`)"),
    P("phenomenon.x", float, 95.0, "where the event is (ft): the owner is the nearest static sensor that is on and "
      "passable", PLACE),
    P("phenomenon.y", float, 95.0, "where the event is (ft)", PLACE),
    P("phenomenon.owner", int, -1, "a mote id to force the owner (-1: nearest)", (-1, MAX_MOTES)),
    P("robot.id", int, -1, "robot's mote id (-1: largest static id + 1)", (-1, MAX_MOTES)),
    P("robot.x", float, 1.0, "start position (ft)", PLACE),
    P("robot.y", float, 1.0, "start position (ft)", PLACE),
    P("robot.heading", float, 45.0, "start heading (degrees counter-clockwise from +x)", (-36000.0, 36000.0)),
    P("robot.firmware", str, "auto", "`rules` (robot.rules + escape.rules), `reference` "
      "(`firmware/robot_reference.py`), or `auto`: rules unless Eq. (1) or the band is asked for",
      choices=("auto", "rules", "reference")),
    P("robot.step", float, 10.0, "step size (ft)", SMALL, positive=True),
    P("robot.escape_step", float, 10.0, "Escape's step size (ft)", SMALL, positive=True),
    P("robot.alert", float, 80.0, "alert threshold (°C): 80 predicts the collision, 100 collides then escapes "
      "(Fig. 6a)", HOT),
    P("robot.speed", float, 2.0, "motor speed (ft/s): a 10-ft step takes 5 s", SMALL, positive=True),
    P("robot.increment", float, 0.5, "motion increment (ft): the pose (thermometer, collisions) is updated this "
      "often", SMALL, positive=True),
    P("robot.link_step", float, 5.0, "the robot's radio links are redrawn every this many feet and at the end of "
      "each step", SMALL, positive=True),
    P("robot.aoa_error", float, 5.0, "AoA error, standard deviation (degrees)", (0.0, 360.0)),
    P("robot.detector_error", float, 15.0, "heat-source detector's angular error, standard deviation (degrees)",
      (0.0, 360.0)),
    P("robot.thermometer_error", float, 0.0, "thermometer noise, standard deviation (°C)", (0.0, 1e6)),
    P("robot.gradient", int, 2, "Eq. (2) (the paper's experiments) or Eq. (1)", choices=(1, 2)),
    P("robot.converge", float, 3.0, "StartMission's wait for the flood to converge (s)", (1e-3, SECONDS),
      positive=True),
    P("robot.collection", str, "quiet", "the guides collection after each step: `quiet` collects until no frame "
      "was heard for 2 W + 2 (T_air + B_max), for 4 W + 52 T_air at most (W = `sensors.window_ms`, T_air and B_max "
      "the radio's frame air time and largest CSMA backoff; docs/reproduction.md), `fixed` for `robot.collect`",
      choices=("quiet", "fixed")),
    P("robot.collect", float, 1.0, "the fixed collection period (s), with `robot.collection = \"fixed\"`",
      (1e-3, SECONDS), positive=True),
    P("robot.sample", float, 0.1, "thermometer sampling period (s; reference firmware, the rule files sample every "
      "250 ms)", (1e-3, SECONDS), positive=True),
    P("robot.max_steps", int, 200, "the reference firmware gives up after this many steps", (1, 10**6),
      positive=True),
    P("robot.guide_range", float, 0.0, "ablation only (an oracle, reference firmware): the robot hears only "
      "sensors within this many feet; 0 = all", LENGTH),
    P("robot.stray_step", int, 0, "after step `stray_step` (> 0) the robot is carried to (stray_x, stray_y) "
      "(Fig. 6b)", (0, 10**6)),
    P("robot.stray_x", float, 0.0, "where the robot is carried (ft)", PLACE),
    P("robot.stray_y", float, 0.0, "where the robot is carried (ft)", PLACE),
    P("robot.step_rule", str, "fixed", "`fixed` (`robot.step` every step) or `dynamic` (Section V-B3's future work, "
      "[robot.md](robot.md#the-dynamic-step-size): the step shrinks on a sharp turn, grows while estimates agree)",
      choices=("fixed", "dynamic")),
    P("robot.step_min", float, 5.0, "dynamic step: the smallest step (ft)", SMALL, positive=True),
    P("robot.step_max", float, 20.0, "dynamic step: the largest step (ft; at least `step_min`)", SMALL,
      positive=True),
    P("robot.turn_threshold", float, 30.0, "dynamic step: a turn between successive gradient estimates sharper "
      "than this (degrees) shrinks the step", (0.0, 180.0)),
    P("robot.step_shrink", float, 0.5, "dynamic step: the factor of a sharp turn", (1e-3, 1.0), positive=True),
    P("robot.step_grow", float, 1.5, "dynamic step: the factor of agreeing estimates", (1.0, 1e3)),
    P("navigation.guide", str, "field", "`field` (every sensor guides: the DH-APF) or `band` (only sensors near "
      "the planned path: the baseline of [5])", choices=("field", "band")),
    P("navigation.band_width", float, 15.0, "half-width of the navigation band (ft)", LENGTH, positive=True),
    P("world.ambient", float, 20.0, "ambient temperature (°C)", HOT),
    P("world.impassable", float, 100.0, "impassable threshold (°C; above `world.ambient`)", HOT),
    P("world.fires", list, [], "`[[world.fires]]`: heat sources", items=True),
    P("world.fires.x", float, 0.0, "centre (ft)", PLACE),
    P("world.fires.y", float, 0.0, "centre (ft)", PLACE),
    P("world.fires.peak", float, 500.0, "peak temperature (°C)", HOT),
    P("world.fires.scale", float, 8.0, "decay length (ft)", SMALL),
    P("world.fires.name", str, "fire", "label"),
    P("world.obstacles", list, [], "`[[world.obstacles]]`: blocks, discs and polygons", items=True),
    P("world.obstacles.shape", str, "rect", "`rect` (`x0 y0 x1 y1`), `circle` (`x y r`) or `polygon` (`points`)",
      choices=("rect", "circle", "polygon")),
    P("world.obstacles.x0", float, 0.0, "rect corner (ft)", PLACE),
    P("world.obstacles.y0", float, 0.0, "rect corner (ft)", PLACE),
    P("world.obstacles.x1", float, 0.0, "rect opposite corner (ft)", PLACE),
    P("world.obstacles.y1", float, 0.0, "rect opposite corner (ft)", PLACE),
    P("world.obstacles.x", float, 0.0, "circle centre (ft)", PLACE),
    P("world.obstacles.y", float, 0.0, "circle centre (ft)", PLACE),
    P("world.obstacles.r", float, 0.0, "circle radius (ft)", LENGTH),
    P("world.obstacles.points", list, [], "polygon corners: at least three `[x, y]` pairs (ft)"),
    P("world.obstacles.motes", str, "off", "sensors inside: `off` or `on`", choices=("off", "on")),
    P("world.obstacles.temperature", float, 0.0, "its temperature (°C; 0 = not hot)", HOT),
    P("world.obstacles.scale", float, 4.0, "how far its heat reaches (ft)", SMALL),
    P("world.obstacles.solid", bool, True, "the robot cannot enter it"),
    P("world.obstacles.name", str, "obstacle", "label"),
    P("world.obstacles.blocks_radio", bool, False, "no radio link crosses it"),
    P("world.walls", list, [], "`[[world.walls]]`: segments the robot cannot cross", items=True),
    P("world.walls.x0", float, 0.0, "one end (ft)", PLACE),
    P("world.walls.y0", float, 0.0, "one end (ft)", PLACE),
    P("world.walls.x1", float, 0.0, "the other end (ft)", PLACE),
    P("world.walls.y1", float, 0.0, "the other end (ft)", PLACE),
    P("anycast.assign", str, "none", "`none`: every robot follows the field to its nearest owner; `claims`: robots "
      "claim owners so that two robots go to the same owner only when there are more robots than owners "
      "([anycast.md](anycast.md#assignment))", choices=("none", "claims")),
    P("anycast.owners", list, [], "`[[anycast.owners]]`: phenomena, each owned by the static sensor nearest to it "
      "([anycast.md](anycast.md)); listed, they replace `[phenomenon]`", items=True),
    P("anycast.owners.name", str, "owner", "label"),
    P("anycast.owners.x", float, 0.0, "where the phenomenon starts (ft)", PLACE),
    P("anycast.owners.y", float, 0.0, "where the phenomenon starts (ft)", PLACE),
    P("anycast.owners.start", float, 1.0, "when its owner is told (s)", (0.0, SECONDS)),
    P("anycast.owners.end", float, -1.0, "when it ends (s; -1: never)", (-1.0, SECONDS)),
    P("anycast.owners.to_x", float, 0.0, "with `speed` > 0: where it moves to in a straight line (ft)", PLACE),
    P("anycast.owners.to_y", float, 0.0, "with `speed` > 0: where it moves to (ft)", PLACE),
    P("anycast.owners.speed", float, 0.0, "how fast it moves (ft/s; 0: it stays); the nearest sensor owns it",
      LENGTH),
    P("anycast.owners.id", int, -1, "a static mote id to force the owner (-1: the nearest; it does not move)",
      (-1, MAX_MOTES)),
    P("anycast.robots", list, [], "`[[anycast.robots]]`: robots, each with its own pose, times, step, Eq. and "
      "alert (the other `[robot]` keys are shared); listed, they replace `[robot]`'s pose", items=True),
    P("anycast.robots.name", str, "robot", "label (the figure's legend)"),
    P("anycast.robots.id", int, -1, "mote id (-1: the next free id after the static ones)", (-1, MAX_MOTES)),
    P("anycast.robots.x", float, 1.0, "start position (ft)", PLACE),
    P("anycast.robots.y", float, 1.0, "start position (ft)", PLACE),
    P("anycast.robots.heading", float, 45.0, "start heading (degrees)", (-36000.0, 36000.0)),
    P("anycast.robots.start", float, 0.0, "when it is switched on (s)", (0.0, SECONDS)),
    P("anycast.robots.end", float, -1.0, "when it is switched off (s; -1: never)", (-1.0, SECONDS)),
    P("anycast.robots.step", float, 10.0, "step size (ft; the first step of a dynamic step)", SMALL, positive=True),
    P("anycast.robots.escape_step", float, 10.0, "Escape's step size (ft)", SMALL, positive=True),
    P("anycast.robots.alert", float, 80.0, "alert threshold (°C)", HOT),
    P("anycast.robots.gradient", int, 2, "Eq. (2), or Eq. (1) (the reference firmware; not with `anycast.assign = "
      "\"claims\"`)", choices=(1, 2)),
    P("anycast.robots.firmware", str, "auto", "`auto`, `rules` or `reference` (the hand-written robot: the "
      "nearest owner only, no claims)",
      choices=("auto", "rules", "reference")),
    P("anycast.robots.step_rule", str, "fixed", "`fixed` or `dynamic` (the `[robot]` section's dynamic-step keys)",
      choices=("fixed", "dynamic")),
)
"""Every scenario parameter, in the order of the files and the docs."""

BY_KEY: dict[str, Param] = {p.key: p for p in PARAMS}
assert len(BY_KEY) == len(PARAMS), "a parameter is declared twice"
ITEM_KEYS: tuple[str, ...] = tuple(p.key for p in PARAMS if p.items)
FILE_KEYS: frozenset[str] = frozenset(p.key for p in PARAMS if p.file)
"""Keys whose values name input files (a trace's run spec refers to its attachments for them)."""


def item_of(key: str) -> str | None:
    """The list-of-tables key a generic key is a field of (``world.fires.x`` -> ``world.fires``), or None."""
    parent = key.rsplit(".", 1)[0]
    return parent if parent in ITEM_KEYS else None


def _defaults() -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
    sections: dict[str, Any] = {}
    items: dict[str, dict[str, Any]] = {key: {} for key in ITEM_KEYS}
    for p in PARAMS:
        parent = item_of(p.key)
        if parent is not None:
            items[parent][p.name] = p.default
        else:
            sections.setdefault(p.section, {})[p.key.split(".", 1)[1]] = p.default
    return sections, items


DEFAULTS, ITEM_DEFAULTS = _defaults()
"""Views of :data:`PARAMS`: every section's keys and defaults, and each list item's fields and defaults."""


__all__ = ["ABSOLUTE_ZERO", "BY_KEY", "DEFAULTS", "FEET", "FILE_KEYS", "ITEM_DEFAULTS", "ITEM_KEYS", "MAX_MOTES", "PARAMS",
           "Param", "SECONDS", "item_of"]


DOC_BEGIN = "<!-- parameters: generated by `python -m motesim.scenarios --doc`; edit motesim/scenarios/schema.py -->"
DOC_END = "<!-- end of parameters -->"


def _number(value: float) -> str:
    if value == 2**63 - 1:
        return "2^63 - 1"
    return str(value) if isinstance(value, int) and abs(value) < 10**7 else f"{value:g}"


def _show(value: Any) -> str:
    if isinstance(value, bool):
        return "`true`" if value else "`false`"
    if isinstance(value, (int, float)):
        return f"`{_number(value)}`"
    if isinstance(value, str):
        return f'`"{value}"`'
    return f"`{value!r}`"


def _allowed(p: Param) -> str:
    if p.choices:
        return ", ".join(f"`{c}`" for c in p.choices)
    if p.range is not None:
        low, high = p.range
        if p.positive and low <= 0:
            return f"above 0, at most {_number(high)}"
        return f"{_number(low)} to {_number(high)}"
    return "above 0" if p.positive else ""


def reference() -> str:
    """The parameter reference of docs/scenarios.md (between :data:`DOC_BEGIN` and :data:`DOC_END`)."""
    rows = [DOC_BEGIN, "", "| key | type | default | allowed | meaning |", "|---|---|---|---|---|"]
    for p in PARAMS:
        parent = item_of(p.key)
        key = f"{parent}.N.{p.name}" if parent else p.key
        kind = "tables" if p.items else p.type.__name__
        default = "—" if p.items else _show(p.default)
        rows.append(f"| `{key}` | {kind} | {default} | {_allowed(p)} | {p.doc} |")
    return "\n".join([*rows, "", DOC_END])
