"""compiler: the gaitkeeper spec language, its checks, and its back ends.

Layers (each a module with one job): parsing (:mod:`compiler.frontend.parser`, Lark) -> AST ->
semantics (:mod:`compiler.frontend`: types, the GR(1) fragment, section rules, maps, beliefs,
defines, imports, quantifiers) -> the ``.structuredslugs`` model (:mod:`compiler.structured`,
also a reader of SLUGS's format) -> lowering to ``.slugsin`` (:mod:`compiler.lowering`) and the
symbol table (:mod:`compiler.symbols`); grid maps (:mod:`compiler.maps`) and the belief
abstraction of the paper's Sec. IV-E (:mod:`compiler.belief`); located diagnostics
(:mod:`compiler.diagnostics`). ``gaitkeeper compile`` is :mod:`compiler.cli`.

Knows nothing of ``synthesis``, ``sim`` or ``psp``: strategy automata live in ``synthesis``.
"""

from compiler.api import CompiledSpec, compile_spec  # noqa: E402  (contract C3)

__all__ = ["CompiledSpec", "compile_spec"]
