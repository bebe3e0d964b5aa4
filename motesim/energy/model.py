"""The platforms' current draws, in the manner of PowerTOSSIM (Shnayder et al., SenSys 2004).

A :class:`Platform` is what PowerTOSSIM's energy-model files give: a supply voltage and the current each component
draws in each of its states. Energy is voltage x current x time in each state, summed (mA x s x V = mJ). Every
number and its source is listed in ``docs/energy.md``:

* :data:`MICA2` (the ``mica``, ``mica-padded`` profiles): PowerTOSSIM's ``mica2_energy_model.txt``
  (``tinyos-1.x/tools/scripts/PowerTOSSIM/``): ATmega128L and CC1000 at 3.0 V, the radio at its default power
  (PA 0x0F).
* :data:`TELOSB` (the ``cc2420`` profile): the CC2420 data sheet (SWRS041c) for the radio, the MSP430 figures of
  PowerTOSSIM's ``telosB_energy_model.txt`` for the CPU, 3.0 V.

The CPU is the one part motesim cannot measure as PowerTOSSIM does (it counts the AVR basic blocks the firmware
executes; motesim runs no AVR code). motesim's CPU model is stated, not measured: each event handler a mote runs
(a task, a timer, a delivery, a boot) keeps the CPU active for ``cycles_per_handler`` cycles at ``cpu_hz``, and on
the mica2 the CPU is also active for every tick the radio transmits or receives a frame (TinyOS 1.x's CC1000 and
mica stacks move each byte through the CPU in an SPI interrupt; the CC2420 buffers whole frames in its FIFOs, so
there the radio's time costs no CPU time). The rest of a powered mote's time the CPU is idle.
"""

from __future__ import annotations

from dataclasses import dataclass

from motesim.errors import MotesimError


class EnergyModelError(MotesimError, ValueError):
    """An energy platform that does not exist, or energy asked of a simulation that does not account it."""


@dataclass(frozen=True)
class Platform:
    """Supply voltage (V) and current draws (mA) of one mote platform; see the module docstring."""

    name: str
    voltage: float
    radio_tx: float
    radio_rx: float
    """Receiving and listening: both chips draw the same current whether a frame is arriving or not."""
    radio_off: float
    cpu_active: float
    cpu_idle: float
    led: float
    """One LED lit."""
    sensor_board: float
    """The sensor board, drawn while the mote is powered."""
    sensor_read_mj: float
    """Energy of one sensor read beyond the board's constant draw (millijoules)."""
    cpu_hz: float
    cycles_per_handler: int
    cpu_with_radio: bool
    """Whether the CPU is active while the radio sends or receives a frame (a byte-level software radio stack)."""

    @property
    def handler_seconds(self) -> float:
        """CPU time of one event handler."""
        return self.cycles_per_handler / self.cpu_hz


MICA2 = Platform(
    name="mica2", voltage=3.0, radio_tx=8.47, radio_rx=7.03, radio_off=0.0, cpu_active=8.93, cpu_idle=4.13,
    led=2.2, sensor_board=0.69, sensor_read_mj=0.0, cpu_hz=7_372_800.0, cycles_per_handler=2_000,
    cpu_with_radio=True)
TELOSB = Platform(
    name="telosb", voltage=3.0, radio_tx=17.4, radio_rx=18.8, radio_off=0.0, cpu_active=1.8, cpu_idle=0.0545,
    led=2.2, sensor_board=0.69, sensor_read_mj=0.0, cpu_hz=4_000_000.0, cycles_per_handler=2_000,
    cpu_with_radio=False)
PLATFORMS = {platform.name: platform for platform in (MICA2, TELOSB)}
PROFILE_PLATFORMS = {"mica": "mica2", "mica-padded": "mica2", "cc2420": "telosb"}
"""The platform each radio profile's chip belongs to (``energy.platform = "auto"``)."""


def platform_named(name: str, profile: str) -> Platform:
    """The platform ``name`` (``auto``: the radio profile's own, :data:`PROFILE_PLATFORMS`)."""
    if name == "auto":
        if profile not in PROFILE_PLATFORMS:
            raise EnergyModelError(f"energy platform 'auto': no platform is known for radio profile {profile!r} "
                                   f"(known: {', '.join(PROFILE_PLATFORMS)}); name one of {', '.join(PLATFORMS)}")
        name = PROFILE_PLATFORMS[profile]
    try:
        return PLATFORMS[name]
    except KeyError:
        raise EnergyModelError(f"unknown energy platform {name!r}: use 'auto' or one of "
                               f"{', '.join(PLATFORMS)}") from None
