"""The energy model: exact per-state times, joules from the platforms' currents, low-power listening."""

from __future__ import annotations

import pytest

from motesim import UnitDiskChannel, grid
from motesim.energy import MICA2, TELOSB, EnergyModelError
from motesim.firmware.wavefront import FloodAppC
from motesim.experiments.flood import build_flood, run_flood
from motesim.kernel.clock import seconds_to_ticks
from motesim.mission import Mission
from motesim.radio.lpl import LowPowerListening, LplError
from motesim.simulation import Simulation

LPL = LowPowerListening.from_ms(100.0, 11.0)


def _disturbed_flood(lpl: LowPowerListening | None) -> Simulation:
    """A 25-mote flood with motes switched off and on again and one mote walking across the grid."""
    sim = build_flood(grid(5, 5, 10.0), FloodAppC, seed=4)
    if lpl is not None:
        sim.medium.set_lpl(lpl)
    sim.enable_energy()
    for i in range(3, 25, 6):
        mote = sim.mote_at_index(i)
        sim.call_at(0.7 + 0.01 * i, mote.turn_off)
        sim.call_at(1.6 + 0.02 * i, mote.turn_on)
    walker = sim.mote_at_index(12).id
    for step in range(20):
        sim.call_at(0.6 + 0.1 * step, sim.move, walker, 20.0 + 1.5 * step, 20.0 + step)
    return sim


@pytest.mark.parametrize("lpl", [None, LPL], ids=["always-on", "lpl"])
def test_radio_states_add_up_to_the_simulated_time_for_every_mote(lpl: LowPowerListening | None) -> None:
    """With power cycles, a moving mote and (or without) low-power listening, every radio's transmitting,
    receiving, listening and off ticks are non-negative and sum exactly to the ticks simulated; the CPU's
    active, idle and off seconds sum to the simulated seconds."""
    sim = _disturbed_flood(lpl)
    result = run_flood(sim, owner=0, limit=6.0)
    assert result.coverage > 0.5 and result.energy_j is not None and result.energy_j > 0
    meter = sim.energy_meter
    assert meter is not None
    for when in (4.0, 6.0):  # mid-run readings change nothing and hold at every instant
        if sim.now < when:
            sim.run(until=when)
        for index in range(len(sim)):
            ticks = meter.radio_ticks(index)
            assert min(ticks) >= 0 and sum(ticks) == sim.kernel.now
        for energy in sim.energy().values():
            assert energy.cpu_active + energy.cpu_idle + energy.cpu_off == pytest.approx(sim.now, abs=1e-9)
            assert energy.cpu_off >= 0 and energy.cpu_idle >= 0


def test_the_robot_and_the_sensors_account_every_tick_of_a_mission() -> None:
    """In a short mission the moving robot's and every static sensor's radio states add up to the mission time."""
    mission = Mission.from_scenario("rect-grid", 2, ["topology.columns=5", "topology.rows=5", "run.max_time=12",
                                                     "phenomenon.x=45", "phenomenon.y=45"])
    mission.run()
    meter = mission.sim.energy_meter
    assert meter is not None
    assert len(mission.robot.trajectory) > 1
    for index in range(len(mission.sim)):
        assert sum(meter.radio_ticks(index)) == mission.sim.kernel.now


def _sampled_states(lpl: LowPowerListening | None) -> tuple[Simulation, list[list[int]]]:
    """A busy 9-mote flood whose radio flags are sampled every 0.1 ms (an independent measurement)."""
    sim = build_flood(grid(3, 3, 10.0), FloodAppC, seed=2, channel=UnitDiskChannel(25.0))
    sim.enable_energy()
    counts = [[0, 0, 0] for _ in range(9)]  # tx, audible while on, on and quiet
    step = seconds_to_ticks(0.0001)
    medium = sim.medium

    def sample() -> None:
        for i in range(9):
            if medium.radio_on[i]:
                counts[i][0 if medium.transmitting[i] else 1 if medium.n_active[i] else 2] += 1
        sim.kernel.schedule(step, sample)

    sim.start()
    sim.kernel.schedule(0, sample)
    return sim, counts


def test_transition_accounting_agrees_with_sampling_the_radio_flags() -> None:
    """Per radio, the accounted transmitting, receiving and listening times agree with a 0.1-ms sampling of the
    medium's flags to within a few samples per state change."""
    sim, counts = _sampled_states(None)
    run_flood(sim, owner=0, limit=3.0)
    meter = sim.energy_meter
    assert meter is not None
    step = 0.0001
    for index in range(9):
        tx, rx, listen, _ = (t / 1e10 for t in meter.radio_ticks(index))
        assert tx > 0 and rx > 0
        assert tx == pytest.approx(counts[index][0] * step, abs=0.004)
        assert rx == pytest.approx(counts[index][1] * step, abs=0.01)
        assert listen == pytest.approx(counts[index][2] * step, abs=0.01)


def test_joules_are_voltage_times_current_times_time() -> None:
    """A lone mica2 mote that only listens for 10 s spends 3 V x (7.03 mA radio + 4.13 mA idle CPU + 0.69 mA
    sensor board) x 10 s on those, and nothing transmitting."""
    sim = build_flood(grid(1, 1, 10.0), FloodAppC, seed=1, boot_spread=0.0)
    sim.enable_energy()
    sim.run(until=10.0)
    energy = sim.energy()[0]
    assert energy.radio_tx == 0 and energy.radio_rx == 0
    assert energy.radio_j == pytest.approx(3.0 * 7.03e-3 * energy.radio_listen)
    assert energy.radio_listen == pytest.approx(10.0 - 0.001, abs=0.002)  # the radio starts 1 ms after boot
    assert energy.sensor_j == pytest.approx(3.0 * 0.69e-3 * 10.0)
    assert energy.cpu_j == pytest.approx(3.0e-3 * (8.93 * energy.cpu_active + 4.13 * energy.cpu_idle))
    assert MICA2.radio_rx == 7.03 and TELOSB.radio_tx == 17.4


def test_low_power_listening_keeps_deliveries_and_cuts_idle_listening() -> None:
    """On a loss-free line of motes every mote still gets its hop count under LPL, while an idle radio listens
    for only about check / interval of its time and sleeps the rest; frames are longer by the preamble."""
    def run(lpl: LowPowerListening | None) -> tuple[Simulation, float]:
        sim = build_flood(grid(4, 1, 10.0), FloodAppC, seed=5, channel=UnitDiskChannel(10.5), profile="cc2420")
        if lpl is not None:
            sim.medium.set_lpl(lpl)
        sim.enable_energy()
        result = run_flood(sim, owner=0, limit=20.0)
        return sim, result.coverage

    always, coverage_always = run(None)
    sampled, coverage_lpl = run(LPL)
    assert coverage_always == coverage_lpl == 1.0
    assert LPL is not None
    for node in range(4):
        a, s = always.energy()[node], sampled.energy()[node]
        assert s.radio_listen == pytest.approx(0.11 * (20.0 - s.radio_rx - s.radio_tx - 0.1), rel=0.1)
        assert s.radio_off > 0.8 * 20.0 and a.radio_off < 0.2
        assert s.radio_tx > a.radio_tx + 0.09  # at least one frame with its 100-ms preamble
        assert s.joules < a.joules


def test_low_power_listening_parameters_are_checked() -> None:
    """A check not shorter than the interval, or a scenario asking for one, is refused with the values named."""
    with pytest.raises(LplError, match="shorter"):
        LowPowerListening(100, 100)
    assert LowPowerListening.from_ms(0.0, 11.0) is None
    from motesim.scenarios import ScenarioError, load
    from motesim.mission.build import build_lpl

    with pytest.raises(ScenarioError, match="radio.lpl_check_ms = 20 must be shorter than radio.lpl_ms = 10"):
        build_lpl(load("rect-grid", ["radio.lpl_ms=10", "radio.lpl_check_ms=20"]))


def test_energy_is_asked_of_a_simulation_that_accounts_it() -> None:
    """energy() without enable_energy(), an unknown platform, and enabling after the start are clear errors."""
    sim = build_flood(grid(2, 1, 10.0), FloodAppC, seed=1, energy=None)
    with pytest.raises(EnergyModelError, match="enable_energy"):
        sim.energy()
    with pytest.raises(EnergyModelError, match="unknown energy platform 'mica3'"):
        sim.enable_energy("mica3")
    sim.run(until=0.1)
    with pytest.raises(Exception, match="before the simulation starts"):
        sim.enable_energy()


def test_motesim_run_shows_energy_in_json_trace_and_heat_map(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    """``motesim run --json`` lists every mote's account, the trace has a ``/mote/<id>/energy`` topic per mote with
    the joules so far, and the heat map is written beside the field figure."""
    import json

    from mcap.reader import make_reader

    from motesim.cli.main import main

    trace = tmp_path / "run.mcap"
    args = ["run", "rect-grid", "--seed", "2", "--json", "--out", str(tmp_path), "--trace", str(trace), "--set",
            "topology.columns=4", "--set", "topology.rows=4", "--set", "phenomenon.x=35", "--set", "phenomenon.y=35",
            "--set", "run.max_time=10"]
    assert main(args) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["energy"]) == {str(i) for i in range(17)}
    assert data["energy_j"] == pytest.approx(sum(e["joules"] for e in data["energy"].values()), abs=1e-5)
    assert list(tmp_path.glob("*-energy.png"))
    last: dict[str, float] = {}
    with trace.open("rb") as stream:
        for _, channel, message in make_reader(stream).iter_messages():
            if channel.topic.startswith("/mote/") and channel.topic.endswith("/energy"):
                last[channel.topic] = json.loads(message.data)["joules"]
    assert len(last) == 17
    assert last["/mote/3/energy"] == pytest.approx(data["energy"]["3"]["joules"], rel=1e-6)


def test_result_rows_carry_every_motes_energy() -> None:
    """A flood row of the experiment runner has the total and every mote's joules, which add up to it; with
    ``energy.platform = "off"`` the row has none and the flood's other measures are the same."""
    from motesim.experiments.runner import run_spec
    from motesim.experiments.spec import RunSpec

    small = ("topology.columns=4", "topology.rows=4", "run.max_time=8")
    row = run_spec(RunSpec("rect-grid", small, 1, "flood"))
    per_mote = dict(item.split("=") for item in row["energy_per_mote"].split())
    assert len(per_mote) == 16
    assert row["energy_j"] == pytest.approx(sum(float(j) for j in per_mote.values()), abs=1e-4)
    off = run_spec(RunSpec("rect-grid", small + ("energy.platform=off",), 1, "flood"))
    assert "energy_j" not in off
    assert {k: v for k, v in row.items() if "energy" not in k and "radio_j" not in k and "listen" not in k} == off
