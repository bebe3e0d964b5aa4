"""A mission's measurements, from what :class:`~motesim.mission.observer.MissionObserver` saw.

All lengths in feet, times in seconds. The paper compares the robot's trajectory l_t with "the shortest routing
path" l_r (Figs. 9-12). Two things make that comparison slippery, so both ends and both paths are reported:

* **Ends.** The robot stops once it hears the owner directly (hop count 1), typically 15-30 ft short of it; the
  routing path runs to the owner. ``l_t`` and ``l_r`` are the paper's lengths; ``final_distance`` is what the robot
  has left to the owner, ``l_t_owner = l_t + final_distance`` ends where ``l_r`` ends, and ``l_r_hop1`` is the
  routing path cut where it reaches its first hop-count-1 sensor (its own "arrival").
* **Paths.** ``l_r`` follows the flood tree's parent chain from the robot's start (the robot's parent when it first
  heard the flood, then each sensor's final parent) to the owner: a shortest path *in hops*, the gray arrows of
  Fig. 3 and the blue dotted polyline. ``l_etx`` is the shortest path over the links from the same first parent to
  the owner by expected transmissions (ETX = 1 / (PRR there x PRR back), links with both PRRs >= 0.1): a shortest
  path over *reliable* links.

Other measures: ``steps`` (``escapes`` of them Escape steps), ``arrived``, ``time_to_arrive``; ``collisions`` and
``min_clearance`` along the trajectory, ``route_clearance`` along the routing path (sampled every 0.5 ft);
``out_of_field``: positions where the robot queried for guidance and heard no guide or had no powered sensor with a
link of drawn PRR >= 0.1, each counted once (and the end position, if out of field); ``oscillation``: total
absolute heading change between consecutive moving steps per foot travelled (deg/ft) and ``oscillation_step`` per
step (deg/step); ``direction_error``: mean angle between each gradient step and the straight line to the owner
(deg; in open fields the ideal direction); ``messages``/``bytes``: static frames sent between mission start and end,
of which ``nav_messages``/``nav_bytes`` replied to the robot; ``flood_messages``: every other static frame until the
end (before the mission: ``flood_messages_before``); ``rejected``: frames dropped as out of range.

Guide diagnostics, per gradient step: ``guides_per_step`` (distinct neighbours heard), ``upstream_per_step`` (of
them with a count below the robot's: the ones Eq. (2) sums), ``misleading_share`` (the share of those upstream
guides whose true bearing is more than 90 degrees from the straight line to the owner: they pull the robot
backwards) and ``lost_reliable`` (powered sensors with a finite count and a link of drawn PRR >= 0.5 to the robot
that it did not hear in the collection period, out of ``reliable_per_step`` such sensors).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from motesim.energy.accounting import energy_columns
from motesim.kernel.clock import ticks_to_seconds
from motesim.mission.build import Built
from motesim.mission.observer import MissionObserver, heading_change
from motesim.robot.robot import wrap
from motesim.routing import reversed_routing_path


@dataclass
class Metrics:
    """One mission's measurements (see the module docstring)."""

    scenario: str
    seed: int
    arrived: bool
    steps: int
    escapes: int
    l_t: float
    l_r: float
    ratio: float
    time_to_arrive: float | None
    mission_start: float | None
    collisions: int
    min_clearance: float
    out_of_field: int
    oscillation: float
    messages: int
    bytes: int
    flood_messages: int
    owner: int
    gradient: int
    guide: str
    final_distance: float
    firmware: str = ""
    l_t_owner: float = 0.0
    ratio_owner: float = 0.0
    l_r_hop1: float = 0.0
    l_etx: float | None = None
    route_hops: int = 0
    etx_hops: int | None = None
    route_clearance: float = math.inf
    oscillation_step: float = 0.0
    direction_error: float | None = None
    nav_messages: int = 0
    nav_bytes: int = 0
    flood_messages_before: int = 0
    guides_per_step: float = 0.0
    rejected: int = 0
    upstream_per_step: float = 0.0
    misleading_share: float | None = None
    lost_reliable: float = 0.0
    reliable_per_step: float = 0.0
    corner_direction_error: float | None = None
    rx_ok: int = 0
    """Static sensors' frames at the robot's radio during the mission, decoded; then lost to a CSMA race
    (``rx_race``), a hidden terminal (``rx_hidden``), loss (``rx_loss``), out of range (``rx_weak``) or while the
    robot was busy (``rx_busy``):
    :class:`motesim.mission.observer.MissionObserver`."""
    rx_race: int = 0
    rx_hidden: int = 0
    rx_loss: int = 0
    rx_weak: int = 0
    rx_busy: int = 0
    energy_j: float | None = None
    """Joules of every mote since the run started (:mod:`motesim.energy`; None when ``energy.platform = "off"``),
    of which ``energy_radio_j`` the radios'; the static sensors' total, largest, radios' share and listening
    seconds, the robot's joules, and every mote's joules as one ``id=J`` string (``energy_per_mote``)."""
    energy_radio_j: float | None = None
    static_energy_j: float | None = None
    static_energy_max_j: float | None = None
    static_radio_j: float | None = None
    static_listen_s: float | None = None
    robot_energy_j: float | None = None
    energy_per_mote: str = ""
    """Mean angle (degrees) between a step's direction and the flood tree's, over the steps within
    :data:`CORNER_RADIUS` of an obstacle's corner (:func:`corner_errors`); None without such steps."""

    def as_dict(self) -> dict[str, Any]:
        """The metrics as a dict; infinite values (no obstacle: clearance inf) become None, for strict JSON."""
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in asdict(self).items()}

    def rows(self) -> list[tuple[str, str]]:
        """(name, formatted value) pairs for tables."""
        def f(v: float | None, unit: str = "", digits: int = 1) -> str:
            if v is None:
                return "-"
            if isinstance(v, float) and math.isinf(v):
                return "inf"
            return f"{v:.{digits}f}{unit}"

        def clear(v: float) -> str:  # no obstacle or fire: infinite clearance, null in --json
            return "- (nothing to hit)" if math.isinf(v) else f(v, " ft")
        return [
            ("scenario", self.scenario), ("seed", str(self.seed)),
            ("arrived (hop count 1)", "yes" if self.arrived else "no"),
            ("time to arrive", f(self.time_to_arrive, " s")),
            ("steps (escapes)", f"{self.steps} ({self.escapes})"),
            ("trajectory length l_t", f(self.l_t, " ft")),
            ("routing path length l_r (flood tree)", f"{f(self.l_r, ' ft')} ({self.route_hops} hops)"),
            ("l_t / l_r", f(self.ratio, "", 2)),
            ("distance to owner at end", f(self.final_distance, " ft")),
            ("l_t + that / l_r (same end)", f(self.ratio_owner, "", 2)),
            ("routing path to its first hop-1 sensor", f(self.l_r_hop1, " ft")),
            ("shortest ETX path l_etx", f(self.l_etx, " ft")),
            ("collisions / minimum clearance", f"{self.collisions} / {clear(self.min_clearance)}"),
            ("routing path clearance", clear(self.route_clearance)),
            ("out-of-field events", str(self.out_of_field)),
            ("oscillation", f"{f(self.oscillation, ' deg/ft', 2)}, {f(self.oscillation_step, ' deg/step', 1)}"),
            ("direction error (to owner)", f(self.direction_error, " deg")),
            ("static msgs / bytes in mission", f"{self.messages} / {self.bytes}"),
            ("  of which replies to the robot", f"{self.nav_messages} / {self.nav_bytes}"),
            ("flood messages: whole run / before the mission", f"{self.flood_messages} / "
                                                                f"{self.flood_messages_before}"),
            ("energy: static sensors / robot / all (J)", "-" if self.energy_j is None else
             f"{self.static_energy_j:.3f} / {self.robot_energy_j:.3f} / {self.energy_j:.3f}"),
            ("gradient / guide", f"Eq. ({self.gradient}) / {self.guide}"),
            ("robot / sensor firmware", self.firmware),
        ]


def xy(built: Built, node_id: int) -> tuple[float, float]:
    mote = built.sim.motes[node_id]
    return mote.position if built.sim.started else mote._start_xy


def routing_path(built: Built, obs: MissionObserver) -> list[tuple[int, float, float]]:
    """The reversed routing path (:func:`motesim.routing.reversed_routing_path`) as (id, x, y)."""
    return reversed_routing_path(obs.robot_id, obs.start_xy, obs.robot_first_parent, obs.parents,
                                 lambda node: xy(built, node) if node in built.sim.motes else None, obs.owner)


def etx_path(built: Built, obs: MissionObserver, min_prr: float = 0.1) -> list[tuple[int, float, float]] | None:
    """The shortest path by ETX from the robot's first parent to the owner over powered static sensors (with the
    robot's start first), or None when there is none."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    first = obs.robot_first_parent
    sim = built.sim
    if first is None or first not in sim.motes or not hasattr(sim.channel, "links"):
        return None
    src, dst, prr, _ = sim.channel.links()
    n = len(sim.motes)
    fwd = np.zeros((n, n))
    fwd[src, dst] = prr
    motes = sorted(sim.motes.values(), key=lambda m: m.index)
    powered = np.array([m.on or not sim.started for m in motes], dtype=np.bool_)
    static = np.zeros(n, dtype=np.bool_)
    for node_id in built.static_ids:
        static[sim.motes[node_id].index] = True
    ok = (fwd >= min_prr) & (fwd.T >= min_prr) & (powered & static)[:, None] & (powered & static)[None, :]
    rows, cols = np.nonzero(ok)
    weights = 1.0 / (fwd[rows, cols] * fwd.T[rows, cols])
    graph = csr_matrix((weights, (rows, cols)), shape=(n, n))
    start, goal = sim.motes[first].index, sim.motes[obs.owner].index
    dist, pred = dijkstra(graph, indices=start, return_predecessors=True)
    if not math.isfinite(dist[goal]):
        return None
    ids = [m.id for m in motes]
    chain = [goal]
    while chain[-1] != start:
        chain.append(int(pred[chain[-1]]))
    x0, y0 = obs.start_xy
    return [(obs.robot_id, x0, y0)] + [(ids[i], *xy(built, ids[i])) for i in reversed(chain)]


def polyline_length(points: list[tuple[int, float, float]]) -> float:
    return sum(math.hypot(b[1] - a[1], b[2] - a[2]) for a, b in zip(points, points[1:]))


def polyline_clearance(built: Built, points: list[tuple[int, float, float]], every: float = 0.5) -> float:
    """Smallest :meth:`World.clearance` along a polyline, sampled every ``every`` feet."""
    world = built.world
    best = math.inf
    for a, b in zip(points, points[1:]):
        length = math.hypot(b[1] - a[1], b[2] - a[2])
        count = max(1, math.ceil(length / every))
        for i in range(count + 1):
            t = i / count
            best = min(best, world.clearance(a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t))
    return best


CORNER_RADIUS = 15.0
"""Feet from an obstacle's corner within which a step counts as turning a corner."""


def _corners(built: Built) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for o in built.world.obstacles:
        if o.shape == "rect":
            out += [(o.x0, o.y0), (o.x0, o.y1), (o.x1, o.y0), (o.x1, o.y1)]
        elif o.shape == "polygon":
            out += [(float(p[0]), float(p[1])) for p in o.points]
    return out


def corner_errors(built: Built, obs: MissionObserver) -> list[float]:
    """For each gradient step within :data:`CORNER_RADIUS` of an obstacle's corner, the angle (degrees) between the
    direction chosen and the flood tree's direction there: from the step's position to the sensor two parents up
    the tree from the sensor nearest the robot (in corridors the straight line to the owner crosses the barriers)."""
    corners = _corners(built)
    nodes = [n for n in obs.parents if n in built.sim.motes]
    if not corners or not nodes:
        return []
    places = {n: xy(built, n) for n in nodes}
    out = []
    for s in obs.mission_steps():
        if s.kind != "gradient" or math.hypot(s.gx, s.gy) <= 1e-9:
            continue
        if min(math.hypot(s.x - cx, s.y - cy) for cx, cy in corners) > CORNER_RADIUS:
            continue
        node: int | None = min(nodes, key=lambda n: math.hypot(places[n][0] - s.x, places[n][1] - s.y))
        for _ in range(2):
            up = obs.parents.get(node) if node is not None else None
            if up is None or up not in built.sim.motes:
                break
            node = up
        if node is None:
            continue
        tx, ty = xy(built, node)
        if math.hypot(tx - s.x, ty - s.y) <= 1e-9:
            continue
        out.append(abs(math.degrees(wrap(math.atan2(s.gy, s.gx) - math.atan2(ty - s.y, tx - s.x)))))
    return out


def step_table(built: Built, obs: MissionObserver) -> list[dict[str, Any]]:
    """One row per gradient step of the mission: where the robot stood, the direction it chose and the straight
    line to the owner (degrees, global frame) and the angle between them; the guides it heard, the upstream ones
    Eq. (2) sums, how many of those pull backwards (bearing more than 90 degrees off the line to the owner), and the
    reliable neighbours (PRR >= 0.5, finite count) it did not hear."""
    ox, oy = xy(built, obs.owner)
    rows = []
    for s in obs.mission_steps():
        if s.kind != "gradient" or s.hopcount is None:
            continue
        to_owner = math.atan2(oy - s.y, ox - s.x)
        moving = math.hypot(s.gx, s.gy) > 1e-9
        chosen = math.atan2(s.gy, s.gx)
        ups = [n for n, h, _ in s.guides if h < s.hopcount]
        misleading = 0
        for n in ups:
            nx, ny = xy(built, n)
            if abs(wrap(math.atan2(ny - s.y, nx - s.x) - to_owner)) > math.pi / 2:
                misleading += 1
        heard = {n for n, _, _ in s.guides}
        rows.append({
            "time": round(ticks_to_seconds(s.time), 6), "x": round(s.x, 3), "y": round(s.y, 3),
            "hopcount": s.hopcount, "chosen_deg": round(math.degrees(chosen), 2) if moving else None,
            "to_owner_deg": round(math.degrees(to_owner), 2),
            "direction_error": abs(math.degrees(wrap(chosen - to_owner))) if moving else None,
            "guides": len(heard), "upstream": len(ups), "misleading": misleading,
            "reliable": len(s.reliable), "lost_reliable": len(set(s.reliable) - heard),
            "upstream_ids": " ".join(str(n) for n in ups),
            "lost_ids": " ".join(str(n) for n in sorted(set(s.reliable) - heard)),
        })
    return rows


def measure(built: Built, obs: MissionObserver) -> Metrics:
    """The metrics of the mission so far."""
    scn = built.scenario
    robot = obs.robot
    since = obs.start_time or 0
    l_t = robot.path_length(since, obs.end_time)
    path = routing_path(built, obs)
    l_r = polyline_length(path)
    hop1 = next((i for i, (node, _, _) in enumerate(path) if obs.hopcounts.get(node) == 1), len(path) - 1)
    l_r_hop1 = polyline_length(path[: hop1 + 1])
    etx = etx_path(built, obs)
    steps = obs.mission_steps()
    moving = [s for s in steps if math.hypot(s.gx, s.gy) > 1e-9]  # a zero force turns nothing
    turning = sum(heading_change(a, b) for a, b in zip(moving, moving[1:]))
    ox, oy = xy(built, obs.owner)
    table = step_table(built, obs)
    errors = [row["direction_error"] for row in table if row["direction_error"] is not None]
    corner = corner_errors(built, obs)
    up_counts = [row["upstream"] for row in table]
    misleading = sum(row["misleading"] for row in table)
    lost = [row["lost_reliable"] for row in table]
    out = sum(1 for s in steps if not s.covered) + (0 if not steps or obs.covered() else 1)
    final = math.hypot(robot.x - ox, robot.y - oy)
    mission_start = ticks_to_seconds(obs.start_time) if obs.start_time is not None else None
    tta = ticks_to_seconds(obs.end_time - obs.start_time) \
        if obs.arrived and obs.start_time is not None and obs.end_time is not None else None
    from motesim.mission.firmware_choice import robot_firmware_name

    energy: dict[str, Any] = {}
    if built.sim.energy_meter is not None:
        accounts = built.sim.energy()
        energy = energy_columns(accounts, built.static_ids)
        energy["robot_energy_j"] = round(accounts[robot.id].joules, 6) if robot.id in accounts else 0.0
    return Metrics(**energy,
        scenario=scn.name, seed=built.seed, arrived=obs.arrived, steps=len(steps),
        escapes=sum(1 for s in steps if s.kind == "escape"), l_t=l_t, l_r=l_r,
        ratio=l_t / l_r if l_r > 0 else math.inf, time_to_arrive=tta, mission_start=mission_start,
        collisions=len(robot.collisions), min_clearance=robot.min_clearance, out_of_field=out,
        oscillation=math.degrees(turning) / l_t if l_t > 0 else 0.0,
        messages=obs.messages, bytes=obs.bytes, flood_messages=obs.flood_messages, owner=obs.owner,
        gradient=scn["robot.gradient"], guide=scn["navigation.guide"],
        firmware=f"{robot_firmware_name(scn)} / {scn['sensors.firmware']}", final_distance=final,
        l_t_owner=l_t + final, ratio_owner=(l_t + final) / l_r if l_r > 0 else math.inf, l_r_hop1=l_r_hop1,
        l_etx=polyline_length(etx) if etx is not None else None, route_hops=len(path) - 1,
        etx_hops=len(etx) - 1 if etx is not None else None, route_clearance=polyline_clearance(built, path),
        oscillation_step=math.degrees(turning) / (len(moving) - 1) if len(moving) > 1 else 0.0,
        direction_error=sum(errors) / len(errors) if errors else None,
        nav_messages=obs.nav_messages, nav_bytes=obs.nav_bytes, flood_messages_before=obs.flood_messages_before,
        guides_per_step=sum(len(s.guides) for s in steps) / len(steps) if steps else 0.0,
        rejected=built.sim.stats()["rejected"],
        upstream_per_step=sum(up_counts) / len(up_counts) if up_counts else 0.0,
        misleading_share=misleading / sum(up_counts) if sum(up_counts) else None,
        lost_reliable=sum(lost) / len(lost) if lost else 0.0,
        reliable_per_step=sum(row["reliable"] for row in table) / len(table) if table else 0.0,
        corner_direction_error=sum(corner) / len(corner) if corner else None,
        rx_ok=obs.robot_rx["ok"], rx_race=obs.robot_rx["race"], rx_hidden=obs.robot_rx["hidden"],
        rx_loss=obs.robot_rx["loss"], rx_weak=obs.robot_rx["weak"], rx_busy=obs.robot_rx["busy"],
    )

