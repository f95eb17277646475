"""Behavioural difference between two strategy automata (``gaitkeeper diff``).

Two automata of the same variables are compared as strategies, not as text:

- *reachable valuations* added or removed (a valuation is a state's values; copies of one
  valuation with different memory count once);
- *decisions*: both automata are run in lockstep from corresponding initial states (same
  inputs); at every pair of states reached with equal valuations and for every next input
  that either handles, the outputs each chooses are compared. A difference is reported at
  the state where it happens, once per (state valuation, input); lockstep runs stop at the
  first divergence, so one changed decision is not reported again for all its consequences.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

from .model import Automaton


@dataclass
class Change:
    """One changed decision: at the state with valuation ``where`` (old and new labels),
    on next inputs ``inputs``, the outputs went from ``old`` to ``new`` (None: the input is
    not handled by that automaton)."""

    old_state: str | None
    new_state: str | None
    where: str
    inputs: str
    old: str | None
    new: str | None
    #: the same in source terms, as tuples of shown values (variable order of the report's
    #: ``names``): the state's valuation (() at the start), the next inputs, the two answers
    at_values: tuple[str, ...] = ()
    on_values: tuple[str, ...] = ()
    old_values: tuple[str, ...] | None = None
    new_values: tuple[str, ...] | None = None

    def __str__(self) -> str:
        at = self.where if self.where else "the start"
        labels = f" (old {self.old_state}, new {self.new_state})" if self.old_state is not None else ""
        if self.old is None:
            return f"at {at}{labels}: on {self.inputs} new answers {self.new}; old had no move"
        if self.new is None:
            return f"at {at}{labels}: on {self.inputs} old answered {self.old}; new has no move"
        return f"at {at}{labels}: on {self.inputs} new answers {self.new} (old: {self.old})"


@dataclass
class DiffReport:
    header: list[str] = field(default_factory=list)
    added: list[str] = field(default_factory=list)
    removed: list[str] = field(default_factory=list)
    changes: list[Change] = field(default_factory=list)
    comparable: bool = True
    #: variable names (inputs first) and the number of inputs, for reading the tuples below
    names: list[str] = field(default_factory=list)
    n_inputs: int = 0
    #: ``added``/``removed`` as tuples of shown values, in the same order
    added_values: list[tuple[str, ...]] = field(default_factory=list)
    removed_values: list[tuple[str, ...]] = field(default_factory=list)

    @property
    def same(self) -> bool:
        """No behavioural difference (headers may still differ)."""
        return self.comparable and not (self.added or self.removed or self.changes)

    def render(self, limit: int | None = 20) -> str:
        out = list(self.header)
        if not self.comparable:
            return "\n".join(out)

        def block(title: str, items: list) -> None:
            if not items:
                return
            out.append(f"{title} ({len(items)}):")
            shown = items if limit is None else items[:limit]
            out.extend(f"  {x}" for x in shown)
            if len(shown) < len(items):
                out.append(f"  ... {len(items) - len(shown)} more (--all shows them)")

        block("reachable valuations added", self.added)
        block("reachable valuations removed", self.removed)
        block("decisions changed", self.changes)
        if self.same:
            out.append("no behavioural difference")
        return "\n".join(out)


def _sig(a: Automaton) -> list[tuple]:
    return [(v.name, v.owner) for v in a.variables]


def _domain(a: Automaton) -> dict[str, tuple]:
    return {v.name: (v.kind, v.lo, v.hi, tuple(sorted(v.value_names.items()))) for v in a.variables}


def _sort_key(shown: tuple[str, ...]) -> tuple:
    return tuple((0, int(t), "") if t.lstrip("-").isdigit() else (1, 0, t) for t in shown)


def diff(old: Automaton, new: Automaton) -> DiffReport:
    """What changed in behaviour from ``old`` to ``new`` (module docstring). States are
    compared by their values in source terms (value names), so automata whose variables
    changed domain (an enumeration or a map grew) are still compared; automata with other
    variable names or owners are not comparable."""
    rep = DiffReport()
    rep.header.append(f"old: {len(old)} states, {old.n_transitions()} transitions; "
                      f"new: {len(new)} states, {new.n_transitions()} transitions")
    if old.slugsin_sha256 != new.slugsin_sha256:
        rep.header.append(f"compiled spec changed: {old.slugsin_sha256[:12]} -> {new.slugsin_sha256[:12]}")
    if _sig(old) != _sig(new):
        o, n = {s[0]: s for s in _sig(old)}, {s[0]: s for s in _sig(new)}
        gone = sorted(set(o) - set(n))
        came = sorted(set(n) - set(o))
        changed = sorted(k for k in set(o) & set(n) if o[k] != n[k])
        rep.header.append("variables differ; behaviours are not comparable"
                          + (f"; removed: {', '.join(gone)}" if gone else "")
                          + (f"; added: {', '.join(came)}" if came else "")
                          + (f"; owner or order changed: {', '.join(changed)}" if changed or not (gone or came) else ""))
        rep.comparable = False
        return rep
    od, nd = _domain(old), _domain(new)
    # A variable whose range is unchanged is compared by number (its value names may have
    # been renamed); one whose range changed, by value name (an enumeration or map grew).
    by_name = [od[v.name][:3] != nd[v.name][:3] for v in old.variables]
    renamed = [v.name for v, b in zip(old.variables, by_name) if not b and od[v.name] != nd[v.name]]
    regrown = [v.name for v, b in zip(old.variables, by_name) if b]
    if regrown:
        rep.header.append(f"domains changed: {', '.join(regrown)} (compared by value name)")
    if renamed:
        rep.header.append(f"value names changed: {', '.join(renamed)} (compared by number, shown with the new names)")
    k = old.n_inputs
    names = [v.name for v in old.variables]
    shown_n = [tuple(v.show(x) for v, x in zip(new.variables, vals)) for vals in new.values]
    shown_o = [tuple((ov.show(x) if b else nv.show(x)) for ov, nv, b, x in zip(old.variables, new.variables, by_name, vals))
               for vals in old.values]

    def text(shown: tuple[str, ...], lo: int = 0, hi: int | None = None, bar: bool = True) -> str:
        parts = [f"{n}={t}" for n, t in zip(names[lo:hi], shown)]
        if bar and lo == 0 and hi is None and k:
            parts.insert(k, "|")
        return " ".join(parts)

    ov, nv = set(shown_o), set(shown_n)
    rep.names, rep.n_inputs = names, k
    rep.added_values = sorted(nv - ov, key=_sort_key)
    rep.removed_values = sorted(ov - nv, key=_sort_key)
    rep.added = [text(v) for v in rep.added_values]
    rep.removed = [text(v) for v in rep.removed_values]

    def first_by_input(shown, states) -> dict:
        table: dict = {}
        for s in states:
            table.setdefault(shown[s][:k], s)
        return table

    seen_change: set = set()

    def note(o, n, where, x, old_s, new_s):
        key = (where, x)
        if key in seen_change:
            return
        seen_change.add(key)
        rep.changes.append(Change(
            None if o is None else old.label(o), None if n is None else new.label(n), where,
            text(x, 0, k) or "(no inputs)",
            None if old_s is None else (text(shown_o[old_s][k:], k) or "(no outputs)"),
            None if new_s is None else (text(shown_n[new_s][k:], k) or "(no outputs)"),
            () if o is None else shown_o[o], tuple(x),
            None if old_s is None else shown_o[old_s][k:], None if new_s is None else shown_n[new_s][k:]))

    start_o = first_by_input(shown_o, old.initial)
    start_n = first_by_input(shown_n, new.initial)
    queue: deque = deque()
    seen: set = set()
    for x in sorted(set(start_o) | set(start_n), key=_sort_key):
        so, sn = start_o.get(x), start_n.get(x)
        if so is None or sn is None or shown_o[so] != shown_n[sn]:
            note(None, None, "", x, so, sn)
            continue
        if (so, sn) not in seen:
            seen.add((so, sn))
            queue.append((so, sn))
    while queue:
        so, sn = queue.popleft()
        where = text(shown_o[so])
        to = first_by_input(shown_o, old.successors[so])
        tn = first_by_input(shown_n, new.successors[sn])
        for x in sorted(set(to) | set(tn), key=_sort_key):
            a, b = to.get(x), tn.get(x)
            if a is None or b is None or shown_o[a] != shown_n[b]:
                note(so, sn, where, x, a, b)
                continue
            if (a, b) not in seen:
                seen.add((a, b))
                queue.append((a, b))
    return rep
