"""Byte-identity with a real SLUGS for the deterministic extensions (issue 19).

For ``--explicitStrategy`` with ``--simpleRecovery``, ``--biasForAction`` (each with and
without ``--jsonOutput``, also together and with ``--sysInitRoboticsSemantics``) and for
``--extractExplicitPermissiveStrategy`` (with and without ``--biasForAction``), our
``slugs/build/slugs`` must write exactly the bytes a real SLUGS writes:

- on every light corpus file (``../shared/corpus``, ``expected.tsv`` time under 5 s;
  ``.structuredslugs`` lowered by our compiler, and both tools read the same ``.slugsin``);
- on ``GAMES`` seeded random games of tests/slugs/games.py.

The real SLUGS is named by the environment variable ``SLUGS`` (it is never part of the
project: docs/slugs-testing.md says how it was built); without it these tests are skipped.
Each run may take ``GK_IDENTITY_TIMEOUT`` seconds (default 300; ``0`` means no limit, which the
slowest light files need with the real SLUGS: docs/slugs.md "Identity and speed of the options");
a run over the limit fails the test, it is never skipped. tests/slugs/identity_sweep.py runs the
whole light-corpus comparison with no limit, two at a time, and records every run's time.
``make test`` runs tests/slugs/test_extensions.py instead, which checks the same outputs
against the independent Python model in tests/slugs/extensions_model.py.
"""

from __future__ import annotations

import os
import random
import subprocess
from pathlib import Path

import pytest

from bench.common import light_corpus as bench_light_corpus

from .games import random_game

REPO = Path(__file__).resolve().parents[2]
# GK_SLUGS names another build of ours (e.g. a frozen copy while slugs/ is being rebuilt).
OURS = Path(os.environ.get("GK_SLUGS", REPO / "slugs" / "build" / "slugs"))
SEED = 19
GAMES = 200
KEEP = REPO / "build" / "slugs-identity"


def _timeout() -> float | None:
    """Seconds each run may take, from ``GK_IDENTITY_TIMEOUT`` (default 300); None for ``0``."""
    seconds = float(os.environ.get("GK_IDENTITY_TIMEOUT", "300"))
    return seconds if seconds > 0 else None

FLAG_SETS = [
    ["--explicitStrategy", "--simpleRecovery"],
    ["--explicitStrategy", "--jsonOutput", "--simpleRecovery"],
    ["--biasForAction", "--explicitStrategy"],
    ["--biasForAction", "--explicitStrategy", "--jsonOutput"],
    ["--biasForAction", "--explicitStrategy", "--simpleRecovery"],
    ["--biasForAction", "--explicitStrategy", "--jsonOutput", "--simpleRecovery", "--sysInitRoboticsSemantics"],
    ["--explicitStrategy", "--simpleRecovery", "--sysInitRoboticsSemantics"],
    ["--extractExplicitPermissiveStrategy"],
    ["--biasForAction", "--extractExplicitPermissiveStrategy"],
    ["--extractExplicitPermissiveStrategy", "--sysInitRoboticsSemantics"],
]


def _real_slugs() -> Path:
    named = os.environ.get("SLUGS")
    if not named:
        pytest.skip("SLUGS=/path/to/a/real/slugs is not set")
    path = Path(named)
    if not (path.is_file() and os.access(path, os.X_OK)):
        pytest.skip(f"SLUGS={named} is not an executable")
    return path


def verdict_of(returncode: int, stderr: str) -> str:
    """``realizable`` or ``unrealizable`` from a run's standard error (SLUGS's RESULT line), else
    its exit status and the end of its standard error."""
    return ("unrealizable" if "RESULT: Specification is unrealizable." in stderr else
            "realizable" if "RESULT: Specification is realizable." in stderr else
            f"exit {returncode}: {stderr.strip()[-200:]}")


def _run(binary: Path, flags: list[str], spec: Path) -> tuple[str, str]:
    proc = subprocess.run([str(binary), *flags, str(spec)], capture_output=True, text=True, timeout=_timeout())
    return verdict_of(proc.returncode, proc.stderr), proc.stdout


def _compare(real: Path, spec: Path, flags: list[str]) -> str | None:
    """None when both tools say the same and write the same bytes; else what differs."""
    v1, out1 = _run(real, flags, spec)
    v2, out2 = _run(OURS, flags, spec)
    if v2 == "realizable":
        spec.with_suffix(".realizable").touch()
    if v1 != v2:
        return f"{spec.name} {' '.join(flags)}: SLUGS says {v1}, ours {v2}"
    if out1 != out2:
        KEEP.mkdir(parents=True, exist_ok=True)
        stem = spec.stem + "".join(f.replace("--", "_") for f in flags)
        (KEEP / f"{stem}.slugs.out").write_text(out1)
        (KEEP / f"{stem}.ours.out").write_text(out2)
        return f"{spec.name} {' '.join(flags)}: outputs differ (kept in {KEEP})"
    return None


def light_corpus(tmp: Path) -> list[Path]:
    """The light corpus files as .slugsin paths (bench.common.light_corpus); skips the test when
    ../shared/corpus is absent."""
    files = bench_light_corpus(tmp)
    if not files:
        pytest.skip("../shared/corpus is not present")
    return files


@pytest.mark.parametrize("flags", FLAG_SETS, ids=lambda f: "".join(x.replace("--", "_") for x in f))
def test_light_corpus_byte_identical(flags, tmp_path):
    real = _real_slugs()
    files = light_corpus(tmp_path)
    assert len(files) >= 25
    problems = [p for f in files if (p := _compare(real, f, flags))]
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("flags", FLAG_SETS, ids=lambda f: "".join(x.replace("--", "_") for x in f))
def test_random_games_byte_identical(flags, tmp_path):
    real = _real_slugs()
    rng = random.Random(SEED)
    problems, realizable = [], 0
    for k in range(GAMES):
        spec = tmp_path / f"game{k:03d}.slugsin"
        spec.write_text(random_game(rng))
        problem = _compare(real, spec, flags)
        if problem:
            problems.append(problem)
        elif spec.with_suffix(".realizable").exists():
            realizable += 1
    assert not problems, "\n".join(problems[:20])
    assert realizable >= GAMES // 4  # the comparison covers strategies, not only verdicts
