"""The fewest keyframes the action game allows: a breadth-first search over the action game of
``specs/action.ltl`` built from the spec's own clauses, never from the automaton (the reference
of ``gaitkeeper plays`` and ``tests/sim_executor/test_plays.py``).

Nodes are explicit valuations of the system variables for fixed inputs.  Candidate moves are
generated from the spec's succ_a (one candidate per next action: the heading, stance, standing
and fine position it implies).  A candidate must satisfy every SYS_TRANS clause that does not
read the fine position, evaluated by the compiler's reference semantics
(``compiler.structured.evaluate``, memoised) and the spec's position rules (stay in the current
or the requested cell; on a stair flight the step height is the ground's level change and no
keyframe stands next to a riser), restated
here; the goal is the spec's SYS_LIVENESS clause at a state where keeping standing satisfies
every SYS_TRANS clause.  A system variable the spec keeps through the play (``end_foot``, the
foot the play ends on) is part of the node, free at the start unless the inputs fix it.  The shortest path found is then checked
transition by transition against *all* SYS_TRANS clauses (``witness_ok``), so a position rule
restated wrongly cannot make the search shorter unnoticed.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import lru_cache

from compiler.api import compile_spec
from compiler.structured import Scope, evaluate, parse_formula

NAMES = ("heading", "step_length", "heading_change", "stop", "standing", "stance", "step_height", "fx", "fy")
#: A system variable the spec keeps constant through a play (``end_foot' = end_foot``), chosen with
#: the first keyframe: the foot the play ends on.  Searched over both values unless given.
KEPT = ("end_foot",)
ACTION = ("heading_change", "step_length", "step_height", "stop")


class ActionGameBFS:
    def __init__(self, spec_path: str):
        s = compile_spec(spec_path).structured
        self.scope = Scope(s.inputs, s.outputs)
        self.vars = {v.name: v for v in list(s.inputs) + list(s.outputs)}
        parse = lambda c, sec: parse_formula(c.text, self.scope, sec)  # noqa: E731
        self.trans = [parse(c, "SYS_TRANS") for c in s.sys_trans]
        self.init = [parse(c, "SYS_INIT") for c in s.sys_init]
        self.goal = [parse(c, "SYS_LIVENESS") for c in s.sys_liveness]
        # clauses that do not read the fine position are memoised on the rest of the valuation
        probe = {n: 0 for n in self.vars} | {f"{n}'": 0 for n in self.vars}
        self.local, self.positional = [], []
        for t in self.trans:
            try:
                evaluate(t, {k: v for k, v in probe.items() if k.rstrip("'") not in ("fx", "fy")}, self.scope)
                self.local.append(t)
            except KeyError:
                self.positional.append(t)
        #: the spec's kept variables (KEPT) that it declares, searched or given per play
        self.kept = tuple(k for k in KEPT if k in self.vars)
        self.names = NAMES + self.kept
        self._memo: dict = {}
        # each local clause memoised on the (current, next) values of exactly the variables it reads
        positional = lambda t: any(r.rstrip("'") in ("fx", "fy") for r in _reads(t))  # noqa: E731
        self.local = sorted(self.trans, key=positional)  # position-free clauses first
        self.local_reads = [None if positional(t) else tuple(sorted(_reads(t))) for t in self.local]

    def raw(self, name: str, value) -> int:
        v = self.vars[name]
        if isinstance(value, bool):
            return int(value)
        if isinstance(value, str):
            return {n: k for k, n in v.value_names.items()}[value] if v.value_names else int(value)
        return int(value)

    def _domain(self, name: str) -> range:
        v = self.vars[name]
        return range(0, 2) if v.kind == "bool" else range(v.lo, v.hi + 1)

    def _holds(self, trees, values) -> bool:
        return all(evaluate(t, values, self.scope) for t in trees)

    def _succ_a(self, st: dict, act: dict) -> dict:
        """The next heading, stance, standing and position a next action implies (succ_a of the
        spec); the action itself is the candidate's (next) action."""
        n = dict(act)
        h = st["heading"]
        hc = self.vars["heading_change"].value_names[st["heading_change"]]
        n["heading"] = (h + {"left": 1, "none": 0, "right": -1}[hc]) % 16
        for k in self.kept:  # kept through the play (the spec's `x' = x`)
            n[k] = st[k]
        keep = st["stop"] and st["standing"]
        n["standing"] = st["stop"]
        n["stance"] = st["stance"] if keep else 1 - st["stance"]
        if keep:
            n["fx"], n["fy"] = st["fx"], st["fy"]
        else:
            dx, dy = _step(self.vars["step_length"].value_names[st["step_length"]], n["heading"])
            if st["stop"]:  # the stopping step: the CoM rests over the foot it steps onto
                sx, sy = _rest_shift(n["heading"], self.vars["stance"].value_names[st["stance"]])
                dx, dy = dx + sx, dy + sy
            n["fx"], n["fy"] = st["fx"] + dx, st["fy"] + dy
        return n

    def _allowed(self, ins: dict, st: dict, n: dict) -> bool:
        """The spec's position rules, restated: the next position lies in the current cell or
        the requested one; on a stair flight the step height is the ground's level change and
        no keyframe stands next to a riser."""
        x, y = n["fx"], n["fy"]
        request = self.vars["request"].value_names[ins["request"]]
        cell = (x // 26, y // 26)
        if not (0 <= x <= 77 and 0 <= y <= 77):
            return False
        if cell != (1, 1) and cell != {"east": (2, 1), "west": (0, 1), "north": (1, 2), "south": (1, 0)}[request]:
            return False
        names = self.vars["step_height"].value_names
        terrain = self.vars["terrain"].value_names[ins["terrain"]]
        if terrain == "flat":
            return names[st["step_height"]] == "flat"
        if _near_riser(terrain, request, x, y):
            return False
        rise = _level(terrain, request, x, y) - _level(terrain, request, st["fx"], st["fy"])
        return names[st["step_height"]] == {-2: "down2", -1: "down1", 0: "flat", 1: "up1", 2: "up2"}.get(rise)

    def search(self, inputs: dict, max_depth: int = 40) -> "Search":
        """The fewest keyframe actions from an initial state of ``inputs`` to the goal, with a
        shortest play (the states) and whether it satisfies every SYS_TRANS clause.  ``inputs``
        may also fix a kept system variable (``end_foot``: the plays that end on that foot)."""
        self._memo = {}
        fixed = {k: self.raw(k, v) for k, v in inputs.items() if k in self.names}
        ins = {k: self.raw(k, v) for k, v in inputs.items() if k not in self.names}
        kept = self.kept
        values = {k: (fixed[k],) if k in fixed else tuple(self._domain(k)) for k in kept}
        init_reads = {r.rstrip("'") for t in self.init for r in _reads(t)}
        read = [k for k in kept if k in init_reads]  # kept variables SYS_INIT constrains
        unread = [k for k in kept if k not in init_reads]
        primed_ins = {f"{k}'": v for k, v in ins.items()}
        starts = []
        off = ins.get("offset", 0)
        for combo in itertools.product((0, 4, 8, 12), *(self._domain(n) for n in ("step_length", "heading_change")),
                                       (0,), (1,), *(self._domain(n) for n in ("stance", "step_height"))):
            st = dict(zip(NAMES[:7], combo))
            for fx, fy in _entry_points(off):
                for more in itertools.product(*(values[k] for k in read)):
                    st2 = dict(st, fx=fx, fy=fy, **dict(zip(read, more)))
                    if self._holds(self.init, {**ins, **st2}):  # SYS_INIT decides; then every unread kept value
                        for rest in itertools.product(*(values[k] for k in unread)):
                            st3 = dict(st2, **dict(zip(unread, rest)))
                            starts.append(tuple(st3[n] for n in self.names))
        parent = {s: None for s in starts}
        frontier = list(dict.fromkeys(starts))
        actions = list(itertools.product(*(self._domain(n) for n in ACTION)))
        for depth in range(max_depth + 1):
            nxt = []
            for key in frontier:
                st = dict(zip(self.names, key))
                values = {**ins, **st, **primed_ins}
                stay = {**values, **{f"{k}'": v for k, v in st.items()}}  # keep standing there
                # the goal, where the play may stay (every SYS_TRANS clause holds on keeping
                # standing: e.g. `arrived -> stance = end_foot` is read there, not on the way in)
                if self._holds(self.goal, stay) and self._holds(self.trans, stay):
                    path = [key]
                    while parent[path[-1]] is not None:
                        path.append(parent[path[-1]])
                    path.reverse()
                    return Search(depth, tuple(path), self._witness_ok(ins, path))
                for combo in actions:
                    n = self._succ_a(st, dict(zip(ACTION, combo)))
                    nk = tuple(n[k] for k in self.names)
                    if nk in parent or not self._allowed(ins, st, n):
                        continue
                    both = None
                    ok = True
                    for i, reads in enumerate(self.local_reads):
                        if both is None:
                            both = {**values, **{f"{k}'": v for k, v in n.items()}}
                        if reads is None:  # reads the fine position: not worth memoising
                            got = bool(evaluate(self.local[i], both, self.scope))
                        else:
                            mk = (i, tuple(both[r] for r in reads))
                            got = self._memo.get(mk)
                            if got is None:
                                got = self._memo[mk] = bool(evaluate(self.local[i], both, self.scope))
                        if not got:
                            ok = False
                            break
                    if ok:
                        parent[nk] = key
                        nxt.append(nk)
            if not nxt:
                return Search(None, (), False)
            frontier = nxt
        return Search(None, (), False)

    def _witness_ok(self, ins: dict, path) -> bool:
        primed_ins = {f"{k}'": v for k, v in ins.items()}
        for a, b in zip(path, path[1:]):
            values = {**ins, **dict(zip(self.names, a)), **primed_ins, **{f"{k}'": v for k, v in zip(self.names, b)}}
            if not self._holds(self.trans, values):
                return False
        return bool(path) and self._holds(self.init, {**ins, **dict(zip(self.names, path[0]))})

    def shortest(self, inputs: dict, max_depth: int = 40) -> int | None:
        """:meth:`search`'s depth (None when no play arrives or its witness breaks a clause)."""
        found = self.search(inputs, max_depth)
        return found.depth if found.witness_ok else None


@dataclass(frozen=True)
class Search:
    """A search result: ``depth`` (keyframes; None: no play), ``path`` (valuations in the
    search's ``names`` order), ``witness_ok`` (every transition satisfies all SYS_TRANS clauses)."""

    depth: int | None
    path: tuple
    witness_ok: bool


def _reads(tree) -> set[str]:
    """The names (``x`` / ``x'``) of the variables a parsed formula reads."""
    out: set[str] = set()
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, tuple):
            if len(node) == 3 and node[0] == "i" and hasattr(node[1], "name"):
                out.add(node[1].name + ("'" if node[2] else ""))
                continue
            if len(node) == 3 and node[0] == "b" and isinstance(node[1], str):
                out.add(node[1] + ("'" if node[2] else ""))
                continue
            stack.extend(node)
        elif hasattr(node, "name") and hasattr(node, "kind"):
            out.add(node.name)
            out.add(node.name + "'")
    return out


#: u of the last fine position before each riser (the riser stands at u + 1/2), u being the fine
#: position along the move from the current cell's back edge (specs/action.ltl, "terrain").
_RISERS = {"here": (9, 16), "ahead": (35, 42)}


def _along(request: str, x: int, y: int) -> int:
    """u: fine position (x, y) along a move towards ``request`` from the current cell's back edge."""
    return {"east": x - 26, "west": 52 - x, "north": y - 26, "south": 52 - y}[request]


def _level(terrain: str, request: str, x: int, y: int) -> int:
    """Ground level (0.1 m above the flight's lower floor) at fine position (x, y) of a move
    towards ``request`` over ``terrain`` (specs/action.ltl, restated from the treads' geometry,
    not from its formulas): one level per riser behind the point, counted down from 2 on a
    descending flight, up from 0 on a rising one."""
    u = _along(request, x, y)
    passed = sum(u > r for r in _RISERS[terrain.split("_")[1]])
    return 2 - passed if terrain.startswith("down") else passed


def _near_riser(terrain: str, request: str, x: int, y: int) -> bool:
    """Whether fine position (x, y) is within one fine position of a riser of ``terrain``'s
    flight (a 0.10 m sole there would reach the other tread: specs/action.ltl forbids it)."""
    u = _along(request, x, y)
    return any(u in (r, r + 1) for r in _RISERS[terrain.split("_")[1]])


def _entry_points(offset: int):
    """The entry points the spec's SYS_INIT may pick for an entry offset (one per entry heading:
    ``offset`` fine cells left of the travel line through the centre (39, 39)); SYS_INIT decides."""
    return [(39, 39 + offset), (39, 39 - offset), (39 - offset, 39), (39 + offset, 39)]


def _rest_shift(h: int, stance: str) -> tuple[int, int]:
    """Where a stop while walking at heading ``h`` with ``stance`` leaves the CoM, in fine cells
    beside the line walked (specs/action.ltl): over the next foot, one cell to its side, i.e.
    left of the heading when the stance is right; (0, 0) off the cardinal headings (where the
    spec forbids such a stop)."""
    left = {0: (0, 1), 4: (-1, 0), 8: (0, -1), 12: (1, 0)}.get(h % 16, (0, 0))
    sign = 1 if stance == "right" else -1
    return sign * left[0], sign * left[1]


@lru_cache(maxsize=None)
def _step(length: str, h: int) -> tuple[int, int]:
    """(round(n cos), round(n sin)) of heading h * 22.5 deg for n = 2, 3, 4 fine cells, as the
    spec's table T gives it (ties as the spec rounds them)."""
    table = {"small": (2, 2, 1, 1, 0), "medium": (3, 3, 2, 1, 0), "large": (4, 4, 3, 2, 0)}[length]

    def dx(h):
        h %= 16
        if h <= 4:
            return table[h]
        if h <= 8:
            return -table[8 - h]
        if h <= 12:
            return -table[h - 8]
        return table[16 - h]

    return dx(h), dx(h - 4)
