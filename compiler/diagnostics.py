"""Located diagnostics: ``file:line:col: error: message`` with the line and a caret.

Every error the toolchain reports about user input goes through :class:`Diagnostic`
so that all of them look alike (in the manner of Lark's ``get_context``).
"""

from __future__ import annotations

from dataclasses import dataclass

from gaitkeeper.errors import GaitkeeperError


@dataclass(frozen=True, order=True)
class Diagnostic:
    """One problem in one input file.

    ``line`` and ``column`` are 1-based; ``column`` counts characters, tabs as one.
    """

    path: str
    line: int
    column: int
    message: str
    severity: str = "error"

    def headline(self) -> str:
        """The one-line form: ``path:line:col: severity: message``."""
        return f"{self.path}:{self.line}:{self.column}: {self.severity}: {self.message}"

    def render(self, source: str | None = None) -> str:
        """The headline, followed (when ``source`` holds the file's text and the
        line exists) by the offending line and a caret under the column."""
        text = self.headline()
        if source is None:
            return text
        lines = source.splitlines()
        if not 1 <= self.line <= len(lines):
            return text
        shown = lines[self.line - 1].replace("\t", " ")
        caret = " " * (max(self.column, 1) - 1) + "^"
        return f"{text}\n    {shown}\n    {caret}"


class LocatedError(GaitkeeperError):
    """An error in an input file, raised with every diagnostic found in it (never only the
    first); each names ``file:line:col`` and is shown with its line and a caret."""

    def __init__(self, diagnostics: list[Diagnostic], sources: dict[str, str] | None = None):
        self.diagnostics = sorted(diagnostics)
        self.sources = sources or {}
        super().__init__(self.diagnostics[0].headline() if self.diagnostics else "error")

    def render(self, prog: str | None = None) -> str:
        """All diagnostics, each with its line and caret, in file/line order (``prog`` is
        not needed: every line names its file)."""
        return "\n".join(d.render(self.sources.get(d.path)) for d in self.diagnostics)


class SpecError(LocatedError):
    """A bad spec (``.ltl``, ``.structuredslugs`` or ``.slugsin``): located diagnostics."""
