"""``gaitkeeper plays [SPEC] [--json]``: every play of the action game, the review tool of the
action planner (docs/sim.md, "Plays of the action game").

One row per input valuation the automaton has an initial state for (request, from, terrain,
offset and, when the spec has it, foot): the play :class:`sim.motion.ActionGame` executes, its
number of keyframes, the fewest the strategy's initial states for those inputs allow
(``shortest``), its heading changes, step lengths and the entry offset of the next move
(``end_offset``).  ``shortest`` is, by default (``shortest_by: strategy``), the fewest keyframes
of any play the strategy has for those inputs over all its initial states; the row's play is that
one (:meth:`sim.motion.ActionGame.keyframes`), so this ``shortest`` equals ``keyframes`` by
construction and checks nothing.  With ``--bfs`` (``shortest_by: bfs``) it is the fewest the game
itself allows, by the breadth-first search over the spec's clauses that never reads the automaton
(:mod:`sim.action_bfs`; about 4-8 s of CPU per play, over an hour for the table): the only
``shortest`` that can show a play too long.  ``tests/sim_executor/test_plays.py`` compares the
table's plays with that search on a turn and a stair move (every play with
``GAITKEEPER_FULL_BFS=1``).
"""

from __future__ import annotations

import json
import sys


DEFAULT_SPEC = "specs/action.ltl"


def plays_table(game, bfs=None) -> list[dict]:
    """Every play of ``game`` (a :class:`sim.motion.ActionGame`: its ``input_combinations`` and
    ``keyframes``) as a JSON-able row.  ``shortest``: with ``bfs`` (anything with
    :meth:`sim.action_bfs.ActionGameBFS.shortest`) the fewest keyframes the spec's game allows,
    independently of the automaton; without, the strategy's shortest play, i.e. the row's own
    ``keyframes`` (see the module docstring)."""
    from sim.motion import FOOT, ActionGameError, end_offset

    rows = []
    for inputs in game.input_combinations():
        request, entered, terrain = str(inputs["request"]), str(inputs["from"]), str(inputs["terrain"])
        offset = int(inputs.get("offset", 0))
        foot = str(inputs[FOOT]) if FOOT in inputs else None
        row = {"request": request, "from": entered, "terrain": terrain, "offset": offset}
        if foot is not None:
            row["foot"] = foot
        try:
            play = game.keyframes(request, entered, terrain, offset, foot)
        except ActionGameError as exc:
            row.update({"keyframes": None, "shortest": None, "error": str(exc)})
            rows.append(row)
            continue
        row.update({
            "keyframes": len(play.actions),
            # without bfs: keyframes is already the strategy's shortest play over its initial states
            "shortest": bfs.shortest(inputs) if bfs is not None else len(play.actions),
            "shortest_by": "bfs" if bfs is not None else "strategy",
            "heading_changes": [a.heading_change.value for a in play.actions],
            "step_lengths": [a.step_length.value for a in play.actions],
            "end_offset": end_offset(play, request),
            "end_foot": play.foot,
        })
        rows.append(row)
    return rows


def _table(rows: list[dict]) -> str:
    short = {"left": "L", "none": ".", "right": "R", "small": "s", "medium": "m", "large": "l"}
    head = ["request", "from", "terrain", "offset", "foot", "keyframes", "shortest", "heading changes",
            "step lengths", "end offset"]
    lines = [" | ".join(head), " | ".join("---" for _ in head)]
    for r in rows:
        if r.get("keyframes") is None:
            lines.append(" | ".join([r["request"], r["from"], r["terrain"], str(r["offset"]), r.get("foot", ""),
                                     "-", "-", r.get("error", ""), "", ""]))
            continue
        lines.append(" | ".join([r["request"], r["from"], r["terrain"], str(r["offset"]), r.get("foot", ""),
                                 str(r["keyframes"]), str(r["shortest"]),
                                 "".join(short[h] for h in r["heading_changes"]),
                                 "".join(short[s] for s in r["step_lengths"]), str(r["end_offset"])]))
    return "\n".join("| " + line + " |" for line in lines)


def plays_main(argv: list[str], prog: str = "gaitkeeper plays") -> int:
    """Print every play of the action game (a Markdown table, or ``--json``)."""
    from compiler.diagnostics import SpecError
    from gaitkeeper.errors import GaitkeeperError
    from gaitkeeper.usage import UsageParser
    from sim.automata_io import ensure_automaton
    from sim.motion import ActionGame

    p = UsageParser(prog=prog, description="Every play of the action game, one row per input: "
                                                       "keyframes, the shortest possible, heading changes, "
                                                       "step lengths, end offset.")
    p.add_argument("spec", nargs="?", default=DEFAULT_SPEC, help=f"the action spec (default {DEFAULT_SPEC})")
    p.add_argument("--json", action="store_true", help='JSON: {"spec": ..., "plays": [...]}')
    p.add_argument("--bfs", action="store_true",
                   help="shortest by a breadth-first search over the spec (independent of the automaton; slow)")
    args = p.parse(argv)
    if isinstance(args, int):
        return args
    try:
        game = ActionGame.load(args.spec, ensure_automaton(args.spec))
        bfs = None
        if args.bfs:
            from sim.action_bfs import ActionGameBFS

            bfs = ActionGameBFS(args.spec)
        rows = plays_table(game, bfs)
    except SpecError as exc:
        print(exc.render(), file=sys.stderr)
        return 1
    except GaitkeeperError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return getattr(exc, "exit_status", 1)
    except OSError as exc:
        print(f"{prog}: error: {exc.filename or args.spec}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps({"spec": args.spec, "plays": rows}, indent=1, sort_keys=True))
    else:
        print(_table(rows))
    longer = [r for r in rows if r.get("keyframes") is None or r["shortest"] is None or r["keyframes"] > r["shortest"]]
    return 1 if longer else 0
