"""The environment of a command run on a pseudo-terminal by a test (pexpect)."""

from __future__ import annotations

import os


def terminal_env(**extra: str) -> dict[str, str]:
    """This process's environment without COLUMNS and LINES, plus ``extra``: the child's terminal size is then the
    pseudo-terminal's, whatever a parent (a pytest worker, a CI runner) set, which rich would otherwise obey."""
    return {key: value for key, value in os.environ.items() if key not in ("COLUMNS", "LINES")} | extra
