"""The mobile sensor: a free-flying point carrying a mote, and its devices.

* **AoA**: every frame the robot's radio receives carries ``msg.aoa``, the bearing of the sender in the robot's own
  frame (radians, counter-clockwise from the heading), plus Gaussian error of ``aoa_error`` degrees.
* **Thermometer**: ``SensorC("temperature")`` on the robot reads the world's temperature at the robot.
* **Heat-source detector** (:class:`HeatSourceDetectorC`, interface ``HeatSourceDetector``): ``read()`` ->
  ``readDone(error, (ex, ey))``, the unit vector (robot frame) pointing away from the heat source that contributes
  most where the robot stands, with Gaussian angular error of ``detector_error`` degrees; FAIL when nothing is hot.
* **Motor** (:class:`MotorC`, interface ``Motor``): ``move(dx, dy)`` drives the displacement (feet, robot frame) at
  ``speed`` ft/s in increments of ``increment`` ft, so a step takes simulated time; the robot turns to face the
  direction of the step first (its heading becomes the step's direction). Each increment updates the robot's pose
  (the thermometer, the detector, collisions and ``robot.pose`` follow it); the robot's mote is moved with
  ``sim.move`` (links redrawn, ``mote.moved`` published) every ``link_step`` ft and at the end of every step. A wall stops the motor
  at the contact (``moveDone(FAIL)``); ``stop()`` halts it at once (``moveDone(ECANCEL)``).

Nothing here is readable by firmware except through these interfaces: the robot's firmware never sees coordinates.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Callable

from motesim.events import RobotCollision, RobotEscape, RobotForce, RobotGuides, RobotPose
from motesim.kernel.clock import seconds_to_ticks
from motesim.kernel.core import Priority
from motesim.nesc import EBUSY, ECANCEL, FAIL, SUCCESS, Component, ComponentMote, Status
from motesim.robot.interfaces import HeatSourceDetector, Motor

if TYPE_CHECKING:
    from motesim.mote import Mote
    from motesim.nesc.component import Configuration
    from motesim.simulation import Simulation
    from motesim.world import World


def wrap(angle: float) -> float:
    """Wrap an angle to (-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))


class Robot:
    """A robot carrying mote ``node_id`` in ``sim``, moving in ``world``. Add it before the simulation runs.

    >>> robot.move_to(30, 40)          # by hand (teleport; links redrawn, pose published)
    >>> robot.position, robot.heading
    """

    def __init__(self, sim: "Simulation", world: "World", node_id: int, x: float, y: float,
                 firmware: "Configuration | None" = None, *, heading: float = 0.0, speed: float = 2.0,
                 increment: float = 1.0, aoa_error: float = 5.0, detector_error: float = 15.0,
                 thermometer_error: float = 0.0, link_step: float = 5.0) -> None:
        if not speed > 0:
            raise ValueError(f"robot speed must be positive, got {speed!r}")
        if not increment > 0:
            raise ValueError(f"robot increment must be positive, got {increment!r}")
        if aoa_error < 0 or detector_error < 0 or thermometer_error < 0:
            raise ValueError("robot device errors must be non-negative")
        self.sim = sim
        self.world = world
        self.speed = float(speed)
        self.increment = float(increment)
        self.link_step = float(link_step)
        self._synced = (float(x), float(y))
        self.aoa_error = math.radians(aoa_error)
        self.detector_error = math.radians(detector_error)
        self.thermometer_error = float(thermometer_error)
        self.mote: Mote = sim.add_mote(node_id, x, y, firmware)
        self.id = self.mote.id
        self.mote.tags["robot"] = self
        self._x, self._y = float(x), float(y)
        self.heading = float(heading)
        self.mote.heading = self.heading
        self.mote.radio.aoa_device = self._measure_aoa
        self.mote.sensors["temperature"] = self._read_temperature
        self._aoa_rng = self.mote.rng("aoa")
        self._detector_rng = self.mote.rng("detector")
        self._thermo_rng = self.mote.rng("thermometer")
        bus = sim.bus
        self._pose_topic = bus.topic("robot.pose", RobotPose)
        self._force_topic = bus.topic("robot.force", RobotForce)
        self._escape_topic = bus.topic("robot.escape", RobotEscape)
        self._collision_topic = bus.topic("robot.collision", RobotCollision)
        self._guides_topic = bus.topic("robot.guides", RobotGuides)
        # bookkeeping for metrics (the simulator's view, never the firmware's)
        self.trajectory: list[tuple[int, float, float]] = [(0, self._x, self._y)]
        self.steps: list[dict[str, Any]] = []
        self.collisions: list[tuple[int, float, float, str]] = []
        self.escapes = 0
        self.inside = world.is_impassable(self._x, self._y)
        self.min_clearance = world.clearance(self._x, self._y)
        self.moving = False
        self._move: dict[str, Any] | None = None
        self._detected = False
        self._listeners: list[Callable[["Robot"], None]] = []
        self._step_listeners: list[Callable[["Robot", Status], None]] = []
        self.jumps: set[int] = set()
        """Indices into ``trajectory`` reached by a hand move (``move_to``): not driven, not counted in lengths."""

    # -- pose ----------------------------------------------------------------------------------------------
    @property
    def x(self) -> float:
        return self._x

    @property
    def y(self) -> float:
        return self._y

    @property
    def position(self) -> tuple[float, float]:
        return (self._x, self._y)

    @property
    def hopcount(self) -> Any:
        return self.mote.state.get("hopcount")

    @property
    def temperature(self) -> float:
        return self.world.temperature(self._x, self._y)

    def on_move(self, listener: Callable[["Robot"], None]) -> Callable[[], None]:
        """Call ``listener(robot)`` after every position change; returns an unsubscribe function."""
        self._listeners.append(listener)
        return lambda: self._listeners.remove(listener) if listener in self._listeners else None

    def on_step(self, listener: Callable[["Robot", Status], None]) -> Callable[[], None]:
        """Call ``listener(robot, status)`` when a motor step ends (SUCCESS, FAIL at a wall, ECANCEL)."""
        self._step_listeners.append(listener)
        return lambda: self._step_listeners.remove(listener) if listener in self._step_listeners else None

    def move_to(self, x: float, y: float, heading: float | None = None) -> None:
        """Put the robot at (x, y) feet now, by hand (carried). A step in progress goes on from the new place (the
        firmware notices nothing but the new surroundings). The jump is not part of the driven trajectory
        (:meth:`path_length` skips it)."""
        x, y = float(x), float(y)
        move = self._move
        if move is not None:
            move["x0"] += x - self._x
            move["y0"] += y - self._y
        self.jumps.add(len(self.trajectory))
        self.inside = self.world.is_impassable(x, y)
        self._set_pose(x, y, self.heading if heading is None else float(heading))

    def _set_pose(self, x: float, y: float, heading: float, sync: bool = True) -> None:
        self._x, self._y, self.heading = x, y, wrap(heading)
        if sync or math.hypot(x - self._synced[0], y - self._synced[1]) >= self.link_step - 1e-9:
            self.sim.move(self.id, x, y, self.heading)
            self._synced = (x, y)
        now = self.sim.kernel.now
        self.trajectory.append((now, x, y))
        world = self.world
        inside = world.is_impassable(x, y)
        if inside and not self.inside:
            kind = "heat" if world.temperature(x, y) > world.impassable else "obstacle"
            self._collide(x, y, kind)
        self.inside = inside
        self.min_clearance = min(self.min_clearance, world.clearance(x, y))
        if self._pose_topic.active:
            self._pose_topic.publish(RobotPose(now, self.id, x, y, self.heading, world.temperature(x, y), inside))
        for listener in list(self._listeners):
            listener(self)

    def _collide(self, x: float, y: float, kind: str) -> None:
        now = self.sim.kernel.now
        self.collisions.append((now, x, y, kind))
        if self._collision_topic.active:
            self._collision_topic.publish(RobotCollision(now, self.id, x, y, kind))

    # -- devices -------------------------------------------------------------------------------------------
    def _measure_aoa(self, bearing: float) -> float:
        error = self._aoa_rng.normal(0.0, self.aoa_error) if self.aoa_error > 0 else 0.0
        return wrap(bearing - self.heading + error)

    def _read_temperature(self, mote: "Mote") -> float:
        value = self.world.temperature(self._x, self._y)
        if self.thermometer_error > 0:
            value += float(self._thermo_rng.normal(0.0, self.thermometer_error))
        return value

    def detect(self) -> tuple[float, float] | None:
        """The heat-source detector's reading now: unit vector away from the hottest source, robot frame."""
        away = self.world.hottest_away(self._x, self._y)
        if away is None:
            return None
        angle = math.atan2(away[1], away[0]) - self.heading
        if self.detector_error > 0:
            angle += float(self._detector_rng.normal(0.0, self.detector_error))
        ex, ey = math.cos(angle), math.sin(angle)
        self.escapes += 1
        self._detected = True
        if self._escape_topic.active:
            self._escape_topic.publish(RobotEscape(self.sim.kernel.now, self.id, self.temperature, ex, ey))
        return ex, ey

    def to_global(self, dx: float, dy: float) -> tuple[float, float]:
        c, s = math.cos(self.heading), math.sin(self.heading)
        return c * dx - s * dy, s * dx + c * dy

    def drive(self, dx: float, dy: float, done: Callable[[Status], None], kind: str = "gradient") -> Status:
        """Start driving (dx, dy) feet in the robot frame; ``done(status)`` follows. EBUSY while moving."""
        if self._move is not None:
            return EBUSY
        if not (math.isfinite(dx) and math.isfinite(dy)):
            return FAIL
        if kind == "gradient" and self._detected:
            kind = "escape"
        self._detected = False
        gx, gy = self.to_global(dx, dy)
        length = math.hypot(gx, gy)
        now = self.sim.kernel.now
        if self._force_topic.active:
            self._force_topic.publish(RobotForce(now, self.id, dx, dy, gx, gy, kind))
        self.steps.append({"time": now, "x": self._x, "y": self._y, "gx": gx, "gy": gy, "kind": kind})
        heading = math.atan2(gy, gx) if length > 1e-12 else self.heading
        count = max(1, math.ceil(length / self.increment - 1e-9))
        self._move = {"done": done, "x0": self._x, "y0": self._y, "gx": gx, "gy": gy, "count": count, "i": 0,
                      "heading": heading, "dt": seconds_to_ticks(length / count / self.speed), "event": None}
        self.moving = True
        self.heading = wrap(heading)
        self.mote.heading = self.heading
        self._schedule_increment()
        return SUCCESS

    def _schedule_increment(self) -> None:
        move = self._move
        assert move is not None
        move["event"] = self.mote.schedule(move["dt"], self._increment, priority=Priority.HARDWARE)

    def _increment(self) -> None:
        move = self._move
        if move is None:
            return
        move["i"] += 1
        frac = move["i"] / move["count"]
        tx, ty = move["x0"] + move["gx"] * frac, move["y0"] + move["gy"] * frac
        hit = self.world.first_wall_hit(self._x, self._y, tx, ty) if self.world.walls else None
        if hit is not None:
            back = max(0.0, hit - 0.05 / max(math.hypot(tx - self._x, ty - self._y), 1e-9))
            self._set_pose(self._x + (tx - self._x) * back, self._y + (ty - self._y) * back, move["heading"])
            self._collide(self._x, self._y, "wall")
            self._finish(FAIL)
            return
        self._set_pose(tx, ty, move["heading"], sync=move["i"] >= move["count"])
        if move["i"] >= move["count"]:
            self._finish(SUCCESS)
        else:
            self._schedule_increment()

    def _finish(self, status: Status) -> None:
        move = self._move
        self._move = None
        self.moving = False
        if move is not None:
            self.mote.schedule(0, move["done"], status, priority=Priority.TASK)
        for listener in list(self._step_listeners):
            listener(self, status)

    def stop(self) -> None:
        """Halt the motor now; an outstanding step completes with ECANCEL."""
        move = self._move
        if move is None:
            return
        if move["event"] is not None:
            move["event"].cancel()
        if self._synced != (self._x, self._y):
            self.sim.move(self.id, self._x, self._y, self.heading)
            self._synced = (self._x, self._y)
        self._finish(ECANCEL)

    def report_guides(self, hopcount: int, guides: list[Any]) -> None:
        """Publish the guides a step's gradient was computed from (firmware helper, for traces)."""
        if self._guides_topic.active:
            self._guides_topic.publish(RobotGuides(self.sim.kernel.now, self.id, int(hopcount),
                                                   [[int(n), int(h), float(a)] for n, h, a in guides]))

    # -- metrics helpers -----------------------------------------------------------------------------------
    def path_length(self, since: int = 0, until: int | None = None) -> float:
        """Length (ft) of the trajectory between two kernel times."""
        total = 0.0
        previous = None
        for i, (t, x, y) in enumerate(self.trajectory):
            if t < since or (until is not None and t > until):
                continue
            if previous is not None and i not in self.jumps:
                total += math.hypot(x - previous[0], y - previous[1])
            previous = (x, y)
        return total

    def __repr__(self) -> str:
        state = "moving" if self.moving else "still"
        return (f"Robot({self.id}, x={self._x:.1f}, y={self._y:.1f}, heading={math.degrees(self.heading):.0f}°, "
                f"hopcount={self.hopcount}, {state}, {self.temperature:.0f} °C)")


def robot_of(mote: ComponentMote) -> Robot:
    robot = mote.tags.get("robot")
    if robot is None:
        raise RuntimeError(f"mote {mote.id} carries no robot: MotorC and HeatSourceDetectorC need a Robot")
    return robot


class MotorC(Component):
    """Provides ``Motor`` on a robot's mote (see the module docstring)."""

    provides = {"Motor": Motor}

    def __init__(self, mote: "Mote", label: str | None = None) -> None:
        super().__init__(mote, label)
        self.kind = "gradient"

    def Motor_move(self, dx: float, dy: float, kind: str | None = None) -> Status:
        return robot_of(self.mote).drive(float(dx), float(dy), self.Motor.moveDone, kind or self.kind)

    def Motor_stop(self) -> Status:
        robot_of(self.mote).stop()
        return SUCCESS


class HeatSourceDetectorC(Component):
    """Provides ``HeatSourceDetector`` on a robot's mote; ``latency`` ticks between read and readDone."""

    provides = {"Detector": HeatSourceDetector}

    def __init__(self, mote: "Mote", latency: int = 0) -> None:
        super().__init__(mote, "HeatSourceDetectorC")
        self.latency = latency
        self._busy = False

    def Detector_read(self) -> Status:
        if self._busy:
            return EBUSY
        self._busy = True
        self.mote.schedule(self.latency, self._done, priority=Priority.TASK)
        return SUCCESS

    def _done(self) -> None:
        self._busy = False
        reading = robot_of(self.mote).detect()
        if reading is None:
            self.Detector.readDone(FAIL, (0.0, 0.0))
        else:
            self.Detector.readDone(SUCCESS, reading)

