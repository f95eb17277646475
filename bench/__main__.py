"""``make bench``: run every benchmark module ``bench/bench_*.py`` in name order.

Each module defines ``main(args) -> int`` (see ``bench/common.py`` for what ``args`` holds).
The runner starts one child process per module (``python -m bench --run-one NAME``), so a
module that raises, exits or crashes cannot stop the others, and its wall time, CPU time
(its own and its children's) and peak resident memory (``os.wait4``) are its own. Every line
the modules print (stdout and stderr, merged) is shown and also written to
``build/bench/report.txt``, followed by a summary table. The exit status is 1 if any module
failed, raised, crashed or timed out, else 0.

Usage: ``python -m bench [--list] [--only A,B] [--quick] [--slugs PATH] [--no-shared]
[--timeout S] [--report PATH]``; the environment gives defaults (``SLUGS``, ``GK_BENCH_ONLY``,
``GK_BENCH_QUICK=1``, ``GK_BENCH_MODULE_TIMEOUT``), so ``make bench GK_BENCH_QUICK=1
GK_BENCH_ONLY=psp`` works through make. ``GAITKEEPER_DEBUG=1`` prints the traceback of a module
that raises (otherwise one line: ``module: ExceptionType: message``).
"""

from __future__ import annotations

import argparse
import ast
import datetime
import importlib
import importlib.util
import json
import os
import pkgutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

from bench.common import REPO, SHARED_ENV, Skipped, format_table, own_peak_mib, shared_dir

DEFAULT_REPORT = REPO / "build" / "bench" / "report.txt"


@dataclass
class Outcome:
    """What one module's run gave: ``status`` is ok, FAILED (exit code), ERROR (raised),
    skipped, TIMEOUT or CRASHED; ``message`` the one-line detail."""

    name: str
    status: str
    message: str = ""
    wall: float = 0.0
    cpu: float | None = None
    peak_mb: float | None = None
    load: float = 0.0

    @property
    def failed(self) -> bool:
        return self.status not in ("ok", "skipped")


# --------------------------------------------------------------------------- command line
def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """The runner's options (module docstring); ``--run-one``, ``--package`` and
    ``--result-file`` are internal (the child process and the tests use them)."""
    p = argparse.ArgumentParser(prog="python -m bench", description="Run the benchmark modules bench/bench_*.py.")
    p.add_argument("--list", action="store_true", help="list the modules and what each measures, then stop")
    p.add_argument("--only", default=os.environ.get("GK_BENCH_ONLY", ""),
                   help="comma-separated module names (with or without bench_) or substrings (default: $GK_BENCH_ONLY)")
    p.add_argument("--quick", action="store_true", default=os.environ.get("GK_BENCH_QUICK") == "1",
                   help="short workloads, for modules that support it (default: on when $GK_BENCH_QUICK=1)")
    p.add_argument("--slugs", default=os.environ.get("SLUGS") or None, help="a real SLUGS binary to compare against "
                   "(default: $SLUGS)")
    p.add_argument("--no-shared", action="store_true", help="behave as if ../shared were absent (modules that read "
                   "bench.common.shared_dir)")
    p.add_argument("--timeout", type=float, default=float(os.environ.get("GK_BENCH_MODULE_TIMEOUT") or 0) or None,
                   help="seconds per module before it is stopped (default: none, or $GK_BENCH_MODULE_TIMEOUT)")
    p.add_argument("--report", default=str(DEFAULT_REPORT), help="where the copy of the output goes "
                   "(default: build/bench/report.txt)")
    p.add_argument("--package", default="bench", help=argparse.SUPPRESS)
    p.add_argument("--run-one", default=None, help=argparse.SUPPRESS)
    p.add_argument("--result-file", default=None, help=argparse.SUPPRESS)
    return p.parse_args(argv)


def discover(package: str) -> list[str]:
    """Names of the ``bench_*`` modules of ``package``, sorted."""
    pkg = importlib.import_module(package)
    return sorted(m.name for m in pkgutil.iter_modules(pkg.__path__) if m.name.startswith("bench_"))


def select(names: list[str], only: str) -> list[str]:
    """The names ``--only`` picks: for each comma-separated item, the module of exactly that
    name (``bench_`` prefix optional) if there is one, else every name containing it."""
    items = [w.strip() for w in only.split(",") if w.strip()]
    if not items:
        return list(names)
    chosen = set()
    for item in items:
        exact = [n for n in names if n in (item, "bench_" + item)]
        chosen.update(exact or [n for n in names if item in n])
    return [n for n in names if n in chosen]


def summary_line(package: str, name: str) -> str:
    """First line of a module's docstring, read from its source without importing it."""
    spec = importlib.util.find_spec(f"{package}.{name}")
    if spec is None or not spec.origin:
        return ""
    try:
        doc = ast.get_docstring(ast.parse(Path(spec.origin).read_text(encoding="utf-8")))
    except (OSError, SyntaxError, ValueError):
        return "(source unreadable)"
    return (doc or "").strip().splitlines()[0] if doc else ""


# --------------------------------------------------------------------------- child side
def module_args(opts: argparse.Namespace) -> argparse.Namespace:
    """The ``args`` a module's ``main`` receives (bench/common.py)."""
    return argparse.Namespace(slugs=opts.slugs, quick=opts.quick, only=opts.only, shared=shared_dir(),
                              timeout=opts.timeout)


def run_one(opts: argparse.Namespace) -> int:
    """In the child: import ``opts.run_one`` and call its ``main``; write the outcome as JSON
    to ``opts.result_file``. An exception is reported in one line, never a traceback (unless
    GAITKEEPER_DEBUG=1)."""
    name = opts.run_one
    result: dict = {"status": "ok", "code": 0, "message": ""}
    try:
        module = importlib.import_module(f"{opts.package}.{name}")
        code = module.main(module_args(opts))
        result["code"] = int(code or 0)
    except Skipped as exc:
        result.update(status="skipped", message=str(exc))
        print(f"{name}: skipped: {exc}", flush=True)
    except SystemExit as exc:  # a module that calls sys.exit(n) returned n
        code = exc.code
        result["code"] = code if isinstance(code, int) else (0 if code is None else 1)
        if not isinstance(code, (int, type(None))):
            result["message"] = str(code)
    except Exception as exc:  # report and let the runner go on with the next module
        first = (str(exc).strip().splitlines() or [""])[0]
        result.update(status="error", code=1, message=f"{type(exc).__name__}: {first}".rstrip(": "))
        if os.environ.get("GAITKEEPER_DEBUG") == "1":
            traceback.print_exc()
        print(f"{name}: {result['message']}", flush=True)
    if result["status"] == "ok" and result["code"] != 0:
        result["status"] = "failed"
    sys.stdout.flush()
    if opts.result_file:
        Path(opts.result_file).write_text(json.dumps(result), encoding="utf-8")
    return 0 if result["status"] in ("ok", "skipped") else 1


# --------------------------------------------------------------------------- parent side
class Output:
    """Writes every line to stdout and to the report file.

    The lines go to ``<report>.<pid>.part`` while the run lasts, which replaces the report at
    :meth:`close`, so two runs at once (a shared machine) never interleave in one file."""

    def __init__(self, path: Path):
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path = path
        self.part = path.with_name(f"{path.name}.{os.getpid()}.part")
        self.file = open(self.part, "w", encoding="utf-8")

    def __call__(self, text: str = "") -> None:
        line = text if text.endswith("\n") else text + "\n"
        sys.stdout.write(line)
        sys.stdout.flush()
        self.file.write(line)
        self.file.flush()

    def close(self) -> None:
        self.file.close()
        os.replace(self.part, self.path)


def child_command(opts: argparse.Namespace, name: str, result_file: str) -> list[str]:
    """The command line of the child that runs module ``name``."""
    cmd = [sys.executable, "-m", "bench", "--run-one", name, "--package", opts.package, "--result-file", result_file]
    if opts.slugs:
        cmd += ["--slugs", opts.slugs]
    if opts.quick:
        cmd.append("--quick")
    if opts.only:
        cmd += ["--only", opts.only]
    if opts.timeout:
        cmd += ["--timeout", str(opts.timeout)]
    return cmd


def child_env(opts: argparse.Namespace) -> dict[str, str]:
    """The child's environment: the repository and the package's parent on PYTHONPATH,
    unbuffered output, ``GK_BENCH_QUICK=1`` for ``--quick`` (bench_slugs reads it),
    ``MENAGERIE_ROOT`` defaulting to ``../shared/menagerie``; for ``--no-shared``,
    ``GK_SHARED=""`` and no ``MENAGERIE_ROOT`` that points into the shared folder."""
    env = dict(os.environ)
    pkg_parent = str(Path(importlib.import_module(opts.package).__path__[0]).resolve().parent)
    paths = [pkg_parent, str(REPO)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
    env["PYTHONPATH"] = os.pathsep.join(dict.fromkeys(paths))
    env["PYTHONUNBUFFERED"] = "1"
    if opts.quick:
        env["GK_BENCH_QUICK"] = "1"
    shared = shared_dir()
    if opts.no_shared:
        env[SHARED_ENV] = ""
        root = env.get("MENAGERIE_ROOT")
        if shared and root and Path(root).resolve().is_relative_to(shared.resolve()):
            del env["MENAGERIE_ROOT"]
    elif shared and "MENAGERIE_ROOT" not in env and (shared / "menagerie").is_dir():
        env["MENAGERIE_ROOT"] = str(shared / "menagerie")  # as the Makefile and tests/conftest.py do
    return env


def run_child(opts: argparse.Namespace, name: str, out: Output) -> Outcome:
    """Run module ``name`` in a child process (its own process group), relay its output
    line by line, and measure it."""
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="gk-bench-") as tmp:
        result_file = os.path.join(tmp, "result.json")
        start = time.perf_counter()
        proc = subprocess.Popen(child_command(opts, name, result_file), stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, env=child_env(opts), cwd=REPO, start_new_session=True)

        def relay() -> None:
            for raw in proc.stdout:
                out(raw.decode("utf-8", errors="replace"))

        reader = threading.Thread(target=relay, daemon=True)
        reader.start()
        timed_out = threading.Event()

        def stop() -> None:
            timed_out.set()
            _kill_group(proc.pid)

        timer = threading.Timer(opts.timeout, stop) if opts.timeout else None
        if timer:
            timer.start()
        try:
            _, status, usage = os.wait4(proc.pid, 0)
        except KeyboardInterrupt:
            _kill_group(proc.pid)
            os.wait4(proc.pid, 0)
            raise
        finally:
            if timer:
                timer.cancel()
        proc.returncode = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - start
        reader.join(timeout=5)  # a grandchild left behind may hold the pipe open
        outcome = Outcome(name, "ok", wall=wall, cpu=usage.ru_utime + usage.ru_stime,
                          peak_mb=usage.ru_maxrss / 1024, load=load)
        if timed_out.is_set():
            outcome.status, outcome.message = "TIMEOUT", f"stopped after {opts.timeout:.0f} s"
        elif os.path.exists(result_file):
            res = json.loads(Path(result_file).read_text(encoding="utf-8"))
            outcome.message = res["message"]
            outcome.status = {"ok": "ok", "skipped": "skipped", "error": "ERROR"}.get(
                res["status"], f"FAILED ({res['code']})")
        elif proc.returncode < 0:
            outcome.status, outcome.message = "CRASHED", f"killed by {signal.Signals(-proc.returncode).name}"
        else:
            outcome.status, outcome.message = "CRASHED", f"exit {proc.returncode} without a result"
    return outcome


def _kill_group(pid: int) -> None:
    """Stop the child's process group (the child and whatever it started)."""
    try:
        os.killpg(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def header_lines(opts: argparse.Namespace, names: list[str]) -> list[str]:
    """What the report starts with: date, commit, machine load, options."""
    try:
        commit = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=REPO, capture_output=True,
                                text=True, timeout=10).stdout.strip() or "?"
    except (OSError, subprocess.SubprocessError):
        commit = "?"
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    shared = "hidden (--no-shared)" if opts.no_shared else (str(shared_dir()) if shared_dir() else "absent")
    return [f"gaitkeeper bench, {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, commit {commit}",
            f"machine: {os.cpu_count()} CPUs, load average {load} (1, 5, 15 min)",
            f"options: slugs={opts.slugs or 'none'} quick={opts.quick} shared={shared} "
            f"timeout={opts.timeout or 'none'}",
            f"modules: {', '.join(names)}"]


def summary(outcomes: list[Outcome]) -> str:
    """The final table: module, status, wall/CPU seconds, peak memory, load at the start."""
    floor = own_peak_mib()  # a child is charged at least the runner's peak (bench.common.ChildRun)
    rows = [(o.name, o.status, f"{o.wall:.1f}", "-" if o.cpu is None else f"{o.cpu:.1f}",
             "-" if o.peak_mb is None else f"{'<=' if o.peak_mb <= floor else ''}{o.peak_mb:.0f}", f"{o.load:.1f}")
            for o in outcomes]
    total = sum(o.wall for o in outcomes)
    rows.append(("total", f"{sum(o.failed for o in outcomes)} failed", f"{total:.1f}", "", "", ""))
    table = format_table(("module", "status", "wall s", "CPU s", "peak MB", "load"), rows, "llrrrr")
    notes = [f"  {o.name}: {o.message}" for o in outcomes if o.message]
    return table + ("\n" + "\n".join(notes) if notes else "")


def run_all(opts: argparse.Namespace) -> int:
    """Run the selected modules one after the other; return 1 if any failed."""
    names = discover(opts.package)
    chosen = select(names, opts.only)
    if opts.list:
        for n in chosen:
            print(f"{n:28} {summary_line(opts.package, n)}")
        return 0
    if not chosen:
        print(f"bench: no module matches --only {opts.only!r} (modules: {', '.join(names) or 'none'})",
              file=sys.stderr)
        return 1
    if opts.slugs:
        path = Path(opts.slugs).expanduser()
        if not (path.is_file() and os.access(path, os.X_OK)):
            print(f"bench: --slugs {opts.slugs}: not an executable file", file=sys.stderr)
            return 2
        opts.slugs = str(path.resolve())
    out = Output(Path(opts.report))
    outcomes: list[Outcome] = []
    try:
        try:
            for line in header_lines(opts, chosen):
                out(line)
            for name in chosen:
                out(f"\n== {name} (load {os.getloadavg()[0]:.1f})")
                o = run_child(opts, name, out)
                outcomes.append(o)
                out(f"== {name}: {o.status}{': ' + o.message if o.message and o.status != 'ok' else ''} "
                    f"in {o.wall:.1f} s wall, {o.cpu or 0:.1f} s CPU")
        except KeyboardInterrupt:
            out("\nbench: interrupted")
            outcomes.append(Outcome("(interrupted)", "INTERRUPTED"))
        out("\n== summary")
        out(summary(outcomes))
        out(f"(this output is also in {_shown(Path(opts.report))})")
    finally:
        out.close()
    return 1 if any(o.failed for o in outcomes) else 0


def _shown(path: Path) -> str:
    """``path`` relative to the repository when it is inside it."""
    try:
        return str(path.resolve().relative_to(REPO))
    except ValueError:
        return str(path)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m bench``."""
    opts = parse_args(argv)
    if opts.run_one:
        return run_one(opts)
    return run_all(opts)


if __name__ == "__main__":
    sys.exit(main())
