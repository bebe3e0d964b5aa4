"""The TOSSIM module's public names are tossim.i's (plus Throttle and Variable), and nothing else leaks."""

import tossim_compat.TOSSIM as TOSSIM


def test_public_names() -> None:
    """``from tossim_compat.TOSSIM import *`` gives exactly TOSSIM 2's classes."""
    assert sorted(TOSSIM.__all__) == ["MAC", "Mote", "Packet", "Radio", "Throttle", "Tossim", "Variable"]
    namespace: dict[str, object] = {}
    exec("from tossim_compat.TOSSIM import *", namespace)
    assert sorted(k for k in namespace if not k.startswith("__")) == sorted(TOSSIM.__all__)


def test_tossim_app_public_names() -> None:
    """``from tossim_compat.tinyos.tossim.TossimApp import *`` gives TossimApp's NescApp and its two tables."""
    namespace: dict[str, object] = {}
    exec("from tossim_compat.tinyos.tossim.TossimApp import *", namespace)
    assert sorted(k for k in namespace if not k.startswith("__")) == ["NescApp", "NescEnums", "NescVariables"]


def test_tossim2_packet_interfaces() -> None:
    """TOSSIM's metadata interfaces carry the commands of TossimPacket.nc (plus lqi) and CC2420Packet.nc."""
    from motesim.radio.tossim2.packet import CC2420Packet, TossimPacket

    assert TossimPacket.commands == ("strength", "lqi")
    assert set(CC2420Packet.commands) == {"getPower", "setPower", "getRssi", "getLqi", "getNetwork", "setNetwork"}
