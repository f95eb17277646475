"""Conformance and speed of the compiler backend on SLUGS's corpus (../shared/corpus).

1. Every ``.structuredslugs`` (and the misspelled ``.structureslugs``) file parses and lowers,
   and the C2 reader accepts the lowered text; input/output bit counts match ``expected.tsv``.
2. Each lowered file (and each corpus ``.slugsin``/``.txt``) goes through our synthesizer
   ``slugs/build/slugs`` (skipped with a note when it is not built) and the verdict is compared
   with ``expected.tsv`` (SLUGS's own). Files whose reference time exceeds ``--budget``
   seconds (default 30, or $BENCH_COMPILER_BUDGET) are skipped and named.
3. Semantics equal to SLUGS's compiler, checked, not assumed: each lowered file is compared
   formula by formula, by BDD equivalence (the ``dd`` package), with the output of SLUGS's
   own structuredslugs compiler when one is present (``$SLUGS_COMPILER``, else
   ``../refslugs/bin/compile-structuredslugs``), and the paper's coarse spec also with the
   authors' published compilation (``Belief_Evasion_coarse_cdc_map.slugsin``).
4. Speed: parse+lower of the paper's coarse spec (195 KB), best of 5 (wall and CPU time),
   against SLUGS's compiler on the same file in the same run when present, else beside the
   1 s target of docs/bench.md; the pass/fail check uses CPU time (the wall clock depends on the
   machine's load).
"""

from __future__ import annotations

import csv
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SHARED = REPO.parent / "shared"
CORPUS = SHARED / "corpus"
OUR_SLUGS = REPO / "slugs" / "build" / "slugs"
COARSE = "paper/Belief_Evasion_coarse_cdc_map"


def structured_files(corpus: Path = CORPUS) -> list[Path]:
    """Every structuredslugs file of the corpus, sorted."""
    return sorted(p for p in corpus.rglob("*") if p.suffix in (".structuredslugs", ".structureslugs"))


def expected_rows(corpus: Path = CORPUS) -> dict[str, dict]:
    """``expected.tsv`` keyed by its ``file`` column (bits as int or None)."""
    rows = {}
    with open(corpus / "expected.tsv", encoding="utf-8") as fh:
        for row in csv.DictReader(fh, delimiter="\t"):
            for key in ("input_bits", "output_bits"):
                row[key] = int(row[key]) if row[key] else None
            row["reference_seconds"] = float(row["reference_seconds"] or 0)
            rows[row["file"]] = row
    return rows


def lower_file(path: Path) -> tuple[str, dict]:
    """Read and lower one structuredslugs file."""
    from compiler.lowering import lower
    from compiler.structured import read_structuredslugs

    return lower(read_structuredslugs(path))


def run_synthesizer(binary: Path, slugsin_text: str, timeout: float) -> str:
    """Run ``binary`` on the text; returns "realizable", "unrealizable", "timeout" or "error: ..."."""
    with tempfile.NamedTemporaryFile("w", suffix=".slugsin", delete=False) as fh:
        fh.write(slugsin_text)
        name = fh.name
    try:
        proc = subprocess.run([str(binary), name], capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return "timeout"
    finally:
        os.unlink(name)
    out = proc.stderr + proc.stdout
    if "Specification is realizable" in out:
        return "realizable"
    if "Specification is unrealizable" in out:
        return "unrealizable"
    return "error: " + (out.strip().splitlines() or [f"exit {proc.returncode}"])[-1]


def bdd_mismatches(reference_text: str, ours_text: str) -> tuple[int, int, list[str]]:
    """Compare two slugsin texts formula by formula by BDD equivalence (dd.autoref).

    Returns (formulas compared, mismatches, notes). Both must declare the same bits in the
    same order and have the same number of formulas per section.
    """
    from dd.autoref import BDD

    from synthesis.slugsin_reader import parse_slugsin

    ref = parse_slugsin(reference_text, "reference.slugsin")
    ours = parse_slugsin(ours_text, "ours.slugsin")
    notes = []
    if (ref.inputs, ref.outputs) != (ours.inputs, ours.outputs):
        return 0, 1, ["the declared bits differ"]
    bdd = BDD()
    for bit in ref.inputs + ref.outputs:
        bdd.declare(bit, bit + "'")

    def to_bdd(formula):
        memo: dict[int, object] = {}
        stack = [(formula, False)]
        while stack:
            node, done = stack.pop()
            if id(node) in memo:
                continue
            if node.op == "const":
                memo[id(node)] = bdd.true if node.value else bdd.false
            elif node.op == "var":
                memo[id(node)] = bdd.var(node.name)
            elif not done:
                stack.append((node, True))
                stack.extend((a, False) for a in node.args)
            else:
                args = [memo[id(a)] for a in node.args]
                if node.op == "not":
                    memo[id(node)] = ~args[0]
                elif node.op == "and":
                    memo[id(node)] = args[0] & args[1]
                elif node.op == "or":
                    memo[id(node)] = args[0] | args[1]
                else:
                    memo[id(node)] = bdd.apply("xor", args[0], args[1])
        return memo[id(formula)]

    compared = bad = 0
    for sec in ("env_init", "sys_init", "env_trans", "sys_trans", "env_liveness", "sys_liveness"):
        a, b = getattr(ref, sec), getattr(ours, sec)
        if len(a) != len(b):
            notes.append(f"{sec}: {len(a)} formulas in the reference, {len(b)} in ours")
            bad += 1
            continue
        for i, (fa, fb) in enumerate(zip(a, b)):
            compared += 1
            if to_bdd(fa) != to_bdd(fb):
                bad += 1
                notes.append(f"{sec}[{i}] differs")
    return compared, bad, notes


def _time_ours(path: Path, repeats: int = 5) -> tuple[float, float]:
    """Best wall-clock and best CPU time of parse + lower over ``repeats`` runs."""
    best = cpu = float("inf")
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        lower_file(path)
        best = min(best, time.perf_counter() - start)
        cpu = min(cpu, time.process_time() - start_cpu)
    return best, cpu


def slugs_compiler() -> list[str] | None:
    """The command of SLUGS's own structuredslugs compiler, if one is present here."""
    env = os.environ.get("SLUGS_COMPILER")
    if env:
        return env.split()
    wrapper = REPO.parent / "refslugs" / "bin" / "compile-structuredslugs"
    if wrapper.is_file() and os.access(wrapper, os.X_OK):
        return [str(wrapper)]
    script = REPO.parent / "refslugs" / "slugs" / "tools" / "StructuredSlugsParser" / "compiler.py"
    if script.is_file():
        return ["python3", str(script)]
    return None


def run_slugs_compiler(command: list[str], path: Path, timeout: float = 600) -> tuple[str, float] | None:
    """(slugsin text, seconds) from SLUGS's compiler on ``path``, or None if it failed."""
    start = time.perf_counter()
    try:
        proc = subprocess.run(command + [str(path)], capture_output=True, text=True, timeout=timeout)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if proc.returncode != 0 or "[INPUT]" not in proc.stdout:
        return None
    return proc.stdout, time.perf_counter() - start


def _own_specs(command: list[str]) -> int:
    """Render each bundled .ltl spec to structuredslugs, compile that with SLUGS's compiler,
    and compare with our lowering (so the rendered text means what our slugsin means)."""
    from compiler.api import compile_spec
    from compiler.diagnostics import SpecError
    from compiler.lowering import lower
    from compiler.structured import parse_structuredslugs, render_structuredslugs, slugs_compatibility

    status = 0
    for path in sorted(list((REPO / "specs").glob("*.ltl")) + list((REPO / "tests" / "specs").glob("*.ltl"))):
        name = str(path.relative_to(REPO))
        try:
            compiled = compile_spec(path)
        except SpecError as exc:
            print(f"  {name}: does not compile ({exc.diagnostics[0].headline()})")
            continue
        text = render_structuredslugs(compiled.structured, portable=True)
        again = parse_structuredslugs(text, name)
        if slugs_compatibility(again):
            print(f"  {name}: the portable rendering still has non-portable parts (a bug)")
            status = 1
            continue
        # With shifted (negative) ranges the bits are renamed: compare with the lowering of
        # the rendered spec (whose meaning the property tests tie to the original).
        shifted = slugs_compatibility(compiled.structured) != []
        ours = lower(again)[0] if shifted else compiled.slugsin_text
        with tempfile.TemporaryDirectory() as tmp:
            rendered = Path(tmp) / (path.stem + ".structuredslugs")
            rendered.write_text(text, encoding="utf-8")
            ref = run_slugs_compiler(command, rendered)
        if ref is None:
            print(f"  {name}: SLUGS's compiler FAILED on our rendered structuredslugs")
            status = 1
            continue
        compared, bad, notes = bdd_mismatches(ref[0], ours)
        print(f"  {name}: {compared} formulas, {bad} differ" + (" (rewritten for SLUGS)" if shifted else "")
              + "".join(f"\n    {n}" for n in notes[:5]))
        status = status or (1 if bad else 0)
    return status


def main(args=None) -> int:
    if not CORPUS.is_dir():
        print("bench_compiler: ../shared/corpus is not present; skipped")
        return 0
    budget = float(getattr(args, "budget", None) or os.environ.get("BENCH_COMPILER_BUDGET") or 30.0)
    rows = expected_rows()
    status = 0
    from synthesis.slugsin_reader import parse_slugsin

    print("-- 1. parse + lower every structuredslugs file; bit counts against expected.tsv")
    lowered: dict[str, str] = {}
    for path in structured_files():
        key = str(path.relative_to(CORPUS))
        start = time.perf_counter()
        try:
            text, symbols = lower_file(path)
            parse_slugsin(text, key)
        except Exception as exc:  # report and go on: a conformance run lists every failure
            print(f"FAIL {key}: {exc}")
            status = 1
            continue
        elapsed = time.perf_counter() - start
        lowered[key] = text
        n_in = sum(len(v["bits"]) for v in symbols["variables"] if v["owner"] == "input")
        n_out = sum(len(v["bits"]) for v in symbols["variables"] if v["owner"] == "output")
        row = rows.get(key)
        note = ""
        if row and row["input_bits"] is not None:
            ok = (row["input_bits"], row["output_bits"]) == (n_in, n_out)
            note = "bits ok" if ok else f"BITS DIFFER (expected {row['input_bits']}/{row['output_bits']})"
            status = status or (0 if ok else 1)
        print(f"  {key}: {n_in} in / {n_out} out bits, {len(text)} bytes, {elapsed:.3f} s {note}")

    print("-- 2. verdicts of slugs/build/slugs against expected.tsv")
    if not OUR_SLUGS.is_file():
        print(f"  skipped: {OUR_SLUGS.relative_to(REPO)} is not built (make build)")
    else:
        agree = disagree = skipped = 0
        for key, row in sorted(rows.items()):
            if row["reference_seconds"] > budget:
                print(f"  skip {key}: SLUGS took {row['reference_seconds']} s (> budget {budget} s)")
                skipped += 1
                continue
            if key in lowered:
                text = lowered[key]
            elif (CORPUS / key).suffix in (".slugsin", ".txt"):
                text = (CORPUS / key).read_text(encoding="utf-8", errors="replace")
            else:
                continue
            start = time.perf_counter()
            verdict = run_synthesizer(OUR_SLUGS, text, timeout=max(60.0, 10 * row["reference_seconds"]))
            elapsed = time.perf_counter() - start
            same = verdict == row["verdict"]
            agree += same
            disagree += not same
            print(f"  {'ok  ' if same else 'DIFF'} {key}: {verdict} (SLUGS: {row['verdict']}), {elapsed:.2f} s")
        print(f"  verdicts: {agree} agree, {disagree} differ, {skipped} skipped for time")
        status = status or (1 if disagree else 0)

    print("-- 3. semantics: ours vs SLUGS's compilations, BDD equivalence per formula")
    command = slugs_compiler()
    baseline_seconds = None
    try:
        import dd  # noqa: F401
        have_dd = True
    except ImportError:
        have_dd = False
        print("  skipped: the dd package is not installed")
    if have_dd and command is None:
        print("  no SLUGS structuredslugs compiler here ($SLUGS_COMPILER or ../refslugs): only the paper's file")
    if have_dd:
        for key, text in lowered.items():
            if command is None:
                break
            ref = run_slugs_compiler(command, CORPUS / key)
            if ref is None:
                print(f"  {key}: SLUGS's compiler failed; not compared")
                continue
            if key == f"{COARSE}.structuredslugs":
                baseline_seconds = ref[1]
            compared, bad, notes = bdd_mismatches(ref[0], text)
            print(f"  {key}: {compared} formulas, {bad} differ from SLUGS's compiler "
                  f"(its output {len(ref[0])} bytes, ours {len(text)}; it took {ref[1]:.2f} s)"
                  + "".join(f"\n    {n}" for n in notes[:10]))
            status = status or (1 if bad else 0)
        ref_path = CORPUS / f"{COARSE}.slugsin"
        if f"{COARSE}.structuredslugs" in lowered and ref_path.is_file():
            compared, bad, notes = bdd_mismatches(ref_path.read_text(encoding="utf-8"),
                                                  lowered[f"{COARSE}.structuredslugs"])
            print(f"  {COARSE}: {compared} formulas, {bad} differ from the authors' published .slugsin"
                  + "".join(f"\n    {n}" for n in notes[:10]))
            status = status or (1 if bad else 0)

    print("-- 3b. our own .ltl specs: SLUGS's compiler on our rendered .structuredslugs vs our .slugsin")
    if have_dd and command is not None:
        status = _own_specs(command) or status
    else:
        print("  skipped (needs dd and SLUGS's compiler)")

    print("-- 4. speed: parse + lower of the paper's coarse spec (195 KB), best of 5")
    coarse = CORPUS / f"{COARSE}.structuredslugs"
    ours, ours_cpu = _time_ours(coarse)
    print(f"  (CPU time {ours_cpu:.3f} s; the machine's load average is {os.getloadavg()[0]:.1f})")
    start = time.perf_counter()
    parse_slugsin(lowered.get(f"{COARSE}.structuredslugs", ""), "x.slugsin")
    reader = time.perf_counter() - start
    if baseline_seconds is None and command is not None:
        ref = run_slugs_compiler(command, coarse)
        baseline_seconds = ref[1] if ref else None
    if baseline_seconds is not None:
        print(f"  ours {ours:.3f} s wall, {ours_cpu:.3f} s CPU; SLUGS's compiler {baseline_seconds:.3f} s wall "
              f"(same run): ours is {baseline_seconds / ours:.1f}x faster (target < 1 s CPU: "
              f"{'met' if ours_cpu < 1 else 'MISSED'})")
    else:
        print(f"  ours {ours:.3f} s wall, {ours_cpu:.3f} s CPU (target < 1 s: {'met' if ours_cpu < 1 else 'MISSED'}; "
              f"ratio to target {ours / 1.0:.2f}); no SLUGS compiler here for a baseline")
    print(f"  for scale, reading our output back with the C2 reader takes {reader:.3f} s "
          f"(ours/reader {ours / reader:.2f})")
    status = status or (0 if ours_cpu < 1 else 1)  # CPU time: the wall clock depends on the load
    return status


if __name__ == "__main__":
    import argparse

    sys.path.insert(0, str(REPO))
    parser = argparse.ArgumentParser()
    parser.add_argument("--slugs", default=None)
    parser.add_argument("--budget", type=float, default=30.0)
    sys.exit(main(parser.parse_args()))
