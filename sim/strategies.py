"""The navigation strategies a campaign can run (issue 19), made from SLUGS's options.

- ``default``: the committed automaton (``gaitkeeper synth``);
- ``recovery``: the default automaton plus SLUGS's recovery relation (``gaitkeeper synth
  --recovery``, :mod:`sim.recovery`), followed after assumption breaks;
- ``bias-for-action``: the automaton of ``gaitkeeper synth --bias-for-action`` (SLUGS's
  ``--biasForAction``: moves that reach a goal without waiting for the environment's liveness);
- ``permissive``: SLUGS's permissive strategy (``--extractExplicitPermissiveStrategy``: every
  winning move of the preferred sets, not only one), from which the executor takes the move
  with the most clearance from where it believes the obstacle may be (:func:`most_clearance`).

Variants other than the default are written under ``build/strategies/<kind>/`` (never
committed) and remade only when the spec or the synthesizer changed.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import subprocess
from collections import deque
from pathlib import Path

from gaitkeeper import fileio
from gaitkeeper.errors import SimulationError

KINDS = ("default", "recovery", "bias-for-action", "permissive")


class StrategyUnavailable(SimulationError):
    """The strategy could not be made (the message says why)."""


def _synth(spec: str, out: Path, flags: list[str]) -> None:
    from synthesis.synth import synth_main

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        status = synth_main([str(spec), "-o", str(out), "--build-dir", str(out.parent), "--quiet", *flags])
    if status != 0:
        raise StrategyUnavailable(f"{spec}: gaitkeeper synth {' '.join(flags)} failed (status {status}): "
                                  f"{err.getvalue().strip()[-300:]}")


def prepare(spec: str, kind: str, build: str | Path = "build") -> dict:
    """The files of strategy ``kind`` for ``spec``, made when missing or stale:
    ``{"automaton": path, "recovery": path or None}``."""
    from sim.automata_io import automaton_path, ensure_automaton

    if kind not in KINDS:
        raise StrategyUnavailable(f"unknown strategy {kind!r} (choose from {', '.join(KINDS)})")
    if kind == "default":
        ensure_automaton(spec, quiet=True)
        return {"automaton": str(automaton_path(spec)), "recovery": None}
    folder = Path(build) / "strategies" / kind
    out = folder / f"{Path(spec).stem}.gka"
    if kind == "recovery":
        _synth(spec, out, ["--recovery"])
        from synthesis.synth import recovery_file

        return {"automaton": str(out), "recovery": str(recovery_file(out))}
    if kind == "bias-for-action":
        _synth(spec, out, ["--bias-for-action"])
        return {"automaton": str(out), "recovery": None}
    _permissive(spec, out)
    return {"automaton": str(out), "recovery": None}


# -- the permissive strategy -------------------------------------------------------------------


def parse_permissive(text: str, bit_names: list[str]) -> dict:
    """SLUGS's permissive strategy text (``State N with rank R``, a line of ``bit:value``, one
    successor id per line, a blank line) as SLUGS's JSON strategy structure
    (``{"variables": bits, "nodes": {id: {"rank", "state", "trans"}}}``), which
    synthesis.model.from_slugs_json reads."""
    nodes: dict[str, dict] = {}
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i].strip()
        i += 1
        if not line:
            continue
        if not line.startswith("State "):
            raise StrategyUnavailable(f"permissive strategy line {i}: expected 'State N with rank R', got {line[:60]!r}")
        parts = line.split()
        ident, rank = parts[1], int(parts[4])
        bits = dict(item.split(":") for item in lines[i].replace(" ", "").split(","))
        i += 1
        succ = []
        while i < len(lines) and lines[i].strip():
            succ.append(int(lines[i]))
            i += 1
        nodes[ident] = {"rank": rank, "state": [int(bits[b]) for b in bit_names], "trans": succ}
    return {"variables": bit_names, "nodes": nodes}


def _reachable_part(data: dict, initial: list[str]) -> dict:
    keep, queue = set(initial), deque(initial)
    nodes = data["nodes"]
    while queue:
        for t in nodes[queue.popleft()]["trans"]:
            if str(t) not in keep:
                keep.add(str(t))
                queue.append(str(t))
    return {"variables": data["variables"], "nodes": {k: v for k, v in nodes.items() if k in keep}}


def _permissive(spec: str, out: Path) -> None:
    """Writes SLUGS's permissive strategy of ``spec``, its part reachable from the initial
    states, verified, as the automaton ``out`` (cached on the spec's and binary's hashes)."""
    from synthesis.canonical import canonicalize, write_text
    from synthesis.loading import load_spec
    from synthesis.model import from_slugs_json, state_bits
    from synthesis.slugsin_reader import evaluate
    from synthesis.synth import OUR_SLUGS
    from synthesis.verify import verify

    loaded = load_spec(Path(spec))
    if not OUR_SLUGS.is_file():
        raise StrategyUnavailable(f"{OUR_SLUGS} is missing: run 'make build'")
    key = hashlib.sha256((loaded.sha256 + hashlib.sha256(OUR_SLUGS.read_bytes()).hexdigest()).encode()).hexdigest()
    stamp = out.with_suffix(".stamp.json")
    if out.is_file() and stamp.is_file() and json.loads(stamp.read_text()).get("key") == key:
        return
    slugsin = out.with_suffix(".slugsin")
    fileio.write_if_changed(slugsin, loaded.slugsin_text)
    proc = subprocess.run([str(OUR_SLUGS), "--extractExplicitPermissiveStrategy", str(slugsin)],
                          capture_output=True, text=True)
    if proc.returncode != 0 or "Specification is realizable" not in proc.stderr:
        raise StrategyUnavailable(f"{spec}: no permissive strategy: {proc.stderr.strip()[-300:]}")
    bit_names = [b for v in loaded.variables for b in v.bits]
    data = parse_permissive(proc.stdout, bit_names)
    init = loaded.slugsin.env_init + loaded.slugsin.sys_init
    initial = [k for k, n in data["nodes"].items() if n["rank"] == 0
               and all(evaluate(f, dict(zip(bit_names, map(bool, n["state"])))) for f in init)]
    data = _reachable_part(data, initial)
    a = from_slugs_json(json.dumps(data), loaded.variables, str(out))
    a.spec, a.slugsin_sha256 = loaded.name, loaded.sha256
    a.initial = tuple(s for s in range(len(a))
                      if all(evaluate(f, state_bits(a.variables, a.values[s])) for f in init) and a.ranks[s] == 0)
    a = canonicalize(a)
    report = verify(loaded.slugsin, a, sys_goal_origins=loaded.sys_goal_origins)
    if not report.ok:
        raise StrategyUnavailable(f"{spec}: the permissive strategy failed verification: "
                                  + "; ".join(map(str, report.violations[:3])))
    fileio.write_text(out, write_text(a))
    fileio.write_text(stamp, json.dumps({"key": key, "states": len(a), "transitions": a.n_transitions()}) + "\n")


def most_clearance(executor, candidates: list[int], robot_next, tracker) -> int:
    """The candidate successor whose navigation action leads (from ``robot_next``) to the cell
    farthest, in obstacle steps, from every cell where the obstacle may be (the belief after
    this step, poss(b, r')); ties go to the first candidate (canonical order).  With several
    obstacles (``executor.trackers``), the clearance is to the nearest cell any of them may be
    on, each counted in its own obstacle steps."""
    m, a = executor.mission, executor.automaton
    trackers = getattr(executor, "trackers", None) or [tracker]
    possible = [(o.model, t.possible_cells(robot_next)) for o, t in zip(m.obstacles, trackers)]

    def clearance(t: int) -> int:
        dest = m.next_cell(robot_next, str(a.decoded(t)[m.action_var]))
        return min((model.steps_to(dest).get(p, 99) for model, cells in possible for p in cells), default=99)

    return max(candidates, key=lambda t: (clearance(t), -candidates.index(t)))
