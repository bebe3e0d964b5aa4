"""Tython's own module names: after :func:`install`, ``import simcore``, ``from simutil import *``,
``import simtime``, ``from net.tinyos.sim.event import *`` (and the tinyos-1.x helper modules ``objmover``,
``motemover``, ``periodic``, ``callat``) import tossim_compat's modules, so Tython scripts need no change."""

from __future__ import annotations

import importlib
import sys

ALIASES = {
    "simcore": "tossim_compat.simcore",
    "simutil": "tossim_compat.simutil",
    "simtime": "tossim_compat.simtime",
    "objmover": "tossim_compat.movers",
    "motemover": "tossim_compat.movers",
    "periodic": "tossim_compat.simutil",
    "callat": "tossim_compat.simutil",
    "net": "tossim_compat.net",
    "net.tinyos": "tossim_compat.net.tinyos",
    "net.tinyos.sim": "tossim_compat.net.tinyos.sim",
    "net.tinyos.sim.event": "tossim_compat.net.tinyos.sim.event",
    "net.tinyos.sim.msg": "tossim_compat.net.tinyos.sim.msg",
    "net.tinyos.message": "tossim_compat.net.tinyos.message",
}


def install() -> list[str]:
    """Make Tython's module names importable; returns the names that were set (a name some other module already
    took is left alone)."""
    done = []
    for alias, target in ALIASES.items():
        if alias in sys.modules and sys.modules[alias] is not importlib.import_module(target):
            continue
        sys.modules[alias] = importlib.import_module(target)
        done.append(alias)
    return done


def uninstall() -> None:
    for alias, target in ALIASES.items():
        if sys.modules.get(alias) is sys.modules.get(target):
            sys.modules.pop(alias, None)
