"""Shared test configuration.

- ``REPO``: the repository root; ``SHARED``: ``../shared`` when present (paper, corpus,
  offline menagerie), else None. Tests that need it skip cleanly without it.
- ``synthesize``: ``gaitkeeper synth`` of a spec into a fresh folder, as a user runs it.
- ``MENAGERIE_ROOT`` defaults to ``../shared/menagerie`` when that folder exists.
- The files in ``SLOWEST_FIRST`` are collected first (see there).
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


#: The test files that take the longest (seconds of one xdist worker in the CI junit report,
#: build/test-report.xml, session 12), collected first and in this order; the others follow in
#: the usual order. ``make test`` runs the files on two workers, a file on one worker
#: (``--dist loadfile``) in collection order (``--no-loadscope-reorder``: xdist would otherwise
#: order the files by their number of tests, which put tests/faults/test_kill9.py's 3 tests and
#: 39 s at the end), so the last files to finish are short ones and the two workers end
#: together (measured: 9 s of wall time of 360). tests/foundation/test_test_order.py checks that
#: every file listed exists.
SLOWEST_FIRST = (
    "tests/sim_physics/test_physics_cadence.py",  # 137 s
    "tests/missions/test_missions.py",  # 68
    "tests/slugs_golden/test_slugs_golden.py",  # 44: builds the sanitizer binary
    "tests/sim_executor/test_plays.py",  # 41
    "tests/faults/test_kill9.py",  # 39
    "tests/slugs/test_differential.py",  # 28
    "tests/faults/test_limits.py",  # 27
    "tests/slugs/test_explain.py",  # 19
    "tests/sim_physics/test_physics_cassie.py",  # 17
    "tests/slugs/test_extensions.py",  # 17
)


def pytest_collection_modifyitems(session, config, items):
    """Put the tests of ``SLOWEST_FIRST``'s files first, in its order (a stable sort: the
    order within a file and of the other files is kept)."""
    rank = {name: i for i, name in enumerate(SLOWEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.nodeid.split("::", 1)[0], len(rank)))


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
