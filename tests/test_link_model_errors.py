"""Bad link-model parameters raise LinkModelError (a MotesimError, and still a ValueError) naming the value."""

from __future__ import annotations

import math

import numpy as np
import pytest

from motesim.errors import MotesimError
from motesim.radio.channel import EmpiricalChannel, LinkModelError, UnitDiskChannel


@pytest.mark.parametrize("make, value", [
    (lambda: EmpiricalChannel(k=0), "got 0"),
    (lambda: EmpiricalChannel(doi=1.0), "doi) must be in [0, 1), got 1.0"),
    (lambda: EmpiricalChannel(interference_range=-5.0), "got -5.0"),
    (lambda: UnitDiskChannel(radius=0.0), "got 0.0"),
])
def test_a_bad_parameter_names_its_value(make, value) -> None:
    """Each constructor check raises LinkModelError, a MotesimError caught as ValueError too, with the value."""
    with pytest.raises(LinkModelError) as caught:
        make()
    assert isinstance(caught.value, MotesimError) and isinstance(caught.value, ValueError)
    assert value in str(caught.value)


def test_a_non_finite_position_is_named_with_its_index() -> None:
    """Attaching positions with a NaN names the first bad position and its index."""
    channel = EmpiricalChannel()
    with pytest.raises(LinkModelError, match=r"got \[1.0, nan\] at index 1"):
        channel.attach(np.array([[0.0, 0.0], [1.0, math.nan]]), np.random.default_rng(1))


def test_a_bad_link_ber_is_refused() -> None:
    """set_link refuses a bit-error rate outside [0, 0.5] and names it."""
    channel = UnitDiskChannel(radius=10.0)
    channel.attach(np.array([[0.0, 0.0], [1.0, 0.0]]), np.random.default_rng(1))
    with pytest.raises(LinkModelError, match=r"got 0.7"):
        channel.set_link(0, 1, 0.7)
