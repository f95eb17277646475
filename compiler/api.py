"""The compiler's Python entry point (docs/structuredslugs.md, *Python use*):
``compile_spec(path) -> CompiledSpec``.

``.ltl`` files go through the frontend (:mod:`compiler.frontend`), ``.structuredslugs`` (and
SLUGS's misspelt ``.structureslugs``) through the backend's reader
(:func:`compiler.structured.parse_structuredslugs`); both then lower with
:func:`compiler.lowering.lower`. Errors raise :class:`compiler.diagnostics.SpecError` carrying
every diagnostic and the source texts (for carets).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from compiler.diagnostics import Diagnostic, SpecError

STRUCTURED_SUFFIXES = (".structuredslugs", ".structureslugs")


@dataclass
class CompiledSpec:
    """A compiled spec: ``structured`` (StructuredSpec); ``slugsin_text`` and ``symbols`` (the
    symbol table) are computed by the lowering on first use and then kept."""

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


#: Specs compiled in this process (the last few), by (absolute path, display path): the texts of
#: the files the compile read and its result.  A ``gaitkeeper sim`` compiles its two specs five
#: times (the mission contract, the automata's hashes, the action game) and a test module often
#: compiles one spec per test.
_COMPILED: dict[tuple[str, str], tuple[dict[str, str] | None, CompiledSpec]] = {}
_COMPILED_KEEP = 16


def _unchanged(files: dict[str, str]) -> bool:
    """Every file of ``files`` (absolute path -> text) still reads as that text."""
    for name, text in files.items():
        try:
            if Path(name).read_text(encoding="utf-8") != text:
                return False
        except (OSError, UnicodeDecodeError):
            return False
    return True


def compile_spec(path: str | Path, display: str | None = None, *, lower_now: bool = True) -> CompiledSpec:
    """Compile the ``.ltl`` or ``.structuredslugs`` spec at ``path``.

    ``display`` is the path shown in messages (default ``str(path)``). With ``lower_now`` the
    lowering runs immediately, so lowering errors surface here as SpecError.

    A compile depends only on the texts of the files it reads (the spec and its imports), so a
    spec compiled before in this process whose files all still read the same is not compiled
    again: the caller gets that same :class:`CompiledSpec` (shared: read it, never change it),
    lowered on first need.  Specs with errors are never remembered; they raise every time."""
    display = display or str(path)
    key = (os.path.abspath(str(path)), display)
    entry = _COMPILED.pop(key, None)
    if entry is None or not _unchanged(entry[0]):
        entry = _compile(path, display)
    if entry[0] is not None:
        _COMPILED[key] = entry  # the most recent last
    while len(_COMPILED) > _COMPILED_KEEP:
        del _COMPILED[next(iter(_COMPILED))]
    compiled = entry[1]
    if lower_now:
        try:
            compiled._lower()
        except SpecError as exc:
            raise SpecError(exc.diagnostics, {**compiled.sources, **exc.sources}) from None
    return compiled


def _compile(path: str | Path, display: str) -> tuple[dict[str, str] | None, CompiledSpec]:
    """Check (not yet lower) the spec at ``path``: the texts of the files read (absolute path ->
    text; None when they are not known) and the :class:`CompiledSpec`."""
    maps: dict = {}
    beliefs: dict = {}
    warnings: list = []
    if str(path).endswith(STRUCTURED_SUFFIXES):
        try:  # the text before the parse: a file changed in between reads as changed next time
            files = {os.path.abspath(str(path)): Path(path).read_text(encoding="utf-8")}
        except (OSError, UnicodeDecodeError):
            files = None  # read_structured says why
        structured = read_structured(path, display)
        sources = {}
        from compiler.ranges import out_of_range_constants  # x = 9 for x: 0...5 (SLUGS: FALSE, silently)

        warnings = out_of_range_constants(structured)
    else:
        from compiler.frontend.checker import check_file

        checker, structured = check_file(path, display)
        sources = checker.sources
        files = dict(checker.files)
        maps = {m.name: m.grid for m in checker.maps if m.grid is not None}
        beliefs = dict(checker.beliefs)
        warnings = sorted(set(checker.warnings))
    return files, CompiledSpec(structured, display, maps, beliefs, warnings, dict(sources))
