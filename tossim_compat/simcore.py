"""Tython's ``simcore``: the module-level objects ``sim``, ``motes``, ``interp``, ``comm``, ``radio``, ``packets``,
``sensor``, ``random`` (and their classes, under Tython's names: ``Mote`` is :class:`~tossim_compat.tython.MoteObject`,
``Radio`` :class:`~tossim_compat.devices.TythonRadio`, ``Random``
:class:`~tossim_compat.devices.TythonRandom`).

They exist from the first import, before any simulation: ``sim.exec(firmware, nummotes, args)`` loads one (see
:mod:`tossim_compat.sim_exec`), or :func:`bind` attaches a simulation built with motesim's own API. Either way the
objects stay the same, so ``from tossim_compat.simcore import *`` at the top of a script works as in Tython.
"""

from __future__ import annotations

from typing import Any

from tossim_compat.tython import (
    Commands,
    Interp,
    MoteObject as Mote,
    Motes,
    Packets,
    Sensor,
    Sim,
    SimObject,
    Tython,
    TythonRadio as Radio,
    TythonRandom as Random,
)

current: Tython = Tython()
sim: Sim = current.sim
motes: Motes = current.motes
interp: Interp = current.interp
comm: Commands = current.comm
radio: Radio = current.radio
packets: Packets = current.packets
sensor: Sensor = current.sensor
random: Random = current.random

__all__ = ["sim", "motes", "interp", "comm", "radio", "packets", "sensor", "random", "Sim", "Mote", "Motes",
           "Interp", "Commands", "Radio", "Packets", "Sensor", "Random", "SimObject"]


def bind(simulation: Any, world: Any = None, mission: Any = None) -> Tython:
    """Attach ``simulation`` (with its ``world`` and ``mission``, if any) to simcore's objects; returns the
    session. A :class:`Tython` session given instead becomes simcore's own (its objects replace the names)."""
    global current, sim, motes, interp, comm, radio, packets, sensor, random
    if isinstance(simulation, Tython):
        current = simulation
        sim, motes, interp, comm, radio = current.sim, current.motes, current.interp, current.comm, current.radio
        packets, sensor, random = current.packets, current.sensor, current.random
    else:
        current.attach(simulation, world, mission)
    return current


def require() -> Tython:
    """The current session, with a simulation loaded (else a clear error)."""
    current.require()
    return current
