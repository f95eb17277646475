"""Semantics of ``.ltl``: names, types, section rules, the GR(1) fragment, expansion.

:func:`check_file` reads a spec (and its imports), checks it and returns a
:class:`compiler.structured.StructuredSpec` (the frontend's output, docs/structuredslugs.md),
or raises :class:`SpecError` with every problem found. The language is documented in
``docs/language.md``.

How it works. Statements are collected from every file (imports inlined where they appear,
each file once). Declarations are registered first so that names can be used before their
statement. Each clause is then *evaluated* by a compile-time interpreter over the parse tree:
constants fold, quantifiers and parameterised macros expand, and what is left is a formula
over the declared variables (:mod:`compiler.frontend.formula`). Integer arithmetic that
structuredslugs can express stays symbolic (``x + 1 <= y'``); anything else over variables
(built-ins such as ``adjacent(robot, robot')``, comparisons between differently encoded
cells) is expanded over the finite domains of the variables involved into a decision tree
whose equal branches are merged, so ``adjacent(robot, robot')`` becomes, per current cell,
the compact set of allowed next cells. ``next(e)`` primes every variable of the value of
``e``; a second prime is the "nested next" error.

The GR(1) shape of a clause (paper Sec. IV-C; SLUGS's sections) is read off the top of its
tree: ``initially F``/``F``, ``always F``, ``always eventually F``, with ``forall`` and ``&``
over such clauses splitting into several clauses; every other temporal operator is reported.

The parts, in the order :func:`check_file` runs them, and the explicit state (:mod:`.state`)
each is handed: :mod:`.loading` (statements and sources; a Reporter), :mod:`.declarations`
(global names and variables into a Scope; with :mod:`.mapblocks` for map blocks),
:mod:`.beliefs` (belief variables and their clauses), :mod:`.clauses` (the GR(1) clauses). The
expressions inside are evaluated by :mod:`.evaluator` (Scope, Reporter, EvalState), which uses
:mod:`.quantifiers`, :mod:`.defines`, :mod:`.builtins`, :mod:`.terms` and :mod:`.expansion`.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path

from compiler.diagnostics import Diagnostic, SpecError
from compiler.frontend import formula as fm
from compiler.frontend.beliefs import expand_beliefs
from compiler.frontend.clauses import ClauseChecker
from compiler.frontend.common import ClauseOut, MapInfo
from compiler.frontend.declarations import check_unused, declare_variables, register
from compiler.frontend.defines import CallMemo
from compiler.frontend.evaluator import Evaluator
from compiler.frontend.expansion import MAX_EXPANSION  # noqa: F401  (re-exported)
from compiler.frontend.loading import load
from compiler.frontend.mapblocks import finish_maps, region_value
from compiler.frontend.state import EvalState, Reporter, Scope
from compiler.frontend.types import BOOL, VarInfo

#: Python recursion limit while checking (deeply nested expressions recurse).
RECURSION_LIMIT = 20_000


@dataclass
class Checked:
    """What a check found besides the StructuredSpec: ``sources`` (display path -> text, the
    spec and its imports), ``maps`` (the map blocks), ``beliefs`` (name -> (BeliefModel,
    BeliefEmission)), ``variables`` (declaration order), ``clauses`` (the checked formulas),
    ``warnings`` (always-false clauses), ``files`` (absolute path -> text of every file read)."""

    sources: dict[str, str]
    maps: list[MapInfo]
    beliefs: dict[str, tuple]
    variables: list[VarInfo]
    clauses: list[ClauseOut]
    warnings: list[Diagnostic]
    files: dict[str, str] = field(default_factory=dict)


def check_file(path: str | Path, display: str | None = None):
    """Check ``.ltl`` file ``path`` (and its imports); returns ``(Checked, StructuredSpec)`` or
    raises SpecError with every diagnostic (sources attached for carets)."""
    display = display or str(path)
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, RECURSION_LIMIT))
    try:
        return _check_file(path, display)
    except RecursionError:
        raise SpecError([Diagnostic(display, 1, 1, "the spec nests expressions too deeply to compile "
                                                   f"(more than about {RECURSION_LIMIT // 8} levels)")]) from None
    finally:
        sys.setrecursionlimit(limit)


def _check_file(path, display: str):
    from compiler.structured import Clause, StructuredSpec, Variable

    report = Reporter()
    loaded = load(str(path), display, report)
    if loaded.syntax_failed or report.diags:
        raise SpecError(sorted(set(report.diags)), loaded.sources)
    items = loaded.items
    scope = Scope()
    register(items, scope, report)
    if scope.broken_maps:
        raise SpecError(sorted(set(report.diags)), loaded.sources)
    evaluator = Evaluator(scope, report, EvalState(memo=CallMemo()))
    finish_maps(scope, lambda sym: region_value(sym, report, evaluator.ev))
    declare_variables(items, scope, report, evaluator.ev)
    check_unused(scope, evaluator.lazy)
    raw_clauses = expand_beliefs(items, scope, report, evaluator.ev)
    clauses = ClauseChecker(evaluator, scope.variables)
    clauses.check(items)
    if report.diags:
        raise SpecError(sorted(set(report.diags)), loaded.sources)
    spec = StructuredSpec(name=scope.spec_name or Path(display).stem)
    for info in scope.variables:
        kind = "bool" if info.type is BOOL else "int"
        var = Variable(info.name, kind, info.lo if kind == "int" else 0, info.hi if kind == "int" else 1,
                       dict(info.value_names))
        (spec.inputs if info.owner == "env" else spec.outputs).append(var)
    for section, text, origin in raw_clauses:
        spec.section(section).append(Clause(text, origin))
    render_cache: dict[fm.Node, str] = {}
    for out in clauses.clauses:
        if out.node is fm.TRUE:
            continue
        spec.section(out.section).append(Clause(fm.render(out.node, render_cache), out.origin))
    checked = Checked(loaded.sources, scope.maps, scope.beliefs, scope.variables, clauses.clauses,
                      clauses.warnings, loaded.files)
    return checked, spec
