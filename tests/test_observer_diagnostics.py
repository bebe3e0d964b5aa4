"""The mission observer's diagnostics: replies to the robot counted by message (however late CSMA sends them), the
fate of frames at the robot's radio split into CSMA races, hidden terminals and loss."""

from __future__ import annotations

from types import SimpleNamespace

from motesim.kernel.clock import seconds_to_ticks
from motesim.mission import Mission
from motesim.scenarios import load

MS = seconds_to_ticks(0.001)


def _observer() -> tuple[object, int]:
    mission = Mission(load("rect-grid"), 1)
    obs = mission.observer
    obs.start_time = 0  # as if the mission had started
    return obs, mission.robot.id


def _tx(mote: int, time: int, seq: int, am_type: int = 0x21) -> SimpleNamespace:
    return SimpleNamespace(mote=mote, time=time, seq=seq, air_time=25 * MS, frame_length=36, am_type=am_type)


def test_replies_are_counted_by_message_not_by_a_time_window() -> None:
    """A sensor that heard the robot's query owes two sends: both count as replies even 3 s later; its third send,
    and a send after its own count changed, are flood traffic; its ack on the air is neither."""
    obs, robot = _observer()
    obs._on_rx_one(SimpleNamespace(src=robot, mote=5, outcome="ok", time=0, seq=1))
    obs._on_tx(_tx(5, 1 * MS, 9, am_type=-1))  # its ack of the query (mica): no message, and owes no less
    for i, t in enumerate((3000, 3100, 3200)):
        obs._on_tx(_tx(5, t * MS, 10 + i))
    assert (obs.nav_messages, obs.messages) == (2, 3)
    obs._on_rx_one(SimpleNamespace(src=robot, mote=6, outcome="ok", time=0, seq=2))
    obs._on_state(SimpleNamespace(name="hopcount", mote=6, value=4, parent=7, time=MS))
    obs._on_tx(_tx(6, 200 * MS, 20))
    assert obs.nav_messages == 2


def test_collisions_at_the_robot_split_into_races_and_hidden_terminals() -> None:
    """A frame overlapped by one started 0.5 ms after it is a CSMA race; overlapped only by one started 10 ms later,
    a hidden terminal; a CRC failure is loss and a frame heard as energy only is out of range."""
    obs, robot = _observer()
    obs._on_tx(_tx(1, 0, 100))
    obs._on_tx(_tx(2, MS // 2, 101))
    obs._on_rx_one(SimpleNamespace(src=1, mote=robot, outcome="collision", time=25 * MS, seq=100))  # at its end
    obs._on_tx(_tx(3, 100 * MS, 102))
    obs._on_tx(_tx(4, 110 * MS, 103))
    obs._on_rx_one(SimpleNamespace(src=3, mote=robot, outcome="collision", time=125 * MS, seq=102))
    obs._on_rx_one(SimpleNamespace(src=1, mote=robot, outcome="crc", time=0, seq=104))
    obs._on_rx_one(SimpleNamespace(src=1, mote=robot, outcome="noise", time=0, seq=105))
    assert obs.robot_rx == {"ok": 0, "race": 1, "hidden": 1, "loss": 1, "weak": 1, "busy": 0}
