"""``net.tinyos.sim.msg``: the MIG message classes of TOSSIM's events; the same classes as
``net.tinyos.sim.event`` (their ``AM_TYPE`` bits are what ``comm.setEventMask`` takes)."""

from tossim_compat.tython_events import *  # noqa: F401,F403
from tossim_compat.tython_events import __all__  # noqa: F401
