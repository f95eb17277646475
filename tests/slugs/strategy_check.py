"""Checks of explicit strategies and counterstrategies against the game they claim to solve.

Both checks enumerate the game with tests/slugs/reference.py's :class:`ExplicitGame` and
decide the winning condition on the finite graph exactly, with strongly connected
components (networkx): in a finite graph, a set of edge labels is visited infinitely often
on some infinite path iff some strongly connected component with at least one internal
edge contains an internal edge with each of those labels (a cycle through that component
can take all of its internal edges).

Each function returns a list of problems (empty when the strategy is correct) so that a
test can show all of them at once.
"""

from __future__ import annotations

import json
import re

import networkx as nx

from .reference import ExplicitGame


def _cyclic_components(graph: nx.DiGraph):
    """The strongly connected components of ``graph`` that contain at least one edge."""
    for comp in nx.strongly_connected_components(graph):
        if len(comp) > 1 or any(graph.has_edge(v, v) for v in comp):
            yield comp


def _labels_inside(graph: nx.DiGraph, comp, label: str) -> set[int]:
    """The union of the edge labels ``label`` over the edges inside ``comp``."""
    found: set[int] = set()
    for u in comp:
        for v in graph.successors(u):
            if v in comp:
                found |= graph.edges[u, v][label]
    return found


def _label_edges(game: ExplicitGame, graph: nx.DiGraph, state: dict) -> None:
    for u, v in graph.edges:
        s, t = state[u], state[v]
        graph.edges[u, v]["env"] = {i for i, g in enumerate(game.env_goals) if game.holds(g, s, t)}
        graph.edges[u, v]["sys"] = {j for j, g in enumerate(game.sys_goals) if game.holds(g, s, t)}


def check_strategy(game: ExplicitGame, data: dict, robotics: bool = False) -> list[str]:
    """Problems of the JSON strategy ``data`` (SLUGS's ``--explicitStrategy --jsonOutput``)
    for ``game``: it must name the variables in order, start in a rank-0 node for every
    ENV_INIT input (for every ENV_INIT & SYS_INIT state with ``robotics``), answer every
    input that ENV_TRANS allows with a successor satisfying SYS_TRANS (and ENV_TRANS), and
    meet every system goal on every cycle that meets every environment goal."""
    problems: list[str] = []
    names = list(game.names)
    if data.get("variables") != names:
        return [f"variables {data.get('variables')} != {names}"]
    nodes = data.get("nodes")
    if not isinstance(nodes, dict):
        return ["no 'nodes' object"]
    state: dict[str, int] = {}
    graph = nx.DiGraph()
    for key, node in nodes.items():
        bits = node.get("state")
        if not (isinstance(bits, list) and len(bits) == game.n and all(b in (0, 1) for b in bits)):
            problems.append(f"node {key}: bad state {bits!r}")
            continue
        rank = node.get("rank")
        if not (isinstance(rank, int) and 0 <= rank < len(game.sys_goals)):
            problems.append(f"node {key}: rank {rank!r} is not a system goal index")
        state[key] = game.state_number(bits)
        graph.add_node(key)
    if problems:
        return problems
    for key, node in nodes.items():
        for succ in node.get("trans", []):
            if str(succ) not in nodes:
                problems.append(f"node {key}: successor {succ} does not exist")
            else:
                graph.add_edge(key, str(succ))
    if problems:
        return problems

    # Initial states.
    rank0 = {state[k] for k, node in nodes.items() if node["rank"] == 0}
    n_out = game.n - game.n_in
    for x in game.env_initial_inputs():
        inits = [s for s in (x | (y << game.n_in) for y in range(1 << n_out)) if game.init_ok(s, "SYS_INIT")]
        if robotics:
            missing = [s for s in inits if s not in rank0]
            if missing:
                problems.append(f"initial states {missing} (ENV_INIT and SYS_INIT) have no rank-0 node")
        elif not any(s in rank0 for s in inits):
            problems.append(f"ENV_INIT input {x}: no rank-0 node satisfies SYS_INIT")

    # Moves.
    for key in nodes:
        s = state[key]
        succ_states = [state[v] for v in graph.successors(key)]
        answered = {game.input_part(t) for t in succ_states}
        for x in range(1 << game.n_in):
            if game.holds(game.rho_e, s, x) and x not in answered:
                problems.append(f"node {key}: no successor for the allowed input {x}")
        for t in succ_states:
            if not game.holds(game.rho_s, s, t):
                problems.append(f"node {key}: successor state {t} violates SYS_TRANS")
            if not game.holds(game.rho_e, s, t):
                problems.append(f"node {key}: successor state {t} violates ENV_TRANS")
    if problems:
        return problems

    # Goals: no cycle that meets all environment goals and misses some system goal j.
    _label_edges(game, graph, state)
    all_env = set(range(len(game.env_goals)))
    for j in range(len(game.sys_goals)):
        without_j = nx.DiGraph()
        without_j.add_nodes_from(graph.nodes)
        without_j.add_edges_from((u, v, d) for u, v, d in graph.edges(data=True) if j not in d["sys"])
        for comp in _cyclic_components(without_j):
            if _labels_inside(without_j, comp, "env") >= all_env:
                problems.append(f"a cycle through nodes {sorted(comp)[:6]} meets every environment goal "
                                f"but never system goal {j}")
                break
    return problems


_STATE_LINE = re.compile(r"State (\d+) with rank (\S+) -> <([^>]*)>$")


def parse_text_strategy(text: str) -> dict[int, tuple[str, dict[str, int], list[int]]]:
    """Nodes of SLUGS's text strategy or counterstrategy format:
    ``State N with rank R -> <a:0, b:1>`` then ``\\tWith successors : 1, 2`` or
    ``\\tWith no successors.``. Returns ``{N: (R, {bit: value}, successors)}``; raises
    ValueError on anything else."""
    nodes: dict[int, tuple[str, dict[str, int], list[int]]] = {}
    lines = [l for l in text.splitlines() if l.strip()]
    if len(lines) % 2:
        raise ValueError("odd number of lines")
    for head, tail in zip(lines[0::2], lines[1::2]):
        m = _STATE_LINE.match(head)
        if not m:
            raise ValueError(f"bad state line {head!r}")
        values: dict[str, int] = {}
        if m.group(3).strip():
            for item in m.group(3).split(", "):
                name, _, value = item.rpartition(":")
                if value not in ("0", "1") or not name:
                    raise ValueError(f"bad valuation {item!r}")
                values[name] = int(value)
        if tail == "\tWith no successors.":
            succ: list[int] = []
        elif tail.startswith("\tWith successors :"):
            # SLUGS writes "With successors : " with an empty list when the
            # environment has no legal move from that state.
            listed = tail[len("\tWith successors :"):].strip()
            succ = [int(v) for v in listed.split(", ")] if listed else []
        else:
            raise ValueError(f"bad successor line {tail!r}")
        number = int(m.group(1))
        if number in nodes:
            raise ValueError(f"state {number} listed twice")
        nodes[number] = (m.group(2), values, succ)
    return nodes


def text_strategy_as_json(text: str, names) -> dict:
    """The text strategy ``text`` in the JSON form (for comparing the two outputs)."""
    nodes = {}
    for number, (rank, values, succ) in parse_text_strategy(text).items():
        if list(values) != list(names):
            raise ValueError(f"state {number}: variables {list(values)} != {list(names)}")
        nodes[str(number)] = {"rank": int(rank), "state": [values[v] for v in names], "trans": succ}
    return {"variables": list(names), "nodes": nodes}


def check_counterstrategy(game: ExplicitGame, text: str) -> list[str]:
    """Problems of the text counterstrategy ``text`` (SLUGS's ``--counterStrategy``) for
    ``game``. A node with all bits is a position after the system's move; a node with only
    the input bits is an input after which the system has no legal move (or, without
    predecessors, an initial input with no SYS_INIT output). It must: pick from each full
    node one next input that ENV_TRANS allows, list every system answer that SYS_TRANS
    allows (or one inputs-only node when there is none), list only positions that the
    reference solver finds lost for the system, start in some ENV_INIT & SYS_INIT state
    (or at an initial input without SYS_INIT answer), and on every cycle meet every
    environment goal while missing some system goal."""
    try:
        nodes = parse_text_strategy(text)
    except ValueError as err:
        return [f"unparsable counterstrategy: {err}"]
    names = list(game.names)
    inputs = names[: game.n_in]
    full: dict[int, int] = {}
    partial: dict[int, int] = {}
    problems: list[str] = []
    for number, (_, values, succ) in nodes.items():
        bits = [values.get(v) for v in names]
        if list(values) == names:
            full[number] = game.state_number(bits)
        elif list(values) == inputs:
            partial[number] = game.state_number(bits[: game.n_in])
            if succ:
                problems.append(f"state {number} (inputs only) has successors")
        else:
            problems.append(f"state {number}: variables {list(values)} are neither all bits nor the inputs")
        for v in succ:
            if v not in nodes:
                problems.append(f"state {number}: successor {v} does not exist")
    if problems:
        return problems
    if not nodes:
        # Acceptable only when some ENV_INIT input has no SYS_INIT answer at all.
        stuck = [x for x in game.env_initial_inputs()
                 if not any(game.init_ok(x | (y << game.n_in), "SYS_INIT") for y in range(1 << (game.n - game.n_in)))]
        return [] if stuck else ["empty counterstrategy, but SYS_INIT has an answer to every ENV_INIT input"]

    has_pred = {v for _, (_, _, succ) in nodes.items() for v in succ}
    n_out = game.n - game.n_in
    for number, s in full.items():
        succ = nodes[number][2]
        if not succ:
            problems.append(f"state {number}: a full position without an environment move")
            continue
        picked = {full[v] & game.input_mask if v in full else partial[v] for v in succ}
        if len(picked) != 1:
            problems.append(f"state {number}: successors disagree on the environment's input {sorted(picked)}")
            continue
        (x,) = picked
        if not game.holds(game.rho_e, s, x):
            problems.append(f"state {number}: the environment's input {x} violates ENV_TRANS")
        answers = {t for t in (x | (y << game.n_in) for y in range(1 << n_out)) if game.holds(game.rho_s, s, t)}
        listed_full = {full[v] for v in succ if v in full}
        listed_stuck = [v for v in succ if v in partial]
        if answers:
            if listed_full != answers or listed_stuck:
                problems.append(f"state {number}: system answers listed {sorted(listed_full)} "
                                f"!= allowed {sorted(answers)}")
        elif listed_full or len(listed_stuck) != 1:
            problems.append(f"state {number}: the system is stuck after input {x}, "
                            "expected one inputs-only successor")
    for number, x in partial.items():
        if number not in has_pred:
            if not game.init_ok(x, "ENV_INIT") or any(
                    game.init_ok(x | (y << game.n_in), "SYS_INIT") for y in range(1 << n_out)):
                problems.append(f"initial inputs-only state {number}: not an ENV_INIT input without SYS_INIT answer")
    # Every listed position must be lost by the system (reference winning set), and the
    # counterstrategy must start somewhere: in a state satisfying ENV_INIT and SYS_INIT
    # (SLUGS starts from all such losing states) or at an initial inputs-only node.
    win = game.winning
    for number, s in full.items():
        if s in win:
            problems.append(f"state {number} is winning for the system (reference), not a counterstrategy position")
    starts = [s for s in full.values() if game.init_ok(s & game.input_mask, "ENV_INIT") and game.init_ok(s, "SYS_INIT")]
    initial_stuck = [n for n in partial if n not in has_pred]
    if not starts and not initial_stuck:
        problems.append("no state satisfies ENV_INIT and SYS_INIT, and no initial input is without answer")
    if problems:
        return problems

    graph = nx.DiGraph()
    graph.add_nodes_from(full)
    graph.add_edges_from((u, v) for u in full for v in nodes[u][2] if v in full)
    _label_edges(game, graph, full)
    all_sys = set(range(len(game.sys_goals)))
    for i in range(len(game.env_goals)):
        without_i = nx.DiGraph()
        without_i.add_nodes_from(graph.nodes)
        without_i.add_edges_from((u, v) for u, v, d in graph.edges(data=True) if i not in d["env"])
        for comp in _cyclic_components(without_i):
            problems.append(f"a cycle through states {sorted(comp)[:6]} misses environment goal {i}")
            break
    for comp in _cyclic_components(graph):
        if _labels_inside(graph, comp, "sys") >= all_sys:
            problems.append(f"a cycle through states {sorted(comp)[:6]} meets every system goal")
            break
    return problems


def parse_json_strategy(text: str) -> dict:
    """The JSON strategy in ``text`` (raises ValueError when it is not JSON)."""
    return json.loads(text)
