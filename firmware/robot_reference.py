"""The paper's robot (Tables III and IV) written directly as components: the reference and baseline for the
rule-compiled robot firmware in ``rules/``.

Behaviour, rule by rule (messages are :mod:`motesim.firmware.wavefront`'s hop-count messages):

* CollectGuide: a received count ``h`` with ``h <= mine - 2`` makes ``mine := h + 1`` (parent: the sender); every
  received count is appended to the guides as ``(nbr, h, msg.aoa)``.
* StartMission: the first update of my count while not on mission: ``onmission := TRUE``, stay still for
  ``converge_ms`` (the flood converges, guides pile up), compute the force and MoveAStep.
* MoveAStep: drive the force with the motor; then clear the guides, ``mine := INFINITY``, Propagate (broadcast my
  count twice with backoffs, which makes the neighbours' Pull rule answer), stay still until no frame was heard
  for ``quiet_ms`` or for ``collect_ms`` at most (``quiet_ms`` None: ``collect_ms``, a fixed period), compute the
  reversed gradient (Eq. 2, or Eq. 1 with ``equation=1``) and ``force := g/|g| * step``; repeat while on mission.
* MissionDone: my count updated to one while on mission: ``onmission := FALSE``, stop the motor, clear the guides,
  ``mine := INFINITY`` (and, unlike the literal Table III, never start again).
* Escape (Table IV): the thermometer, sampled every ``sample_ms``, reads above ``alert``: stop the motor, read the
  heat-source detector, ``force := e/|e| * escape_step``, drive it, then request guidance again.

In an anycast scenario (``anycast=True``, docs/anycast.md) the robot also does what rules/anycast-robot.rules adds:
before its mission a sensors' ``wave`` (AM type 0x23, ``<hopcount, epoch, owner>``) at least two smaller than my
count updates it as CollectGuide would (which starts the mission), and once the radio is on the robot queries once
(a robot switched on after the field settled hears no wave).

When a collection period hears no guide (``out of field``) the robot drives its previous force again (or, with no
previous force, asks again). ``accept`` (a set of mote ids, or None for all) restricts which sensors guide the
robot: the navigation-band baseline. Nothing here reads coordinates; ``guide_filter``, an oracle the mission sets
for the ``robot.guide_range`` ablation only, may.
"""

from __future__ import annotations

import math
import struct
from typing import Callable

from motesim.mote import Mote
from motesim.nesc import SUCCESS, Component, Configuration, Status, Wiring
from motesim.radio.message import AM_BROADCAST_ADDR, Message
from motesim.robot.gradient import dedupe, force as gradient_force
from motesim.robot.interfaces import HeatSourceDetector, Motor
from motesim.robot.robot import HeatSourceDetectorC, MotorC
from motesim.tos import (
    AMReceiverC,
    AMSend,
    AMSenderC,
    ActiveMessageC,
    Boot,
    MainC,
    Read,
    Receive,
    SensorC,
    SplitControl,
    Timer,
    TimerMilliC,
)

from motesim.firmware.wavefront import AM_HOPCOUNT, INFINITY

_HOPCOUNT = struct.Struct("<h")
AM_WAVE = 0x23
"""The anycast field's message among static sensors (rules/anycast.rules): ``<int16 hopcount, uint16 epoch,
uint16 owner>``."""
_WAVE = struct.Struct("<hHH")

IDLE, CONVERGING, COLLECTING, MOVING, DETECTING, ESCAPING, DONE = (
    "idle", "converging", "collecting", "moving", "detecting", "escaping", "done")


class RobotNavC(Component):
    uses = {"Boot": Boot, "RadioControl": SplitControl, "AMSend": AMSend, "Receive": Receive,
            "Timer": Timer, "PropTimer": Timer, "SampleTimer": Timer, "Motor": Motor,
            "Detector": HeatSourceDetector, "Thermometer": Read, "WaveReceive": Receive}
    optional = frozenset({"WaveReceive"})

    def __init__(self, mote: Mote, step: float = 10.0, escape_step: float = 10.0, alert: float = 80.0,
                 equation: int = 2, converge_ms: int = 3072, collect_ms: int = 1024, sample_ms: int = 102,
                 window_ms: int = 128, accept: frozenset[int] | None = None, max_steps: int = 500,
                 quiet_ms: int | None = None, dynamic: dict[str, float] | None = None, anycast: bool = False) -> None:
        super().__init__(mote)
        self.anycast = bool(anycast)
        self.step = float(step)
        self.dynamic = dynamic
        """The dynamic step (rules/dynamic-step.rules' parameters: first_step, step_min, step_max, turn_chord,
        step_shrink, step_grow), or None for the fixed ``step``."""
        self._turned = False  # a force was driven before: the robot faces its direction
        self.escape_step = float(escape_step)
        self.alert = float(alert)
        self.equation = int(equation)
        self.converge_ms = int(converge_ms)
        self.collect_ms = int(collect_ms)
        self.quiet_ms = self.collect_ms if quiet_ms is None else int(quiet_ms)
        self._collect_until = 0
        self.sample_ms = int(sample_ms)
        self.window_ms = int(window_ms)
        self.accept = None if accept is None else frozenset(accept)
        self.guide_filter: Callable[[int], bool] | None = None
        """An ablation's oracle (set by the mission, never by firmware logic): drop frames of senders it refuses."""
        self.max_steps = int(max_steps)
        self.hopcount = INFINITY
        self.onmission = False
        self.phase = IDLE
        self.guides: list[tuple[int, int, float]] = []
        self.force: tuple[float, float] | None = None
        self.last_force: tuple[float, float] | None = None
        self.steps = 0
        self.out_of_field = 0
        self._sends_left = 0
        self._busy = False
        self._msg = Message(mote.sim.data_length)
        self._rng = mote.rng("app")

    # -- boot ----------------------------------------------------------------------------------------------
    def Boot_booted(self) -> None:
        self._set_hopcount(INFINITY)
        self.mote.set_state("onmission", False)
        self.RadioControl.start()

    def RadioControl_startDone(self, error: Status) -> None:
        if error != SUCCESS:
            self.RadioControl.start()
        elif self.anycast:  # anycast-robot.rules' Wake: query the neighbours once
            self._sends_left = 2
            self.PropTimer.startOneShot(self._backoff())

    def RadioControl_stopDone(self, error: Status) -> None:
        pass

    def _set_hopcount(self, value: int, parent: int | None = None) -> None:
        self.hopcount = value
        self.mote.set_state("hopcount", value, parent)

    # -- CollectGuide, StartMission, MissionDone -----------------------------------------------------------
    def Receive_receive(self, msg: Message, payload: memoryview, length: int) -> Message:
        if self.phase == DONE or length < 2:
            return msg
        if self.phase == COLLECTING and self.quiet_ms < self.collect_ms:  # a frame heard: the quiet gap restarts
            self.Timer.startOneShot(max(0, min(self.quiet_ms, self._collect_until - self.Timer.getNow())))
        if self.accept is not None and msg.src not in self.accept:
            return msg
        if self.guide_filter is not None and not self.guide_filter(msg.src):
            return msg
        (h,) = _HOPCOUNT.unpack_from(payload)
        if h < 0:
            self.mote.reject(f"hopcount from {msg.src}: {h} is negative")
            return msg
        if h == INFINITY:
            return msg
        updated = False
        if h <= self.hopcount - 2:
            self._set_hopcount(h + 1, msg.src)
            updated = True
        if msg.aoa is not None:
            self.guides.append((msg.src, h, float(msg.aoa)))
        if updated:
            if self.onmission and self.hopcount == 1:
                self._mission_done()
            elif not self.onmission:
                self._start_mission()
        return msg

    def WaveReceive_receive(self, msg: Message, payload: memoryview, length: int) -> Message:
        """anycast-robot.rules' HearWave: before the mission, the nearest owner's count from the sensors' wave."""
        if self.phase == DONE or self.onmission or length < _WAVE.size:
            return msg
        if self.accept is not None and msg.src not in self.accept:
            return msg
        if self.guide_filter is not None and not self.guide_filter(msg.src):
            return msg
        h, _, _ = _WAVE.unpack_from(payload)
        if h < 0:
            self.mote.reject(f"wave from {msg.src}: hopcount {h} is negative")
            return msg
        if h <= self.hopcount - 2:
            self._set_hopcount(h + 1, msg.src)
            self._start_mission()
        return msg

    def _start_mission(self) -> None:
        self.onmission = True
        self.mote.set_state("onmission", True)
        self.mote.dbg("robot", f"StartMission hopcount={self.hopcount}")
        self.phase = CONVERGING
        self.SampleTimer.startPeriodic(self.sample_ms)
        self.Timer.startOneShot(self.converge_ms)

    def _mission_done(self) -> None:
        self.onmission = False
        self.mote.set_state("onmission", False)
        self.mote.dbg("robot", f"MissionDone after {self.steps} steps")
        self.phase = DONE
        self.Motor.stop()
        self.Timer.stop()
        self.SampleTimer.stop()
        self.guides.clear()
        self._set_hopcount(INFINITY)

    # -- MoveAStep ------------------------------------------------------------------------------------------
    def Timer_fired(self) -> None:
        if self.phase not in (CONVERGING, COLLECTING) or not self.onmission:
            return
        robot = self.mote.tags.get("robot")
        guides = dedupe(self.guides)
        if robot is not None:
            robot.report_guides(self.hopcount, guides)
        force = gradient_force(guides, self.hopcount, self.step, self.equation) if guides else None
        kind = "gradient"
        if force is None:
            self.out_of_field += 1
            if self.last_force is None:
                self._request_guides()
                return
            force, kind = self._inertia(self.last_force), "inertia"
        if self.steps >= self.max_steps:
            self.mote.dbg("robot", "giving up: max_steps reached")
            self.phase = DONE
            return
        if kind == "gradient" and self.dynamic is not None:
            force = self._adapt(force)
        self.force = force
        self.last_force = force
        self.phase = MOVING
        self.steps += 1
        self._motor_kind(kind)
        if self.Motor.move(force[0], force[1]) != SUCCESS:
            self._request_guides()

    def _adapt(self, force: tuple[float, float], drive: bool = True) -> tuple[float, float]:
        """The dynamic step (rules/dynamic-step.rules): the robot faces the previous force's direction, so the turn
        of the new estimate is its bearing; beyond the threshold the step shrinks, within it it grows (bounded).
        ``drive`` False (an Escape step): the step is updated, the force kept."""
        d = self.dynamic
        assert d is not None
        norm = math.hypot(*force)
        if self._turned:
            if math.hypot(force[0] / norm - 1.0, force[1] / norm) > d["turn_chord"]:
                self.step = max(d["step_min"], self.step * d["step_shrink"])
            else:
                self.step = min(d["step_max"], self.step * d["step_grow"])
        self._turned = True
        return (force[0] / norm * self.step, force[1] / norm * self.step) if drive else force

    def _inertia(self, force: tuple[float, float]) -> tuple[float, float]:
        # the previous force was in the robot frame of the previous step, whose heading is the force's own
        # direction: in the current frame (heading = that direction) it points straight ahead
        return (math.hypot(*force), 0.0)

    def _motor_kind(self, kind: str) -> None:
        motor = self.Motor.move.__self__ if hasattr(self.Motor.move, "__self__") else None
        if isinstance(motor, MotorC):
            motor.kind = kind

    def Motor_moveDone(self, error: Status) -> None:
        # our own stops (Escape, MissionDone) change the phase first; any other end of a step, including a stop
        # from outside (a script moving the robot by hand), is the end of the step
        if self.phase in (MOVING, ESCAPING):
            self._request_guides()

    def _request_guides(self) -> None:
        if not self.onmission:
            return
        self.guides.clear()
        self._set_hopcount(INFINITY)
        self.phase = COLLECTING
        self._sends_left = 2
        self.PropTimer.startOneShot(self._backoff())
        self._collect_until = self.Timer.getNow() + self.collect_ms
        self.Timer.startOneShot(min(self.quiet_ms, self.collect_ms))

    # -- Propagate (imported from the static sensors) -------------------------------------------------------
    def _backoff(self) -> int:
        half = self.window_ms // 2
        return half + int(self._rng.integers(0, max(1, half)))

    def PropTimer_fired(self) -> None:
        if self._sends_left <= 0:
            return
        if not self._busy:
            _HOPCOUNT.pack_into(self.AMSend.getPayload(self._msg, 2), 0, self.hopcount)
            if self.AMSend.send(AM_BROADCAST_ADDR, self._msg, 2) == SUCCESS:
                self._busy = True
                self._sends_left -= 1
        if self._sends_left > 0:
            self.PropTimer.startOneShot(self._backoff())

    def AMSend_sendDone(self, msg: Message, error: Status) -> None:
        self._busy = False

    # -- Escape (Table IV) ------------------------------------------------------------------------------------
    def SampleTimer_fired(self) -> None:
        if self.onmission and self.phase not in (DETECTING, ESCAPING):
            self.Thermometer.read()

    def Thermometer_readDone(self, error: Status, value: float) -> None:
        if error != SUCCESS or not self.onmission or self.phase in (DETECTING, ESCAPING, DONE):
            return
        if value > self.alert:
            self.mote.dbg("robot", f"Escape at {value:.0f} C")
            self.Timer.stop()
            self.phase = DETECTING
            self.Motor.stop()
            self.Detector.read()

    def Detector_readDone(self, error: Status, direction: tuple[float, float]) -> None:
        if self.phase != DETECTING:
            return
        ex, ey = direction
        norm = math.hypot(ex, ey)
        if error != SUCCESS or norm < 1e-9:
            self._request_guides()
            return
        self.force = (ex / norm * self.escape_step, ey / norm * self.escape_step)
        if self.dynamic is not None:
            self._adapt(self.force, drive=False)
        self.phase = ESCAPING
        self._motor_kind("escape")
        if self.Motor.move(*self.force) != SUCCESS:
            self._request_guides()


class RobotReferenceAppC(Configuration):
    """The hand-written robot: ``RobotReferenceAppC(step=10, escape_step=10, alert=80, equation=2, ...)``."""

    def wire(self, w: Wiring) -> None:
        app = w.new(RobotNavC, **self.params)
        w.connect(app.Boot, w.singleton(MainC).Boot)
        w.connect(app.RadioControl, w.singleton(ActiveMessageC).SplitControl)
        w.connect(app.AMSend, w.new(AMSenderC, AM_HOPCOUNT).AMSend)
        w.connect(app.Receive, w.new(AMReceiverC, AM_HOPCOUNT).Receive)
        w.connect(app.Timer, w.new(TimerMilliC).Timer)
        w.connect(app.PropTimer, w.new(TimerMilliC).Timer)
        w.connect(app.SampleTimer, w.new(TimerMilliC).Timer)
        w.connect(app.Motor, w.new(MotorC).Motor)
        w.connect(app.Detector, w.new(HeatSourceDetectorC).Detector)
        w.connect(app.Thermometer, w.new(SensorC, "temperature").Read)
        if self.params.get("anycast"):
            w.connect(app.WaveReceive, w.new(AMReceiverC, AM_WAVE).Receive)
