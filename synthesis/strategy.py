"""From a synthesizer's output to a decoded :class:`Automaton` (used by ``gaitkeeper synth``).

SLUGS's JSON strategies (contract C1) do not say which nodes are initial; every node is a
winning position with its memory, so every node whose valuation satisfies ENV_INIT and
SYS_INIT can start a run, and :func:`mark_initial` marks exactly those.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from synthesis.slugsin_reader import SlugsinSpec, evaluate

from .loading import LoadedSpec
from .model import Automaton, AutomatonError, VarInfo, from_slugs_json, state_bits


def mark_initial(a: Automaton, spec: SlugsinSpec) -> None:
    """Set ``a.initial`` to the states satisfying ENV_INIT and SYS_INIT (C2 evaluation)."""
    init = spec.env_init + spec.sys_init
    a.initial = tuple(s for s in range(len(a))
                      if all(evaluate(f, state_bits(a.variables, a.values[s])) for f in init))


def decode_strategy(json_text: str, spec: LoadedSpec, path: str = "<strategy>") -> Automaton:
    """The SLUGS JSON strategy ``json_text`` of ``spec`` as an automaton over its source
    variables, initial states marked, header set (not yet canonical)."""
    a = from_slugs_json(json_text, spec.variables, path)
    a.spec, a.slugsin_sha256 = spec.name, spec.sha256
    mark_initial(a, spec.slugsin)
    return a


@dataclass
class CounterState:
    """One state of a SLUGS counterstrategy: its id, SLUGS's rank text, the decoded values
    (variable -> source text, None for bits the line does not give) and successor ids."""

    ident: str
    rank: str
    values: dict[str, str | None]
    successors: list[str]
    bits: dict[str, bool] = field(default_factory=dict)  # the slugsin bits the line gives


_STATE = re.compile(r"^State\s+(\S+)\s+with rank\s+(.*?)\s*->\s*<(.*)>\s*$")
_SUCC = re.compile(r"^With successors\s*:\s*(.*)$")


def parse_counterstrategy(text: str, variables: tuple[VarInfo, ...]) -> list[CounterState]:
    """Read SLUGS's explicit (counter)strategy text: ``State N with rank R -> <a:0, b:1>``
    lines, each followed by ``With successors : 1, 2`` (contract C1), decoding the bits of
    every state to source values. Bits a line leaves out make that variable unknown."""
    states: list[CounterState] = []
    for raw in text.splitlines():
        line = raw.strip()
        m = _STATE.match(line)
        if m:
            bits: dict[str, bool] = {}
            for item in m.group(3).split(","):
                name, _, val = item.strip().rpartition(":")
                if name:
                    bits[name] = val.strip() == "1"
            values: dict[str, str | None] = {}
            for v in variables:
                if all(b in bits for b in v.bits):
                    try:
                        values[v.name] = v.show(v.decode(bits))
                    except ValueError:
                        values[v.name] = "?"
                else:
                    values[v.name] = None
            states.append(CounterState(m.group(1), m.group(2), values, [], bits))
            continue
        m = _SUCC.match(line)
        if m and states:
            states[-1].successors = [t.strip() for t in m.group(1).split(",") if t.strip()]
    if not states and text.strip():
        raise AutomatonError("could not read the counterstrategy (no 'State N with rank R -> <...>' lines)")
    return states


def show_values(st: CounterState, variables: tuple[VarInfo, ...]) -> str:
    """``st``'s known values in source terms: environment's variables, ``|``, system's."""
    ins = [f"{v.name}={st.values[v.name]}" for v in variables if v.owner == "input" and st.values[v.name] is not None]
    outs = [f"{v.name}={st.values[v.name]}" for v in variables if v.owner == "output" and st.values[v.name] is not None]
    return f"{' '.join(ins)} | {' '.join(outs)}"


def render_counterstrategy(states: list[CounterState], variables: tuple[VarInfo, ...],
                           limit: int | None = 200) -> str:
    """The counterstrategy in source terms, one state per line (environment's variables,
    ``|``, system's), at most ``limit`` states (all with None)."""
    shown = states if limit is None else states[:limit]
    lines = [f"  state {st.ident} (rank {st.rank}): {show_values(st, variables)}"
             f" -> {', '.join(st.successors) if st.successors else 'no successors (the system is stuck)'}"
             for st in shown]
    if len(states) > len(shown):
        lines.append(f"  ... {len(states) - len(shown)} more states")
    return "\n".join(lines)
