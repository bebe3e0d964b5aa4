"""Energy in joules: the platforms' current draws (:mod:`~motesim.energy.model`), per-mote accounting from state
transitions (:mod:`~motesim.energy.accounting`); the field's heat map is :func:`motesim.plot.plot_energy`. See
``docs/energy.md``."""

from motesim.energy.accounting import EnergyMeter, MoteEnergy, energy_columns
from motesim.energy.model import MICA2, PLATFORMS, TELOSB, EnergyModelError, Platform, platform_named

__all__ = ["EnergyMeter", "MoteEnergy", "energy_columns", "MICA2", "PLATFORMS", "TELOSB", "EnergyModelError",
           "Platform", "platform_named"]
