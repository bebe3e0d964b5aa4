"""The LinkLayerModel generator: the shipped 15-15-medium grid's statistics, output format, and config errors."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from motesim.radio.tossim2.linkgain import LinkGainConfigError, generate, main, read_config
from motesim.radio.tossim2.gain import read_topology
from motesim.radio.tossim2.shipped import path

MICA2GRID = str(path("linklayermodel-config-mica2grid.txt"))


def test_mica2grid_at_ten_metres_matches_the_shipped_medium_grid() -> None:
    """mica2grid.txt with GRID_UNIT 10 gives the gain quantiles of 15-15-medium-mica2-grid.txt within 1 dB and
    its link asymmetry (std of g_ij - g_ji, sqrt(2 S22) in theory) within 0.4 dB."""
    links, _ = read_topology(path("15-15-medium-mica2-grid.txt"))
    ref = np.array([links.gain(i, j) for i in range(225) for j in range(225) if i != j])
    ref_asym = np.array([links.gain(i, j) - links.gain(j, i) for i in range(225) for j in range(i + 1, 225)])
    g = generate(replace(read_config(MICA2GRID), grid_unit=10.0), seed=7)
    assert len(g.gain) == 225 * 224
    q = [5, 25, 50, 75, 95]
    assert np.allclose(np.percentile(g.gain, q), np.percentile(ref, q), atol=1.0)
    table = dict(zip(zip(g.src.tolist(), g.dst.tolist()), g.gain.tolist()))
    asym = np.array([table[(i, j)] - table[(j, i)] for i in range(225) for j in range(i + 1, 225)])
    assert abs(asym.std() - ref_asym.std()) < 0.4


def test_output_is_tossims_topology_format(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """The CLI writes gain and noise lines with two decimals that read back as a topology; min-gain drops links."""
    assert main([MICA2GRID, "--seed", "3", "--out", str(tmp_path)]) == 0
    text = (tmp_path / "linkgain.out").read_text().splitlines()
    assert text[0].startswith("gain\t0\t1\t-") and text[-1].startswith("noise\t224\t")
    links, noise = read_topology(str(tmp_path / "linkgain.out"))
    assert len(links) == 225 * 224 and len(noise) == 225
    strong = generate(read_config(MICA2GRID), seed=3, min_gain=-90.0)
    assert 0 < len(strong.gain) < 225 * 224 and strong.gain.min() >= -90.0


@pytest.mark.parametrize("body, message", [
    ("PATH_LOSS = 3.0;\n", "line 1, column 1: unknown parameter 'PATH_LOSS'"),
    ("% comment\nD0 = one;\n", "line 2, column 6: 'one' is not a number"),
    ("NUMBER_OF_NODES = 10;\n", "GRID topology needs NUMBER_OF_NODES to be a square, got 10"),
    ("S12 = -1.0;\n", "must be symmetric: S12 = -1.0, S21 = -3.3"),
    ("SHADOWING_STANDARD_DEVIATION = -4;\n", "must not be negative"),
])
def test_bad_configs_are_named(tmp_path, body: str, message: str) -> None:  # type: ignore[no-untyped-def]
    """Each bad configuration gets one precise error naming the file (and line and column where there is one);
    the CLI exits with status 2."""
    path = tmp_path / "bad.txt"
    path.write_text(body)
    with pytest.raises(LinkGainConfigError, match=message):
        read_config(str(path))
    assert main([str(path), "--out", str(tmp_path)]) == 2


def test_file_topology_reads_positions() -> None:
    """TOPOLOGY = 4 places nodes from a position file (line70nodes.txt holds nodes 0..70, 1 m apart); too small a
    NUMBER_OF_NODES names the file, the line and the node."""
    base = replace(read_config(MICA2GRID), topology=4,
                   topology_file=str(path("linklayermodel-positions-line70nodes.txt")))
    g = generate(replace(base, number_of_nodes=71), seed=1)
    assert g.positions[:3].tolist() == [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]] and len(g.gain) == 71 * 70
    with pytest.raises(LinkGainConfigError, match=r"line70nodes.txt, line 75: node 70 is outside 0..69"):
        generate(replace(base, number_of_nodes=70))
