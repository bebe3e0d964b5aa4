"""World model: see :mod:`motesim.world` for the physics. Everything is in feet and degrees Celsius."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Iterable, Sequence

import numpy as np

from motesim.errors import MotesimError
from motesim.world.geometry import point_in_polygon, segment_distance, segment_intersection, segment_nearest

if TYPE_CHECKING:
    from motesim.mote import Mote
    from motesim.simulation import Simulation


class WorldError(MotesimError, ValueError):
    """A world parameter is unusable (the message names it)."""


def _finite(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise WorldError(f"{name} must be a finite number, got {value!r}")
    return float(value)


def _positive(name: str, value: Any) -> float:
    value = _finite(name, value)
    if value <= 0:
        raise WorldError(f"{name} must be positive, got {value!r}")
    return value


def fall_off(distance: float | np.ndarray, scale: float) -> float | np.ndarray:
    """The heat fall-off law: 1 at distance 0, 1/2 at ``scale`` feet, ~ (scale/d)^2 far away."""
    return 1.0 / (1.0 + (np.asarray(distance) / scale) ** 2)


@dataclass(eq=False)
class HeatSource:
    """A point heat source (a fire, or a hot SimObject): ``peak`` °C at its centre, fall-off scale ``scale`` ft."""

    x: float
    y: float
    peak: float = 500.0
    scale: float = 8.0
    name: str = "fire"

    def __post_init__(self) -> None:
        self.x = _finite("fire x", self.x)
        self.y = _finite("fire y", self.y)
        self.peak = _finite("fire peak", self.peak)
        self.scale = _positive("fire scale", self.scale)

    def distance(self, x: Any, y: Any) -> Any:
        return np.hypot(np.asarray(x) - self.x, np.asarray(y) - self.y)

    def contribution(self, x: Any, y: Any, ambient: float) -> Any:
        return (self.peak - ambient) * fall_off(self.distance(x, y), self.scale)

    def radius_at(self, temperature: float, ambient: float) -> float:
        """Distance (ft) at which this source alone raises the ambient to ``temperature`` (0 if it never does)."""
        if self.peak <= temperature or temperature <= ambient:
            return 0.0 if self.peak <= temperature else math.inf
        return self.scale * math.sqrt((self.peak - ambient) / (temperature - ambient) - 1.0)

    def away(self, x: float, y: float) -> tuple[float, float]:
        """Unit vector (global frame) pointing from the source to (x, y)."""
        dx, dy = x - self.x, y - self.y
        norm = math.hypot(dx, dy)
        return (1.0, 0.0) if norm < 1e-9 else (dx / norm, dy / norm)


@dataclass(eq=False)
class Obstacle:
    """A region: ``shape`` ``rect`` (``x0 y0 x1 y1``), ``circle`` (``x y r``) or ``polygon`` (``points``).

    ``motes = "off"`` switches off the static sensors inside; ``temperature`` (°C, optional) makes it hot with
    fall-off ``scale`` ft outside; ``solid`` makes its inside impassable whatever the temperature; ``blocks_radio``
    (rect and circle only) cuts every radio link crossing it (walls of a building; see :mod:`motesim.radio.obstruction`).
    """

    shape: str = "rect"
    x0: float = 0.0
    y0: float = 0.0
    x1: float = 0.0
    y1: float = 0.0
    x: float = 0.0
    y: float = 0.0
    r: float = 0.0
    points: Sequence[Sequence[float]] = ()
    motes: str = "off"
    temperature: float | None = None
    scale: float = 4.0
    solid: bool = True
    name: str = "obstacle"
    blocks_radio: bool = False

    def __post_init__(self) -> None:
        if self.blocks_radio and self.shape == "polygon":
            raise WorldError("only rect and circle obstacles can block radio")
        if self.shape not in ("rect", "circle", "polygon"):
            raise WorldError(f"obstacle shape must be rect, circle or polygon, got {self.shape!r}")
        if self.motes not in ("off", "on"):
            raise WorldError(f"obstacle motes must be 'off' or 'on', got {self.motes!r}")
        if self.shape == "rect":
            self.x0, self.x1 = sorted((_finite("obstacle x0", self.x0), _finite("obstacle x1", self.x1)))
            self.y0, self.y1 = sorted((_finite("obstacle y0", self.y0), _finite("obstacle y1", self.y1)))
        elif self.shape == "circle":
            self.x, self.y = _finite("obstacle x", self.x), _finite("obstacle y", self.y)
            self.r = _positive("obstacle r", self.r)
        else:
            pts = [(float(p[0]), float(p[1])) for p in self.points]
            if len(pts) < 3:
                raise WorldError("a polygon obstacle needs at least 3 points")
            self.points = pts
        if self.temperature is not None:
            self.temperature = _finite("obstacle temperature", self.temperature)
        self.scale = _positive("obstacle scale", self.scale)

    def signed_distance(self, x: float, y: float) -> float:
        """Distance (ft) from (x, y) to the region's boundary: negative inside."""
        if self.shape == "circle":
            return math.hypot(x - self.x, y - self.y) - self.r
        if self.shape == "rect":
            dx = max(self.x0 - x, 0.0, x - self.x1)
            dy = max(self.y0 - y, 0.0, y - self.y1)
            if dx == 0.0 and dy == 0.0:
                return -min(x - self.x0, self.x1 - x, y - self.y0, self.y1 - y)
            return math.hypot(dx, dy)
        pts = list(self.points)
        edges = list(zip(pts, pts[1:] + pts[:1]))
        dist = min(segment_distance(x, y, a, b) for a, b in edges)
        return -dist if point_in_polygon(x, y, pts) else dist

    def contains(self, x: float, y: float) -> bool:
        return self.signed_distance(x, y) <= 0.0

    def nearest_point(self, x: float, y: float) -> tuple[float, float]:
        if self.shape == "circle":
            dx, dy = x - self.x, y - self.y
            n = math.hypot(dx, dy) or 1.0
            return self.x + dx / n * self.r, self.y + dy / n * self.r
        if self.shape == "rect":
            if not self.contains(x, y):
                return min(max(x, self.x0), self.x1), min(max(y, self.y0), self.y1)
            # inside: nearest edge point
            options = [(self.x0, y), (self.x1, y), (x, self.y0), (x, self.y1)]
            return min(options, key=lambda p: math.hypot(p[0] - x, p[1] - y))
        pts = list(self.points)
        best = min((segment_nearest(x, y, a, b) for a, b in zip(pts, pts[1:] + pts[:1])),
                   key=lambda p: math.hypot(p[0] - x, p[1] - y))
        return best

    def centre(self) -> tuple[float, float]:
        if self.shape == "circle":
            return self.x, self.y
        if self.shape == "rect":
            return (self.x0 + self.x1) / 2, (self.y0 + self.y1) / 2
        arr = np.asarray(self.points)
        return float(arr[:, 0].mean()), float(arr[:, 1].mean())

    def contribution(self, x: float, y: float, ambient: float) -> float:
        if self.temperature is None:
            return 0.0
        d = max(self.signed_distance(x, y), 0.0)
        return float((self.temperature - ambient) * fall_off(d, self.scale))

    def away(self, x: float, y: float) -> tuple[float, float]:
        """Unit vector (global frame) pointing out of the region from (x, y)."""
        px, py = self.nearest_point(x, y)
        dx, dy = x - px, y - py
        if self.contains(x, y):
            dx, dy = -dx, -dy
        n = math.hypot(dx, dy)
        if n < 1e-9:
            cx, cy = self.centre()
            dx, dy = x - cx, y - cy
            n = math.hypot(dx, dy) or 1.0
        return dx / n, dy / n


@dataclass(frozen=True)
class Wall:
    """A segment the robot cannot cross."""

    x0: float
    y0: float
    x1: float
    y1: float

    def distance(self, x: float, y: float) -> float:
        return segment_distance(x, y, (self.x0, self.y0), (self.x1, self.y1))

    def crossing(self, ax: float, ay: float, bx: float, by: float) -> float | None:
        """Fraction t in [0, 1] along a->b where the segment first meets the wall, or None."""
        return segment_intersection((ax, ay), (bx, by), (self.x0, self.y0), (self.x1, self.y1))


@dataclass(eq=False)
class World:
    """A rectangular region ``width`` x ``height`` ft with a temperature field, obstacles and walls."""

    width: float = 100.0
    height: float = 100.0
    ambient: float = 20.0
    impassable: float = 100.0
    fires: list[HeatSource] = field(default_factory=list)
    obstacles: list[Obstacle] = field(default_factory=list)
    walls: list[Wall] = field(default_factory=list)
    objects: list[Any] = field(default_factory=list)
    """Extra heat sources that can move (Tython SimObjects): anything with x, y, and a ``temperature`` attribute."""

    def __post_init__(self) -> None:
        self.width = _positive("world width", self.width)
        self.height = _positive("world height", self.height)
        self.ambient = _finite("world ambient", self.ambient)
        self.impassable = _finite("world impassable threshold", self.impassable)
        if self.impassable <= self.ambient:
            raise WorldError(f"the impassable threshold ({self.impassable} °C) must exceed the ambient "
                             f"({self.ambient} °C)")

    # -- building ------------------------------------------------------------------------------------------
    def add_fire(self, x: float, y: float, peak: float = 500.0, scale: float = 8.0, name: str = "fire") -> HeatSource:
        source = HeatSource(x, y, peak, scale, name)
        self.fires.append(source)
        return source

    def add_obstacle(self, **kwargs: Any) -> Obstacle:
        obstacle = Obstacle(**kwargs)
        self.obstacles.append(obstacle)
        return obstacle

    def add_wall(self, x0: float, y0: float, x1: float, y1: float) -> Wall:
        wall = Wall(*(float(v) for v in (x0, y0, x1, y1)))
        self.walls.append(wall)
        return wall

    def add_object(self, obj: Any) -> Any:
        """Register a movable hot object (``obj.x``, ``obj.y``, ``obj.temperature``, optional ``obj.scale``)."""
        self.objects.append(obj)
        return obj

    # -- the field -----------------------------------------------------------------------------------------
    def heat_sources(self) -> list[HeatSource]:
        """Fires plus the hot objects, as heat sources (objects without a temperature are skipped)."""
        out = list(self.fires)
        for obj in self.objects:
            temperature = getattr(obj, "temperature", None)
            if temperature is None:
                continue
            out.append(HeatSource(float(obj.x), float(obj.y), float(temperature), float(getattr(obj, "scale", 5.0)),
                                  getattr(obj, "name", "object")))
        return out

    def temperature(self, x: float, y: float) -> float:
        """Temperature (°C) at (x, y)."""
        total = self.ambient
        for source in self.heat_sources():
            total += float(source.contribution(x, y, self.ambient))
        for obstacle in self.obstacles:
            total += obstacle.contribution(x, y, self.ambient)
        return total

    def temperature_grid(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """Temperatures over the mesh ``meshgrid(xs, ys)`` (rows follow ys), for plots."""
        gx, gy = np.meshgrid(xs, ys)
        total = np.full(gx.shape, self.ambient, dtype=float)
        for source in self.heat_sources():
            total += source.contribution(gx, gy, self.ambient)
        for obstacle in self.obstacles:
            if obstacle.temperature is not None:
                total += np.vectorize(lambda a, b: obstacle.contribution(a, b, self.ambient))(gx, gy)
        return total

    def is_impassable(self, x: float, y: float) -> bool:
        """True where the temperature exceeds the threshold, or inside a solid obstacle."""
        if self.temperature(x, y) > self.impassable:
            return True
        return any(o.solid and o.contains(x, y) for o in self.obstacles)

    def clearance(self, x: float, y: float) -> float:
        """Approximate distance (ft) to impassable space (negative inside): per heat source, its distance minus
        the radius where it alone reaches the threshold; per solid obstacle, the signed distance to it (minus its
        hot margin); per wall, the distance to it. ``inf`` in an empty world."""
        best = math.inf
        for source in self.heat_sources():
            radius = source.radius_at(self.impassable, self.ambient)
            if radius > 0:
                best = min(best, float(source.distance(x, y)) - radius)
        for obstacle in self.obstacles:
            margin = 0.0
            if obstacle.temperature is not None and obstacle.temperature > self.impassable:
                margin = obstacle.scale * math.sqrt((obstacle.temperature - self.ambient)
                                                    / (self.impassable - self.ambient) - 1.0)
            if obstacle.solid or margin > 0:
                best = min(best, obstacle.signed_distance(x, y) - margin)
        for wall in self.walls:
            best = min(best, wall.distance(x, y))
        return best

    def hottest_away(self, x: float, y: float) -> tuple[float, float] | None:
        """Unit vector (global frame) pointing away from the heat source that contributes most at (x, y): what an
        ideal heat-source detector reports. None when nothing is warmer than ambient here."""
        best: tuple[float, tuple[float, float]] | None = None
        for source in self.heat_sources():
            c = float(source.contribution(x, y, self.ambient))
            if c > 0 and (best is None or c > best[0]):
                best = (c, source.away(x, y))
        for obstacle in self.obstacles:
            c = obstacle.contribution(x, y, self.ambient)
            if obstacle.temperature is not None and c > 0 and (best is None or c > best[0]):
                best = (c, obstacle.away(x, y))
        return None if best is None else best[1]

    def first_wall_hit(self, ax: float, ay: float, bx: float, by: float) -> float | None:
        """Fraction along a->b of the first wall contact, or None."""
        hits = [t for wall in self.walls if (t := wall.crossing(ax, ay, bx, by)) is not None]
        return min(hits) if hits else None

    def in_region(self, x: float, y: float) -> bool:
        return 0.0 <= x <= self.width and 0.0 <= y <= self.height

    # -- plugging into a simulation ------------------------------------------------------------------------
    def switched_off(self, positions: Iterable[tuple[int, float, float]]) -> list[int]:
        """Ids among ``(id, x, y)`` that lie inside an obstacle with ``motes = "off"``."""
        return [i for i, x, y in positions if any(o.motes == "off" and o.contains(x, y) for o in self.obstacles)]

    def install(self, sim: "Simulation", static_ids: Iterable[int] | None = None) -> list[int]:
        """Plug the world into ``sim``: the ``temperature`` sensor (°C at the mote) and the ``impassable`` sensor
        (1 where the mote's vicinity is impassable, else 0) for every mote, and keep off (they never boot; once
        running, they are turned off) the static motes inside ``motes = "off"`` obstacles. Returns their ids."""
        sim.set_sensor("temperature", lambda mote: self.temperature(mote.x, mote.y))
        sim.set_sensor("impassable", lambda mote: 1 if self.is_impassable(mote.x, mote.y) else 0)
        ids = set(static_ids) if static_ids is not None else set(sim.motes)
        off = self.switched_off((m.id, m._start_xy[0], m._start_xy[1]) for m in sim.motes.values() if m.id in ids)
        for node_id in off:
            sim.keep_off(node_id)
        sim.metadata.setdefault("world", {})["switched_off"] = off
        return off

    def describe(self) -> dict[str, Any]:
        """A JSON-friendly description (for trace metadata and plots)."""
        return {
            "width": self.width, "height": self.height, "ambient": self.ambient, "impassable": self.impassable,
            "fires": [{"x": f.x, "y": f.y, "peak": f.peak, "scale": f.scale,
                       "radius": f.radius_at(self.impassable, self.ambient)} for f in self.heat_sources()],
            "obstacles": [{k: getattr(o, k) for k in ("shape", "x0", "y0", "x1", "y1", "x", "y", "r", "motes",
                                                      "temperature", "solid", "blocks_radio", "name")} | {"points": list(o.points)}
                          for o in self.obstacles],
            "walls": [[w.x0, w.y0, w.x1, w.y1] for w in self.walls],
        }

    def __repr__(self) -> str:
        return (f"World({self.width:g} x {self.height:g} ft, {len(self.heat_sources())} heat source(s), "
                f"{len(self.obstacles)} obstacle(s), {len(self.walls)} wall(s), impassable > {self.impassable:g} °C)")
