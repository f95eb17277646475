"""The order ``make test`` hands the test files to its workers (tests/conftest.py,
``SLOWEST_FIRST``): every file it lists exists, so a renamed file cannot drop out of it
unnoticed, and the collection puts them first, in that order."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def _slowest_first() -> tuple:
    """``SLOWEST_FIRST`` as tests/conftest.py spells it (read, not imported: tests/sim_mujoco has
    a conftest module of the same name)."""
    tree = ast.parse((REPO / "tests" / "conftest.py").read_text(encoding="utf-8"))
    (value,) = [node.value for node in tree.body if isinstance(node, ast.Assign)
                and [getattr(t, "id", None) for t in node.targets] == ["SLOWEST_FIRST"]]
    return ast.literal_eval(value)


SLOWEST_FIRST = _slowest_first()


def test_every_file_listed_first_exists_once():
    assert len(set(SLOWEST_FIRST)) == len(SLOWEST_FIRST)
    missing = [name for name in SLOWEST_FIRST if not (REPO / name).is_file()]
    assert not missing, f"tests/conftest.py SLOWEST_FIRST lists files that do not exist: {missing}"


def test_the_collection_starts_with_the_listed_files_in_their_order():
    first, last = SLOWEST_FIRST[1], "tests/foundation/test_errors.py"  # one listed, one not
    out = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider",
                          last, first], cwd=REPO, capture_output=True, text=True, timeout=300).stdout
    files = [line.split("::", 1)[0] for line in out.splitlines() if "::" in line]
    assert files and set(files) == {first, last}
    assert files.index(last) > len(files) - 1 - files[::-1].index(first)  # every listed test first
