"""The field figure: sensors coloured by hop count with parent arrows (the paper's Fig. 3), obstacles, fires, the
robot's trajectory (red) and the reversed routing path (blue, dotted).

    figure = FieldFigure(ids=[0, 1], positions=[(5, 5), (15, 5)], hopcounts={0: 0, 1: 1}, parents={1: 0})
    plot_field(figure, "field.png")

``motesim run`` builds a :class:`FieldFigure` from its simulation (:func:`field_from_simulation`); ``motesim
replay --plot`` builds the same from a trace alone (:func:`motesim.trace.replay.field_from_trace`). Rendering uses
matplotlib's Agg backend (no screen needed).
"""

from __future__ import annotations

import itertools
import math
import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Iterable, Mapping, Sequence, TypeGuard

from motesim.routing import mission_title
from motesim.world.geometry import polygon_points

if TYPE_CHECKING:
    from matplotlib.figure import Figure

INFINITY = 0x7FFF
Point = tuple[float, float]


@dataclass
class FieldFigure:
    """Everything the field figure shows. Positions are feet; ``hopcounts`` and ``parents`` are by mote id
    (a hop count of None or >= 0x7FFF means "never got one"). Obstacles, fires and walls use the shapes of
    :meth:`motesim.world.World.describe` (``{"shape": "circle", "x", "y", "r"}``, ``{"shape": "rect", "x0", "y0",
    "x1", "y1"}``, ``{"shape": "polygon", "points"}``; fires ``{"x", "y", "radius"}``; walls ``[x0, y0, x1, y1]``)."""

    ids: list[int]
    positions: Sequence[Point]
    hopcounts: Mapping[int, int | None] = field(default_factory=dict)
    parents: Mapping[int, int | None] = field(default_factory=dict)
    obstacles: list[dict[str, Any]] = field(default_factory=list)
    fires: list[dict[str, Any]] = field(default_factory=list)
    walls: list[Sequence[float]] = field(default_factory=list)
    trajectory: list[Point] = field(default_factory=list)
    routing_path: list[Point] = field(default_factory=list)
    robots: list[int] = field(default_factory=list)
    trajectories: list[tuple[str, list[Point]]] = field(default_factory=list)
    """Further robots' (label, trajectory), each drawn in its own colour (several robots: docs/anycast.md)."""
    off: list[int] = field(default_factory=list)
    title: str = ""
    extent: tuple[float, float, float, float] | None = None

    def __post_init__(self) -> None:
        if len(self.ids) != len(self.positions):
            raise ValueError(f"{len(self.ids)} ids for {len(self.positions)} positions")

    def position(self, mote: int) -> Point:
        index = self.ids.index(mote)
        x, y = self.positions[index]
        return float(x), float(y)

    def sensors(self) -> list[int]:
        robots = set(self.robots)
        return [m for m in self.ids if m not in robots]


def field_from_simulation(sim: Any, world: Any = None, trajectory: Iterable[Point] = (),
                          routing: Iterable[Point] | None = None, title: str = "",
                          hop_name: str = "hopcount", robots: Iterable[int] = ()) -> FieldFigure:
    """A :class:`FieldFigure` of a simulation's current state (final hop counts and parents read from each mote's
    ``state``/``parents``); ``world`` is a :class:`motesim.world.World` or its ``describe()``; ``routing``: the
    reversed routing path to draw (:func:`motesim.routing.reversed_routing_path`), none without it."""
    motes = list(sim)
    ids = [m.id for m in motes]
    positions = [(float(m.x), float(m.y)) for m in motes]
    hopcounts = {m.id: m.state.get(hop_name) for m in motes}
    parents = {m.id: (getattr(m, "parents", {}) or {}).get(hop_name) for m in motes}
    described = world.describe() if world is not None and hasattr(world, "describe") else (world or {})
    robot_ids = list(robots) or [m.id for m in motes if (m.tags or {}).get("kind") == "robot"]
    off = [m.id for m in motes if not m.on]
    figure = FieldFigure(ids=ids, positions=positions, hopcounts=hopcounts, parents=parents,
                         obstacles=list(described.get("obstacles") or []), fires=list(described.get("fires") or []),
                         walls=list(described.get("walls") or []), trajectory=[(float(x), float(y)) for x, y in trajectory],
                         robots=robot_ids, off=off, title=title)
    if "width" in described and "height" in described:
        figure.extent = (0.0, 0.0, float(described["width"]), float(described["height"]))
    if routing is not None:
        figure.routing_path = [(float(x), float(y)) for x, y in routing]
    return figure


def _invalid_hop(value: Any) -> bool:
    """A number that is neither a hop count nor "never got one" (INFINITY or None): negative, say."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and not 0 <= value <= INFINITY


def _valid_hop(value: object) -> TypeGuard[int]:
    return isinstance(value, int) and not isinstance(value, bool) and 0 <= value < INFINITY


def plot_field(figure: FieldFigure, out: str | os.PathLike[str] | None = None, *, dpi: int = 120) -> "Figure":
    """Draw the field; write it to ``out`` (PNG, SVG, PDF by extension) when given. Returns the matplotlib figure."""
    from matplotlib import colormaps  # a bare Figure renders with Agg: no pyplot, no screen
    from matplotlib.colors import BoundaryNorm
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 6.4))
    ax = fig.add_subplot(1, 1, 1)
    ax.set_aspect("equal")
    positions = {m: figure.position(m) for m in figure.ids}
    sensors = figure.sensors()
    robots = [m for m in figure.robots if m in positions]

    draw_world(ax, figure)

    # parent arrows (child -> parent, as the paper's grey arrows)
    for mote in sensors:
        parent = figure.parents.get(mote)
        if parent is None or parent not in positions or parent == mote:
            continue
        (x0, y0), (x1, y1) = positions[mote], positions[parent]
        ax.annotate("", xy=(x1, y1), xytext=(x0, y0), zorder=3,
                    arrowprops=dict(arrowstyle="-|>", color="0.45", lw=0.9, shrinkA=4, shrinkB=4, mutation_scale=9))

    counts = {m: h for m in sensors if _valid_hop(h := figure.hopcounts.get(m))}
    top = max(counts.values(), default=0)
    cmap = colormaps["viridis"].resampled(max(top + 1, 2))
    norm = BoundaryNorm([h - 0.5 for h in range(top + 2)], cmap.N)
    have = list(counts)
    invalid = [m for m in sensors if m not in have and _invalid_hop(figure.hopcounts.get(m))]
    never = [m for m in sensors if m not in have and m not in invalid]
    off = set(figure.off)
    if have:
        xs = [positions[m][0] for m in have]
        ys = [positions[m][1] for m in have]
        cs = [counts[m] for m in have]
        sc = ax.scatter(xs, ys, c=cs, cmap=cmap, norm=norm, s=70, edgecolors="black", linewidths=0.5, zorder=4)
        bar = fig.colorbar(sc, ax=ax, ticks=range(top + 1), fraction=0.046, pad=0.04)
        bar.set_label("final hop count")
        if len(have) <= 400:
            for m in have:
                ax.annotate(str(counts[m]), positions[m], fontsize=6, ha="center", va="center",
                            color="white" if counts[m] < top * 0.6 else "black", zorder=6)
    if never:
        ax.scatter([positions[m][0] for m in never], [positions[m][1] for m in never], s=50,
                   facecolors=["none" if m in off else "0.8" for m in never], edgecolors="0.4", linewidths=0.7,
                   marker="o", zorder=4, label="no hop count" + (" / off" if off & set(never) else ""))
    if invalid:  # a count no flood can give (negative, say): show it, it is the cause of whatever went wrong
        ax.scatter([positions[m][0] for m in invalid], [positions[m][1] for m in invalid], s=90, color="red",
                   marker="X", edgecolors="black", linewidths=0.5, zorder=5,
                   label=f"invalid hop count ({len(invalid)}, e.g. {figure.hopcounts[invalid[0]]})")
        if len(invalid) <= 400:
            for m in invalid:
                ax.annotate(str(figure.hopcounts[m]), positions[m], fontsize=6, ha="center", va="bottom",
                            xytext=(0, 5), textcoords="offset points", color="red", zorder=6)
    for robot in robots:
        ax.plot(*positions[robot], marker="s", color="red", markersize=8, zorder=7, linestyle="none",
                label="robot" if robot == robots[0] else None)
    if figure.trajectory:
        tx, ty = zip(*figure.trajectory)
        ax.plot(tx, ty, color="red", linewidth=1.8, zorder=6, label="robot trajectory")
        ax.plot([tx[0]], [ty[0]], marker="o", color="red", markersize=6, zorder=7)
    palette = colormaps["tab10"]
    others = [palette(i) for i in range(10) if i != 3]  # tab10's 3 is the first robot's red
    for (label, path), colour in zip(figure.trajectories, itertools.cycle(others)):
        if path:
            tx, ty = zip(*path)
            ax.plot(tx, ty, color=colour, linewidth=1.8, zorder=6, label=label)
            ax.plot([tx[0]], [ty[0]], marker="o", color=colour, markersize=6, zorder=7)
    if figure.routing_path:
        px, py = zip(*figure.routing_path)
        ax.plot(px, py, color="blue", linewidth=1.6, linestyle=":", zorder=6, label="reversed routing path")
    if figure.extent is not None:
        x0, y0, x1, y1 = figure.extent
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
    else:
        ax.margins(0.05)
    ax.set_xlabel("x (ft)")
    ax.set_ylabel("y (ft)")
    if figure.title:
        ax.set_title(figure.title)
    return _finish_field(fig, ax, out, dpi, legend_columns=4)


def draw_world(ax: Any, figure: FieldFigure) -> None:
    """The figure's obstacles (grey), fires (red star in an orange disc) and walls (black) on ``ax``."""
    from matplotlib.patches import Circle, Polygon

    for shape in figure.obstacles:
        kind = shape.get("shape", "rect")
        style = dict(facecolor="0.55", edgecolor="0.25", alpha=0.55, zorder=1)
        if kind == "circle":
            ax.add_patch(Circle((float(shape["x"]), float(shape["y"])), float(shape["r"]), **style))
        else:
            ax.add_patch(Polygon(polygon_points(shape), closed=True, **style))
    for fire in figure.fires:
        radius = fire.get("radius")
        r = float(radius) if isinstance(radius, (int, float)) and math.isfinite(radius) and radius > 0 else 2.0
        ax.add_patch(Circle((float(fire["x"]), float(fire["y"])), r, facecolor="orangered", edgecolor="darkred",
                            alpha=0.35, zorder=1))
        ax.plot([fire["x"]], [fire["y"]], marker="*", color="red", markersize=14, zorder=5)
    for wall in figure.walls:
        ax.plot([wall[0], wall[2]], [wall[1], wall[3]], color="black", linewidth=3, zorder=2)


def _finish_field(fig: "Figure", ax: Any, out: str | os.PathLike[str] | None, dpi: int,
                  legend_columns: int) -> "Figure":
    """A field figure's common end: its legend (if anything is labelled) below the axes, the layout tightened, and
    the file written when ``out`` is given."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=legend_columns, fontsize=7, frameon=False)
    fig.tight_layout()
    if out is not None:
        save_figure(fig, out, dpi)
    return fig


def save_figure(fig: "Figure", out: str | os.PathLike[str], dpi: int) -> None:
    """Write ``fig`` to ``out`` (PNG, SVG, PDF by extension) through :mod:`motesim.safeio`, with no dates in it."""
    import io

    from motesim.safeio import write_bytes

    suffix = os.path.splitext(os.fspath(out))[1].lstrip(".").lower() or "png"
    image = io.BytesIO()
    fig.savefig(image, format=suffix, dpi=dpi, metadata=_deterministic_metadata(os.fspath(out)))
    write_bytes(out, image.getvalue(), what="figure")


def _deterministic_metadata(path: str) -> dict[str, Any]:
    """No creation dates in the image, so the same figure gives the same file."""
    ext = os.path.splitext(path)[1].lower()
    if ext == ".pdf":
        return {"CreationDate": None, "ModDate": None}
    if ext == ".svg":
        return {"Date": None}
    if ext == ".png":
        return {"Software": None}
    return {}


def write_figure(mission: Any, path: str | os.PathLike[str], condition: str | None = None) -> str:
    """The paper-style figure of a finished mission (:class:`~motesim.mission.Mission`): sensors by hop count with
    parent arrows, fires and obstacles, the robot's trajectory (red) and the reversed routing path (blue dotted),
    written to ``path``; ``condition`` (``Figs. 9-10, rect-grid k=1.15``) leads the title. Returns the title."""
    route = [(x, y) for _, x, y in mission.routing_path()]
    trajectory = mission.trajectory()
    metrics = mission.metrics()
    title = mission_title(condition or mission.scenario.name, mission.seed, metrics.l_t, metrics.l_r)
    figure = field_from_simulation(mission.sim, mission.world, trajectory=trajectory, routing=route, title=title,
                                   robots=[r.id for r in mission.robots])
    figure.trajectories = [(f"{r.mote.tags.get('name', 'robot')} ({r.id})", mission.robot_trajectory(i))
                           for i, r in enumerate(mission.robots) if i > 0]
    plot_field(figure, path, dpi=100)
    return title


def plot_energy(figure: FieldFigure, joules: Mapping[int, float], out: str | os.PathLike[str] | None = None, *,
                dpi: int = 100) -> "Figure":
    """Draw the static sensors' energy (``joules`` by mote id) on the field of ``figure``; write it to ``out``."""
    from matplotlib import colormaps
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure
    from matplotlib.tri import Triangulation

    fig = Figure(figsize=(7.0, 6.4))
    ax = fig.add_subplot(1, 1, 1)
    ax.set_aspect("equal")
    sensors = [m for m in figure.sensors() if m in joules]
    xs = [figure.position(m)[0] for m in sensors]
    ys = [figure.position(m)[1] for m in sensors]
    values = [joules[m] for m in sensors]
    cmap = colormaps["inferno"]
    norm = Normalize(min(values, default=0.0), max(values, default=1.0))
    if len(sensors) >= 3:
        try:
            surface = Triangulation(xs, ys)
            ax.tripcolor(surface, values, cmap=cmap, norm=norm, shading="gouraud", alpha=0.85, zorder=0)
        except (ValueError, RuntimeError):  # collinear sensors: no surface, the markers alone
            pass
    draw_world(ax, figure)
    if sensors:
        dots = ax.scatter(xs, ys, c=values, cmap=cmap, norm=norm, s=60, edgecolors="white", linewidths=0.6,
                          zorder=4)
        fig.colorbar(dots, ax=ax, fraction=0.046, pad=0.04).set_label("energy spent (J)")
    for robot in figure.robots:
        if robot in figure.ids:
            ax.plot(*figure.position(robot), marker="s", color="cyan", markersize=8, zorder=7, linestyle="none",
                    label="robot")
    if figure.trajectory:
        tx, ty = zip(*figure.trajectory)
        ax.plot(tx, ty, color="cyan", linewidth=1.6, zorder=6, label="robot trajectory")
    ax.margins(0.05)
    ax.set_xlabel("x (ft)")
    ax.set_ylabel("y (ft)")
    total = sum(values)
    ax.set_title(f"{figure.title}\nstatic sensors: {total:.2f} J in all, {max(values, default=0.0):.3f} J at most")
    return _finish_field(fig, ax, out, dpi, legend_columns=3)
