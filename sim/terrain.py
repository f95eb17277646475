"""The MuJoCo terrain of a navigation mission, read off the spec's map (docs/sim-mujoco.md).

Cell ground heights come from the map's ``heights`` layer, static obstacles from its walls,
goals from its ``pickup``/``dropoff`` cells.  A stair cell (``^``) joins two free neighbours on
opposite sides at different heights; it is built as a straight flight descending from the high
side to the low side in risers of ``rise`` metres (the action planner's step height, paper
Sec. IV-B), its treads splitting the cell's ``fine`` cells (the 26 x 26 fine grid of
Sec. IV-B / V-A) symmetrically, so the risers are where specs/action.ltl puts them walking either
way (its stair: two risers of 0.1 m, treads 9.5, 7 and 9.5 fine cells deep, the risers half-way
between fine positions, see :data:`GAME_TREADS`).

:func:`stair_problems` is the contract's stair rules (what the action game can walk) and
:func:`stair_terrain` the action game's ``terrain`` input for a coarse move.
"""

from __future__ import annotations

import math

from compiler.maps import CARDINAL, Cell, GridMap
from sim.plan import StairStep, Terrain, stair_flight

#: Fine cells per coarse cell side (paper Sec. V-A: a 26 x 26 fine grid).
FINE_CELLS = 26
#: Stair riser height [m]: one level of the action planner's step_height (specs/action.ltl).
#: Not 0.2 m: a foot that stepped down a 0.2 m riser and landed 0.16 m past it has Cassie's
#: tarsus, which runs up and back from the sole at about 45 degrees, 0.05 m into the upper
#: tread's edge (docs/sim.md, "Known limits").
RISE = 0.1
#: The action planner's stair (specs/action.ltl): two risers of RISE between floors 0.2 m apart,
#: 3.5 fine cells either side of the cell's centre (treads 9.5, 7 and 9.5 fine cells deep).
GAME_RISERS = 2
GAME_TREADS = (9.5, 7.0, 9.5)

# yaw of walking in each cardinal direction on the map (north = up = +y, docs/sim-mujoco.md, *Inputs*)
_YAW = {"east": 0.0, "north": math.pi / 2, "west": math.pi, "south": -math.pi / 2}


def tread_widths(risers: int, fine: int = FINE_CELLS) -> list[float]:
    """Widths, in fine cells, of the ``risers + 1`` treads of a flight across one cell: the
    action planner's GAME_TREADS for its stair, otherwise equal treads, the first and the last
    sharing the remainder.  Either way the flight is symmetric: its risers stand at the same
    distances from either end, so it is the same walked up or down."""
    if risers == GAME_RISERS and fine == FINE_CELLS:
        return list(GAME_TREADS)
    n = risers + 1
    base, extra = divmod(fine, n)
    if n == 1:
        return [float(fine)]
    return [base + extra / 2] + [float(base)] * (n - 2) + [base + extra / 2]


def stair_flight_of(grid: GridMap, cell: Cell) -> tuple[Cell, Cell] | None:
    """(high, low): the free neighbours on opposite sides of the stair cell ``cell`` whose
    heights differ, the first such axis (north-south, then east-west); None if there is none."""
    r, c = cell
    for direction in ("east", "south"):
        dr, dc = CARDINAL[direction]
        a, b = (r - dr, c - dc), (r + dr, c + dc)
        if not (grid.in_bounds(a) and grid.in_bounds(b) and grid.is_free(a) and grid.is_free(b)):
            continue
        if math.isclose(grid.height(a), grid.height(b)):
            continue
        return (a, b) if grid.height(a) > grid.height(b) else (b, a)
    return None


def stair_problems(grid: GridMap) -> list[tuple[Cell, str]]:
    """What keeps the motion layer from walking each stair cell of ``grid`` (empty: all fine).
    Every stair cell joins two floor cells on opposite sides ``GAME_RISERS`` risers of RISE
    apart, neither of them a stair cell, and is closed (wall or map edge) on its other two
    sides, so that it is walked only along its flight (specs/action.ltl's stair)."""
    out = []
    for cell in sorted(grid.stairs):
        name = grid.value_name(cell)
        flight = stair_flight_of(grid, cell)
        if flight is None:
            out.append((cell, f"stair {name} joins no two free cells of different heights on opposite sides"))
            continue
        high, low = flight
        drop = grid.height(high) - grid.height(low)
        if not math.isclose(drop, GAME_RISERS * RISE, abs_tol=1e-9):
            out.append((cell, f"stair {name} joins floors {drop:.2f} m apart; the action planner's stair is "
                              f"{GAME_RISERS} risers of {RISE} m ({GAME_RISERS * RISE:.1f} m): put one stair cell "
                              f"per {GAME_RISERS * RISE:.1f} m"))
        if high in grid.stairs or low in grid.stairs:
            out.append((cell, f"stair {name} continues into another stair cell; one stair cell per flight, "
                              "with a floor cell between two flights"))
        sides = [n for n in grid.neighbours(cell) if n not in (high, low)]
        if sides:
            out.append((cell, f"stair {name} can be entered from the side "
                              f"({', '.join(grid.value_name(n) for n in sides)}); "
                              "wall it in so that it is walked only along its flight"))
    return out


def stair_terrain(grid: GridMap, cell: Cell, nxt: Cell) -> str:
    """The action game's ``terrain`` input for the coarse move ``cell -> nxt``
    (specs/action.ltl): ``down_here``/``up_here`` when ``cell`` is a stair cell whose flight
    descends/rises along the move, ``down_ahead``/``up_ahead`` when ``nxt`` is one, else
    ``flat`` (also for a stair cell that joins no two levels, which is built flat)."""
    for stair, suffix in ((cell, "here"), (nxt, "ahead")):
        if stair in grid.stairs:
            flight = stair_flight_of(grid, stair)
            if flight is None:
                return "flat"
            high, _ = flight
            behind = (stair[0] - (nxt[0] - cell[0]), stair[1] - (nxt[1] - cell[1]))  # one cell back along the move
            return f"down_{suffix}" if high == behind else f"up_{suffix}"
    return "flat"


def stair_steps(grid: GridMap, cell: Cell, rise: float = RISE, fine: int = FINE_CELLS) -> tuple[StairStep, ...]:
    """The treads of the stair cell ``cell`` (see the module docstring); () if it joins no two
    levels.  Raises ValueError when the height difference is not a whole number of risers."""
    flight = stair_flight_of(grid, cell)
    if flight is None:
        return ()
    high, low = flight
    h_high, h_low = grid.height(high), grid.height(low)
    risers = round((h_high - h_low) / rise)
    if not math.isclose(risers * rise, h_high - h_low, abs_tol=1e-9):
        raise ValueError(f"stair {grid.value_name(cell)}: {h_high - h_low:.3f} m is not a whole number "
                         f"of {rise} m risers")
    towards = next(d for d, (ddr, ddc) in CARDINAL.items() if (high[0] + ddr, high[1] + ddc) == cell)
    yaw = _YAW[towards]  # walking down: from the high neighbour through the cell
    s = grid.cell_size
    cx, cy = grid.centre(cell)
    # the cell's edge, rounded to 1 nm so that the first tread starts exactly where the floor ends
    start = (round(cx - math.cos(yaw) * s / 2, 9), round(cy - math.sin(yaw) * s / 2, 9))
    widths = tread_widths(risers, fine)
    tops = [h_high - k * rise for k in range(risers)]  # the last tread is the low floor itself
    steps: list[StairStep] = []
    offset = 0.0
    for width, top in zip(widths, tops):
        depth = width * s / fine
        p0 = (round(start[0] + math.cos(yaw) * offset, 9), round(start[1] + math.sin(yaw) * offset, 9))
        steps.extend(stair_flight(p0, yaw, width=s, depth=depth, tops=(top,)))
        offset += depth
    return tuple(steps)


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
