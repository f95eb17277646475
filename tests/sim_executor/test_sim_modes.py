"""`gaitkeeper sim`'s playback modes: the IK playback is the default (and `--kinematic`),
`--physics` is opt-in, both get the plan of `sim.mission_run.plan_mission`, and contradictory
modes are usage errors (issue 12).  Planning and both back ends are replaced by recorders: the
dispatch is what is tested here (planning has its own tests)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import sim.cli
import sim.mission_run
import sim.motion
import sim.physics.cli
import sim.render
from sim.cli import sim_main


class _Run:
    steps = [0, 1]
    #: goal label -> visits to report instead of 1 (test_an_unreached_goal_...)
    visits: dict = {}

    def __init__(self, goals=()):
        self.goals = goals

    def summary(self):
        return {"collisions": 0, "assumption_breaks": 0,
                "goal_visits": {g: self.visits.get(g, 1) for g in self.goals}}


PLAN = SimpleNamespace(com_pos=np.zeros((7, 3)))
MOTION = {"keyframes": 0, "checked": 0, "violations": 0, "continuous_collisions": 0, "max_tracking_error": 0.0,
          "duration": 1.0, "static_contacts": 0}


@pytest.fixture
def recorded(monkeypatch, repo):
    """Replace planning and both back ends by recorders; returns the list of back ends called
    with the plan each was handed."""
    calls = []

    def fake_plan(mission, nav, game, *, obstacle, seed, steps, patience, recovery=None, recovery_automaton=None,
                  choose=None):
        return sim.mission_run.PlannedMission(mission, _Run(mission.goal_labels), None, PLAN, dict(MOTION), {})

    def fake_render(plan, terrain, out, **kw):
        calls.append(("kinematic", plan))
        return {"ok": True, "checks": {}, "skipped": []}

    def fake_physics(prog, args, plan, terrain, run, motion, action, out):
        calls.append(("physics", plan))
        return 0

    monkeypatch.setattr(sim.cli, "_prepare", lambda args, p: (args.spec or sim.cli.DEFAULT_SPEC, None, None,
                                                              args.action_spec or sim.cli.DEFAULT_ACTION_SPEC,
                                                              None, None))
    monkeypatch.setattr(sim.motion.ActionGame, "load", classmethod(lambda cls, *a: None))
    monkeypatch.setattr(sim.mission_run, "plan_mission", fake_plan)
    monkeypatch.setattr(sim.render, "render_run", fake_render)
    monkeypatch.setattr(sim.physics.cli, "physics_sim", fake_physics)
    monkeypatch.chdir(repo)
    return calls


@pytest.mark.parametrize("flags, backend", [([], "kinematic"), (["--kinematic"], "kinematic"),
                                            (["--physics"], "physics")])
def test_the_default_is_the_ik_playback_and_physics_is_opt_in(recorded, tmp_path, flags, backend):
    assert sim_main(["--no-video", "--out", str(tmp_path), *flags], "gaitkeeper sim") == 0
    assert recorded == [(backend, PLAN)]


@pytest.mark.parametrize("flags", [["--kinematic", "--physics"], ["--physics", "--no-cassie"]])
def test_contradictory_modes_are_usage_errors(recorded, capsys, flags):
    assert sim_main(flags, "gaitkeeper sim") == 2
    err = capsys.readouterr().err
    assert "error:" in err and len(err.strip().splitlines()) == 1
    assert recorded == []


@pytest.mark.parametrize("flags", [[], ["--physics"]])
def test_an_unreached_goal_is_named_in_one_line_and_fails_the_run(recorded, capsys, monkeypatch, tmp_path, flags):
    """A goal with no visit in the run (the environment kept the robot from it, or the run was
    too short) is the mission not done: one line names every such goal by its label and the run
    exits 1; --allow-unreached makes the line a warning and the run exit 0 (README, "Exit
    statuses")."""
    from sim.mission import load_mission

    labels = load_mission(sim.cli.DEFAULT_SPEC).goal_labels  # the fixture runs in the checkout
    assert len(labels) == 2
    monkeypatch.setattr(_Run, "visits", {labels[1]: 0})
    assert sim_main(["--no-video", "--out", str(tmp_path), *flags], "gaitkeeper sim") == 1
    err = capsys.readouterr().err.splitlines()
    (line,) = [ln for ln in err if "not reached" in ln]
    assert line.startswith("gaitkeeper sim: error: 1 of 2 goal(s) not reached in 2 navigation steps: ")
    assert labels[1] in line and labels[0] not in line
    assert line.endswith("more --steps or a lower --patience, or --allow-unreached to accept it)")
    assert sim_main(["--no-video", "--out", str(tmp_path), "--allow-unreached", *flags], "gaitkeeper sim") == 0
    (line,) = [ln for ln in capsys.readouterr().err.splitlines() if "not reached" in ln]
    assert line.startswith("gaitkeeper sim: warning: 1 of 2 goal(s) not reached") and labels[1] in line
    # the flag given is not suggested again
    assert line.endswith("more --steps or a lower --patience)") and "--allow-unreached" not in line
    if not flags:  # metrics.json names them too
        import json

        assert json.loads((tmp_path / "metrics.json").read_text())["unreached_goals"] == [labels[1]]
    # every goal reached: no such line, exit 0
    monkeypatch.setattr(_Run, "visits", {})
    assert sim_main(["--no-video", "--out", str(tmp_path), *flags], "gaitkeeper sim") == 0
    assert "not reached" not in capsys.readouterr().err


_PHYSICS_SIM = sim.physics.cli.physics_sim  # the real one (the fixture replaces it by a recorder)
_PHYS_OK = {"falls": 0, "completed": True, "steps_taken": 3, "steps_planned": 3, "foothold_error_mean": 0.0,
            "foothold_error_max": 0.0, "com_rms_error": 0.0, "heading_error_max": 0.0, "torque_saturation": 0.0,
            "realtime_factor": 1.0, "criteria_violations": 0, "checked": 3, "collisions": 0, "assist": "none",
            "fall": None}


@pytest.mark.parametrize("flags, walker", [([], "psp"), (["--walker", "psp"], "psp"),
                                           (["--walker", "cadence"], "cadence")])
def test_the_walker_option_reaches_run_physics(recorded, monkeypatch, tmp_path, flags, walker):
    """`--physics --walker cadence` hands run_physics walker="cadence"; without it (or with
    `--walker psp`) psp's walker stays the default; metrics.json names the walker (session 13).
    run_physics is a recorder here: no simulation runs."""
    import json

    import sim.physics.run

    handed = []

    def fake_run_physics(plan, terrain, out, **kw):
        handed.append((plan, kw["walker"]))
        return {"physics": dict(_PHYS_OK), "skipped": [], "touchdowns": [], "video": None}

    monkeypatch.setattr(sim.physics.cli, "physics_sim", _PHYSICS_SIM)
    monkeypatch.setattr(sim.physics.run, "run_physics", fake_run_physics)
    assert sim_main(["--no-video", "--out", str(tmp_path), "--physics", *flags], "gaitkeeper sim") == 0
    assert handed == [(PLAN, walker)]
    assert json.loads((tmp_path / "metrics.json").read_text())["walker"] == walker


def test_the_walker_option_needs_physics(recorded, capsys):
    for flags in (["--walker", "cadence"], ["--kinematic", "--walker", "psp"]):
        assert sim_main(flags, "gaitkeeper sim") == 2
        err = capsys.readouterr().err
        assert "--walker" in err and "--physics" in err and len(err.strip().splitlines()) == 1
    assert sim_main(["--physics", "--walker", "ik"], "gaitkeeper sim") == 2
    assert "invalid choice" in capsys.readouterr().err
    assert recorded == []


@pytest.mark.parametrize("walker, called", [("psp", "simulate"), ("cadence", "simulate_cadence")])
def test_run_physics_walks_with_the_walker_named(monkeypatch, tmp_path, walker, called):
    """run_physics builds the world as before and hands it and the plan to psp's walker
    (sim.physics.walker.simulate) or to simulate_cadence with keyframe_cadence() (the first
    call's arguments are recorded, then the run is stopped: no simulation); any other name is a
    ValueError before anything is built."""
    import sim.physics.cadence
    import sim.physics.walker
    import sim.world
    from sim.physics.run import run_physics

    class Stop(Exception):
        pass

    calls = []

    def recorder(name):
        def record(*args, **kw):
            calls.append((name, args, kw))
            raise Stop
        return record

    world = object()
    monkeypatch.setattr(sim.world, "build_world", lambda terrain: world)
    monkeypatch.setattr(sim.physics.walker, "simulate", recorder("simulate"))
    monkeypatch.setattr(sim.physics.cadence, "simulate_cadence", recorder("simulate_cadence"))
    with pytest.raises(Stop):
        run_physics(PLAN, None, tmp_path, video=False, walker=walker)
    ((name, args, kw),) = calls
    assert name == called and args[:2] == (world, PLAN)
    if walker == "cadence":
        assert args[2] == sim.physics.cadence.keyframe_cadence()
    with pytest.raises(ValueError, match="walker 'ik'"):
        run_physics(PLAN, None, tmp_path, video=False, walker="ik")
    assert len(calls) == 1
