"""Allow ``python -m gaitkeeper``."""

from gaitkeeper.cli import entry

entry()
