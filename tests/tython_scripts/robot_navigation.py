# A robot-navigation script in the style of the paper's (a TOSSIM 1.x network scripted with Tython): the robot mote
# runs the navigation firmware; the script sets the scene, watches the robot and the flood, and stops at arrival.
# Only the sim.exec line names motesim's firmware (a scenario); everything else is Tython as written for TinyViz.

from simcore import *
from simutil import *
import simtime
from net.tinyos.sim.event import *

sim.exec("fire-building", 0, "-seed=1")

robot = motes[len(motes) - 1]          # the robot is the last mote
broken = [44, 45, 46]                  # three sensors that never work
for i in broken:
    motes[i].turnOff()

# a second, smaller fire the robot must keep away from, as a hot SimObject
hazard = sim.newSimObject(3, 60, 20)
hazard.addAttribute("temperature", 350)

trajectory = [(robot.getXCoord(), robot.getYCoord())]
result = {}

def moved(event):
    if event.getAttribute() == "location" and event.getOwner() is robot:
        trajectory.append(event.getValue())

def progress(event):
    hops = robot.getInt("hopcount")
    if "start" not in result and hops != 0x7FFF:
        result["start"] = sim.getTossimTime()
    if hops == 1:
        result["arrived"] = sim.getTossimTime()
        periodic.stop()
        sim.pause()

interp.addEventHandler(moved, AttributeEvent)
periodic = Periodic(simtime.onesec / 4, progress)

sim.resume()
comm.waitFor(simtime.mins(5))

length = 0.0
for (x0, y0), (x1, y1) in zip(trajectory, trajectory[1:]):
    length += ((x1 - x0) ** 2 + (y1 - y0) ** 2) ** 0.5
sent = sum(len(packets[i]) for i in packets.keys() if i != robot.getID())
print("arrived" if "arrived" in result else "lost", "after %.1f s" % ((result.get("arrived", sim.getTossimTime()) - result.get("start", 0)) / simtime.onesec))
print("trajectory %.1f ft in %d moves, %d sensor packets" % (length, len(trajectory) - 1, sent))
print("broken sensors sent", sum(len(packets[i]) for i in broken), "packets")
print(robot)
