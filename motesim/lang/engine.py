"""Former home of the compiler, run time and wiring (now :mod:`motesim.lang.compiler`, :mod:`motesim.lang.runtime`,
:mod:`motesim.lang.wiring`); kept so that existing imports (``firmware.rule_sensor``, ``firmware.rule_robot``) go on
working."""

from motesim.lang.compiler import CompiledProgram, CompiledRule, compile_program
from motesim.lang.runtime import RuleEngineC
from motesim.lang.wiring import wire_program

__all__ = ["CompiledProgram", "CompiledRule", "RuleEngineC", "compile_program", "wire_program"]
