"""compiler: the gaitkeeper spec language, its checks, and its back ends.

Layers (each a module with one job): parsing -> AST -> semantics (types, GR(1)
fragment, section rules) -> back ends (.structuredslugs, .slugsin, symbol table),
plus the reader of strategy automata. Knows nothing of ``sim`` or ``psp``.
"""

from compiler.api import CompiledSpec, compile_spec  # noqa: E402  (contract C3)

__all__ = ["CompiledSpec", "compile_spec"]
