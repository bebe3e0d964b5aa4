"""The records published on the kernel's event bus, and the one registry of topics.

Records are plain slotted dataclasses (not frozen: a frozen dataclass costs several times as much to build, and a
busy run builds hundreds of thousands); listeners must treat them as read-only.

Every source of events (radio, motes, the rule engine, the robot) publishes frozen dataclasses listed here or
registered through :func:`register_topic`; recorders (the MCAP writer) and scripts discover topics and their record
types from :data:`TOPICS`. Times are kernel ticks (10^10 per second); mote ids are TOS_NODE_IDs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(slots=True)
class PacketSent:
    """A frame went on the air (published when the transmission starts)."""

    time: int
    mote: int
    dest: int
    am_type: int
    payload: bytes
    frame_length: int
    air_time: int
    seq: int


@dataclass(slots=True)
class PacketReception:
    """The fate of one frame at one receiver that could hear it.

    ``outcome`` is one of ``ok`` (delivered), ``crc`` (bit errors caught by the CRC), ``noise`` (link at bit-error
    rate 0.5: heard as energy only), ``collision`` (overlapped another audible transmission), ``transmitting``
    (the receiver was sending: half duplex), ``off`` (the receiver's radio was off), ``sync`` (the mica start symbol
    was hit by a bit error, so the frame was never detected).
    """

    time: int
    mote: int
    src: int
    am_type: int
    outcome: str
    ber: float
    seq: int
    bit_errors: int = 0
    rssi: float | None = None
    aoa: float | None = None


@dataclass(slots=True)
class SendDone:
    """``AMSend.sendDone`` was signalled for a frame (``error`` is the TinyOS status name)."""

    time: int
    mote: int
    dest: int
    am_type: int
    error: str
    acked: bool


@dataclass(slots=True)
class MoteBooted:
    time: int
    mote: int


@dataclass(slots=True)
class MotePower:
    """A mote was switched on or off (``on`` False means turned off)."""

    time: int
    mote: int
    on: bool


@dataclass(slots=True)
class LedsChanged:
    time: int
    mote: int
    leds: int


@dataclass(slots=True)
class DebugLine:
    """A ``dbg(channel, ...)`` call; ``line`` is the formatted TOSSIM-style output line."""

    time: int
    mote: int
    channel: str
    text: str
    line: str


@dataclass(slots=True)
class StateChanged:
    """A named firmware state variable changed (hop count first of all)."""

    time: int
    mote: int
    name: str
    value: Any
    parent: int | None = None


@dataclass(slots=True)
class MoteMoved:
    """A mote's position changed (feet); its radio links were redrawn."""

    time: int
    mote: int
    x: float
    y: float
    heading: float = 0.0


@dataclass(slots=True)
class ExternalEvent:
    """An event injected into a mote from outside (a scenario or script), e.g. ``owner``."""

    time: int
    mote: int
    name: str
    value: Any = None


@dataclass(slots=True)
class RuleFired:
    """A rule of a rule-language program fired on a mote, with the values it bound (message fields, sender, aoa)."""

    time: int
    mote: int
    rule: str
    trigger: str
    bindings: dict[str, Any] = field(default_factory=dict)


@dataclass(slots=True)
class RuleFailure:
    """A run-time error of a rule-language program (a division by zero, a read of a missing table entry): the
    firing of ``rule`` was aborted (``rule`` is ``send of M`` for what a send of M evaluates when it leaves);
    ``where`` is ``file:line:col`` of the expression."""

    time: int
    mote: int
    rule: str
    error: str
    where: str = ""


@dataclass(frozen=True, slots=True)
class TopicInfo:
    name: str
    record_type: type
    description: str = ""
    extra: dict[str, Any] = field(default_factory=dict)


TOPICS: dict[str, TopicInfo] = {}


def register_topic(name: str, record_type: type, description: str = "") -> TopicInfo:
    """Declare a topic and the record type published on it; re-registering the same pair is harmless."""
    known = TOPICS.get(name)
    if known is not None and known.record_type is not record_type:
        raise ValueError(f"Topic {name!r} is already registered with {known.record_type.__name__}")
    info = TopicInfo(name, record_type, description)
    TOPICS[name] = info
    return info


register_topic("radio.tx", PacketSent, "a frame went on the air")
register_topic("radio.rx", PacketReception, "a frame's fate at a receiver that could hear it")
register_topic("radio.send_done", SendDone, "AMSend.sendDone signalled")
register_topic("mote.boot", MoteBooted, "a mote booted")
register_topic("mote.power", MotePower, "a mote was switched on or off")
register_topic("mote.leds", LedsChanged, "the LEDs changed")
register_topic("mote.dbg", DebugLine, "a dbg() line")
register_topic("mote.state", StateChanged, "a firmware state variable changed")
register_topic("mote.moved", MoteMoved, "a mote moved")
register_topic("mote.external", ExternalEvent, "an event injected from a scenario or script")
register_topic("rule.fired", RuleFired, "a rule fired")
register_topic("rule.error", RuleFailure, "a rule's firing was aborted by a run-time error of the program")


# -- the robot (motesim/robot): appended by the robot's owner ---------------------------------------------------
@dataclass(slots=True)
class RobotPose:
    """The robot's pose (feet, heading in radians, global frame) after one motor increment or a hand move."""

    time: int
    mote: int
    x: float
    y: float
    heading: float
    temperature: float
    impassable: bool


@dataclass(slots=True)
class RobotGuides:
    """The guides the robot collected for one step: ``guides`` is a list of ``[nbr, hopcount, aoa]`` (aoa in
    radians, robot frame), ``hopcount`` the robot's own count when the gradient was computed."""

    time: int
    mote: int
    hopcount: int
    guides: list[Any]


@dataclass(slots=True)
class RobotForce:
    """A step the motor was asked to drive: ``(dx, dy)`` feet in the robot frame and ``(gx, gy)`` in the global
    frame; ``kind`` is ``gradient``, ``escape`` or ``inertia`` (no guide heard: the previous force again)."""

    time: int
    mote: int
    dx: float
    dy: float
    gx: float
    gy: float
    kind: str


@dataclass(slots=True)
class RobotEscape:
    """The heat-source detector was read (Table IV's Escape rule): temperature and the escape direction."""

    time: int
    mote: int
    temperature: float
    ex: float
    ey: float


@dataclass(slots=True)
class RobotCollision:
    """The robot entered impassable space (``kind`` ``heat`` or ``obstacle``) or touched a wall (``wall``)."""

    time: int
    mote: int
    x: float
    y: float
    kind: str


@dataclass(slots=True)
class MissionPhase:
    """The mission changed phase: ``start`` (robot heard the flood), ``done`` (hop count one), ``timeout``."""

    time: int
    mote: int
    phase: str
    detail: str = ""


register_topic("robot.pose", RobotPose, "the robot's pose after a motor increment")
register_topic("robot.guides", RobotGuides, "the guides the robot collected for one step")
register_topic("robot.force", RobotForce, "a step the robot's motor was asked to drive")
register_topic("robot.escape", RobotEscape, "the robot read its heat-source detector to escape")
register_topic("robot.collision", RobotCollision, "the robot entered impassable space or hit a wall")
register_topic("mission.phase", MissionPhase, "the mission started, arrived or timed out")


# -- the serial port (motesim/tos/uart.py) -------------------------------------------------------------------------
@dataclass(slots=True)
class UartMsg:
    """A frame on a mote's serial line: sent by the mote (``uart.tx``) or arriving at it (``uart.rx``)."""

    time: int
    mote: int
    dest: int
    am_type: int
    group: int
    payload: bytes


register_topic("uart.tx", UartMsg, "a mote sent a frame out of its serial port (UART)")
register_topic("uart.rx", UartMsg, "a frame arrived on a mote's serial port (UART)")

