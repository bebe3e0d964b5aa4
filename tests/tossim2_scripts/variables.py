# tinyos-main tos/lib/tossim/examples/variables.py (the TOSSIM tutorial's variables example): the import lines
# changed for motesim, and written in Python 3 (print calls; Python 2's integer "/" as "//"); nothing else.

from tossim_compat.tinyos.tossim.TossimApp import *
from tossim_compat.TOSSIM import *

n = NescApp()
t = Tossim(n.variables.variables())
m = t.getNode(0)

for i in range(0, 1):
  m = t.getNode(i);
  time = ((79 + t.ticksPerSecond() // 100) * i + 1)
  m.bootAtTime(time);
  print("Mote " + str(i) + " set to boot at " + str(time));

for i in range(0, 500):
  t.runNextEvent();

v = m.getVariable("SimMoteP.startTime")
v2 = m.getVariable("SimSchedulerBasicP.m_head");

print("start time: <", v.getData(), ">\nnext task: <", v2.getData(), ">")

for i in range(0, 500):
  t.runNextEvent();

print("start time: <", v.getData(), ">\nnext task: <", v2.getData(), ">")
