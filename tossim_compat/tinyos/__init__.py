"""tinyos-main's Python support (``tools/tinyos/python``, installed as the ``tinyos`` package) as far as TOSSIM
driver scripts use it: :mod:`tossim_compat.tinyos.tossim.TossimApp`'s ``NescApp``."""
