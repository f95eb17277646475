"""Kill -9 trials of ``gaitkeeper`` subcommands, run from a fork server (tests/faults).

``python tests/faults/forkserver.py PLAN.json`` reads a plan::

    {"seed": 0, "parallel": 2, "trials": 50,
     "argv": ["synth", "{dir}/spec.ltl", "-o", "{dir}/out.gka", ...],   # {dir}: the run's folder
     "root": "/tmp/...", "cwd": "/path/to/repo"}

and prints one JSON object: the clean runs' durations and, per trial, its folder, the chosen
kill delay, whether the run was killed before it ended and its exit status.

Why a fork server: the commands spend most of a run importing modules and compiling specs,
which write nothing. The server imports ``gaitkeeper.cli`` once and runs the command once in
itself (the reference run, ``{root}/clean``), which also fills two memo caches of pure
functions (``compiler.api.compile_spec`` and ``synthesis.loading.load_spec``, keyed by their
arguments; the specs do not change during a test) and psp's own ``analyse`` cache. Each trial
is then a ``fork`` of the server that runs ``gaitkeeper.cli.main(argv)`` -- the real command,
its signal handlers, its children (slugs, pool workers) and its writes -- and is sent SIGKILL
after a delay drawn uniformly (seeded) from [0, 1.5 T], T being the duration of forked clean
runs started ``parallel`` at a time. Trials run ``parallel`` at a time. Last, the command runs once more (forked, not
killed) in the folder of the latest kill, as that kill left it (``recovery``).
"""

from __future__ import annotations

import functools
import json
import os
import random
import signal
import sys
import time


def _memoise(module, name: str) -> None:
    fn = getattr(module, name)
    memo = functools.lru_cache(maxsize=None)(fn)

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return memo(*args, **kwargs)
        except TypeError:  # unhashable arguments
            return fn(*args, **kwargs)

    setattr(module, name, wrapper)


def _run_child(argv: list[str], folder: str, cwd: str) -> int:
    """Fork a child running ``gaitkeeper ARGV`` with output into FOLDER; return its pid."""
    os.makedirs(folder, exist_ok=True)
    pid = os.fork()
    if pid:
        return pid
    try:
        os.setpgid(0, 0)  # its own group, so a stray grandchild is easy to find
        os.chdir(cwd)
        out = os.open(os.path.join(folder, ".stdout"), os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        err = os.open(os.path.join(folder, ".stderr"), os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(out, 1)
        os.dup2(err, 2)
        sys.stdout = os.fdopen(1, "w", buffering=1)
        sys.stderr = os.fdopen(2, "w", buffering=1)
        from gaitkeeper.cli import main

        status = main([a.replace("{dir}", folder) for a in argv])
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    except BaseException:  # noqa: BLE001
        os._exit(99)


def main(plan_path: str) -> int:
    plan = json.load(open(plan_path, encoding="utf-8"))
    argv, root, cwd = plan["argv"], plan["root"], plan["cwd"]
    os.chdir(cwd)
    sys.path.insert(0, cwd)
    import compiler.api
    import synthesis.loading
    import synthesis.synth

    _memoise(compiler.api, "compile_spec")
    _memoise(synthesis.loading, "load_spec")
    synthesis.synth.load_spec = synthesis.loading.load_spec
    from gaitkeeper.cli import main as gk_main

    # the reference run, in the server itself: fills the caches
    clean = os.path.join(root, "clean")
    os.makedirs(clean, exist_ok=True)
    t0 = time.monotonic()
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()) as err:
        status = gk_main([a.replace("{dir}", clean) for a in argv])
    warm = time.monotonic() - t0
    if status != 0:
        print(json.dumps({"error": f"clean run exited {status}", "stderr": err.getvalue()[-2000:]}))
        return 1
    # forked clean runs, as many at once as the trials will run: the duration the kill delays
    # are drawn against
    t0 = time.monotonic()
    pids = [_run_child(argv, os.path.join(root, f"clean-fork{i}"), cwd) for i in range(plan.get("parallel", 2))]
    for pid in pids:
        _, st = os.waitpid(pid, 0)
        if os.waitstatus_to_exitcode(st) != 0:
            print(json.dumps({"error": f"forked clean run exited {os.waitstatus_to_exitcode(st)}"}))
            return 1
    forked = time.monotonic() - t0
    rng = random.Random(plan["seed"])
    trials = [{"dir": os.path.join(root, f"trial{i:03d}"), "delay": rng.uniform(0.0, 1.5 * forked)}
              for i in range(plan["trials"])]
    running: dict[int, tuple[dict, float]] = {}
    todo = list(trials)
    while todo or running:
        while todo and len(running) < plan.get("parallel", 2):
            t = todo.pop(0)
            pid = _run_child(argv, t["dir"], cwd)
            t["pid"] = pid
            running[pid] = (t, time.monotonic())
        time.sleep(0.002)
        now = time.monotonic()
        for pid, (t, started) in list(running.items()):
            done, st = os.waitpid(pid, os.WNOHANG)
            if done:
                t["killed"], t["status"] = False, os.waitstatus_to_exitcode(st)
                del running[pid]
            elif now - started >= t["delay"]:
                os.kill(pid, signal.SIGKILL)
                _, st = os.waitpid(pid, 0)
                code = os.waitstatus_to_exitcode(st)
                t["killed"], t["status"] = code == -signal.SIGKILL, code
                del running[pid]
    # recovery: the command again in the folder of the latest kill, left as the kill left it
    killed = [t for t in trials if t["killed"]]
    recovery = None
    if killed:
        victim = max(killed, key=lambda t: t["delay"])
        before = sorted(os.listdir(victim["dir"]))
        pid = _run_child(argv, victim["dir"], cwd)
        _, st = os.waitpid(pid, 0)
        recovery = {"dir": victim["dir"], "status": os.waitstatus_to_exitcode(st), "before": before}
    print(json.dumps({"warm_seconds": warm, "clean_seconds": forked, "trials": trials, "recovery": recovery}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
