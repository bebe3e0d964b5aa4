"""The field figure: hop-count colours, parent arrows, obstacles, fires, trajectory and routing path."""

from __future__ import annotations

from pathlib import Path

import pytest

from motesim.plot import FieldFigure, field_from_simulation, plot_field
from motesim.routing import reversed_routing_path


def sample_figure() -> FieldFigure:
    """A 3 x 3 field, owner in the top-right corner, a robot going from the bottom-left corner."""
    ids = list(range(9))
    positions = [(5.0 + 10 * (i % 3), 5.0 + 10 * (i // 3)) for i in ids]
    hop = {8: 0, 7: 1, 5: 1, 4: 1, 6: 2, 3: 2, 2: 2, 1: 2, 0: 3}
    parents = {8: None, 7: 8, 5: 8, 4: 8, 6: 7, 3: 4, 2: 5, 1: 4, 0: 4}
    return FieldFigure(ids=ids, positions=positions, hopcounts=hop, parents=parents,
                       obstacles=[{"shape": "circle", "x": 15.0, "y": 25.0, "r": 2.0},
                                  {"shape": "rect", "x0": 0.0, "y0": 12.0, "x1": 3.0, "y1": 14.0},
                                  {"shape": "polygon", "points": [[20, 0], [24, 0], [22, 3]]}],
                       fires=[{"x": 28.0, "y": 28.0, "radius": 3.0}], walls=[[0.0, 30.0, 10.0, 30.0]],
                       trajectory=[(1.0, 1.0), (8.0, 9.0), (18.0, 17.0), (24.0, 24.0)], title="test field")


def _route(figure: FieldFigure, first_parent: int) -> list[tuple[float, float]]:
    route = reversed_routing_path(99, figure.trajectory[0], first_parent, figure.parents, figure.position, 8)
    return [(x, y) for _, x, y in route]


def test_routing_path_follows_parents_to_the_owner() -> None:
    """The reversed routing path starts at the robot's start, goes to its first parent and follows parents to the
    owner; a loop stops it."""
    figure = sample_figure()
    assert _route(figure, 0) == [(1.0, 1.0), (5.0, 5.0), (15.0, 15.0), (25.0, 25.0)]
    figure.parents[4] = 0  # a loop 0 -> 4 -> 0 stops the walk
    assert _route(figure, 0) == [(1.0, 1.0), (5.0, 5.0), (15.0, 15.0)]


def test_plot_writes_deterministic_png(tmp_path: Path) -> None:
    """plot_field writes a PNG with everything drawn, and the same figure gives the same bytes."""
    figure = sample_figure()
    figure.routing_path = _route(figure, 0)
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    fig = plot_field(figure, a)
    plot_field(figure, b)
    assert a.read_bytes()[:4] == b"\x89PNG" and a.read_bytes() == b.read_bytes()
    ax = fig.axes[0]
    assert ax.get_title() == "test field"
    labels = ax.get_legend_handles_labels()[1]
    assert "robot trajectory" in labels and "reversed routing path" in labels
    assert len(ax.patches) == 4  # three obstacles and one fire


def test_field_figure_checks_its_lengths() -> None:
    """Ids and positions must match one to one."""
    with pytest.raises(ValueError, match="2 ids for 1 positions"):
        FieldFigure(ids=[1, 2], positions=[(0.0, 0.0)])


def test_field_from_a_simulation() -> None:
    """field_from_simulation reads final hop counts and parents from the motes."""
    from motesim.firmware.wavefront import FloodAppC
    from motesim.radio.channel import EmpiricalChannel
    from motesim.simulation import Simulation
    from motesim.topology import grid

    sim = Simulation(seed=1, channel=EmpiricalChannel(k=1.0))
    for node, x, y in grid(3, 3):
        sim.add_mote(node, x, y, FloodAppC())
    sim.inject(8, "owner", at=0.5)
    sim.run(5.0)
    figure = field_from_simulation(sim, world={"width": 30, "height": 30, "fires": [{"x": 25, "y": 25}]},
                                   trajectory=[(1.0, 1.0), (10.0, 10.0)], routing=[(1.0, 1.0), (25.0, 25.0)])
    assert figure.hopcounts[8] == 0 and figure.extent == (0.0, 0.0, 30.0, 30.0)
    assert figure.routing_path == [(1.0, 1.0), (25.0, 25.0)]


def test_invalid_hop_counts_are_shown_not_hidden() -> None:
    """A negative hop count (a corrupted frame that passed the CRC) is drawn as a labelled red mark, not as the
    grey "no hop count" that hid the cause of the wrecked missions; the valid counts keep their colours."""
    figure = FieldFigure(ids=[0, 1, 2], positions=[(5, 5), (15, 5), (25, 5)], hopcounts={0: 0, 1: -4349, 2: None},
                         parents={})
    fig = plot_field(figure)
    labels = [text.get_text() for text in fig.axes[0].get_legend().get_texts()]
    assert any("invalid hop count (1, e.g. -4349)" in label for label in labels)
    assert any("no hop count" in label for label in labels)
