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

    def __init__(self, goals=()):
        self.goals = goals

    def summary(self):
        return {"collisions": 0, "assumption_breaks": 0, "goal_visits": {g: 1 for g in self.goals}}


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
