"""The one exception family of gaitkeeper, and the exit statuses it maps to.

Every error a user can cause derives from :class:`GaitkeeperError`, which knows its exit
status and how it is shown (one ``prog: error: message`` line, or for a located
:class:`compiler.diagnostics.SpecError` every diagnostic with its line and a caret). The
dispatcher (``gaitkeeper/cli.py``) maps the family to exit statuses in one place, so anything
else that escapes a subcommand is truly an internal error.

This module imports nothing; every package may import it (it is the one exception to the
data-flow rule of DEVELOPERS.md).

Exit statuses, the same for every subcommand (README, "Exit statuses"):

====  ==========================================================================
0     success; the spec is realizable
1     a bad spec, automaton or mission (located messages), or a failed run
2     usage errors; unreadable or missing input files
3     unrealizable
4     warnings under ``--strict``
130   interrupted (SIGINT or SIGTERM)
====  ==========================================================================
"""

from __future__ import annotations

EXIT_OK = 0
EXIT_ERROR = 1
EXIT_USAGE = 2
EXIT_UNREALIZABLE = 3
EXIT_WARNINGS = 4
EXIT_INTERRUPTED = 130


class GaitkeeperError(Exception):
    """The root of every error a user can cause or meet; ``exit_status`` says how the
    command ends and :meth:`render` what it prints."""

    exit_status = EXIT_ERROR

    def render(self, prog: str = "gaitkeeper") -> str:
        """The text for stderr: ``prog: error: message``."""
        return f"{prog}: error: {self}"


class UsageError(GaitkeeperError):
    """The command line is wrong: an unknown option, a missing argument, a bad value."""

    exit_status = EXIT_USAGE


class InputFileError(UsageError):
    """An input file named on the command line is missing or unreadable."""

    def __init__(self, path: str, reason: str = "no such file"):
        self.path = str(path)
        self.reason = reason
        super().__init__(f"{self.path}: {reason}")

    def render(self, prog: str = "gaitkeeper") -> str:
        return f"{self.path}: error: {self.reason}"


class AutomatonError(GaitkeeperError):
    """A strategy automaton is malformed (its text, with file and line), inconsistent with
    its spec, or cannot be decoded."""


class BackendError(GaitkeeperError):
    """The synthesizer backend failed: not found, out of memory, timed out, killed."""


class SimulationError(GaitkeeperError):
    """The simulator cannot run the mission: a missing companion, model or capability."""


def require_input(path, what: str = "file") -> None:
    """Raise :class:`InputFileError` unless ``path`` is a readable file."""
    import os

    p = os.fspath(path)
    if not os.path.exists(p):
        raise InputFileError(p, f"no such {what}")
    if os.path.isdir(p):
        raise InputFileError(p, f"is a directory, not a {what}")
    if not os.access(p, os.R_OK):
        raise InputFileError(p, "permission denied")
