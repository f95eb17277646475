"""Fast conformance on SLUGS's corpus (../shared/corpus; skipped cleanly without it).

The full run, with timings and the slow files, is ``bench/bench_compiler.py``.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from synthesis.slugsin_reader import parse_slugsin

# The corpus helpers live in the benchmark (bench/ is not a package on the test path).
_BENCH = Path(__file__).resolve().parents[2] / "bench" / "bench_compiler.py"
_spec = importlib.util.spec_from_file_location("bench_compiler_for_tests", _BENCH)
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)
COARSE, OUR_SLUGS = bench.COARSE, bench.OUR_SLUGS
bdd_mismatches, expected_rows, lower_file = bench.bdd_mismatches, bench.expected_rows, bench.lower_file
run_synthesizer, structured_files = bench.run_synthesizer, bench.structured_files


@pytest.fixture(scope="module")
def corpus(shared):
    path = shared / "corpus"
    if not (path / "expected.tsv").is_file():
        pytest.skip("../shared/corpus/expected.tsv is not present")
    return path


def test_every_structuredslugs_file_parses_and_lowers(corpus):
    files = structured_files(corpus)
    assert any(p.suffix == ".structureslugs" for p in files)  # the misspelled one too
    rows = expected_rows(corpus)
    for path in files:
        text, symbols = lower_file(path)
        spec = parse_slugsin(text, path.name)
        row = rows[str(path.relative_to(corpus))]
        n_in = sum(len(v["bits"]) for v in symbols["variables"] if v["owner"] == "input")
        n_out = sum(len(v["bits"]) for v in symbols["variables"] if v["owner"] == "output")
        assert (len(spec.inputs), len(spec.outputs)) == (n_in, n_out)
        if row["input_bits"] is not None:
            assert (n_in, n_out) == (row["input_bits"], row["output_bits"]), path.name


def test_paper_coarse_spec_equals_slugs_own_compilation(corpus):
    """Formula by formula, BDD-equivalent to the authors' SLUGS compilation."""
    pytest.importorskip("dd")
    ours, _ = lower_file(corpus / f"{COARSE}.structuredslugs")
    reference = (corpus / f"{COARSE}.slugsin").read_text(encoding="utf-8")
    compared, bad, notes = bdd_mismatches(reference, ours)
    assert compared > 2700
    assert bad == 0, notes[:5]


def test_small_corpus_verdicts_through_our_synthesizer(corpus):
    if not OUR_SLUGS.is_file():
        pytest.skip("slugs/build/slugs is not built")
    rows = expected_rows(corpus)
    checked = 0
    for path in structured_files(corpus):
        row = rows[str(path.relative_to(corpus))]
        if row["reference_seconds"] > 1.0:
            continue  # the slow ones are in bench/bench_compiler.py
        text, _ = lower_file(path)
        assert run_synthesizer(OUR_SLUGS, text, timeout=60) == row["verdict"], path.name
        checked += 1
    assert checked >= 8


def test_small_corpus_equals_slugs_own_compiler(corpus):
    """Formula by formula, BDD-equivalent to what SLUGS's own structuredslugs compiler
    writes (when one is present: $SLUGS_COMPILER or ../refslugs)."""
    pytest.importorskip("dd")
    command = bench.slugs_compiler()
    if command is None:
        pytest.skip("no SLUGS structuredslugs compiler ($SLUGS_COMPILER or ../refslugs)")
    rows = expected_rows(corpus)
    checked = 0
    for path in structured_files(corpus):
        if rows[str(path.relative_to(corpus))]["reference_seconds"] > 1.0:
            continue
        ref = bench.run_slugs_compiler(command, path, timeout=120)
        assert ref is not None, f"SLUGS's compiler failed on {path.name}"
        compared, bad, notes = bdd_mismatches(ref[0], lower_file(path)[0])
        assert compared > 0 and bad == 0, (path.name, notes[:5])
        checked += 1
    assert checked >= 8
