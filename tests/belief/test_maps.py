"""GridMap (compiler/maps.py): ASCII reading, located errors, geometry, line of sight.

Line of sight is checked against an independent formulation: the separating-axis test for a
segment and an axis-aligned square (bounding boxes overlap, and the square's corners are not
all strictly on one side of the line), in integer arithmetic on doubled coordinates.
"""

from __future__ import annotations

import itertools

import pytest

from compiler.diagnostics import SpecError
from compiler.maps import GridMap, Origin

ROWS = [
    "..#..",
    ".#...",
    "..^.G",
]


def test_layout_cells_and_marks():
    g = GridMap.from_ascii(ROWS, cell_size=2.7)
    assert (g.rows, g.cols, g.cell_size) == (3, 5, 2.7)
    assert g.obstacles == {(0, 2), (1, 1)}
    assert g.stairs == {(2, 2)}
    assert g.marks == {"G": ((2, 4),)}
    assert len(g.free_cells) == 13
    assert g.is_free((2, 2)) and not g.is_free((1, 1)) and not g.is_free((3, 0))
    assert g.index((2, 4)) == 14 and g.cell_of(14) == (2, 4)


def test_bad_characters_are_located_all_at_once():
    origin = Origin("m.ltl", ((10, 5), (11, 5)))
    with pytest.raises(SpecError) as err:
        GridMap.from_ascii(["..x?.", "...."], origin=origin)
    heads = [d.headline() for d in err.value.diagnostics]
    assert heads == [
        "m.ltl:10:8: error: unknown map character '?' (expected '.', '#', '^' or a letter)",
        "m.ltl:11:9: error: map row 1 has 4 cells, expected 5",
    ]


def test_heights_regions_names():
    g = GridMap.from_ascii(ROWS).with_heights(["00011", "00011", "00h11"], {"0": 0.4, "h": 0.2, "1": 0.0})
    assert g.height((0, 0)) == 0.4 and g.height((2, 2)) == 0.2 and g.height((2, 4)) == 0.0
    g = g.with_regions(["AA#BB", "A#.BB", "AA.BB"])
    assert list(g.regions) == ["A", "B"]
    assert g.regions["A"] == {(0, 0), (0, 1), (1, 0), (2, 0), (2, 1)}
    assert g.region_of((2, 2)) is None and g.in_region((1, 3), "B")
    g = g.with_names({"goal": "G", "start": (0, 0)})
    assert g.value_name((2, 4)) == "goal" and g.value_name((1, 2)) == "r1c2"
    assert g.lookup("start") == (0, 0) and g.lookup("r2c3") == (2, 3) and g.lookup("r9c9") is None
    with pytest.raises(SpecError) as err:
        g.with_names({"w": (0, 2), "r0c1": (0, 0), "x": "Q"},
                     positions={"w": ("f", 3, 4), "r0c1": ("f", 4, 4), "x": ("f", 5, 4)})
    assert [d.line for d in err.value.diagnostics] == [3, 4, 5]
    with pytest.raises(SpecError):
        g.with_heights(["000", "000", "000"], {"0": 0.0})
    with pytest.raises(SpecError):
        g.with_regions(["A#A..", ".....", "....."])  # region on a wall


def test_adjacency_distance_centre():
    g = GridMap.from_ascii(ROWS, cell_size=2.0)
    assert g.adjacent((0, 0), (0, 1)) and not g.adjacent((0, 0), (1, 1)) and not g.adjacent((0, 0), (0, 0))
    assert g.neighbours((0, 1)) == ((0, 0),)  # E is a wall, S is a wall
    assert g.neighbours((0, 1), free_only=False) == ((0, 2), (1, 1), (0, 0))
    assert g.distance((0, 0), (2, 4)) == 6
    assert g.centre((2, 0)) == (1.0, 1.0) and g.centre((0, 4)) == (9.0, 5.0)


def _meets_closed_square(a, b, s) -> bool:
    # doubled coordinates: centres are odd integers, square corners even
    ax, ay, bx, by = 2 * a[1] + 1, 2 * a[0] + 1, 2 * b[1] + 1, 2 * b[0] + 1
    x0, x1, y0, y1 = 2 * s[1], 2 * s[1] + 2, 2 * s[0], 2 * s[0] + 2
    if max(ax, bx) < x0 or min(ax, bx) > x1 or max(ay, by) < y0 or min(ay, by) > y1:
        return False
    sides = [(bx - ax) * (cy - ay) - (by - ay) * (cx - ax) for cx in (x0, x1) for cy in (y0, y1)]
    return not (all(v > 0 for v in sides) or all(v < 0 for v in sides))


def _visible_reference(g, a, b, rng):
    if (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 > rng * rng:
        return False
    return not any(_meets_closed_square(a, b, w) for w in g.obstacles if w not in (a, b))


def test_visibility_matches_separating_axis_reference():
    rows = ["......#", "..#....", "...#..#", "#......", "...##.."]
    g = GridMap.from_ascii(rows)
    for a, b in itertools.product(g.free_cells, repeat=2):
        for rng in (1, 2.5, 10):
            assert g.visible(a, b, rng) == _visible_reference(g, a, b, rng), (a, b, rng)
            assert g.visible(a, b, rng) == g.visible(b, a, rng)


def test_visibility_hand_cases():
    g = GridMap.from_ascii(["...", ".#.", "..."])
    assert g.visible((0, 0), (0, 2), 5)          # along the top row, above the wall
    assert not g.visible((0, 1), (2, 1), 5)      # straight through the wall
    assert not g.visible((0, 0), (2, 2), 5)      # diagonal through the wall's centre
    assert not g.visible((0, 0), (1, 2), 5)      # grazes the wall's corner: blocked (closed squares)
    assert not g.visible((0, 0), (0, 2), 1.9)    # out of range
    d = GridMap.from_ascii([".#", "#."])
    assert not d.visible((0, 0), (1, 1), 5)      # no peeking through a diagonal crack
