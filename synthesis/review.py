"""Behavioural diffs in spec terms, for code review (``gaitkeeper diff``; docs/automata.md).

:func:`synthesis.diff.diff` finds what changed between two automata (valuations added or
removed, decisions changed, each once where it happens). This module says what that means
for the mission:

- **per robot cell** (navigation games: the variable whose values are the cells of a map of
  the spec) or **per situation** (games without one, e.g. the action game: the values of the
  inputs, which stay constant during a play): counts of changed decisions, added and removed
  valuations, then up to N examples. A decision belongs to the cell the robot is in when it
  is taken, i.e. the cell among the *next* inputs (the successor state's robot value, which
  the state's answer then acts on);
- **per belief value** (the variable of a ``belief`` declaration, Sec. IV-E of the paper);
- **per goal** (with both specs): for every system goal (``guarantee always eventually``,
  SYS_LIVENESS), the cells (or the number of reachable transitions) where the old and the new
  strategy reach it;
- **spec lines changed** (with both specs): a line diff of every source file of the two specs
  (imports included), each hunk classified by the clauses it touches (goal j, guarantee,
  assumption) and named next to the cells and goals it mentions.

Renderers: :func:`render_text` (terminal, ``git diff``), :func:`render_markdown` (a PR comment:
a short table, then the details in a ``<details>`` block) and :func:`to_json`.
"""

from __future__ import annotations

import difflib
import re
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from .canonical import reachable, with_bits
from .diff import Change, DiffReport
from .loading import LoadedSpec, from_slugsin_text, load_spec
from .model import Automaton, state_bits
from .slugsin_reader import evaluate, variables_of

_CELL_NAME = re.compile(r"^r\d+c\d+$")
_WORD = re.compile(r"[A-Za-z_][A-Za-z_0-9]*")


# --------------------------------------------------------------------------------------------
# The spec behind an automaton
# --------------------------------------------------------------------------------------------


@dataclass
class SpecContext:
    """A spec as the review needs it: ``loaded`` (compiled slugsin, variables, goal origins),
    ``sources`` (display path -> text, imports included), ``maps`` (name -> GridMap),
    ``beliefs`` (name -> (BeliefModel, BeliefEmission)), ``clauses`` (kind, origin) of every
    clause of a ``.ltl`` spec, kind ``"goal j"`` (1-based), ``"guarantee"``, ``"assumption"``,
    ``"env goal"``, ``"initial"``; ``path`` as shown."""

    path: str
    loaded: LoadedSpec
    sources: dict = field(default_factory=dict)
    maps: dict = field(default_factory=dict)
    beliefs: dict = field(default_factory=dict)
    clauses: list = field(default_factory=list)


def load_context(path: str | Path, display: str | None = None) -> SpecContext:
    """Compile the spec at ``path`` (shown as ``display``) once and keep what the review uses.
    Raises what :func:`synthesis.loading.load_spec` raises."""
    display = display or str(path)
    if str(path).endswith((".slugsin",)):
        return SpecContext(display, load_spec(path))
    from compiler.api import compile_spec

    compiled = compile_spec(str(path), display)
    name = compiled.symbols.get("spec") or getattr(compiled.structured, "name", None) or Path(path).stem
    loaded = from_slugsin_text(compiled.slugsin_text, display, name, compiled.symbols)
    st = compiled.structured
    goals = list(getattr(st, "sys_liveness", []) or [])
    if len(goals) == len(loaded.slugsin.sys_liveness):
        loaded.sys_goal_origins = tuple(f"{c.origin[0]}:{c.origin[1]}:{c.origin[2]}" if c.origin else None
                                        for c in goals)
    clauses = []
    for kind, items in (("initial", list(st.env_init) + list(st.sys_init)), ("assumption", st.env_trans),
                        ("guarantee", st.sys_trans), ("env goal", st.env_liveness)):
        clauses.extend((kind, c.origin) for c in items if c.origin)
    clauses.extend((f"goal {j + 1}", c.origin) for j, c in enumerate(goals) if c.origin)
    return SpecContext(display, loaded, dict(compiled.sources), dict(compiled.maps), dict(compiled.beliefs), clauses)


def context_matches(ctx: SpecContext | None, aut: Automaton) -> bool:
    """Whether ``ctx`` compiles to the spec ``aut`` was synthesized from (its slugsin-sha256)."""
    return ctx is not None and aut.slugsin_sha256 == ctx.loaded.sha256


# --------------------------------------------------------------------------------------------
# Which variable is the robot's cell, which the belief
# --------------------------------------------------------------------------------------------


def cell_variable(aut: Automaton, ctx: SpecContext | None = None) -> tuple[str | None, object]:
    """``(name, grid)``: the variable holding the robot's cell and its map (a GridMap, or
    None when only guessed from value names), or ``(None, None)``. With a spec: the robot
    of a belief declaration, else the first variable whose every value names a cell of one
    of the spec's maps. Without one: the first variable whose named values are mostly
    ``r<row>c<col>``."""
    if ctx is not None:
        for _, emission in ctx.beliefs.values():
            grid = getattr(emission.model, "grid", None)
            if emission.robot in {v.name for v in aut.variables}:
                if grid is None:
                    grid = _grid_of(aut, emission.robot, ctx)
                return emission.robot, grid
        for v in aut.variables:
            grid = _grid_of(aut, v.name, ctx)
            if grid is not None:
                return v.name, grid
        return None, None
    for v in aut.variables:
        names = list(v.value_names.values())
        if names and sum(bool(_CELL_NAME.match(n)) for n in names) * 2 >= len(names) and v.size == len(names):
            return v.name, None
    return None, None


def _grid_of(aut: Automaton, name: str, ctx: SpecContext):
    v = next(x for x in aut.variables if x.name == name)
    names = [v.value_names.get(i) for i in range(v.lo, v.hi + 1)]
    if not names or None in names:
        return None
    for grid in ctx.maps.values():
        if all(grid.lookup(n) is not None for n in names):
            return grid
    return None


def belief_variable(aut: Automaton, ctx: SpecContext | None = None) -> str | None:
    """The variable of the spec's belief declaration (with a spec), else one with values
    named ``hidden_...`` (the belief abstraction's names for 'out of sight'), or None."""
    names = {v.name for v in aut.variables}
    if ctx is not None:
        for _, emission in ctx.beliefs.values():
            if emission.belief in names:
                return emission.belief
        return None
    for v in aut.variables:
        if any(n.startswith("hidden_") for n in v.value_names.values()):
            return v.name
    return None


# --------------------------------------------------------------------------------------------
# Spec lines and goals
# --------------------------------------------------------------------------------------------


@dataclass
class Hunk:
    """One changed run of lines of one source file: ``path``, the old and new 1-based line
    ranges ``[start, end)`` and their text, and what it touches (``kinds``: clause kinds such
    as ``goal 2`` or ``guarantee``; empty for maps, defines, declarations, comments)."""

    path: str
    old_start: int
    old_end: int
    new_start: int
    new_end: int
    old_lines: list[str]
    new_lines: list[str]
    kinds: list[str] = field(default_factory=list)

    @property
    def where(self) -> str:
        """``path:line`` of the hunk in the new file (the old one when only lines were removed)."""
        line = self.new_start if self.new_lines else self.old_start
        return f"{self.path}:{line}"

    def words(self) -> set[str]:
        return {w for line in self.old_lines + self.new_lines for w in _WORD.findall(line.split("#", 1)[0])}

    def as_dict(self) -> dict:
        return {"where": self.where, "kinds": self.kinds, "old": self.old_lines, "new": self.new_lines}


def _is_comment_or_blank(line: str) -> bool:
    s = line.strip()
    return not s or s.startswith("#")


def spec_hunks(old: SpecContext, new: SpecContext) -> list[Hunk]:
    """The changed lines between the sources of ``old`` and ``new`` (files matched by shown
    path under the spec's folder; the root spec to the root spec even when renamed), comment-only
    and blank-only changes left out and comment or blank lines trimmed from the ends of each
    hunk, in path and line order."""
    def keyed(ctx: SpecContext) -> dict:
        root = Path(ctx.path).parent
        out = {}
        for p, text in ctx.sources.items():
            key = "<root>" if p == ctx.path else _relative(Path(p), root)
            out[key] = (p, text)
        return out

    ko, kn = keyed(old), keyed(new)
    pairs = {}
    for key in sorted(set(ko) | set(kn)):
        shown = (kn.get(key) or ko.get(key))[0]
        pairs[shown] = ((ko.get(key) or ("", ""))[1], (kn.get(key) or ("", ""))[1], (ko.get(key) or ("", ""))[0])
    out: list[Hunk] = []
    for path in sorted(pairs):
        a, b = pairs[path][0].splitlines(), pairs[path][1].splitlines()
        sm = difflib.SequenceMatcher(a=a, b=b, autojunk=False)
        for tag, i1, i2, j1, j2 in sm.get_opcodes():
            if tag == "equal":
                continue
            if all(_is_comment_or_blank(x) for x in a[i1:i2] + b[j1:j2]):
                continue
            # point at the first and last lines that say something (not a comment or blank)
            while i1 < i2 and _is_comment_or_blank(a[i1]):
                i1 += 1
            while i2 > i1 and _is_comment_or_blank(a[i2 - 1]):
                i2 -= 1
            while j1 < j2 and _is_comment_or_blank(b[j1]):
                j1 += 1
            while j2 > j1 and _is_comment_or_blank(b[j2 - 1]):
                j2 -= 1
            h = Hunk(path, i1 + 1, i2 + 1, j1 + 1, j2 + 1, a[i1:i2], b[j1:j2])
            kinds = set()
            for ctx, lo, hi, file in ((old, i1 + 1, i2 + 1, pairs[path][2]), (new, j1 + 1, j2 + 1, path)):
                for kind, origin in ctx.clauses:
                    if origin[0] == file and lo <= origin[1] < max(hi, lo + 1):
                        kinds.add(kind)
            h.kinds = sorted(kinds, key=lambda k: (not k.startswith("goal"), k))
            out.append(h)
    return out


def _relative(p: Path, root: Path) -> str:
    try:
        return str(p.relative_to(root))
    except ValueError:
        return str(p)


def _goal_lines(ctx: SpecContext) -> list[tuple[str, str]]:
    """Per system goal: (``path:line:col``, the source line) or (``SYS_LIVENESS line j``, '')."""
    out = []
    for j in range(len(ctx.loaded.slugsin.sys_liveness)):
        origin = ctx.loaded.sys_goal_origins[j] if j < len(ctx.loaded.sys_goal_origins) else None
        text = ""
        if origin:
            path, line, _ = origin.rsplit(":", 2)
            lines = ctx.sources.get(path, "").splitlines()
            if 0 < int(line) <= len(lines):
                text = lines[int(line) - 1].strip()
        out.append((origin or f"SYS_LIVENESS line {j + 1}", text))
    return out


def goal_reach(aut: Automaton, ctx: SpecContext, cell_var: str | None) -> list[Counter]:
    """Per system goal of ``ctx``: where ``aut`` reaches it, as a Counter of the robot's cell
    over every reachable transition satisfying the goal (goals may use primed variables, so
    they are read on transitions): the cell of the state the transition leaves, or of the one
    it enters when the goal mentions primed bits; ``"transitions"`` without a cell variable."""
    a = with_bits(aut, ctx.loaded.variables)
    goals = ctx.loaded.slugsin.sys_liveness
    idx = [v.name for v in a.variables].index(cell_var) if cell_var else None
    out = [Counter() for _ in goals]
    bits = {}

    def b(s, primed):
        key = (s, primed)
        if key not in bits:
            bits[key] = state_bits(a.variables, a.values[s], prime=primed)
        return bits[key]

    primed = [any(x.endswith("'") for x in variables_of(g)) for g in goals]
    for s in reachable(a):
        for t in a.successors[s]:
            env = {**b(s, False), **b(t, True)}
            for j, g in enumerate(goals):
                if evaluate(g, env):
                    at = t if primed[j] else s
                    out[j][a.variables[idx].show(a.values[at][idx]) if idx is not None else "transitions"] += 1
    return out


# --------------------------------------------------------------------------------------------
# The grouped report
# --------------------------------------------------------------------------------------------


@dataclass
class Group:
    """The changes of one cell (or situation): ``key`` and the items of each kind."""

    key: str
    decisions: list[Change] = field(default_factory=list)
    added: list[str] = field(default_factory=list)
    removed: list[str] = field(default_factory=list)
    hunks: list[str] = field(default_factory=list)  # Hunk.where of the spec lines naming it

    @property
    def total(self) -> int:
        return len(self.decisions) + len(self.added) + len(self.removed)


@dataclass
class GoalChange:
    """One system goal: its number (1-based), source location and line, and where the old
    and new automata reach it (Counters; None when that side's spec is unknown)."""

    number: int
    origin: str
    text: str
    old: Counter | None
    new: Counter | None
    hunks: list[str] = field(default_factory=list)

    @property
    def changed(self) -> bool:
        return self.old is None or self.new is None or set(self.old) != set(self.new) or bool(self.hunks)


@dataclass
class Review:
    """A diff in spec terms (module docstring). ``by`` is ``"cell"`` (``group_var`` names the
    cell variable) or ``"situation"``; ``groups`` are sorted by the number of changes (most
    first), then by key; ``beliefs`` counts changed decisions per belief value."""

    report: DiffReport
    by: str
    group_var: str | None
    groups: list[Group]
    belief_var: str | None = None
    beliefs: Counter = field(default_factory=Counter)
    goals: list[GoalChange] = field(default_factory=list)
    hunks: list[Hunk] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    title: str = ""

    @property
    def same(self) -> bool:
        return self.report.same


def review(old: Automaton, new: Automaton, report: DiffReport, old_ctx: SpecContext | None = None,
           new_ctx: SpecContext | None = None, title: str = "") -> Review:
    """Group ``report`` (the diff of ``old`` and ``new``) in spec terms. ``old_ctx``/
    ``new_ctx`` are the specs the automata came from; one that does not compile to its
    automaton's slugsin-sha256 is not used (a note says so)."""
    notes = []
    for side, ctx, aut in (("old", old_ctx, old), ("new", new_ctx, new)):
        if ctx is not None and not context_matches(ctx, aut):
            notes.append(f"the {side} spec {ctx.path} does not compile to the {side} automaton's spec "
                         f"(slugsin-sha256 {ctx.loaded.sha256[:12]}, automaton {aut.slugsin_sha256[:12]}); "
                         "not used")
    old_ctx = old_ctx if context_matches(old_ctx, old) else None
    new_ctx = new_ctx if context_matches(new_ctx, new) else None
    ctx = new_ctx or old_ctx
    cell_var, _ = cell_variable(new, ctx)
    belief_var = belief_variable(new, ctx)
    rv = Review(report, "cell" if cell_var else "situation", cell_var, [], belief_var, notes=notes, title=title)
    if not report.comparable:
        return rv
    names = report.names
    k = report.n_inputs
    ci = names.index(cell_var) if cell_var else None
    bi = names.index(belief_var) if belief_var else None

    def situation(values: tuple) -> str:
        return " ".join(f"{n}={x}" for n, x in zip(names[:k], values[:k])) or "(no inputs)"

    groups: dict[str, Group] = {}

    def group(values: tuple) -> Group:
        key = values[ci] if ci is not None else situation(values)
        return groups.setdefault(key, Group(key))

    def decision_values(c: Change) -> tuple:
        """A valuation whose cell is where the decision is taken: the next inputs when the
        cell is an input (the environment moved the robot there), else the state's own
        values (the system moves itself from there), or its answer at the start."""
        if ci is None or ci < k:
            return c.on_values
        if c.at_values:
            return c.at_values
        return c.on_values + (c.new_values if c.new_values is not None else c.old_values)

    for c in report.changes:
        group(decision_values(c)).decisions.append(c)
        if bi is not None and bi < k:
            rv.beliefs[c.on_values[bi]] += 1
    for text, values in zip(report.added, report.added_values):
        group(values).added.append(text)
    for text, values in zip(report.removed, report.removed_values):
        group(values).removed.append(text)
    rv.groups = sorted(groups.values(), key=lambda g: (-g.total, g.key))

    if old_ctx is not None and new_ctx is not None:
        rv.hunks = spec_hunks(old_ctx, new_ctx)
        by_name = {g.key: g for g in rv.groups}
        for h in rv.hunks:
            for w in sorted(h.words()):
                if w in by_name:
                    by_name[w].hunks.append(h.where)
    if ctx is not None:
        old_reach = goal_reach(old, old_ctx, cell_var) if old_ctx is not None else None
        new_reach = goal_reach(new, new_ctx, cell_var) if new_ctx is not None else None
        old_lines = _goal_lines(old_ctx) if old_ctx is not None else []
        new_lines = _goal_lines(new_ctx) if new_ctx is not None else []
        n = max(len(old_lines), len(new_lines))
        for j in range(n):
            origin, text = (new_lines[j] if j < len(new_lines) else old_lines[j])
            g = GoalChange(j + 1, origin, text,
                           old_reach[j] if old_reach is not None and j < len(old_reach) else None,
                           new_reach[j] if new_reach is not None and j < len(new_reach) else None)
            goal_words = set(_WORD.findall(text.split("#", 1)[0]))
            for h in rv.hunks:
                if f"goal {j + 1}" in h.kinds or (goal_words - _KEYWORDS) & h.words():
                    g.hunks.append(h.where)
            rv.goals.append(g)
    elif old_ctx is None and new_ctx is None:
        rv.notes.append("goals and spec lines: give the specs (--specs OLD NEW) to see them")
    return rv


_KEYWORDS = {"guarantee", "assume", "always", "eventually", "initially", "robot", "true", "false"}


# --------------------------------------------------------------------------------------------
# Rendering
# --------------------------------------------------------------------------------------------


def _where_text(counter: Counter | None, limit: int = 6) -> str:
    if counter is None:
        return "?"
    if not counter:
        return "never"
    keys = sorted(counter, key=lambda x: (-counter[x], x))
    shown = ", ".join(keys[:limit])
    return shown + (f" and {len(keys) - limit} more" if len(keys) > limit else "")


def _decision_text(c: Change, k: int, names: list[str]) -> str:
    on = " ".join(f"{n}={x}" for n, x in zip(names[:k], c.on_values)) or "(no inputs)"

    def out(vals):
        return " ".join(f"{n}={x}" for n, x in zip(names[k:], vals)) or "(no outputs)"

    if c.old_values is None:
        return f"on {on}: {out(c.new_values)} (old had no move)"
    if c.new_values is None:
        return f"on {on}: no move (old: {out(c.old_values)})"
    return f"on {on}: {out(c.new_values)} (old: {out(c.old_values)})"


def _counted(texts: list[str]) -> list[str]:
    """``texts`` without repeats, in first-seen order; a repeated one says how often (the same
    decision changed at several states of one cell, e.g. copies with different memory)."""
    n = Counter(texts)
    return [t if n[t] == 1 else f"{t} (at {n[t]} states)" for t in dict.fromkeys(texts)]


def summary_line(rv: Review) -> str:
    rep = rv.report
    if not rep.comparable:
        return "not comparable"
    if rep.same:
        return "no behavioural difference"
    what = "cells" if rv.by == "cell" else "situations"
    return (f"{len(rep.changes)} decisions changed, {len(rep.added)} valuations added, "
            f"{len(rep.removed)} removed, at {len(rv.groups)} {what}")


def _goal_status(g: GoalChange) -> str:
    if g.old is None:
        return f"new goal; reached at {_where_text(g.new)}"
    if g.new is None:
        return f"goal removed; was reached at {_where_text(g.old)}"
    if set(g.old) == set(g.new):
        return f"reached at {_where_text(g.new)} (unchanged)"
    gone = sorted(set(g.old) - set(g.new))
    came = sorted(set(g.new) - set(g.old))
    parts = []
    if came:
        parts.append("now also at " + ", ".join(came) if set(g.old) & set(g.new) else "now at " + ", ".join(came))
    if gone:
        parts.append("no longer at " + ", ".join(gone))
    return "; ".join(parts)


def render_text(rv: Review, examples: int | None = 3, groups: int | None = 30) -> str:
    """The review as plain text (terminal, ``git diff``): header, spec lines changed, goals,
    the table per cell or situation with up to ``examples`` examples each (None: all), the
    counts per belief value."""
    rep = rv.report
    out = [rv.title] if rv.title else []
    out.extend(rep.header)
    out.extend(f"note: {n}" for n in rv.notes)
    if not rep.comparable:
        return "\n".join(out)
    out.append(summary_line(rv))
    if rv.hunks:
        out.append(f"spec lines changed ({len(rv.hunks)}):")
        for h in rv.hunks:
            tag = f" [{', '.join(h.kinds)}]" if h.kinds else ""
            out.append(f"  {h.where}{tag}")
            out.extend(f"    - {x.strip()}" for x in h.old_lines)
            out.extend(f"    + {x.strip()}" for x in h.new_lines)
    if rv.goals:
        out.append("goals (guarantee always eventually):")
        for g in rv.goals:
            lines = f"  [spec lines {', '.join(g.hunks)}]" if g.hunks else ""
            out.append(f"  goal {g.number} {g.origin} `{g.text}`: {_goal_status(g)}{lines}")
    if rv.groups:
        label = f"per robot cell ({rv.group_var})" if rv.by == "cell" else "per situation (the inputs)"
        out.append(f"{label}: decisions changed / valuations added / removed")
        width = max(len(g.key) for g in rv.groups)
        shown = rv.groups if groups is None else rv.groups[:groups]
        for g in shown:
            lines = f"  spec lines {', '.join(g.hunks)}" if g.hunks else ""
            out.append(f"  {g.key.ljust(width)}  {len(g.decisions):3d} / {len(g.added):3d} / {len(g.removed):3d}{lines}")
            items = _counted([_decision_text(c, rep.n_inputs, rep.names) for c in g.decisions]) \
                + [f"added {x}" for x in g.added] + [f"removed {x}" for x in g.removed]
            lim = items if examples is None else items[:examples]
            out.extend(f"      {x}" for x in lim)
            if len(lim) < len(items):
                out.append(f"      ... {len(items) - len(lim)} more (--all shows them)")
        if len(shown) < len(rv.groups):
            out.append(f"  ... {len(rv.groups) - len(shown)} more (--all shows them)")
    if rv.beliefs:
        keys = sorted(rv.beliefs, key=lambda x: (-rv.beliefs[x], x))
        out.append(f"decisions changed per belief value ({rv.belief_var}): "
                   + ", ".join(f"{x} {rv.beliefs[x]}" for x in keys))
    return "\n".join(out)


def _md(text: str) -> str:
    return text.replace("|", "\\|")


def render_markdown(rv: Review, examples: int | None = 3, rows: int = 10) -> str:
    """The review as a pull-request comment: a title and summary, a short table (the
    ``rows`` cells or situations with most changes, changed goals, spec lines), then
    everything of :func:`render_text` in a collapsible ``<details>`` block."""
    rep = rv.report
    out = [f"### {_md(rv.title or 'Behavioural diff')}", ""]
    if not rep.comparable:
        out.append("Not comparable: " + "; ".join(_md(h) for h in rep.header))
        return "\n".join(out) + "\n"
    out.append(f"**{summary_line(rv)}**" + (f" ({_md(rep.header[0])})" if rep.header else ""))
    out.append("")
    if rv.groups:
        what = f"cell (`{rv.group_var}`)" if rv.by == "cell" else "situation"
        out.append(f"| {what} | decisions changed | valuations added | removed | spec lines |")
        out.append("| --- | ---: | ---: | ---: | --- |")
        for g in rv.groups[:rows]:
            out.append(f"| `{_md(g.key)}` | {len(g.decisions)} | {len(g.added)} | {len(g.removed)} | "
                       f"{', '.join(f'`{h}`' for h in g.hunks)} |")
        if len(rv.groups) > rows:
            rest = rv.groups[rows:]
            out.append(f"| {len(rest)} more | {sum(len(g.decisions) for g in rest)} | "
                       f"{sum(len(g.added) for g in rest)} | {sum(len(g.removed) for g in rest)} | |")
        out.append("")
    changed_goals = [g for g in rv.goals if g.changed]
    if changed_goals:
        for g in changed_goals:
            out.append(f"- goal {g.number} `{_md(g.text)}` (`{g.origin}`): {_md(_goal_status(g))}")
        out.append("")
    if rv.hunks:
        out.append("Spec lines changed: " + ", ".join(
            f"`{h.where}`" + (f" ({', '.join(h.kinds)})" if h.kinds else "") for h in rv.hunks))
        out.append("")
    out.append("<details><summary>Details</summary>")
    out.append("")
    out.append("```")
    out.append(render_text(Review(**{**rv.__dict__, "title": ""}), examples=examples, groups=None))
    out.append("```")
    out.append("")
    out.append("</details>")
    return "\n".join(out) + "\n"


def to_json(rv: Review, examples: int | None = None) -> dict:
    """The review as a JSON-ready dict (keys: ``title``, ``header``, ``notes``, ``comparable``,
    ``same``, ``summary``, ``by``, ``group_variable``, ``groups`` (key, counts, examples, spec
    lines), ``beliefs``, ``goals``, ``spec_lines``)."""
    rep = rv.report

    def cut(items):
        return items if examples is None else items[:examples]

    return {
        "title": rv.title, "header": rep.header, "notes": rv.notes, "comparable": rep.comparable,
        "same": rep.same, "summary": summary_line(rv), "by": rv.by, "group_variable": rv.group_var,
        "counts": {"decisions": len(rep.changes), "added": len(rep.added), "removed": len(rep.removed)},
        "groups": [{"key": g.key, "decisions": len(g.decisions), "added": len(g.added),
                    "removed": len(g.removed), "spec_lines": g.hunks,
                    "examples": cut(_counted([_decision_text(c, rep.n_inputs, rep.names) for c in g.decisions])),
                    "added_examples": cut(g.added), "removed_examples": cut(g.removed)} for g in rv.groups],
        "belief_variable": rv.belief_var,
        "beliefs": {x: rv.beliefs[x] for x in sorted(rv.beliefs)},
        "goals": [{"number": g.number, "origin": g.origin, "text": g.text, "changed": g.changed,
                   "old": None if g.old is None else dict(sorted(g.old.items())),
                   "new": None if g.new is None else dict(sorted(g.new.items())),
                   "spec_lines": g.hunks, "status": _goal_status(g)} for g in rv.goals],
        "spec_lines": [h.as_dict() for h in rv.hunks],
    }
