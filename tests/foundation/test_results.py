"""The figures README.md and docs/results.md quote are generated, and match what the code does.

- the committed docs/results.md and README's block are exactly what docs/results.json renders to
  (nobody edited the numbers by hand);
- a cheap rerun of the default mission (``gaitkeeper sim --no-cassie``: the same navigation and
  motion planning as ``make sim``, without IK or video) plans the committed keyframes, walking
  time and counts;
- ``make sim`` fails loudly, naming the fix, when it cannot load Cassie.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from bench import results

REPO = results.REPO


def test_committed_docs_are_what_the_json_renders_to():
    data = results.load()
    assert "sim" in data, "docs/results.json has no make sim figures (run make sim)"
    assert results.RESULTS_MD.read_text(encoding="utf-8") == results.render_results_md(data)
    readme = results.README.read_text(encoding="utf-8")
    assert results.splice_readme(readme, results.render_sim_block(data["sim"])) == readme


def test_the_generator_rewrites_a_drifted_readme(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text(f"intro\n{results.BEGIN}\nkeyframes planned | 193\n{results.END}\nrest\n")
    sim = {"spec": "specs/pickup.ltl", "seed": 0, "obstacle": "adversarial", "keyframes": 177}
    results.write_all({"sim": sim}, results_json=tmp_path / "r.json", results_md=tmp_path / "r.md", readme=readme)
    text = readme.read_text()
    assert "| keyframes planned | 177 |" in text and "193" not in text
    assert text.startswith("intro\n") and text.endswith("rest\n")
    with pytest.raises(ValueError):
        results.splice_readme("no markers here", "x")


def _sim(tmp_path, *extra, env=None):
    return subprocess.run([sys.executable, "-m", "gaitkeeper", "sim", "--spec", "specs/pickup.ltl", "--seed", "0",
                           "--out", str(tmp_path), *extra], cwd=REPO, capture_output=True, text=True,
                          env=env, timeout=600)


def test_a_rerun_of_the_default_mission_plans_the_committed_figures(tmp_path):
    committed = results.load()["sim"]
    run = _sim(tmp_path, "--no-cassie", "--steps", str(committed["navigation_steps"]))
    # a run with collisions (footprint-wall contacts included) fails, and the figures say so
    assert run.returncode == (1 if committed["collisions"] else 0), run.stderr
    fresh = results.sim_figures(json.loads((tmp_path / "metrics.json").read_text()))
    for key in ("navigation_steps", "keyframes", "walking_s", "collisions", "static_contacts",
                "min_static_clearance_m", "violations", "assumption_breaks",
                "goal_visits", "max_tracking_error_m", "min_obstacle_distance_m"):
        assert fresh[key] == committed[key], f"{key}: docs/results.json says {committed[key]}, a rerun " \
                                             f"plans {fresh[key]} (run make sim to regenerate)"


def test_sim_without_cassie_fails_and_names_the_fix(tmp_path):
    env = dict(os.environ, MENAGERIE_ROOT=str(tmp_path / "nonexistent"))
    run = _sim(tmp_path, "--steps", "2", "--no-video", env=env)
    assert run.returncode == 1
    assert "MENAGERIE_ROOT" in run.stderr and "--no-cassie" in run.stderr and "Traceback" not in run.stderr
