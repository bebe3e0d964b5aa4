"""The robot's rule firmware: Table III (robot.rules) plus Table IV (escape.rules).

    RuleRobotAppC(robot_program(), motor=MotorC, heat_detector=HeatSourceDetectorC)

The device components provide :class:`motesim.robot.interfaces.Motor` and ``HeatSourceDetector``; the thermometer
is ``SensorC("temperature")`` and the angle of arrival comes with each message (``msg.aoa``). When ``motor`` or
``heat_detector`` is not given, the robot package's ``MotorC`` / ``HeatSourceDetectorC`` are used if it has them.
"""

from __future__ import annotations

from typing import Any, Mapping

from motesim.lang import Program, load_program, paper_rules
from motesim.lang.wiring import wire_program
from motesim.nesc import Configuration, Wiring


def robot_program(escape: bool = True, overrides: Mapping[str, Any] | None = None) -> Program:
    """The paper's robot program: robot.rules (+ escape.rules)."""
    names = ("robot", "escape") if escape else ("robot",)
    return load_program(paper_rules(*names), overrides)


class RuleRobotAppC(Configuration):
    """``RuleRobotAppC(program, motor=..., heat_detector=..., motor_args=(), heat_args=())``."""

    def __init__(self, program: Program, motor: type | None = None, heat_detector: type | None = None,
                 motor_args: tuple[Any, ...] = (), heat_args: tuple[Any, ...] = ()) -> None:
        super().__init__(program=program, motor=motor, heat_detector=heat_detector)
        self.program = program
        self.motor, self.heat_detector = motor, heat_detector
        self.motor_args, self.heat_args = motor_args, heat_args

    def wire(self, w: Wiring) -> None:
        motor, heat = self.motor, self.heat_detector
        if motor is None or heat is None:
            import motesim.robot as robot

            motor = motor or getattr(robot, "MotorC", None)
            heat = heat or getattr(robot, "HeatSourceDetectorC", None)
        wire_program(w, self.program, motor, heat, self.motor_args, self.heat_args)
