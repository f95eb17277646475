"""The MuJoCo terrain of a navigation mission, read off the spec's map (docs/sim-mujoco.md).

Cell ground heights come from the map's ``heights`` layer, static obstacles from its walls,
goals from its ``pickup``/``dropoff`` cells.  A stair cell (``^``) joins two free neighbours on
opposite sides at different heights; it is built as a straight flight descending from the high
side to the low side in risers of ``rise`` metres (the action planner's step height, paper
Sec. IV-B), its treads splitting the cell's ``fine`` cells (the 26 x 26 fine grid of
Sec. IV-B / V-A) as evenly as possible, the first (top) tread taking the remainder.
"""

from __future__ import annotations

import math

from compiler.maps import CARDINAL, Cell, GridMap
from sim.plan import StairStep, Terrain, stair_flight

#: Fine cells per coarse cell side (paper Sec. V-A: a 26 x 26 fine grid).
FINE_CELLS = 26
#: Stair riser height [m], one level of the action planner's step_height (C7).
RISE = 0.1

# yaw of walking in each cardinal direction on the map (north = up = +y, contract C6/C8)
_YAW = {"east": 0.0, "north": math.pi / 2, "west": math.pi, "south": -math.pi / 2}


def tread_widths(risers: int, fine: int = FINE_CELLS) -> list[int]:
    """Widths, in fine cells, of the ``risers + 1`` treads of a flight across one cell."""
    n = risers + 1
    base, extra = divmod(fine, n)
    return [base + extra] + [base] * (n - 1)


def stair_steps(grid: GridMap, cell: Cell, rise: float = RISE, fine: int = FINE_CELLS) -> tuple[StairStep, ...]:
    """The treads of the stair cell ``cell`` (see the module docstring); () if it joins no two
    levels.  Raises ValueError when the height difference is not a whole number of risers."""
    r, c = cell
    for direction in ("east", "south"):
        dr, dc = CARDINAL[direction]
        a, b = (r - dr, c - dc), (r + dr, c + dc)
        if not (grid.in_bounds(a) and grid.in_bounds(b) and grid.is_free(a) and grid.is_free(b)):
            continue
        ha, hb = grid.height(a), grid.height(b)
        if math.isclose(ha, hb):
            continue
        high, low = (a, b) if ha > hb else (b, a)
        h_high, h_low = max(ha, hb), min(ha, hb)
        risers = round((h_high - h_low) / rise)
        if not math.isclose(risers * rise, h_high - h_low, abs_tol=1e-9):
            raise ValueError(f"stair {grid.value_name(cell)}: {h_high - h_low:.3f} m is not a whole number "
                             f"of {rise} m risers")
        towards = next(d for d, (ddr, ddc) in CARDINAL.items() if (high[0] + ddr, high[1] + ddc) == cell)
        yaw = _YAW[towards]  # walking down: from the high neighbour through the cell
        s = grid.cell_size
        cx, cy = grid.centre(cell)
        start = (cx - math.cos(yaw) * s / 2, cy - math.sin(yaw) * s / 2)
        widths = tread_widths(risers, fine)
        tops = [h_high - k * rise for k in range(risers)]  # the last tread is the low floor itself
        steps: list[StairStep] = []
        offset = 0.0
        for width, top in zip(widths, tops):
            depth = width * s / fine
            p0 = (start[0] + math.cos(yaw) * offset, start[1] + math.sin(yaw) * offset)
            steps.extend(stair_flight(p0, yaw, width=s, depth=depth, tops=(top,)))
            offset += depth
        return tuple(steps)
    return ()


def terrain_from_grid(grid: GridMap, goals: tuple[Cell, ...] = (), names: dict[str, Cell] | None = None,
                      stair_cells: tuple[Cell, ...] | None = None) -> Terrain:
    """The Terrain of ``grid``: ground heights per cell (a stair cell stands on its low side's
    level, its treads are boxes), walls as static obstacles, ``goals`` and ``names``."""
    ground = [[grid.height((r, c)) for c in range(grid.cols)] for r in range(grid.rows)]
    steps: list[StairStep] = []
    for cell in sorted(grid.stairs if stair_cells is None else stair_cells):
        treads = stair_steps(grid, cell)
        if treads:
            r, c = cell
            neighbours = [grid.height(n) for n in grid.neighbours(cell)]
            ground[r][c] = min(neighbours)
            steps.extend(treads)
    obstacles = frozenset(cell for cell in grid.cells if not grid.is_free(cell))
    for r, c in obstacles:  # a wall stands on the lower of its neighbours' floors
        near = [grid.height(n) for n in grid.neighbours((r, c), free_only=True)]
        ground[r][c] = min(near) if near else 0.0
    return Terrain(rows=grid.rows, cols=grid.cols, cell_size=grid.cell_size,
                   ground=tuple(tuple(row) for row in ground), obstacles=obstacles, stairs=tuple(steps),
                   goals=tuple(goals), names=dict(names or {}))
