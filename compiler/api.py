"""The compiler's Python entry point (contract C3): ``compile_spec(path) -> CompiledSpec``.

``.ltl`` files go through the frontend (:mod:`compiler.frontend`), ``.structuredslugs`` (and
SLUGS's misspelt ``.structureslugs``) through the backend's reader
(:func:`compiler.structured.parse_structuredslugs`); both then lower with
:func:`compiler.lowering.lower`. Errors raise :class:`compiler.diagnostics.SpecError` carrying
every diagnostic and the source texts (for carets).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from compiler.diagnostics import Diagnostic, SpecError

STRUCTURED_SUFFIXES = (".structuredslugs", ".structureslugs")


@dataclass
class CompiledSpec:
    """A compiled spec: ``structured`` (StructuredSpec); ``slugsin_text`` and ``symbols`` (the
    C3 symbol table) are computed by the lowering on first use and then kept."""

    structured: object
    path: str = ""
    #: every map block of a .ltl spec, by name (compiler.maps.GridMap; regions included)
    maps: dict = field(default_factory=dict)
    #: every belief declaration, by name: (compiler.belief.BeliefModel, BeliefEmission); the
    #: emission's ``belief`` and ``robot`` attributes name the belief and robot variables
    beliefs: dict = field(default_factory=dict)
    #: warnings about the spec (``Diagnostic`` with severity "warning"), e.g. a clause that is always false
    warnings: list = field(default_factory=list)
    #: source texts by displayed path (to show warnings with their line and caret)
    sources: dict = field(default_factory=dict)
    _lowered: tuple[str, dict] | None = field(default=None, repr=False)

    def _lower(self) -> tuple[str, dict]:
        if self._lowered is None:
            from compiler.lowering import lower

            self._lowered = lower(self.structured)
        return self._lowered

    @property
    def slugsin_text(self) -> str:
        return self._lower()[0]

    @property
    def symbols(self) -> dict:
        return self._lower()[1]

    def structuredslugs_text(self) -> str:
        """The spec as SLUGS structuredslugs text (the backend's deterministic renderer)."""
        from compiler.structured import render_structuredslugs

        return render_structuredslugs(self.structured)


def read_structured(path: str | Path, display: str | None = None):
    """Parse a ``.structuredslugs`` file into a StructuredSpec (SpecError on bad input)."""
    from compiler.structured import parse_structuredslugs

    display = display or str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else "not UTF-8 text"
        raise SpecError([Diagnostic(display, 1, 1, f"cannot read the spec: {reason}")]) from None
    try:
        return parse_structuredslugs(text, display)
    except SpecError as exc:
        raise SpecError(exc.diagnostics, {**exc.sources, display: text}) from None


def compile_spec(path: str | Path, display: str | None = None, *, lower_now: bool = True) -> CompiledSpec:
    """Compile the ``.ltl`` or ``.structuredslugs`` spec at ``path``.

    ``display`` is the path shown in messages (default ``str(path)``). With ``lower_now`` the
    lowering runs immediately, so lowering errors surface here as SpecError."""
    display = display or str(path)
    maps: dict = {}
    beliefs: dict = {}
    warnings: list = []
    if str(path).endswith(STRUCTURED_SUFFIXES):
        structured = read_structured(path, display)
        sources = {}
        from compiler.ranges import out_of_range_constants  # x = 9 for x: 0...5 (SLUGS: FALSE, silently)

        warnings = out_of_range_constants(structured)
    else:
        from compiler.frontend.checker import check_file

        checker, structured = check_file(path, display)
        sources = checker.sources
        maps = {m.name: m.grid for m in checker.maps if m.grid is not None}
        beliefs = dict(checker.beliefs)
        warnings = sorted(set(checker.warnings))
    compiled = CompiledSpec(structured, display, maps, beliefs, warnings, dict(sources))
    if lower_now:
        try:
            compiled._lower()
        except SpecError as exc:
            raise SpecError(exc.diagnostics, {**sources, **exc.sources}) from None
    return compiled
