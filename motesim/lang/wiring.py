"""Wiring a compiled program into a mote's configuration: the rule engine's ports to Boot, Leds, the radio,
AMSenderC/AMReceiverC per message type (with the sender's PacketAcknowledgements and an AMSnooperC where the
program uses them), TimerMilliC (the rules' waits, named timers, retry delays), SensorC, the owner event and the
robot's devices."""

from __future__ import annotations

from typing import Any

from motesim.lang.compiler import compile_program
from motesim.lang.model import Program
from motesim.lang.runtime import RuleEngineC
from motesim.nesc import Component, Wiring, WiringError
from motesim.robot.interfaces import HeatSourceDetector, Motor
from motesim.tos import AMReceiverC, AMSenderC, AMSnooperC, ActiveMessageC, ExternalEventC, LedsC, MainC, SensorC, TimerMilliC


def wire_program(w: Wiring, program: Program, motor: type | None = None, heat_detector: type | None = None,
                 motor_args: tuple[Any, ...] = (), heat_args: tuple[Any, ...] = ()) -> RuleEngineC:
    """Instantiate the rule engine for ``program`` on the mote being wired and connect every port it uses."""
    compiled = compile_program(program)
    engine: RuleEngineC = w.new(compiled.engine_class, compiled)
    uses = compiled.engine_class.uses
    w.connect(engine.Boot, w.singleton(MainC).Boot)
    w.connect(engine.Leds, w.singleton(LedsC).Leds)
    if "RadioControl" in uses:
        w.connect(engine.RadioControl, w.singleton(ActiveMessageC).SplitControl)
    for name, message in program.messages.items():
        sender = w.new(AMSenderC, message.am_type)
        w.connect(getattr(engine, f"Send_{name}"), sender.AMSend)
        if name in compiled.acked:
            w.connect(getattr(engine, f"Acks_{name}"), sender.Acks)
        w.connect(getattr(engine, f"Receive_{name}"), w.new(AMReceiverC, message.am_type).Receive)
        if name in compiled.snooped:
            w.connect(getattr(engine, f"Snoop_{name}"), w.new(AMSnooperC, message.am_type).Receive)
    for port in uses:
        if port.startswith(("Timer_", "SensorTimer_", "NamedTimer_", "RetryTimer_")):
            w.connect(getattr(engine, port), w.new(TimerMilliC).Timer)
    for s in program.sensors:
        w.connect(getattr(engine, f"Sensor_{s}"), w.new(SensorC, s).Read)
    if "Owner" in uses:
        w.connect(engine.Owner, w.new(ExternalEventC, "owner").Notify)
    if "Unowned" in uses:
        w.connect(engine.Unowned, w.new(ExternalEventC, "unowned").Notify)
    if "Motor" in uses:
        if motor is None:
            from motesim.nesc import WiringError

            raise WiringError("this rule program moves the robot: give RuleRobotAppC a motor component class")
        w.connect(engine.Motor, _provided(w.new(motor, *motor_args), Motor))
    if "Heat" in uses:
        if heat_detector is None:
            from motesim.nesc import WiringError

            raise WiringError("this rule program reads the heat-source detector: give RuleRobotAppC a "
                              "heat_detector component class")
        w.connect(engine.Heat, _provided(w.new(heat_detector, *heat_args), HeatSourceDetector))
    return engine


def _provided(component: Component, interface: type) -> Any:
    """The port of ``component`` that provides ``interface`` (whatever the provider named it)."""
    for name, iface in component.provides.items():
        if iface is interface:
            return component.port(name)
    from motesim.nesc import WiringError

    raise WiringError(f"{component.label} provides no {interface.__name__}")
