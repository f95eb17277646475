"""gaitkeeper campaign / sim on the command line: summary line, JSON, usage errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SPEC = Path(__file__).parent / "specs" / "tiny_nav.ltl"


def _run(args, cwd):
    return subprocess.run([sys.executable, "-m", "gaitkeeper", *args], capture_output=True, text=True, cwd=cwd)


def test_campaign_prints_totals_last_and_writes_the_summary(tmp_path):
    out = tmp_path / "summary.json"
    # run in a scratch folder: the automaton and intermediates go to --build-dir, nothing to the
    # working directory
    r = _run(["campaign", "--spec", str(SPEC), "--navigation-only", "--episodes", "6", "--steps", "60",
              "--workers", "2", "--no-progress", "--out", str(out), "--build-dir", str(tmp_path / "cache")],
             tmp_path)
    assert r.returncode == 0, r.stderr
    last = r.stdout.strip().splitlines()[-1]
    summary = json.loads(out.read_text())
    assert [e["seed"] for e in summary["episodes"]] == list(range(6))
    s = summary["summary"]
    assert last == (f"episodes=6 collisions={s['collisions']} violations={s['violations']} "
                    f"assumption_breaks={s['assumption_breaks']} min_goal_visits={s['min_goal_visits']} "
                    "not checked errors=0")
    assert s["checked"] is None
    assert s["collisions"] == 0 and s["min_goal_visits"] >= 1
    assert (tmp_path / "cache" / "automata" / "tiny_nav.gka").is_file()
    assert not (tmp_path / "automata").exists()
    assert "motion layer: not checked (--navigation-only)" in r.stdout and summary["config"]["navigation_only"]


def test_a_campaign_without_its_motion_layer_fails_unless_asked(tmp_path):
    # without the motion layer nothing executed was re-checked: the campaign says so and fails
    r = _run(["campaign", "--spec", str(SPEC), "--action-spec", "none", "--episodes", "1", "--steps", "20",
              "--workers", "1", "--no-progress", "--out", str(tmp_path / "s.json"),
              "--build-dir", str(tmp_path / "cache")], tmp_path)
    assert r.returncode == 1 and "not checked" in r.stderr and "--navigation-only" in r.stderr, r.stderr
    assert r.stdout.strip().splitlines()[-1].endswith(" not checked errors=0")
    lonely = tmp_path / "lonely.ltl"  # a spec alone: no action.ltl in its project or beside it
    lonely.write_text(SPEC.read_text())
    r = _run(["campaign", "--spec", str(lonely), "--action-spec", str(tmp_path / "missing.ltl"),
              "--episodes", "1"], tmp_path)
    assert r.returncode == 2 and "missing.ltl" in r.stderr and "Traceback" not in r.stderr


def test_bad_arguments_are_one_line_usage_errors(repo):
    for args in (["campaign", "--episodes", "0"], ["sim", "--action-spec", "none"], ["sim", "--steps", "x"]):
        r = _run(args, repo)
        assert r.returncode == 2, (args, r.stderr)
        assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_a_missing_spec_is_a_located_error(repo, tmp_path):
    r = _run(["campaign", "--spec", str(tmp_path / "nope.ltl"), "--action-spec", "none", "--episodes", "1"], repo)
    assert r.returncode == 1 and "nope.ltl" in r.stderr and "Traceback" not in r.stderr


def test_campaign_strategy_recovery_prints_the_recovery_counters(tmp_path):
    # --strategy recovery makes the recovery relation under <build>/strategies/ and the summary
    # line carries recovered, collisions_recovering and cannot_recover (sim/campaign.py); the
    # reckless obstacle of seeds 0-1 jumps next to the robot (recovered), that of seed 2 onto it
    # (a collision; tests/sim_executor/test_recovery.py)
    out = tmp_path / "summary.json"
    r = _run(["campaign", "--spec", str(SPEC), "--action-spec", "none", "--episodes", "3", "--steps", "30",
              "--workers", "1", "--no-progress", "--out", str(out), "--strategy", "recovery", "--obstacle", "reckless",
              "--build-dir", str(tmp_path / "build")],
             tmp_path)
    assert r.returncode == 1, r.stderr
    s = json.loads(out.read_text())["summary"]
    assert (tmp_path / "build" / "strategies" / "recovery" / "tiny_nav.recovery.dddmp").is_file()
    assert s["recovered"] > 0 and s["collisions"] > 0 and s["collisions_recovering"] > 0
    assert (f"assumption_breaks={s['assumption_breaks']} recovered={s['recovered']} "
            f"collisions_recovering={s['collisions_recovering']} "
            f"cannot_recover={s['cannot_recover']} ") in r.stdout.strip().splitlines()[-1]
    bad = _run(["campaign", "--spec", str(SPEC), "--action-spec", "none", "--strategy", "cautious"], tmp_path)
    assert bad.returncode == 2 and "invalid choice: 'cautious'" in bad.stderr and "Traceback" not in bad.stderr
