"""Map blocks of ``.ltl`` (docs/language.md, *Maps*): from the parse tree of ``map NAME {...}``
to a :class:`compiler.maps.GridMap` and the names it declares (named cells,
regions of the region layer and region terms).

Functions, each given what it reads: :func:`build_map` (a ``map_decl`` tree, the
:class:`.state.Reporter`, and ``declare`` to register names) returns the map's MapInfo;
:func:`finish_maps` evaluates region terms (through ``region_value``) into the maps of a
:class:`.state.Scope`; :func:`the_map` and :func:`builtin_region` answer the built-ins
``cells``/``free``/``obstacles`` and ``cell`` types.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any, Callable

from lark import Token, Tree

from compiler.diagnostics import SpecError
from compiler.frontend.common import CELL_NAME as _CELL_NAME, MapInfo, Pos, Sym
from compiler.frontend.state import Reporter, Scope
from compiler.frontend.types import ERR, CellType, Const, SetVal

#: Registers a global name: ``declare(sym, token_or_tree)`` (:func:`.declarations.declare`).
Declare = Callable[[Sym, Any], None]


def build_map(item: Tree, report: Reporter, declare: Declare) -> MapInfo | None:
    """Build the map of ``map_decl`` tree ``item`` (in file ``report.path``), declaring the map,
    its regions, named cells and region terms through ``declare``. Returns its MapInfo, or
    None after reporting when the map cannot be built."""
    from compiler import maps as gm

    name_tok = item.children[0]
    info = MapInfo(str(name_tok), None, report.pos(name_tok))
    declare(Sym("map", info.name, info.pos, value=info), name_tok)
    layout = heights = regions_rows = None
    cell_size = 1.0
    legend: dict[str, float] = {str(d): float(d) for d in range(10)}
    legend["#"] = 0.0          # walls may be drawn in the height layer too
    renames: list[tuple[Token, Token]] = []
    region_terms: list[tuple[Token, Tree]] = []
    names: dict[str, Any] = {}
    name_pos: dict[str, Pos] = {}
    for sub in item.children[1:]:
        kind = sub.data
        if kind == "map_cell_size":
            cell_size = float(_number(sub.children[0]))
        elif kind == "map_layout":
            layout = sub.children
        elif kind == "map_heights":
            heights = sub.children
        elif kind == "map_regions":
            regions_rows = sub.children
        elif kind == "map_height":
            word, chtok, value = sub.children
            ch = str(chtok)[1:-1]
            if str(word) != "height":
                report.error(report.pos(word), f"unexpected '{word}' in a map block; expected cell_size, "
                             "layout, heights, height, regions, region, cell or visibility_range")
            elif len(ch) != 1:
                report.error(report.pos(chtok),
                             "a height legend entry names one character, e.g. height \"1\" = 0.3")
            else:
                legend[ch] = float(_number(value))
        elif kind == "map_range":
            info.visibility_range = _number(sub.children[0])
        elif kind == "map_region":
            target = sub.children[1]
            if isinstance(target, Token) and target.type == "STRING":
                renames.append((sub.children[0], target))
            else:
                region_terms.append((sub.children[0], target))
        elif kind == "map_named_cell":
            nm, target = sub.children
            name_pos[str(nm)] = report.pos(nm)
            if target.type == "STRING":
                names[str(nm)] = str(target)[1:-1]
            else:
                m = _CELL_NAME.match(str(target))
                if m is None:
                    report.error(report.pos(target), "expected a cell such as r1c2 or a layout mark in quotes, "
                                 f"found '{target}'")
                    continue
                names[str(nm)] = (int(m.group(1)), int(m.group(2)))
    if layout is None:
        report.error(info.pos, f"map '{info.name}' has no layout")
        return None
    try:
        grid = gm.GridMap.from_ascii([str(t)[1:-1] for t in layout], cell_size=cell_size,
                                     origin=_origin(report.path, layout, gm))
        if heights is not None:
            grid = grid.with_heights([str(t)[1:-1] for t in heights], legend,
                                     origin=_origin(report.path, heights, gm))
        if regions_rows is not None:
            grid = grid.with_regions([str(t)[1:-1] for t in regions_rows],
                                     origin=_origin(report.path, regions_rows, gm))
        if names:
            grid = grid.with_names(names, positions=name_pos)
    except SpecError as exc:
        report.diags.extend(exc.diagnostics)
        return None
    info.grid = grid
    info.ctype = CellType(info.name, info)
    regions = dict(grid.regions)
    for nm, ch in renames:
        letter = str(ch)[1:-1]
        if letter not in regions:
            report.error(report.pos(ch),
                         f"region letter {ch} does not occur in the regions layer of '{info.name}'")
            continue
        if str(nm) in regions:
            report.error(report.pos(nm), f"region '{nm}' is already declared in map '{info.name}'")
            continue
        regions[str(nm)] = regions.pop(letter)
    # where each name was written: a renamed region at its 'region' item, a named cell at its
    # 'cell' item, an unrenamed region letter at the map's name
    written: dict[str, Token] = {}
    for nm, _ in renames:
        written.setdefault(str(nm), nm)
    cell_tokens = {str(sub.children[0]): sub.children[0] for sub in item.children[1:]
                   if isinstance(sub, Tree) and sub.data == "map_named_cell"}
    for nm, cells in regions.items():
        tok = written.get(nm, name_tok)
        declare(Sym("region", nm, report.pos(tok), value=SetVal(info.ctype, tuple(sorted(cells))),
                    state="done"), tok)
    for nm, cell in grid.names.items():
        tok = cell_tokens.get(nm, name_tok)
        declare(Sym("cell", nm, report.pos(tok), value=Const(info.ctype, cell)), tok)
    for nm, node in region_terms:
        declare(Sym("region", str(nm), report.pos(nm), node=node, path=report.path, value=info), nm)
    return info


def _origin(path: str, rows, gm):
    return gm.Origin(path, tuple((t.line, t.column + 1) for t in rows))


def _number(node) -> Fraction:
    if isinstance(node, Tree):
        value = _number(node.children[0])
        return -value if node.data == "neg_number" else value
    return Fraction(str(node))


def finish_maps(scope: Scope, region_value: Callable[[Sym], Any]) -> None:
    """Evaluate every region term of ``scope.globals`` (``region_value(sym)``, normally
    :func:`region_value`) and store every region in its map's GridMap (``scope.maps``)."""
    from dataclasses import replace

    for sym in list(scope.globals.values()):
        if sym.kind == "region" and sym.node is not None:
            region_value(sym)
    for info in scope.maps:
        regions = dict(info.grid.regions)
        for sym in scope.globals.values():
            if sym.kind == "region" and isinstance(sym.value, SetVal) and \
                    isinstance(sym.value.elem, CellType) and sym.value.elem.grid is info:
                regions[sym.name] = frozenset(sym.value.values)
        info.grid = replace(info.grid, regions=regions)


def region_value(sym: Sym, report: Reporter, evaluate: Callable[[Any, dict], Any]):
    """The set of cells of region ``sym``, evaluated once (its term by ``evaluate(tree, env)``
    with ``report.path`` set to the file that declares it); cycles and non-regions reported."""
    if sym.state == "done":
        return sym.value
    if sym.state == "busy":
        return report.error(sym.pos, f"region '{sym.name}' is defined in terms of itself")
    sym.state = "busy"
    saved, report.path = report.path, sym.path
    value = evaluate(sym.node, {})
    report.path = saved
    info = sym.value
    if value is not ERR and not (isinstance(value, SetVal) and isinstance(value.elem, CellType)):
        value = report.error(report.pos(sym.node), f"region '{sym.name}' must be a set of cells")
    elif value is not ERR and value.elem.grid is not info:
        value = report.error(report.pos(sym.node), f"region '{sym.name}' holds cells of another map")
    sym.value, sym.state = value, "done"
    return value


def the_map(maps: list[MapInfo], report: Reporter, where) -> MapInfo | None:
    """The only map of ``maps`` that could be built; None after reporting at ``where`` when
    there is none or several."""
    good = [m for m in maps if m.grid is not None]
    if len(good) == 1:
        return good[0]
    if not good:
        report.error(where, "no map is declared")
    else:
        report.error(where, "several maps are declared: name the map, e.g. free(" + good[0].name + ")")
    return None


def builtin_region(name: str, info: MapInfo) -> SetVal:
    """The built-in region ``cells``, ``free`` or ``obstacles`` of map ``info``."""
    grid = info.grid
    cells = {"cells": grid.cells, "free": grid.free_cells,
             "obstacles": tuple(sorted(grid.obstacles))}[name]
    return SetVal(info.ctype, tuple(cells))
