"""``NescApp``: the variables and enums of a TOSSIM application, for ``Tossim(app.variables.variables())``.

The TOSSIM tutorial's way of reading component state, with the import lines changed::

    from tossim_compat.tinyos.tossim.TossimApp import *     # instead of: from tinyos.tossim.TossimApp import *
    from tossim_compat.TOSSIM import *                      # instead of: from TOSSIM import *
    n = NescApp()
    t = Tossim(n.variables.variables())
    v = t.getNode(0).getVariable("RadioCountToLedsC.counter")

TOSSIM's ``NescApp`` reads ``app.xml``, the declarations nesC dumps when it builds the application. motesim does
the same when the file is there (a directory where ``make micaz sim`` ran); otherwise it describes the motesim
application that :class:`~tossim_compat.TOSSIM.Tossim` will run (chosen the same way: ``MOTESIM_APP``, else the
current directory's name): every variable a ported component declares in ``nesc_variables`` with its C type, plus
TOSSIM's own ``SimMoteP`` (``startTime``, ``euid``, ``isOn``, ``radioChannel``) and ``SimSchedulerBasicP``
(``m_head``, ``m_tail``) state. ``variables()`` is TOSSIM's flat list ``[name, "simple" | "array", C type, ...]``.

Enums come from ``app.xml`` or, for a motesim application, from its module's upper-case integer constants
(``AM_RADIO_COUNT_MSG``). TOSSIM's ``types`` and ``messages`` (struct layouts for ``TosMsg``) are not provided:
reading them raises an AttributeError saying so.
"""

from __future__ import annotations

import os
import re
import sys
from typing import Any
from xml.dom import minidom
from xml.parsers.expat import ExpatError

__all__ = ["NescApp", "NescEnums", "NescVariables"]

SIM_MOTE_VARIABLES = {"startTime": "long long", "euid": "long long", "isOn": "unsigned char",
                      "radioChannel": "unsigned char"}
SIM_SCHEDULER_VARIABLES = {"m_head": "unsigned char", "m_tail": "unsigned char"}


class NescVariables:
    """The application's component variables: ``variables()`` is the list ``Tossim(...)`` takes."""

    def __init__(self, applicationName: str = "Unknown App", xmlFilename: str | None = None) -> None:
        self.applicationName = applicationName
        self._varNames: list[str] = []
        self._vars: list[str] = []
        if xmlFilename is not None:
            for name, shape, ctype in _xml_variables(xmlFilename):
                self._add(name, shape, ctype)

    def _add(self, name: str, shape: str, ctype: str) -> None:
        self._varNames.append(name)
        self._vars += [name, shape, ctype]

    def variables(self) -> list[str]:
        return list(self._vars)

    def __str__(self) -> str:
        return "\n" + "".join(f"\t{name}\n" for name in self._varNames)


class NescEnums:
    """The application's enum constants as attributes (``app.enums.AM_RADIO_COUNT_MSG``)."""

    def __init__(self, applicationName: str = "Unknown App", xmlFilename: str | None = None) -> None:
        self.applicationName = applicationName
        self._enums: list[str] = []
        if xmlFilename is not None:
            for name, value in _xml_enums(xmlFilename):
                self._set(name, value)

    def _set(self, name: str, value: Any) -> None:
        if name not in self._enums:
            self._enums.append(name)
            setattr(self, name, value)

    def __getitem__(self, key: str) -> Any:
        if key in self._enums:
            return getattr(self, key)
        raise AttributeError(f"No enum {key!r} defined")

    def __getattr__(self, name: str) -> Any:
        raise AttributeError(f"No enum {name!r} defined")

    def __str__(self) -> str:
        return "\n" + "".join(f"\t{k} = {getattr(self, k)}\n" for k in self._enums)


class NescApp:
    """An application's declarations: ``enums`` and ``variables`` (see the module docstring)."""

    def __init__(self, applicationName: str = "Unknown App", xmlFile: str = "app.xml") -> None:
        self.applicationName = applicationName
        self.xmlFile = xmlFile
        if os.path.isfile(xmlFile):
            self.enums = NescEnums(applicationName, xmlFile)
            self.variables = NescVariables(applicationName, xmlFile)
        else:
            self.enums, self.variables = _from_motesim(applicationName)

    def __getattr__(self, name: str) -> Any:
        if name in ("types", "messages"):
            raise AttributeError(f"NescApp.{name}: motesim does not provide TossimApp's {name} (struct layouts "
                                 "for TosMsg); only enums and variables")
        raise AttributeError(name)

    def __str__(self) -> str:
        return (f"{'Enums':>20} : {len(self.enums._enums)}\n"
                f"{'Variables':>20} : {len(self.variables._varNames)}\n")


def _from_motesim(applicationName: str) -> tuple[NescEnums, NescVariables]:
    from tossim_compat.TOSSIM import _choose_app, app_variables

    name, config = _choose_app(None)
    enums = NescEnums(applicationName)
    module = sys.modules[config.__module__]
    for attr, value in vars(module).items():
        if re.fullmatch(r"[A-Z][A-Z0-9_]*", attr) and isinstance(value, int) and not isinstance(value, bool):
            enums._set(attr, value)
    variables = NescVariables(applicationName)
    for var, shape, ctype in app_variables(config):
        variables._add(var, shape, ctype)
    return enums, variables


class NescDumpError(ValueError):
    """An ``app.xml`` that is not a well-formed nesC dump (the message names file, line and column)."""


def _parse(path: str) -> Any:
    try:
        return minidom.parse(path)
    except ExpatError as err:
        raise NescDumpError(f"{path}, line {err.lineno}, column {err.offset + 1}: not a nesC XML dump "
                            f"({err.args[0].split(':')[0]})") from None


def _xml_variables(path: str) -> list[tuple[str, str, str]]:
    """Component variables of a nesC ``-fnesc-dump=variables`` file, as TossimApp's NescVariables reads them
    (variables of C files are skipped, as there)."""
    out = []
    for block in _parse(path).getElementsByTagName("variables"):
        for var in block.getElementsByTagName("variable"):
            component = var.getElementsByTagName("component-ref")
            if not component:
                continue
            name = component[0].getAttribute("qname") + "." + var.getAttribute("name")
            types = var.getElementsByTagName("type-float") or var.getElementsByTagName("type-int")
            ctype = types[0].getAttribute("cname") if types else "unknown"
            shape = "array" if var.getElementsByTagName("type-array") else "simple"
            out.append((str(name), shape, str(ctype)))
    return out


def _xml_enums(path: str) -> list[tuple[str, Any]]:
    out: list[tuple[str, Any]] = []
    for enum in _parse(path).getElementsByTagName("enum"):
        value = enum.getAttribute("value")
        if m := re.fullmatch(r"I:(-?\d+)", value):
            out.append((str(enum.getAttribute("name")), int(m.group(1))))
        elif m := re.fullmatch(r"(0x[0-9a-fA-F]+)", value):
            out.append((str(enum.getAttribute("name")), int(m.group(1), 16)))
        else:
            out.append((str(enum.getAttribute("name")), str(value)))
    return out
