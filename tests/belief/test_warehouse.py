"""specs/warehouse.ltl (docs/belief.md "A larger world") compiles, fast, to the
documented world: 22 x 10 coarse cells, one stair cell, four rooms, corners hidden behind walls,
and an obstacle confined to the east side whose belief has exactly one value per cell it may
occupy plus one per non-empty set of its two regions (the size that keeps synthesis fast).
Synthesis itself (~11 s CPU) is not run here: automata/warehouse.gka is its committed result,
re-made by `make synth SPEC=specs/warehouse.ltl`."""

from __future__ import annotations

from pathlib import Path

import pytest

from compiler.api import compile_spec

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def warehouse():
    return compile_spec(str(REPO / "specs" / "warehouse.ltl"))


def test_world_is_large_with_stairs_rooms_and_hidden_corners(warehouse):
    grid = warehouse.maps["floor"]
    assert (grid.rows, grid.cols) == (10, 22)
    assert grid.stairs == {(4, 6)}
    # the stair cell is the only way between the floors: column 6 is wall elsewhere
    assert all((r, 6) not in grid.free_cells for r in range(10) if r != 4)
    # the upper floor is one flight up: two 0.1 m risers, 0.2 m (docs/sim.md, "Stairs and floors")
    assert {grid.height(c) for c in grid.free_cells if c[1] < 6} == {0.2}
    assert {grid.height(c) for c in grid.free_cells if c[1] > 6} == {0.0}
    # hidden corners, within the 4-cell range but behind the wall r3c17-r6c17
    assert grid.names["dropoff"] == (1, 20)
    assert not grid.visible((4, 16), (4, 19), 4)
    assert not grid.visible((2, 16), (4, 18), 4)
    assert grid.visible((2, 16), (2, 19), 4)           # the same distance in the open bay


def test_belief_is_confined_to_the_east_side(warehouse):
    grid = warehouse.maps["floor"]
    belief = next(v for v in warehouse.structured.inputs if v.name == "obstacle")
    zone = (grid.regions["corridor"] | grid.regions["east_bay"]) & frozenset(grid.free_cells)
    assert len(zone) == 74
    assert len(belief.value_names) == len(zone) + 3     # seen at a cell, or hidden in {c}, {e}, {c, e}
    # fewer than half the draft's 214 values (obstacle anywhere, five regions)
    assert len(belief.value_names) < 214 / 2
