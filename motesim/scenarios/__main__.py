"""``python -m motesim.scenarios --doc``: print the parameter reference of docs/scenarios.md (``--write FILE``:
replace it in that file)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from motesim.scenarios.schema import DOC_BEGIN, DOC_END, reference


def replace_reference(text: str) -> str:
    """``text`` (docs/scenarios.md) with its generated parameter reference brought up to date."""
    start, end = text.index(DOC_BEGIN), text.index(DOC_END) + len(DOC_END)
    return text[:start] + reference() + text[end:]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m motesim.scenarios", description=__doc__)
    parser.add_argument("--doc", action="store_true", help="print the parameter reference (Markdown)")
    parser.add_argument("--write", type=Path, metavar="FILE", help="update the reference in FILE in place")
    args = parser.parse_args(argv)
    if args.write is not None:
        try:
            text = args.write.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            parser.error(f"--write {args.write}: cannot read it ({exc.__class__.__name__}: {exc})")
        if DOC_BEGIN not in text or DOC_END not in text:
            parser.error(f"--write {args.write}: it has no generated reference to replace (the markers "
                         f"{DOC_BEGIN!r} and {DOC_END!r} are docs/scenarios.md's)")
        args.write.write_text(replace_reference(text), encoding="utf-8")
    elif args.doc:
        print(reference())
    else:
        parser.print_help()
    return 0


if __name__ == "__main__":
    sys.exit(main())
