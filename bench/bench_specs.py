"""Benchmark of the bundled mission specs (docs/belief.md) and the paper authors' own specs.

For specs/pickup.ltl, specs/pickup_nobelief.ltl and specs/action.ltl: the number of belief
values, the slugsin size, the synthesis time (CPU seconds of the synthesizer process, which is
what a shared machine measures fairly, and wall seconds), the verdict and the size of the
explicit strategy (number of states).  For the authors' coarse and fine specs
(../shared/corpus/paper, skipped when absent): the same figures after our compilation.
Ratios are printed against the authors' coarse navigation spec measured in the same run, and
against a real SLUGS (``--slugs``) on the same slugsin when one is given.

Targets (docs/bench.md, 2-core machine): pickup under 5 s, action under 30 s of synthesis.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import time
from pathlib import Path

from bench.common import slugs_verdict

REPO = Path(__file__).resolve().parent.parent
OURS = REPO / "slugs" / "build" / "slugs"
BUILD = REPO / "build" / "bench_specs"
SPECS = ("specs/pickup.ltl", "specs/pickup_nobelief.ltl", "specs/action.ltl")
PAPER = ("paper/Belief_Evasion_coarse_cdc_map.structuredslugs", "paper/Belief_Evasion_fine_abstraction.structuredslugs")
TIMEOUT = float(os.environ.get("GK_BENCH_SPECS_TIMEOUT", "900"))
TARGETS = {"pickup": 5.0, "action": 30.0}


def run_slugs(binary: str, slugsin: Path) -> dict:
    """Run ``binary --explicitStrategy --jsonOutput slugsin``; returns verdict, cpu, wall, states."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    try:
        proc = subprocess.run(["nice", binary, "--explicitStrategy", "--jsonOutput", str(slugsin)],
                              capture_output=True, text=True, timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        return {"verdict": f"timeout (> {TIMEOUT:.0f} s)", "cpu": None, "wall": TIMEOUT, "states": None}
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    verdict = slugs_verdict(proc.stderr)
    states = None
    if verdict == "realizable":
        try:
            states = len(json.loads(proc.stdout)["nodes"])
        except (ValueError, KeyError):
            states = None
    return {"verdict": verdict, "cpu": cpu, "wall": wall, "states": states}


def compile_to(path: Path, out: Path) -> tuple[Path, int | None]:
    """Compile a .ltl or .structuredslugs with our compiler; returns the slugsin path and the
    number of values of the belief variable ``obstacle`` (None when there is none)."""
    from compiler import compile_spec

    spec = compile_spec(str(path))
    out.write_text(spec.slugsin_text)
    beliefs = next((v.hi - v.lo + 1 for v in spec.structured.inputs if v.name == "obstacle"), None)
    return out, beliefs


def fmt(x, unit="s") -> str:
    return "-" if x is None else f"{x:.2f} {unit}"


def main(args) -> int:
    if not OURS.exists():
        print("bench_specs: slugs/build/slugs is not built (make build); skipped")
        return 0
    BUILD.mkdir(parents=True, exist_ok=True)
    shared = REPO.parent / "shared" / "corpus"
    rows = []
    jobs = [(REPO / s, Path(s).stem) for s in SPECS]
    if shared.is_dir():
        jobs += [(shared / p, "paper:" + Path(p).stem) for p in PAPER]
    else:
        print("bench_specs: ../shared/corpus is absent; the authors' specs are skipped")
    status = 0
    for path, name in jobs:
        slugsin, beliefs = compile_to(path, BUILD / (name.replace(":", "_") + ".slugsin"))
        ours = run_slugs(str(OURS), slugsin)
        ref = run_slugs(args.slugs, slugsin) if getattr(args, "slugs", None) else None
        rows.append((name, beliefs, slugsin.stat().st_size, ours, ref))
        print(f"{name:42s} beliefs {beliefs if beliefs is not None else '-':>4}  slugsin {slugsin.stat().st_size / 1e3:8.1f} kB  "
              f"{ours['verdict']:13s} cpu {fmt(ours['cpu']):>9s} wall {fmt(ours['wall']):>9s}  states {ours['states'] or '-'}"
              + (f"  | real SLUGS {ref['verdict']} cpu {fmt(ref['cpu'])}" if ref else ""), flush=True)
        target = TARGETS.get(name)
        if target is not None and ours["cpu"] is not None and ours["cpu"] > target:
            print(f"  note: {name} took {ours['cpu']:.1f} s of CPU, above the {target:.0f} s target")
    expected = {"pickup": "realizable", "pickup_nobelief": "unrealizable", "action": "realizable"}
    for name, _, _, ours, _ in rows:
        if name in expected and ours["verdict"] != expected[name]:
            print(f"bench_specs: {name} is {ours['verdict']}, expected {expected[name]}")
            status = 1
    base = next((r for r in rows if r[0] == "paper:Belief_Evasion_coarse_cdc_map"), None)
    if base and base[3]["cpu"]:
        for name, _, size, ours, _ in rows:
            if ours["cpu"] and name != base[0]:
                print(f"  {name}: {ours['cpu'] / base[3]['cpu']:.3f} x the CPU time and "
                      f"{size / base[2]:.3f} x the slugsin size of the authors' coarse spec")
    for name, _, _, ours, ref in rows:
        if ref and ref["cpu"] and ours["cpu"]:
            print(f"  {name}: ours / real SLUGS CPU time = {ours['cpu'] / ref['cpu']:.2f}")
    return status
