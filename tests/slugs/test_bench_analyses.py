"""bench/bench_analyses.py's measurement: the interleaving order, the per-file statistics and
the CPU time of a child, against hand-derived values and real child processes."""

from __future__ import annotations

import sys

import pytest

from bench.bench_analyses import Cell, Run, cpu_run, gmean, measure_file, paired_ratio, summarize


def test_rounds_interleave_default_option_and_baseline_in_alternating_order():
    calls = []

    def fake(argv):
        calls.append(tuple(argv))
        return Run(0.5, b"same", False)

    default, mine, before = measure_file(fake, "f.slugsin", ["--a", "--b"], "ours", "base", rounds=3)
    d, oa, ob, ba, bb = (("ours", "f.slugsin"), ("ours", "--a", "f.slugsin"), ("ours", "--b", "f.slugsin"),
                         ("base", "--a", "f.slugsin"), ("base", "--b", "f.slugsin"))
    assert calls == [d, oa, ba, ob, bb,   # round 0: ours first
                     d, ba, oa, bb, ob,   # round 1: the baseline first
                     d, oa, ba, ob, bb]
    assert len(default.cpu) == 3 and all(len(c.cpu) == 3 for c in [*mine.values(), *before.values()])


def test_without_a_baseline_only_ours_and_the_default_run():
    calls = []
    default, mine, before = measure_file(lambda argv: calls.append(argv) or Run(0.1, b"", False),
                                         "f", ["--a"], "ours", None, rounds=2)
    assert calls == [["ours", "f"], ["ours", "--a", "f"]] * 2
    assert before == {}


def test_cell_best_is_the_minimum_and_output_needs_identical_rounds():
    c = Cell()
    for cpu, out in [(0.3, b"x"), (0.2, b"x"), (0.4, b"x")]:
        c.add(Run(cpu, out, False))
    assert c.best == pytest.approx(0.2) and c.output == b"x"
    c.add(Run(0.1, b"y", False))
    assert c.best == pytest.approx(0.1) and c.output is None  # not deterministic
    late = Cell()
    late.add(Run(60.0, b"x", True))
    assert late.output is None and late.timed_out


def test_paired_ratio_is_the_median_of_same_round_ratios():
    a, b = Cell(cpu=[2.0, 3.0, 10.0]), Cell(cpu=[1.0, 1.0, 1.0])
    assert paired_ratio(a, b) == pytest.approx(3.0)


def test_summary_by_hand():
    rows = [{"file": "p", "ours": 2.0, "default": 1.0, "paired": 2.0, "ours_timeout": False},
            {"file": "q", "ours": 1.0, "default": 2.0, "paired": 0.5, "ours_timeout": False},
            {"file": "r", "ours": 8.0, "default": 1.0, "paired": 8.0, "ours_timeout": True}]
    s = summarize(rows)
    assert s["gmean"] == pytest.approx(2.0)            # (2 * 0.5 * 8) ** (1/3)
    assert s["sum_ratio"] == pytest.approx(11.0 / 4.0)
    assert (s["worst_file"], s["worst"], s["within_2x"], s["timeouts"]) == ("r", 8.0, 2, 1)
    assert gmean([4.0, 1.0]) == pytest.approx(2.0)


def test_cpu_run_measures_the_child_and_stops_it_at_the_timeout():
    busy = cpu_run([sys.executable, "-c", "x = sum(range(3 * 10**6)); print('done')"], timeout=60)
    assert busy.stdout == b"done\n" and not busy.timed_out and busy.cpu > 0.02
    idle = cpu_run([sys.executable, "-c", "import time; time.sleep(1.0)"], timeout=60)
    assert idle.cpu < 0.5  # a second of sleep costs (almost) no CPU: CPU time, not wall time
    late = cpu_run([sys.executable, "-c", "import time; time.sleep(30)"], timeout=0.3)
    assert late.timed_out and late.cpu == 0.3
