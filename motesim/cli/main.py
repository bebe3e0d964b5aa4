"""Entry point of the ``motesim`` console script."""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import Sequence

from motesim import __version__
from motesim.cli.errors import UsageError

# Each module registers one or more subcommands; add new ones here.
COMMAND_MODULES = (
    "motesim.cli.flood",
    "motesim.cli.run",
    "motesim.cli.shell",
    "motesim.cli.check",
    "motesim.cli.replay",
    "motesim.cli.reproduce",
    "motesim.cli.sweep",
)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse's own errors: keep exit status 2, one paragraph
        self.print_usage(sys.stderr)
        raise UsageError(f"{self.prog}: error: {message}")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="motesim", description="Emulate TinyOS-style mote firmware for hybrid sensor networks.")
    parser.add_argument("--version", action="version", version=f"motesim {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        argv = list(sys.argv[1:] if argv is None else argv)
        args = parser.parse_args(argv)
        args.argv = argv
        if not getattr(args, "handler", None):
            parser.print_help()
            return 2
        result = args.handler(args)
        return int(result or 0)
    except UsageError as exc:
        print(str(exc), file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("motesim: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
