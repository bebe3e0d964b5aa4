"""The per-sender cache of the mica length-byte chances and the per-link distributions drawn from it."""

import numpy as np

from motesim.radio import mica_rx


def test_cached_chances_are_the_sums_of_each_links_read_lengths():
    """The three cached columns (short, wrong, long) agree with each link's distribution over the read lengths,
    computed one link at a time as the medium does when it draws an early or late finisher."""
    ber = np.array([0.0, 1e-4, 0.01, 0.1, 0.3, 0.5])
    for length in (4, 12, 28, 29):
        p_short, p_wrong, p_long = mica_rx._read_chances(ber, length)
        assert p_short.shape == p_wrong.shape == p_long.shape == ber.shape
        for i, b in enumerate(ber):
            short, long = mica_rx._read_lengths(b, length)
            assert short.shape == (length,) and long.shape == (max(0, 29 - length),)
            assert np.isclose(short.sum(), p_short[i], rtol=1e-12, atol=1e-300)
            assert np.isclose(long.sum(), p_long[i], rtol=1e-12, atol=1e-300)
            assert p_short[i] + p_long[i] <= p_wrong[i] + 1e-12
        assert p_short[0] == p_long[0] == p_wrong[0] == 0.0
