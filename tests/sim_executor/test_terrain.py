"""The MuJoCo terrain read off a spec's map: rooms, walls, and the stair flight."""

import pytest

from compiler.maps import GridMap
from sim.terrain import FINE_CELLS, stair_steps, terrain_from_grid, tread_widths

# two rooms (0.2 m west, 0.0 m east) joined by a stair cell '^' in a wall
GRID = (GridMap.from_ascii(["..#..", "..^..", "..#.."], cell_size=2.6)
        .with_heights(["hh#ll", "hh^ll", "hh#ll"], {"h": 0.2, "l": 0.0, "^": 0.1, "#": 0.0}))


def test_tread_widths_cover_the_cell():
    # the action planner's stair: two risers 3.5 fine cells either side of the centre
    assert tread_widths(2) == [9.5, 7, 9.5] and sum(tread_widths(2)) == FINE_CELLS
    # otherwise equal treads, the first and the last sharing the remainder (a symmetric flight)
    assert tread_widths(4) == [5.5, 5, 5, 5, 5.5] and sum(tread_widths(4)) == FINE_CELLS
    assert tread_widths(1, fine=10) == [5, 5]
    assert tread_widths(2, fine=10) == [3.5, 3, 3.5]


def test_stair_descends_in_risers_from_the_high_side():
    t = terrain_from_grid(GRID)
    fine = 2.6 / FINE_CELLS
    y = t.cell_center((1, 2))[1]
    x0 = 2 * 2.6
    # sample a quarter into each fine cell across the stair cell, west to east (the risers stand
    # half-way through the fine cells 9 and 16)
    heights = [round(t.height_at(x0 + (i + 0.25) * fine, y), 6) for i in range(FINE_CELLS)]
    expected = [0.2] * 10 + [0.1] * 7 + [0.0] * 9
    assert heights == expected
    assert t.ground[1][0] == 0.2 and t.ground[1][4] == 0.0
    assert (0, 2) in t.obstacles and (1, 2) not in t.obstacles


def test_uneven_height_difference_is_rejected():
    bad = GRID.with_heights(["hh#ll", "hh^ll", "hh#ll"], {"h": 0.15, "l": 0.0, "^": 0.1, "#": 0.0})
    with pytest.raises(ValueError, match="whole number"):
        stair_steps(bad, (1, 2))
