"""TinyOS 2 interfaces and system components (TEP 3 names: public components end in C), and the serial port."""

from motesim.tos.am import ActiveMessageC, AMReceiverC, AMSenderC, AMSnooperC
from motesim.tos.components import ExternalEventC, LedsC, MainC, RandomC, SensorC, TimerMilliC
from motesim.tos.uart import TOS_UART_ADDR, UARTC, SerialAMReceiverC, SerialAMSenderC
from motesim.tos.interfaces import (
    AMPacket,
    AMSend,
    Boot,
    Leds,
    Notify,
    Packet,
    PacketAcknowledgements,
    Random,
    Read,
    Receive,
    SplitControl,
    Timer,
)

__all__ = [
    "AMPacket", "AMReceiverC", "AMSend", "AMSenderC", "AMSnooperC", "ActiveMessageC", "Boot", "ExternalEventC",
    "Leds", "LedsC", "MainC", "Notify", "Packet", "PacketAcknowledgements", "Random", "RandomC", "Read", "Receive",
    "SensorC", "SerialAMReceiverC", "SerialAMSenderC", "SplitControl", "TOS_UART_ADDR", "Timer", "TimerMilliC",
    "UARTC",
]
