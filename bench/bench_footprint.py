"""The action game's plays against the worst-case corridor: every play the action automaton has
(every input valuation, every initial state), placed in a 5 x 5 floor on which only the current
cell and the requested one are free, measured with sim/clearance.py (Cassie's 0.30 m body
half-width, the feet standing and swinging).  A play that touches there can touch a wall on some
map: the executor (sim.motion.choose_play) then has to find another play of the same inputs, and
an input with no clear play at all is one the action game itself must rule out
(/work/notes/walls-to-stairs2.md).  Prints the counts, the touching plays by their end offset and
the inputs with no clear play.  Then the footing of the plays onto a flight (:func:`stair_footing`:
every play east from r2c3 onto patrol's stair r2c4, which descends east, checked with
sim/footing.py and sim/clearance.py).  ``--quick``: only the straight plays heading west, no
stair."""

from __future__ import annotations

import collections
import time

CELL = 2.7


def corridor(request: str):
    """The 5 x 5 :class:`sim.plan.Terrain` on which only (2, 2) and its ``request`` neighbour are free."""
    from compiler.maps import CARDINAL
    from sim.plan import Terrain

    dr, dc = CARDINAL[request]
    free = {(2, 2), (2 + dr, 2 + dc)}
    return Terrain.flat(5, 5, cell_size=CELL, obstacles=frozenset(
        (r, c) for r in range(5) for c in range(5) if (r, c) not in free))


def corridor_clearance(game, play, inputs: dict) -> dict:
    """check_clearance of ``play`` (a play of ``game`` for ``inputs``) started in cell (2, 2) of
    :func:`corridor`."""
    from sim.clearance import check_clearance
    from sim.motion import move_segment, segment_plan

    terrain = corridor(str(inputs["request"]))
    seg, _ = move_segment(game, terrain.cell_center((2, 2)), CELL, 0.0, str(inputs["request"]), str(inputs["from"]),
                          str(inputs["terrain"]), 0.0, int(inputs.get("offset", 0)),
                          str(inputs["foot"]) if "foot" in inputs else None, None, play)
    return check_clearance(segment_plan(seg), terrain)


def stair_footing(game) -> tuple[int, int, int, int]:
    """Every play of the action automaton east onto a descending flight (terrain ``down_ahead``,
    every entry heading, offset and foot), started at the fine start point in r2c3 of
    tests/missions/specs/patrol.ltl (its stair r2c4 descends east, walls r1c4 and r3c4 beside
    it): (plays, plays with a footing error, inputs, inputs with no play both on the ground and
    clear of the walls)."""
    from bench.common import REPO
    from sim.clearance import check_clearance
    from sim.footing import check_footing
    from sim.mission import load_mission
    from sim.motion import move_segment, segment_plan

    terrain = load_mission(str(REPO / "tests" / "missions" / "specs" / "patrol.ltl")).terrain()
    centre, z0 = terrain.cell_center((2, 3)), terrain.ground_height((2, 3))
    plays = bad = inputs = stuck = 0
    for inp in game.input_combinations():
        if str(inp["request"]) != "east" or str(inp["terrain"]) != "down_ahead":
            continue
        args_ = ("east", str(inp["from"]), "down_ahead", int(inp.get("offset", 0)),
                 str(inp["foot"]) if "foot" in inp else None)
        inputs += 1
        sound = False
        for play in game.plays(*args_):
            seg, _ = move_segment(game, centre, CELL, z0, *args_[:3], 0.0, *args_[3:], None, play)
            plan = segment_plan(seg)
            errors = check_footing(plan, terrain)["footing_errors"]
            plays += 1
            bad += errors > 0
            sound = sound or (errors == 0 and check_clearance(plan, terrain)["static_contacts"] == 0)
        stuck += not sound
    return plays, bad, inputs, stuck


def main(args) -> int:
    from bench.common import REPO
    from sim.automata_io import ensure_automaton
    from sim.motion import ActionGame, end_offset

    spec = str(REPO / "specs" / "action.ltl")
    game = ActionGame.load(spec, ensure_automaton(spec))
    start = time.process_time()
    inputs = game.input_combinations()
    if getattr(args, "quick", False):
        inputs = [i for i in inputs if str(i["request"]) == str(i["from"]) == "west"]
    plays = touching = 0
    by_end: collections.Counter = collections.Counter()
    no_clear = []
    for inp in inputs:
        args_ = (str(inp["request"]), str(inp["from"]), str(inp["terrain"]), int(inp.get("offset", 0)),
                 str(inp["foot"]) if "foot" in inp else None)
        clear = []
        for play in game.plays(*args_):
            r = corridor_clearance(game, play, inp)
            plays += 1
            bad = r["static_contacts"] > 0
            touching += bad
            by_end[abs(end_offset(play, args_[0])), bad] += 1
            clear.append(round(r["min_static_clearance"], 3))
        if all(c < 0 for c in clear):
            no_clear.append((args_, clear))
    print(f"bench_footprint: {len(inputs)} inputs, {plays} plays; {touching} plays touch the worst-case corridor; "
          f"{len(no_clear)} inputs with no clear play ({time.process_time() - start:.1f} s CPU)")
    for end in sorted({e for e, _ in by_end}):
        print(f"  |end offset| {end:2d}: {by_end[end, True]} of {by_end[end, True] + by_end[end, False]} touch")
    for args_, clear in no_clear:
        print("  no clear play: request={} from={} terrain={} offset={} foot={}".format(*args_)
              + f"; clearances {clear} m")
    if not getattr(args, "quick", False):
        start = time.process_time()
        plays, bad, n_inputs, stuck = stair_footing(game)
        print(f"bench_footprint: onto patrol's stair r2c4 (east, descending): {n_inputs} inputs, {plays} plays; "
              f"{bad} plays with a footing error; {stuck} inputs with no play on the ground and clear of the walls "
              f"({time.process_time() - start:.1f} s CPU)")
    return 0
