"""`gaitkeeper doctor`: every check is reported, the exit status follows the MISSING lines, and a
missing synthesizer is named with the command that fixes it."""

from __future__ import annotations

import os
import subprocess
import sys


def _doctor(env=None):
    return subprocess.run([sys.executable, "-m", "gaitkeeper", "doctor"], capture_output=True, text=True,
                          env={**os.environ, **(env or {})}, timeout=300)


def test_doctor_reports_every_check_and_names_a_missing_synthesizer_with_its_fix(tmp_path):
    # one run (the GL probe costs seconds): the synthesizer is pointed at a missing file
    r = _doctor({"GAITKEEPER_SYNTHESIZER": str(tmp_path / "nope")})
    for what in ("Python packages", "synthesizer", "BuDDy", "bundled specs and automata", "MuJoCo GL backend",
                 "Cassie model", "ffmpeg (video)", "real SLUGS"):
        assert any(line.split(None, 1)[1].startswith(what) for line in r.stdout.splitlines()
                   if line.startswith(("ok", "MISSING", "skip"))), (what, r.stdout)
    missing = [line for line in r.stdout.splitlines() if line.startswith("MISSING")]
    assert r.returncode == 1 and missing
    lines = r.stdout.splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("MISSING") and "synthesizer" in line)
    assert str(tmp_path / "nope") in lines[i] and "fix:" in lines[i + 1]
    assert lines[-1].startswith("gaitkeeper doctor: ") and f"{len(missing)} problem(s)" in lines[-1]


def test_synth_and_its_checks_run_the_synthesizer_that_resources_names(tmp_path):
    # an installed package has no slugs/build/slugs: synth and its vacuity and well-separation
    # checks (synthesis/explain.py) must both run the binary gaitkeeper.resources finds; here a
    # wrapper that logs each call, named by GAITKEEPER_SYNTHESIZER
    from pathlib import Path

    repo = Path(__file__).resolve().parents[2]
    log = tmp_path / "calls.txt"
    wrapper = tmp_path / "slugs"
    wrapper.write_text(f'#!/bin/sh\necho "$*" >> {log}\nexec {repo / "slugs/build/slugs"} "$@"\n')
    wrapper.chmod(0o755)
    r = subprocess.run([sys.executable, "-m", "gaitkeeper", "synth", str(repo / "tests/specs/corridor.ltl"),
                        "-o", str(tmp_path / "out.gka"), "--build-dir", str(tmp_path / "build")],
                       capture_output=True, text=True, timeout=300,
                       env={**os.environ, "GAITKEEPER_SYNTHESIZER": str(wrapper)})
    assert r.returncode == 0, r.stderr
    calls = log.read_text().splitlines()
    assert any("--explain" in c for c in calls), calls  # the checks
    assert any("--explain" not in c for c in calls), calls  # the synthesis
