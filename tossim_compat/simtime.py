"""Tython's ``simtime``: TOSSIM 1.x time, in 4 MHz ticks (``onesec`` = 4,000,000), and conversions."""

from tossim_compat.tython_events import TOSSIM_TICKS_PER_SECOND

onesec: int = TOSSIM_TICKS_PER_SECOND
onemillisec: int = onesec // 1000
onemin: int = 60 * onesec
onehr: int = 60 * onemin
onehour: int = onehr
oneday: int = 24 * onehr


def secs(n: float) -> float:
    """``n`` seconds in ticks."""
    return n * onesec


def mins(n: float) -> float:
    """``n`` minutes in ticks."""
    return n * onemin


def hrs(n: float) -> float:
    """``n`` hours in ticks."""
    return n * onehr


def seconds(ticks: float) -> float:
    """(motesim) ticks to seconds."""
    return ticks / onesec


def ticks(seconds_: float) -> int:
    """(motesim) seconds to whole ticks."""
    return int(round(seconds_ * onesec))
