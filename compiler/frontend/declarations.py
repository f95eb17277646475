"""Declarations of ``.ltl`` (docs/language.md, *Statements*, *Types*): registering global names
and creating the spec's variables.

Every function takes the statements it reads (``items``: ``(path, tree)`` pairs in order), the
:class:`.state.Scope` it fills, the :class:`.state.Reporter` it reports to and, where a
declaration holds an expression (a range bound, a ``cell in`` region), the ``evaluate(tree,
env)`` of the evaluator:

- :func:`register`: first pass, declares every global name so uses may precede declarations;
- :func:`declare_variables`: evaluates each variable's type and appends its VarInfo;
- :func:`eval_type`: the type a ``type_expr`` tree denotes;
- :func:`check_unused`: evaluates every constant and parameterless define once.
"""

from __future__ import annotations

import difflib
from fractions import Fraction
from typing import Any, Callable

from lark import Tree

from compiler.frontend.builtins import BUILTINS
from compiler.frontend.common import Pos, Sym
from compiler.frontend.mapblocks import build_map, the_map
from compiler.frontend.state import Reporter, Scope
from compiler.frontend.types import BOOL, ERR, CellType, Const, EnumType, IntType, SetVal, VarInfo

Evaluate = Callable[[Any, dict], Any]

#: Words the structuredslugs reader reserves (compiler.structured.RESERVED); variables keep
#: their names in the output, so they cannot be used.
_STRUCTURED_RESERVED = frozenset({"TRUE", "FALSE", "X", "F", "G", "U", "W"})


def declare(scope: Scope, report: Reporter, sym: Sym, node) -> None:
    """Add global ``sym`` (written at ``node``) to ``scope.globals``; a built-in's name (except
    for a define) or a name declared twice is reported, the values of an enum value name
    shared by several enumerations are merged."""
    if sym.name in BUILTINS and sym.kind != "define":
        report.error(report.pos(node), f"'{sym.name}' is a built-in name; only a define may replace it")
        return
    old = scope.globals.get(sym.name)
    if old is not None:
        if old.kind == "enumval" and sym.kind == "enumval":
            old.value = old.value + sym.value
            return
        report.error(report.pos(node), f"'{sym.name}' is already declared at "
                     f"{old.pos[0]}:{old.pos[1]}:{old.pos[2]}")
        return
    scope.globals[sym.name] = sym


def register(items: list[tuple[str, Tree]], scope: Scope, report: Reporter) -> None:
    """First pass: declare every global name (constants, types, variables, defines, enum
    values, maps with their cells and regions, beliefs) so later uses may precede them; sets
    ``scope.spec_name``, appends the maps that could be built to ``scope.maps`` and sets
    ``scope.broken_maps`` for one that could not."""
    def add(sym: Sym, node) -> None:
        declare(scope, report, sym, node)

    for path, item in items:
        report.path = path
        kind = item.data
        ch = item.children
        if kind == "spec_decl":
            scope.spec_name = str(ch[0])
        elif kind == "const_decl":
            add(Sym("const", str(ch[0]), report.pos(ch[0]), node=ch[1], path=path), ch[0])
        elif kind == "type_decl":
            add(Sym("type", str(ch[0]), report.pos(ch[0]), node=ch[1], path=path), ch[0])
            _register_enum(ch[1], str(ch[0]), scope, report)
        elif kind == "var_decl":
            for tok in ch[1:-1]:
                if str(tok) in _STRUCTURED_RESERVED:
                    report.error(report.pos(tok), f"'{tok}' is a reserved word of structuredslugs and cannot "
                                 "name a variable")
                    continue
                add(Sym("var", str(tok), report.pos(tok), node=item, path=path), tok)
            _register_enum(ch[-1], str(ch[1]), scope, report)
        elif kind == "define_decl":
            params = None
            body = ch[-1]
            if len(ch) == 3:
                params = tuple(str(p) for p in ch[1].children)
                if len(set(params)) != len(params):
                    report.error(report.pos(ch[1]), f"repeated parameter name in define '{ch[0]}'")
            add(Sym("define", str(ch[0]), report.pos(ch[0]), node=body, path=path, params=params), ch[0])
        elif kind == "map_decl":
            info = build_map(item, report, add)
            if info is None:
                scope.broken_maps = True
            else:
                scope.maps.append(info)
        elif kind == "belief_decl":
            if str(ch[0]) in _STRUCTURED_RESERVED:
                report.error(report.pos(ch[0]), f"'{ch[0]}' is a reserved word of structuredslugs and cannot "
                             "name a belief variable")
                continue
            add(Sym("belief", str(ch[0]), report.pos(ch[0]), node=item, path=path), ch[0])


def _register_enum(type_node, label: str, scope: Scope, report: Reporter) -> None:
    """For an ``enum_type`` tree: its EnumType (in ``scope.enum_of_node``) and its values."""
    if isinstance(type_node, Tree) and type_node.data == "enum_type":
        names = [str(t) for t in type_node.children]
        enum = EnumType(tuple(names), label)
        scope.enum_of_node[id(type_node)] = enum
        seen: set[str] = set()
        for i, tok in enumerate(type_node.children):
            if str(tok) in seen:
                report.error(report.pos(tok), f"enum value '{tok}' is listed twice")
                continue
            seen.add(str(tok))
            declare(scope, report, Sym("enumval", str(tok), report.pos(tok), value=((enum, i),)), tok)


def declare_variables(items: list[tuple[str, Tree]], scope: Scope, report: Reporter,
                      evaluate: Evaluate) -> None:
    """Evaluate each variable declaration's type and create its VarInfo (the Sym's value,
    appended to ``scope.variables``), in statement order."""
    done: set[int] = set()
    for path, item in items:
        if item.data != "var_decl" or id(item) in done:
            continue
        done.add(id(item))
        report.path = path
        owner = item.children[0].data
        ty = eval_type(item.children[-1], scope, report, evaluate)
        for tok in item.children[1:-1]:
            sym = scope.globals.get(str(tok))
            if sym is None or sym.node is not item:
                continue
            if ty is ERR:
                sym.value = ERR
                continue
            sym.value = _make_var(str(tok), owner, ty, report.pos(tok), scope.variables)


def _make_var(name: str, owner: str, ty, pos: Pos, variables: list[VarInfo]) -> VarInfo:
    """The VarInfo of variable ``name`` of ``owner`` (env/sys) and type ``ty``, appended to
    ``variables``."""
    if ty is BOOL:
        info = VarInfo(name, owner, BOOL, (False, True), 0, pos)
    elif isinstance(ty, IntType):
        info = VarInfo(name, owner, ty, range(int(ty.lo), int(ty.hi) + 1), int(ty.lo), pos)
    elif isinstance(ty, EnumType):
        info = VarInfo(name, owner, ty, tuple(range(len(ty.values))), 0, pos,
                       value_names={i: v for i, v in enumerate(ty.values)})
    else:
        cells, ctype = ty
        grid = ctype.grid.grid
        info = VarInfo(name, owner, ctype, tuple(cells), 0, pos,
                       value_names={i: grid.value_name(c) for i, c in enumerate(cells)})
    variables.append(info)
    return info


def eval_type(node, scope: Scope, report: Reporter, evaluate: Evaluate):
    """The type denoted by a ``type_expr`` tree: BOOL, an IntType, an EnumType, or for cells
    ``(cells, CellType)`` (the domain in row-major order); ERR after reporting. A named type
    is evaluated once (its Sym's value)."""
    kind = node.data
    if kind == "bool_type":
        return BOOL
    if kind == "range_type":
        lo, hi = (_const_int(c, report, evaluate) for c in node.children)
        if lo is ERR or hi is ERR:
            return ERR
        if lo > hi:
            return report.error(report.pos(node), f"empty range {lo}..{hi}")
        return IntType(lo, hi)
    if kind == "enum_type":
        return scope.enum_of_node[id(node)]
    if kind in ("cell_type", "cell_of_type"):
        if kind == "cell_type":
            info = the_map(scope.maps, report, report.pos(node))
        else:
            sym = scope.globals.get(str(node.children[0]))
            info = sym.value if sym is not None and sym.kind == "map" else None
            if info is None:
                return report.error(report.pos(node.children[0]), f"'{node.children[0]}' is not a map")
        if info is None or info.grid is None:
            return ERR
        return (info.grid.cells, info.ctype)
    if kind == "cell_in_type":
        value = evaluate(node.children[0], {})
        if value is ERR:
            return ERR
        if not (isinstance(value, SetVal) and isinstance(value.elem, CellType)):
            return report.error(report.pos(node.children[0]), "'cell in' needs a region (a set of cells)")
        if not value.values:
            return report.error(report.pos(node.children[0]), "the region is empty")
        return (tuple(sorted(value.values)), value.elem)
    if kind == "named_type":
        sym = scope.globals.get(str(node.children[0]))
        if sym is None or sym.kind != "type":
            return report.error(report.pos(node.children[0]), f"unknown type '{node.children[0]}'" +
                                suggest(str(node.children[0]), scope.globals, ("type",)))
        if sym.state == "busy":
            return report.error(sym.pos, f"type '{sym.name}' is defined in terms of itself")
        if sym.state != "done":
            sym.state = "busy"
            saved, report.path = report.path, sym.path
            sym.value = eval_type(sym.node, scope, report, evaluate)
            report.path = saved
            sym.state = "done"
        return sym.value
    return report.error(report.pos(node), "unknown type")


def _const_int(node, report: Reporter, evaluate: Evaluate):
    value = evaluate(node, {})
    if value is ERR:
        return ERR
    if isinstance(value, Const) and isinstance(value.type, IntType) and Fraction(value.value).denominator == 1:
        return int(value.value)
    return report.error(report.pos(node), "expected an integer constant")


def suggest(name: str, globals_: dict[str, Sym], kinds, env=None) -> str:
    """`` (did you mean 'x'?)`` for the closest of the global names of ``kinds`` (None: any)
    and the names bound in ``env``; empty when nothing is close."""
    pool = [n for n, s in globals_.items() if kinds is None or s.kind in kinds]
    if env:
        pool += list(env)
    close = difflib.get_close_matches(name, pool, n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


def check_unused(scope: Scope, lazy: Callable[[Sym, str], Any]) -> None:
    """Evaluate every constant and parameterless define once (``lazy(sym, what)``), so that
    errors in them are reported even when nothing uses them."""
    for sym in list(scope.globals.values()):
        if sym.kind == "const" or (sym.kind == "define" and not sym.params):
            lazy(sym, "constant" if sym.kind == "const" else "define")
