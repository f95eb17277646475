"""Campaigns on local processes and on Ray, with results that survive (docs/sim.md).

One local Ray cluster (2 CPUs) serves the whole module. Independent truth: the same campaign
run uninterrupted on the other executor (or in this process, one seed after another), the
seeds themselves (each exactly once in the results file) and episode functions whose results
are known by construction.
"""

from __future__ import annotations

import functools
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from sim.campaign import run_recorded, summarise, summary_line
from sim.results import ResultsError, ResultsFile

REPO = Path(__file__).resolve().parents[2]
TINY = REPO / "tests/sim_executor/specs/tiny_nav.ltl"
GK = [sys.executable, "-m", "gaitkeeper"]
CONFIG = {"spec": "fake", "steps": 1}


def fake_episode(seed: int) -> dict:
    return {"seed": seed, "collisions": 0, "violations": 0, "assumption_breaks": 0,
            "goal_visits": {"a": 1 + seed % 3, "b": 2}, "min_obstacle_distance": 1.0 + seed / 8}


def raising_episode(seed: int) -> dict:
    if seed == 3:
        raise ValueError("the obstacle left the map")
    return fake_episode(seed)


def killable_episode(seed: int, marker: str) -> dict:
    """Seed 5, the first time it runs, waits to be killed (it writes its process id to
    ``marker/pid``); every other run is :func:`fake_episode`."""
    once = Path(marker) / "once"
    if seed == 5 and not once.exists():
        once.write_text("")
        tmp = Path(marker) / "pid.tmp"
        tmp.write_text(str(os.getpid()))
        tmp.rename(Path(marker) / "pid")
        time.sleep(120)
    return fake_episode(seed)


@pytest.fixture(scope="module")
def ray_cluster():
    ray = pytest.importorskip("ray")
    from ray import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers need not import tests/
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    yield ray
    ray.shutdown()


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A folder with the tiny navigation spec's automaton synthesized (``automata/``)."""
    folder = tmp_path_factory.mktemp("tiny")
    # the automaton goes where -o says (without it, synth writes to the spec's project: the checkout)
    proc = subprocess.run(GK + ["synth", str(TINY), "-o", str(folder / "automata" / "tiny_nav.gka"),
                                "--build-dir", str(folder / "build"), "--quiet"],
                          cwd=folder, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return folder


def _records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def _run(fn, seeds, path, executor, workers=2, resume=False, config=CONFIG):
    with ResultsFile(path, config, resume=resume, quiet=True) as results:
        return run_recorded(fn, seeds, results, executor=executor, workers=workers, progress=False)


def test_real_episodes_give_the_same_summary_on_every_executor(tmp_path, tiny, ray_cluster):
    from sim.episode import run_episode

    episode = functools.partial(run_episode, spec=str(TINY), automaton=str(tiny / "automata/tiny_nav.gka"),
                                obstacle="adversarial", steps=40, action_spec=None)
    seeds = list(range(10))
    here = _run(episode, seeds, tmp_path / "one.jsonl", "local", workers=1)
    local = _run(episode, seeds, tmp_path / "local.jsonl", "local")
    on_ray = _run(episode, seeds, tmp_path / "ray.jsonl", "ray")
    assert here == local == on_ray
    assert summary_line(summarise(local)) == summary_line(summarise(on_ray))
    assert summarise(local)["min_goal_visits"] >= 1  # the episodes did something
    for name in ("local", "ray"):
        assert sorted(r["seed"] for r in _records(tmp_path / f"{name}.jsonl")) == seeds


@pytest.mark.parametrize("executor", ["local", "ray"])
def test_an_episode_that_raises_is_recorded_and_counted(tmp_path, executor, request):
    if executor == "ray":
        request.getfixturevalue("ray_cluster")
    episodes = _run(raising_episode, list(range(8)), tmp_path / "r.jsonl", executor)
    assert episodes[3] == {"seed": 3, "error": "ValueError: the obstacle left the map"}
    assert all("error" not in e for i, e in enumerate(episodes) if i != 3)
    s = summarise(episodes)
    assert s["errors"] == 1 and s["episodes"] == 8
    assert summary_line(s).endswith("errors=1")
    [bad] = [r for r in _records(tmp_path / "r.jsonl") if r["error"]]
    assert bad["seed"] == 3 and bad["metrics"] is None


def test_a_killed_ray_worker_is_retried(tmp_path, ray_cluster):
    marker = tmp_path / "marker"
    marker.mkdir()
    killed = []

    def killer():
        deadline = time.monotonic() + 300
        while not (marker / "pid").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        pid = int((marker / "pid").read_text())
        os.kill(pid, signal.SIGKILL)
        killed.append(pid)

    t = threading.Thread(target=killer, daemon=True)
    t.start()
    fn = functools.partial(killable_episode, marker=str(marker))
    episodes = _run(fn, list(range(12)), tmp_path / "k.jsonl", "ray")
    t.join(5)
    assert killed and killed[0] != os.getpid()
    assert episodes == [fake_episode(s) for s in range(12)]
    assert summarise(episodes)["errors"] == 0
    assert sorted(r["seed"] for r in _records(tmp_path / "k.jsonl")) == list(range(12))


def test_resume_skips_done_seeds_cuts_a_torn_line_and_refuses_another_config(tmp_path):
    path = tmp_path / "r.jsonl"
    first = _run(fake_episode, list(range(4)), path, "local", workers=1)
    with open(path, "ab") as fh:
        fh.write(b'{"seed": 4, "config_hash": "ab')  # a write torn by a kill
    calls = []

    def counting(seed):
        calls.append(seed)
        return fake_episode(seed)

    again = _run(counting, list(range(6)), path, "local", workers=1, resume=True)
    assert calls == [4, 5] and again[:4] == first
    assert sorted(r["seed"] for r in _records(path)) == list(range(6))
    with pytest.raises(ResultsError, match=r'steps: 1 -> 2'):
        _run(fake_episode, list(range(6)), path, "local", workers=1, resume=True, config={**CONFIG, "steps": 2})
    assert sorted(r["seed"] for r in _records(path)) == list(range(6))  # untouched by the refusal


def test_the_torn_line_message(tmp_path, capsys):
    path = tmp_path / "r.jsonl"
    _run(fake_episode, [0], path, "local", workers=1)
    with open(path, "ab") as fh:
        fh.write(b'{"seed": 1, "con')
    ResultsFile(path, CONFIG, resume=True).close()
    assert f"{path}: ignoring a torn last line (16 bytes, from an interrupted run)" in capsys.readouterr().err
    assert path.read_bytes().endswith(b"}\n")


def test_a_results_file_has_one_writer(tmp_path):
    path = tmp_path / "r.jsonl"
    with ResultsFile(path, CONFIG, resume=False):
        with pytest.raises(ResultsError, match="another campaign is writing"):
            ResultsFile(path, CONFIG, resume=True)


def _campaign(tiny, results, *extra, **kw):
    argv = GK + ["campaign", "--spec", str(TINY), "--action-spec", "none", "--episodes", "40", "--steps", "80",
                 "--workers", "2", "--no-progress", "--results", str(results), "--out", str(results) + ".json",
                 *extra]
    return subprocess.Popen(argv, cwd=tiny, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, **kw)


def _wait_lines(path: Path, n: int, proc) -> None:
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        if path.exists() and path.read_bytes().count(b"\n") >= n:
            return
        time.sleep(0.05)
    raise AssertionError(f"{path} did not reach {n} lines: {proc.communicate()}")


def test_sigkill_then_resume_gives_the_uninterrupted_summary(tiny, tmp_path):
    # navigation only (--action-spec none): nothing is re-checked, so every complete run exits 1
    # and says "not checked" (docs/sim.md); the results file is what this test is about
    whole = _campaign(tiny, tmp_path / "whole.jsonl")
    out, err = whole.communicate(timeout=600)
    assert whole.returncode == 1 and "not checked" in err, err
    results = tmp_path / "killed.jsonl"
    victim = _campaign(tiny, results)
    _wait_lines(results, 5, victim)
    os.killpg(victim.pid, signal.SIGKILL)  # the campaign and its workers, no cleanup at all
    victim.wait()
    assert victim.returncode == -signal.SIGKILL
    done_before = results.read_bytes().count(b"\n")
    assert done_before < 40
    with open(results, "ab") as fh:
        fh.write(b'{"seed": 17, "config_hash"')
    resumed = _campaign(tiny, results, "--resume")
    rout, rerr = resumed.communicate(timeout=600)
    assert resumed.returncode == 1 and "not checked" in rerr, rerr
    assert "ignoring a torn last line" in rerr
    assert rout.strip().splitlines()[-1] == out.strip().splitlines()[-1]
    seeds = [r["seed"] for r in _records(results)]
    assert sorted(seeds) == list(range(40))
    assert json.loads(Path(str(results) + ".json").read_text())["summary"] == \
        json.loads((tmp_path / "whole.jsonl.json").read_text())["summary"]
    changed = _campaign(tiny, results, "--resume", "--obstacle", "random")
    _, cerr = changed.communicate(timeout=600)
    assert changed.returncode == 1
    assert 'obstacle: "adversarial" -> "random"' in cerr and "Traceback" not in cerr


def test_ctrl_c_stops_the_campaign_and_its_workers_with_whole_lines(tiny, tmp_path):
    results = tmp_path / "c.jsonl"
    proc = _campaign(tiny, results)
    _wait_lines(results, 3, proc)
    children = [int(p) for p in subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True,
                                               text=True).stdout.split()]
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    took = time.monotonic() - sent
    assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err, err
    assert took < 2.0
    data = results.read_bytes()
    assert data.endswith(b"\n")
    assert all(json.loads(line)["metrics"] for line in data.splitlines())
    time.sleep(0.2)
    alive = [c for c in children if Path(f"/proc/{c}").exists()
             and Path(f"/proc/{c}/stat").read_text().split(") ")[1][0] != "Z"]
    assert children and not alive


def test_physics_without_the_action_planner_is_refused(tiny):
    proc = subprocess.run(GK + ["campaign", "--physics", "--spec", str(TINY), "--action-spec", "none",
                                "--episodes", "2"], cwd=tiny, capture_output=True, text=True)
    assert proc.returncode == 2
    assert "--physics needs the action planner's spec" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_physics_episodes_go_through_the_campaign_path():
    """``--physics`` reaches the physics controller's episode function (sim/physics/campaign.py),
    with the arguments it takes, through the same executors and results file."""
    import argparse
    import inspect

    from sim.campaign_setup import episode_function, physics_episode
    from sim.physics.campaign import physics_episode as real

    assert physics_episode() is real
    args = argparse.Namespace(physics=True, spec="a.ltl", obstacle="ambush", steps=5, patience=3)
    fn = episode_function(args, "a.gka", "action.ltl")
    assert fn.func is real
    assert set(fn.keywords) <= set(inspect.signature(real).parameters)
    assert fn.keywords["obstacle"] == "ambush" and fn.keywords["action_spec"].endswith("action.ltl")


def dying_episode(seed: int) -> dict:
    if seed == 2:
        os._exit(3)  # the worker process dies mid-episode (as a segfault or the OOM killer would)
    return fake_episode(seed)


def test_a_local_worker_that_dies_ends_only_its_episode_as_an_error(tmp_path):
    episodes = _run(dying_episode, list(range(9)), tmp_path / "d.jsonl", "local")
    assert episodes[2] == {"seed": 2, "error": "WorkerDied: the worker process ended with status 3"}
    assert [e for i, e in enumerate(episodes) if i != 2] == [fake_episode(s) for s in range(9) if s != 2]
    assert summarise(episodes)["errors"] == 1
