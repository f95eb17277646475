"""Benchmarks: ``make bench`` runs every ``bench/bench_*.py`` module's ``main(args)``.

The runner is ``bench/__main__.py`` (``python -m bench --help``); helpers for the modules are
in ``bench/common.py``; the output is copied to ``build/bench/report.txt``. See docs/bench.md.
"""
