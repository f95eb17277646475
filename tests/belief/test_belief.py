"""The belief abstraction (compiler/belief.py) against brute force on small maps.

Independent truths:
- succ_b recomputed from its definition (Sec. IV-E) cell by cell, with GridMap.visible and the
  grid's raw adjacency, not with any helper of compiler/belief.py;
- soundness against the exact knowledge set (the subset construction over the obstacle's true
  cell and the robot's observations) along random runs;
- the set of reachable (belief, robot cell) pairs recomputed by a separate breadth-first search
  over the brute-force successor function;
- the emitted structuredslugs text evaluated with the backend's reference evaluator.
"""

from __future__ import annotations

import random

import pytest

from compiler.belief import BeliefModel, emit_belief
from compiler.diagnostics import SpecError
from compiler.maps import GridMap
from compiler.structured import Scope, Variable, evaluate, parse_formula

ROWS = ["....#..",
        ".#..#..",
        "......#",
        "..#....",
        "..#...."]
REGIONS = ["aabb#cc",
           "a#bb#cc",
           "aabbdd#",
           "ee#dddd",
           "ee#ffff"]


def small(track=True, rng=2.0, robot=(0, 0), obstacle=(4, 6)):
    grid = GridMap.from_ascii(ROWS).with_regions(REGIONS)
    return BeliefModel(grid, rng, robot, obstacle, track=track)


# ----------------------------------------------------------------- brute force
def region_name(m, cell):
    return next(name for name, cells in m.partition if cell in cells)


def bf_possible(m, b, r):
    g = m.grid
    out = set()
    for o in g.cells:
        if o in g.obstacles:
            continue
        if isinstance(b, tuple):
            if o == b:
                out.add(o)
        elif region_name(m, o) in b and not g.visible(r, o, m.range):
            out.add(o)
    return out


def bf_succ(m, b, r, r2):
    g = m.grid
    nxt = set()
    for o in bf_possible(m, b, r):
        for o2 in g.cells:
            if o2 in g.obstacles or abs(o2[0] - o[0]) + abs(o2[1] - o[1]) > 1:
                continue
            if r2 == r and o2 == r:
                continue  # assumption (a)
            nxt.add(o2)
    seen = {c for c in nxt if g.visible(r2, c, m.range)}
    hidden = nxt - seen
    out = set(seen)
    if hidden:
        out.add(frozenset(region_name(m, c) for c in hidden))
    return out


def bf_reachable(m):
    g = m.grid
    o0, r0 = m.obstacle_start, m.robot_start
    b0 = o0 if g.visible(r0, o0, m.range) else frozenset({region_name(m, o0)})
    pairs, todo = {(b0, r0)}, [(b0, r0)]
    while todo:
        b, r = todo.pop()
        moves = [r] + [n for n in g.cells if g.adjacent(r, n) and n not in g.obstacles]
        for r2 in moves:
            reach = set().union(*({c for c in g.cells if c not in g.obstacles and abs(c[0] - o[0]) + abs(c[1] - o[1]) <= 1}
                                  for o in bf_possible(m, b, r))) if bf_possible(m, b, r) else set()
            if r2 != r and r2 in reach:
                continue  # the collision rule
            for b2 in bf_succ(m, b, r, r2):
                if (b2, r2) not in pairs:
                    pairs.add((b2, r2))
                    todo.append((b2, r2))
    return pairs


# ----------------------------------------------------------------- tests
@pytest.mark.parametrize("track", [True, False])
def test_succ_matches_brute_force(track):
    m = small(track)
    reach = m.reachable
    assert reach.transitions, "nothing explored"
    for (b, r, r2), succ in reach.transitions.items():
        assert set(succ) == bf_succ(m, b, r, r2), (b, r, r2)


@pytest.mark.parametrize("track,rng", [(True, 2.0), (False, 2.0), (True, 3.0), (True, 1.0)])
def test_reachable_pairs_match_independent_search(track, rng):
    m = small(track, rng)
    assert m.reachable.pairs == bf_reachable(m)
    # only reachable beliefs are encoded, each exactly once
    values = m.reachable.values
    assert len(set(values)) == len(values)
    assert set(values) == {b for b, _ in m.reachable.pairs}


def test_encoding_stays_small_and_nobelief_has_one_hidden_value():
    tracked, untracked = small(True), small(False)
    free = len(tracked.grid.free_cells)
    n_regions = len(tracked.partition)
    assert len(tracked.reachable.values) < free + 2 ** n_regions - 1  # strictly fewer than |L_o + P(P_e)|
    hidden = [b for b in untracked.reachable.values if not isinstance(b, tuple)]
    assert len(hidden) == 1 and untracked.value_name(hidden[0]) == "hidden"
    assert untracked.poss(hidden[0], (0, 0)) == {c for c in untracked.grid.free_cells
                                                 if not untracked.grid.visible((0, 0), c, 2.0)}


def exact_step(m, knowledge, r, r2, true_next):
    """The exact knowledge set after one step: every cell consistent with the observation."""
    g = m.grid
    nxt = set()
    for o in knowledge:
        for o2 in m.moves(o):
            if not (r2 == r and o2 == r):
                nxt.add(o2)
    if g.visible(r2, true_next, m.range):
        return {true_next}
    return {c for c in nxt if not g.visible(r2, c, m.range)}


@pytest.mark.parametrize("seed", range(6))
def test_belief_over_approximates_exact_knowledge_on_random_runs(seed):
    rnd = random.Random(seed)
    m = small(True, 2.0)
    reach = m.reachable
    r, o = m.robot_start, m.obstacle_start
    b = m.initial_belief()
    knowledge = {o}
    for _ in range(60):
        safe = [n for n in m.robot_moves(r) if m.safe_move(b, r, n)]
        r2 = rnd.choice(safe)
        options = [n for n in m.moves(o) if not (r2 == r and n == r)]
        o2 = rnd.choice(options)
        assert o2 != r2 or r2 == r, "the collision rule let the robot walk into the obstacle"
        knowledge = exact_step(m, knowledge, r, r2, o2)
        succ = reach.transitions[(b, r, r2)]
        b2 = o2 if m.grid.visible(r2, o2, m.range) else next(s for s in succ if not isinstance(s, tuple))
        assert b2 in succ
        assert (b2, r2) in reach.pairs
        assert o2 in m.poss(b2, r2) and knowledge <= m.poss(b2, r2)
        r, o, b = r2, o2, b2


def test_emitted_text_means_succ_b():
    m = small(True, 2.0)
    em = emit_belief(m, belief="ob", robot="rb", cell_value=m.grid.index)
    cells = Variable("rb", "int", 0, m.grid.rows * m.grid.cols - 1)
    scope = Scope([em.variable, cells], [])
    trees = [parse_formula(t, scope, "ENV_TRANS") for t in em.env_trans]
    reach = em.reachable
    rnd = random.Random(1)
    items = sorted(reach.transitions.items(), key=repr)
    for (b, r, r2), succ in rnd.sample(items, 60):
        for b2 in reach.values:
            values = {"ob": reach.index[b], "rb": m.grid.index(r), "ob'": reach.index[b2], "rb'": m.grid.index(r2)}
            assert all(evaluate(t, values) for t in trees) == (b2 in succ)
    init = parse_formula(em.env_init[0], scope, "ENV_INIT")
    assert evaluate(init, {"ob": reach.index[m.initial_belief()]})
    # may_reach(c) is exactly "c in N(b, r, moving)" on reachable pairs
    f = parse_formula(em.may_reach((2, 3)), scope, "SYS_TRANS")
    for b, r in sorted(reach.pairs, key=repr)[:80]:
        values = {"ob": reach.index[b], "rb": m.grid.index(r)}
        near = any(abs(o[0] - 2) + abs(o[1] - 3) <= 1 for o in bf_possible(m, b, r))
        assert evaluate(f, values) == near


def test_emission_is_deterministic():
    a = emit_belief(small(True, 2.0))
    b = emit_belief(small(True, 2.0))
    assert a.env_trans == b.env_trans and a.variable == b.variable


def test_closest_counts_obstacle_steps_around_walls():
    m = small(True, 2.0)
    # obstacle seen at r0c5 (beyond the wall r0c4-r1c4): 6 steps around via r2c4, not Manhattan 2
    assert m.closest((0, 5), (0, 3)) == 6
    assert m.closest((0, 3), (0, 3)) == 0


def test_bad_declarations_are_located():
    grid = GridMap.from_ascii(ROWS).with_regions(REGIONS)
    with pytest.raises(SpecError) as err:
        BeliefModel(grid, 2.0, (1, 1), (0, 0), regions=(("x", frozenset({(0, 0)})),),
                    where=("s.ltl", 7, 3)).reachable
    msgs = [d.message for d in err.value.diagnostics]
    assert all(d.line == 7 for d in err.value.diagnostics)
    assert any("do not cover" in s for s in msgs) and any("robot start" in s for s in msgs)
