"""Firmware images written as nesC-like component configurations (``...AppC``) and modules (``...C``/``...P``).

``tinyos2``: tinyos-main's applications (the one Blink, RadioCountToLeds, BlinkToRadio, TestSimComm);
``tinyos1``: the TinyOS 1.x applications Tython scripts run (CntToLeds ... Oscilloscope) and LinkProbe;
``wavefront``: the paper's Table I distributed wavefront (with Table II's Pull rule as an option), hand-written: the
reference and benchmark baseline for the rule-language version in ``rules/``;
``rule_sensor`` / ``rule_robot``: the rule programs' sensor and robot; ``robot_reference``: the robot by hand.
"""
