"""The TOSSIM module's public names are tossim.i's (plus Throttle and Variable), and nothing else leaks."""

import tossim_compat.TOSSIM as TOSSIM


def test_public_names() -> None:
    """``from tossim_compat.TOSSIM import *`` gives exactly TOSSIM 2's classes."""
    assert sorted(TOSSIM.__all__) == ["MAC", "Mote", "Packet", "Radio", "Throttle", "Tossim", "Variable"]
    namespace: dict[str, object] = {}
    exec("from tossim_compat.TOSSIM import *", namespace)
    assert sorted(k for k in namespace if not k.startswith("__")) == sorted(TOSSIM.__all__)
