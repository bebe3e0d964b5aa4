"""``net.tinyos.sim.event``: Tython's event classes (see :mod:`tossim_compat.tython_events`)."""

from tossim_compat.tython_events import *  # noqa: F401,F403
from tossim_compat.tython_events import __all__  # noqa: F401
