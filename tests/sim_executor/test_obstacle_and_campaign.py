"""Obstacle policies respect assumptions (a)-(c); campaign totals and summary line."""

from __future__ import annotations

import functools
import json

from compiler.belief import BeliefModel
from compiler.maps import GridMap
from sim.campaign import run_campaign, summarise, summary_line, write_summary
from sim.obstacle import ObstaclePolicy

GRID = GridMap.from_ascii(["......", ".#....", "......"]).with_regions(["aaabbb", "a.abbb", "aaabbb"])
MODEL = BeliefModel(grid=GRID, range=3.0, robot_start=(0, 0), obstacle_start=(2, 5))


def test_adversarial_obstacle_chases_a_moving_robot_and_yields_to_a_waiting_one():
    policy = ObstaclePolicy(MODEL, kind="adversarial", seed=1, patience=3, clearance=2)
    robot, obstacle = (0, 0), (2, 5)
    dists = []
    for k in range(14):
        robot_next = (0, 1) if k == 0 else robot     # one move, then the robot waits
        nxt = policy.choose(obstacle, robot, robot_next)
        assert nxt in MODEL.moves(obstacle)          # (b): one move at most
        assert not (robot_next == robot and nxt == robot)  # (a): never into a standing robot
        obstacle, robot = nxt, robot_next
        dists.append(MODEL.steps_to(robot)[obstacle])
    assert dists[1] < dists[0]                       # it heads for the robot ...
    # ... and once the robot has waited long enough it shows itself far away (c)
    assert obstacle in MODEL.seen_from(robot) and dists[-1] > 2


def test_random_policy_is_seeded():
    def walk(seed):
        p, o, out = ObstaclePolicy(MODEL, kind="random", seed=seed), (2, 3), []
        for _ in range(10):
            o = p.choose(o, (0, 0), (0, 1))
            out.append(o)
        return out
    assert walk(3) == walk(3)
    assert any(walk(3) != walk(s) for s in range(4, 10))


def _fake_episode(seed: int, goal: str = "pickup") -> dict:
    return {"seed": seed, "collisions": seed % 2, "violations": 0, "assumption_breaks": 0,
            "goal_visits": {goal: 3 + seed, "dropoff": 2}}


def test_campaign_runs_in_seed_order_and_totals(tmp_path):
    episodes = run_campaign(functools.partial(_fake_episode), list(range(6)), workers=2, progress=False)
    assert [e["seed"] for e in episodes] == list(range(6))
    summary = summarise(episodes)
    assert summary["collisions"] == 3 and summary["min_goal_visits"] == 2
    # the fake episodes have no "checked": nothing was re-checked, and the line says so
    assert summary_line(summary) == ("episodes=6 collisions=3 violations=0 assumption_breaks=0 min_goal_visits=2 "
                                     "not checked errors=0")
    checked = [dict(e, checked=10 + e["seed"]) for e in episodes]
    assert summary_line(summarise(checked)).endswith("min_goal_visits=2 checked=75 errors=0")
    out = tmp_path / "c.json"
    write_summary(out, episodes, summary, {"episodes": 6})
    assert json.loads(out.read_text())["summary"]["episodes"] == 6


def test_goal_never_visited_counts_as_zero():
    eps = [_fake_episode(0), {**_fake_episode(1), "goal_visits": {"dropoff": 1}}]
    assert summarise(eps)["min_goal_visits"] == 0


def test_patience_default_follows_the_episode_length():
    from sim.obstacle import default_patience

    # one round trip (20 moves) plus 8 blockings must fit: (200 - 20) // 8 = 22
    assert default_patience(200) == 22 and default_patience(400) == 47 and default_patience(10) == 1


def test_ambush_hides_out_of_sight_next_to_the_passage_and_steps_out_into_the_robot_way():
    from sim.mission import load_mission

    mission = load_mission("specs/pickup.ltl")
    model = mission.belief
    goals = (mission.grid.names["pickup"], mission.grid.names["dropoff"])  # the cells GT1 and GT2 name
    p = ObstaclePolicy(model, kind="ambush", seed=1, patience=50, goals=goals)
    assert p.must_pass == ((2, 3), (2, 4), (2, 5))  # the stairs and the cells either side
    robot, o = (1, 1), model.obstacle_start
    for _ in range(30):  # the robot waits at the pick-up: the obstacle goes into hiding
        o = p.choose(o, robot, robot)
    # next to a passage cell (the stairs: (2, 3) is in the robot's sight from the pick-up) and unseen
    assert any(model.steps_to(c).get(o) == 1 for c in p.must_pass) and o not in model.seen_from(robot)
    # the robot about to enter a cell next to the obstacle: it steps into that cell
    target = next(c for c in model.moves(o) if c != o and c in model.cells_r)
    q = ObstaclePolicy(model, kind="ambush", seed=1, patience=50, goals=goals)
    assert q.choose(o, next(c for c in model.cells_r if target in model.moves(c) and c != target), target) == target


def test_ambush_and_adversarial_never_break_assumptions_a_b():
    from sim.mission import load_mission

    model = load_mission("specs/pickup.ltl").belief
    for kind in ("ambush", "adversarial"):
        p, o, robot = ObstaclePolicy(model, kind=kind, seed=2, patience=5), model.obstacle_start, (1, 1)
        path = [(1, 1), (1, 2), (1, 3), (2, 3), (2, 4), (2, 5), (2, 6), (2, 6), (2, 6), (2, 7)]
        for nxt in path:
            o2 = p.choose(o, robot, nxt)
            assert o2 in model.moves(o)  # (b): one cell or stay
            assert not (nxt == robot and o2 == robot)  # (a): never into a standing robot
            o, robot = o2, nxt


def test_a_yielding_obstacle_keeps_out_of_a_pocket_the_robot_can_shut():
    """tests/missions/specs/pocket.ltl: the pocket r0c5-r0c6 has one way out, through r0c4.
    With the robot waiting at r0c3, r0c6 is seen and 3 steps away (far enough for assumption (c),
    distance 2), but one robot move to r0c4 shuts the obstacle in, where no cell is 3 steps away:
    the policy yields elsewhere.  Checked by hand on the map, and through the whole yield."""
    from pathlib import Path

    from sim.mission import load_mission

    m = load_mission(Path(__file__).resolve().parents[1] / "missions" / "specs" / "pocket.ltl")
    model = m.belief
    robot = (0, 3)
    p = ObstaclePolicy(model, "adversarial", seed=0, patience=0, clearance=m.yield_distance)
    assert p._trappable((0, 6), robot) and p._trappable((0, 5), robot)
    assert not p._trappable((3, 6), robot)  # the open yard: no single move shuts it
    o = (0, 4)
    for _ in range(6):  # the robot waits: the obstacle yields, never into the pocket
        o = p.choose(o, robot, robot)
        assert o not in ((0, 5), (0, 6)), m.grid.value_name(o)
    assert model.steps_to(robot)[o] > m.yield_distance and o in model.seen_from(robot)
