"""Several dynamic obstacles in the executor (issue 14 item 4): one belief tracker and one
policy per ``belief`` declaration, collisions with any of them, metrics per obstacle, and the
adversarial ones pinching the robot from two sides.  The game is tests/sim_executor/specs/
tiny_two.ltl (two beliefs, the joint assumption (c)), synthesized by our slugs/."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from compiler.belief import BeliefModel
from compiler.maps import GridMap
from gaitkeeper.errors import SimulationError
from sim.mission import load_mission
from sim.mission_run import play_navigation
from sim.navigation import NavigationExecutor
from sim.obstacle import ObstaclePolicy
from sim.obstacles import ObstacleTeam, PolicyListError, parse_policies, policies_for

SPEC = Path(__file__).parent / "specs" / "tiny_two.ltl"


@pytest.fixture(scope="module")
def game(tmp_path_factory, repo):
    from synthesis import read_automaton

    out = tmp_path_factory.mktemp("two")
    automaton = out / "tiny_two.gka"
    result = subprocess.run([sys.executable, "-m", "gaitkeeper", "synth", str(SPEC), "-o", str(automaton),
                             "--build-dir", str(out), "--quiet"], capture_output=True, text=True, cwd=repo)
    assert result.returncode == 0, result.stderr
    return load_mission(SPEC), read_automaton(automaton), automaton


def test_the_mission_has_one_obstacle_per_belief_declaration(game):
    mission, automaton, _ = game
    assert mission.obstacle_names == ("obstacle", "forklift")
    assert [o.model.obstacle_start for o in mission.obstacles] == [(2, 4), (2, 0)]
    # K of assumption (c) is read through the define over a belief argument, gets_away(B)
    assert [o.yield_distance for o in mission.obstacles] == [2, 2]
    assert {"obstacle", "forklift"} <= {v.name for v in automaton.variables if v.owner == "input"}


@pytest.mark.parametrize("policy", ["adversarial", "adversarial,random", "random,adversarial", "ambush", "random"])
def test_two_obstacle_runs_are_safe_and_reach_every_goal(game, policy):
    mission, automaton, _ = game
    for seed in range(4):
        run = play_navigation(mission, automaton, obstacle=policy, seed=seed, steps=80, patience=3)
        summary = run.summary()
        assert summary["steps"] == 80 and summary["assumption_breaks"] == 0, summary["assumption_details"]
        assert summary["collisions"] == 0 and all(v["collisions"] == 0 for v in summary["obstacles"].values())
        assert min(summary["goal_visits"].values()) >= 1, (policy, seed, summary["goal_visits"])
        for k, step in enumerate(run.steps):  # every obstacle is tracked
            assert len(step.obstacles) == 2
            if len(set(step.obstacles)) < 2:  # two on one cell: they came there yielding (the robot had
                # waited its patience, 3, up to this step: both policies gave way on the move that led
                # here), or they shared it already and both stayed (staying is never blocked)
                came_yielding = k >= 3 and len({s.robot for s in run.steps[k - 3:k + 1]}) == 1
                stayed = k >= 1 and run.steps[k - 1].obstacles == step.obstacles
                assert came_yielding or stayed, (policy, seed, k)
            for cell, possible in zip(step.obstacles, step.possibles):
                assert cell in possible  # each belief holds its obstacle's true cell


def test_per_obstacle_metrics_are_those_of_the_steps(game):
    mission, automaton, _ = game
    run = play_navigation(mission, automaton, obstacle="adversarial,random", seed=2, steps=60, patience=3)
    per = run.summary()["obstacles"]
    for k, name in enumerate(("obstacle", "forklift")):
        d = [math.dist(s.robot, s.obstacles[k]) for s in run.steps]  # recomputed from the cells
        assert per[name]["closest_approach_cells"] == round(min(d), 3)
        assert per[name]["adjacent_steps"] == sum(x <= 1.0 for x in d)
    assert run.summary()["closest_approach_cells"] == min(v["closest_approach_cells"] for v in per.values())


def test_a_collision_with_the_second_obstacle_is_counted_and_named(game):
    mission, automaton, _ = game
    # the forklift (the second belief) is the reckless negative control: with seed 5 it jumps onto the robot
    run = play_navigation(mission, automaton, obstacle="random,reckless", seed=5, steps=40, patience=3)
    summary = run.summary()
    assert summary["collisions"] == 1 and run.collisions_with == [1]
    assert summary["obstacles"]["forklift"]["collisions"] == 1 and summary["obstacles"]["obstacle"]["collisions"] == 0
    assert "forklift r2c0->pickup" in summary["collision_details"][0]
    assert summary["assumption_breaks"] == 1 and summary["assumption_details"][0].startswith("step 0: forklift: assumption")
    # the first obstacle reckless instead: its jump (two cells, breaking (b), on the second step: the first has it wait) is its own break
    first = play_navigation(mission, automaton, obstacle="reckless,random", seed=0, steps=40, patience=3)
    assert first.summary()["assumption_details"][0].startswith("step 1: obstacle: assumption (b)")
    assert 1 not in first.collisions_with


def test_runs_are_deterministic(game):
    mission, automaton, _ = game
    a = play_navigation(mission, automaton, obstacle="adversarial", seed=5, steps=50, patience=3)
    b = play_navigation(mission, automaton, obstacle="adversarial", seed=5, steps=50, patience=3)
    assert a.steps == b.steps and a.summary() == b.summary()


def test_policy_lists_are_checked(game):
    mission, automaton, _ = game
    assert parse_policies("adversarial, random") == ("adversarial", "random")
    assert policies_for("ambush", ("a", "b", "c")) == ("ambush",) * 3
    with pytest.raises(PolicyListError, match="2 policies for 3 obstacle"):
        policies_for("random,ambush", ("a", "b", "c"))
    with pytest.raises(PolicyListError, match="unknown obstacle policy 'chase'"):
        parse_policies("random,chase")
    with pytest.raises(SimulationError, match="1 obstacle policies for 2"):
        NavigationExecutor(mission, automaton, ObstaclePolicy(mission.belief, "random"))


def test_cli_refuses_a_policy_list_of_the_wrong_length(repo, tmp_path):
    def campaign(policy):
        args = [sys.executable, "-m", "gaitkeeper", "campaign", "--spec", str(SPEC), "--navigation-only",
                "--episodes", "1", "--steps", "5", "--obstacle", policy, "--workers", "1", "--build-dir",
                str(tmp_path), "--results", str(tmp_path / "r.jsonl"), "--out", str(tmp_path / "s.json")]
        return subprocess.run(args, capture_output=True, text=True, cwd=repo)

    result = campaign("random,random,random")  # refused before any synthesis or episode
    assert result.returncode != 0 and "3 policies for 2 obstacle(s) (obstacle, forklift" in result.stderr
    assert "Traceback" not in result.stderr and not (tmp_path / "r.jsonl").exists()
    bad = campaign("random,nope")
    assert bad.returncode == 2 and "unknown obstacle policy 'nope'" in bad.stderr and "Traceback" not in bad.stderr


# ---- the pinch: adversarial obstacles approach a waiting robot from two sides -------------------

RING = GridMap.from_ascii([".....", ".###.", "....."]).with_regions(["aaaaa", "a...a", "aaaaa"])


def test_two_adversaries_pinch_a_waiting_robot_from_both_sides():
    robot = (0, 2)  # top middle of a ring around the block r1c1-r1c3
    model = BeliefModel(grid=RING, range=1.0, robot_start=robot, obstacle_start=(2, 0))
    team = ObstacleTeam([ObstaclePolicy(model, "adversarial", seed=1, patience=100),
                         ObstaclePolicy(model, "adversarial", seed=2, patience=100)])
    cells = ((2, 0), (2, 1))  # both start on the left of the bottom row
    for _ in range(10):
        nxt = team.choose(cells, robot, robot)
        for o, n in zip(cells, nxt):
            assert n in model.moves(o) and n != robot  # (a), (b) for each
        assert len(set(nxt)) == 2
        cells = nxt
    # the lead came the short way (left), the second went round the ring to the right side
    assert set(cells) == {(0, 1), (0, 3)}
    # a lone adversary heads for the robot itself (no pinch target)
    assert team.targets(((2, 0),) * 1 + ((2, 1),), robot, robot) == [robot, (0, 3)]
    assert ObstacleTeam([team.policies[0]]).targets(((2, 0),), robot, robot) == [None]


def test_the_pinch_follows_this_steps_waiting_count_not_the_last_ones():
    """Whether an adversary gives way is decided by the robot's waiting *after* its move (as
    ObstaclePolicy.choose decides it): on the step the robot moves again the yield is over and
    the pinch is back (with the last step's flag the adversaries got no targets then), and on
    the step the robot waits its patience-th step they yield and get none."""
    robot = (0, 2)
    model = BeliefModel(grid=RING, range=1.0, robot_start=robot, obstacle_start=(2, 0))
    team = ObstacleTeam([ObstaclePolicy(model, "adversarial", seed=1, patience=2),
                         ObstaclePolicy(model, "adversarial", seed=2, patience=2)])
    given = []  # the pinch target each policy's choose receives, per step
    for p in team.policies:
        def spy(*args, _choose=p.choose, **kw):
            given.append(kw.get("target"))
            return _choose(*args, **kw)
        p.choose = spy
    cells = ((2, 0), (2, 4))
    plan = [robot, robot, robot, (0, 1)]  # wait, wait (the patience), wait, then move west
    got = []
    for nxt in plan:
        given.clear()
        cells = team.choose(cells, robot, nxt)
        got.append(list(given))
        robot = nxt
    assert got[0][0] is not None and got[0][1] is not None  # first wait: pinching
    assert got[1] == [None, None] and got[2] == [None, None]  # the patience-th wait and after: yielding
    assert all(p.yielding for p in team.policies) is False  # the robot moved: no longer yielding
    assert got[3][0] is not None and got[3][1] is not None and got[3][0] != got[3][1]  # pinching again at once
    assert (0, 1) in got[3]  # the lead heads for the robot's next cell


# ---- the motion layer and the figures with two obstacles -----------------------------------------

def _standing_two(robot, obstacle_cells, forklift_cells):
    """A robot standing on ``robot`` while the obstacles are on the given cells at step k."""
    from sim.navigation import NavRun, NavStep

    steps = [NavStep(k, robot, "east", "stop", o, "x", True, frozenset({o}), "s", obstacles=(o, f),
                     beliefs=("x", "y"), visibles=(True, False), possibles=(frozenset({o}), frozenset({f, (0, 0)})))
             for k, (o, f) in enumerate(zip(obstacle_cells, forklift_cells))]
    return NavRun(steps=steps, obstacle_names=("obstacle", "forklift"))


def test_the_continuous_check_sees_a_collision_with_the_second_obstacle(tmp_path):
    from sim.motion import build_motion
    from sim.plan import plan_from_dict, plan_to_dict
    from sim.render import topdown_figure

    mission = load_mission(SPEC)
    run = _standing_two((1, 2), [(2, 4)] * 4, [(1, 0), (1, 1), (1, 2), (1, 2)])  # the forklift walks into it
    plan, metrics = build_motion(mission, None, run, mission.terrain())  # standing only: no psp needed
    per = metrics["obstacles"]
    assert per["forklift"]["continuous_collisions"] == 1 and per["obstacle"]["continuous_collisions"] == 0
    assert metrics["continuous_collisions"] == 1
    assert per["forklift"]["min_obstacle_distance"] == pytest.approx(0.0)
    # the obstacle's distance: r2c4 from r1c2 is sqrt(1 + 4) cells of 2.7 m
    assert per["obstacle"]["min_obstacle_distance"] == pytest.approx(2.7 * 5 ** 0.5, abs=1e-6)
    # the same with the forklift two cells off: no collision with either
    _, calm = build_motion(mission, None, _standing_two((1, 2), [(2, 4)] * 4, [(1, 0)] * 4), mission.terrain())
    assert calm["continuous_collisions"] == 0 and calm["obstacles"]["forklift"]["continuous_collisions"] == 0
    # the plan carries both tracks and both beliefs, through its JSON form unchanged
    assert len(plan.other_obstacles) == 1 and plan.coarse[0].others[0][0] == (1, 0)
    again = plan_from_dict(plan_to_dict(plan))
    assert plan_to_dict(again) == plan_to_dict(plan)
    assert [tuple(p) for p in again.obstacles_at(0.0)] == [mission.terrain().cell_center(c) for c in ((2, 4), (1, 0))]
    out = topdown_figure(mission.terrain(), plan, tmp_path / "top.png", at=0.5)
    assert (tmp_path / "top.png").stat().st_size > 0 and out.endswith("top.png")


def test_two_obstacles_approached_at_one_sample_are_two_collisions_and_two_steps():
    """continuous_collisions counts approaches per obstacle; continuous_collision_steps has one
    record per approach (with continuous_collision_obstacles naming whose), so the two agree:
    the forklift from the west and the obstacle from the east reach the standing robot at the
    same samples (mirror images about its column)."""
    from sim.motion import build_motion

    mission = load_mission(SPEC)
    run = _standing_two((1, 2), [(1, 4), (1, 3), (1, 2), (1, 2)], [(1, 0), (1, 1), (1, 2), (1, 2)])
    _, metrics = build_motion(mission, None, run, mission.terrain())
    assert metrics["obstacles"]["obstacle"]["continuous_collisions"] == 1
    assert metrics["obstacles"]["forklift"]["continuous_collisions"] == 1
    assert metrics["continuous_collisions"] == 2
    assert len(metrics["continuous_collision_steps"]) == 2  # one record per collision
    assert sorted(metrics["continuous_collision_obstacles"]) == [0, 1]
    assert metrics["continuous_collision_steps"][0] == metrics["continuous_collision_steps"][1]


def test_obstacles_sharing_a_cell_are_set_apart_in_it():
    """Yielding obstacles may share a cell (sim/obstacles.py); the motion layer (the MuJoCo world,
    the figures and the continuous check all read its tracks) places them a quarter cell west
    and east of its centre (2.7 m cells: 1.35 m apart), and a lone obstacle on the centre."""
    from sim.motion import build_motion

    mission = load_mission(SPEC)
    terrain = mission.terrain()
    assert terrain.cell_size == pytest.approx(2.7)
    run = _standing_two((1, 2), [(2, 4), (2, 4), (2, 4)], [(2, 3), (2, 4), (2, 4)])  # the forklift joins at step 1
    plan, metrics = build_motion(mission, None, run, terrain)
    assert metrics["continuous_collisions"] == 0
    centre = np.array(terrain.cell_center((2, 4)))
    alone = plan.obstacles_at(plan.coarse[0].time)
    assert np.allclose(alone[0], centre) and np.allclose(alone[1], terrain.cell_center((2, 3)))
    shared = plan.obstacles_at(plan.coarse[2].time)
    assert np.allclose(shared[0], centre + [-0.675, 0.0]) and np.allclose(shared[1], centre + [0.675, 0.0])
    # the continuous check measures to the machines where they stand: with both on r2c4 all the
    # time, the robot standing on r1c2 is 2 cells - 0.675 m (west one) or 2 cells + 0.675 m (east
    # one) away across and one cell along (by hand)
    _, apart = build_motion(mission, None, _standing_two((1, 2), [(2, 4)] * 3, [(2, 4)] * 3), terrain)
    per = apart["obstacles"]
    assert per["obstacle"]["min_obstacle_distance"] == pytest.approx(math.hypot(5.4 - 0.675, 2.7), abs=1e-6)
    assert per["forklift"]["min_obstacle_distance"] == pytest.approx(math.hypot(5.4 + 0.675, 2.7), abs=1e-6)


LINE = GridMap.from_ascii(["........."]).with_regions(["aaaaaaaaa"])


def test_yielding_obstacles_share_the_one_cell_that_meets_the_joint_assumption_c():
    """The campaign's seed 477 in small (docs/belief.md): the robot waits on c0 of a one-row
    corridor, sight range 4, clearance 3.  The only cell that is both in its sight and more than
    3 obstacle steps away is c4 (checked below), so the joint assumption (c) of
    specs/pickup_two_obstacles_joint.ltl, *both* obstacles seen more than 3 steps away at once,
    can only be met with both on c4, which the spec's environment may do (its beliefs do not
    see each other).  Once they yield (the robot has waited its patience), both obstacles end on
    c4 and stay there; obstacles that block never share a cell."""
    robot = (0, 0)
    model = BeliefModel(grid=LINE, range=4.0, robot_start=robot, obstacle_start=(0, 8))
    seen, dist = model.seen_from(robot), model.steps_to(robot)
    assert [c for c in sorted(seen) if dist[c] > 3] == [(0, 4)]
    team = ObstacleTeam([ObstaclePolicy(model, "adversarial", seed=1, patience=2, clearance=3),
                         ObstaclePolicy(model, "adversarial", seed=2, patience=2, clearance=3)])
    cells, joint = ((0, 7), (0, 8)), []
    for k in range(14):
        nxt = team.choose(cells, robot, robot)
        for o, n in zip(cells, nxt):
            assert n in model.moves(o) and n != robot  # (a), (b) for each
        if nxt[0] == nxt[1]:
            assert all(p.yielding for p in team.policies)
        cells = nxt
        joint.append(all(c in seen and dist[c] > 3 for c in cells))
    assert cells == ((0, 4), (0, 4)) and joint[-1] and all(joint[joint.index(True):])
    # while they block (before the patience is used up, and again once the robot moves) they never share
    fresh = ObstacleTeam([ObstaclePolicy(model, "adversarial", seed=1, patience=100, clearance=3),
                          ObstaclePolicy(model, "adversarial", seed=2, patience=100, clearance=3)])
    cells = ((0, 7), (0, 8))
    for _ in range(14):
        cells = fresh.choose(cells, robot, robot)
        assert cells[0] != cells[1]


def test_a_yielding_obstacle_does_not_share_with_one_that_blocks():
    """Sharing needs both to yield.  The robot waits on c0 of the corridor (sight 4, clearance
    3); the first obstacle never yields (patience out of reach) and holds c4, the second yields
    at once (patience 1) from c3, and c4 is the one cell it would yield to (in sight, 4 steps
    away).  The blocker stays on c4 (c3 is taken, c5 is farther from the robot), and the
    yielding one may not join it there: it keeps c3, the farthest cell it can reach."""
    robot = (0, 0)
    model = BeliefModel(grid=LINE, range=4.0, robot_start=robot, obstacle_start=(0, 8))
    team = ObstacleTeam([ObstaclePolicy(model, "adversarial", seed=1, patience=1000, clearance=3),
                         ObstaclePolicy(model, "adversarial", seed=2, patience=1, clearance=3)])
    assert team.choose(((0, 4), (0, 3)), robot, robot) == ((0, 4), (0, 3))
    assert team.policies[1].yielding and not team.policies[0].yielding
    # both yielding (the same patience), the second joins the first on c4
    both = ObstacleTeam([ObstaclePolicy(model, "adversarial", seed=1, patience=1, clearance=3),
                         ObstaclePolicy(model, "adversarial", seed=2, patience=1, clearance=3)])
    assert both.choose(((0, 4), (0, 3)), robot, robot) == ((0, 4), (0, 4))


def test_a_pocket_whose_other_exit_another_obstacle_holds_is_trappable():
    """_trappable with two obstacles: on a one-row corridor, with the robot at c2 and clearance
    3, an obstacle at c6 can be shut away by the robot's step to c3 exactly when the other
    obstacle holds c7: then the cells it can reach (c4-c6) are all within 3 steps of c3, while
    without it c7 (4 steps from c3, in sight) stays reachable (checked by hand)."""
    model = BeliefModel(grid=LINE, range=4.0, robot_start=(0, 2), obstacle_start=(0, 6))
    p = ObstaclePolicy(model, "adversarial", seed=0, patience=0, clearance=3)
    assert (0, 7) in model.seen_from((0, 3)) and model.steps_to((0, 3))[(0, 7)] == 4
    assert not p._trappable((0, 6), (0, 2))
    assert p._trappable((0, 6), (0, 2), frozenset({(0, 7)}))
    assert not p._trappable((0, 6), (0, 2))  # the verdicts are cached apart


@pytest.mark.parametrize("patience", [3, 1])
def test_two_reckless_obstacles_never_jump_onto_one_cell(game, patience):
    """The reckless jump (a negative control breaking (b)) goes onto or next to the robot's next
    cell; when two of them, alone, would jump onto one cell (seed 2: both onto (1, 3)), the
    second finds that cell taken and stays (ObstacleTeam's promise: no two obstacles end a step
    on one cell).  With patience 1 the robot's wait has used it up, but the reckless control never
    gives way (ObstaclePolicy.gives_way_on), so it does not get the yielding ones' leave to share."""
    import copy

    from sim.obstacles import make_team

    mission, _, _ = game
    team = make_team(mission, "reckless,reckless", 2, patience=patience)
    robot = robot_next = (1, 2)  # within 3 obstacle steps of both starts, (2, 4) and (2, 0)
    starts = ((2, 4), (2, 0))
    alone = [copy.deepcopy(p).choose(o, robot, robot_next) for p, o in zip(team.policies, starts)]
    assert alone[0] == alone[1] != starts[1]
    out = team.choose(starts, robot, robot_next)
    assert out[0] == alone[0] and out[1] == (2, 0)
