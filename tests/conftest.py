"""Shared test configuration.

- ``REPO``: the repository root; ``SHARED``: ``../shared`` when present (paper, corpus,
  offline menagerie), else None. Tests that need it skip cleanly without it.
- ``synthesize``: ``gaitkeeper synth`` of a spec into a fresh folder, as a user runs it.
- ``MENAGERIE_ROOT`` defaults to ``../shared/menagerie`` when that folder exists.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
_shared = REPO.parent / "shared"
SHARED: Path | None = _shared if _shared.is_dir() else None

if SHARED is not None and (SHARED / "menagerie").is_dir():
    os.environ.setdefault("MENAGERIE_ROOT", str(SHARED / "menagerie"))


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def shared() -> Path:
    if SHARED is None:
        pytest.skip("../shared is not present on this machine")
    return SHARED


@pytest.fixture(scope="session")
def cassie_xml():
    """The Cassie model of the MuJoCo and physics tests (skip with a message when none can be had)."""
    from sim.menagerie import cassie_model_path

    path = cassie_model_path(download=False)
    if path is None:
        pytest.skip("no Cassie model: set MENAGERIE_ROOT (e.g. ../shared/menagerie) or fetch it with mujoco-menagerie")
    return path


@pytest.fixture(scope="session")
def synthesize(tmp_path_factory):
    """A function ``(spec, *flags) -> folder``: runs ``gaitkeeper synth SPEC -o folder/<stem>.gka
    --build-dir folder --quiet *flags`` in a fresh folder and returns the folder, which then holds
    the automaton and any companion the flags ask for (e.g. ``<stem>.recovery.dddmp``), and synth's
    standard output in ``synth.stdout``. It asserts that the run succeeded."""

    def run(spec: Path, *flags: str) -> Path:
        out = tmp_path_factory.mktemp(Path(spec).stem)
        result = subprocess.run([sys.executable, "-m", "gaitkeeper", "synth", str(spec),
                                 "-o", str(out / f"{Path(spec).stem}.gka"), "--build-dir", str(out),
                                 "--quiet", *flags], capture_output=True, text=True, cwd=REPO)
        assert result.returncode == 0, result.stderr
        (out / "synth.stdout").write_text(result.stdout)
        return out

    return run
