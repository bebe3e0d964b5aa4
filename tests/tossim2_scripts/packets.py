# tinyos-main tos/lib/tossim/examples/packets.py in Python 3 (print calls); only the import line is changed.
# It runs in a directory named RadioCountToLeds holding topo.txt and meyer-heavy.txt, as the tutorial's does.
# RadioCountMsg is mig's generated class; a few lines here stand in for it (mig is not part of TOSSIM).
import sys
from tossim_compat.TOSSIM import *  # was: from TOSSIM import *


class RadioCountMsg:
    def __init__(self):
        self.data = bytes(2)

    def set_counter(self, value):
        self.data = value.to_bytes(2, "big")

    def get_amType(self):
        return 6

    def __str__(self):
        return "Message <RadioCountMsg> [counter=0x%x]" % int.from_bytes(self.data, "big")


t = Tossim([])
m = t.mac();
r = t.radio();

t.addChannel("RadioCountToLedsC", sys.stdout);
t.addChannel("LedsC", sys.stdout);

for i in range(0, 2):
  m = t.getNode(i);
  m.bootAtTime((31 + t.ticksPerSecond() // 10) * i + 1);

f = open("topo.txt", "r")
lines = f.readlines()
for line in lines:
  s = line.split()
  if (len(s) > 0):
    if (s[0] == "gain"):
      r.add(int(s[1]), int(s[2]), float(s[3]))

noise = open("meyer-heavy.txt", "r")
lines = noise.readlines()
for line in lines:
  str1 = line.strip()
  if (str1 != ""):
    val = int(str1)
    for i in range(0, 2):
      t.getNode(i).addNoiseTraceReading(val)

for i in range(0, 2):
  t.getNode(i).createNoiseModel()

for i in range(0, 60):
  t.runNextEvent();

msg = RadioCountMsg()
msg.set_counter(7);
pkt = t.newPacket();
pkt.setData(msg.data)
pkt.setType(msg.get_amType())
pkt.setDestination(0)

print("Delivering ", msg, " to 0 at ", str(t.time() + 3));
pkt.deliver(0, t.time() + 3)


for i in range(0, 20):
  t.runNextEvent();
print("counter of 0:", t.getNode(0).getVariable("RadioCountToLedsC.counter").getData())
