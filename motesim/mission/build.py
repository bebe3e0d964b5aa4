"""Build a mission from a scenario: the world, the channel, the static field, the robot and the event owner.

``build(scenario, seed)`` is pure in the sense that matters: the same scenario and seed give the same simulation,
event for event. Nothing is run here; :class:`motesim.mission.Mission` runs it and
:class:`motesim.mission.observer.MissionObserver` measures it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from motesim.kernel.rng import RandomStreams
from motesim.nesc.component import Configuration
from motesim.mission.firmware_choice import robot_firmware, sensor_firmware
from motesim.radio.channel import EmpiricalChannel
from motesim.radio.lossybuilder import grid_positions
from motesim.radio.lossychannel import LossyChannel
from motesim.radio.lpl import LowPowerListening
from motesim.radio.models import MediumFactory, RadioSetup, profile_model, radio_model
from motesim.radio.nss import LossyTopology, read_nss
from motesim.radio.obstruction import Obstruction, blockers_of
from motesim.robot.robot import Robot
from motesim.scenarios import Scenario, ScenarioError
from motesim.simulation import Simulation
from motesim.topology import Topology, TopologyError, disturbed_grid, grid, load as load_topology, uniform_random
from motesim.world import World, WorldError

if TYPE_CHECKING:
    from motesim.mission.anycast import OwnerPlan


@dataclass
class Built:
    """What :func:`build` made: the simulation and the parts a mission measures."""

    scenario: Scenario
    seed: int
    sim: Simulation
    world: World
    topology: Topology
    static_ids: list[int]
    robot: Robot
    owner: int
    switched_off: list[int]
    robots: list[Robot] = field(default_factory=list)
    """Every robot, the first being ``robot`` (:mod:`motesim.mission.anycast`: ``[[anycast.robots]]``)."""
    owners: list[int] = field(default_factory=list)
    """Every mote that owns a phenomenon at some time, the first being ``owner``."""
    plan: "OwnerPlan | None" = None
    """The owners' schedule in an anycast mission (None: the single owner of ``[phenomenon]``)."""

    def __post_init__(self) -> None:
        self.robots = self.robots or [self.robot]
        self.owners = self.owners or [self.owner]


LEGACY_DRAW = 0x70F0
"""The spawn key of ``topology.draw = "legacy"``: ``SeedSequence(entropy=seed, spawn_key=(0x70F0,))``, the stream
``motesim flood --topology disturbed-grid`` has always drawn its positions from."""


DRAW_STREAMS = {"kernel": "topology", "tython": "tython-placement"}
"""The kernel stream each ``topology.draw`` but ``legacy`` draws from."""


def topology_rng(scn: Scenario, sim: Simulation | None = None, seed: int | None = None) -> np.random.Generator:
    """The stream the random topology kinds draw from: the run's ``topology`` stream (``topology.draw =
    "kernel"``), its ``tython-placement`` stream (``"tython"``), or the legacy flood stream of the same seed."""
    root = int(scn["run.seed"] if seed is None else seed) if sim is None else sim.kernel.random.seed
    draw = scn["topology.draw"]
    if draw == "legacy":
        return np.random.default_rng(np.random.SeedSequence(entropy=root, spawn_key=(LEGACY_DRAW,)))
    if sim is not None:
        return sim.kernel.random.for_model(DRAW_STREAMS[draw])
    return RandomStreams(root).for_model(DRAW_STREAMS[draw])


def build_topology(scn: Scenario, sim: Simulation | None = None, seed: int | None = None) -> Topology:
    """The scenario's static motes; the random kinds draw from :func:`topology_rng` (without a simulation, from
    that stream of ``seed``: the same positions)."""
    topo = scn.section("topology")
    rng = topology_rng(scn, sim, seed)
    kind = topo["kind"]
    count = topo["motes"]
    origin = (0.0, 0.0) if topo["origin"] == "corner" else None
    if kind == "grid":
        result = grid(topo["columns"], topo["rows"], topo["spacing"], origin)
    elif kind == "disturbed":
        result = disturbed_grid(topo["columns"], topo["rows"], topo["spacing"], topo["disturbance"], rng=rng,
                                origin=origin)
    elif kind == "random":
        fld = scn.section("field")
        return _excluded(scn, uniform_random(count or topo["columns"] * topo["rows"], fld["width"], fld["height"],
                                             rng=rng, pairs=topo["draw"] == "tython"))
    elif kind == "ids":
        ids = tuple(int(i) for i in topo["ids"])
        return _excluded(scn, Topology(ids, np.zeros((len(ids), 2))))
    elif kind == "nss":
        return _excluded(scn, _nss_topology(scn))
    else:
        return _excluded(scn, load_topology(_relative(scn, topo["file"])))
    if count and count != len(result):
        result = Topology(result.ids[:count], result.positions[:count])
    return _excluded(scn, result)


def _excluded(scn: Scenario, result: Topology) -> Topology:
    """``result`` without the motes of ``topology.exclude``."""
    exclude = set(int(i) for i in scn["topology.exclude"])
    if exclude:
        keep = [i for i, node in enumerate(result.ids) if node not in exclude]
        result = Topology(tuple(result.ids[i] for i in keep), result.positions[keep])
    return result


def _relative(scn: Scenario, name: str) -> Path:
    """A path the scenario names, relative to the scenario file."""
    path = Path(name)
    if not path.is_absolute() and scn.source and Path(scn.source).exists():
        path = Path(scn.source).parent / path
    return path


def _nss_topology(scn: Scenario) -> Topology:
    """``topology.kind = "nss"``: the motes of the .nss file, at ``topology.positions`` (an ``id x y`` file) or on
    LossyBuilder's grid (``columns`` x ``rows`` at ``spacing``: mote ``i * rows + j`` at ``(10 + i*s, 10 + j*s)``)."""
    topo = scn.section("topology")
    count = topo["motes"]
    if topo["positions"]:
        placed = load_topology(_relative(scn, topo["positions"]))
        order = np.argsort(placed.ids, kind="stable")
        result = Topology(tuple(placed.ids[i] for i in order), placed.positions[order])
        if count and result.ids != tuple(range(count)):
            raise TopologyError(f"{topo['positions']} must place motes 0..{count - 1} (topology.motes = {count}), "
                                "one line each")
    else:
        positions = grid_positions(topo["columns"], topo["rows"], topo["spacing"])
        count = count or len(positions)
        result = Topology(tuple(range(count)), positions[:count])
    lossy = lossy_topology(scn)
    named = max(result.ids) + 1
    if lossy.n > named and not topo["motes"]:  # with topology.motes, links of motes past the run's are unused
        raise TopologyError(f"{topo['file']} names mote {lossy.n - 1}, but the topology places motes up to "
                            f"{named - 1} only")
    return result


def lossy_topology(scn: Scenario) -> LossyTopology:
    """The .nss file of ``topology.kind = "nss"``."""
    return read_nss(_relative(scn, scn["topology.file"]))


def build_world(scn: Scenario) -> World:
    w = scn.section("world")
    fld = scn.section("field")
    world = World(fld["width"], fld["height"], w["ambient"], w["impassable"])
    for fire in w["fires"]:
        world.add_fire(fire["x"], fire["y"], fire["peak"], fire["scale"], fire["name"])
    for o in w["obstacles"]:
        params = dict(o)
        params["temperature"] = o["temperature"] if o["temperature"] > w["ambient"] else None
        world.add_obstacle(**params)
    for wall in w["walls"]:
        world.add_wall(wall["x0"], wall["y0"], wall["x1"], wall["y1"])
    return world


def build_channel(scn: Scenario, world: World) -> EmpiricalChannel:
    """``radio.model``: TOSSIM 1.x's empirical channel, the CC2420 model or the ideal unit disk, each obstructed
    where the world blocks the radio (one :class:`Obstruction` effect); ``auto``: the profile's own (mica:
    empirical, cc2420: CC2420)."""
    radio = scn.section("radio")
    blockers = blockers_of(world)
    model = radio["model"]
    if model == "auto":
        model = profile_model(radio["profile"])
    if model == "gain":
        raise ScenarioError("radio.model = 'gain' has no link model of positions: its links are a TOSSIM 2 "
                            "driver's gain table (build_radio)")
    if scn["topology.kind"] == "nss":
        if blockers:
            raise ScenarioError("topology.kind = 'nss' fixes every link of the static motes; obstacles that block "
                                "the radio (blocks_radio = true) cannot act on them")
        if model != "empirical" or radio["doi"]:
            raise ScenarioError("topology.kind = 'nss' takes its links from the file: radio.model must be "
                                "'empirical' or 'auto' with the mica profile (for the motes it does not name, such "
                                "as the robot) and radio.doi 0")
        return LossyChannel(lossy_topology(scn), others=radio["unnamed"], k=radio["k"])
    if model == "cc2420":
        if radio["profile"] != "cc2420":
            raise ScenarioError(f"radio.model = 'cc2420' is the CC2420's link model: it needs radio.profile = "
                                f"'cc2420', got {radio['profile']!r}")
        if radio["doi"]:
            raise ScenarioError("radio.doi (irregularity) is an option of the empirical model, not of the cc2420 "
                                "model")
    channel = radio_model(model, k=radio["k"], doi=radio["doi"], radius=radio["radius"]).channel
    assert isinstance(channel, EmpiricalChannel)  # scenarios offer the position-based models only
    if blockers:
        channel.add_effect(Obstruction(tuple(blockers)))
    return channel


def build_radio(scn: Scenario, world: World, gain: MediumFactory | None = None) -> RadioSetup:
    """The scenario's radio: :func:`build_channel` over the bit-error medium, or for ``radio.model = "gain"``
    TOSSIM 2's gain medium ``gain`` (a TOSSIM 2 driver's: its gain table, noise and CSMA settings are the
    driver's calls, :mod:`tossim_compat.TOSSIM`), which no other model takes."""
    radio = scn.section("radio")
    if radio["model"] != "gain":
        if gain is not None:
            raise ScenarioError(f"a TOSSIM 2 gain table was given, but radio.model = {radio['model']!r}; the gain "
                                "table is radio.model = 'gain'")
        return RadioSetup(build_channel(scn, world))
    if gain is None:
        raise ScenarioError("radio.model = 'gain' takes its links and noise from a TOSSIM 2 driver "
                            "(tossim_compat.TOSSIM, docs/tossim2.md); a scenario cannot give them")
    if radio["profile"] != "cc2420":
        raise ScenarioError(f"radio.model = 'gain' is TOSSIM 2's CC2420 radio: it needs radio.profile = 'cc2420', "
                            f"got {radio['profile']!r}")
    if blockers_of(world) or radio["doi"] or radio["lpl_ms"]:
        raise ScenarioError("radio.model = 'gain' takes no radio-blocking obstacles, radio.doi or radio.lpl_ms: "
                            "its links are the gain table's")
    return RadioSetup(None, gain)


def build_lpl(scn: Scenario) -> LowPowerListening | None:
    """``radio.lpl_ms``, ``radio.lpl_check_ms``: low-power listening, or None (0 ms: always listening)."""
    radio = scn.section("radio")
    if radio["lpl_ms"] and radio["lpl_check_ms"] >= radio["lpl_ms"]:
        raise ScenarioError(f"radio.lpl_check_ms = {radio['lpl_check_ms']:g} must be shorter than radio.lpl_ms = "
                            f"{radio['lpl_ms']:g} (a channel check takes part of the check interval)")
    return LowPowerListening.from_ms(radio["lpl_ms"], radio["lpl_check_ms"])


def choose_owner(scn: Scenario, topology: Topology, world: World, switched_off: list[int]) -> int:
    """``phenomenon.owner``, or the powered passable sensor nearest the phenomenon."""
    ph = scn.section("phenomenon")
    if ph["owner"] >= 0:
        if ph["owner"] not in topology.ids:
            raise ScenarioError(f"phenomenon.owner {ph['owner']} is not a static sensor's id")
        return int(ph["owner"])
    off = set(switched_off)
    best: tuple[float, int] | None = None
    for node_id, x, y in topology:
        if node_id in off or world.is_impassable(x, y):
            continue
        d = math.hypot(x - ph["x"], y - ph["y"])
        if best is None or d < best[0]:
            best = (d, node_id)
    if best is None:
        raise ScenarioError("no static sensor can own the phenomenon: all are off or in impassable space")
    return best[1]


def _physics_error(scenario: Scenario, exc: Exception) -> ScenarioError:
    """A value the physics refuses: name the file and the overrides, which may be what gave it."""
    given = "".join(f" --set {item}" for item in scenario.overrides)
    return ScenarioError(f"{scenario.source or scenario.name}{' with' + given if given else ''}: {exc}")


def build(scenario: Scenario, seed: int | None = None) -> Built:
    """The simulation of one mission, not yet run; errors are :class:`ScenarioError` naming the scenario."""
    try:
        return _build(scenario, seed)
    except ScenarioError:
        raise
    except (TopologyError, WorldError, ValueError) as exc:  # a parameter the physics refuses: name the file
        raise _physics_error(scenario, exc) from None


def validate(scenario: Scenario, seed: int | None = None) -> None:
    """Check what :func:`build` would refuse, without building the network: the world, the channel, the topology
    (read or drawn as the build would), the robot's start and id, and the phenomenon's owner. Raises the
    :class:`ScenarioError` the build would raise."""
    try:
        world = build_world(scenario)
        build_radio(scenario, world)
        topology = build_topology(scenario, seed=seed)
        _check_robot(scenario, world, list(topology.ids))
        switched_off = world.switched_off(topology)
        choose_owner(scenario, topology, world, switched_off)
    except ScenarioError:
        raise
    except (TopologyError, WorldError, ValueError) as exc:
        raise _physics_error(scenario, exc) from None


@dataclass
class Network:
    """What :func:`build_network` made: the static field, its world and the event owner (no robot)."""

    sim: Simulation
    world: World
    topology: Topology
    owner: int
    switched_off: list[int]


Firmware = Callable[[], Configuration]
"""A factory of one static mote's firmware."""


def build_network(scenario: Scenario, seed: int | None = None, firmware: Firmware | None = None,
                  gain: MediumFactory | None = None) -> Network:
    """The scenario's static field alone, no robot: the network every command builds (``motesim flood``, flood
    sweeps, Tython's ``sim.exec``, TOSSIM 2 drivers). ``firmware``: what every static mote runs instead of the
    scenario's ``sensors.firmware`` (rule files a command was given, a Tython or TOSSIM 2 application);
    ``gain``: the gain medium of ``radio.model = "gain"`` (a TOSSIM 2 driver's, :func:`build_radio`). A field
    without motes has no owner (-1)."""
    try:
        _, sim, world, topology, _ = _static_field(scenario, seed, firmware, gain)
        switched_off = list(world.install(sim, list(topology.ids)))
        owner = choose_owner(scenario, topology, world, switched_off) if topology.ids else -1
        return Network(sim, world, topology, owner, switched_off)
    except ScenarioError:
        raise
    except (TopologyError, WorldError, ValueError) as exc:
        raise _physics_error(scenario, exc) from None


def build_field(scenario: Scenario, seed: int | None = None) -> tuple[Simulation, int]:
    """The scenario's static field alone, no robot (the flood experiments): the simulation and the owner."""
    network = build_network(scenario, seed)
    return network.sim, network.owner


def _static_field(scenario: Scenario, seed: int | None, firmware: Firmware | None = None,
                  gain: MediumFactory | None = None) -> tuple[int, Simulation, World, Topology, dict[str, Any]]:
    """The world, the simulation and the static sensors with their firmware (and its cache, which the robot's
    rule firmware shares): the part of a mission that :func:`build_network` builds alone."""
    seed = int(scenario["run.seed"] if seed is None else seed)
    world = build_world(scenario)
    radio = build_radio(scenario, world, gain)
    sim = Simulation(seed=seed, **radio.simulation_kwargs(), profile=scenario["radio.profile"],
                     boot_spread=scenario["run.boot_spread"], lpl=build_lpl(scenario))
    if radio.channel is None:
        sim.radio_startup = 0  # TOSSIM 2's radio: startDone is a posted task
    if scenario["energy.platform"] != "off":
        sim.enable_energy(scenario["energy.platform"])
    topology = build_topology(scenario, sim)
    cache: dict[str, Any] = {}
    booted = scenario["run.booted"]
    for index, (node_id, x, y) in enumerate(topology):
        sim.add_mote(node_id, x, y, sensor_firmware(scenario, cache) if firmware is None else firmware(),
                     powered=booted < 0 or index < booted)
    _bind_ids(sim)
    return seed, sim, world, topology, cache


def _bind_ids(sim: Simulation) -> None:
    """Tell a .nss channel which mote each radio index is (the motes added so far, in index order)."""
    if isinstance(sim.channel, LossyChannel):
        sim.channel.ids = tuple(sim.mote_at_index(i).id for i in range(len(sim)))


def _check_robot(scenario: Scenario, world: World, static_ids: list[int]) -> int:
    """The robot's id, once its start and id are known to be usable."""
    r = scenario.section("robot")
    if world.is_impassable(r["x"], r["y"]):
        raise ScenarioError(f"robot.x, robot.y = ({r['x']:g}, {r['y']:g}) is in impassable space (inside a fire "
                            "or a solid obstacle): the robot must start where it may stand")
    if not static_ids:
        raise ScenarioError(f"{scenario.source or scenario.name}: the topology has no static sensor left "
                            f"(topology.exclude lists all {len(scenario['topology.exclude'])} of its motes)")
    robot_id = int(r["id"]) if r["id"] >= 0 else max(static_ids) + 1
    if robot_id in static_ids:
        raise ScenarioError(f"robot.id {robot_id} is already a static sensor's id")
    return robot_id


def _build(scenario: Scenario, seed: int | None) -> Built:
    from motesim.mission.anycast import build_anycast, is_anycast

    if is_anycast(scenario):
        return build_anycast(scenario, seed)
    seed, sim, world, topology, cache = _static_field(scenario, seed)
    static_ids = list(topology.ids)
    r = scenario.section("robot")
    robot_id = _check_robot(scenario, world, static_ids)
    robot = Robot(sim, world, robot_id, r["x"], r["y"], robot_firmware(scenario, cache),
                  heading=math.radians(r["heading"]), speed=r["speed"], increment=r["increment"],
                  link_step=r["link_step"], aoa_error=r["aoa_error"], detector_error=r["detector_error"],
                  thermometer_error=r["thermometer_error"])
    _bind_ids(sim)
    switched_off = list(world.install(sim, static_ids))
    owner = choose_owner(scenario, topology, world, switched_off)
    sim.inject(owner, "owner", at=scenario["run.flood_start"])
    sim.metadata.update({"scenario": scenario.name, "overrides": list(scenario.overrides),
                         "robot": robot_id, "owner": owner, "world": world.describe()})
    return Built(scenario, seed, sim, world, topology, static_ids, robot, owner, switched_off)
