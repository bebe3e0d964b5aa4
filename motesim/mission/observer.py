"""Watch a mission on the event bus: when it starts and ends, the sensors' hop counts and parents, who sent what,
and what the robot knew at every step. The observer only listens; :mod:`motesim.mission.metrics` turns what it saw
into numbers.

* The mission starts when the robot's hop count first becomes finite (it heard the flood) and ends when it becomes
  one (it heard the owner directly).
* A static sensor's frame is a **reply to the robot** by message: hearing the robot's query intact activates the
  sensor's Propagate by Pull, which owes two sends (a new query restarts it: two again); a change of the sensor's
  own hop count (Push) makes its Propagate the flood's, owing none. Each frame sent while sends are owed is a reply,
  however long CSMA delayed it; every other static frame is **flood traffic**.
* The rules robot's guides are those its CollectGuide took inside the collection period: the list is emptied when
  the robot resets its count to INFINITY (MoveAStep's "clear the guides list"), not when it drives.
* The frames of static sensors at the robot's radio during the mission, by fate: decoded, lost to a **CSMA race**
  (overlapped by a frame that started less than :data:`RACE_TICKS` (1 ms) from it: both senders found the channel
  idle together), to a **hidden terminal** (overlapped only by frames that started later or earlier than that: the
  other sender did not sense it), to **loss** (bit errors the CRC caught, a missed start symbol), heard as energy
  only (**weak**: a link at bit-error rate 0.5, out of range) or while the robot was **busy** (sending, or off).
* Per step: where the robot stood, the force it drove (global frame), its hop count and the guides it computed it
  from, and whether it was out of the field (no guide heard, or no powered sensor with a link of drawn PRR >= 0.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from motesim.kernel.bus import Columns
from motesim.kernel.clock import seconds_to_ticks
from motesim.mission.build import Built
from motesim.radio.medium import ACK_AM_TYPE
from motesim.robot.robot import Robot

INFINITY = 0x7FFF
GUIDE_RULES = frozenset({"CollectGuide", "CollectTowards"})
"""The rule robot's rules that append a guide: Table III's, and its twin on the counts to a claimed owner
(rules/anycast-assign-robot.rules)."""
RACE_TICKS = seconds_to_ticks(0.001)
"""Frames that start less than this apart collide as a CSMA race: each sender sampled an idle channel."""


@dataclass
class StepRecord:
    """One step as the robot took it: position at its start, global force, kind, hop count and guides."""

    time: int
    x: float
    y: float
    gx: float
    gy: float
    kind: str
    hopcount: int | None = None
    guides: list[tuple[int, int, float]] = field(default_factory=list)
    covered: bool = True
    reliable: tuple[int, ...] = ()
    """Powered static sensors with a finite hop count whose link to the robot has a drawn PRR >= 0.5 here."""


class MissionObserver:
    """Subscribes to one built mission's bus; see the module docstring for what it records."""

    def __init__(self, built: Built, robot: Robot | None = None) -> None:
        self.built = built
        scn = built.scenario
        self.robot = built.robot if robot is None else robot
        """The robot this observer follows (one per robot; frames of every robot are no static traffic)."""
        self.robot_id = self.robot.id
        self._robots = frozenset(r.id for r in built.robots)
        self.owner_reached: int | None = None
        """The mote the robot heard directly when its count became one (its parent then)."""
        self.parents: dict[int, int | None] = {}
        self.hopcounts: dict[int, Any] = {}
        self.start_time: int | None = None
        self.end_time: int | None = None
        self.robot_first_parent: int | None = None
        self.start_xy: tuple[float, float] = self.robot.position
        self.arrived = False
        self.messages = 0          # static frames between mission start and end
        self.bytes = 0
        self.nav_messages = 0      # of those, replies to the robot
        self.nav_bytes = 0
        self.flood_messages = 0    # static frames that are not replies to the robot, whole run until the end
        self.flood_messages_before = 0
        self.steps: list[StepRecord] = []
        self._pending_guides: tuple[int, list[tuple[int, int, float]]] | None = None
        self._owed: dict[int, int] = {}
        self.robot_rx: dict[str, int] = {"ok": 0, "race": 0, "hidden": 0, "loss": 0, "weak": 0, "busy": 0}
        """Static sensors' frames at the robot's radio during the mission, by fate (module docstring)."""
        self._on_air: list[tuple[int, int, int]] = []  # (start, end, seq) of recent frames
        self._max_air = 0
        self._rule_guides: list[tuple[int, int, float]] = []
        self.band: set[int] | None = None
        from motesim.mission.firmware_choice import robot_firmware_name

        item = next((it for r, it in zip(built.robots, scn["anycast.robots"]) if r is self.robot), None)
        self._rule_robot = robot_firmware_name(scn, item) == "rules"
        bus = built.sim.bus
        bus.subscribe("mote.state", self._on_state)
        bus.subscribe("radio.tx", self._on_tx)
        bus.subscribe("radio.rx", self._on_rx_one, many=self._on_rx)
        bus.subscribe("robot.force", self._on_force)
        bus.subscribe("robot.guides", self._on_guides)
        if self._rule_robot:  # the rule firmware's CollectGuide -> robot.guides records
            bus.subscribe("rule.fired", self._on_rule)
        self.on_start: list[Any] = []
        self.on_done: list[Any] = []

    # -- listeners -----------------------------------------------------------------------------------------
    def _on_state(self, rec: Any) -> None:
        if rec.name != "hopcount":
            return
        if rec.mote != self.robot_id:
            if rec.mote in self._robots:
                return
            self.hopcounts[rec.mote] = rec.value
            self._owed[rec.mote] = 0  # its next Propagate is the flood's (Push)
            if rec.parent is not None:
                self.parents[rec.mote] = rec.parent
            return
        if rec.value is None or rec.value == INFINITY:
            self._rule_guides.clear()  # MoveAStep / MissionDone empty the guides list with the reset
            return
        if self.start_time is None:
            self.start_time = rec.time
            self.robot_first_parent = rec.parent
            self.start_xy = self.robot.position
            for callback in self.on_start:
                callback(rec)
        elif rec.value == 1 and not self.arrived:
            self.arrived = True
            self.end_time = rec.time
            self.owner_reached = rec.parent
            for callback in self.on_done:
                callback(rec)

    def _on_rx(self, columns: Columns) -> None:
        src = columns.same.get("src")
        if src not in self._robots:
            if self.start_time is not None and self.end_time is None:
                motes = columns.each["mote"]
                try:
                    at = motes.index(self.robot_id)
                except ValueError:
                    return
                self._robot_heard(columns.same["seq"], columns.each["outcome"][at])
            return
        for mote, outcome in zip(columns.each["mote"], columns.each["outcome"]):
            if outcome == "ok":
                self._owed[mote] = 2  # Pull activates Propagate: two sends

    def _on_rx_one(self, rec: Any) -> None:  # records published one by one (not by the medium today)
        if rec.src in self._robots:
            if rec.outcome == "ok":
                self._owed[rec.mote] = 2
        elif rec.mote == self.robot_id and self.start_time is not None and self.end_time is None:
            self._robot_heard(rec.seq, rec.outcome)

    def _robot_heard(self, seq: int, outcome: str) -> None:
        """Classify one static frame's fate at the robot's radio (module docstring)."""
        match outcome:
            case "ok":
                kind = "ok"
            case "collision":
                mine = next(((s, e) for s, e, q in self._on_air if q == seq), None)
                race = mine is not None and any(q != seq and abs(s - mine[0]) < RACE_TICKS and s < mine[1]
                                                and e > mine[0] for s, e, q in self._on_air)
                kind = "race" if race else "hidden"
            case "transmitting" | "off":
                kind = "busy"
            case "noise":
                kind = "weak"
            case _:
                kind = "loss"
        self.robot_rx[kind] += 1

    def _on_tx(self, rec: Any) -> None:
        if self.start_time is not None and self.end_time is None:
            end = rec.time + rec.air_time
            self._max_air = max(self._max_air, rec.air_time)
            horizon = rec.time - 2 * self._max_air
            air = self._on_air
            if air and air[0][1] < horizon:
                self._on_air = air = [f for f in air if f[1] >= horizon]
            air.append((rec.time, end, rec.seq))
        if rec.mote in self._robots or self.end_time is not None or rec.am_type == ACK_AM_TYPE:
            return  # acks (mica puts them on the air) interfere above, but are no messages and no replies
        owed = self._owed.get(rec.mote, 0)
        reply = owed > 0
        if reply:
            self._owed[rec.mote] = owed - 1
        if self.start_time is not None:
            self.messages += 1
            self.bytes += rec.frame_length
            if reply:
                self.nav_messages += 1
                self.nav_bytes += rec.frame_length
        else:
            self.flood_messages_before += 1
        if not reply:
            self.flood_messages += 1

    def _on_rule(self, rec: Any) -> None:
        if rec.mote == self.robot_id and rec.rule in GUIDE_RULES:
            b = rec.bindings
            if b.get("aoa") is not None:
                self._rule_guides.append((int(b.get("nbr", b.get("sender", -1))), int(b["hopcount"]),
                                          float(b["aoa"])))

    def _on_guides(self, rec: Any) -> None:
        if rec.mote != self.robot_id:
            return
        self._pending_guides = (int(rec.hopcount), [(int(n), int(h), float(a)) for n, h, a in rec.guides])

    def _on_force(self, rec: Any) -> None:
        if rec.mote != self.robot_id:
            return
        robot = self.robot
        if self._rule_robot:
            from motesim.robot.gradient import dedupe

            hop = robot.mote.state.get("hopcount", INFINITY)
            robot.report_guides(hop if isinstance(hop, int) else INFINITY, dedupe(self._rule_guides))
            self._rule_guides.clear()
        hop, guides = self._pending_guides if self._pending_guides is not None else (None, [])
        self._pending_guides = None
        x, y = robot.position
        covered = rec.kind != "inertia" and self.covered()
        self.steps.append(StepRecord(rec.time, x, y, rec.gx, rec.gy, rec.kind, hop, guides, covered,
                                     self.reliable_neighbours()))

    # -- queries -------------------------------------------------------------------------------------------
    def covered(self) -> bool:
        """Some powered static sensor has a link of drawn PRR >= 0.1 to the robot where it stands now."""
        sim = self.built.sim
        if not sim.started:
            return True
        channel = sim.channel
        ri = self.robot.mote.index
        for node_id in self.built.static_ids:
            mote = sim.motes[node_id]
            if mote.on and channel.link_prr(mote.index, ri) >= 0.1:
                return True
        return False

    def reliable_neighbours(self) -> tuple[int, ...]:
        """Powered static sensors with a finite hop count and a link of drawn PRR >= 0.5 to the robot now."""
        sim = self.built.sim
        if not sim.started:
            return ()
        channel = sim.channel
        ri = self.robot.mote.index
        out = []
        for node_id in self.built.static_ids:
            mote = sim.motes[node_id]
            hop = self.hopcounts.get(node_id)
            if mote.on and hop is not None and hop != INFINITY and channel.link_prr(mote.index, ri) >= 0.5:
                out.append(node_id)
        return tuple(out)

    @property
    def owner(self) -> int:
        """The owner this robot's mission is measured against: the one it reached, else the end of the flood tree's
        parent chain from its first parent (an owner: count 0), else the scenario's first owner. A mission with
        one ``[phenomenon]`` and one ``[robot]`` measures against its owner."""
        if len(self.built.owners) == 1:
            return self.built.owner
        if self.owner_reached is not None:
            return self.owner_reached
        node, seen = self.robot_first_parent, set()
        while node is not None and node not in seen:
            if self.hopcounts.get(node) == 0:
                return node
            seen.add(node)
            node = self.parents.get(node)
        return self.built.owner

    def mission_steps(self) -> list[StepRecord]:
        since = self.start_time or 0
        return [s for s in self.steps if s.time >= since and (self.end_time is None or s.time <= self.end_time)]


def heading_change(a: StepRecord, b: StepRecord) -> float:
    """Absolute heading change (radians) from step a to step b."""
    from motesim.robot.robot import wrap

    return abs(wrap(math.atan2(b.gy, b.gx) - math.atan2(a.gy, a.gx)))


__all__ = ["MissionObserver", "StepRecord", "heading_change"]
