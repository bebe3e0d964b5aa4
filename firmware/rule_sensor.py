"""The static sensor's rule firmware: Table I (wavefront.rules) plus, by default, Table II (pull.rules).

    RuleSensorAppC(load_program(paper_rules("wavefront", "pull")))   # or RuleSensorAppC.paper(pull=False)

Behaviourally the same as :class:`motesim.firmware.wavefront.FloodAppC` (same AM type 0x21, int16 payload, INFINITY 0x7FFF,
same backoff draws from the mote's ``app`` stream).
"""

from __future__ import annotations

from typing import Any, Mapping

from motesim.lang import Program, load_program, paper_rules
from motesim.lang.wiring import wire_program
from motesim.nesc import Configuration, Wiring


def sensor_program(pull: bool = True, overrides: Mapping[str, Any] | None = None) -> Program:
    """The paper's static-sensor program: wavefront.rules (+ pull.rules)."""
    names = ("wavefront", "pull") if pull else ("wavefront",)
    return load_program(paper_rules(*names), overrides)


class RuleSensorAppC(Configuration):
    """``RuleSensorAppC(program)``: run a compiled rule program on a static sensor."""

    def __init__(self, program: Program, **params: Any) -> None:
        super().__init__(program=program, **params)
        self.program = program

    @classmethod
    def paper(cls, pull: bool = True, overrides: Mapping[str, Any] | None = None) -> "RuleSensorAppC":
        return cls(sensor_program(pull, overrides))

    def wire(self, w: Wiring) -> None:
        wire_program(w, self.program)
