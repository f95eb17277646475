"""Recovery after assumption breaks (issue 19): ``gaitkeeper synth --recovery`` writes SLUGS's
recovery relation, and the executor follows it (sim/recovery.py, sim/navigation.py).

Independent truths: the explicit automaton (SLUGS's JSON strategy, decoded and canonicalised
by synthesis/) against the BDD relation (a DDDMP dump read by sim/recovery.py; no shared code
but the bit names): on every move the assumptions allow, the relation must choose what the
automaton chose. The recovery counters are made to fire by an obstacle that teleports and by
a careless recovery that walks into the obstacle.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from synthesis import read_automaton
from sim.mission import load_mission
from sim.navigation import NavigationExecutor
from sim.obstacle import ObstaclePolicy
from sim.recovery import RecoveryFileError, RecoveryStrategy

SPEC = Path(__file__).parent / "specs" / "tiny_nav.ltl"


@pytest.fixture(scope="module")
def game(synthesize):
    out = synthesize(SPEC, "--recovery")
    assert "recovery relation" in (out / "synth.stdout").read_text()
    a = read_automaton(out / "tiny_nav.gka")
    rec = RecoveryStrategy.load(out / "tiny_nav.recovery.dddmp", a.variables)
    return load_mission(SPEC), a, rec


def test_the_relation_makes_the_automatons_choices_on_allowed_moves(game):
    _, a, rec = game
    rng = random.Random(19)
    compared = 0
    for walk in range(30):
        state, goal = a.initial[walk % len(a.initial)], 0
        for _ in range(40):
            succ = rng.choice(a.successors[state])  # an input the assumptions allow
            move = rec.move(a.values[state], goal, a.input_values(succ))
            assert move is not None
            nxt, goal = move
            assert nxt == a.values[succ], (a.describe(state), a.describe(succ))
            state = succ
            compared += 1
    assert compared == 1200


def test_the_relation_answers_inputs_the_assumptions_forbid(game):
    # inputs the automaton never offers from a state (assumption breaks: the robot's cell
    # changed against its action, or the obstacle where it cannot be) that the relation answers
    _, a, rec = game
    answered = asked = 0
    robot = next(i for i, v in enumerate(a.variables) if v.name == "robot")
    for s in range(len(a)):
        offered = {a.input_values(t) for t in a.successors[s]}
        for r in range(a.variables[robot].lo, a.variables[robot].hi + 1):
            ins = tuple(r if i == robot else x for i, x in enumerate(a.input_values(s)))
            if ins not in offered:
                asked += 1
                answered += rec.move(a.values[s], 0, ins) is not None
    assert asked > 0 and 0 < answered < asked


class _Teleporting(ObstaclePolicy):
    """Legal moves, except a jump across the map (assumption (b)) every 15th step."""

    def choose(self, obstacle, robot, robot_next):
        self.calls = getattr(self, "calls", 0) + 1
        if self.calls % 15 == 0:
            far = max(self.model.cells_o, key=lambda c: (abs(c[0] - robot_next[0]) + abs(c[1] - robot_next[1]), c))
            return far
        return super().choose(obstacle, robot, robot_next)


def test_the_executor_recovers_from_teleports_and_walks_on(game):
    mission, a, rec = game
    totals = {"recovered": 0, "breaks": 0, "visits": 0}
    for seed in range(6):
        policy = _Teleporting(mission.belief, "random", seed, clearance=2)
        stopped = NavigationExecutor(mission, a, _Teleporting(mission.belief, "random", seed, clearance=2)).run(90)
        assert len(stopped.assumption_breaks) == 1 and len(stopped.steps) < 90  # without recovery: stops
        run = NavigationExecutor(mission, a, policy, recovery=rec).run(90)
        s = run.summary()
        assert len(run.steps) == 90 and s["recovered"] == s["assumption_breaks"] >= 3
        assert s["collisions"] == 0 and s["collisions_recovering"] == 0
        totals["recovered"] += s["recovered"]
        totals["visits"] += min(s["goal_visits"].values())
    assert totals["visits"] >= 6 * 2  # both goals visited again and again after the breaks
    assert "recovered" not in NavigationExecutor(mission, a, ObstaclePolicy(mission.belief, "random", 0)).run(5).summary()


class _Careless(RecoveryStrategy):
    """A wrong recovery: the relation's answer, but the robot then steps to the first free
    neighbour cell, whatever it believes about the obstacle."""

    def __init__(self, inner, mission):
        self.__dict__.update(inner.__dict__)
        self.mission = mission

    def move(self, current, goal, next_inputs):
        move = super().move(current, goal, next_inputs)
        if move is None:
            return None
        nxt, goal = move
        names = [v.name for v in self.variables]
        robot = self.variables[names.index("robot")]
        cell = self.mission.grid.lookup(robot.value_names[nxt[names.index("robot")]])
        for d in ("north", "east", "south", "west"):
            if self.mission.next_cell(cell, d) in self.mission.belief.cells_r:
                nxt = tuple(self.variables[i].parse(d) if n in ("nav", "heading") else x
                            for i, (n, x) in enumerate(zip(names, nxt)))
                break
        return nxt, goal


class _Hunting(_Teleporting):
    """Jumps next to the robot once, then legally steps into the robot's next cell whenever it can."""

    def choose(self, obstacle, robot, robot_next):
        self.calls = getattr(self, "calls", 0) + 1
        if self.calls == 1:  # a jump next to the robot, as far from where it was as can be
            near = [n for n in self.model.grid.neighbours(robot_next) if n in self.model.cells_o and n != robot]
            return max(near, key=lambda c: (self.model.steps_to(obstacle).get(c, 99), c))
        moves = self.candidates(obstacle, robot, robot_next)
        return robot_next if robot_next in moves else min(moves, key=lambda c: self.model.steps_to(robot_next).get(c, 99))


def test_a_collision_of_the_recovery_itself_is_counted(game):
    mission, a, rec = game
    careless = _Careless(rec, mission)
    fired = 0
    for seed in range(6):
        run = NavigationExecutor(mission, a, _Hunting(mission.belief, "random", seed), recovery=careless).run(40)
        fired += run.summary()["collisions_recovering"]
        good = NavigationExecutor(mission, a, _Hunting(mission.belief, "random", seed), recovery=rec).run(40)
        assert good.summary()["collisions_recovering"] == 0
    assert fired > 0


def test_a_recovery_file_of_another_spec_is_refused(game, tmp_path):
    _, a, _ = game
    bad = tmp_path / "x.dddmp"
    bad.write_text("not a dump\n")
    with pytest.raises(RecoveryFileError):
        RecoveryStrategy.load(bad, a.variables)
    with pytest.raises(RecoveryFileError, match="not the automaton's"):
        RecoveryStrategy.load(Path(game[2].dump.path), a.variables[:2])


def test_the_sparse_obstacle_breaks_assumption_b_now_and_then_and_recovery_walks_on(game, monkeypatch):
    import sim.obstacle
    from sim.obstacle import SPARSE_PERIOD

    monkeypatch.setattr(sim.obstacle, "SPARSE_GAP", 2)  # the tiny map is 3 x 4 cells, the robot sees 2
    mission, a, rec = game
    breaks = recovered = 0
    for seed in range(4):
        run = NavigationExecutor(mission, a, ObstaclePolicy(mission.belief, "sparse", seed, clearance=2),
                                 recovery=rec).run(4 * SPARSE_PERIOD)
        s = run.summary()
        assert all("assumption (b)" in b for b in run.assumption_breaks)  # only its jumps break anything
        assert len(run.assumption_breaks) <= 4  # at most one per period
        assert s["collisions"] == 0 and s["collisions_recovering"] == 0
        breaks += s["assumption_breaks"]
        recovered += s["recovered"]
    assert breaks > 0 and recovered == breaks


# -- outside the winning region: resynchronise, retreat, or say why not (sim.recovery.Retreat) --


class _NoRelation(RecoveryStrategy):
    """A relation with no move anywhere: after a break only the Retreat can go on."""

    def __init__(self, inner):
        self.__dict__.update(inner.__dict__)

    def move(self, current, goal, next_inputs):
        return None


class _SlowResync:
    """sim.recovery.Retreat that finds no automaton state for the first ``hold`` steps after
    each break, so the robot retreats on those steps first."""

    def __init__(self, inner, hold=2):
        self.inner, self.hold, self.left = inner, hold, 0

    def step(self, cur, inputs, robot, tracker):
        if self.left == 0:
            self.left = self.hold + 1
        self.left -= 1
        if self.left > 0:
            saved, self.inner.resync = self.inner.resync, lambda cur, inputs: None
            try:
                return self.inner.step(cur, inputs, robot, tracker)
            finally:
                self.inner.resync = saved
        self.left = 0
        return self.inner.step(cur, inputs, robot, tracker)


def test_without_the_relation_the_retreat_gets_back_into_the_winning_region(game):
    mission, a, rec = game
    none = _NoRelation(rec)
    totals = {"recovered": 0, "retreat_steps": 0}
    for seed in range(4):
        stuck = NavigationExecutor(mission, a, _Teleporting(mission.belief, "random", seed, clearance=2),
                                   recovery=none, retreat=False).run(90)
        assert stuck.summary()["recovered"] == 0 and len(stuck.steps) < 90  # the relation alone: stops
        for slow in (False, True):
            ex = NavigationExecutor(mission, a, _Teleporting(mission.belief, "random", seed, clearance=2), recovery=none)
            if slow:
                ex.retreat = _SlowResync(ex.retreat)
            run = ex.run(90)
            s = run.summary()
            assert len(run.steps) == 90 and s["assumption_breaks"] >= 1, s
            assert s["recovered"] + s["breaks_unresolved"] == s["assumption_breaks"], s
            assert s["breaks_unresolved"] <= 1 and s["collisions"] == 0 == s["collisions_recovering"], s
            assert (s["retreat_steps"] > 0) == slow and "cannot_recover" not in s
            totals["recovered"] += s["recovered"]
            totals["retreat_steps"] += s["retreat_steps"]
    assert totals["recovered"] >= 8 and totals["retreat_steps"] > 0


def test_a_retreat_move_is_one_step_safe_by_hand(game):
    from sim.recovery import Retreat

    mission, a, _ = game
    r = Retreat(mission, a)
    robot = (1, 1)
    beside = {(1, 2)}  # the obstacle seen on the east neighbour
    assert r.one_step_safe(robot, robot, beside)  # assumption (a): it never enters a standing robot
    assert not r.one_step_safe(robot, (1, 2), beside)  # its cell
    assert not r.one_step_safe(robot, (0, 1), {(0, 2)})  # (0, 2) -> (0, 1) is a legal move
    assert r.one_step_safe(robot, (1, 0), beside)  # two steps from it
    assert not any(r.one_step_safe(robot, d, {robot}) for d in [robot, *mission.belief.robot_moves(robot)])


def _reckless(mission, seed):
    policy = ObstaclePolicy(mission.belief, "reckless", seed)
    return policy, policy._aims


def _break_steps(run) -> set[int]:
    return {int(d.split(":")[0].split()[1]) for d in run.assumption_breaks}


def test_the_reckless_obstacles_jumps_that_miss_the_robot_are_recovered(game):
    # seed 0 draws a reckless obstacle that does not aim at the robot (sim/obstacle.py): every
    # step it is within reach it jumps next to the robot's next cell, breaking (b) in the
    # robot's sight. Without recovery the run stops at the first break; with SLUGS's relation
    # every break is answered, back in the winning region with no collision.
    mission, a, rec = game
    policy, aims = _reckless(mission, 0)
    assert not aims
    bare = NavigationExecutor(mission, a, policy).run(40)
    assert len(bare.assumption_breaks) == 1 and len(bare.steps) < 40 and not bare.collisions
    run = NavigationExecutor(mission, a, ObstaclePolicy(mission.belief, "reckless", 0), recovery=rec).run(40)
    s = run.summary()
    assert len(run.steps) == 40 and s["assumption_breaks"] >= 10, s
    assert s["recovered"] + s["breaks_unresolved"] == s["assumption_breaks"] and s["recovered"] > 0, s
    assert s["collisions"] == 0 == s["collisions_recovering"] and "cannot_recover" not in s, s
    assert all("assumption (b)" in d for d in run.assumption_breaks)
    # the jumps are seen: the belief after each break is the obstacle's true cell
    later = {k + 1 for k in _break_steps(run)} & {st.index for st in run.steps}
    assert later and all(run.steps[k].belief == mission.grid.value_name(run.steps[k].obstacle) for k in later)


def test_the_reckless_obstacles_jumps_onto_the_robot_are_collisions_at_the_break(game):
    # seed 2 aims at the robot: some jumps land on the robot's next cell. Each is a collision on
    # a break step, never recovered; on tiny_nav SLUGS's relation still answers with the
    # obstacle on the robot's cell, so the robot walks on and the obstacle's legal steps into it
    # are collisions while recovering (counted apart).
    mission, a, rec = game
    _, aims = _reckless(mission, 2)
    assert aims
    run = NavigationExecutor(mission, a, ObstaclePolicy(mission.belief, "reckless", 2), recovery=rec).run(40)
    s = run.summary()
    assert s["collisions"] > s["collisions_recovering"] > 0, s
    assert s["recovered"] + len(run.collisions) - s["collisions_recovering"] <= s["assumption_breaks"], s
    at = {int(c.split(":")[0].split()[1]) for c in run.collisions if c not in run.collisions_recovering}
    assert at and at <= _break_steps(run), (at, run.assumption_breaks)
    # where nothing answers (no relation, no automaton state): the obstacle on the robot's cell
    # leaves no safe move, and the run stops and says so
    ex = NavigationExecutor(mission, a, ObstaclePolicy(mission.belief, "reckless", 2), recovery=_NoRelation(rec))
    ex.retreat = _SlowResync(ex.retreat, hold=10 ** 6)
    cornered = ex.run(40)
    s = cornered.summary()
    assert s["steps"] < 40 and s["collisions"] == 1 and s["collisions_recovering"] == 0, s
    assert s["recovered"] == 0 and s["retreat_steps"] > 0, s  # retreating is not back in the winning region
    assert "cornered: the obstacle may be on the robot's cell" in s["cannot_recover"], s
    assert "cornered" in s["assumption_details"][-1]
    # without the retreat the run stops at its first break
    bare = NavigationExecutor(mission, a, ObstaclePolicy(mission.belief, "reckless", 2), recovery=_NoRelation(rec),
                              retreat=False).run(40)
    first = min(_break_steps(cornered))
    assert "cannot_recover" not in bare.summary() and len(bare.steps) == first + 1 and len(bare.assumption_breaks) == 1
