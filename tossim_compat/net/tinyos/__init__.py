"""``net.tinyos``: see :mod:`tossim_compat.net`."""
