"""The rescue mission end to end: build a simulation from a scenario, run the flood then the navigation, measure.

    from motesim.mission import Mission
    mission = Mission.from_scenario("fire-building", seed=3, overrides=["robot.step=15"])
    metrics = mission.run()
    print(metrics.l_t, metrics.l_r, metrics.arrived)

The owner (the static sensor nearest the phenomenon) is told ``owner`` at ``run.flood_start``; the mission starts when
the robot first hears the flood (its hop count becomes finite) and ends when its hop count becomes one (it heard the
owner directly), or at ``run.max_time``.

One module per job: :mod:`~motesim.mission.build` (scenario -> simulation, pure),
:mod:`~motesim.mission.firmware_choice` (which firmware the sensors and the robot run),
:mod:`~motesim.mission.observer` (what happened, from the bus), :mod:`~motesim.mission.metrics` (the numbers; every
metric is defined there) and :mod:`~motesim.mission.mission` (the run loop and scripting hooks).
"""

from motesim.mission.build import Built, build, build_channel, build_topology, build_world
from motesim.mission.metrics import Metrics, measure
from motesim.mission.mission import EVENTS, Mission, run_scenario
from motesim.mission.observer import MissionObserver

__all__ = ["EVENTS", "Built", "Metrics", "Mission", "MissionObserver", "build", "build_channel", "build_topology",
           "build_world", "measure", "run_scenario"]
