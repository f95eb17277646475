"""The mission corpus (tests/missions/specs): missions beyond the bundled one, on other maps, with
1 to 4 goals of other names, a blind pocket, three floor heights and stairs in all four
directions, up and down (terrace: two flights descending south; quay: flights rising east and
south; ascent: a flight descending south climbed first), each synthesized, verified, simulated and run as a 20-episode campaign; and the
simulator's contract with a spec (docs/sim.md): located errors that name what a spec lacks
(also a stair the action game cannot walk), goals read from the spec.

Budget: the corpus runs in well under a minute on 2 cores: the automata are committed (synthesis
is checked to reproduce them byte for byte), the sims run without Cassie (``--no-cassie``: the
MuJoCo IK of one run costs minutes; the MuJoCo run of a corpus mission is in docs/sim.md) and
the campaigns are short.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
SPECS = HERE / "specs"
AUTOMATA = HERE / "automata"
MISSIONS = sorted(p.stem for p in SPECS.glob("*.ltl"))
#: Missions whose motion layer still brings Cassie's footprint into a wall (the clearance check
#: counts every contact as a collision); a pending mission without contacts fails: take it off.
#: Empty since the end foot (specs/action.ltl's end_foot, docs/sim.md "The play the executor
#: takes"): ferry (16 contacts at patience 5), quay (40) and terrace (120 on its old map) were all
#: turns entered on the turn's own foot, which walk 10 fine cells along the old heading into a
#: wall ahead or beside a flight; the executor now ends the move before such a turn on the other
#: foot.  Measured then: 0 contacts in each of the three 20 x 60-step campaigns.
#: patrol was here from session 9 to 10: at its derived patience 2, 9 of 20 episodes turned south
#: from the east at r1c3 on the turn's own foot, 0.018 m into wall r1c4, because the straight
#: move before it, entered 11 off its line, has no play ending on the other foot; the executor
#: now looks two moves ahead (sim.motion.LOOKAHEAD) and takes a play of the turn into r1c2 that
#: ends 9 off on the right foot, after which the straight move ends on the left one
#: (tests/sim_executor/test_wall_contacts.py builds that corner).  Measured: 0 contacts in 20.
WALL_CONTACTS_PENDING: set = set()
#: Patience given to a mission's campaign instead of the derived default (sim/patience.py).
#: Empty: ferry ran at 5 while the derivation gave 11 at 60 steps (4 blockings; the adversary
#: yields for one step and blocks again after each move on the lower floor, so no episode got
#: back to the stair).  The derivation now counts that head-on return (12 blockings, patience 3):
#: both goals in 20 of 20 episodes, 0 contacts.
PATIENCE: dict = {}
#: Synthesized afresh in make test (the smallest, and terrace, whose map was changed to make it
#: well-separated: about 3 s of CPU); every mission's automaton is checked current, and
#: bench/bench_missions.py re-synthesizes the whole corpus.
SYNTH_IN_TEST = ("beacon", "lanes", "terrace")
STEPS = 60
#: Missions whose far goals are not reached because the spec is not well-separated: the robot's
#: strategy can stop where no obstacle behaviour meets assumption (c) (lanes: under the end of
#: the divider, r1c1, every cell it sees is within 2 steps and the hidden belief never shrinks),
#: and wins by the environment's violation.  ``gaitkeeper explain`` prints that play (checked by
#: test_lanes_is_not_well_separated); no obstacle policy can help, the spec must change.
#: (terrace had the same defect on its 7 x 6 map, stopping in r1c1 beside the upper flight; its
#: map now has a middle floor two rows deep and is well-separated: tests/missions/specs/terrace.ltl.)
UNREACHED_PENDING = {"lanes": "the spec is not well-separated: the robot stops where assumption (c) cannot hold"}


def _gk(args, cwd, **kw):
    env = dict(os.environ, **kw.pop("env", {}))
    return subprocess.run([sys.executable, "-m", "gaitkeeper", *args], capture_output=True, text=True,
                          cwd=cwd, env=env, **kw)


def test_the_corpus_has_the_missions_the_issue_asks_for():
    from sim.mission import load_mission

    missions = {m: load_mission(SPECS / f"{m}.ltl") for m in MISSIONS}
    assert len(missions) >= 6
    counts = sorted(len(m.goals) for m in missions.values())
    assert counts[0] == 1 and counts[-1] == 4 and 3 in counts
    sizes = {(m.grid.rows, m.grid.cols) for m in missions.values()}
    assert len(sizes) >= 5 and (5, 11) not in sizes  # other sizes than pickup's 5 x 11
    names = {g.label.split(" (")[0] for m in missions.values() for g in m.goals}
    assert not any("pickup" in n or "dropoff" in n for n in names)
    assert sum(bool(m.grid.stairs) for m in missions.values()) >= 3
    floors = {round(m.grid.height(c), 3) for m in missions.values() for c in m.grid.cells
              if m.grid.is_free(c) and c not in m.grid.stairs}
    assert len(floors) >= 3  # several floor heights


@pytest.fixture(scope="module")
def synthesized(tmp_path_factory, repo):
    """The SYNTH_IN_TEST missions synthesized afresh (two at a time): {mission: (status, stderr, path,
    stdout)}."""
    out = tmp_path_factory.mktemp("synth")

    def synth(m):
        target = out / f"{m}.gka"
        r = _gk(["synth", str(SPECS / f"{m}.ltl"), "-o", str(target), "--build-dir", str(out / "build"), "--quiet"],
                repo)
        return m, (r.returncode, r.stderr, target, r.stdout)

    with ThreadPoolExecutor(2) as pool:
        return dict(pool.map(synth, SYNTH_IN_TEST))


@pytest.mark.parametrize("mission", MISSIONS)
def test_every_committed_automaton_is_current(mission):
    from sim.automata_io import automaton_path, current_hash
    from synthesis import read_automaton

    path = automaton_path(SPECS / f"{mission}.ltl")
    assert path == AUTOMATA / f"{mission}.gka"  # the corpus folder is the specs' project
    assert read_automaton(path).slugsin_sha256 == current_hash(SPECS / f"{mission}.ltl")


@pytest.mark.parametrize("mission", SYNTH_IN_TEST)
def test_synthesis_reproduces_the_committed_verified_automaton(synthesized, mission):
    status, stderr, path, _ = synthesized[mission]
    assert status == 0, stderr  # synth verifies the strategy independently before writing it
    assert path.read_bytes() == (AUTOMATA / f"{mission}.gka").read_bytes()


def test_lanes_is_not_well_separated(synthesized):
    """Why lanes is in UNREACHED_PENDING: synth's well-separation check warns (an exit-0 warning),
    and beacon, whose goals are all reached, gets no such warning."""
    lanes, beacon = synthesized["lanes"][3], synthesized["beacon"][3]
    assert "warning: not well-separated: the system can force the environment to violate" in lanes
    assert "assumptions: well-separated" in beacon and "not well-separated" not in beacon
    # terrace, once in UNREACHED_PENDING for the same warning, on its new map
    terrace = synthesized["terrace"][3]
    assert "assumptions: well-separated" in terrace and "not well-separated" not in terrace


def test_verify_accepts_a_committed_automaton_and_rejects_another_missions(repo):
    ok = _gk(["verify", str(SPECS / "lanes.ltl"), str(AUTOMATA / "lanes.gka")], repo)
    assert ok.returncode == 0, ok.stderr
    wrong = _gk(["verify", str(SPECS / "lanes.ltl"), str(AUTOMATA / "beacon.gka")], repo)
    assert wrong.returncode != 0


@pytest.fixture(scope="module")
def campaigns(tmp_path_factory):
    """A 20-episode campaign of every mission, with the motion layer and the derived default
    patience (except PATIENCE's), run from a folder outside the checkout with the spec given by
    absolute path.

    Each campaign runs on one worker process (``--workers 1``), two missions at a time: the
    summary does not depend on the workers (they are not part of the campaign's configuration,
    sim/campaign_setup.py), but every worker starts with cold play caches and plans the motion
    layer's plays again, so two workers per campaign cost 1.7 times the CPU (ascent: 10.6 against
    6.2 s, the same summary). tests/campaigns and tests/sim_executor/test_sim_cli.py run the
    worker pool."""
    cwd = tmp_path_factory.mktemp("elsewhere")

    def run(m):
        out = cwd / f"{m}.json"
        r = _gk(["campaign", "--spec", str(SPECS / f"{m}.ltl"), "--episodes", "20", "--steps", str(STEPS),
                 "--workers", "1", "--no-progress", "--out", str(out), "--results", str(cwd / f"{m}.jsonl")]
                + (["--patience", str(PATIENCE[m])] if m in PATIENCE else []), cwd)
        return m, (r, json.loads(out.read_text()) if out.is_file() else None)

    with ThreadPoolExecutor(2) as pool:
        results = dict(pool.map(run, MISSIONS))
    results["_cwd"] = cwd
    return results


@pytest.mark.parametrize("mission", MISSIONS)
def test_campaign_counts_every_goal_by_its_source_line(campaigns, mission):
    r, summary = campaigns[mission]
    assert summary is not None, r.stderr
    text = (SPECS / f"{mission}.ltl").read_text().splitlines()
    # independent truth: the spec's own `always eventually` lines
    lines = [i + 1 for i, line in enumerate(text) if re.match(r"\s*guarantee\s+always\s+eventually\b", line)]
    goals = summary["summary"]["goals"]
    assert sorted(int(g.rsplit(":", 1)[1].rstrip(")")) for g in goals) == lines
    assert summary["config"]["navigation_only"] is False and summary["summary"]["motion_layer"] is True
    for e in summary["episodes"]:
        assert set(e["goal_visits"]) == set(goals)
        assert e["assumption_breaks"] == 0 and e["violations"] == 0, e
    # every goal reached in some episode
    reached = summary["summary"]["goal_reached_episodes"]
    if mission in UNREACHED_PENDING:
        assert not all(n > 0 for n in reached.values()), f"{mission} reaches every goal now: take it off the list"
        pytest.xfail(f"goals not reached: {reached} ({UNREACHED_PENDING[mission]})")
    assert all(n > 0 for n in reached.values()), summary["summary"]
    assert not list(campaigns["_cwd"].glob("automata")) and not list(campaigns["_cwd"].glob("build"))


@pytest.mark.parametrize("mission", MISSIONS)
def test_campaign_is_collision_free(campaigns, mission):
    r, summary = campaigns[mission]
    s = summary["summary"]
    if mission in WALL_CONTACTS_PENDING:
        # the contacts are the only failure, and they are counted as collisions and fail the run
        assert s["static_contacts"] > 0, f"{mission} has no wall contacts now: take it off WALL_CONTACTS_PENDING"
        assert s["collisions"] >= s["static_contacts"] and r.returncode == 1
        pytest.xfail(f"{s['static_contacts']} footprint-wall contacts: the motion layer's looping turns "
                     "(pending the motion-layer rework)")
    assert s["collisions"] == 0 and s["static_contacts"] == 0, summary["episodes"][0]
    assert r.returncode == 0, r.stderr


def test_campaigns_walk_every_stair_every_way_with_every_foot_on_a_tread(campaigns):
    """Between them, the stair missions walk stairs in all four directions, up and down, both
    onto a stair cell and off it (the action game's terrain input of each move, counted by the
    motion layer), and the footing check (every foothold on the ground MuJoCo builds,
    sim/footing.py) finds nothing; tests/sim_executor/test_stairs.py makes that check fire."""
    walked = set()
    for mission in MISSIONS:
        _, summary = campaigns[mission]
        assert summary["summary"]["footing_errors"] == 0, mission
        for e in summary["episodes"]:
            walked |= {k for k, n in e["terrain_moves"].items() if n and not k.startswith("flat")}
            assert e["footing_errors"] == 0, (mission, e["violation_details"])
    every = {f"{way}_{where} {d}" for way in ("down", "up") for where in ("here", "ahead")
             for d in ("north", "east", "south", "west")}
    assert walked <= every and WAYS_NOT_WALKED_PENDING <= every
    assert walked == every - WAYS_NOT_WALKED_PENDING, sorted(walked & WAYS_NOT_WALKED_PENDING)
    # every direction and way is walked by the action game's own plays in test_stairs.py and
    # test_plays.py; a pending way is one the 60-step campaigns do not walk yet
    if WAYS_NOT_WALKED_PENDING:
        pytest.xfail(f"not walked in the corpus campaigns: {sorted(WAYS_NOT_WALKED_PENDING)}")


#: Stair moves no corpus campaign walks in 60 steps: empty.  terrace walks lookout -> cafe ->
#: garage, down both flights, in every episode and climbs back north only after 60 steps
#: (starting it on the cafe or the garage instead, tried, left a goal unreached in 60 steps), so
#: the climbs north ("up_ahead north", "up_here north") were pending until ascent (session 10),
#: whose robot starts below a flight descending south and climbs it on its first leg, in every
#: episode.  quay's descents north and west are walked since its derived patience is 1 at 60
#: steps (5 before sim/patience.py counted the head-on return).
WAYS_NOT_WALKED_PENDING: set = set()


@pytest.mark.parametrize("mission", ["beacon", "pocket"])
def test_sim_without_cassie_from_another_folder(tmp_path, mission):
    out = tmp_path / "out"
    r = _gk(["sim", "--spec", str(SPECS / f"{mission}.ltl"), "--steps", "12", "--no-cassie", "--no-video",
             "--snapshot", "10", "--out", "out"] + (["--animation"] if mission == "beacon" else []), tmp_path)
    metrics = json.loads((out / "metrics.json").read_text())
    contacts = metrics["motion"]["static_contacts"]
    # contacts are collisions; a goal with no visit in the 12 steps fails the run too, named in one line
    unreached = [g for g, n in metrics["navigation"]["goal_visits"].items() if n == 0]
    assert r.returncode == (1 if contacts or unreached else 0), r.stderr[-2000:]
    assert metrics["unreached_goals"] == unreached
    named = [ln for ln in r.stderr.splitlines() if "not reached in 12 navigation steps" in ln]
    assert len(named) == (1 if unreached else 0) and all(g in named[0] for g in unreached), r.stderr[-2000:]
    assert metrics["mujoco"]["skipped"] and "mujoco=skipped (--no-cassie)" in r.stdout
    labels = [g["goal"] for g in metrics["goals"]]
    assert sorted(labels) == sorted(metrics["navigation"]["goal_visits"])  # metrics.json sorts its keys
    for g in metrics["goals"]:  # each goal frames the cell its text names
        name = re.match(r"robot = (\w+)", g["goal"]).group(1)
        assert g["cells"] == [name]
    assert (out / "topdown_t10.png").is_file() and (out / "topdown.gif").is_file() == (mission == "beacon")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # nothing else written here


@pytest.mark.parametrize("flawed, missing", [
    ("no_goals", ["at least one goal, an 'always eventually' guarantee", "one variable over the headings"]),
    ("no_belief", ["at least one belief declaration", "one system variable over the navigation actions"]),
])
def test_a_spec_lacking_the_vocabulary_gets_located_errors_naming_it(repo, tmp_path, flawed, missing):
    spec = HERE / "flawed" / f"{flawed}.ltl"
    r = _gk(["sim", "--spec", str(spec), "--no-cassie", "--build-dir", str(tmp_path)], repo)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    heads = [ln for ln in r.stderr.splitlines() if ": error: " in ln]
    assert len(heads) == len(missing)
    for what in missing:
        (line,) = [h for h in heads if what in h]
        assert re.match(rf"{re.escape(str(spec))}:\d+:\d+: error: the simulator needs ", line), line
    assert not list(tmp_path.iterdir())  # the contract is checked before anything is synthesized


def test_a_stair_the_action_game_cannot_walk_gets_located_errors(repo, tmp_path):
    """The stair rules of the contract (sim.terrain.stair_problems): a stair cell open at its
    side and joining floors 0.8 m apart is refused before anything is synthesized, each error at
    the stair's character in the layout."""
    spec = HERE / "flawed" / "open_stair.ltl"
    r = _gk(["sim", "--spec", str(spec), "--no-cassie", "--build-dir", str(tmp_path)], repo)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    heads = [ln for ln in r.stderr.splitlines() if ": error: " in ln]
    assert len(heads) == 2, r.stderr
    row = next(i for i, ln in enumerate(spec.read_text().splitlines(), 1) if '"..^.B"' in ln)
    col = spec.read_text().splitlines()[row - 1].index("^") + 1
    for what in ("stair r1c2 can be entered from the side (r0c2)", "stair r1c2 joins floors 0.80 m apart"):
        (line,) = [h for h in heads if what in h]
        assert line.startswith(f"{spec}:{row}:{col}: error: "), line
    assert not list(tmp_path.iterdir())
