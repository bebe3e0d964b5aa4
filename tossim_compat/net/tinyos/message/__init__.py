"""``net.tinyos.message``: ``TOSMsg`` (build one for ``comm.sendRadioMessage``)."""

from typing import Any

from tossim_compat.events import TOSMsg, TythonNotSupported


class MoteIF:
    """TinyOS's serial-forwarder interface: not available (motesim has no serial port to a PC)."""

    def __init__(self, *args: Any) -> None:
        raise TythonNotSupported("net.tinyos.message.MoteIF", "motesim's motes have no UART or serial forwarder")


BaseTOSMsg = TOSMsg

__all__ = ["BaseTOSMsg", "MoteIF", "TOSMsg"]
