"""Benchmark of the GR(1) synthesizer (slugs/build/slugs) against its references.

Run by ``make bench`` (``python -m bench --only slugs``; ``--slugs PATH`` or ``SLUGS=PATH``
names a real SLUGS binary). Cases:

- the ``.slugsin`` (and slugsin ``.txt``) files of ``../shared/corpus`` when present, and
  its ``.structuredslugs`` files lowered by ``compiler.lowering`` when that module
  exists; verdicts are compared with ``expected.tsv``;
- our own heavy specs (``PROJECT_SPECS``: the two-obstacle and warehouse missions of
  ``specs/``, issue 14), compiled by ``compiler.api.compile_spec`` to ``build/bench/slugs/specs/``
  (what ``gaitkeeper compile`` writes), with the verdict the README states;
- two scalable families generated here as ``.slugsin`` (written to ``build/bench/slugs/``):
  ``evasion-N``, an obstacle moving on an N x N grid (N = 4 ... 64) that the robot (moving
  like a chess king) must evade while visiting two opposite corners forever, and ``pickup-N``, a pickup/delivery
  robot that must cross a wall through two doors the environment may close (one at a time,
  each open infinitely often), at growing N.

Each case runs in its own child process: our synthesizer, the real SLUGS when given, and
the BDD-based GR(1) solver of the PyPI package ``omega`` (``omega.games.gr1``, fed by a
direct translation of the parsed .slugsin; only on specs with at most ``OMEGA_MAX_BITS``
bits and unprimed goals, which is what that solver reads). Per case: verdict, wall time,
peak resident memory of the child (``os.wait4``; printed ``<=N`` when it is no larger than
this process's own peak, which Linux charges a child at its exec, so that it is only an upper
bound: then ``/usr/bin/time -f %M`` measures it), and our time as a ratio of each
reference measured in the same run, with our peak memory as a ratio of SLUGS's where both
peaks are real. Any verdict that differs from SLUGS's or from
expected.tsv is flagged and makes ``main`` return 1. A plot of time against grid size is
written to ``build/bench/slugs_scaling.png``.

Options (issue 19; ``GK_BENCH_OPTIONS=0`` skips them): on the light corpus files (expected.tsv
time under 5 s) and the families up to N = 16, each of SLUGS's options implemented here is
timed for ours and for the real SLUGS with the same option, and our CPU time is given as a
ratio of our default run (realizability only), of our ``--explicitStrategy`` run and of
SLUGS's time with the option, all measured in the same run; a summary line per option gives
the largest and the geometric mean of each ratio.

Environment knobs: ``GK_BENCH_TIMEOUT`` (seconds per run, default 900),
``GK_BENCH_QUICK=1`` (grids up to 16 only, corpus files with a reference time under 10 s),
``GK_BENCH_CASES=a,b`` (only cases whose name contains one of these substrings).
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
OURS = REPO / "slugs" / "build" / "slugs"
OUT = REPO / "build" / "bench"
CORPUS = REPO.parent / "shared" / "corpus"
OMEGA_MAX_BITS = 20
OMEGA_TIMEOUT = 120.0
EVASION_SIZES = (4, 8, 16, 32, 64)
# Our own missions that issue 14 counts as heavy, with the verdict the README states.
PROJECT_SPECS = (("pickup_two_obstacles_joint", "realizable"), ("pickup_two_obstacles", "unrealizable"),
                 ("warehouse", "realizable"))
PICKUP_SIZES = (4, 8, 16, 32, 64)


# --------------------------------------------------------------------------- formulas
# Small helpers that write prefix (slugsin) text. Bit vectors are little-endian lists of
# bit names; ``p`` marks the primed copy.

def _and(*fs: str) -> str:
    fs = [f for f in fs if f != "1"]
    if not fs:
        return "1"
    out = fs[-1]
    for f in reversed(fs[:-1]):
        out = f"& {f} {out}"
    return out


def _or(*fs: str) -> str:
    fs = [f for f in fs if f != "0"]
    if not fs:
        return "0"
    out = fs[-1]
    for f in reversed(fs[:-1]):
        out = f"| {f} {out}"
    return out


def _not(f: str) -> str:
    return f"! {f}"


def _iff(a: str, b: str) -> str:
    return f"! ^ {a} {b}"


def _bits(name: str, k: int) -> list[str]:
    return [f"{name}{i}" for i in range(k)]


def _p(bits: list[str]) -> list[str]:
    return [b + "'" for b in bits]


def _equals_const(bits: list[str], value: int) -> str:
    return _and(*[(b if (value >> i) & 1 else _not(b)) for i, b in enumerate(bits)])


def _equal(a: list[str], b: list[str]) -> str:
    return _and(*[_iff(x, y) for x, y in zip(a, b)])


def _successor(a: list[str], b: list[str]) -> str:
    """b = a + 1 without overflow (a is not all ones): b_i = a_i xor (a_0 & ... & a_{i-1})."""
    parts = []
    for i in range(len(a)):
        carry = _and(*a[:i])
        parts.append(_iff(b[i], f"^ {a[i]} {carry}"))
    return _and(_not(_and(*a)), *parts)


def _step(row: list[str], col: list[str], row2: list[str], col2: list[str]) -> str:
    """(row2, col2) is (row, col) or one of its 4-neighbours on the grid."""
    same_r, same_c = _equal(row, row2), _equal(col, col2)
    return _or(_and(same_r, same_c),
               _and(_successor(row, row2), same_c), _and(_successor(row2, row), same_c),
               _and(same_r, _successor(col, col2)), _and(same_r, _successor(col2, col)))


def _cell(row: list[str], col: list[str], r: int, c: int) -> str:
    return _and(_equals_const(row, r), _equals_const(col, c))


def _spec(inputs, outputs, **sections) -> str:
    lines = ["[INPUT]", *inputs, "", "[OUTPUT]", *outputs, ""]
    for name in ("ENV_INIT", "SYS_INIT", "ENV_TRANS", "SYS_TRANS", "ENV_LIVENESS", "SYS_LIVENESS"):
        lines += [f"[{name}]", *sections.get(name.lower(), []), ""]
    return "\n".join(lines)


def _king_step(row: list[str], col: list[str], row2: list[str], col2: list[str]) -> str:
    """(row2, col2) is (row, col) or one of its 8 neighbours (diagonals included)."""
    d_row = _or(_equal(row, row2), _successor(row, row2), _successor(row2, row))
    d_col = _or(_equal(col, col2), _successor(col, col2), _successor(col2, col))
    return _and(d_row, d_col)


def evasion_slugsin(n: int) -> str:
    """The moving-obstacle evasion game on an n x n grid (n a power of two >= 4).

    Inputs: the obstacle's row/column bits; outputs: the robot's. The obstacle moves to a
    4-neighbour or stays, anywhere but the two goal corners (0, 0) and (n-1, n-1); the
    robot, moving after it and seeing its move, goes to any of its 8 neighbours or stays,
    must never share the obstacle's cell, and must visit both corners infinitely often.
    Realizable (by the reference solver at n = 4, by SLUGS up to 64); with 4-neighbour
    moves for the robot as well, the obstacle can block it (unrealizable at n = 4)."""
    k = max(1, (n - 1).bit_length())
    orow, ocol, rrow, rcol = _bits("orow", k), _bits("ocol", k), _bits("rrow", k), _bits("rcol", k)
    goal_a, goal_b = (0, 0), (n - 1, n - 1)
    orp, ocp = _p(orow), _p(ocol)
    return _spec(
        orow + ocol, rrow + rcol,
        env_init=[_cell(orow, ocol, n // 2, n // 2 - 1)],
        sys_init=[_cell(rrow, rcol, *goal_a)],
        env_trans=[_step(orow, ocol, orp, ocp), _not(_cell(orp, ocp, *goal_a)), _not(_cell(orp, ocp, *goal_b))],
        sys_trans=[_king_step(rrow, rcol, _p(rrow), _p(rcol)),
                   _not(_and(_equal(_p(rrow), orp), _equal(_p(rcol), ocp)))],
        sys_liveness=[_cell(rrow, rcol, *goal_a), _cell(rrow, rcol, *goal_b)],
    )


def pickup_slugsin(n: int) -> str:
    """A pickup/delivery task on an n x n grid (n a power of two >= 4).

    A wall fills column n/2 except two doors, in rows 0 and n-1. Inputs ``top``/``bottom``
    say that a door is closed; the environment never closes both and opens each one
    infinitely often. The robot (row/column bits and ``carry``) moves one cell per step,
    never into the wall or a closed door; it picks an item up at (n/2, 0) and must deliver
    it to (n/2, n-1): ``carry'`` holds iff it is at the pickup next, or it carried and was not
    at the drop-off (so it drops the item one step after arriving). Goals: be at the pickup, and be at the drop-off carrying."""
    k = max(1, (n - 1).bit_length())
    row, col = _bits("row", k), _bits("col", k)
    wall_c = n // 2
    pick, drop = (n // 2, 0), (n // 2, n - 1)
    rowp, colp = _p(row), _p(col)
    in_wall = _and(_equals_const(colp, wall_c), _not(_equals_const(rowp, 0)), _not(_equals_const(rowp, n - 1)))
    return _spec(
        ["top", "bottom"], row + col + ["carry"],
        env_init=["! top", "! bottom"],
        sys_init=[_cell(row, col, *pick), "! carry"],
        env_trans=[_not(_and("top'", "bottom'"))],
        sys_trans=[_step(row, col, rowp, colp),
                   _not(in_wall),
                   _not(_and("top'", _cell(rowp, colp, 0, wall_c))),
                   _not(_and("bottom'", _cell(rowp, colp, n - 1, wall_c))),
                   _iff("carry'", _or(_cell(rowp, colp, *pick), _and("carry", _not(_cell(row, col, *drop)))))],
        env_liveness=["! top", "! bottom"],
        sys_liveness=[_cell(row, col, *pick), _and(_cell(row, col, *drop), "carry")],
    )


# --------------------------------------------------------------------------- omega
def omega_solve(path: str) -> str:
    """Decide ``path`` (a .slugsin) with omega.games.gr1 (Bloem et al. 2012 fixpoint on
    omega's BDDs): Mealy system (``moore = False``), ``rho_e -> (rho_s & target')``
    (``plus_one = False``), "for all inputs exists outputs" initial condition (SLUGS's
    default). Returns "realizable"/"unrealizable"; goals must be unprimed."""
    from omega.games import gr1
    from omega.symbolic import temporal as trl

    from synthesis.slugsin_reader import read_slugsin

    spec = read_slugsin(path)
    aut = trl.Automaton()
    aut.declare_variables(**{v: "bool" for v in spec.variables})
    aut.varlist["env"] = list(spec.inputs)
    aut.varlist["sys"] = list(spec.outputs)
    bdd = aut.bdd
    memo: dict = {}

    def build(f):
        # Iterative post-order over the hash-consed DAG (memo buffers stay shared).
        stack = [(f, False)]
        while stack:
            node, done = stack.pop()
            if node in memo:
                continue
            if node.op == "const":
                memo[node] = bdd.true if node.value else bdd.false
            elif node.op == "var":
                memo[node] = bdd.var(node.name)
            elif not done:
                stack.append((node, True))
                stack.extend((a, False) for a in node.args if a not in memo)
            else:
                a = [memo[x] for x in node.args]
                memo[node] = (~a[0] if node.op == "not" else a[0] & a[1] if node.op == "and"
                              else a[0] | a[1] if node.op == "or" else bdd.apply("xor", a[0], a[1]))
        return memo[f]

    def conj(fs):
        u = bdd.true
        for f in fs:
            u &= build(f)
        return u

    aut.init["env"] = conj(spec.env_init)
    aut.init["sys"] = conj(spec.sys_init)
    aut.action["env"] = conj(spec.env_trans)
    aut.action["sys"] = conj(spec.sys_trans)
    aut.win["<>[]"] = [~build(f) for f in spec.env_liveness] or [bdd.false]
    aut.win["[]<>"] = [build(f) for f in spec.sys_liveness] or [bdd.true]
    aut.moore = False
    aut.plus_one = False
    aut.qinit = "\\A \\E"
    z, _, _ = gr1.solve_streett_game(aut)
    with contextlib.redirect_stdout(io.StringIO()):
        ok = gr1.is_realizable(z, aut)
    return "realizable" if ok else "unrealizable"


def _omega_applicable(path: Path) -> str | None:
    """None when omega can run on ``path``, else the reason it is skipped."""
    from synthesis.slugsin_reader import read_slugsin, variables_of

    spec = read_slugsin(path)
    if len(spec.variables) > OMEGA_MAX_BITS:
        return f"{len(spec.variables)} bits > {OMEGA_MAX_BITS}"
    if any(any(v.endswith("'") for v in variables_of(f)) for f in spec.env_liveness + spec.sys_liveness):
        return "primed goals"
    return None


# --------------------------------------------------------------------------- running
@dataclass
class Run:
    verdict: str  # "realizable", "unrealizable", "timeout", "error: ..."
    seconds: float  # wall time
    peak_mib: float
    cpu: float = float("nan")  # user + system CPU seconds of the child
    # the peak is only an upper bound: no larger than this process's own, which Linux charges
    # the child at its exec (bench.common.ChildRun.peak_is_floor)
    peak_is_floor: bool = False


def _spawn_wait4(argv: list[str], timeout: float) -> Run:
    """Run ``argv`` (from the repository, with it on PYTHONPATH) through
    :func:`bench.common.run_measured`, in this process's group (so that the bench runner's
    timeout or Ctrl-C, which kill this module's group, stop a minutes-long SLUGS run too);
    verdict from SLUGS's RESULT line (or the child's last stdout line), wall time, CPU time and
    the child's own peak resident set from ``os.wait4`` (``ru_maxrss``). A run over ``timeout``
    seconds of wall time is killed and reported as ``Run("timeout", timeout, nan)``."""
    from bench.common import run_measured

    run = run_measured(argv, timeout, own_group=False, cwd=REPO, env={**os.environ, "PYTHONPATH": str(REPO)})
    if run.timed_out:
        return Run("timeout", timeout, float("nan"))
    return Run(_verdict(run.stdout, run.stderr, run.returncode), run.wall, run.peak_mib, run.cpu, run.peak_is_floor)


def _verdict(out: str, err: str, code: int) -> str:
    if "RESULT: Specification is realizable." in err:
        return "realizable"
    if "RESULT: Specification is unrealizable." in err:
        return "unrealizable"
    last = out.strip().splitlines()[-1] if out.strip() else ""
    if code == 0 and last in ("realizable", "unrealizable"):
        return last
    tail = (err.strip().splitlines() or ["?"])[-1]
    return f"error (exit {code}): {tail[:100]}"


@dataclass
class Case:
    name: str
    path: Path
    family: str = "corpus"
    size: int = 0
    expected: str | None = None
    reference_seconds: float | None = None
    note: str = ""
    runs: dict[str, Run] = field(default_factory=dict)


def _corpus_cases(quick: bool) -> list[Case]:
    """The corpus files (skipped cleanly when ../shared/corpus is absent)."""
    if not CORPUS.is_dir():
        print("bench_slugs: ../shared/corpus is absent: corpus cases skipped")
        return []
    expected: dict[str, tuple[str, float]] = {}
    table = CORPUS / "expected.tsv"
    if table.exists():
        for row in table.read_text().splitlines()[1:]:
            cols = row.split("\t")
            if len(cols) >= 5:
                expected[cols[0]] = (cols[3], float(cols[4]) if cols[4] else float("nan"))
    try:
        from compiler.lowering import lower
        from compiler.structured import parse_structuredslugs
    except ImportError:
        lower = parse_structuredslugs = None
    cases: list[Case] = []
    lowered_dir = OUT / "slugs" / "corpus"
    for path in sorted(CORPUS.rglob("*")):
        rel = str(path.relative_to(CORPUS))
        verdict, ref = expected.get(rel, (None, None))
        if quick and ref is not None and ref > 10:
            continue
        if path.suffix in (".slugsin", ".txt"):
            cases.append(Case(rel, path, expected=verdict, reference_seconds=ref))
        elif path.suffix in (".structuredslugs", ".structureslugs"):
            if lower is None:
                print(f"bench_slugs: {rel}: skipped (compiler.lowering is not available)")
                continue
            try:
                text, _ = lower(parse_structuredslugs(path.read_text(), str(path)))
            except Exception as err:  # a lowering failure is reported, not fatal
                print(f"bench_slugs: {rel}: skipped (lowering failed: {str(err).splitlines()[0][:120]})")
                continue
            lowered_dir.mkdir(parents=True, exist_ok=True)
            target = lowered_dir / (path.name.replace("/", "_") + ".slugsin")
            target.write_text(text)
            cases.append(Case(rel, target, expected=verdict, reference_seconds=ref, note="lowered"))
    return cases


def _project_cases(quick: bool) -> list[Case]:
    """Our specs/ missions of PROJECT_SPECS, compiled to .slugsin (skipped with a note when
    the compiler fails); none under GK_BENCH_QUICK (each takes SLUGS minutes)."""
    if quick:
        return []
    from compiler.api import compile_spec
    from gaitkeeper.fileio import write_text

    folder = OUT / "slugs" / "specs"
    folder.mkdir(parents=True, exist_ok=True)
    cases = []
    for name, verdict in PROJECT_SPECS:
        spec = REPO / "specs" / f"{name}.ltl"
        try:
            text = compile_spec(str(spec), lower_now=True).slugsin_text
        except Exception as err:  # a compile failure is reported, not fatal
            print(f"bench_slugs: specs/{name}.ltl: skipped (compile failed: {str(err).splitlines()[0][:120]})")
            continue
        target = folder / f"{name}.slugsin"
        write_text(target, text)
        cases.append(Case(f"specs/{name}.ltl", target, family="project", expected=verdict, note="compiled"))
    return cases


def _family_cases(quick: bool) -> list[Case]:
    folder = OUT / "slugs"
    folder.mkdir(parents=True, exist_ok=True)
    cases = []
    for family, sizes, make in (("evasion", EVASION_SIZES, evasion_slugsin), ("pickup", PICKUP_SIZES, pickup_slugsin)):
        for n in sizes:
            if quick and n > 16:
                continue
            path = folder / f"{family}-{n}.slugsin"
            path.write_text(make(n))
            cases.append(Case(f"{family}-{n}", path, family=family, size=n, expected="realizable"))
    return cases


def _fmt(run: Run | None) -> str:
    if run is None:
        return "-"
    mem = "" if run.peak_mib != run.peak_mib else f" {'<=' if run.peak_is_floor else ''}{run.peak_mib:.0f}MiB"
    cpu = "" if run.cpu != run.cpu else f" cpu {run.cpu:.2f}"
    return f"{run.verdict[:12]} {run.seconds:.2f}s{cpu}{mem}"


def _plot(cases: list[Case], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), dpi=110)
    styles = {"ours": "-o", "slugs": "--s", "omega": ":^"}
    for ax, what, label in ((axes[0], "seconds", "wall time [s]"), (axes[1], "cpu", "CPU time of the child [s]")):
        for family in ("evasion", "pickup"):
            for tool, style in styles.items():
                pts = [(c.size, getattr(c.runs[tool], what)) for c in cases
                       if c.family == family and tool in c.runs
                       and c.runs[tool].verdict in ("realizable", "unrealizable")]
                if pts:
                    xs, ys = zip(*pts)
                    ax.plot(xs, ys, style, label=f"{family}: {tool}")
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xlabel("grid side N (N x N cells)")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("GR(1) synthesis time against grid size (evasion, pickup)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)


OPTION_SETS = {
    "explicit": ["--explicitStrategy"],
    "recovery": ["--explicitStrategy", "--simpleRecovery"],
    "bias": ["--biasForAction", "--explicitStrategy"],
    "permissive": ["--extractExplicitPermissiveStrategy"],
    "symbolic": ["--symbolicStrategy", "{out}"],
    "simpleSymbolic": ["--simpleSymbolicStrategy", "{out}"],
    "initialPositions": ["--analyzeInitialPositions"],
    "reachable": ["--analyzeInitialPositions", "--restrictToReachableStates"],
}
OPTION_LIGHT_SECONDS = 5.0
OPTION_MAX_N = 16


def _options_bench(cases: list[Case], real: str | None, timeout: float) -> None:
    """The per-option timings (module docstring), printed as a table and a summary."""
    import math

    chosen = [c for c in cases if c.runs.get("ours") and c.runs["ours"].verdict in ("realizable", "unrealizable")
              and ((c.family == "corpus" and c.reference_seconds is not None
                    and c.reference_seconds < OPTION_LIGHT_SECONDS) or (c.family not in ("corpus", "project") and c.size <= OPTION_MAX_N))]
    if not chosen:
        return
    dump = OUT / "slugs" / "option.dddmp"
    print(f"\nbench_slugs: options on {len(chosen)} cases; CPU s ours (ratio to our default run / to our "
          f"--explicitStrategy / to SLUGS with the option) and SLUGS")
    ratios: dict[str, dict[str, list[float]]] = {k: {"default": [], "explicit": [], "slugs": []} for k in OPTION_SETS}
    for case in chosen:
        base = case.runs["ours"].cpu
        explicit = None
        cells = []
        for name, flags in OPTION_SETS.items():
            # SLUGS's command line is OPTIONS INPUT [OUTPUT]: the dump's name goes after the input
            argv = [f for f in flags if f != "{out}"]
            tail = [str(dump)] if "{out}" in flags else []
            ours = _spawn_wait4([str(OURS), *argv, str(case.path), *tail], timeout)
            if name == "explicit":
                explicit = ours.cpu
            theirs = _spawn_wait4([real, *argv, str(case.path), *tail], timeout) if real else None
            r_def = ours.cpu / max(base, 1e-3)
            r_exp = ours.cpu / max(explicit or base, 1e-3)
            ratios[name]["default"].append(r_def)
            ratios[name]["explicit"].append(r_exp)
            cell = f"{name} {ours.cpu:.2f} ({r_def:.1f}/{r_exp:.1f}"
            if theirs is not None:
                if theirs.verdict == "timeout":
                    cell += f"/<{ours.cpu / timeout:.2f}) slugs >{timeout:.0f}"
                    ratios[name]["slugs"].append(ours.cpu / timeout)
                else:
                    r = ours.cpu / max(theirs.cpu, 1e-3)
                    ratios[name]["slugs"].append(r)
                    cell += f"/{r:.2f}) slugs {theirs.cpu:.2f}"
            else:
                cell += ")"
            cells.append(cell)
        print(f"  {case.name[:60]}: " + "; ".join(cells), flush=True)
    for name, rs in ratios.items():
        parts = []
        for ref, values in rs.items():
            if values:
                gmean = math.exp(sum(math.log(max(v, 1e-6)) for v in values) / len(values))
                parts.append(f"ours/{ref} max {max(values):.2f} gmean {gmean:.2f}")
        print(f"bench_slugs: option {name:16} " + ", ".join(parts))


def main(args) -> int:
    """Run every case (module docstring); return 1 when a verdict disagrees or our
    synthesizer is missing, else 0."""
    quick = os.environ.get("GK_BENCH_QUICK") == "1"
    timeout = float(os.environ.get("GK_BENCH_TIMEOUT", "900"))
    real = getattr(args, "slugs", None)
    if not OURS.exists():
        print(f"bench_slugs: {OURS} is missing (run `make build`)")
        return 1
    if real and not Path(real).exists():
        print(f"bench_slugs: the real SLUGS {real} does not exist; running without it")
        real = None
    if not real:
        print("bench_slugs: no real SLUGS given (--slugs/SLUGS=): ratios against it are left out")
    cases = _corpus_cases(quick) + _project_cases(quick) + _family_cases(quick)
    wanted = [w for w in os.environ.get("GK_BENCH_CASES", "").split(",") if w]
    if wanted:
        cases = [c for c in cases if any(w in c.name for w in wanted)]
    print(f"bench_slugs: {len(cases)} cases, timeout {timeout:.0f} s per run, omega up to {OMEGA_MAX_BITS} bits")
    print("bench_slugs: per tool: verdict, wall s, CPU s, peak RSS; ratios ours/reference as "
          "wall/CPU (on a shared machine the CPU ratio is the steadier one)")
    header = (f"{'case':44} {'ours':>34} {'slugs':>34} {'omega':>34} {'ours/slugs':>11} {'ours/omega':>11} "
              f"{'mem o/s':>7} flag")
    print(header)
    bad = 0
    for case in cases:
        case.runs["ours"] = _spawn_wait4([str(OURS), str(case.path)], timeout)
        if real:
            case.runs["slugs"] = _spawn_wait4([real, str(case.path)], timeout)
        why_not = _omega_applicable(case.path)
        if why_not is None:
            case.runs["omega"] = _spawn_wait4(
                [sys.executable, "-c", "import sys; from bench.bench_slugs import omega_solve; "
                 "print(omega_solve(sys.argv[1]))", str(case.path)], min(timeout, OMEGA_TIMEOUT))
        ours = case.runs["ours"]
        flags = []
        decided = ("realizable", "unrealizable")
        if ours.verdict not in decided:
            flags.append(f"ours: {ours.verdict}")
        if case.expected and ours.verdict in decided and ours.verdict != case.expected:
            flags.append(f"DIFFERS from expected.tsv ({case.expected})")
        for ref in ("slugs", "omega"):
            r = case.runs.get(ref)
            if r and r.verdict in decided and ours.verdict in decided and r.verdict != ours.verdict:
                flags.append(f"DIFFERS from {ref} ({r.verdict})")
        if any("DIFFERS" in f for f in flags) or ours.verdict not in decided and ours.verdict != "timeout":
            bad += 1

        def ratio(ref: str) -> str:
            """Our wall time / the reference's, then our CPU time / the reference's."""
            r = case.runs.get(ref)
            if r is None or r.verdict not in decided or ours.verdict not in decided:
                return "-"
            return f"{ours.seconds / max(r.seconds, 1e-9):.2f}/{ours.cpu / max(r.cpu, 1e-3):.2f}"

        theirs = case.runs.get("slugs")
        mem_ratio = "-"
        if theirs and ours.verdict in decided and theirs.verdict in decided and not (ours.peak_is_floor or theirs.peak_is_floor):
            mem_ratio = f"{ours.peak_mib / max(theirs.peak_mib, 1e-3):.2f}"
            if ours.peak_mib > theirs.peak_mib:
                flags.append("more memory than SLUGS")

        note = " ".join(filter(None, [case.note, f"omega skipped: {why_not}" if why_not else ""]))
        if case.reference_seconds and case.reference_seconds == case.reference_seconds and ours.verdict in decided:
            note += (f" ours/expected.tsv-time {ours.seconds / case.reference_seconds:.3f}"
                     f"/{ours.cpu / case.reference_seconds:.3f}")
        print(f"{case.name[:44]:44} {_fmt(ours):>34} {_fmt(case.runs.get('slugs')):>34} "
              f"{_fmt(case.runs.get('omega')):>34} {ratio('slugs'):>11} {ratio('omega'):>11} {mem_ratio:>7} "
              f"{'; '.join(flags)} {note}".rstrip(), flush=True)
    if os.environ.get("GK_BENCH_OPTIONS", "1") != "0":
        _options_bench(cases, real, timeout)
    plot = OUT / "slugs_scaling.png"
    if any(c.family in ("evasion", "pickup") for c in cases):
        _plot(cases, plot)
        print(f"bench_slugs: plot written to {plot.relative_to(REPO)}")
    else:
        print("bench_slugs: no generated family among the cases: no plot")
    print(f"bench_slugs: {bad} case(s) with a differing verdict or an error")
    return 1 if bad else 0
