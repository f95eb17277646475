"""Automata benchmarks (issue 7): verifier speed and diff size, with baselines from the same run.

1. Verifier: on corpus specs and the paper's coarse navigation spec, the independent
   verifier (restriction + bit-parallel checks) against the obvious baseline that evaluates ENV_TRANS and SYS_TRANS in full with the C2
   reader's ``evaluate`` on every transition (the baseline checks less -- no coverage
   counting, no liveness -- and is still the slower one). The baseline gets a time budget
   and is extrapolated from the share of states it finished.
2. Diff proportionality: one-line changes of a spec (water_reservoir, e.g. ``level' <= 100``
   becomes ``<= 90``); lines of ``git diff``-style text diff with content-addressed labels
   (ours) against plain breadth-first numbering, next to the behavioural diff's count.
3. With ``--slugs``: whether our slugs/ and the real SLUGS give byte-identical automata.
"""

from __future__ import annotations

import difflib
import os
import tempfile
import time
from collections import deque
from pathlib import Path

from compiler.automata.canonical import minimise, read_automaton, with_bits
from compiler.automata.diff import diff
from compiler.automata.loading import load_spec
from compiler.automata.model import state_bits
from compiler.automata.verify import verify
from compiler.slugsin_reader import evaluate
from compiler.synth import OUR_SLUGS, synth_main

CORPUS = Path(__file__).resolve().parent.parent.parent / "shared" / "corpus" / "slugs-examples"
PAPER = CORPUS.parent / "paper" / "Belief_Evasion_coarse_cdc_map.slugsin"
VERIFY_SPECS = ["firefighting.slugsin", "water_reservoir.structuredslugs",
                "specification_debugging_examples_multi_robot_scenario.structuredslugs",
                "fastslow_fastslow_ICRA.slugsin"]
BUDGET = 20.0
VARIANTS = [("(level'<=100)", "(level'<=90)"), ("level = 10", "level = 40"),
            ("(!inflow1 & ! inflow2 & outflow) -> (level'+3 = level)", "(!inflow1 & ! inflow2 & outflow) -> (level'+2 = level)")]


def _synth(spec: Path, out: Path, build: Path, backend: list[str]) -> bool:
    code = synth_main([str(spec), "-o", str(out), "--build-dir", str(build), "--quiet", "--force", *backend],
                      "bench synth")
    return code == 0


def _baseline(spec, aut) -> tuple[float, int, int]:
    """Seconds for full-formula evaluation of every transition (within BUDGET), states done."""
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
        if time.perf_counter() - t0 > BUDGET:
            break
    return time.perf_counter() - t0, done, len(aut)


def _bfs_text(a) -> list[str]:
    """The automaton's lines with plain breadth-first numbers as labels (the alternative)."""
    order, seen, queue = [], set(a.initial), deque(a.initial)
    order.extend(a.initial)
    while queue:
        s = queue.popleft()
        for t in a.successors[s]:
            if t not in seen:
                seen.add(t)
                order.append(t)
                queue.append(t)
    num = {s: i for i, s in enumerate(order)}
    return [f"{num[s]}: {a.valuation_text(a.values[s])} -> {' '.join(str(num[t]) for t in sorted(a.successors[s], key=num.get))}"
            for s in order]


def _changed_lines(old: list[str], new: list[str]) -> int:
    return sum(1 for line in difflib.unified_diff(old, new, lineterm="", n=0)
               if line[:1] in "+-" and not line.startswith(("+++", "---")))


def main(args) -> int:
    backend = ["--backend", "slugs", "--slugs", args.slugs] if getattr(args, "slugs", None) else []
    if not backend and not (OUR_SLUGS.is_file() and os.access(OUR_SLUGS, os.X_OK)):
        print("automata: slugs/build/slugs is not built; skipped")
        return 0
    if not CORPUS.is_dir():
        print("automata: ../shared/corpus is not present; skipped")
        return 0
    status = 0
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        print("verifier: ours vs full evaluation of ENV_TRANS/SYS_TRANS per transition (baseline)")
        for spec_path in [CORPUS / name for name in VERIFY_SPECS] + ([PAPER] if PAPER.is_file() else []):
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
            base, done, total = _baseline(spec, aut)
            base_full = base * total / max(done, 1)
            note = "" if done == total else f" (extrapolated from {done}/{total} states)"
            print(f"  {name}: {len(aut)} states, {aut.n_transitions()} transitions: ours {ours:.2f} s "
                  f"({'ok' if rep.ok else 'REJECTED'}), baseline {base_full:.2f} s{note}, "
                  f"speed-up x{base_full / max(ours, 1e-9):.1f}")
            status = status or (0 if rep.ok else 1)

        print("diff size for one-line spec changes of water_reservoir")
        src = (CORPUS / "water_reservoir.structuredslugs").read_text()
        old_out = tmp / "old.gka"
        if not _synth(CORPUS / "water_reservoir.structuredslugs", old_out, tmp / "b1", backend):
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

        if backend:
            print("byte-identity across backends (ours vs --slugs)")
            for name in VERIFY_SPECS[:3]:
                a, b = tmp / "ours.gka", tmp / "theirs.gka"
                if OUR_SLUGS.is_file() and _synth(CORPUS / name, a, tmp / "b3", []) and \
                        _synth(CORPUS / name, b, tmp / "b4", backend):
                    same = a.read_bytes() == b.read_bytes()
                    same_min = diff(read_automaton(a), read_automaton(b)).same
                    print(f"  {name}: identical files {same}; behaviourally equal {same_min}")
    return status
