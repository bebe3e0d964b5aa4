"""``net.tinyos.message``: ``TOSMsg`` (build one for ``comm.sendRadioMessage`` / ``comm.sendUARTMessage``)."""

from typing import Any

from tossim_compat.tython_events import TOSMsg, TythonNotSupported


class MoteIF:
    """TinyOS's serial-forwarder interface: not available (motesim has no serial forwarder on a TCP port)."""

    def __init__(self, *args: Any) -> None:
        raise TythonNotSupported("net.tinyos.message.MoteIF", "motesim has no serial forwarder; a script sees what "
                                 "motes send to their UART as UARTMsgSentEvents and sends to one with "
                                 "comm.sendUARTMessage")


BaseTOSMsg = TOSMsg

__all__ = ["BaseTOSMsg", "MoteIF", "TOSMsg"]
