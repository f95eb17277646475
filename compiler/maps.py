"""Grid maps for navigation specs (contract C8).

A :class:`GridMap` is a rectangular grid of square cells of side ``cell_size`` metres, built
from the ASCII-art rows of a map block (paper Sec. IV-A: the coarse 11 x 5 grid of 2.7 m cells;
Sec. IV-B: the 26 x 26 fine grid of one coarse cell).

Cells are ``(row, col)`` pairs, row 0 at the top of the drawing, col 0 at the left.  In world
coordinates (used by the simulator) the centre of cell ``(r, c)`` is at
``x = (c + 0.5) * cell_size`` (east) and ``y = (rows - r - 0.5) * cell_size`` (north), so "up" in
the drawing is north.  The value name of a cell in symbol tables is its name when the cell is
named, else ``r<row>c<col>`` (:meth:`GridMap.value_name`).

Layout characters (:data:`LAYOUT_LEGEND`)::

    .        free floor
    #        static obstacle (wall); never occupied, blocks line of sight
    ^        stair cell (free; its ground height varies inside the cell, see ``stairs``)
    a-z A-Z  a free cell carrying that *mark* (marks let a map block name cells in place)

Optional layers (same shape as the layout): a height layer, whose characters map to ground
heights in metres through a legend, and a region layer, whose characters name the region each
free cell belongs to (``.`` or ``#`` for none).  Every bad character, ragged row or unknown name
is reported as a located :class:`~compiler.diagnostics.Diagnostic`, all of them in one
:class:`~compiler.diagnostics.SpecError`.

Line of sight (:meth:`GridMap.visible`): cell ``b`` is visible from cell ``a`` with range ``R``
(in cells) iff (1) the Euclidean distance between the two centres is at most ``R``, and (2) the
closed segment joining the centres meets no *closed* square of a static obstacle cell other than
``a`` and ``b`` themselves.  Closed squares make the rule conservative: a sight line that only
grazes the corner or the edge of a wall cell is blocked, so the robot never counts as seen a
cell it could only glimpse through a crack between two diagonal wall cells.  The relation is
symmetric, and a cell always sees itself.  Computed with exact rational arithmetic (no
floating-point ties).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from fractions import Fraction
from functools import cached_property
from typing import Mapping, Sequence

from compiler.diagnostics import Diagnostic, SpecError

Cell = tuple[int, int]

FREE = "."
WALL = "#"
STAIR = "^"
LAYOUT_LEGEND = {FREE: "free floor", WALL: "static obstacle", STAIR: "stair cell",
                 "a-z A-Z": "free cell with that mark"}

#: Unit steps of the four cardinal directions as (d_row, d_col); north is up in the drawing.
CARDINAL = {"north": (-1, 0), "east": (0, 1), "south": (1, 0), "west": (0, -1)}


@dataclass(frozen=True)
class Origin:
    """Where a layer's rows sit in a source file: ``path`` and, per row, the 1-based
    (line, column) of the row's first character.  ``None`` positions give line = row + 1."""

    path: str = "<map>"
    positions: tuple[tuple[int, int], ...] | None = None

    def at(self, row: int, col: int) -> tuple[int, int]:
        if self.positions is not None and row < len(self.positions):
            line, col0 = self.positions[row]
            return line, col0 + col
        return row + 1, col + 1


def _located(origin: Origin, row: int, col: int, message: str) -> Diagnostic:
    line, column = origin.at(row, col)
    return Diagnostic(origin.path, line, column, message)


def _check_shape(rows: Sequence[str], origin: Origin, what: str, shape: tuple[int, int] | None,
                 problems: list[Diagnostic]) -> None:
    """Append diagnostics for an empty or ragged layer, or one whose shape differs from ``shape``."""
    if not rows:
        problems.append(_located(origin, 0, 0, f"{what} has no rows"))
        return
    width = len(rows[0]) if shape is None else shape[1]
    if shape is not None and len(rows) != shape[0]:
        problems.append(_located(origin, 0, 0, f"{what} has {len(rows)} rows, the layout has {shape[0]}"))
    for r, text in enumerate(rows):
        if len(text) != width:
            problems.append(_located(origin, r, min(len(text), width),
                                     f"{what} row {r} has {len(text)} cells, expected {width}"))


@dataclass(frozen=True)
class GridMap:
    """A grid of ``rows`` x ``cols`` square cells of side ``cell_size`` metres.

    Fields: ``obstacles`` (static obstacle cells), ``stairs`` (stair cells, free), ``marks``
    (mark character -> cells carrying it), ``names`` (cell name -> cell, ordered), ``regions``
    (region name -> cells, ordered; regions are what the belief abstraction's partition P_e is
    made of, Sec. IV-E), ``heights`` (cell -> ground height in metres; missing cells are 0.0).
    """

    rows: int
    cols: int
    cell_size: float = 1.0
    obstacles: frozenset[Cell] = frozenset()
    stairs: frozenset[Cell] = frozenset()
    marks: Mapping[str, tuple[Cell, ...]] = field(default_factory=dict)
    names: Mapping[str, Cell] = field(default_factory=dict)
    regions: Mapping[str, frozenset[Cell]] = field(default_factory=dict)
    heights: Mapping[Cell, float] = field(default_factory=dict)

    # ----------------------------------------------------------------- construction
    @classmethod
    def from_ascii(cls, rows: Sequence[str], *, cell_size: float = 1.0,
                   origin: Origin | None = None) -> "GridMap":
        """Read the layout rows (characters of :data:`LAYOUT_LEGEND`; spaces are not allowed,
        strip indentation before calling).  Raises SpecError listing every bad character or
        ragged row at its source position."""
        origin = origin or Origin()
        problems: list[Diagnostic] = []
        _check_shape(rows, origin, "map", None, problems)
        obstacles, stairs, marks = set(), set(), {}
        for r, text in enumerate(rows):
            for c, ch in enumerate(text):
                if ch == WALL:
                    obstacles.add((r, c))
                elif ch == STAIR:
                    stairs.add((r, c))
                elif ch.isascii() and ch.isalpha():
                    marks.setdefault(ch, []).append((r, c))
                elif ch != FREE:
                    problems.append(_located(origin, r, c, f"unknown map character {ch!r} "
                                             "(expected '.', '#', '^' or a letter)"))
        if not (cell_size > 0):
            problems.append(_located(origin, 0, 0, f"cell size must be positive, got {cell_size}"))
        if problems:
            raise SpecError(problems)
        return cls(rows=len(rows), cols=len(rows[0]), cell_size=float(cell_size),
                   obstacles=frozenset(obstacles), stairs=frozenset(stairs),
                   marks={k: tuple(v) for k, v in sorted(marks.items())})

    def with_heights(self, rows: Sequence[str], legend: Mapping[str, float], *,
                     origin: Origin | None = None) -> "GridMap":
        """A copy with per-cell ground heights read from a height layer: each character is
        looked up in ``legend`` (character -> metres).  Obstacle cells may hold any legend
        character.  Raises SpecError for unknown characters or a shape mismatch."""
        origin = origin or Origin()
        problems: list[Diagnostic] = []
        _check_shape(rows, origin, "height layer", (self.rows, self.cols), problems)
        heights: dict[Cell, float] = {}
        for r, text in enumerate(rows[: self.rows]):
            for c, ch in enumerate(text[: self.cols]):
                if ch not in legend:
                    known = ", ".join(repr(k) for k in sorted(legend))
                    problems.append(_located(origin, r, c, f"height character {ch!r} is not in the legend ({known})"))
                else:
                    heights[(r, c)] = float(legend[ch])
        if problems:
            raise SpecError(problems)
        return replace(self, heights=heights)

    def with_regions(self, rows: Sequence[str], *, origin: Origin | None = None) -> "GridMap":
        """A copy with regions read from a region layer: a letter or digit names the region of
        that cell, ``.``/``#`` mean none.  Regions are ordered by first appearance (row-major).
        Raises SpecError for other characters, shape mismatches, or a region letter on a wall."""
        origin = origin or Origin()
        problems: list[Diagnostic] = []
        _check_shape(rows, origin, "region layer", (self.rows, self.cols), problems)
        regions: dict[str, set[Cell]] = {}
        for r, text in enumerate(rows[: self.rows]):
            for c, ch in enumerate(text[: self.cols]):
                if ch in (FREE, WALL):
                    continue
                if not (ch.isascii() and ch.isalnum()):
                    problems.append(_located(origin, r, c, f"region character {ch!r} must be a letter or digit"))
                elif (r, c) in self.obstacles:
                    problems.append(_located(origin, r, c, f"region {ch!r} marks a static obstacle cell"))
                else:
                    regions.setdefault(ch, set()).add((r, c))
        if problems:
            raise SpecError(problems)
        return replace(self, regions={k: frozenset(v) for k, v in regions.items()})

    def with_names(self, names: Mapping[str, Cell | str], *,
                   positions: Mapping[str, tuple[str, int, int]] | None = None) -> "GridMap":
        """A copy with named cells.  Each value is a (row, col) or a mark character that
        occurs exactly once in the layout.  ``positions`` (name -> (path, line, col)) locates
        errors: out-of-range or wall cells, unknown or repeated marks, a name such as
        ``r1c2`` that would clash with another cell's default value name, or two names for
        one cell."""
        problems: list[Diagnostic] = []
        where = positions or {}

        def bad(name: str, message: str) -> None:
            path, line, col = where.get(name, ("<map>", 1, 1))
            problems.append(Diagnostic(path, line, col, message))

        resolved: dict[str, Cell] = dict(self.names)
        for name, target in names.items():
            if isinstance(target, str):
                cells = self.marks.get(target, ())
                if len(cells) != 1:
                    bad(name, f"mark {target!r} occurs {len(cells)} times in the map, expected once")
                    continue
                cell = cells[0]
            else:
                cell = (int(target[0]), int(target[1]))
            if not self.in_bounds(cell):
                bad(name, f"cell {cell} of {name!r} is outside the {self.rows} x {self.cols} map")
            elif cell in self.obstacles:
                bad(name, f"{name!r} names a static obstacle cell {cell}")
            elif _default_name_of(name) not in (None, cell):
                bad(name, f"name {name!r} would clash with the default name of another cell")
            elif cell in resolved.values():
                other = next(k for k, v in resolved.items() if v == cell)
                bad(name, f"cell {cell} is already named {other!r}")
            else:
                resolved[name] = cell
        if problems:
            raise SpecError(problems)
        return replace(self, names=resolved)

    # ----------------------------------------------------------------- queries
    def in_bounds(self, cell: Cell) -> bool:
        return 0 <= cell[0] < self.rows and 0 <= cell[1] < self.cols

    def is_free(self, cell: Cell) -> bool:
        """In the map and not a static obstacle."""
        return self.in_bounds(cell) and cell not in self.obstacles

    @cached_property
    def cells(self) -> tuple[Cell, ...]:
        """All cells, row-major."""
        return tuple((r, c) for r in range(self.rows) for c in range(self.cols))

    @cached_property
    def free_cells(self) -> tuple[Cell, ...]:
        """The free cells, row-major."""
        return tuple(cell for cell in self.cells if cell not in self.obstacles)

    @staticmethod
    def row(cell: Cell) -> int:
        return cell[0]

    @staticmethod
    def col(cell: Cell) -> int:
        return cell[1]

    def index(self, cell: Cell) -> int:
        """Row-major number of ``cell`` (``row * cols + col``): its value in a cell variable."""
        return cell[0] * self.cols + cell[1]

    def cell_of(self, index: int) -> Cell:
        return divmod(index, self.cols)

    def height(self, cell: Cell) -> float:
        """Ground height of ``cell`` in metres (0.0 when no height layer was given)."""
        return self.heights.get(cell, 0.0)

    def value_name(self, cell: Cell) -> str:
        """Name of ``cell`` in symbol tables: its given name, else ``r<row>c<col>``."""
        for name, named in self.names.items():
            if named == cell:
                return name
        return f"r{cell[0]}c{cell[1]}"

    def lookup(self, name: str) -> Cell | None:
        """The cell named ``name`` (a given name or ``r<row>c<col>``), or None."""
        if name in self.names:
            return self.names[name]
        cell = _default_name_of(name)
        return cell if cell is not None and self.in_bounds(cell) else None

    def region_of(self, cell: Cell) -> str | None:
        """The first region containing ``cell``, or None."""
        return next((name for name, cells in self.regions.items() if cell in cells), None)

    def in_region(self, cell: Cell, region: str) -> bool:
        return cell in self.regions.get(region, frozenset())

    @staticmethod
    def adjacent(a: Cell, b: Cell) -> bool:
        """True iff ``a`` and ``b`` share an edge (4-connectivity; a cell is not adjacent to itself)."""
        return abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1

    def neighbours(self, cell: Cell, *, free_only: bool = True) -> tuple[Cell, ...]:
        """The in-bounds edge neighbours of ``cell`` (N, E, S, W order); by default only free ones."""
        out = []
        for dr, dc in CARDINAL.values():
            n = (cell[0] + dr, cell[1] + dc)
            if self.in_bounds(n) and (not free_only or n not in self.obstacles):
                out.append(n)
        return tuple(out)

    @staticmethod
    def distance(a: Cell, b: Cell) -> int:
        """Manhattan distance in cells (the number of cardinal moves ignoring obstacles)."""
        return abs(a[0] - b[0]) + abs(a[1] - b[1])

    def centre(self, cell: Cell) -> tuple[float, float]:
        """World (x, y) in metres of the centre of ``cell`` (x east, y north; see module doc)."""
        return ((cell[1] + 0.5) * self.cell_size, (self.rows - cell[0] - 0.5) * self.cell_size)

    def visible(self, from_cell: Cell, to_cell: Cell, range: float) -> bool:
        """Line of sight with range ``range`` (in cells) by the rule of the module docstring."""
        dr, dc = to_cell[0] - from_cell[0], to_cell[1] - from_cell[1]
        if dr * dr + dc * dc > range * range:
            return False
        if from_cell == to_cell:
            return True
        lo_r, hi_r = sorted((from_cell[0], to_cell[0]))
        lo_c, hi_c = sorted((from_cell[1], to_cell[1]))
        for wall in self.obstacles:
            if wall in (from_cell, to_cell):
                continue
            if lo_r - 1 <= wall[0] <= hi_r + 1 and lo_c - 1 <= wall[1] <= hi_c + 1 \
                    and _segment_meets_square(from_cell, to_cell, wall):
                return False
        return True


def _default_name_of(name: str) -> Cell | None:
    """``(r, c)`` when ``name`` has the form ``r<digits>c<digits>``, else None."""
    if len(name) >= 4 and name[0] == "r" and "c" in name[1:]:
        r, _, c = name[1:].partition("c")
        if r.isdigit() and c.isdigit():
            return int(r), int(c)
    return None


def _segment_meets_square(a: Cell, b: Cell, square: Cell) -> bool:
    """Does the closed segment between the centres of cells ``a`` and ``b`` meet the closed unit
    square of cell ``square``?  Liang-Barsky clipping in exact rationals (coordinates: col, row)."""
    x0, y0 = Fraction(2 * a[1] + 1, 2), Fraction(2 * a[0] + 1, 2)
    dx, dy = Fraction(b[1] - a[1]), Fraction(b[0] - a[0])
    t_lo, t_hi = Fraction(0), Fraction(1)
    for p, q_lo, q_hi in ((dx, square[1] - x0, square[1] + 1 - x0),
                          (dy, square[0] - y0, square[0] + 1 - y0)):
        if p == 0:
            if q_lo > 0 or q_hi < 0:
                return False
            continue
        t1, t2 = q_lo / p, q_hi / p
        if t1 > t2:
            t1, t2 = t2, t1
        t_lo, t_hi = max(t_lo, t1), min(t_hi, t2)
        if t_lo > t_hi:
            return False
    return True
