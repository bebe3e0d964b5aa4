"""``net.tinyos.sim.event``: Tython's event classes (see :mod:`tossim_compat.events`)."""

from tossim_compat.events import *  # noqa: F401,F403
from tossim_compat.events import __all__  # noqa: F401
