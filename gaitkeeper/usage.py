"""What every subcommand's main does the same way: parse its command line, and report an error
of the :mod:`gaitkeeper.errors` family (README, "Exit statuses").

- :class:`UsageParser`: argparse whose usage error prints the usage and one ``prog: error:
  message`` line; :meth:`UsageParser.parse` returns the parsed arguments, or the exit status
  when parsing ends the command (``--help``: 0, a usage error: 2), so a main reads
  ``args = p.parse(argv)`` then ``if isinstance(args, int): return args``.
- :func:`report_error`: print an error of the family and return its exit status. The
  dispatcher (``gaitkeeper/cli.py``) uses it, and so does a main that catches such an error
  itself (to end the same way when called directly, as the tests do).

Imports only :mod:`gaitkeeper.errors` (and the standard library); every package may import it.
"""

from __future__ import annotations

import argparse
import sys
from gaitkeeper.errors import EXIT_USAGE, GaitkeeperError


class UsageParser(argparse.ArgumentParser):
    """argparse for the subcommands: a usage error prints the usage and one
    ``prog: error: message`` line and ends the command with status 2."""

    def error(self, message):
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_USAGE)

    def parse(self, argv: list[str] | None) -> argparse.Namespace | int:
        """The arguments parsed from ``argv``, or the exit status when parsing ended the
        command: 0 after ``--help``, 2 after a usage error (already printed)."""
        try:
            return self.parse_args(argv)
        except SystemExit as exc:
            if isinstance(exc.code, str):       # argparse's exit(status, message) style
                print(exc.code, file=sys.stderr)
                return EXIT_USAGE
            return int(exc.code or 0)


def report_error(exc: GaitkeeperError, prog: str) -> int:
    """Print ``exc`` to stderr as ``exc.render(prog)`` (one ``prog: error:`` line, or located
    diagnostics with carets) and return its exit status."""
    print(exc.render(prog), file=sys.stderr)
    return exc.exit_status

