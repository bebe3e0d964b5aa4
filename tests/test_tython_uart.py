"""The motes' serial port (TinyOS 1.x's UART under GenericComm/UARTComm) as firmware, rule programs and Tython
scripts see it, and ADCDataReadyEvents for every sensor read, the robot's included."""

from __future__ import annotations

import struct
from typing import Any

import pytest

from motesim import Simulation, UnitDiskChannel
from motesim.nesc import EBUSY, SUCCESS, Component, Configuration, Status, Wiring
from motesim.radio.message import Message
from motesim.tos import (
    TOS_UART_ADDR,
    ActiveMessageC,
    AMReceiverC,
    AMSend,
    AMSenderC,
    Boot,
    MainC,
    Receive,
    SplitControl,
    Timer,
    TimerMilliC,
)
from motesim.tos.uart import UART_SEND_DELAY
from tossim_compat import TOSMsg, Tython, simtime
from tossim_compat.tython_events import ADCDataReadyEvent, RadioMsgSentEvent, UARTMsgSentEvent

AM_PROBE = 9


class UartProbeM(Component):
    """Sends ``count`` 2-byte messages to ``addr`` at 100 binary ms (back to back), records sendDone and receptions."""

    AMSend: Any
    Timer: Any
    RadioControl: Any

    uses = {"Boot": Boot, "AMSend": AMSend, "Receive": Receive, "Timer": Timer, "RadioControl": SplitControl}

    def __init__(self, mote: Any, addr: int = TOS_UART_ADDR, count: int = 1, radio: bool = False) -> None:
        super().__init__(mote)
        self.addr, self.count, self.radio = addr, count, radio
        self.msg = Message(mote.sim.data_length)
        self.statuses: list[Status] = []
        self.done: list[tuple[int, Status]] = []
        self.got: list[tuple[int, bytes]] = []

    def Boot_booted(self) -> None:
        if self.radio:
            self.RadioControl.start()
        self.Timer.startOneShot(100)

    def RadioControl_startDone(self, error: Status) -> None:
        pass

    def RadioControl_stopDone(self, error: Status) -> None:
        pass

    def Timer_fired(self) -> None:
        for i in range(self.count):
            self.AMSend.getPayload(self.msg, 2)[:] = bytes([self.mote.id, i])
            self.statuses.append(self.AMSend.send(self.addr, self.msg, 2))

    def AMSend_sendDone(self, msg: Message, error: Status) -> None:
        self.done.append((self.mote.kernel.now, error))

    def Receive_receive(self, msg: Message, payload: memoryview, length: int) -> Message:
        self.got.append((self.mote.kernel.now, bytes(payload)))
        return msg


def wire_probe(w: Wiring, sender: Any = AMSenderC, receiver: Any = AMReceiverC, send_type: int = AM_PROBE,
               **params: Any) -> UartProbeM:
    app = w.new(UartProbeM, **params)
    w.connect(app.Boot, w.singleton(MainC).Boot)
    w.connect(app.AMSend, w.new(sender, send_type).AMSend)
    w.connect(app.Receive, w.new(receiver, AM_PROBE).Receive)
    w.connect(app.Timer, w.new(TimerMilliC).Timer)
    w.connect(app.RadioControl, w.singleton(ActiveMessageC).SplitControl)
    return app


class UartProbeAppC(Configuration):
    def wire(self, w: Wiring) -> None:
        wire_probe(w, **self.params)


def probe(t: Tython, mote_id: int) -> UartProbeM:
    assert t.simulation is not None
    wiring = t.simulation.mote(mote_id).wiring
    assert wiring is not None
    return next(c for c in wiring.components if isinstance(c, UartProbeM))


def test_a_send_to_the_uart_address_goes_out_of_the_serial_port_not_the_air():
    """A send to TOS_UART_ADDR is a UARTMsgSentEvent at the send (a TOSMsg with Tython's fields, CRC 1), its
    sendDone(SUCCESS) follows 0.4 ms later from a task, the radio stays silent; a broadcast still goes on the air."""
    t = Tython()
    t.sim.exec(UartProbeAppC(radio=True), 2, "-b=0 -grid=5")
    uart: list[UARTMsgSentEvent] = []
    radio: list[RadioMsgSentEvent] = []
    t.interp.addEventHandler(uart.append, UARTMsgSentEvent)
    t.interp.addEventHandler(radio.append, RadioMsgSentEvent)
    t.comm.waitFor(simtime.onesec)
    assert [e.getMoteID() for e in uart] == [0, 1] and radio == [] and dict(t.packets) == {}
    sent_at = simtime.onesec * 100 // 1024  # 100 binary ms
    for e in uart:
        msg = e.getMessage()
        assert e.getTime() == sent_at
        assert (msg.get_addr(), msg.get_type(), msg.get_length(), msg.get_crc()) == (0x7E, AM_PROBE, 2, 1)
        assert msg.get_data() == [e.getMoteID(), 0] and msg.get_group() == t.simulation.am_group & 0xFF
        assert probe(t, e.getMoteID()).done == [(sent_at * 2500 + UART_SEND_DELAY, SUCCESS)]
    assert UART_SEND_DELAY == 1600 * 2500  # TOSSIM 1.x's UART_SEND_DELAY: 1600 ticks of 4 MHz

    t2 = Tython()
    t2.sim.exec(UartProbeAppC(radio=True, addr=0xFFFF), 2, "-b=0 -grid=5")
    t2.comm.waitFor(simtime.onesec)
    assert sorted(t2.packets) == [0, 1]


def test_uart_works_with_the_radio_off_and_serialises_frames():
    """With the radio never started, UART sends succeed; two senders' frames leave one at a time, 0.4 ms apart, and
    a second send from one sender before its sendDone is EBUSY (one outstanding message per AMSenderC)."""

    class TwoSendersAppC(Configuration):
        def wire(self, w: Wiring) -> None:
            for _ in range(2):
                wire_probe(w, count=2)

    sim = Simulation(seed=3, channel=UnitDiskChannel(10), boot_spread=0.0)
    sim.add_mote(0, 0.0, 0.0, TwoSendersAppC())
    frames: list[Any] = []
    sim.bus.subscribe("uart.tx", frames.append)
    sim.run(1.0)
    probes = [c for c in sim.mote(0).wiring.components if isinstance(c, UartProbeM)]
    assert [p.statuses for p in probes] == [[SUCCESS, EBUSY], [SUCCESS, EBUSY]]
    assert not sim.mote(0).radio.on
    assert [f.time - frames[0].time for f in frames] == [0, UART_SEND_DELAY]
    assert [p.done[0][0] - frames[0].time for p in probes] == [UART_SEND_DELAY, 2 * UART_SEND_DELAY]


def test_send_uart_message_reaches_the_motes_receivers():
    """comm.sendUARTMessage delivers at its time to the mote's receiver for the type (radio off or on), not to
    other motes; a message addressed to another mote, or to a mote that is off, is dropped; bad messages are refused."""
    t = Tython()
    t.sim.exec(UartProbeAppC(count=0), 3, "-b=0 -grid=5")
    at = simtime.onesec // 2
    t.comm.sendUARTMessage(1, at, TOSMsg(type=AM_PROBE, data=[5, 6, 7]))
    t.comm.sendUARTMessage(2, at, TOSMsg(addr=0, type=AM_PROBE, data=[1]))
    t.comm.sendUARTMessage(0, at, TOSMsg(type=AM_PROBE + 1, data=[1]))
    t.motes[0].turnOff()
    t.comm.sendUARTMessage(0, at, TOSMsg(type=AM_PROBE, data=[1]))
    t.comm.waitFor(simtime.onesec)
    assert probe(t, 1).got == [(at * 2500, b"\x05\x06\x07")]
    assert probe(t, 2).got == []
    with pytest.raises(TypeError, match="comm.sendUARTMessage: the message must be a TOSMsg"):
        t.comm.sendUARTMessage(1, 0, b"\x01")
    with pytest.raises(ValueError, match=r"comm.sendUARTMessage: 29 data bytes exceed TOSH_DATA_LENGTH \(28\)"):
        t.comm.sendUARTMessage(1, 0, TOSMsg(data=bytes(29)))


def test_oscilloscope_app_streams_readings_to_the_uart_and_resets_from_it():
    """The Oscilloscope port: ten 8 Hz photo readings per OscopeMsg to the UART (matching the ADC events), and an
    OscopeResetMsg sent to its serial port resets the reading counter."""
    t = Tython()
    t.sim.exec("apps/Oscilloscope/build/pc/main.exe", 1, "-b=0")
    frames: list[UARTMsgSentEvent] = []
    readings: list[int] = []
    t.interp.addEventHandler(frames.append, UARTMsgSentEvent)
    t.interp.addEventHandler(lambda e: readings.append(e.get_data()), ADCDataReadyEvent)
    t.comm.waitFor(simtime.secs(2.5))
    assert len(frames) == 2 and len(readings) == 20
    for i, e in enumerate(frames):
        msg = e.getMessage()
        fields = struct.unpack("<HHH10H", bytes(b & 0xFF for b in msg.get_data()))
        assert msg.get_type() == 10 and fields[:3] == (0, 10 * (i + 1), 1)
        assert list(fields[3:]) == readings[10 * i:10 * (i + 1)]
    t.comm.sendUARTMessage(0, 0, TOSMsg(type=32))
    t.comm.waitFor(simtime.onesec // 1000)
    assert t.motes[0].getInt("OscilloscopeM$readingNumber") == 0


def test_rule_program_sends_to_the_uart_address(rule_mote):
    """A rule program's `send ... to neighbor 126` (TOS_UART_ADDR) goes out of the serial port, not on the air."""
    m = rule_mote("message report <integer level from 0 to 1000> as AM type 0x30.\n"
                  "defrule Report : become an event owner => send 42 report to neighbor 126.\n")
    frames: list[Any] = []
    air: list[Any] = []
    m.sim.bus.subscribe("uart.tx", frames.append)
    m.sim.bus.subscribe("radio.tx", air.append)
    m.boot().owner().run(0.1)
    assert [(f.mote, f.dest, f.am_type, f.payload) for f in frames] == [(m.id, 0x7E, 0x30, (42).to_bytes(2, "little"))]
    assert air == [] and not m.engine.refused


def test_adc_events_carry_tythons_port_numbers():
    """ADCDataReadyEvent has Tython's fields: the mote, the ADC port (1 photo) and the 10-bit reading as an int;
    a set value reads back on its port."""
    t = Tython()
    t.sim.exec("apps/SenseToLeds/build/pc/main.exe", 2, "-b=0")
    events: list[ADCDataReadyEvent] = []
    t.interp.addEventHandler(events.append, ADCDataReadyEvent)
    t.comm.setADCValue(1, 0, 1, 700)
    t.comm.waitFor(simtime.onesec)
    assert len(events) == 4 and {e.get_port() for e in events} == {1} and {e.get_sensor() for e in events} == {"photo"}
    assert all(isinstance(e.get_data(), int) and 0 <= e.get_data() < 1024 for e in events)
    assert [e.get_data() for e in events if e.getMoteID() == 1] == [700, 700]


def test_the_robots_own_sensors_report_adc_events():
    """On the fire-escape mission the robot's thermometer readings (port 2, °C, the world's temperature at the robot)
    and its heat-source detector reading (an (ex, ey) unit vector) are ADCDataReadyEvents of the robot's mote."""
    t = Tython()
    t.sim.exec("fire-escape", None, "-seed=4")  # a seed whose robot passes close to the fire within 110 s
    robot = t.mission.robot
    events: list[ADCDataReadyEvent] = []
    t.interp.addEventHandler(events.append, ADCDataReadyEvent)
    t.sim.run(110)
    mine = [e for e in events if e.getMoteID() == robot.id]
    thermo = [e for e in mine if e.get_sensor() == "temperature"]
    detector = [e for e in mine if e.get_sensor() == "heat_detector"]
    assert len(thermo) > 50 and {e.get_port() for e in thermo} == {2}
    assert all(15 < e.get_data() < 200 for e in thermo)
    assert len(detector) >= 1 and detector[0].get_port() == t.comm.port_of("heat_detector") >= 3
    ex, ey = detector[0].get_data()
    assert abs(ex * ex + ey * ey - 1) < 1e-9


def test_masking_uart_events():
    """comm.setEventMask without UARTMsgSentEvent's bit hides the UART frames from handlers."""
    t = Tython()
    t.sim.exec(UartProbeAppC(), 1, "-b=0")
    seen: list[Any] = []
    t.interp.addEventHandler(seen.append)
    t.comm.setEventMask(0xFFFF & ~UARTMsgSentEvent.AM_TYPE)
    t.comm.waitFor(simtime.onesec)
    assert not any(isinstance(e, UARTMsgSentEvent) for e in seen) and probe(t, 0).done


def test_uart_frames_are_recorded_in_traces(tmp_path):
    """A trace of a run holds the UART's uart.tx and uart.rx records, which read back as the records published."""
    from motesim.tos.uart import UartMsg, uart_of
    from motesim.trace import Recorder, open_trace

    sim = Simulation(seed=2, channel=UnitDiskChannel(10), boot_spread=0.0)
    sim.add_mote(0, 0.0, 0.0, UartProbeAppC())
    recorder = Recorder(sim, tmp_path / "uart.mcap", argv=["test"])
    sim.run(0.5)
    frame = Message(sim.data_length)
    frame.set_header(dest=0xFFFF, am_type=AM_PROBE, group=sim.am_group)
    frame.payload_length = 1
    assert uart_of(sim.mote(0)).receive(frame.to_frame())
    sim.run(0.1)
    recorder.close(metrics={})
    events = [e for e in open_trace(tmp_path / "uart.mcap").events() if e.topic.startswith("uart.")]
    assert [e.topic for e in events] == ["uart.tx", "uart.rx"]
    assert events[0].record() == UartMsg(976562500, 0, 0x7E, AM_PROBE, sim.am_group, b"\x00\x00")
    assert events[1].record().payload == b"\x00"


def test_adc_port_numbers_stay_consistent_both_ways():
    """A port number given to setADCValue before any reading keeps its meaning: a sensor first seen later gets
    another number, and port_of and port_names agree."""
    t = Tython()
    t.sim.exec("apps/SenseToLeds/build/pc/main.exe", 1, "-b=0")
    t.comm.setADCValue(0, 0, 3, 5)
    assert t.comm.port_names[3] == "adc3" and t.comm.port_of("adc3") == 3
    assert t.comm.port_of("impassable") == 4 and t.comm.port_names[4] == "impassable"
    assert (t.comm.port_of("photo"), t.comm.port_of("temperature")) == (1, 2)


def test_serial_am_components_wire_the_uart_explicitly():
    """SerialAMSenderC sends over the UART whatever the address (EBUSY while one is outstanding, ESIZE when too
    long); SerialAMReceiverC gets every frame of its type from the serial line, even one addressed elsewhere, which
    the GenericComm receivers (AMReceiverC) do not."""
    from motesim.tos import SerialAMReceiverC, SerialAMSenderC
    from motesim.tos.uart import uart_of

    class SerialAppC(Configuration):
        def wire(self, w: Wiring) -> None:
            wire_probe(w, SerialAMSenderC, SerialAMReceiverC, addr=5, count=2)
            wire_probe(w, send_type=AM_PROBE + 1, count=0)

    sim = Simulation(seed=4, channel=UnitDiskChannel(10), boot_spread=0.0)
    sim.add_mote(0, 0.0, 0.0, SerialAppC())
    frames: list[Any] = []
    sim.bus.subscribe("uart.tx", frames.append)
    sim.run(0.5)
    serial, generic = [c for c in sim.mote(0).wiring.components if isinstance(c, UartProbeM)]
    assert serial.statuses == [SUCCESS, EBUSY] and [(f.dest, f.am_type) for f in frames] == [(5, AM_PROBE)]
    assert serial.done == [(frames[0].time + UART_SEND_DELAY, SUCCESS)]
    big = Message(sim.data_length)
    assert serial.AMSend.send(5, big, sim.data_length + 1) == Status.ESIZE
    elsewhere = Message(sim.data_length)
    elsewhere.set_header(dest=9, am_type=AM_PROBE, group=sim.am_group)
    elsewhere.payload_length = 1
    assert uart_of(sim.mote(0)).receive(elsewhere.to_frame())
    assert len(serial.got) == 1 and generic.got == []
