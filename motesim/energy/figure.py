"""The energy heat map: the field's sensors coloured by the joules they spent, over an interpolated surface, with
the world (obstacles, fires, walls) and the robot's trajectory as in the field figure (:mod:`motesim.plot`).

``motesim run`` writes it beside the field figure as ``<stem>-energy.png`` when energy is accounted.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Mapping

from motesim.plot import FieldFigure, draw_world, save_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure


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
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=3, fontsize=7, frameon=False)
    fig.tight_layout()
    if out is not None:
        save_figure(fig, out, dpi)
    return fig
