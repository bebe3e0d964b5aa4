"""Argument types shared by the subcommands: each refuses a bad value with a message naming it (argparse then
exits with status 2)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Callable


def positive_int(text: str) -> int:
    if len(text) > 30:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {len(text)} characters")
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive finite number, got {text}")
    return value


def seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a time in seconds, got {text!r}") from None
    if not math.isfinite(value) or value < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative time in seconds, got {text}")
    return value


def seed(text: str) -> int:
    if len(text) > 30:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer seed, got {len(text)} characters")
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer seed, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer seed, got {value}")
    return value


def at_most(kind: Callable[[str], int | float], limit: float, what: str) -> Callable[[str], int | float]:
    """``kind`` (one of the types above) refusing values above ``limit``, named by ``what``."""
    def parse(text: str) -> int | float:
        value = kind(text)
        if value > limit:
            raise argparse.ArgumentTypeError(f"at most {limit:g} {what}, got {text[:40]}")
        return value

    parse.__name__ = kind.__name__
    return parse


def check_out_dir(out: Path, command: str) -> None:
    """``--out`` must be a folder or creatable as one: no file on the way (``--out file.txt/sub``); a
    :class:`~motesim.cli.errors.UsageError` naming ``command`` otherwise."""
    from motesim.cli.errors import UsageError

    for folder in (out, *out.parents):
        if folder.exists():
            if not folder.is_dir():
                what = "is a file" if folder == out else f"lies below the file {folder}"
                raise UsageError(f"{command}: --out {out} {what}, not a folder")
            break
