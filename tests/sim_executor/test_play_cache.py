"""choose_play's cache (sim/motion.py) is keyed on the exact start, centre and ground height:
two starts closer than any rounding get a choice each, the same as a fresh cache gives."""

from __future__ import annotations

import pytest

from sim.plan import Terrain
from synthesis import read_automaton

S = 2.7


@pytest.fixture(scope="module")
def game():
    from sim.motion import ActionGame

    return ActionGame.load("specs/action.ltl", read_automaton("automata/action.gka"))


def test_starts_a_hair_apart_are_chosen_for_apart(game):
    from sim.motion import choose_play

    # a corridor west from r2c2 (all else walls): the plays differ in clearance there
    free = {(2, 2), (2, 1)}
    terrain = Terrain.flat(5, 5, cell_size=S, obstacles=frozenset(
        (r, c) for r in range(5) for c in range(5) if (r, c) not in free))
    centre = terrain.cell_center((2, 2))
    start = (centre[0] + 0.123456789, centre[1] - 0.3)
    near = (start[0] + 3e-7, start[1])  # the same to 6 decimals
    args = (S, 0.0, "west", "west", "flat", 0.0, 11, "left")
    game._chosen.clear()
    a = choose_play(game, terrain, centre, *args, start=start)
    b = choose_play(game, terrain, centre, *args, start=near)
    assert len(game._chosen) == 2  # one choice per exact start
    assert tuple(b[0].origin[:2]) == pytest.approx(near, abs=1e-12)
    chosen = dict(game._chosen)
    game._chosen.clear()  # a fresh cache makes the same choices
    assert choose_play(game, terrain, centre, *args, start=near)[1] == b[1]
    assert choose_play(game, terrain, centre, *args, start=start)[1] == a[1]
    assert game._chosen == chosen
