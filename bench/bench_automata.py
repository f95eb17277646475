"""Automata benchmarks (docs/automata.md): verifier speed and diff size, with baselines from the same run.

1. Verifier: on corpus specs and the paper's coarse navigation spec, the independent
   verifier (restriction + bit-parallel checks) against the obvious baseline that evaluates ENV_TRANS and SYS_TRANS in full with the C2
   reader's ``evaluate`` on every transition (the baseline checks less -- no coverage
   counting, no liveness -- and is still the slower one). The baseline gets a time budget
   and is extrapolated from the share of states it finished.
2. Diff proportionality: one-line changes of a spec (water_reservoir, e.g. ``level' <= 100``
   becomes ``<= 90``); lines of ``git diff``-style text diff with content-addressed labels
   (ours) against plain breadth-first numbering, next to the behavioural diff's count.
3. With ``--slugs``: whether our slugs/ and the real SLUGS give byte-identical automata (on
   the first three specs of 1; 1 and 2 use our synthesizer when it is built).

The corpus is ``bench.common.shared_dir()`` (``../shared``, hidden by ``--no-shared``); without
it, or without a synthesizer, the module raises ``Skipped``. ``--quick`` leaves out the paper's
spec and gives the baseline ``QUICK_BUDGET`` instead of ``BUDGET`` seconds per spec (it is
extrapolated either way).
"""

from __future__ import annotations

import difflib
import os
import tempfile
import time
from pathlib import Path

from bench.common import Skipped, shared_dir
from synthesis.canonical import minimise, reachable, read_automaton, with_bits
from synthesis.diff import diff
from synthesis.loading import load_spec
from synthesis.model import state_bits
from synthesis.verify import verify
from synthesis.slugsin_reader import evaluate
from synthesis.synth import OUR_SLUGS, synth_main

PAPER_SPEC = Path("paper") / "Belief_Evasion_coarse_cdc_map.slugsin"
VERIFY_SPECS = ["firefighting.slugsin", "water_reservoir.structuredslugs",
                "specification_debugging_examples_multi_robot_scenario.structuredslugs",
                "fastslow_fastslow_ICRA.slugsin"]
BUDGET = 20.0
QUICK_BUDGET = 5.0
VARIANTS = [("(level'<=100)", "(level'<=90)"), ("level = 10", "level = 40"),
            ("(!inflow1 & ! inflow2 & outflow) -> (level'+3 = level)", "(!inflow1 & ! inflow2 & outflow) -> (level'+2 = level)")]


def _synth(spec: Path, out: Path, build: Path, backend: list[str]) -> bool:
    code = synth_main([str(spec), "-o", str(out), "--build-dir", str(build), "--quiet", "--force", *backend],
                      "bench synth")
    return code == 0


def _baseline(spec, aut, budget: float) -> tuple[float, int, int]:
    """Seconds for full-formula evaluation of every transition (within ``budget`` seconds),
    states done, states in all."""
    t0 = time.perf_counter()
    env = spec.slugsin.env_trans
    sysf = spec.slugsin.sys_trans
    done = 0
    for s in range(len(aut)):
        cur = state_bits(aut.variables, aut.values[s])
        for t in aut.successors[s]:
            full = dict(cur)
            full.update(state_bits(aut.variables, aut.values[t], prime=True))
            if all(evaluate(f, full) for f in env):
                all(evaluate(f, full) for f in sysf)
        done += 1
        if time.perf_counter() - t0 > budget:
            break
    return time.perf_counter() - t0, done, len(aut)


def _bfs_text(a) -> list[str]:
    """The automaton's lines with plain breadth-first numbers as labels (the alternative)."""
    order = reachable(a)
    num = {s: i for i, s in enumerate(order)}
    return [f"{num[s]}: {a.valuation_text(a.values[s])} -> {' '.join(str(num[t]) for t in sorted(a.successors[s], key=num.get))}"
            for s in order]


def _changed_lines(old: list[str], new: list[str]) -> int:
    return sum(1 for line in difflib.unified_diff(old, new, lineterm="", n=0)
               if line[:1] in "+-" and not line.startswith(("+++", "---")))


def main(args) -> int:
    real = ["--backend", "slugs", "--slugs", args.slugs] if getattr(args, "slugs", None) else []
    ours_built = OUR_SLUGS.is_file() and os.access(OUR_SLUGS, os.X_OK)
    if not real and not ours_built:
        raise Skipped("slugs/build/slugs is not built (make build)")
    # Sections 1 and 2 measure the verifier and the diff, not synthesis: they use our
    # synthesizer when it is built (the real SLUGS needs ~200 s for the paper's spec).
    backend = [] if ours_built else real
    shared = shared_dir()
    if shared is None or not (shared / "corpus" / "slugs-examples").is_dir():
        raise Skipped("../shared/corpus is not present")
    corpus = shared / "corpus" / "slugs-examples"
    paper = shared / "corpus" / PAPER_SPEC
    budget = QUICK_BUDGET if getattr(args, "quick", False) else BUDGET
    status = 0
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        print("verifier: ours vs full evaluation of ENV_TRANS/SYS_TRANS per transition (baseline)")
        quick = getattr(args, "quick", False)
        if quick:
            print("  --quick: the paper's coarse spec (about a minute of synthesis and verification) is left out")
        for spec_path in [corpus / name for name in VERIFY_SPECS] + ([paper] if paper.is_file() and not quick else []):
            name = spec_path.name
            out = tmp / (spec_path.stem + ".gka")
            if not _synth(spec_path, out, tmp / "build", backend):
                print(f"  {name}: synthesis failed")
                status = 1
                continue
            spec = load_spec(spec_path)
            aut = with_bits(read_automaton(out), spec.variables)
            t0 = time.perf_counter()
            rep = verify(spec.slugsin, aut)
            ours = time.perf_counter() - t0
            base, done, total = _baseline(spec, aut, budget)
            base_full = base * total / max(done, 1)
            note = "" if done == total else f" (extrapolated from {done}/{total} states)"
            print(f"  {name}: {len(aut)} states, {aut.n_transitions()} transitions: ours {ours:.2f} s "
                  f"({'ok' if rep.ok else 'REJECTED'}), baseline {base_full:.2f} s{note}, "
                  f"speed-up x{base_full / max(ours, 1e-9):.1f}")
            status = status or (0 if rep.ok else 1)

        print("diff size for one-line spec changes of water_reservoir")
        src = (corpus / "water_reservoir.structuredslugs").read_text()
        old_out = tmp / "old.gka"
        if not _synth(corpus / "water_reservoir.structuredslugs", old_out, tmp / "b1", backend):
            return 1
        old = read_automaton(old_out)
        for k, (before, after) in enumerate(VARIANTS):
            variant = tmp / f"variant{k}" / "water_reservoir.structuredslugs"
            variant.parent.mkdir()
            variant.write_text(src.replace(before, after))
            new_out = tmp / f"new{k}.gka"
            if not _synth(variant, new_out, tmp / f"b2{k}", backend):
                status = 1
                continue
            new = read_automaton(new_out)
            ours = _changed_lines(old_out.read_text().splitlines(), new_out.read_text().splitlines())
            bfs = _changed_lines(_bfs_text(old), _bfs_text(new))
            rep = diff(old, new)
            print(f"  {before} -> {after}: {len(old)} -> {len(new)} states; behavioural diff: +{len(rep.added)} "
                  f"-{len(rep.removed)} valuations, {len(rep.changes)} changed decisions; text diff lines: "
                  f"content-addressed labels {ours}, breadth-first numbers {bfs} (ratio x{bfs / max(ours, 1):.1f})")
        m_old = minimise(old)
        print(f"  minimised: {len(old)} -> {len(m_old)} states")

        if real and ours_built:
            print("byte-identity across backends (ours vs --slugs)")
            for name in VERIFY_SPECS[:3]:
                a, b = tmp / "ours.gka", tmp / "theirs.gka"
                if _synth(corpus / name, a, tmp / "b3", []) and _synth(corpus / name, b, tmp / "b4", real):
                    same = a.read_bytes() == b.read_bytes()
                    same_min = diff(read_automaton(a), read_automaton(b)).same
                    print(f"  {name}: identical files {same}; behaviourally equal {same_min}")
                else:
                    print(f"  {name}: synthesis failed with one of the backends")
                    status = 1
    return status
