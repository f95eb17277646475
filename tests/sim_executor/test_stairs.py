"""Stairs in any of the four directions, up or down: the action game's terrain input
(sim.terrain.stair_terrain), the spec's height model (specs/action.ltl) against the geometry
MuJoCo builds (sim.terrain.terrain_from_grid), the contract's stair rules, and the footing check
(sim.footing) made to fire."""

from __future__ import annotations

from functools import lru_cache

import pytest

from compiler.maps import GridMap
from sim.terrain import FINE_CELLS, stair_problems, stair_terrain, terrain_from_grid

SIZE = 2.7
HEIGHTS = {"h": 0.2, "l": 0.0, "^": 0.1, "#": 0.0}
#: Half the length of Cassie's sole in fine cells (sim.footing.SOLE_HALF_LENGTH = 0.10 m).
SOLE = 0.10 / (SIZE / FINE_CELLS)


def _grid(high: str) -> GridMap:
    """A 3 x 3 map whose centre (1, 1) is a stair cell walled in on two sides, its ``high``
    neighbour 0.2 m above the opposite one."""
    if high in ("west", "east"):
        layout = [".#.", ".^.", ".#."]
        side = "h#l" if high == "west" else "l#h"
        heights = [side, side.replace("#", "^"), side]
    else:
        layout = ["...", "#^#", "..."]
        top, bottom = ("hhh", "lll") if high == "north" else ("lll", "hhh")
        heights = [top, "#^#", bottom]
    return GridMap.from_ascii(layout, cell_size=SIZE).with_heights(heights, HEIGHTS)


STEP = {"north": (-1, 0), "south": (1, 0), "east": (0, 1), "west": (0, -1)}
OPPOSITE = {"north": "south", "south": "north", "east": "west", "west": "east"}


@pytest.mark.parametrize("high", ["west", "east", "north", "south"])
def test_the_terrain_input_names_where_the_flight_is_and_which_way_it_goes(high):
    grid = _grid(high)
    stair = (1, 1)
    down = OPPOSITE[high]  # walking away from the high side goes down
    for d in (down, high):
        dr, dc = STEP[d]
        behind, ahead = (1 - dr, 1 - dc), (1 + dr, 1 + dc)
        way = "down" if d == down else "up"
        assert stair_terrain(grid, stair, ahead) == f"{way}_here"
        assert stair_terrain(grid, behind, stair) == f"{way}_ahead"
        assert stair_terrain(grid, behind, behind) == "flat"
    assert not stair_problems(grid)


@lru_cache(maxsize=1)
def _height_clauses():
    """The SYS_TRANS clauses of specs/action.ltl that give a step its height or keep a
    keyframe off a riser (their source lines read `crossing` or `near_riser(`), parsed."""
    from compiler.api import compile_spec
    from compiler.structured import Scope, parse_formula

    compiled = compile_spec("specs/action.ltl")
    s = compiled.structured
    scope = Scope(s.inputs, s.outputs)
    lines = {p: text.splitlines() for p, text in dict(compiled.sources).items()}
    picked = []
    for c in s.sys_trans:
        path, line, _ = c.origin
        text = lines[path][line - 1]
        if text.startswith("guarantee") and ("crossing" in text or "near_riser(" in text):
            picked.append(parse_formula(c.text, scope, "SYS_TRANS"))
    assert len(picked) == 3
    return picked, scope, {v.name: v for v in list(s.inputs) + list(s.outputs)}


def _raw(var, value):
    return {n: k for k, n in var.value_names.items()}[value] if var.value_names else int(value)


def _allowed_heights(request, terrain, a, b):
    """The step heights the spec allows for a straight step from fine position ``a`` to ``b``
    (fx, fy) towards ``request`` over ``terrain`` (every other variable 0)."""
    from compiler.structured import evaluate

    trees, scope, vars_ = _height_clauses()
    out = []
    for h in ("down2", "down1", "flat", "up1", "up2"):
        values = {n: 0 for n in vars_} | {f"{n}'": 0 for n in vars_}
        values.update({"request": _raw(vars_["request"], request), "request'": _raw(vars_["request"], request),
                       "terrain": _raw(vars_["terrain"], terrain), "terrain'": _raw(vars_["terrain"], terrain),
                       "step_height": _raw(vars_["step_height"], h),
                       "fx": a[0], "fy": a[1], "fx'": b[0], "fy'": b[1]})
        if all(evaluate(t, values, scope) for t in trees):
            out.append(h)
    return out


@pytest.mark.parametrize("high", ["west", "east", "north", "south"])
def test_the_spec_height_model_is_the_geometry_mujoco_builds(high):
    """Independent truth: the treads sim/terrain.py builds (MuJoCo's boxes).  For every move
    over the stair cell in both directions, every straight step of 2-4 fine cells along the
    travel line is allowed exactly the ground's height change, and a keyframe is refused exactly
    where a 0.10 m sole would stand on two treads."""
    grid = _grid(high)
    terrain = terrain_from_grid(grid)
    fine = SIZE / FINE_CELLS
    down = OPPOSITE[high]
    names = {-2: "down2", -1: "down1", 0: "flat", 1: "up1", 2: "up2"}  # 0.1 m levels
    for d in (down, high):
        dr, dc = STEP[d]
        for where in ("here", "ahead"):
            cell = (1, 1) if where == "here" else (1 - dr, 1 - dc)  # the play's current cell
            cx, cy = terrain.cell_center(cell)
            ux, uy = dc, -dr  # the travel direction in the world (north = +y)
            way = "down" if d == down else "up"

            def fine_pos(u):  # fine (fx, fy) of the point u fine cells along the travel line from the centre
                return (39 + ux * u, 39 + uy * u)

            def ground(u):
                return terrain.height_at(cx + ux * u * fine, cy + uy * u * fine)

            def straddles(u):  # the sole at u reaches over a riser
                return abs(ground(u - SOLE) - ground(u + SOLE)) > 1e-9

            checked = refused = 0
            for n in (2, 3, 4):
                for u in range(0, 27 - n):  # a play walks from this cell's centre to the next one's
                    a, b = fine_pos(u), fine_pos(u + n)
                    allowed = _allowed_heights(d, f"{way}_{where}", a, b)
                    if straddles(u + n):
                        assert allowed == [], (d, where, u, n, allowed)
                        refused += 1
                        continue
                    rise = round((ground(u + n) - ground(u)) / 0.1)  # levels of 0.1 m
                    assert allowed == [names[rise]], (d, where, u, n, allowed, rise)
                    checked += 1
            # one riser on the way: 3.5 fine cells past the centre (here; the one 3.5 before it is
            # behind the start) or 3.5 before the next cell's centre (ahead; the other is beyond
            # the end), the sole straddling it from 3 and 4 (here) or 22 and 23 (ahead) fine
            # cells on: 2 + 2 + 1 keyframes refused for n = 2, 3, 4 (here), 2 + 2 + 2 (ahead)
            assert checked > 50 and refused == (5 if where == "here" else 6)


def test_the_treads_are_where_the_game_puts_the_risers_from_either_end():
    """Two risers of 0.1 m, half-way between fine positions, 3.5 fine cells either side of the
    cell's centre, the same walked either way: u = 9.5 and 16.5 fine cells from the back edge
    (specs/action.ltl)."""
    grid = _grid("west")
    terrain = terrain_from_grid(grid)
    fine = SIZE / FINE_CELLS
    x0, y = SIZE, terrain.cell_center((1, 1))[1]
    for u, expected in ((0.1, 0.2), (9.4, 0.2), (9.6, 0.1), (16.4, 0.1), (16.6, 0.0), (25.9, 0.0)):
        assert terrain.height_at(x0 + u * fine, y) == pytest.approx(expected), u
        assert terrain.height_at(x0 + (FINE_CELLS - u) * fine, y) == pytest.approx(0.2 - expected), u


def test_stair_problems_name_what_the_action_game_cannot_walk():
    open_side = GridMap.from_ascii(["...", ".^.", "..."], cell_size=SIZE).with_heights(
        ["hhh", "h^l", "lll"], HEIGHTS)
    (cell, _), *_ = stair_problems(open_side)
    assert cell == (1, 1)
    assert "entered from the side" in " ".join(m for _, m in stair_problems(open_side))
    tall = _grid("west").with_heights(["h#l", "h^l", "h#l"], {**HEIGHTS, "h": 0.4})
    assert any("0.40 m apart" in m for _, m in stair_problems(tall))
    level = _grid("west").with_heights(["l#l", "l^l", "l#l"], HEIGHTS)
    assert any("joins no two" in m for _, m in stair_problems(level))
    double = GridMap.from_ascii([".##.", ".^^.", ".##."], cell_size=SIZE).with_heights(
        ["h##l", "h^^l", "h##l"], {**HEIGHTS, "h": 0.4})
    assert any("another stair cell" in m for _, m in stair_problems(double))


#: Navigation steps of the bundled run (seed 0, adversarial, patience 2) until it has walked onto
#: the stair and off it eastward.
STEPS_TO_STAIR = 40


def test_the_footing_check_fires_when_the_game_is_told_the_wrong_ground(monkeypatch):
    """The bundled run walks onto the stair and down it; with the action game told the flight
    rises, or that the move onto it is flat (main's defect before the terrain rework), its
    footholds leave the treads MuJoCo builds, and the footing check counts every one as a
    violation."""
    import sim.motion as motion
    from sim.episode import _loaded
    from sim.navigation import NavigationExecutor
    from sim.obstacle import ObstaclePolicy

    mission, nav = _loaded("specs/pickup.ltl", "automata/pickup.gka")
    layer = motion.MotionLayer.load("specs/action.ltl")
    run = NavigationExecutor(mission, nav, ObstaclePolicy(mission.belief, "adversarial", 0, patience=2)).run(STEPS_TO_STAIR)
    ok = layer.check_run(mission, run)
    assert {"down_ahead east", "down_here east"} <= set(ok["terrain_moves"]), ok["terrain_moves"]
    assert ok["footing_errors"] == 0 and ok["violations"] == 0, ok["details"]
    real = motion.terrain_of
    for wrong in ({"down_here": "up_here", "down_ahead": "up_ahead"}, {"down_ahead": "flat"}):
        monkeypatch.setattr(motion, "terrain_of", lambda *a, w=wrong: w.get(real(*a), real(*a)))
        m = layer.check_run(mission, run)
        assert m["footing_errors"] > 0 and m["violations"] >= m["footing_errors"], (wrong, m["details"])
