"""How the CLI reports bad input: one paragraph on stderr, exit status 2, never a traceback."""

from __future__ import annotations

from motesim.errors import MotesimError


class UsageError(MotesimError):
    """Bad input from the user (arguments, files). The message is printed as is, and the CLI exits with 2."""
