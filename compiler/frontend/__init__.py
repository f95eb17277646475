"""The ``.ltl`` frontend (language reference: docs/language.md).

- :mod:`.parser`: Lark LALR over ``compiler/grammar.lark``, syntax errors with resynchronisation;
- :mod:`.checker`: runs the checking parts in order and builds the StructuredSpec. Each part
  is handed the state it reads and writes explicitly (:mod:`.state`: a Reporter of
  diagnostics, a Scope of symbols, an EvalState of the evaluator's bookkeeping):

  - :mod:`.loading` (the spec and its imports -> statements), :mod:`.declarations` (global
    names, types, variables), :mod:`.mapblocks` (map blocks -> GridMap), :mod:`.beliefs`
    (belief declarations -> compiler/belief.py), :mod:`.clauses` (the GR(1) fragment and
    section rules);
  - :mod:`.evaluator` (the compile-time interpreter of expressions), with :mod:`.quantifiers`
    (forall/exists), :mod:`.defines` (constants and macros, memoised calls), :mod:`.builtins`
    (built-ins over cells), :mod:`.terms` (comparisons, arithmetic, next, membership) and
    :mod:`.expansion` (finite-domain expansion);
- :mod:`.formula` (hash-consed formulas and their rendering), :mod:`.types` (types and terms),
  :mod:`.common` (symbols, positions).

:func:`compile_ltl` turns a ``.ltl`` file into a :class:`compiler.structured.StructuredSpec`
(docs/structuredslugs.md) or raises :class:`compiler.diagnostics.SpecError` with every error
found.
"""

from __future__ import annotations

from pathlib import Path


def compile_ltl(path: str | Path, display: str | None = None):
    """Read, check and expand the ``.ltl`` spec at ``path`` (``display`` is the path shown in
    messages, default ``path``); returns its StructuredSpec."""
    from compiler.frontend.checker import check_file

    return check_file(path, display)[1]
