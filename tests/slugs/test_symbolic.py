"""Symbolic strategies (--symbolicStrategy, --simpleSymbolicStrategy; issue 19), checked
semantically: the DDDMP file is read back into a truth table over the named variables and
compared with

- the relation derived from tests/slugs/extensions_model.py (SLUGS's definition of the
  positional strategies, docs/slugs.md "Symbolic strategies"), always;
- the relation in a real SLUGS's dump of the same game, when SLUGS=/path is set.

A BDD dump is not byte-comparable (node numbers and variable order depend on the BDD
package), but the relation it denotes is.
"""

from __future__ import annotations

import os
import random
import re
import subprocess
from pathlib import Path

import pytest

from synthesis.slugsin_reader import parse_slugsin

from .extensions_model import ExtensionModel
from .games import random_game
from .reference import ExplicitGame

REPO = Path(__file__).resolve().parents[2]
OURS = REPO / "slugs" / "build" / "slugs"
SEED = 4242
GAMES = 30


def read_dddmp(text: str) -> tuple[list[str], dict[str, int] | None, object]:
    """(variable names of the header, None, evaluator) of a DDDMP text dump written by SLUGS
    or by us: ``evaluate(values)`` with ``values`` a dict name -> 0/1."""
    names = {}
    for m in re.finditer(r"^#\t(\d+): (\S+)$", text, re.M):
        names[int(m[1])] = m[2]
    body = text[text.index(".nodes\n") + len(".nodes\n"):text.index(".end")]
    root = int(re.search(r"^\.rootids (-?\d+)$", text, re.M)[1])
    nodes = {}
    for line in body.splitlines():
        f = line.split()
        if f[1] == "T":
            nodes[int(f[0])] = None
        else:
            nodes[int(f[0])] = (names[int(f[1])], int(f[3]), int(f[4]))
    return [names[k] for k in sorted(names)], nodes, root


def truth_table(nodes, root, position: dict[str, int], width: int) -> int:
    """Bit ``i`` = the value under the assignment whose variable ``v`` is bit
    ``position[v]`` of ``i``."""
    full = (1 << (1 << width)) - 1
    memo = {}

    def var_table(p):
        period = 1 << p
        block = ((1 << period) - 1) << period
        t, step = 0, 2 * period
        for start in range(0, 1 << width, step):
            t |= block << start
        return t

    var_tabs = {}

    def table(ref):
        node_id, neg = abs(ref), ref < 0
        if node_id not in memo:
            n = nodes[node_id]
            if n is None:
                memo[node_id] = full
            else:
                v, then_ref, else_ref = n
                if v not in var_tabs:
                    var_tabs[v] = var_table(position[v])
                vt = var_tabs[v]
                memo[node_id] = (vt & table(then_ref)) | (~vt & full & table(else_ref))
        return full ^ memo[node_id] if neg else memo[node_id]

    return table(root)


def model_table(game: ExplicitGame, model: ExtensionModel, simple: bool, position, width) -> int:
    """SLUGS's relation (docs/slugs.md) from the model's preferred sets."""
    n_goals = len(model.sys_goals)
    counter_bits = len([p for p in (1 << k for k in range(8)) if p <= n_goals])
    names = game.names
    result = 0
    for s in game.states:
        for t in game.states:
            x = t & game.input_mask
            for j in range(n_goals):
                first = None
                for f in model.sets[j]:
                    m = f(s) & model.rho_s[s] & model.block[x]
                    if m:
                        first = m
                        break
                if first is None or not (first >> t) & 1:
                    continue
                goal = bool((model.sys_goals[j][s] >> t) & 1)
                base = 0
                for k, name in enumerate(names):
                    if (s >> k) & 1:
                        base |= 1 << position[("in_" if simple and k < game.n_in else "") + name]
                    if (t >> k) & 1:
                        base |= 1 << position[("in_" if simple and k < game.n_in else "") + name + "'"]
                for k in range(counter_bits):
                    if (j >> k) & 1:
                        base |= 1 << position[f"_jx_b{k}"]
                if simple:
                    nxt = (j + 1) % n_goals if goal else j
                    for k in range(counter_bits):
                        if (nxt >> k) & 1:
                            base |= 1 << position[f"_jx_b{k}'"]
                    result |= 1 << base
                else:
                    result |= 1 << base  # strat_type = 0
                    if goal:
                        result |= 1 << (base | 1 << position["strat_type"])
    return result


def _dump(binary, flags, spec, out: Path) -> str | None:
    proc = subprocess.run([str(binary), *flags, str(spec), str(out)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    if "RESULT: Specification is realizable." not in proc.stderr:
        assert not out.exists()
        return None
    return out.read_text()


@pytest.mark.parametrize("simple", [False, True], ids=["symbolic", "simple"])
@pytest.mark.parametrize("bias", [False, True], ids=["plain", "bias"])
def test_symbolic_strategy_denotes_slugs_relation(simple, bias, tmp_path):
    flag = ["--simpleSymbolicStrategy" if simple else "--symbolicStrategy"] + (["--biasForAction"] if bias else [])
    real = os.environ.get("SLUGS")
    rng = random.Random(SEED)
    checked = 0
    for k in range(GAMES):
        text = random_game(rng)
        spec = tmp_path / f"g{k}.slugsin"
        spec.write_text(text)
        game = ExplicitGame(parse_slugsin(text, str(spec)))
        ours = _dump(OURS, flag, spec, tmp_path / f"g{k}.ours.dddmp")
        if ours is None:
            continue
        names, nodes, root = read_dddmp(ours)
        position = {n: i for i, n in enumerate(sorted(names))}
        width = len(names)
        mine = truth_table(nodes, root, position, width)
        want = model_table(game, ExtensionModel(game, bias=bias), simple, position, width)
        assert mine == want, f"game {k}: the relation differs from the model's"
        if real:
            theirs = _dump(real, flag, spec, tmp_path / f"g{k}.slugs.dddmp")
            names2, nodes2, root2 = read_dddmp(theirs)
            assert sorted(names2) == sorted(names), f"game {k}: variables differ"
            assert truth_table(nodes2, root2, position, width) == mine, f"game {k}: the relation differs from SLUGS's"
        checked += 1
    assert checked >= GAMES // 4


def test_symbolic_strategy_needs_an_output_file():
    proc = subprocess.run([str(OURS), "--symbolicStrategy", str(REPO / "tests/slugs_golden/cases/toggle.slugsin")],
                          capture_output=True, text=True)
    assert proc.returncode == 1 and "needs an OUTPUT file name" in proc.stderr
