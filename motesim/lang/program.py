"""Former home of the model, loader and checker (now :mod:`motesim.lang.model`, :mod:`motesim.lang.loader`,
:mod:`motesim.lang.checker`); kept so that existing imports go on working."""

from motesim.lang.ast import walk_actions as _walk_actions
from motesim.lang.loader import check_file, load_program, paper_rules, rule_file_name_problem, rules_dir
from motesim.lang.model import (
    INFINITY,
    UNIT_SCALE,
    MessageType,
    Program,
    RuleSpec,
    SensorSpec,
    StateVar,
    constant,
    convert_parameter,
    param_value,
    sensor_period,
)

__all__ = ["INFINITY", "UNIT_SCALE", "MessageType", "Program", "RuleSpec", "SensorSpec", "StateVar", "_walk_actions",
           "check_file", "constant", "convert_parameter", "load_program", "paper_rules", "param_value",
           "rule_file_name_problem", "rules_dir", "sensor_period"]
