"""``motesim check FILE...``: parse and check rule files; exit 0 when clean, 1 when problems were found (all of them
are listed), 2 for unusable arguments or unreadable files. Warnings are listed too and leave the status 0."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from motesim.cli.errors import UsageError
from motesim.safeio import InputFileError, read_text


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser("check", help="parse and check rule files",
                                   description="Parse and check rule files (imports included); list every problem.")
    parser.add_argument("files", nargs="+", metavar="FILE", help="rule files (.rules)")
    parser.add_argument("-q", "--quiet", action="store_true", help="print nothing when a file is clean")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from motesim.lang import check_file
    from motesim.lang.loader import rule_file_name_problem

    unreadable = []
    for name in args.files:
        path = Path(name)
        problem = rule_file_name_problem(name)
        if problem is not None:
            unreadable.append(f"{name[:80]!r}: {problem}")
            continue
        if not path.is_file():
            unreadable.append(f"{name}: no such file" if not path.exists() else f"{name}: not a file")
            continue
        try:
            read_text(path, "rule file")
        except InputFileError as exc:
            unreadable.append(f"{name}: cannot read ({str(exc).removeprefix(f'{path}: ')})")
    if unreadable:
        raise UsageError("motesim check: " + "; ".join(unreadable))
    problems = 0
    for name in args.files:
        errors = check_file(name)
        for error in errors:
            print(error.format(), file=sys.stdout)
        found = sum(1 for e in errors if e.kind == "error")
        problems += found
        if not found and not args.quiet:
            print(f"{name}: ok" + (f" ({len(errors)} warning{'s' if len(errors) != 1 else ''})" if errors else ""))
    if problems:
        print(f"{problems} problem{'s' if problems != 1 else ''} found", file=sys.stdout)
        return 1
    return 0
