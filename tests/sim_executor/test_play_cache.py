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


def _corridor():
    free = {(2, 2), (2, 1), (1, 1)}  # west from r2c2, then north: the plays differ in clearance
    return Terrain.flat(5, 5, cell_size=S, obstacles=frozenset(
        (r, c) for r in range(5) for c in range(5) if (r, c) not in free))


def test_the_segment_taken_is_move_segments_of_that_play_at_t0(game):
    """choose_play builds each candidate's segment once at t = 0 and shifts the one it takes
    to t0: the same arrays, bit for bit, as move_segment of that play at t0."""
    import numpy as np

    from sim.motion import choose_play, move_segment

    terrain = _corridor()
    centre = terrain.cell_center((2, 2))
    start = (centre[0] + 0.123456789, centre[1] - 0.3)
    then = ((tuple(float(v) for v in terrain.cell_center((2, 1))), 0.0, "north", "west", "flat"),)
    seg, play = choose_play(game, terrain, centre, S, 0.0, "west", "west", "flat", 123.456, 11, "left",
                            start=start, then=then)
    ref, _ = move_segment(game, centre, S, 0.0, "west", "west", "flat", 123.456, 11, "left", start, play)
    for name in ("t", "com", "com_vel", "heading", "footholds", "foot_times"):
        assert np.array_equal(getattr(seg, name), getattr(ref, name)), name
    assert (seg.duration, seg.rest_foot, seg.origin, seg.foot_sides) == (ref.duration, ref.rest_foot, ref.origin,
                                                                         ref.foot_sides)


def test_bounded_caches_make_the_same_choices(game):
    """choose_play's caches hold at most their maxsize entries, least recently used dropped;
    with room for only two entries each the choices along a walk are the unbounded ones."""
    from sim.motion import BoundedCache, choose_play, end_offset

    terrain = _corridor()
    centre = terrain.cell_center((2, 2))
    starts = [(centre[0] + 0.1 * k, centre[1] - 0.05 * k) for k in range(4)]
    then = ((tuple(float(v) for v in terrain.cell_center((2, 1))), 0.0, "north", "west", "flat"),)

    def choices():
        out = []
        for offset in (0, 9, 11):
            for start in starts:
                _, play = choose_play(game, terrain, centre, S, 0.0, "west", "west", "flat", 0.0, offset, "left",
                                      start=start, then=then)
                out.append((play, end_offset(play, "west")))
        return out

    saved = game._chosen, game._clear, game._depth
    try:
        game._chosen, game._clear, game._depth = BoundedCache(10**6), BoundedCache(10**6), BoundedCache(10**6)
        unbounded = choices()
        game._chosen, game._clear, game._depth = BoundedCache(2), BoundedCache(2), BoundedCache(2)
        bounded = choices()
        assert max(len(game._chosen), len(game._clear), len(game._depth)) == 2
    finally:
        game._chosen, game._clear, game._depth = saved
    assert bounded == unbounded
    assert len({p for p, _ in unbounded}) > 1  # the walk does choose among plays


def test_a_bounded_cache_drops_the_least_recently_used():
    from sim.motion import BoundedCache

    c = BoundedCache(2)
    c.store("a", 1), c.store("b", 2)
    assert c.lookup("a") == 1  # "a" is now the more recent
    c.store("c", 3)
    assert list(c) == ["a", "c"] and c.lookup("b", "gone") == "gone"
