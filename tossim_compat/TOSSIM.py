"""TOSSIM 2's Python module (tinyos-main ``tos/lib/tossim/tossim.i``) over motesim's gain radio and CPM noise.

A TOSSIM 2 driver script runs with only its import line changed::

    from tossim_compat.TOSSIM import *      # instead of: from TOSSIM import *
    t = Tossim([])
    r = t.radio()
    ...

The application is the one TOSSIM users expect: ``Tossim(..., app=NAME)`` if given, else the environment variable
``MOTESIM_APP`` (``MOTESIM_APP=RadioCountToLeds``), else the name of the directory the driver runs in (as
``make micaz sim`` builds the directory's app). Known apps: :data:`motesim.firmware.tinyos2.APPS`.

Differences from the real TOSSIM 2, on purpose: the random seed defaults to ``MOTESIM_SEED`` or 0 (TOSSIM seeds
from the clock), so one seed fixes a run; there is no ``TOSSIM_MAX_NODES`` cap; motes must all exist (by
``getNode``, ``radio().add`` or ``bootAtTime``) before the first event runs, and noise models be created by then.
At the first event the driver's nodes become scenario keys (:func:`network_scenario`) and motesim's one network
builder, :func:`motesim.mission.build.build_network`, builds the network on the driver's gain table.
"""

from __future__ import annotations

import os
import time as _time
from typing import Any, TextIO

import numpy as np

from motesim.errors import MotesimError
from motesim.kernel.clock import TICKS_PER_SECOND, format_time
from motesim.kernel.core import Priority
from motesim.radio.message import AM_BROADCAST_ADDR, FCF_DEFAULT, TINYOS_NETWORK, TOSH_DATA_LENGTH
from motesim.radio.tossim2.gain import CsmaParams, GainLinks, GainMedium
from motesim.radio.tossim2.noise import NoiseModel, NoiseTraceError, model_for
from motesim.simulation import Simulation
from tossim_compat import arguments as check
from tossim_compat.arguments import DriverArgumentError

__all__ = ["MAC", "Mote", "Packet", "Radio", "Throttle", "Tossim", "Variable"]

_NO_SUCH_VARIABLE = "<no such variable>"


class TossimError(MotesimError, RuntimeError):
    """A use of the TOSSIM API that motesim cannot honour (named in the message)."""


def _choose_app(app: str | None) -> tuple[str, Any]:
    from motesim.firmware.tinyos2 import APPS

    name = app or os.environ.get("MOTESIM_APP") or os.path.basename(os.getcwd())
    if name not in APPS:
        known = ", ".join(sorted(APPS))
        how = "app=" if app else ("MOTESIM_APP" if os.environ.get("MOTESIM_APP") else "the current directory")
        raise TossimError(f"No application {name!r} (from {how}); known applications: {known}. "
                          f"Run the driver in a directory named after one, or set MOTESIM_APP=RadioCountToLeds")
    return name, APPS[name]


NO_TASK = 255  # SimSchedulerBasicP's empty queue
CC2420_DEF_CHANNEL = 26
# the C types tossim.i's memoryToPrimitive converts (bits, signed); any other type reads as its raw bytes
_C_INTS = {"char": (8, True), "unsigned char": (8, False), "short": (16, True), "unsigned short": (16, False),
           "int": (32, True), "unsigned int": (32, False), "long": (64, True), "unsigned long": (64, False)}
_C_RAW_INTS = {"signed char": (8, True), "long long": (64, True), "unsigned long long": (64, False)}


def app_variables(config: Any) -> list[tuple[str, str, str]]:
    """``(name, "simple" | "array", C type)`` of every variable a TOSSIM ``app.xml`` would list for a motesim
    application: TOSSIM's SimMoteP and SimSchedulerBasicP state, then each wired component's ``nesc_variables``."""
    from motesim.nesc import Wiring
    from motesim.radio.tossim2.gain import gain_medium_factory

    from tossim_compat.tinyos.tossim.TossimApp import SIM_MOTE_VARIABLES, SIM_SCHEDULER_VARIABLES

    out = [(f"SimSchedulerBasicP.{k}", "simple", v) for k, v in SIM_SCHEDULER_VARIABLES.items()]
    out += [(f"SimMoteP.{k}", "simple", v) for k, v in SIM_MOTE_VARIABLES.items()]
    scratch = Simulation(seed=0, medium=gain_medium_factory())
    mote = scratch.add_mote(0, 0.0, 0.0, config(), powered=False)
    wiring = mote.wiring = Wiring(mote)
    config().wire(wiring)
    seen = {name for name, _, _ in out}
    for component in wiring.components:
        for attr, ctype in getattr(type(component), "nesc_variables", {}).items():
            name = f"{type(component).__name__}.{attr}"
            if name not in seen:
                seen.add(name)
                out.append((name, "array" if ctype.endswith("[]") else "simple", ctype.removesuffix("[]")))
    return out


def _typed(value: Any, ctype: str | None) -> Any:
    """A Python value as TOSSIM's ``valueFromScalar`` returns it for the variable's C type (int wrapped to the
    type's width, float, or the raw bytes of a struct)."""
    if hasattr(value, "buffer"):
        return bytes(value.buffer)
    if isinstance(value, (list, tuple)):
        return [_typed(v, ctype) for v in value]
    if isinstance(value, bool):
        value = int(value)
    if ctype in _C_INTS and isinstance(value, int):
        bits, signed = _C_INTS[ctype]
        value &= (1 << bits) - 1
        return value - (1 << bits) if signed and value >> (bits - 1) else value
    if ctype in ("float", "double") and isinstance(value, (int, float)):
        return float(value)
    if ctype in _C_RAW_INTS and isinstance(value, int):
        bits, signed = _C_RAW_INTS[ctype]
        return (value & ((1 << bits) - 1)).to_bytes(bits // 8, "little")
    return value


class Variable:
    """A component variable of one mote (``Mote.getVariable("RadioCountToLedsC.counter")``)."""

    def __init__(self, tossim: "Tossim", node: int, name: str) -> None:
        self._tossim = tossim
        self._node = node
        self.name = name

    def getData(self) -> Any:
        """The variable's current value (int for integers and booleans, float, bytes for buffers and structs, a
        list for arrays), or TOSSIM's ``"<no such variable>"``. With a variable list given to ``Tossim`` (from
        ``NescApp``), integers are wrapped to their C type as TOSSIM reads them."""
        component, _, attr = self.name.partition(".")
        ctype = self._tossim._var_types.get(self.name)
        if component in ("SimMoteP", "SimSchedulerBasicP"):
            value = self._simulator_state(component, attr)
            return _NO_SUCH_VARIABLE if value is None else _typed(value, ctype)
        sim = self._tossim._sim
        mote = sim.motes.get(self._node) if sim is not None else None
        wiring = mote.wiring if mote is not None else None
        if wiring is None:
            return _NO_SUCH_VARIABLE if not self._tossim._declares(component, attr) else 0
        for c in wiring.components:
            if type(c).__name__ == component and hasattr(c, attr) and not attr.startswith("_"):
                return _typed(getattr(c, attr), ctype)
        return _NO_SUCH_VARIABLE

    def _simulator_state(self, component: str, attr: str) -> Any:
        node = self._tossim._nodes.get(self._node)
        if node is None:
            return None
        if component == "SimMoteP":
            return {"startTime": node.bootTime(), "euid": node.euid(), "isOn": node.isOn(),
                    "radioChannel": CC2420_DEF_CHANNEL}.get(attr)
        if attr not in ("m_head", "m_tail"):
            return None
        mote = node._mote()
        tasks = list(mote._tasks) if mote is not None else []
        if not tasks:
            return NO_TASK
        return node._task_number(tasks[0] if attr == "m_head" else tasks[-1])


class Mote:
    """One node (``Tossim.getNode(id)``)."""

    def __init__(self, tossim: "Tossim", node: int) -> None:
        self._t = tossim
        self._id = node
        self._euid = node
        self._boot: int | None = None
        self._readings: list[int] = []
        self._model: NoiseModel | None = None
        self._variables: dict[str, Variable] = {}
        self._tasks: dict[Any, int] = {}

    def _task_number(self, task: Any) -> int:
        """A task's number on this mote: motesim numbers tasks in the order they are first seen queued (nesC
        numbers them at compile time; the numbers differ, NO_TASK and "a task is queued" agree)."""
        return self._tasks.setdefault(task, len(self._tasks))

    def id(self) -> int:
        return self._id

    def euid(self) -> int:
        return self._euid

    def setEuid(self, euid: int) -> None:
        self._euid = check.integer("setEuid", euid, 0, 2**64 - 1, "the EUID")

    def setID(self, node: int) -> None:
        raise TossimError(f"setID({node}): motesim fixes a node's id when getNode creates it")

    def bootTime(self) -> int:
        return self._boot if self._boot is not None else 0

    def bootAtTime(self, when: int) -> None:
        """Boot the mote at tick ``when`` (10^10 per second)."""
        ticks = check.ticks(f"node {self._id}.bootAtTime", when, "the boot time (ticks)")
        self._boot = ticks
        if self._t._sim is not None:
            self._t._schedule_boot(self._id, ticks)

    def _mote(self) -> Any:
        sim = self._t._sim
        return sim.motes.get(self._id) if sim is not None else None

    def isOn(self) -> bool:
        m = self._mote()
        return bool(m is not None and m.on)

    def turnOff(self) -> None:
        m = self._mote()
        if m is not None:
            m.turn_off()

    def turnOn(self) -> None:
        """Power the mote on now: it boots afresh."""
        m = self._mote()
        if m is None:
            self._boot = self._t.time()
            if self._t._sim is not None:
                raise TossimError(f"turnOn: node {self._id} was not known when the simulation started")
            return
        m.power_on()

    def addNoiseTraceReading(self, val: int) -> None:
        """Append one noise reading (integer dBm) to this mote's trace."""
        self._readings.append(check.integer(f"node {self._id}.addNoiseTraceReading", val, -2**31, 2**31,
                                            "the reading (dBm)"))

    def createNoiseModel(self) -> None:
        """Build this mote's CPM model from its readings (shared with every mote that has the same readings)."""
        if self._t._sim is not None:
            raise TossimError(f"createNoiseModel on node {self._id} after the simulation started: motesim builds "
                              "every mote's noise before the first event; create all models before runNextEvent")
        try:
            readings = np.array(self._readings, dtype=np.int64)
        except (ValueError, OverflowError, TypeError):
            bad = next((v for v in self._readings if not isinstance(v, int) or not -2**63 <= v < 2**63), None)
            raise NoiseTraceError(f"createNoiseModel on node {self._id}: noise readings are whole dBm, "
                                  f"got {bad!r}") from None
        try:
            self._model = model_for(readings)
        except (ValueError, OverflowError) as err:  # NoiseTraceError is also a ValueError, as TOSSIM users catch
            raise NoiseTraceError(f"createNoiseModel on node {self._id}: {err}") from None
        self._readings = []

    def generateNoise(self, when: int) -> int:
        """The noise (dBm) at millisecond ``when`` on this mote's chain (``sim_noise_generate``); starts the
        simulation if it has not started. Noise is generated forward for all motes at once, so asking far ahead
        makes later radio activity before that time an error (in TOSSIM it makes that mote's chain wrap around)."""
        ms = check.integer(f"node {self._id}.generateNoise", when, 0, check.MAX_TICKS // 10_000_000, "the time (ms)")
        self._t._start()
        medium = self._t._medium
        assert medium is not None and medium.bank is not None
        return medium.bank.noise_one(medium.index_of[self._id], ms)

    def getVariable(self, name: str) -> Variable:
        var = self._variables.get(check.text(f"node {self._id}.getVariable", name, "the variable's name", 1000))
        if var is None:
            var = self._variables[name] = Variable(self._t, self._id, name)
        return var


class Radio:
    """The gain table (``Tossim.radio()``)."""

    def __init__(self, tossim: "Tossim") -> None:
        self._t = tossim
        self._sensitivity = 4.0

    def add(self, src: int, dest: int, value: float) -> None:
        src, dest = check.node("Radio.add", src, "src"), check.node("Radio.add", dest, "dest")
        self._t._links.add(src, dest, check.real("Radio.add", value, -1000.0, 1000.0, "the gain (dB)"))
        self._t._node(int(src))
        self._t._node(int(dest))

    def gain(self, src: int, dest: int) -> float:
        return self._t._links.gain(check.node("Radio.gain", src, "src"), check.node("Radio.gain", dest, "dest"))

    def connected(self, src: int, dest: int) -> bool:
        return self._t._links.connected(check.node("Radio.connected", src, "src"),
                                        check.node("Radio.connected", dest, "dest"))

    def remove(self, src: int, dest: int) -> None:
        self._t._links.remove(check.node("Radio.remove", src, "src"), check.node("Radio.remove", dest, "dest"))

    def setNoise(self, node: int, mean: float, range: float) -> None:  # noqa: A002 - TOSSIM's name
        """The gain model's noise floor; kept but unused with CPM noise, as in TOSSIM's CpmModelC."""
        self._t._noise_floor[check.node("Radio.setNoise", node)] = (
            check.real("Radio.setNoise", mean, -1000.0, 1000.0, "the mean (dBm)"),
            check.real("Radio.setNoise", range, 0.0, 1000.0, "the range (dB)"))

    def setSensitivity(self, sensitivity: float) -> None:
        """Kept but unused: CpmModelC has no sensitivity cut-off."""
        self._sensitivity = check.real("Radio.setSensitivity", sensitivity, -1000.0, 1000.0, "the sensitivity (dB)")

    def sensitivity(self) -> float:
        return self._sensitivity

    def threshold(self, node: int | None = None) -> float:
        """The clear-channel threshold (dBm; CpmModelC's ``clearThreshold``, -72 by default)."""
        if node is not None:
            node = check.node("Radio.threshold", node)
        return self._t._thresholds.get(node, self._t._thresholds.get(None, -72.0))

    def setThreshold(self, value: float, node: int | None = None) -> None:
        threshold = check.real("Radio.setThreshold", value, -1000.0, 1000.0, "the threshold (dBm)")
        if node is not None:
            node = check.node("Radio.setThreshold", node)
        if self._t._sim is not None:
            raise TossimError("setThreshold after the simulation started")
        self._t._thresholds[node] = threshold


class MAC:
    """CSMA parameters (``Tossim.mac()``), ``sim_csma.h``'s defaults."""

    def __init__(self, csma: CsmaParams) -> None:
        self._c = csma

    def initHigh(self) -> int: return self._c.init_high
    def initLow(self) -> int: return self._c.init_low
    def high(self) -> int: return self._c.high
    def low(self) -> int: return self._c.low
    def symbolsPerSec(self) -> int: return self._c.symbols_per_sec
    def bitsPerSymbol(self) -> int: return self._c.bits_per_symbol
    def preambleLength(self) -> int: return self._c.preamble_length
    def exponentBase(self) -> int: return self._c.exponent_base
    def maxIterations(self) -> int: return self._c.max_iterations
    def minFreeSamples(self) -> int: return self._c.min_free_samples
    def rxtxDelay(self) -> int: return self._c.rxtx_delay
    def ackTime(self) -> int: return self._c.ack_time

    def _set(self, field: str, val: int, low: int = 0) -> None:
        setattr(self._c, field, check.integer(
            "MAC.set" + "".join(word.capitalize() for word in field.split("_")), val, low, max(low, 2**31 - 1),
            f"MAC {field}"))

    def setInitHigh(self, val: int) -> None: self._set("init_high", val, self._c.init_low + 1)
    def setInitLow(self, val: int) -> None: self._set("init_low", val)
    def setHigh(self, val: int) -> None: self._set("high", val, self._c.low + 1)
    def setLow(self, val: int) -> None: self._set("low", val)
    def setSymbolsPerSec(self, val: int) -> None: self._set("symbols_per_sec", val, 1)
    def setBitsPerSymbol(self, val: int) -> None: self._set("bits_per_symbol", val, 1)
    setBitsBerSymbol = setBitsPerSymbol  # TOSSIM's own spelling
    def setPreambleLength(self, val: int) -> None: self._set("preamble_length", val)
    def setExponentBase(self, val: int) -> None: self._set("exponent_base", val, 1)
    def setMaxIterations(self, val: int) -> None: self._set("max_iterations", val)
    def setMinFreeSamples(self, val: int) -> None: self._set("min_free_samples", val, 1)
    def setRxtxDelay(self, val: int) -> None: self._set("rxtx_delay", val)
    def setAckTime(self, val: int) -> None: self._set("ack_time", val)


class Packet:
    """An AM packet to inject (``Tossim.newPacket()``), delivered as if it had arrived by radio."""

    def __init__(self, tossim: "Tossim") -> None:
        self._t = tossim
        self._src = 0
        self._dest = AM_BROADCAST_ADDR
        self._type = 0
        self._data = b""
        self._length = 0
        self._strength = 0
        self._dsn = 0

    def setSource(self, src: int) -> None: self._src = check.integer("Packet.setSource", src, 0, 0xFFFF)
    def source(self) -> int: return self._src
    def setDestination(self, dest: int) -> None: self._dest = check.integer("Packet.setDestination", dest, 0, 0xFFFF)
    def destination(self) -> int: return self._dest
    def setType(self, am_type: int) -> None: self._type = check.integer("Packet.setType", am_type, 0, 0xFF)
    def type(self) -> int: return self._type
    def setDsn(self, dsn: int) -> None: self._dsn = check.integer("Packet.setDsn", dsn, 0, 0xFF)
    def dsn(self) -> int: return self._dsn
    def setStrength(self, strength: int) -> None:
        self._strength = check.integer("Packet.setStrength", strength, -2**15, 2**15 - 1)
    def maxLength(self) -> int: return TOSH_DATA_LENGTH

    def setLength(self, length: int) -> None:
        self._length = check.integer("Packet.setLength", length, 0, TOSH_DATA_LENGTH, "the length")

    def length(self) -> int: return self._length

    def setData(self, data: bytes | bytearray | str | list[int]) -> None:
        try:
            raw = data.encode("latin-1") if isinstance(data, str) else bytes(data[:TOSH_DATA_LENGTH + 1])
        except (TypeError, ValueError, UnicodeEncodeError):
            raise check.DriverArgumentError(f"Packet.setData: the data must be bytes, a latin-1 string or a list of "
                                            f"byte values 0..255, got {str(data)[:60]!r}") from None
        self._data = raw[:TOSH_DATA_LENGTH]
        self._length = len(self._data)

    def data(self) -> bytes:
        return self._data + bytes(TOSH_DATA_LENGTH - len(self._data))

    def _frame(self, group: int) -> bytes:
        payload = (self._data + bytes(TOSH_DATA_LENGTH))[:self._length]
        body = bytes([11 + self._length + 2]) + FCF_DEFAULT.to_bytes(2, "little") + bytes([self._dsn]) \
            + group.to_bytes(2, "little") + self._dest.to_bytes(2, "little") + self._src.to_bytes(2, "little") \
            + bytes([TINYOS_NETWORK, self._type]) + payload
        import binascii
        return body + binascii.crc_hqx(body[1:], 0).to_bytes(2, "little")

    def deliver(self, node: int, when: int) -> None:
        """Deliver to ``node`` at tick ``when`` (now if in the past)."""
        node = check.node("Packet.deliver", node)
        when = check.ticks("Packet.deliver", when)
        self._t._start()
        sim = self._t._sim
        assert sim is not None
        mote = sim.motes.get(node)
        if mote is None:
            raise TossimError(f"deliver: no node {node} in the simulation")
        frame = self._frame(sim.am_group)
        at = max(when, sim.kernel.now)
        sim.kernel.schedule_at(at, self._arrive, mote, frame, self._strength, priority=Priority.RADIO)

    def deliverNow(self, node: int) -> None:
        self.deliver(node, self._t.time())

    @staticmethod
    def _arrive(mote: Any, frame: bytes, strength: int) -> None:
        handler = mote.radio.on_receive
        if mote.on and handler is not None:
            handler(frame, -1, 0.0, None, strength, 0)  # the metadata sim_packet_set_strength wrote


def _variable_list(variables: Any) -> list[str]:
    """TOSSIM's ``nesc_app_t`` typemap: a list of (name, "simple" | "array", C type) triples, flattened."""
    if variables is None:
        return []
    if not isinstance(variables, list):
        raise DriverArgumentError(f"Tossim(variables): requires a list as a parameter, got {type(variables).__name__}")
    if len(variables) % 3:
        raise RuntimeError(f"Tossim(variables): the list must have 3*N elements (name, 'simple'/'array', type), "
                           f"got {len(variables)}")
    return [str(v) for v in variables]


def network_scenario(nodes: list[int], seed: int) -> Any:
    """The scenario keys of a TOSSIM 2 driver's network: its nodes (``topology.kind = "ids"``), TOSSIM 2's radio
    (``radio.model = "gain"``, ``radio.profile = "cc2420"``), the seed, no mote booting by itself
    (``run.booted = 0``: the driver boots them) and no energy accounting."""
    from motesim.scenarios import from_dict

    return from_dict({"run": {"seed": seed, "booted": 0}, "topology": {"kind": "ids", "ids": nodes},
                      "radio": {"model": "gain", "profile": "cc2420"}, "energy": {"platform": "off"}},
                     "tossim2", "Tossim")


class Tossim:
    """The simulation (``Tossim([])``). See the module docstring for how the application is chosen."""

    def __init__(self, variables: Any = None, app: str | None = None) -> None:
        self.app_name, self._app = _choose_app(app)
        self._links = GainLinks()
        self._csma = CsmaParams()
        self._nodes: dict[int, Mote] = {}
        self._channels: dict[str, list[TextIO]] = {}
        self._noise_floor: dict[int, tuple[float, float]] = {}
        self._thresholds: dict[int | None, float] = {}
        self._seed = int(os.environ.get("MOTESIM_SEED", "0"))
        self._sim: Simulation | None = None
        self._medium: GainMedium | None = None
        self._time = 0
        self._current = 0
        self._radio = Radio(self)
        self._mac = MAC(self._csma)
        self._variables = _variable_list(variables)
        self._var_types = {self._variables[i]: self._variables[i + 2] for i in range(0, len(self._variables), 3)}

    def init(self) -> None:
        pass

    def _declares(self, component: str, attr: str) -> bool:
        from motesim.firmware import tinyos2

        cls = getattr(tinyos2, component, None)
        return cls is not None and attr in getattr(cls, "__init__").__code__.co_names

    def _node(self, node: int) -> Mote:
        mote = self._nodes.get(node)
        if mote is None:
            if not 0 <= node < 0xFFFF:
                raise DriverArgumentError(f"Node id must be 0..65534, got {node}")
            if self._sim is not None:
                raise TossimError(f"node {node} is new, but the simulation has started: motesim needs every node "
                                  "(getNode, radio().add, bootAtTime) before the first runNextEvent")
            mote = self._nodes[node] = Mote(self, node)
        return mote

    # -- time ----------------------------------------------------------------------------------------------
    def time(self) -> int:
        return self._sim.kernel.now if self._sim is not None else self._time

    def ticksPerSecond(self) -> int:
        return TICKS_PER_SECOND

    def timeStr(self) -> str:
        return format_time(self.time())

    def setTime(self, when: int) -> None:
        when = check.ticks("setTime", when)
        if self._sim is not None:
            if when < self._sim.kernel.now:
                raise TossimError(f"setTime({when}): cannot go back from {self._sim.kernel.now}")
            self._sim.kernel.now = when
        else:
            self._time = when

    def randomSeed(self, seed: int) -> None:
        if self._sim is not None:
            raise TossimError("randomSeed after the simulation started: seed it before the first event")
        self._seed = check.integer("randomSeed", seed, 0, check.MAX_SEED, "the seed")

    # -- nodes ---------------------------------------------------------------------------------------------
    def getNode(self, node: int) -> Mote:
        return self._node(check.node("getNode", node))

    def currentNode(self) -> Mote:
        return self._node(self._current)

    def setCurrentNode(self, node: int) -> None:
        self._current = check.node("setCurrentNode", node)

    def radio(self) -> Radio:
        return self._radio

    def mac(self) -> MAC:
        return self._mac

    def newPacket(self) -> Packet:
        return Packet(self)

    # -- dbg -----------------------------------------------------------------------------------------------
    def addChannel(self, channel: str, stream: TextIO) -> None:
        """Print dbg lines of ``channel`` to ``stream`` as TOSSIM does: ``H:M:S.ns DEBUG (id): text``."""
        check.text("addChannel", channel, "the channel")
        check.stream("addChannel", stream)
        for name in channel.split(","):
            self._channels.setdefault(name, []).append(stream)
            if self._sim is not None:
                self._sim.add_channel(name, stream)

    def removeChannel(self, channel: str, stream: TextIO) -> bool:
        streams = self._channels.get(check.text("removeChannel", channel, "the channel"), [])
        if stream not in streams:
            return False
        streams.remove(stream)
        if self._sim is not None:
            self._sim.remove_channel(channel, stream)
        return True

    # -- running -------------------------------------------------------------------------------------------
    def _schedule_boot(self, node: int, ticks: int) -> None:
        assert self._sim is not None
        mote = self._sim.motes[node]
        self._sim.kernel.schedule_at(max(ticks, self._sim.kernel.now), mote.power_on, priority=Priority.HARDWARE)

    def _start(self) -> None:
        """Build the network the driver described: its nodes as scenario keys (``topology.kind = "ids"``, none
        booting by itself, :func:`network_scenario`) through :func:`motesim.mission.build.build_network`, on the
        driver's gain table and CSMA settings; then its noise models, thresholds and dbg channels on the built
        medium and simulation."""
        if self._sim is not None:
            return
        from motesim.mission.build import build_network
        from motesim.radio.tossim2.gain import gain_medium_factory

        network = build_network(network_scenario(sorted(self._nodes), self._seed),
                                firmware=self._app, gain=gain_medium_factory(self._links, self._csma))
        sim, medium = network.sim, network.sim.medium
        assert isinstance(medium, GainMedium)
        thresholds = self._thresholds
        for node, mote in sorted(self._nodes.items()):
            if mote._model is not None:
                medium.noise_models[node] = mote._model
            threshold = thresholds.get(node, thresholds.get(None))
            if threshold is not None:
                medium.clear_threshold[node] = threshold
        for name, streams in self._channels.items():
            for stream in streams:
                sim.add_channel(name, stream)
        sim.kernel.now = self._time
        sim.start()
        self._sim, self._medium = sim, medium
        for node, mote in self._nodes.items():
            if mote._boot is not None:
                self._schedule_boot(node, mote._boot)

    def runNextEvent(self) -> bool:
        """Run the next event; False when there is none."""
        if self._sim is None:
            self._start()
        assert self._sim is not None
        return self._sim.kernel.step()

    @property
    def simulation(self) -> Simulation:
        """The motesim Simulation underneath (motesim's extension: stats, buses, traces)."""
        self._start()
        assert self._sim is not None
        return self._sim


class Throttle:
    """Keep simulated time from running ahead of wall-clock time by more than ``ms`` (sf/Throttle)."""

    def __init__(self, tossim: Tossim, ms: int = 10) -> None:
        self._t = tossim
        self._pace = check.integer("Throttle", ms, 0, 10**9, "the pace (ms)") * 10_000_000
        self._start = 0.0
        self._end = 0.0
        self.throttle_count = 0

    def initialize(self) -> None:
        self._start = _time.time()

    def finalize(self) -> None:
        self._end = _time.time()

    def checkThrottle(self) -> None:
        elapsed = int(_time.time() - self._start) * self._t.ticksPerSecond()  # TOSSIM truncates the seconds
        difference = self._t.time() - elapsed
        if difference > self._pace:
            self.throttle_count += 1
            _time.sleep(difference / self._t.ticksPerSecond())

    def printStatistics(self) -> None:
        print(f"Number of throttle events {self.throttle_count}")
        if self._end > 0.0:
            print(f"Total Sim Time: {self._end - self._start:.6f}")

