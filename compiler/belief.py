"""The belief abstraction of a partly hidden dynamic obstacle (paper Sec. IV-E; docs/belief.md).

After Bharadwaj, Dimitrova and Topcu, "Synthesis of surveillance strategies via belief
abstraction" (CDC 2018), as used by the paper for its navigation planner.

Mathematics
-----------
Given a :class:`~compiler.maps.GridMap`, let

* ``L_o``  the cells the obstacle may occupy (default: every free cell),
* ``P_e = (R_1, ..., R_k)`` a partition of ``L_o`` into named regions,
* ``V(r) = {c in L_o : visible(r, c, range)}`` the cells seen from robot cell ``r``
  (line of sight of :meth:`GridMap.visible`; ``r`` always sees itself),
* ``M(o)`` the cells the obstacle can be in one step after being at ``o``: ``o`` itself and its
  free edge neighbours in ``L_o`` (assumption (b) of Sec. IV-A: at most one coarse cell per
  step; staying is allowed, which only adds behaviours).

A belief is an element of ``B_o = L_o + P(P_e)`` (a disjoint union): either a concrete cell
``c`` (the obstacle is seen at ``c``) or a non-empty set ``S`` of regions (the obstacle is not
seen and lies in one of those regions).  Its *possible cells* when the robot is at ``r`` are::

    poss(c, r) = {c}
    poss(S, r) = (U_{R in S} R) \\ V(r)           -- hidden, so not in what the robot sees

The successor function ``succ_b`` takes the belief ``b``, the robot's current cell ``r`` and
its next cell ``r'`` (the robot's move is decided before the obstacle's, see below)::

    N(b, r, r') = U_{o in poss(b, r)} M(o)   minus {r} when r' = r      (assumption (a))
    succ_b(b, r, r') = { c : c in N n V(r') }                         -- seen at c
                     U { {R in P_e : R meets N \\ V(r')} }  if N \\ V(r') is not empty

so every next belief is either a visible cell the obstacle can reach, or the set of regions that
meet the reachable cells the robot will not see.  Assumption (a) of Sec. IV-A (the obstacle does
not walk into a robot that stands still) is the ``minus {r}``.

The *no-belief variant* (``track=False``) forgets where a hidden obstacle was: ``P_e`` is
replaced by the single region ``L_o`` (one hidden value, "anywhere not visible"), which is the
planner of Sec. V-A that "believes the obstacle could be in any non-visible cell".

Predicates (for guarantees, over the current belief and robot cell):

* ``may_be_at(c)``:  ``c in poss(b, r)``;
* ``may_reach(c)``:  ``c in N(b, r, r'')`` for some move ``r'' != r`` -- the obstacle may be at
  ``c`` after the next step.  Collision rule used by the bundled specs: the robot may move to
  ``c`` only if ``not may_reach(c)``; standing still is safe by assumption (a);
* ``closest(b, r) = min_{c in poss(b, r)} steps(c, r)``, the pink circle of Fig. 7, where
  ``steps(c, r)`` is the number of obstacle moves from ``c`` to ``r`` through cells of ``L_o``
  (the last move may enter ``r``), i.e. the obstacle's shortest path around the walls, not the
  Manhattan distance through them; ``closest_within(d)`` is ``closest(b, r) <= d``.

Only beliefs reachable from the initial state get encodings: starting from the robot's initial
cell ``r0`` and the obstacle's known initial cell ``o0`` (Sec. IV-E: "the initial location of
the obstacle known a priori"), we explore ``(b, r)`` pairs under every robot move
``r' in {r} U free neighbours(r)`` (only collision-free moves, ``r' = r or r' not in N``, unless
``safe_moves_only=False``) and every ``b' in succ_b(b, r, r')``.  The belief variable ranges over
the beliefs met, concrete cells first (row-major), then region sets (by size, then region
order), and the emitted transition clauses cover exactly the reachable ``(b, r, r')`` triples.
Outside them the environment is unconstrained, which is sound (it only adds behaviours), and
unreachable while the system keeps the collision rule.

Emitting clauses: :func:`emit_belief`
-------------------------------------
``emit_belief(model, belief="obstacle", robot="robot", cell_value=None) -> BeliefEmission``

* ``model``: a :class:`BeliefModel` (map, range, regions, initial cells, ``track``);
* ``belief``: the name of the belief variable (an environment input, declared by the caller
  from ``emission.variable``); ``robot``: the name of the robot's cell variable, an
  environment input whose next value ``robot'`` is the cell the robot moves to (set by the
  navigation action of the previous step);
* ``cell_value``: maps a cell to the integer value of that cell in the robot variable (default
  ``GridMap.index``, i.e. ``row * cols + col``).

The returned :class:`BeliefEmission` holds ``variable`` (a
:class:`~compiler.structured.Variable`, int ``0..n-1`` with value names: cell names for concrete
beliefs, ``hidden_<regions>`` for region sets, ``hidden`` in the no-belief variant),
``env_init`` and ``env_trans`` (lists of structuredslugs formula text), and the predicate
methods ``may_be_at``, ``may_reach``, ``closest_within``, ``seen`` that return formula text over
the same names (``primed=True`` gives the formula over the next values).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable, Iterable, Mapping, Union

from compiler.diagnostics import Diagnostic, SpecError
from compiler.maps import Cell, GridMap
from compiler.structured import Variable

#: A belief: a concrete cell, or a frozenset of region names (hidden in those regions).
Belief = Union[Cell, frozenset]


@dataclass(frozen=True)
class BeliefModel:
    """What a belief declaration says (Sec. IV-E).

    ``grid``: the map; ``range``: the robot's visible range in cells; ``robot_start`` and
    ``obstacle_start``: initial cells; ``regions``: the partition P_e as ordered
    (name, cells) pairs (default: ``grid.regions``); ``obstacle_cells``: L_o (default: every
    free cell of the map, except when the regions do not cover them, see :meth:`check`);
    ``robot_cells``: where the robot may be (default: every free cell); ``track``: False for the
    no-belief variant; ``safe_moves_only``: explore only collision-free robot moves.
    ``where``: (path, line, col) of the declaration, for diagnostics.
    """

    grid: GridMap
    range: float
    robot_start: Cell
    obstacle_start: Cell
    regions: tuple[tuple[str, frozenset[Cell]], ...] | None = None
    obstacle_cells: frozenset[Cell] | None = None
    robot_cells: frozenset[Cell] | None = None
    track: bool = True
    safe_moves_only: bool = True
    where: tuple[str, int, int] = ("<belief>", 1, 1)

    # ------------------------------------------------------------------ sets of the model
    @cached_property
    def partition(self) -> tuple[tuple[str, frozenset[Cell]], ...]:
        """P_e as given (or the map's regions), or the single region "all" when not tracking."""
        regions = self.regions if self.regions is not None else tuple(self.grid.regions.items())
        if not self.track:
            return (("all", frozenset(self.cells_o)),)
        return tuple((name, frozenset(cells)) for name, cells in regions)

    @cached_property
    def cells_o(self) -> frozenset[Cell]:
        """L_o."""
        if self.obstacle_cells is not None:
            return frozenset(self.obstacle_cells)
        return frozenset(self.grid.free_cells)

    @cached_property
    def cells_r(self) -> frozenset[Cell]:
        if self.robot_cells is not None:
            return frozenset(self.robot_cells)
        return frozenset(self.grid.free_cells)

    def check(self) -> None:
        """Raise SpecError (at ``where``) unless P_e partitions L_o and the start cells are valid."""
        path, line, col = self.where
        problems = []

        def bad(msg: str) -> None:
            problems.append(Diagnostic(path, line, col, msg))

        regions = self.regions if self.regions is not None else tuple(self.grid.regions.items())
        if self.track and not regions:
            bad("belief needs a partition of the map into regions")
        seen: dict[Cell, str] = {}
        for name, cells in regions if self.track else ():
            if not cells:
                bad(f"region {name!r} is empty")
            for c in sorted(cells):
                if c not in self.cells_o:
                    bad(f"region {name!r} holds {self.grid.value_name(c)}, where the obstacle cannot be")
                elif c in seen:
                    bad(f"cell {self.grid.value_name(c)} is in both regions {seen[c]!r} and {name!r}")
                else:
                    seen[c] = name
        if self.track:
            missing = sorted(self.cells_o - set(seen))
            if missing:
                shown = ", ".join(self.grid.value_name(c) for c in missing[:6])
                bad(f"the regions do not cover {len(missing)} obstacle cell(s): {shown}{', ...' if len(missing) > 6 else ''}")
        if self.robot_start not in self.cells_r:
            bad(f"robot start {self.grid.value_name(self.robot_start)} is not a free robot cell")
        if self.obstacle_start not in self.cells_o:
            bad(f"obstacle start {self.grid.value_name(self.obstacle_start)} is not an obstacle cell")
        if self.robot_start == self.obstacle_start:
            bad("the robot and the obstacle start in the same cell")
        if not self.range >= 0:
            bad(f"visible range must be non-negative, got {self.range}")
        if problems:
            raise SpecError(problems)

    # ------------------------------------------------------------------ geometry
    @cached_property
    def _vis(self) -> dict[Cell, frozenset[Cell]]:
        cells = sorted(self.cells_o)
        return {r: frozenset(c for c in cells if self.grid.visible(r, c, self.range)) for r in sorted(self.cells_r)}

    def seen_from(self, r: Cell) -> frozenset[Cell]:
        """V(r): the obstacle cells visible from robot cell ``r``."""
        return self._vis[r]

    @cached_property
    def _moves(self) -> dict[Cell, frozenset[Cell]]:
        """M(o) for every obstacle cell, computed once (the emission asks for it ~10^5 times)."""
        cells_o = self.cells_o
        return {o: frozenset((o,) + tuple(n for n in self.grid.neighbours(o) if n in cells_o))
                for o in cells_o}

    def moves(self, o: Cell) -> frozenset[Cell]:
        """M(o): ``o`` and its free edge neighbours in L_o."""
        found = self._moves.get(o)
        if found is None:  # not an obstacle cell: computed the same way, not kept
            found = frozenset((o,) + tuple(n for n in self.grid.neighbours(o) if n in self.cells_o))
        return found

    def robot_moves(self, r: Cell) -> tuple[Cell, ...]:
        """The robot's possible next cells from ``r``: stay, or an edge neighbour in robot_cells."""
        return (r,) + tuple(n for n in self.grid.neighbours(r) if n in self.cells_r)

    @cached_property
    def _region_cells(self) -> dict[str, frozenset[Cell]]:
        return dict(self.partition)

    def poss(self, b: Belief, r: Cell) -> frozenset[Cell]:
        """poss(b, r): the cells the obstacle may be in under belief ``b`` with the robot at ``r``.
        Memoised per (b, r): the model is immutable and the emission's predicates ask again."""
        cache = self.__dict__.setdefault("_poss", {})
        key = (b, r)
        found = cache.get(key)
        if found is None:
            if isinstance(b, tuple):
                found = frozenset((b,))
            else:
                union = frozenset().union(*(self._region_cells[name] for name in b))
                found = union - self.seen_from(r)
            cache[key] = found
        return found

    def next_cells(self, b: Belief, r: Cell, r_next: Cell) -> frozenset[Cell]:
        """N(b, r, r'): where the obstacle may be after the step (assumption (a) when r' = r).
        The reach set depends only on (b, r), so it is memoised on that pair."""
        cache = self.__dict__.setdefault("_reach_of", {})
        key = (b, r)
        reach = cache.get(key)
        if reach is None:
            reach = cache[key] = frozenset().union(*(self.moves(o) for o in self.poss(b, r)))
        return reach - {r} if r_next == r else reach

    def hidden_belief(self, cells: Iterable[Cell]) -> frozenset:
        """The set of regions (names) meeting ``cells``."""
        cells = frozenset(cells)
        return frozenset(name for name, region in self.partition if region & cells)

    def succ(self, b: Belief, r: Cell, r_next: Cell) -> tuple[Belief, ...]:
        """succ_b(b, r, r') in canonical order (concrete cells row-major, then the region set)."""
        reach = self.next_cells(b, r, r_next)
        seen = self.seen_from(r_next)
        out: list[Belief] = sorted(reach & seen)
        hidden = reach - seen
        if hidden:
            out.append(self.hidden_belief(hidden))
        return tuple(out)

    def initial_belief(self) -> Belief:
        o = self.obstacle_start
        if o in self.seen_from(self.robot_start):
            return o
        return self.hidden_belief((o,))

    def steps_to(self, r: Cell) -> dict[Cell, int]:
        """steps(c, r) for every obstacle cell ``c`` that can reach ``r`` (breadth-first search
        from ``r`` through L_o; ``r`` itself is at 0)."""
        cache = self.__dict__.setdefault("_steps", {})
        if r not in cache:
            dist = {r: 0}
            queue = deque([r])
            while queue:
                c = queue.popleft()
                for n in self.grid.neighbours(c):
                    if n in self.cells_o and n not in dist:
                        dist[n] = dist[c] + 1
                        queue.append(n)
            cache[r] = dist
        return cache[r]

    def closest(self, b: Belief, r: Cell) -> int | None:
        """min steps(c, r) over the possible cells (Fig. 7's pink circle); None if none can reach r."""
        dist = self.steps_to(r)
        return min((dist[c] for c in self.poss(b, r) if c in dist), default=None)

    def safe_move(self, b: Belief, r: Cell, r_next: Cell) -> bool:
        """The collision rule: standing still, or moving to a cell the obstacle cannot reach."""
        return r_next == r or r_next not in self.next_cells(b, r, r_next)

    # ------------------------------------------------------------------ reachable part
    @cached_property
    def reachable(self) -> "ReachableBeliefs":
        """Forward exploration from (initial belief, robot start); see the module docstring."""
        self.check()
        start = (self.initial_belief(), self.robot_start)
        pairs = {start}
        transitions: dict[tuple[Belief, Cell, Cell], tuple[Belief, ...]] = {}
        queue = deque([start])
        while queue:
            b, r = queue.popleft()
            for r_next in self.robot_moves(r):
                if self.safe_moves_only and not self.safe_move(b, r, r_next):
                    continue
                succ = self.succ(b, r, r_next)
                transitions[(b, r, r_next)] = succ
                for b_next in succ:
                    if (b_next, r_next) not in pairs:
                        pairs.add((b_next, r_next))
                        queue.append((b_next, r_next))
        beliefs = {b for b, _ in pairs}
        region_order = {name: i for i, (name, _) in enumerate(self.partition)}
        concrete = sorted(b for b in beliefs if isinstance(b, tuple))
        hidden = sorted((b for b in beliefs if not isinstance(b, tuple)),
                        key=lambda s: (len(s), sorted(region_order[n] for n in s)))
        return ReachableBeliefs(values=tuple(concrete) + tuple(hidden), pairs=frozenset(pairs),
                                transitions=transitions, start=start)

    def value_name(self, b: Belief) -> str:
        """Display name of a belief value: the cell's name, ``hidden`` or ``hidden_<regions>``."""
        if isinstance(b, tuple):
            return self.grid.value_name(b)
        if not self.track:
            return "hidden"
        order = [name for name, _ in self.partition if name in b]
        return "hidden_" + "_".join(order)


@dataclass(frozen=True)
class ReachableBeliefs:
    """The reachable part of the belief game: ``values`` (the encoded beliefs, in value order),
    ``pairs`` (reachable (belief, robot cell)), ``transitions`` ((b, r, r') -> succ_b), ``start``."""

    values: tuple[Belief, ...]
    pairs: frozenset
    transitions: Mapping[tuple, tuple]
    start: tuple

    @cached_property
    def index(self) -> dict:
        return {b: i for i, b in enumerate(self.values)}


def _disj(terms: list[str]) -> str:
    if not terms:
        return "FALSE"
    return terms[0] if len(terms) == 1 else "(" + " | ".join(terms) + ")"


@dataclass
class BeliefEmission:
    """Structuredslugs text for one belief declaration (see :func:`emit_belief`)."""

    model: BeliefModel
    belief: str
    robot: str
    cell_value: Callable[[Cell], int]
    variable: Variable = field(init=False)
    env_init: list[str] = field(init=False)
    env_trans: list[str] = field(init=False)

    def __post_init__(self) -> None:
        reach = self.model.reachable
        self._reach = reach
        names = {i: self.model.value_name(b) for i, b in enumerate(reach.values)}
        self.variable = Variable(self.belief, "int", 0, max(len(reach.values) - 1, 0), names)
        self.env_init = [f"{self.belief} = {reach.index[reach.start[0]]}"]
        self.env_trans = self._transitions()

    @property
    def reachable(self) -> ReachableBeliefs:
        """The reachable part of the belief game the text was written from."""
        return self._reach

    # helpers -------------------------------------------------------------------------
    def _b(self, b: Belief, primed: bool = False) -> str:
        return f"{self.belief}{chr(39) if primed else ''} = {self._reach.index[b]}"

    def _r(self, r: Cell, primed: bool = False) -> str:
        return f"{self.robot}{chr(39) if primed else ''} = {self.cell_value(r)}"

    def _transitions(self) -> list[str]:
        """One clause per reachable (b, r): for each explored r', b' ranges over succ_b(b, r, r').

        Clauses are grouped by (b, r); within one, moves with the same successor set share a
        disjunct over their ``robot'`` values. Values only change order-deterministically."""
        by_pair: dict[tuple, list[tuple[Cell, tuple]]] = {}
        for (b, r, r_next), succ in self._reach.transitions.items():
            by_pair.setdefault((b, r), []).append((r_next, succ))
        index = self._reach.index
        out = []
        for (b, r) in sorted(by_pair, key=lambda p: (index[p[0]], p[1])):
            groups: dict[tuple, list[Cell]] = {}
            for r_next, succ in sorted(by_pair[(b, r)]):
                groups.setdefault(succ, []).append(r_next)
            parts = []
            for succ, moves in sorted(groups.items(), key=lambda kv: kv[1]):
                guard = _disj([self._r(m, True) for m in moves])
                parts.append(f"({guard} -> {_disj([self._b(s, True) for s in succ])})")
            out.append(f"({self._b(b)} & {self._r(r)}) -> ({' & '.join(parts)})")
        return out

    def _pairs_where(self, test: Callable[[Belief, Cell], bool], primed: bool) -> str:
        """Disjunction over reachable (b, r) pairs satisfying ``test``, grouped by belief."""
        by_belief: dict[Belief, list[Cell]] = {}
        all_by_belief: dict[Belief, list[Cell]] = {}
        for b, r in self._reach.pairs:
            all_by_belief.setdefault(b, []).append(r)
            if test(b, r):
                by_belief.setdefault(b, []).append(r)
        index = self._reach.index
        terms = []
        for b in sorted(by_belief, key=lambda v: index[v]):
            cells = sorted(by_belief[b])
            if len(cells) == len(all_by_belief[b]):  # every reachable robot cell of b passes
                terms.append(self._b(b, primed))
            else:
                terms.append(f"({self._b(b, primed)} & {_disj([self._r(r, primed) for r in cells])})")
        return _disj(terms)

    # predicates ----------------------------------------------------------------------
    def may_be_at(self, cell: Cell, primed: bool = False) -> str:
        """``cell in poss(b, r)`` over the reachable pairs (FALSE when never possible)."""
        return self._pairs_where(lambda b, r: cell in self.model.poss(b, r), primed)

    def may_reach(self, cell: Cell, primed: bool = False) -> str:
        """The obstacle may be at ``cell`` after the next step if the robot moves
        (``cell in N(b, r, r'')`` with ``r'' != r``): the collision rule forbids moving there."""
        return self._pairs_where(lambda b, r: cell in self.model.next_cells(b, r, None), primed)

    def closest_within(self, d: int, primed: bool = False) -> str:
        """``closest(b, r) <= d``: some possible obstacle cell within Manhattan distance ``d``."""
        def near(b: Belief, r: Cell) -> bool:
            c = self.model.closest(b, r)
            return c is not None and c <= d
        return self._pairs_where(near, primed)

    def seen(self, primed: bool = False) -> str:
        """The obstacle is visible (the belief is a concrete cell)."""
        return _disj([self._b(b, primed) for b in self._reach.values if isinstance(b, tuple)])


def emit_belief(model: BeliefModel, belief: str = "obstacle", robot: str = "robot",
                cell_value: Callable[[Cell], int] | None = None) -> BeliefEmission:
    """Build the reachable belief abstraction of ``model`` and its structuredslugs text over the
    variable names ``belief`` and ``robot`` (see the module docstring for the contract).
    Raises SpecError (located at ``model.where``) for an inconsistent declaration."""
    return BeliefEmission(model, belief, robot, cell_value or model.grid.index)
