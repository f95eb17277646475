"""Rewrite the golden outputs in tests/compiler_backend/golden/ (review the diff after)."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from compiler.lowering import lower  # noqa: E402
from compiler.structured import read_structuredslugs  # noqa: E402
from compiler.symbols import dumps  # noqa: E402

GOLDEN = Path(__file__).resolve().parent / "golden"


def main() -> int:
    for src in sorted(GOLDEN.glob("*.structuredslugs")):
        text, symbols = lower(read_structuredslugs(src))
        src.with_suffix(".slugsin").write_text(text, encoding="utf-8")
        (GOLDEN / (src.stem + ".symbols.json")).write_text(dumps(symbols), encoding="utf-8")
        print(f"wrote {src.stem}.slugsin, {src.stem}.symbols.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
