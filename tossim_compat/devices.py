"""Tython's ``radio``, ``packets``, ``sensor`` and ``random`` objects (see :mod:`tossim_compat.tython`)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Iterator

import numpy as np

from tossim_compat.arguments import ScriptTypeError, ScriptValueError
from tossim_compat.tython_events import RadioMsgSentEvent, TythonNotSupported

if TYPE_CHECKING:
    from motesim.simulation import Simulation
    from tossim_compat.tython import Tython


# -- radio -------------------------------------------------------------------------------------------------------
_MODELS = {"disc10": 10.0, "disc100": 100.0, "disc1000": 1000.0}


class TythonRadio:
    """``radio``: the position-based radio model (empirical or disc) and its link table."""

    def __init__(self, session: Tython) -> None:
        self._t = session
        self._loss: dict[tuple[int, int], float] = {}
        self._pending: dict[tuple[int, int], float] = {}
        self._auto = True
        self._disabled = False
        self._redraw = False

    def _attached(self) -> None:
        self._loss.clear()
        self._pending.clear()
        self._disabled = False

    def _sim(self, call: str) -> "Simulation":
        sim = self._t.require(call)
        sim.start()
        return sim

    def getCurModel(self) -> str:
        channel: Any = self._t.require("radio.getCurModel").channel
        if getattr(channel, "name", "") == "unit-disk":
            named = getattr(channel, "tython_model", None)
            return named or f"disc{channel.interference_range * channel.k:g}"
        return str(getattr(channel, "name", type(channel).__name__))

    def setCurModel(self, name: str) -> None:
        """``empirical`` (TOSSIM 1.x's table) or ``disc10`` / ``disc100`` / ``disc1000`` (perfect links within
        that many feet); links are drawn again at once."""
        from motesim.radio.channel import EmpiricalChannel, UnitDiskChannel

        sim = self._t.require("radio.setCurModel")
        if name == "empirical":
            channel: Any = EmpiricalChannel(k=getattr(sim.channel, "k", 1.0))
        elif name in _MODELS:
            k = float(getattr(sim.channel, "k", 1.0))
            channel = UnitDiskChannel(_MODELS[name] / k)
            channel.k = k
            channel.tython_model = name
        else:
            raise ScriptValueError(f"radio.setCurModel: unknown model {name!r} (known: empirical, "
                                   f"{', '.join(_MODELS)})")
        if not sim.started:
            sim.channel = sim.medium.channel = channel
            return
        positions = sim.positions.copy()
        channel.attach(positions, sim.kernel.random.for_model("channel"))
        sim.channel = sim.medium.channel = channel
        sim.medium._links = [None] * len(sim)
        sim.positions = channel.positions
        self._loss.clear()

    def setScalingFactor(self, k: float) -> None:
        """The range scaling factor (larger k, shorter range); links are drawn again at once. The disc models
        have a radius instead: their range is divided by k."""
        sim = self._t.require("radio.setScalingFactor")
        if not (isinstance(k, (int, float)) and math.isfinite(k) and k > 0):
            raise ScriptValueError(f"radio.setScalingFactor: k must be a positive number, got {k!r}")
        channel: Any = sim.channel
        old = float(getattr(channel, "k", 1.0))
        if getattr(channel, "name", "") == "unit-disk":
            channel.interference_range = channel.interference_range * old / float(k)
        channel.k = float(k)
        if sim.started:
            if self._auto:
                self.updateModel()
            else:
                self._redraw = True

    def getScalingFactor(self) -> float:
        return float(getattr(self._t.require("radio.getScalingFactor").channel, "k", 1.0))

    def updateModel(self) -> None:
        """Draw every link again from the current positions (forgets setLossRate overrides)."""
        sim = self._t.require("radio.updateModel")
        if sim.started:
            sim.redraw_links()
        self._loss.clear()

    def setAutoPublish(self, on: bool) -> None:
        """On (motesim's default): setLossRate and setScalingFactor act at once. Off: they wait for
        ``publishModel()`` (moves still redraw their own links: motesim's radio model is the simulator's)."""
        self._auto = bool(on)
        if self._auto:
            self.publishModel()

    def publishModel(self) -> None:
        """Apply the link changes held while auto-publish was off."""
        if self._redraw:
            self._redraw = False
            self.updateModel()
        pending, self._pending = self._pending, {}
        for (src, dst), loss in pending.items():
            self._apply_loss(src, dst, loss)

    def disable(self) -> None:
        """Stop following moves: links stay as they are while motes move (until ``enable()``)."""
        self._disabled = True

    def enable(self) -> None:
        """Follow moves again; links are drawn again from the current positions."""
        if self._disabled:
            self._disabled = False
            if self._t.simulation is not None and self._t.simulation.started:
                self.updateModel()

    def _index(self, node_id: int) -> int:
        return self._t.require("radio").mote(node_id).index

    def getLossRate(self, src: int, dst: int) -> float:
        """Packet loss probability of the link src -> dst."""
        sim = self._sim("radio.getLossRate")
        if (src, dst) in self._loss:
            return self._loss[(src, dst)]
        return 1.0 - sim.channel.link_prr(self._index(src), self._index(dst))

    def setLossRate(self, src: int, dst: int, loss: float) -> None:
        """Set the link's packet loss probability (as the bit-error rate TOSSIM's table maps it to)."""
        if not (isinstance(loss, (int, float)) and 0.0 <= loss <= 1.0):
            raise ScriptValueError(f"radio.setLossRate: the loss must be in [0, 1], got {loss!r}")
        self._index(src), self._index(dst)
        if self._auto:
            self._apply_loss(src, dst, float(loss))
        else:
            self._pending[(src, dst)] = float(loss)

    def _apply_loss(self, src: int, dst: int, loss: float) -> None:
        sim = self._sim("radio.setLossRate")
        sim.channel.set_link(self._index(src), self._index(dst), self.packetLossToBitError(loss))
        self._loss[(src, dst)] = loss

    def packetLossToBitError(self, loss: float, model: str | None = None) -> float:
        """The bit-error rate TOSSIM's empirical table gives packet loss ``loss`` (disc models: 0 or 0.5)."""
        from motesim.radio.channel import empirical_tables

        if not 0.0 <= loss <= 1.0:
            raise ScriptValueError(f"radio.packetLossToBitError: the loss must be in [0, 1], got {loss!r}")
        name = model or (self.getCurModel() if self._t.simulation is not None else "empirical")
        if name != "empirical":
            return 0.5 if loss >= 1.0 else 0.0
        return float(empirical_tables().ber_for_prr(np.array([1.0 - loss]))[0])

    def distanceToPacketLoss(self, distance: float, model: str | None = None) -> float:
        """The mean packet loss at ``distance`` feet (empirical: TOSSIM's table, scaled by k; disc: 0 or 1)."""
        from motesim.radio.channel import empirical_tables

        name = model or (self.getCurModel() if self._t.simulation is not None else "empirical")
        if name in _MODELS:
            return 0.0 if distance <= _MODELS[name] else 1.0
        k = self.getScalingFactor() if self._t.simulation is not None else 1.0
        tables = empirical_tables()
        row = tables.row_for(np.array([distance * k]))[0]
        return float(1.0 - tables.prr_mean[row])

    def printLossRates(self) -> None:
        ids = self._t.motes._ids()
        for i in ids:
            for j in ids:
                if i != j:
                    print(f"[{i} -> {j}] {self.getLossRate(i, j)}")

    def __repr__(self) -> str:
        if self._t.simulation is None:
            return "<Tython radio: no simulation loaded>"
        return f"<Tython radio: {self.getCurModel()}, k={self.getScalingFactor():g}>"


# -- packets, sensor, random -------------------------------------------------------------------------------------
class Packets:
    """``packets``: every radio packet sent, by sender id, in order (RadioMsgSentEvents); read-only."""

    def __init__(self, session: Tython) -> None:
        self._t = session
        self._log: dict[int, list[RadioMsgSentEvent]] = {}
        self._types: dict[str, int] = {}

    def __getitem__(self, mote_id: int) -> list[RadioMsgSentEvent]:
        if isinstance(mote_id, slice):
            raise ScriptTypeError("can't apply slice to packets")
        return list(self._log.get(int(mote_id), []))

    def __setitem__(self, key: Any, value: Any) -> None:
        raise ScriptTypeError("Packet dictionary is immutable")

    def __delitem__(self, key: Any) -> None:
        raise ScriptTypeError("Packet dictionary is immutable")

    def __len__(self) -> int:
        return len(self._log)

    def __iter__(self) -> Iterator[int]:
        return iter(sorted(self._log))

    def __contains__(self, mote_id: object) -> bool:
        return mote_id in self._log

    def keys(self) -> list[int]:
        return sorted(self._log)

    def items(self) -> list[tuple[int, list[RadioMsgSentEvent]]]:
        return [(k, self[k]) for k in self.keys()]

    def values(self) -> list[list[RadioMsgSentEvent]]:
        return [self[k] for k in self.keys()]

    def copy(self) -> dict[int, list[RadioMsgSentEvent]]:
        return dict(self.items())

    def addPacketType(self, message: Any) -> Any:
        raise TythonNotSupported("packets.addPacketType", "it needs MIG-generated Java message classes; filter "
                                 "packets by getMessage().get_type() instead")

    def __repr__(self) -> str:
        return "{" + ", ".join(f"{k}: {len(v)} packet(s)" for k, v in self.items()) + "}"


class Sensor:
    """``sensor``: TinyViz's SensorModelPlugin, which motesim does not have (use ``comm.setADCValue`` or a world
    with heat sources)."""

    def __init__(self, session: Tython) -> None:
        self._t = session

    def addModel(self, name: str, model: Any) -> None:
        raise TythonNotSupported("sensor.addModel", "it needs TinyViz's SensorModelPlugin; use comm.setADCValue or "
                                 "a SimObject with a temperature attribute")

    def addField(self, field: str, port: int, model: str) -> None:
        raise TythonNotSupported("sensor.addField", "it needs TinyViz's SensorModelPlugin; use comm.setADCValue")

    def removeField(self, field: str) -> None:
        raise TythonNotSupported("sensor.removeField", "it needs TinyViz's SensorModelPlugin")


class TythonRandom:
    """``random``: the simulation's script random stream (seeded by the simulation's seed; java.util.Random's
    methods)."""

    def __init__(self, session: Tython) -> None:
        self._t = session
        self._own: np.random.Generator | None = None
        self._for: Any = None

    @property
    def _rng(self) -> np.random.Generator:
        sim = self._t.simulation
        if sim is None:
            if self._own is None:
                self._own = np.random.default_rng(0)
            return self._own
        if self._for is not sim:
            self._for = sim
            self._own = sim.kernel.random.for_model("tython")
        assert self._own is not None
        return self._own

    def nextDouble(self) -> float:
        return float(self._rng.random())

    def nextFloat(self) -> float:
        return float(np.float32(self._rng.random()))

    def nextBoolean(self) -> bool:
        return bool(self._rng.integers(0, 2))

    def nextGaussian(self) -> float:
        return float(self._rng.normal())

    def nextInt(self, n: int | None = None) -> int:
        if n is None:
            return int(self._rng.integers(-(1 << 31), 1 << 31))
        if int(n) <= 0:
            raise ScriptValueError(f"random.nextInt: n must be positive, got {n!r}")
        return int(self._rng.integers(0, int(n)))

    def nextLong(self) -> int:
        return int(self._rng.integers(-(1 << 63), (1 << 63) - 1, endpoint=True))

    def nextBytes(self, buffer: bytearray) -> None:
        buffer[:] = self._rng.integers(0, 256, len(buffer)).astype(np.uint8).tobytes()


__all__ = ["Packets", "Sensor", "TythonRadio", "TythonRandom"]
