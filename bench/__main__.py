"""Run every benchmark module ``bench/bench_*.py`` in name order.

Each module defines ``main(args) -> int``; ``args`` carries ``--slugs`` (a real SLUGS
binary to compare against, also read from ``$SLUGS``) and ``--only`` (a substring of
module names to run). Benchmarks print ratios against baselines measured in the
same run, never bare absolute claims.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
import time

import bench


def main() -> int:
    parser = argparse.ArgumentParser(prog="python -m bench")
    parser.add_argument("--slugs", default=os.environ.get("SLUGS"), help="a real SLUGS binary for comparison")
    parser.add_argument("--only", default="", help="run only modules whose name contains this")
    args = parser.parse_args()
    names = sorted(m.name for m in pkgutil.iter_modules(bench.__path__) if m.name.startswith("bench_"))
    names = [n for n in names if args.only in n]
    if not names:
        print("bench: no benchmark modules found", file=sys.stderr)
        return 1
    status = 0
    for name in names:
        print(f"== {name}", flush=True)
        start = time.perf_counter()
        module = importlib.import_module(f"bench.{name}")
        code = int(module.main(args) or 0)
        print(f"== {name}: {'ok' if code == 0 else f'FAILED ({code})'} in {time.perf_counter() - start:.1f} s", flush=True)
        status = status or code
    return status


if __name__ == "__main__":
    sys.exit(main())
