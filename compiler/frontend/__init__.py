"""The ``.ltl`` frontend: parsing (:mod:`.parser`, Lark LALR over ``compiler/grammar.lark``),
semantics and expansion (:mod:`.checker`), formulas (:mod:`.formula`), types (:mod:`.types`).

:func:`compile_ltl` turns a ``.ltl`` file into a :class:`compiler.structured.StructuredSpec`
(contract C3) or raises :class:`compiler.diagnostics.SpecError` with every error found.
"""

from __future__ import annotations

from pathlib import Path


def compile_ltl(path: str | Path, display: str | None = None):
    """Read, check and expand the ``.ltl`` spec at ``path`` (``display`` is the path shown in
    messages, default ``path``); returns its StructuredSpec."""
    from compiler.frontend.checker import check_file

    return check_file(path, display)[1]
