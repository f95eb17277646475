"""The ``.ltl`` frontend (language reference: docs/language.md).

- :mod:`.parser`: Lark LALR over ``compiler/grammar.lark``, syntax errors with resynchronisation;
- :mod:`.checker`: names, types, section rules, the GR(1) fragment, quantifier and macro
  expansion, imports; with its mixins :mod:`.mapblocks` (map blocks -> GridMap),
  :mod:`.builtins` (built-ins over cells), :mod:`.expansion` (finite-domain expansion) and
  :mod:`.beliefs` (belief declarations -> compiler/belief.py);
- :mod:`.formula` (hash-consed formulas and their rendering), :mod:`.types` (types and terms),
  :mod:`.common` (symbols, positions).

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
