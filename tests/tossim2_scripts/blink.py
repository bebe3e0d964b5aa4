# The TOSSIM 2 tutorial's first script (run in a directory named Blink); only the import line is changed.
from tossim_compat.TOSSIM import *  # was: from TOSSIM import *
import sys

t = Tossim([])
t.addChannel("BlinkC", sys.stdout)
m = t.getNode(32)
m.bootAtTime(45654)
for i in range(0, 100):
    t.runNextEvent()
