"""Tython's objects with Tython's meaning: usable before any simulation, TOSSIM time, events and messages, timers,
pause/resume/waitFor, handler exceptions, and the TinyViz-only calls refused by name."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from motesim import Simulation, UnitDiskChannel, grid
from tossim_compat.tython_events import ADCDataReadyEvent
from tossim_compat import (
    AttributeEvent,
    DebugMsgEvent,
    InterruptEvent,
    LedEvent,
    RadioMsgSentEvent,
    TOSMsg,
    Tython,
    TythonError,
    TythonNotSupported,
    simcore,
    simtime,
)
from tossim_compat.simutil import CallAt, CallIn, Periodic


def session(firmware="apps/CntToRfm/build/pc/main.exe", n=4, args="-b=0 -grid=10") -> Tython:
    t = Tython()
    t.sim.exec(firmware, n, args)
    return t


def test_simcore_objects_exist_before_any_simulation():
    """Importing simcore gives real objects at once; using them before sim.exec says what to do."""
    import tossim_compat.simcore as sc

    assert sc.sim is not None and sc.motes is not None and sc.comm is not None and sc.packets is not None
    fresh = Tython()
    assert "no simulation loaded" in repr(fresh.sim) and len(fresh.motes) == 0
    with pytest.raises(TythonError, match=r"call sim.exec\(firmware, nummotes\) first"):
        fresh.motes[0]
    with pytest.raises(TythonError, match="comm.waitFor: no simulation is loaded"):
        fresh.comm.waitFor(simtime.onesec)


def test_time_is_tossim_4mhz_and_simtime_converts():
    """getTossimTime counts 4 MHz ticks; simtime's constants and functions are Tython's."""
    assert (simtime.onesec, simtime.onemin, simtime.onehr) == (4_000_000, 240_000_000, 14_400_000_000)
    assert simtime.secs(2) == 8_000_000 and simtime.mins(1) == simtime.onemin and simtime.hrs(1) == simtime.onehr
    t = session()
    t.comm.waitFor(simtime.secs(1.5))
    assert t.sim.getTossimTime() == 6_000_000 and t.simulation.now == pytest.approx(1.5)


def test_exec_forms_and_their_errors(tmp_path):
    """sim.exec takes module:Class, rule files, a scenario or a ported TinyOS app; bad forms name the problem."""
    t = Tython()
    t.sim.exec("motesim.firmware.tinyos2:BlinkAppC", 3, "-b=0")
    assert len(t.motes) == 3 and t.motes[0].isOn()
    t.sim.stop(), t.sim.reset()
    t.sim.exec("rules/wavefront.rules rules/pull.rules", 5, "-grid=10")
    assert type(t.simulation.mote(0).firmware).__name__ == "RuleSensorAppC"
    t.sim.stop(), t.sim.reset()
    t.sim.exec("rect-grid", 0, "-seed=4 robot.step=12")
    assert t.mission is not None and t.mission.seed == 4 and t.mission.scenario["robot.step"] == 12
    t.sim.stop(), t.sim.reset()
    with pytest.raises(TythonError, match=r"no motesim port of the TinyOS application 'Surge' \(ported: Blink, "):
        t.sim.exec("apps/Surge/build/pc/main.exe", 3)
    with pytest.raises(TythonError, match="unknown option '-q=1'"):
        t.sim.exec("apps/Blink/build/pc/main.exe", 3, "-q=1")
    with pytest.raises(TythonError, match="say how many motes"):
        t.sim.exec("apps/Blink/build/pc/main.exe")
    with pytest.raises(TythonError, match="rule file nowhere.rules does not exist"):
        t.sim.exec("nowhere.rules", 2)
    with pytest.raises(TythonError, match="neither a firmware nor a loadable scenario"):
        t.sim.exec("no-such-thing", 2)
    t.sim.exec("apps/Blink/build/pc/main.exe", 2)
    with pytest.raises(TythonError, match="Process already running"):
        t.sim.exec("apps/Blink/build/pc/main.exe", 2)


def test_turn_off_before_the_first_run_is_kept():
    """A mote turned off before the first run never boots and never sends; turnOn later boots it."""
    t = session()
    t.motes[2].turnOff()
    assert not t.motes[2].isOn()
    t.comm.waitFor(2 * simtime.onesec)
    assert not t.motes[2].isBooted() and len(t.packets[2]) == 0 and len(t.packets[1]) > 0
    t.motes[2].turnOn()
    t.comm.waitFor(simtime.onesec)
    assert t.motes[2].isBooted() and len(t.packets[2]) > 0


def test_turn_off_after_start_but_before_boot_is_kept():
    """With a boot spread, a mote turned off after the simulation started but before its boot stays off."""
    t = session(args="-b=5 -grid=10")
    t.comm.waitFor(simtime.onesec // 100)
    late = [m for m in t.motes if not m.isBooted()]
    assert late
    late[0].turnOff()
    t.comm.waitFor(6 * simtime.onesec)
    assert not late[0].isBooted() and not late[0].isOn()


def test_new_sim_object_takes_tython_arguments():
    """newSimObject(size, x, y) and newSimObject() (random place); (3, 50) is a TypeError naming the forms."""
    t = session()
    obj = t.sim.newSimObject(3, 50, 40)
    assert (obj.getXCoord(), obj.getYCoord(), obj.size) == (50.0, 40.0, 3)
    anywhere = t.sim.newSimObject()
    assert 0 <= anywhere.getXCoord() <= 100 and 0 <= anywhere.getYCoord() <= 100
    with pytest.raises(TypeError, match=r"takes \(\) or \(size, x, y\)"):
        t.sim.newSimObject(3, 50)
    obj.move(1, 2)
    assert obj.getCoord() == "(51.0, 42.0)" and obj.getDistance(51, 45) == pytest.approx(3.0)
    assert obj.getDistance(t.motes[0]) == pytest.approx(t.motes[0].getDistance(obj))


def test_a_handler_without_class_gets_every_event_including_timer_interrupts():
    """addEventHandler(fn) without a class sees debug lines, LEDs, packets and simutil's interrupts."""
    t = session("apps/CntToLedsAndRfm/build/pc/main.exe", 2)
    seen = set()
    t.interp.addEventHandler(lambda ev: seen.add(type(ev).__name__))
    CallIn(simtime.onesec // 2, lambda: None, tython=t)
    t.comm.waitFor(simtime.onesec)
    assert {"InterruptEvent", "LedEvent", "RadioMsgSentEvent", "AttributeEvent"} <= seen


def test_radio_sent_event_carries_a_tosmsg_at_send_completion():
    """RadioMsgSentEvent.getMessage() is a TOSMsg (type, addr, data); its time is when the send completed."""
    t = session(n=2)
    events = []
    t.interp.addEventHandler(lambda ev: events.append((ev, t.sim.getTossimTime())), RadioMsgSentEvent)
    t.comm.waitFor(simtime.onesec)
    ev, delivered_at = events[0]
    msg = ev.getMessage()
    assert isinstance(msg, TOSMsg) and msg.get_type() == 4 and msg.get_addr() == 0xFFFF
    assert msg.get_data()[2:4] == [ev.getMoteID(), 0] and msg.get_length() == 4
    assert ev.getTime() == delivered_at and t.packets[ev.getMoteID()][0].getTime() == ev.getTime()
    with pytest.raises(TypeError, match="immutable"):
        t.packets[0] = []


def test_periodic_fires_at_once_and_callin_passes_its_argument_and_cancels():
    """Periodic's first call is immediate (call_immediate=0: one interval later); CallIn(delay, fn, arg) calls
    fn(arg); cancel() calls a pending CallIn off."""
    t = session()
    now, later, got = [], [], []
    p = Periodic(simtime.onesec, lambda ev: now.append(ev.getTime()), tython=t)
    Periodic(simtime.onesec, lambda ev: later.append(ev.getTime()), None, 0, tython=t)
    CallIn(simtime.onesec, got.append, "hello", tython=t)
    cancelled = CallIn(simtime.onesec, got.append, "never", tython=t)
    cancelled.cancel()
    CallAt(2 * simtime.onesec + 1, p.stop, tython=t)
    t.comm.waitFor(3 * simtime.onesec)
    assert now == [0, simtime.onesec, 2 * simtime.onesec]
    assert later == [simtime.onesec, 2 * simtime.onesec, 3 * simtime.onesec]
    assert got == ["hello"] and p.is_stopped()


def test_pause_resume_nest_and_waiting_while_paused_is_an_error():
    """Two pauses need two resumes; a handler's pause ends waitFor early; waiting while paused says why."""
    t = session()
    t.sim.pause(), t.sim.pause()
    t.sim.resume()
    assert t.sim.isPaused()
    with pytest.raises(TythonError, match="the simulation is paused"):
        t.comm.waitFor(simtime.onesec)
    t.sim.resume()
    CallIn(simtime.onesec, t.sim.pause, tython=t)
    t.comm.waitFor(10 * simtime.onesec)
    assert t.sim.isPaused() and t.sim.getTossimTime() == simtime.onesec


def test_running_with_nothing_to_do_does_not_move_the_clock():
    """sim.run() on a network with nothing scheduled returns at once ('idle') without advancing time."""
    sim = Simulation(seed=1, channel=UnitDiskChannel(15))
    t = Tython(sim)
    assert t.sim.run() == "idle" and t.sim.getTossimTime() == 0


def test_a_handler_exception_pauses_cleanly_and_the_run_resumes_identically():
    """An exception in a handler surfaces from waitFor with its own traceback and a note; the simulation is paused,
    and resuming gives the same packets as a run where the handler did not fail."""
    def packets_after(fail: bool) -> list[tuple[int, int]]:
        t = session()
        calls = []

        def handler(ev):
            calls.append(ev.getTime())
            if fail and len(calls) == 3:
                raise ZeroDivisionError("boom in handler")
        t.interp.addEventHandler(handler, RadioMsgSentEvent)
        try:
            t.comm.waitFor(4 * simtime.onesec)
        except ZeroDivisionError as exc:
            assert fail
            assert "paused at t = " in exc.__notes__[0] and "handler (test_tython_api.py" in exc.__notes__[0]
            assert t.sim.isPaused() and t.sim.getTossimTime() < 4 * simtime.onesec
            t.sim.resume()
            t.comm.waitUntil(4 * simtime.onesec)
        return [(e.getMoteID(), e.getTime()) for m in t.packets.keys() for e in t.packets[m]]
    assert packets_after(True) == packets_after(False)


def test_motes_index_slice_and_print():
    """motes[-1] is the last mote, slices give lists, print(motes) lists booted/not booted motes, ∞ hop counts."""
    t = Tython()
    t.sim.exec("motesim.firmware.wavefront:FloodAppC", 3, "-b=0 -grid=10")
    assert t.motes[-1].getID() == 2 and [m.getID() for m in t.motes[0:2]] == [0, 1]
    assert "Mote 0: [power=on, not booted]" in repr(t.motes)
    t.comm.waitFor(simtime.onesec // 10)
    assert "Mote 2: [power=on, booted] [pos=0,10] hopcount=∞" in repr(t.motes)
    with pytest.raises(IndexError, match=r"no such mote \(ids 0..2\)"):
        t.motes[7]


def test_mote_variables_and_resolve_request():
    """getInt/getShort/getByte read a component's variable (Component$name) or a state variable; resolveVariable
    and requestVariable read the same bytes."""
    t = session()
    t.comm.waitFor(2 * simtime.onesec)
    count = t.motes[0].getInt("Counter$state")
    assert count == 8 and t.motes[0].getShort("Counter$state") == 8 and t.motes[0].getByte("Counter$state") == 8
    assert t.motes[0].getInt("counter") == 8
    e = t.comm.resolveVariable(0, "Counter$state")
    assert t.comm.requestVariable(e.get_addr(), 2).getShort_value(0) == 8
    with pytest.raises(KeyError, match=r"mote 0 has no component 'TimerM' \(components: "):
        t.motes[0].getInt("TimerM$queue_head")


def test_send_radio_message_reaches_the_firmware():
    """comm.sendRadioMessage delivers a TOSMsg as if heard over the radio: RfmToLeds shows its value."""
    t = session("apps/RfmToLeds/build/pc/main.exe", 1)
    t.comm.waitFor(simtime.onesec // 10)
    msg = TOSMsg(type=4, data=[5, 0, 9, 0])
    t.comm.sendRadioMessage(0, t.sim.getTossimTime() + simtime.onesec // 10, msg)
    leds = []
    t.interp.addEventHandler(lambda ev: leds.append(ev.shortString()), LedEvent)
    t.comm.waitFor(simtime.onesec)
    assert leds == ["RY"] and t.motes[0].getInt("RfmToIntM$last") == 5


def test_event_mask_and_dbg_modes_filter_events():
    """setEventMask keeps only the classes whose AM_TYPE bit is set; setDBG keeps only the chosen DBG modes."""
    t = session("motesim.firmware.tinyos2:BlinkAppC", 1)
    kinds = []
    t.interp.addEventHandler(lambda ev: kinds.append(type(ev)))
    t.comm.setEventMask(LedEvent.AM_TYPE)
    t.comm.waitFor(simtime.onesec)
    assert set(kinds) - {AttributeEvent} == {LedEvent}  # SimDriver's own events are never masked
    kinds.clear()
    t.comm.setEventMask(~0)
    t.comm.setDBG(t.comm.DBG_BOOT)
    t.comm.waitFor(simtime.onesec)
    assert DebugMsgEvent not in kinds and InterruptEvent in kinds


def test_radio_knobs_with_and_without_auto_publish():
    """setLossRate acts at once by default; with auto-publish off it waits for publishModel; setScalingFactor
    shrinks a disc model's range."""
    sim = Simulation(seed=5, channel=UnitDiskChannel(15))
    for node_id, x, y in grid(3, 3, 10):
        sim.add_mote(node_id, x, y)
    t = Tython(sim)
    t.radio.setLossRate(0, 1, 1.0)
    assert t.radio.getLossRate(0, 1) == 1.0 and sim.channel.link_ber(0, 1) == 0.5
    t.radio.setAutoPublish(False)
    t.radio.setLossRate(0, 3, 1.0)
    assert sim.channel.link_ber(0, 3) == 0.0
    t.radio.publishModel()
    assert sim.channel.link_ber(0, 3) == 0.5
    t.radio.setAutoPublish(True)
    assert t.radio.getLossRate(0, 4) == 0.0  # 14.1 ft: inside the 15 ft disc
    t.radio.setAutoPublish(False)
    t.radio.setScalingFactor(1.5)  # 10 ft, once published
    assert t.radio.getLossRate(0, 4) == 0.0
    t.radio.publishModel()
    assert t.radio.getLossRate(0, 4) == 1.0 and t.radio.getLossRate(0, 1) == 0.0
    assert t.radio.packetLossToBitError(1.0) == 0.5 and 0 < t.radio.packetLossToBitError(0.5, "empirical") < 0.5
    assert t.radio.distanceToPacketLoss(5.0, "disc10") == 0.0 and t.radio.distanceToPacketLoss(50.0, "empirical") > 0.9


def test_tinyviz_only_calls_raise_naming_the_call():
    """Plug-ins, GUI selection, sensor models and MIG packet types raise TythonNotSupported by name."""
    t = session(n=1)
    for call, fn in (("sim.loadPlugin('RadioModelPlugin')", lambda: t.sim.loadPlugin("RadioModelPlugin")),
                     ("sensor.addModel", lambda: t.sensor.addModel("m", None)),
                     ("packets.addPacketType", lambda: t.packets.addPacketType(None)),
                     ("setSelected()", lambda: t.motes[0].setSelected())):
        with pytest.raises(TythonNotSupported, match="^" + call.replace("(", r"\(").replace(")", r"\)") +
                           " is not supported in motesim"):
            fn()


def test_dump_dbg_writes_each_line(tmp_path):
    """sim.dumpDBG writes every dbg message to a new file, refusing an existing one."""
    t = session("motesim.firmware.tinyos2:BlinkAppC", 1)
    path = tmp_path / "dbg.txt"
    t.sim.dumpDBG(str(path))
    t.comm.waitFor(simtime.onesec)
    t.sim.stopDBGDump()
    lines = path.read_text().splitlines()
    assert lines[:2] == ["Timer 0 fired @ 0:0:0.244140625.", "LEDS: Led0 on."]
    assert sum(line.startswith("Timer 0 fired @ ") for line in lines) == 4
    with pytest.raises(FileExistsError, match="already exists"):
        t.sim.dumpDBG(str(path))


def test_mission_run_returns_at_the_missions_end():
    """In a scenario, sim.run() with no argument returns when the robot arrives, not after an hour."""
    t = Tython()
    t.sim.exec("fire-building")
    assert t.sim.run() == "mission"
    assert t.mission.arrived and t.simulation.now < t.mission.scenario["run.max_time"]


def test_moving_motes_and_attribute_events():
    """motes[i].move/moveTo/setCoord move the mote (links follow) and send an AttributeEvent for its location."""
    t = session()
    moves = []
    t.interp.addEventHandler(lambda ev: moves.append((ev.getOwner().getID(), ev.getValue())), AttributeEvent)
    t.motes[1].moveTo(50, 50)
    t.motes[1].move(1, -1)
    t.motes[1].setCoord(5, 5)
    assert moves[-3:] == [(1, (50.0, 50.0)), (1, (51.0, 49.0)), (1, (5.0, 5.0))]
    assert t.motes[1].getDistance(0) == pytest.approx(5 * 2 ** 0.5)


def test_plain_python_script_runs_on_after_it_ends(tmp_path):
    """A script run with plain python that loads its own network with sim.exec and ends after sim.resume():
    the simulation runs on to its limit, as Tython's would (its timers fire after the last line)."""
    script = tmp_path / "plain.py"
    script.write_text(textwrap.dedent("""
        from tossim_compat.simcore import *
        from tossim_compat.simutil import CallIn
        from tossim_compat import simtime
        sim.exec("apps/Blink/build/pc/main.exe", 2, "-b=0 -t=3")
        CallIn(2 * simtime.onesec, lambda: print("two seconds", sim.getTossimTime()))
        sim.resume()
        print("script done", sim.getTossimTime())
    """))
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[:2] == ["script done 0", "two seconds 8000000"]


def test_simcore_bind_attaches_a_simulation_built_with_motesims_api():
    """bind() puts a motesim Simulation under simcore's existing objects (names imported earlier still work)."""
    simcore.bind(Tython())  # a session of this test's own
    from tossim_compat.simcore import motes as early_motes

    sim = Simulation(seed=2, channel=UnitDiskChannel(15))
    for node_id, x, y in grid(2, 2, 10):
        sim.add_mote(node_id, x, y)
    simcore.bind(sim)
    assert len(early_motes) == 4 and early_motes[3].getXCoord() == 15.0


def test_timed_commands_act_at_their_time():
    """turnMoteOff/turnMoteOn and setLinkBitErrorProbability act at the TOSSIM time given, not before."""
    t = session(n=2)
    t.comm.turnMoteOff(1, 2 * simtime.onesec)
    t.comm.turnMoteOn(1, 3 * simtime.onesec)
    t.comm.setLinkBitErrorProbability(0, simtime.onesec, 1, 0.5)
    t.comm.waitFor(simtime.onesec // 2)
    assert t.simulation.channel.link_ber(0, 1) < 0.01 and t.motes[1].isOn()  # 10 ft: a good link
    t.comm.waitFor(2 * simtime.onesec)
    assert t.simulation.channel.link_ber(0, 1) == 0.5 and not t.motes[1].isOn()
    t.comm.waitFor(simtime.onesec)
    assert t.motes[1].isOn()
    off = [e.getTime() for e in t.packets[1] if 2 * simtime.onesec <= e.getTime() < 3 * simtime.onesec]
    assert off == []


def test_sim_rate_paces_the_run_in_real_time():
    """comm.setSimRate(4) makes one simulated second take at least a quarter of a real second."""
    import time

    t = session(n=1)
    t.comm.setSimRate(4.0)
    start = time.monotonic()
    t.comm.waitFor(simtime.onesec)
    assert time.monotonic() - start >= 0.24
    t.comm.setSimRate(0)
    assert t._rate is None


def test_world_size_and_scenario_worlds():
    """getWorldWidth/Height are the scenario world's, or TinyViz's 100 x 100 without a scenario."""
    t = Tython()
    assert (t.sim.getWorldWidth(), t.sim.getWorldHeight()) == (100, 100)
    t.sim.exec("corridors-grid")
    assert (t.sim.getWorldWidth(), t.sim.getWorldHeight()) == (int(t.world.width), int(t.world.height))


def test_tossim_radio_and_adc_model_options():
    """-r=simple: every mote hears every other without loss; -a=random: readings cannot be set (refused)."""
    t = Tython()
    t.sim.exec("apps/SenseToRfm/build/pc/main.exe", 4, "-r=simple -a=random -b=0")
    assert all(t.radio.getLossRate(a, b) == 0.0 for a in range(4) for b in range(4) if a != b)
    with pytest.raises(TythonError, match="random ADC model"):
        t.comm.setADCValue(0, 0, 1, 100)
    readings = []
    t.interp.addEventHandler(lambda ev: readings.append(ev.get_data()), ADCDataReadyEvent)
    t.comm.waitFor(2 * simtime.onesec)
    assert len(readings) == 16 and len(set(readings)) > 8 and all(0 <= r < 1024 for r in readings)


def test_running_until_a_past_time_speaks_seconds():
    """Simulation.run(until=...) before now names both times in seconds (not ticks against seconds)."""
    from motesim.kernel.core import SimulationError

    sim = Simulation(seed=1, channel=UnitDiskChannel(15))
    sim.run(2.0)
    with pytest.raises(SimulationError, match=r"^Cannot run until 1.0 s: now is already 2.000000 s$"):
        sim.run(until=1.0)


def test_rf_option_runs_on_the_nss_links(tmp_path):
    """-rf=FILE puts TOSSIM's lossy model on the file's links: listed pairs have their BER's loss, others none."""
    from motesim.radio.lossychannel import mica_prr

    path = tmp_path / "three.nss"
    path.write_text("0:0:0.0 \n0:1:0.0 \n1:0:0.015772 \n1:2:0.5 \n2:9:0.0 \n")
    t = Tython()
    t.sim.exec("apps/CntToRfm/build/pc/main.exe", 3, f"-rf={path} -b=0")
    assert t.radio.getCurModel() == "lossy"
    assert t.radio.getLossRate(0, 1) == 0.0
    assert t.radio.getLossRate(1, 0) == pytest.approx(1 - float(mica_prr(0.015772)))
    assert t.radio.getLossRate(1, 2) == 1.0 and t.radio.getLossRate(2, 0) == 1.0
    assert t.simulation.mote(1).x == 10.0 and t.simulation.mote(1).y == 20.0  # LossyBuilder's grid at 10 ft
    t.comm.waitFor(2 * simtime.onesec)
    assert t.simulation.stats()["ok"] > 0


def test_r_lossy_reads_lossy_nss_in_the_working_directory(tmp_path, monkeypatch):
    """-r=lossy reads ./lossy.nss as TOSSIM 1.x does; without the file it is an error naming it."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(TythonError, match=r"-r=lossy reads lossy.nss in the working directory: lossy.nss: cannot read a .nss topology"):
        Tython().sim.exec("apps/CntToRfm/build/pc/main.exe", 2, "-r=lossy")
    (tmp_path / "lossy.nss").write_text("0:1:0.0 \n1:0:0.5 \n")
    t = Tython()
    t.sim.exec("apps/CntToRfm/build/pc/main.exe", 2, "-r=lossy -b=0")
    assert (t.radio.getLossRate(0, 1), t.radio.getLossRate(1, 0)) == (0.0, 1.0)


def test_rf_option_errors(tmp_path):
    """A malformed -rf file names file, line and column; -rf with another -r model is refused."""
    bad = tmp_path / "bad.nss"
    bad.write_text("0:1:0.1 \n0:1:0.2 \n")
    with pytest.raises(TythonError, match=r"-rf=.*bad.nss: .*bad.nss:2:1: link 0:1 is listed twice"):
        Tython().sim.exec("apps/CntToRfm/build/pc/main.exe", 2, f"-rf={bad}")
    with pytest.raises(TythonError, match="selects the lossy model, but -r=simple"):
        Tython().sim.exec("apps/CntToRfm/build/pc/main.exe", 2, f"-rf={bad} -r=simple")


def test_packets_lists_tos_msgs_not_acks():
    """``packets`` holds one RadioMsgSentEvent per TOS_Msg a mote sent, as TOSSIM 1.x's radio stack posts them
    (MicaHighSpeedRadioM's packetSent task, with sendDone): the acks mica puts on the air are not among them."""
    from motesim.radio.medium import ACK_AM_TYPE

    t = session("apps/CntToLedsAndRfm/build/pc/main.exe", n=4, args="-b=0 -grid=10 -seed=2")
    frames: dict[int, int] = {}
    acks = []

    def on_tx(rec):
        if rec.am_type == ACK_AM_TYPE:
            acks.append(rec.mote)
        else:
            frames[rec.mote] = frames.get(rec.mote, 0) + 1

    t.simulation.bus.subscribe("radio.tx", on_tx)
    t.comm.waitFor(5 * simtime.onesec)
    assert acks and frames  # both on the air
    assert {mote: len(t.packets[mote]) for mote in t.packets} == frames
