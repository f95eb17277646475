"""Small shared pieces of the ``.ltl`` checker: source positions, global symbols, map records.

Used by every part of the checker (:mod:`compiler.frontend.checker`); the state those parts
share is in :mod:`.state`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from lark import Token, Tree

from compiler.frontend import formula as fm
from compiler.frontend.types import AmbiguousEnum, CellType, IntType, SetVal, Term

#: (path, line, column) of a construct, 1-based.
Pos = tuple[str, int, int]

#: The default name of a cell: r<row>c<col>.
CELL_NAME = re.compile(r"^r(\d+)c(\d+)$")


@dataclass(eq=False)
class Sym:
    """A global name: ``kind`` in const, define, var, type, enumval, map, cell, region, belief."""

    kind: str
    name: str
    pos: Pos
    node: Any = None
    value: Any = None
    state: str = ""          # "" | "busy" | "done" for lazily evaluated symbols
    path: str = ""
    params: tuple[str, ...] | None = None


@dataclass(eq=False)
class MapInfo:
    """A map block: ``grid`` (compiler.maps.GridMap, None when it could not be built), its cell
    type, its default visibility range, and its heights as exact decimals (filled on first use)."""

    name: str
    grid: Any
    pos: Pos
    visibility_range: float | None = None
    ctype: CellType | None = None
    exact_heights: dict | None = None


@dataclass
class ClauseOut:
    """One checked clause: its SLUGS section, its formula, and where it was written."""

    section: str
    node: fm.Node
    origin: Pos


def line_col(node) -> tuple[int, int]:
    """1-based (line, column) of a Lark token or tree ((1, 1) when unknown)."""
    if isinstance(node, Token):
        return (node.line or 1, node.column or 1)
    meta = getattr(node, "meta", None)
    if meta is not None and not getattr(meta, "empty", True):
        return (meta.line, meta.column)
    if isinstance(node, Tree):
        for c in node.children:
            lc = line_col(c)
            if lc != (1, 1):
                return lc
    return (1, 1)


def describe(v) -> str:
    """How a value is named in messages: 'a formula', 'an integer', 'cell of m', ..."""
    if isinstance(v, fm.Node):
        return "a formula"
    if isinstance(v, SetVal):
        return "a set"
    if isinstance(v, Term):
        ty = v.type
        if isinstance(ty, IntType):
            return "an integer"
        return ty.describe() if not isinstance(ty, AmbiguousEnum) else f"enum value '{ty.name}'"
    return "a value"
