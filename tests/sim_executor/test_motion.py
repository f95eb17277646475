"""The motion layer: psp's plan executed as it is (no blending), consecutive moves joined on
the foot the last stop landed on, the tracking error, the independent re-check (sim.recheck) and
the counters (criterion violation, collision, assumption break) firing on constructed input."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from psp.keyframe import KeyframeAction
from psp.trajectory import plan
from sim.motion import ActionGame, Play, move_segment
from sim.recheck import Footholds, recheck_move
from synthesis import read_automaton

FINE = 2.7 / 26


@pytest.fixture(scope="module")
def game():
    return ActionGame.load("specs/action.ltl", read_automaton("automata/action.gka"))


def _walk(n=6, d=0.4):
    acts = [KeyframeAction(d=d, i_st="left" if i % 2 == 0 else "right", c_stop=i == n - 1) for i in range(n)]
    return plan(acts, yaw=0.0)


def _recheck(traj, shift=(0.0, 0.0)):
    feet = np.asarray(traj.footholds)[:, :2] + np.asarray(shift)
    com = np.asarray(traj.com).copy()
    com[:, :2] += shift
    return recheck_move(traj.t, com, traj.com_vel, traj.apex_times, traj.headings,
                        Footholds(feet, tuple(traj.foot_sides), np.asarray(traj.foot_times)))


def test_concrete_actions_step_the_fine_displacement_along_the_new_heading():
    from psp.keyframe import DiscreteAction

    acts = (DiscreteAction("right", "none", "small"), DiscreteAction("left", "left", "small"))
    play = Play(acts, ((39, 39), (41, 39), (43, 40)), headings=(0, 0, 1))
    d = [a.d for a in play.concrete_actions(2.7)]
    # (2, 0) along east; (2, 1) projected on 22.5 degrees: 2 cos + sin
    assert d[0] == pytest.approx(2 * FINE)
    assert d[1] == pytest.approx((2 * math.cos(math.pi / 8) + math.sin(math.pi / 8)) * FINE)


def test_a_move_is_psps_plan_unchanged_and_its_tracking_error_is_reported(game):
    seg, play = move_segment(game, (1.35, 1.35), 2.7, 0.4, "east", "east", "flat", 10.0, 0, "left")
    traj, _, _ = game.local_plan("east", "east", "flat", 0, "left")
    # no blending: CoM and footholds are psp's, translated to the start point (the fine start)
    assert np.allclose(seg.com - np.asarray(traj.com), [1.35, 1.35, 0.4])
    assert np.allclose(seg.footholds - np.asarray(traj.footholds), [1.35, 1.35, 0.4])
    assert np.allclose(seg.com_vel, traj.com_vel)
    arrival = (1.35 + (play.end[0] - 39) * FINE, 1.35 + (play.end[1] - 39) * FINE)
    assert seg.tracking_error == pytest.approx(math.dist(seg.com[-1, :2], arrival))
    # psp's CoM advances exactly the game's 26 fine cells along the travel line and comes to
    # rest over the stop foot, which is the game's arrival point (one cell right of the line);
    # the stop is complete with the CoM within STOP_OFFSET (1 cm) of that foot in each direction
    assert seg.rest_foot[0] - seg.footholds[0, 0] == pytest.approx(26 * FINE, abs=1e-4)
    assert seg.com[-1, 0] - seg.footholds[0, 0] == pytest.approx(26 * FINE - 0.01, abs=1e-3)
    assert np.allclose(seg.rest_foot[:2], arrival, atol=1e-4)
    assert 0.0099 <= seg.tracking_error <= math.sqrt(2) * 0.01 + 1e-4


def test_the_solvers_vectorised_stop_feet_are_psps_own(game):
    """sim.arrival.stop_feet runs the keyframe policy on many step-length variants at once; row
    by row its stop foot is the one psp.trajectory.plan places (bit for bit)."""
    from sim.arrival import _actions, rest_foot, stop_feet
    from sim.motion import YAW_OF

    for args in [("east", "east", "flat", 0, "left"), ("north", "east", "flat", 8, "right"),
                 ("south", "west", "flat", -9, "left"), ("east", "east", "down_here", 1, "right"),
                 ("north", "east", "up_ahead", 8, "left")]:
        concrete = game.keyframes(*args).concrete_actions(2.7)
        d = np.array([a.d for a in concrete])
        variants = np.stack([d, d + 0.01, d - 0.005])
        feet = stop_feet(concrete, variants, YAW_OF[args[1]])
        for row, lengths in zip(feet, variants):
            traj = plan(_actions(concrete, lengths), yaw=YAW_OF[args[1]])
            assert np.array_equal(row, rest_foot(traj)), args


def test_every_play_stops_on_its_arrival_point_with_lengths_in_their_ranges(game):
    """sim.arrival: for the plays entering eastwards (straight, both turns, the stairs; the other
    headings are these rotated), psp's stop foot is the game's arrival point (the fine positions
    of the play, never the solver's own numbers) to 0.1 mm, and every concrete step length lies
    in its commanded range and within half a fine cell of the game's fine displacement.  psp
    walks a step over a riser of dz at least dz / COM_SLOPE_MAX long (0.5); the risers are 0.1 m,
    so that is 0.2 m, the small range's lower end, and no step is ever cut (with the former
    0.2 m risers a medium one was pinned at 0.4 m; docs/sim.md, "Stairs and floors")."""
    from psp import constants as K
    from sim.arrival import rest_foot

    cases = [c for c in game.input_combinations() if c["from"] == "east" and c["offset"] in (-1, 0, 8, 9)]
    riser_steps = set()
    assert {c["request"] for c in cases} == {"east", "north", "south"} and len(cases) >= 20
    for c in cases:
        traj, play, violations = game.local_plan(c["request"], "east", c["terrain"], c["offset"], c["foot"])
        assert violations == ()
        arrival = ((play.end[0] - play.start[0]) * FINE, (play.end[1] - play.start[1]) * FINE)
        assert math.dist(rest_foot(traj), arrival) < 1e-4, c
        for act, disc, fine in zip(traj.actions, play.actions, play.concrete_actions(2.7)):
            lo, hi = K.STEP_LENGTH_RANGES[disc.step_length.value]
            steep = abs(act.dz_foot) / K.COM_SLOPE_MAX  # the shortest step psp walks at this height
            assert max(lo, steep) - 1e-12 <= act.d <= hi + 1e-12, c
            if steep > lo:  # cut by the slope limit: as close to the game's step as psp can walk
                riser_steps.add(disc.step_length.value)
                assert abs(act.d - max(fine.d, steep)) < FINE / 2, c
            else:
                assert abs(act.d - fine.d) < FINE / 2, c
    assert 0.1 / K.COM_SLOPE_MAX <= K.STEP_LENGTH_RANGES["small"][0] + 1e-12
    assert riser_steps == set()  # 0.1 m risers: the slope limit cuts no step


#: Turns onto a flight whose stop foot misses the game's arrival point (entering east; the other
#: headings are these rotated), with the miss [m] measured at the commit that added this list.
#: With the former 0.2 m risers four turns missed by 39.7 / 2.7 mm (a medium riser step pinned
#: at 0.4 m by psp's CoM slope limit); with the 0.1 m risers those land (< 0.002 mm) and these
#: four miss by 0.33 mm (not investigated yet: the turn entered 7 fine cells off the line on the
#: turn's outer foot).  Each must still miss, by no more than recorded, else take it off.
TURN_MISSES_PENDING = {("north", -7, "right"): 0.00034, ("south", 7, "left"): 0.00034}


def test_turns_onto_a_flight_stop_on_their_arrival_point_except_the_pending_ones(game):
    """The turns onto a descending or rising flight at the entry offsets where the turn ends
    nearest the first riser (+-7, +-11): psp's stop foot on the game's arrival point to 0.1 mm,
    except TURN_MISSES_PENDING (tests/sim_executor/test_motion.py; docs/sim.md, "Known limits")."""
    from sim.arrival import rest_foot

    cases = [c for c in game.input_combinations() if c["from"] == "east" and c["request"] != "east"
             and c["terrain"] in ("down_ahead", "up_ahead") and abs(c["offset"]) in (7, 11)]
    assert len(cases) == 2 * 2 * 4 * 2
    missed = {}
    for c in cases:
        traj, play, violations = game.local_plan(c["request"], "east", c["terrain"], c["offset"], c["foot"])
        assert violations == ()
        arrival = ((play.end[0] - play.start[0]) * FINE, (play.end[1] - play.start[1]) * FINE)
        miss = math.dist(rest_foot(traj), arrival)
        key = (c["request"], c["offset"], c["foot"])
        if key in TURN_MISSES_PENDING:
            assert 1e-4 < miss <= TURN_MISSES_PENDING[key] + 1e-4, (c, miss)
            missed[(*key, c["terrain"])] = round(miss, 4)
        else:
            assert miss < 1e-4, (c, miss)
    assert len(missed) == 2 * len(TURN_MISSES_PENDING)
    pytest.xfail(f"turns onto a flight entered 7 fine cells off on the outer foot miss their arrival point by 0.33 mm: {missed}")


def test_the_next_move_starts_on_the_foot_the_last_one_stopped_over(game):
    seg, play = move_segment(game, (1.35, 1.35), 2.7, 0.0, "east", "east", "flat", 0.0, 0, "left")
    nxt, _ = move_segment(game, (4.05, 1.35), 2.7, 0.0, "east", "east", "flat", seg.duration, 0, play.foot,
                          start=seg.rest_foot[:2])
    # the new move's stance foot (its first foothold) is exactly the previous move's rest foot,
    # on the side it says, and the other foot is where the previous stop set it down
    assert nxt.foot_sides[0] == play.foot
    assert np.allclose(nxt.footholds[0, :2], seg.rest_foot[:2])
    assert np.allclose(nxt.footholds[1, :2], seg.footholds[-1, :2], atol=1e-9)


def test_recheck_accepts_psps_walks_and_every_keyframe_is_counted(game):
    r = _recheck(_walk(6), shift=(3.0, -2.0))
    assert r.checked == 6 and r.failures == []
    traj, _, _ = game.local_plan("north", "east", "flat", 8, "right")  # a turn: Prop. 2.1, Corollaries 1-2
    r = _recheck(traj)
    assert r.checked == len(traj.actions) and r.failures == []


def test_recheck_fires_on_a_forged_executed_motion():
    traj = _walk(6)
    # a violation of the dynamics: a foothold moved 5 cm sideways after the plan
    feet = np.asarray(traj.footholds)[:, :2].copy()
    feet[3, 1] += 0.05
    r = recheck_move(traj.t, traj.com, traj.com_vel, traj.apex_times, traj.headings,
                     Footholds(feet, tuple(traj.foot_sides), np.asarray(traj.foot_times)))
    assert any("dynamics" in f for f in r.failures)
    # Prop. 2.2 by hand: apex velocities 0.3 -> 1.5 m/s over 0.4 m: v_n^2 - v_c^2 = 2.16 >
    # omega^2 d^2 = 12.26 * 0.16 = 1.96
    vel = np.asarray(traj.com_vel).copy()
    k = int(np.argmin(np.abs(traj.t - traj.apex_times[3])))
    hits = np.flatnonzero(np.abs(traj.t - traj.apex_times[3]) < 1e-9)
    vel[hits, 0] = 1.5
    r = recheck_move(traj.t, traj.com, vel, traj.apex_times, traj.headings,
                     Footholds(np.asarray(traj.footholds)[:, :2], tuple(traj.foot_sides), np.asarray(traj.foot_times)))
    assert k in hits and any(f.startswith("keyframe 2:") and "velocity" in f for f in r.failures)


def test_prop_2_1_fires_on_a_forged_heading_change():
    traj = _walk(6)
    heads = np.asarray(traj.headings).copy()
    # a 60-degree heading change at keyframe 2: Eq. (2) needs |dy2| omega tan 60 <= v_c <=
    # |dy2| omega / tan 60, an empty interval (tan 60 > 1) whatever dy2 and v_c are
    heads[3:] += math.radians(60.0)
    r = recheck_move(traj.t, traj.com, traj.com_vel, traj.apex_times, heads,
                     Footholds(np.asarray(traj.footholds)[:, :2], tuple(traj.foot_sides), np.asarray(traj.foot_times)))
    assert any(f.startswith("keyframe 2:") and "prop_2_1" in f for f in r.failures)


def test_build_motion_counts_checked_keyframes_and_reports_a_collision():
    from sim.episode import _loaded
    from sim.motion import MotionLayer
    from sim.navigation import NavigationExecutor, NavRun
    from sim.obstacle import ObstaclePolicy

    mission, nav = _loaded("specs/pickup.ltl", "automata/pickup.gka")
    layer = MotionLayer.load("specs/action.ltl")
    run = NavigationExecutor(mission, nav, ObstaclePolicy(mission.belief, "adversarial", 0, patience=3)).run(12)
    m = layer.check_run(mission, run)
    assert m["keyframes"] > 0 and m["checked"] == m["keyframes"] and m["violations"] == 0
    # moves join on the stop foot, which is the game's arrival point: nothing accumulates
    assert m["max_tracking_error"] <= 0.02
    assert m["continuous_collisions"] == 0
    # the same run with the obstacle put on the robot's path: the continuous check fires
    moving = next(i for i, s in enumerate(run.steps) if s.action != "stop")
    steps = [dataclasses.replace(s, obstacle=run.steps[moving + 1].robot) if i >= moving else s
             for i, s in enumerate(run.steps)]
    m = layer.check_run(mission, NavRun(steps=steps))
    assert m["continuous_collisions"] >= 1 and m["min_obstacle_distance"] < 1.0


def test_the_reckless_obstacle_breaks_assumptions_and_collides():
    from sim.episode import _loaded
    from sim.navigation import NavigationExecutor
    from sim.obstacle import ObstaclePolicy

    mission, nav = _loaded("specs/pickup.ltl", "automata/pickup.gka")
    collisions = 0
    # seeded (sim/obstacle.py): every run stops at its first detected break, which is mostly a
    # jump next to the robot; one in two obstacles aims at the robot, and in 40 episodes one
    # such jump lands on it (seed 36) before any other is seen
    for seed in range(40):
        run = NavigationExecutor(mission, nav, ObstaclePolicy(mission.belief, "reckless", seed)).run(60)
        assert len(run.assumption_breaks) == 1 and len(run.steps) < 60
        collisions += len(run.collisions)
    assert collisions > 0
