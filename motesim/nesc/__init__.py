"""nesC-like component model: interfaces, modules, configurations and explicit wiring, with TinyOS status codes."""

from motesim.nesc.component import Component, ComponentMote, Configuration, Interface, Module, Port, Wiring, WiringError
from motesim.nesc.status import (
    EALREADY,
    EBUSY,
    ECANCEL,
    EINVAL,
    ENOACK,
    EOFF,
    ESIZE,
    FAIL,
    SUCCESS,
    Status,
)

__all__ = [
    "EALREADY", "EBUSY", "ECANCEL", "EINVAL", "ENOACK", "EOFF", "ESIZE", "FAIL", "SUCCESS",
    "Component", "ComponentMote", "Configuration", "Interface", "Module", "Port", "Status", "Wiring", "WiringError",
]
