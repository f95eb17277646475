"""The benchmark runner (``python -m bench``) on tiny fake benchmark packages.

The real benchmarks are never run here: each test writes a throw-away package of
``bench_*.py`` modules to a temporary folder and points the runner at it (``--package``).
"""

from __future__ import annotations

import json
import os
import stat
import sys
import textwrap
import time
from pathlib import Path

import pytest

from bench.__main__ import main, select

PASSING = '''\
"""Passes, and records the arguments it was given."""
import json, os

def main(args):
    print("passing module ran")
    with open(os.environ["FAKE_BENCH_ARGS"], "w") as fh:
        json.dump({"slugs": args.slugs, "quick": args.quick, "shared": args.shared is not None}, fh)
    return 0
'''

RAISING = '''\
"""Raises in the middle of its work."""

def main(args):
    print("raising module started")
    raise ValueError("corpus file is malformed\\nsecond line of the message")
'''


def make_package(tmp_path: Path, monkeypatch, name: str, modules: dict[str, str]) -> str:
    """Write package ``name`` with ``modules`` (file stem -> source) under ``tmp_path`` and put
    it on sys.path; returns the package name."""
    pkg = tmp_path / name
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    for stem, source in modules.items():
        (pkg / f"{stem}.py").write_text(textwrap.dedent(source))
    monkeypatch.syspath_prepend(str(tmp_path))
    for var in ("SLUGS", "GK_BENCH_QUICK", "GK_BENCH_ONLY", "GK_BENCH_MODULE_TIMEOUT", "GK_SHARED"):
        monkeypatch.delenv(var, raising=False)  # the runner reads defaults from these
    return name


def fake_slugs(tmp_path: Path) -> Path:
    """An executable file standing in for a real SLUGS (the runner checks that it exists)."""
    path = tmp_path / "slugs"
    path.write_text("#!/bin/sh\nexit 0\n")
    path.chmod(path.stat().st_mode | stat.S_IXUSR)
    return path


def test_raising_module_is_one_line_and_the_others_still_run(tmp_path, monkeypatch, capsys):
    # bench_a raises and comes first in name order, so bench_b running proves the runner went on.
    pkg = make_package(tmp_path, monkeypatch, "gk_fake_bench_mixed", {"bench_a_raise": RAISING, "bench_b_pass": PASSING})
    args_file = tmp_path / "args.json"
    monkeypatch.setenv("FAKE_BENCH_ARGS", str(args_file))
    monkeypatch.delenv("GAITKEEPER_DEBUG", raising=False)
    report = tmp_path / "out" / "report.txt"
    slugs = fake_slugs(tmp_path)

    code = main(["--package", pkg, "--report", str(report), "--slugs", str(slugs), "--quick"])
    out = capsys.readouterr().out

    assert code == 1
    assert "bench_a_raise: ValueError: corpus file is malformed\n" in out
    assert "second line of the message" not in out and "Traceback" not in out
    assert "raising module started" in out and "passing module ran" in out
    table = out[out.index("== summary"):].splitlines()
    rows = {line.split()[0]: line.split()[1] for line in table[3:] if line.startswith("bench_")}
    assert rows == {"bench_a_raise": "ERROR", "bench_b_pass": "ok"}
    # the options reached the module, the SLUGS path made absolute
    assert json.loads(args_file.read_text()) == {"slugs": str(slugs.resolve()), "quick": True, "shared": True}
    # the report file holds exactly what was printed, and no partial file is left beside it
    assert report.read_text() == out
    assert sorted(p.name for p in report.parent.iterdir()) == ["report.txt"]


def test_all_passing_exits_zero_and_no_shared_hides_the_corpus(tmp_path, monkeypatch, capsys):
    pkg = make_package(tmp_path, monkeypatch, "gk_fake_bench_pass", {"bench_only": PASSING})
    args_file = tmp_path / "args.json"
    monkeypatch.setenv("FAKE_BENCH_ARGS", str(args_file))
    code = main(["--package", pkg, "--report", str(tmp_path / "r.txt"), "--no-shared"])
    out = capsys.readouterr().out
    assert code == 0
    assert json.loads(args_file.read_text()) == {"slugs": None, "quick": False, "shared": False}
    assert "0 failed" in out


def test_list_reads_docstrings_without_running(tmp_path, monkeypatch, capsys):
    marker = tmp_path / "imported"
    side_effect = f'"""Would write a marker when imported."""\nopen({str(marker)!r}, "w").close()\n'
    pkg = make_package(tmp_path, monkeypatch, "gk_fake_bench_list", {"bench_x": side_effect, "bench_y": RAISING})
    assert main(["--package", pkg, "--list", "--report", str(tmp_path / "r.txt")]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in out] == ["bench_x", "bench_y"]
    assert out[1].endswith("Raises in the middle of its work.")
    assert not marker.exists() and not (tmp_path / "r.txt").exists()


def test_missing_slugs_is_an_error_before_anything_runs(tmp_path, monkeypatch, capsys):
    pkg = make_package(tmp_path, monkeypatch, "gk_fake_bench_slugs", {"bench_only": PASSING})
    monkeypatch.setenv("FAKE_BENCH_ARGS", str(tmp_path / "args.json"))
    assert main(["--package", pkg, "--slugs", str(tmp_path / "nope"), "--report", str(tmp_path / "r.txt")]) == 2
    assert "not an executable file" in capsys.readouterr().err
    assert not (tmp_path / "args.json").exists()


@pytest.mark.parametrize("only, expected", [
    ("", ["bench_compiler", "bench_compiler_frontend", "bench_slugs"]),
    ("compiler", ["bench_compiler"]),                     # exact name wins over substring
    ("bench_compiler", ["bench_compiler"]),
    ("compiler_f", ["bench_compiler_frontend"]),          # substring when no exact name
    ("slugs,compiler", ["bench_compiler", "bench_slugs"]),  # name order, not option order
    ("nothing", []),
])
def test_select(only, expected):
    assert select(["bench_compiler", "bench_compiler_frontend", "bench_slugs"], only) == expected


def test_runner_does_not_leave_the_environment_changed(tmp_path, monkeypatch, capsys):
    pkg = make_package(tmp_path, monkeypatch, "gk_fake_bench_env", {"bench_only": PASSING})
    monkeypatch.setenv("FAKE_BENCH_ARGS", str(tmp_path / "args.json"))
    before = dict(os.environ)
    main(["--package", pkg, "--quick", "--no-shared", "--report", str(tmp_path / "r.txt")])
    assert dict(os.environ) == before


def test_nonzero_return_and_timeout_are_failures(tmp_path, monkeypatch, capsys):
    sleeper = '"""Sleeps far longer than the timeout."""\nimport time\n\ndef main(args):\n    time.sleep(120)\n'
    failing = '"""Returns 3."""\n\ndef main(args):\n    return 3\n'
    pkg = make_package(tmp_path, monkeypatch, "gk_fake_bench_fail", {"bench_fail": failing, "bench_sleep": sleeper})
    start = time.perf_counter()
    code = main(["--package", pkg, "--timeout", "3", "--report", str(tmp_path / "r.txt")])
    elapsed = time.perf_counter() - start
    out = capsys.readouterr().out
    assert code == 1
    table = out[out.index("== summary"):].splitlines()
    rows = {line.split()[0]: " ".join(line.split()[1:3]) for line in table[3:] if line.startswith("bench_")}
    assert rows["bench_fail"].startswith("FAILED (3)")
    assert rows["bench_sleep"].startswith("TIMEOUT")
    assert elapsed < 60  # the sleeping child was stopped, not waited for


def test_run_measured_reports_memory_cpu_and_timeout():
    from bench.common import own_peak_mib, run_measured

    # touching 60 MB (b"x" * n writes every page) must show in the peak resident memory
    grow = run_measured([sys.executable, "-c", "b = b'x' * 60_000_000; print(len(b))"])
    assert grow.returncode == 0 and grow.stdout.strip() == "60000000" and not grow.timed_out
    assert grow.peak_mib > 57 and grow.cpu > 0 and grow.wall >= grow.cpu / 2
    assert not grow.peak_is_floor or grow.peak_mib >= own_peak_mib() - 1
    # a tiny child is charged at least this process's peak (Linux, at exec): flagged as a floor
    true = run_measured(["/bin/true"])
    assert true.returncode == 0 and true.peak_is_floor and true.peak_text.startswith("<= ")
    slow = run_measured([sys.executable, "-c", "import time; time.sleep(60)"], timeout=1)
    assert slow.timed_out and slow.returncode < 0 and slow.wall < 30


def _gone(pid: int, within: float = 5.0) -> bool:
    """True once ``pid`` is no process or a zombie (polled for up to ``within`` seconds)."""
    deadline = time.monotonic() + within
    while time.monotonic() < deadline:
        try:
            stat_line = Path(f"/proc/{pid}/stat").read_text()
        except OSError:
            return True
        if stat_line[stat_line.rindex(")") + 2] == "Z":
            return True
        time.sleep(0.05)
    return False


def _pid_from(path: Path, within: float = 30.0) -> int:
    deadline = time.monotonic() + within
    while time.monotonic() < deadline:
        if path.is_file() and path.read_text().strip():
            return int(path.read_text())
        time.sleep(0.02)
    raise AssertionError(f"{path} was not written")


#: Burns 0.3 s of CPU, then prints SLUGS's verdict line on the stream named by argv[1].
BURN = ("import sys, time\nt = time.process_time()\nwhile time.process_time() - t < 0.3: pass\n"
        "getattr(sys, sys.argv[1]).write('RESULT: Specification is realizable.\\n')")


def test_the_slugs_and_analyses_benchmarks_time_their_children_with_run_measured(tmp_path):
    """bench_slugs._spawn_wait4 and bench_analyses.cpu_run are run_measured with their own
    reports: the CPU of the child (not the parent's), the verdict, the output bytes exactly (the
    analyses compare outputs byte for byte), and a timeout that stops the child and counts as the
    timeout."""
    from bench.bench_analyses import cpu_run
    from bench.bench_slugs import _spawn_wait4
    from bench.common import run_measured

    raw = run_measured([sys.executable, "-c", "import sys; sys.stdout.buffer.write(b'\\xff\\x00ok\\n'); "
                        "sys.stderr.write('e')"])
    assert raw.out == b"\xff\x00ok\n" and raw.stdout == "\ufffd\x00ok\n" and raw.err == b"e" and raw.stderr == "e"
    slugs = _spawn_wait4([sys.executable, "-c", BURN, "stderr"], 60)
    assert slugs.verdict == "realizable" and slugs.cpu >= 0.3 and slugs.seconds >= 0.3 and slugs.peak_mib > 0
    analyses = cpu_run([sys.executable, "-c", BURN, "stdout"], 60)
    assert analyses.cpu >= 0.3 and not analyses.timed_out
    assert analyses.stdout == b"RESULT: Specification is realizable.\n"
    # the slugs benchmark's child stays in the benchmark's process group (the runner kills that
    # group); its timeout kills the child
    pid_file = tmp_path / "child"
    run = _spawn_wait4(["sh", "-c", f"echo $$ > {pid_file}; exec sleep 60"], 0.5)
    assert _gone(_pid_from(pid_file)), "the timeout left the child running"
    assert run.verdict == "timeout" and run.seconds == 0.5 and run.peak_mib != run.peak_mib
    # the analyses' child has its own group: the timeout kills what it started too
    pid_file = tmp_path / "grandchild"
    run = cpu_run(["sh", "-c", f"sleep 60 & echo $! > {pid_file}; wait"], 0.5)
    assert _gone(_pid_from(pid_file)), "the timeout left the child's own child running"
    assert run.timed_out and run.cpu == 0.5


@pytest.mark.parametrize("own_group, how", [(True, "SIGINT"), (False, "SIGINT"), (False, "group SIGKILL")])
def test_a_measured_child_dies_with_the_benchmark(tmp_path, own_group, how):
    """A benchmark interrupted while it times a child (Ctrl-C) kills the child before the
    interrupt goes on; a child kept in the benchmark's process group (bench_slugs) also dies when
    the bench runner kills that group outright (SIGKILL: no cleanup runs), as at a module's
    timeout or Ctrl-C."""
    import signal
    import subprocess

    pid_file = tmp_path / "child"
    # Ctrl-C reaches a benchmark started from a terminal; a launcher that started the tests in
    # the background (SIGINT ignored, inherited) must not change what is tested here
    script = ("import signal\nsignal.signal(signal.SIGINT, signal.default_int_handler)\n"
              "from bench.common import run_measured\n"
              f"run_measured(['sh', '-c', 'echo $$ > {pid_file}; exec sleep 60'], own_group={own_group})")
    bench = subprocess.Popen([sys.executable, "-c", script], cwd=Path(__file__).resolve().parents[2],
                             stderr=subprocess.PIPE, start_new_session=True)
    child = _pid_from(pid_file)
    if how == "SIGINT":
        bench.send_signal(signal.SIGINT)
    else:
        os.killpg(bench.pid, signal.SIGKILL)
    _, err = bench.communicate(timeout=30)
    assert _gone(child), f"the measured child outlived the benchmark ({how})"
    assert bench.returncode != 0 and (how != "SIGINT" or b"KeyboardInterrupt" in err)
