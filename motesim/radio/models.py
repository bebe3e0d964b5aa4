"""The registry of radio models: each name a scenario (``radio.model``), ``motesim flood --model`` or
``tossim_compat``'s ``sim.exec(-r=...)`` may choose, and what it builds.

A model is a link model plus the medium that uses it; the profile (``mica``, ``cc2420``: timing and coding) is
chosen separately. :func:`radio_model` returns the ``channel`` and ``medium`` arguments of
:class:`~motesim.simulation.Simulation`.

========== ===================================================================================================
empirical  TOSSIM 1.x's empirical channel (Woo et al.'s table, per-link bit-error rates) over the bit-error medium
unit-disk  every pair within ``radius`` feet (divided by ``k``) hears the other without errors
cc2420     the CC2420's O-QPSK/DSSS bit-error curve over log-normal path loss (:mod:`motesim.radio.cc2420`)
gain       TOSSIM 2's gain table, CPM noise and capture (links and noise set through ``tossim_compat``'s API)
========== ===================================================================================================
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from motesim.kernel.core import Kernel
from motesim.radio.channel import ChannelModel, EmpiricalChannel, UnitDiskChannel
from motesim.radio.medium import Medium
from motesim.radio.mica import MicaRadio
from motesim.radio.profiles import RadioProfile
from motesim.radio.csma_radio import CsmaRadio

MediumFactory = Callable[..., Any]


def bit_error_medium(kernel: Kernel, channel: ChannelModel, profile: RadioProfile) -> Medium:
    """The default medium (``Simulation(medium=None)``): TOSSIM 1.x's bit-error air, each mote with the MAC its
    profile names (:class:`~motesim.radio.mica.MicaRadio` for ``mac = "tossim1"``, CSMA otherwise)."""
    return Medium(kernel, channel, profile, MicaRadio if profile.mac == "tossim1" else CsmaRadio)


@dataclass(frozen=True)
class RadioSetup:
    """What a named model builds: the link model (None for the gain table) and the medium factory (None: the
    default bit-error :class:`~motesim.radio.medium.Medium`)."""

    channel: ChannelModel | None
    medium: MediumFactory | None = None

    def simulation_kwargs(self) -> dict[str, Any]:
        """``channel=`` and ``medium=`` for :class:`~motesim.simulation.Simulation`."""
        return {"channel": self.channel, "medium": self.medium}


def _empirical(k: float, doi: float, radius: float) -> RadioSetup:
    return RadioSetup(EmpiricalChannel(k=k, doi=doi))


def _unit_disk(k: float, doi: float, radius: float) -> RadioSetup:
    return RadioSetup(UnitDiskChannel(radius / k))


def _cc2420(k: float, doi: float, radius: float) -> RadioSetup:
    from motesim.radio.cc2420 import CC2420Channel

    if doi:
        raise ValueError(f"radio irregularity (doi = {doi!r}) is an option of the empirical model, not of the "
                         "cc2420 model")
    return RadioSetup(CC2420Channel(k=k))


def _gain(k: float, doi: float, radius: float) -> RadioSetup:
    from motesim.radio.tossim2.gain import gain_medium_factory

    return RadioSetup(None, gain_medium_factory())


RADIO_MODELS: dict[str, Callable[[float, float, float], RadioSetup]] = {
    "empirical": _empirical,
    "unit-disk": _unit_disk,
    "cc2420": _cc2420,
    "gain": _gain,
}
POSITION_MODELS = ("empirical", "unit-disk", "cc2420")
"""The models whose links follow from the motes' positions (the others need their links given)."""


def profile_model(profile: str) -> str:
    """The model a radio profile runs on when none is named (``auto``): the CC2420's own for ``cc2420``, TOSSIM
    1.x's empirical channel otherwise."""
    return "cc2420" if profile == "cc2420" else "empirical"


def radio_model(name: str, *, k: float = 1.0, doi: float = 0.0, radius: float = 15.0) -> RadioSetup:
    """The model called ``name`` with range scaling ``k``, irregularity ``doi`` and unit-disk ``radius`` feet;
    ValueError naming the known ones otherwise."""
    try:
        make = RADIO_MODELS[name]
    except KeyError:
        raise ValueError(f"Unknown radio model {name!r} (known: {', '.join(RADIO_MODELS)})") from None
    return make(k, doi, radius)
