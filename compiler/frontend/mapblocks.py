"""Map blocks of ``.ltl`` (docs/language.md, *Maps*): from the parse tree of ``map NAME {...}``
to a :class:`compiler.maps.GridMap` (contract C8) and the names it declares (named cells,
regions of the region layer and region terms).

A mixin of :class:`compiler.frontend.checker.Checker`: it uses the checker's ``error``,
``pos``, ``declare``, ``ev`` and ``globals``.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

from lark import Token, Tree

from compiler.diagnostics import SpecError
from compiler.frontend.common import CELL_NAME as _CELL_NAME, MapInfo, Pos, Sym
from compiler.frontend.types import ERR, CellType, Const, SetVal


class MapBlocks:
    """Building maps and evaluating their regions (mixin of the checker)."""

    def build_map(self, item: Tree) -> None:
        from compiler import maps as gm

        name_tok = item.children[0]
        info = MapInfo(str(name_tok), None, self.pos(name_tok))
        self.declare(Sym("map", info.name, info.pos, value=info), name_tok)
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
                cell_size = float(self.number(sub.children[0]))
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
                    self.error(self.pos(word), f"unexpected '{word}' in a map block; expected cell_size, layout, "
                                               "heights, height, regions, region, cell or visibility_range")
                elif len(ch) != 1:
                    self.error(self.pos(chtok), "a height legend entry names one character, e.g. height \"1\" = 0.3")
                else:
                    legend[ch] = float(self.number(value))
            elif kind == "map_range":
                info.visibility_range = self.number(sub.children[0])
            elif kind == "map_region":
                target = sub.children[1]
                if isinstance(target, Token) and target.type == "STRING":
                    renames.append((sub.children[0], target))
                else:
                    region_terms.append((sub.children[0], target))
            elif kind == "map_named_cell":
                nm, target = sub.children
                name_pos[str(nm)] = self.pos(nm)
                if target.type == "STRING":
                    names[str(nm)] = str(target)[1:-1]
                else:
                    m = _CELL_NAME.match(str(target))
                    if m is None:
                        self.error(self.pos(target), f"expected a cell such as r1c2 or a layout mark in quotes, found '{target}'")
                        continue
                    names[str(nm)] = (int(m.group(1)), int(m.group(2)))
        if layout is None:
            self.error(info.pos, f"map '{info.name}' has no layout")
            self.broken_maps = True
            return
        try:
            grid = gm.GridMap.from_ascii([str(t)[1:-1] for t in layout], cell_size=cell_size,
                                         origin=self.origin(layout, gm))
            if heights is not None:
                grid = grid.with_heights([str(t)[1:-1] for t in heights], legend, origin=self.origin(heights, gm))
            if regions_rows is not None:
                grid = grid.with_regions([str(t)[1:-1] for t in regions_rows], origin=self.origin(regions_rows, gm))
            if names:
                grid = grid.with_names(names, positions=name_pos)
        except SpecError as exc:
            self.diags.extend(exc.diagnostics)
            self.broken_maps = True
            return
        info.grid = grid
        info.ctype = CellType(info.name, info)
        regions = dict(grid.regions)
        for nm, ch in renames:
            letter = str(ch)[1:-1]
            if letter not in regions:
                self.error(self.pos(ch), f"region letter {ch} does not occur in the regions layer of '{info.name}'")
                continue
            if str(nm) in regions:
                self.error(self.pos(nm), f"region '{nm}' is already declared in map '{info.name}'")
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
            self.declare(Sym("region", nm, self.pos(tok), value=SetVal(info.ctype, tuple(sorted(cells))),
                             state="done"), tok)
        for nm, cell in grid.names.items():
            tok = cell_tokens.get(nm, name_tok)
            self.declare(Sym("cell", nm, self.pos(tok), value=Const(info.ctype, cell)), tok)
        for nm, node in region_terms:
            self.declare(Sym("region", str(nm), self.pos(nm), node=node, path=self.path, value=info), nm)
        self.maps.append(info)

    def origin(self, rows, gm):
        return gm.Origin(self.path, tuple((t.line, t.column + 1) for t in rows))

    def number(self, node) -> Fraction:
        if isinstance(node, Tree):
            value = self.number(node.children[0])
            return -value if node.data == "neg_number" else value
        return Fraction(str(node))

    def finish_maps(self) -> None:
        """Evaluate region terms and store every region in its map's GridMap."""
        from dataclasses import replace

        for sym in list(self.globals.values()):
            if sym.kind == "region" and sym.node is not None:
                self.region_value(sym)
        for info in self.maps:
            regions = dict(info.grid.regions)
            for sym in self.globals.values():
                if sym.kind == "region" and isinstance(sym.value, SetVal) and \
                        isinstance(sym.value.elem, CellType) and sym.value.elem.grid is info:
                    regions[sym.name] = frozenset(sym.value.values)
            info.grid = replace(info.grid, regions=regions)

    def region_value(self, sym: Sym):
        if sym.state == "done":
            return sym.value
        if sym.state == "busy":
            return self.error(sym.pos, f"region '{sym.name}' is defined in terms of itself")
        sym.state = "busy"
        saved, self.path = self.path, sym.path
        value = self.ev(sym.node, {})
        self.path = saved
        info = sym.value
        if value is not ERR and not (isinstance(value, SetVal) and isinstance(value.elem, CellType)):
            value = self.error(self.pos(sym.node), f"region '{sym.name}' must be a set of cells")
        elif value is not ERR and value.elem.grid is not info:
            value = self.error(self.pos(sym.node), f"region '{sym.name}' holds cells of another map")
        sym.value, sym.state = value, "done"
        return value

    def the_map(self, where) -> MapInfo | None:
        good = [m for m in self.maps if m.grid is not None]
        if len(good) == 1:
            return good[0]
        if not good:
            self.error(where, "no map is declared")
        else:
            self.error(where, "several maps are declared: name the map, e.g. free(" + good[0].name + ")")
        return None


    def builtin_region(self, name: str, info: MapInfo) -> SetVal:
        grid = info.grid
        cells = {"cells": grid.cells, "free": grid.free_cells,
                 "obstacles": tuple(sorted(grid.obstacles))}[name]
        return SetVal(info.ctype, tuple(cells))

