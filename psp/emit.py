"""The bottom-up link of Sec. V: which discrete actions the keyframe policy can execute,
derived from the viability analysis and written as a spec fragment (imported by specs/action.ltl).

The action planner (specs/action.ltl) sees only discrete variables: the fine heading
(0..15), the stance foot, and the action (heading change, step-length range, step height,
stop).  It does not see the apex velocity or the lateral safety indicator, which the keyframe
policy (psp.policy) decides.  An action is *safe* in a discrete situation when the policy
finds a viable transition (Theorem 3.1) from **every** concrete keyframe state the robot can
be in there.  :func:`analyse` computes these sets, a viability kernel on the discrete
abstraction:

* Situation: (heading mod 4, i.e. the phase of a 90-degree turn made of 22.5-degree steps;
  stance foot; the previous heading change; standing, i.e. the previous action stopped).
  Physics does not depend on the absolute heading; the rest summarises the history.
* Concrete state: (v_apex, |Delta y_2|), Delta y_2 rounded to 1 mm (velocities are on the
  0.05 m/s grid); Delta y_1 of the next step depends on nothing else (psp.transition).
* Reachable states: breadth-first from standing at a cardinal heading (the robot starts
  standing), applying every allowed action, until no step reaches a new state: the set is
  closed, so the result holds for plans of any length.  That it closes is owed to the
  policy's lateral regulation (psp.policy): in this model the gait ratio
  omega |Delta y_2| / v_apex barely changes in straight walking, and without regulation it
  grew by ~12 % with every 90-degree turn until a later turn failed Prop. 2.1.
* Actions are admitted in tiers of importance (level straight walking at cardinal headings;
  stopping there; turn steps that start or continue a turn with the step length of
  Def. 3.2; other turn lengths; straight walking off the cardinal headings and other stops;
  reversing a turn).  After each tier, any admitted action that fails from a reachable state
  is withdrawn, unless that state is reached only through less important actions: then those
  are withdrawn instead (they lead where the important action cannot be executed).  The
  least important withdrawals happen first, and the search repeats until no allowed action
  fails from any reachable state.  Step heights are checked last for every surviving action.

The fragment (:func:`render`) uses only ``define`` statements over the names of specs/action.ltl and the
constructs docs/language.md allows for generated fragments; its header states the
semantics it assumes.  Everything is deterministic (fixed iteration orders, no clocks).
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

import numpy as np

from psp import constants as K
from psp.keyframe import Foot, HeadingChange, StepHeight, StepLength
from psp.policy import KeyframePolicy

HEADING_CHANGES = tuple(HeadingChange)
STEP_LENGTHS = tuple(StepLength)
STEP_HEIGHTS = tuple(StepHeight)
FEET = (Foot.LEFT, Foot.RIGHT)

#: Cruising apex velocity of the policy the analysis is made for [m/s] (the top of the
#: "small" range: the fastest straight walking from which steering stays viable).
DEFAULT_V_TARGET = 0.3

#: Rounding of the lateral indicators when identifying reachable states [m].
STATE_QUANTUM = 1e-3

#: Bound on the number of concrete states (an error if the reachable set grows beyond it).
MAX_STATES = 200_000

#: Bound on the breadth-first depth: the reachable set must close (no new concrete states)
#: within this many steps after standing, or the analysis fails loudly.
HORIZON = 400

# (hclass, stance, previous heading change, standing)
Situation = tuple[int, Foot, HeadingChange, bool]
# (heading_change, step_length, step_height, stop)
Combo = tuple[HeadingChange, StepLength, StepHeight, bool]

ALL_COMBOS: tuple[Combo, ...] = tuple(itertools.product(HEADING_CHANGES, STEP_LENGTHS, STEP_HEIGHTS, (False, True)))
SITUATIONS: tuple[Situation, ...] = tuple(itertools.product(range(4), FEET, HEADING_CHANGES, (False, True)))


@dataclass(frozen=True)
class Analysis:
    """Result of :func:`analyse`: ``allowed[situation]`` is the tuple of safe combos (in
    :data:`ALL_COMBOS` order); ``reachable[situation]`` the concrete states (v_apex,
    |Delta y_2|) the robot can be in there (empty: never there); ``passes`` the number of
    withdrawal passes; ``rejected`` maps (situation, combo) to the reason it is not safe; ``depth`` the
    number of steps after which the reachable set closed (no new states)."""

    allowed: dict[Situation, tuple[Combo, ...]]
    reachable: dict[Situation, tuple[tuple[float, float], ...]]
    passes: int
    rejected: dict[tuple[Situation, Combo], str]
    v_target: float
    depth: int


def _successor(sit: Situation, combo: Combo) -> Situation:
    hclass, stance, _prev, standing = sit
    hc, _l, _h, stop = combo
    if standing and stop:
        return (hclass, stance, HeadingChange.NONE, True)  # keeps standing on the same foot
    return ((hclass + hc.heading_steps) % 4, stance.other, hc, stop)


def _evaluate(policy: KeyframePolicy, sit: Situation, points: list[tuple[float, float]],
              combos: tuple[Combo, ...]):
    """Policy decisions from every point (v_apex, |Delta y_2|) for every combo.  Returns
    (ok (P, C), v_n (P, C), |Delta y_2,n| rounded to STATE_QUANTUM (P, C), failure reasons
    (P, C) as strings)."""
    arr = np.asarray(points, dtype=float).reshape(-1, 2)
    m, k = arr.shape[0], len(combos)
    sgn = sit[1].lateral_sign
    hc = np.array([c[0].radians for c in combos])
    li = np.array([STEP_LENGTHS.index(c[1]) for c in combos], dtype=float)
    dz = np.array([c[2].metres for c in combos])
    stop = np.array([c[3] for c in combos], dtype=float)
    _d, v_n, ok, step = policy.choose_discrete(np.repeat(arr[:, 0], k), np.repeat(sgn * arr[:, 1], k), sgn,
                                               np.tile(hc, m), np.tile(li, m), np.tile(dz, m), np.tile(stop, m))
    a_n = np.round(np.abs(step.dy2_n) / STATE_QUANTUM) * STATE_QUANTUM + 0.0
    reasons = np.array(["" if ok[i] else ",".join(step.failed(i)) or "no velocity" for i in range(m * k)],
                       dtype=object)
    return ok.reshape(m, k), np.round(v_n, 9).reshape(m, k), a_n.reshape(m, k), reasons.reshape(m, k)


def _order(item: tuple[Situation, Combo]) -> tuple[int, int]:
    return SITUATIONS.index(item[0]), ALL_COMBOS.index(item[1])


def _name(combo: Combo) -> str:
    hc, length, height, stop = combo
    return f"{hc.value}/{length.value}/{height.value}" + ("/stop" if stop else "")


def _reachable_through(start, priority: int, succs) -> set:
    """Nodes reachable from ``start`` through edges of actions at least as important as
    ``priority`` (for them :func:`_culprits` is empty)."""
    seen, stack = set(start), list(start)
    while stack:
        n = stack.pop()
        for t, combo in succs.get(n, ()):
            if t not in seen and _priority(n[0], combo) >= priority:
                seen.add(t)
                stack.append(t)
    return seen


def _culprits(node, priority: int, preds, initial) -> list[tuple[Situation, Combo]]:
    """The less important actions that bring the robot to ``node``: search backwards from it
    through edges of actions more important than ``priority``; the edges of other actions at
    the border of that region are the culprits.  Empty when the region contains a start
    state (the node is reachable by more important actions alone)."""
    region, stack, border = {node}, [node], set()
    while stack:
        n = stack.pop()
        if n in initial:
            return []
        for q, combo in preds.get(n, ()):
            if _priority(q[0], combo) >= priority:
                if q not in region:
                    region.add(q)
                    stack.append(q)
            else:
                border.add((q[0], combo))
    return sorted(border, key=_order)


def _node_order(node: tuple[Situation, tuple[float, float]]) -> tuple:
    return SITUATIONS.index(node[0]), node[1]


@functools.lru_cache(maxsize=None)
def _priority(sit: Situation, combo: Combo) -> int:
    """Which actions the analysis keeps in preference (higher = kept):
    5 level straight walking at a cardinal heading; 4 stopping there; 3 a turn step that starts
    a turn at a cardinal heading or continues one in the same direction, with the step length
    of Def. 3.2 (small towards the stance foot, large away from it); 2 the same turn steps
    with other lengths; 1 straight walking off the cardinal headings and other stops;
    0 everything else (reversing a turn)."""
    hclass, stance, prev, _standing = sit
    hc, length, height, stop = combo
    if hc is HeadingChange.NONE:
        if hclass == 0:
            return 5 if not stop and height is StepHeight.FLAT else 4 if stop else 1
        return 1
    if stop:
        return 1
    if hc is prev or (hclass == 0 and prev is HeadingChange.NONE):
        toward = (hc is HeadingChange.LEFT) == (stance is Foot.LEFT)
        paper = length is (StepLength.SMALL if toward else StepLength.LARGE)
        return 3 if paper else 2
    return 0


@functools.lru_cache(maxsize=4)
def analyse(v_target: float = DEFAULT_V_TARGET) -> Analysis:
    """Run the viability analysis of the module docstring for ``KeyframePolicy(v_target)``.
    The result is cached per ``v_target`` (treat it as read-only); ``analyse.__wrapped__``
    recomputes."""
    policy = KeyframePolicy(v_target=v_target)
    level = tuple(c for c in ALL_COMBOS if c[2] is StepHeight.FLAT)
    allowed: dict[Situation, set[Combo]] = {s: set() for s in SITUATIONS}
    rejected: dict[tuple[Situation, Combo], str] = {}
    outcome: dict[tuple[Situation, tuple[float, float]], tuple] = {}  # evaluation cache
    start = [((0, foot, HeadingChange.NONE, True), (0.0, 0.0)) for foot in FEET]

    def evaluate(nodes):
        todo: dict[Situation, list] = {}
        for sit, pt in nodes:
            if (sit, pt) not in outcome:
                todo.setdefault(sit, []).append(pt)
        for sit in SITUATIONS:
            pts = todo.get(sit)
            if pts:
                ok, v_n, a_n, why = _evaluate(policy, sit, pts, level)
                for i, pt in enumerate(pts):
                    outcome[(sit, pt)] = (ok[i], v_n[i], a_n[i], why[i])

    def closure():
        """Reachable concrete states with the allowed actions, and the edges into each."""
        seen = set(start)
        preds: dict[tuple, set[tuple[tuple, Combo]]] = {}
        frontier = list(start)
        depth = 0
        while frontier and depth < HORIZON:
            depth += 1
            evaluate(frontier)
            nxt = []
            for node in frontier:
                sit, _pt = node
                ok, v_n, a_n, _why = outcome[node]
                for j, combo in enumerate(level):
                    if combo not in allowed[sit] or not ok[j]:
                        continue
                    succ = (_successor(sit, combo), (0.0, 0.0) if combo[3] else (float(v_n[j]), float(a_n[j])))
                    if succ == node:
                        continue  # standing still
                    preds.setdefault(succ, set()).add((node, combo))
                    if succ not in seen:
                        seen.add(succ)
                        nxt.append(succ)
            frontier = sorted(nxt, key=_node_order)
            if len(seen) > MAX_STATES:
                raise RuntimeError("psp.emit: the reachable set does not close")
        if frontier:
            raise RuntimeError(f"psp.emit: the reachable set did not close within {HORIZON} steps")
        return seen, preds, depth

    passes = 0
    # admit the actions tier by tier, most important first, each time withdrawing what fails
    for tier in (5, 4, 3, 2, 1, 0):
        for sit in SITUATIONS:
            allowed[sit] |= {c for c in level if _priority(sit, c) == tier}
        while True:
            passes += 1
            seen, preds, depth = closure()
            victims: dict[tuple[Situation, Combo], str] = {}
            blame: dict[tuple, list] = {}
            initial = set(start)
            important: dict[int, set] = {}
            succs: dict[tuple, list] = {}
            for n_to, ways in preds.items():
                for n_from, c in ways:
                    succs.setdefault(n_from, []).append((n_to, c))
            for node in sorted(seen, key=_node_order):
                sit, _pt = node
                ok, _v, _a, why = outcome[node]
                for j, combo in enumerate(level):
                    if combo not in allowed[sit]:
                        continue
                    if sit[3] and combo[3] and combo[0] is not HeadingChange.NONE:
                        victims.setdefault((sit, combo), "turning in place is not modelled")
                        continue
                    if ok[j]:
                        continue
                    prio = _priority(sit, combo)
                    if prio not in important:
                        important[prio] = _reachable_through(start, prio, succs)
                    if node in important[prio]:
                        blame[(node, prio)] = []
                    elif (node, prio) not in blame:
                        blame[(node, prio)] = _culprits(node, prio, preds, initial)
                    culprits = blame[(node, prio)]
                    if culprits:
                        for way in culprits:
                            victims.setdefault(way, f"leads to a state where {_name(combo)} fails ({why[j]})")
                    else:
                        victims.setdefault((sit, combo), f"{why[j]} (from v_apex={_pt[0]:.2f}, |dy2|={_pt[1]:.3f})")
            if not victims:
                break
            # withdraw the least important actions first: a state where an important action
            # fails may become unreachable once they are gone
            lowest = min(_priority(s_v, c) for s_v, c in victims)
            for (sit, combo), why in sorted(victims.items(), key=lambda kv: _order(kv[0])):
                if _priority(sit, combo) == lowest:
                    allowed[sit].discard(combo)
                    rejected[(sit, combo)] = why
    points: dict[Situation, list[tuple[float, float]]] = {s: [] for s in SITUATIONS}
    for sit, pt in sorted(seen, key=lambda n: (SITUATIONS.index(n[0]), n[1])):
        points[sit].append(pt)
    # step heights: each level action that survived, tried with every step height
    final: dict[Situation, tuple[Combo, ...]] = {}
    for sit in SITUATIONS:
        combos = tuple((hc, ln, h, st) for (hc, ln, h0, st) in ALL_COMBOS
                       if h0 is StepHeight.FLAT and (hc, ln, h0, st) in allowed[sit] for h in STEP_HEIGHTS)
        if not points[sit] or not combos:
            final[sit] = ()
            continue
        ok, v_n, a_n, why = _evaluate(policy, sit, points[sit], combos)
        keep = set()
        for j, combo in enumerate(combos):
            if not ok[:, j].all():
                rejected[(sit, combo)] = next(w for w in why[:, j] if w)
                continue
            # the step must lead to states of the closed set (a height change may make the
            # policy pick another length inside the range, hence another successor)
            succ = _successor(sit, combo)
            known = set(points[succ])
            if sit[3] and combo[3]:
                leads_in = True
            elif combo[3]:
                leads_in = (0.0, 0.0) in known
            else:
                leads_in = all((float(v_n[i, j]), float(a_n[i, j])) in known for i in range(len(points[sit])))
            if leads_in:
                keep.add(combo)
            else:
                rejected[(sit, combo)] = "leads outside the reachable set"
        final[sit] = tuple(c for c in ALL_COMBOS if c in keep)
    return Analysis(final, {s: tuple(p) for s, p in points.items()}, passes, rejected, v_target, depth)


# --------------------------------------------------------------------------------------------
# The spec fragment
# --------------------------------------------------------------------------------------------

_HEADINGS_OF_CLASS = {c: tuple(h for h in range(16) if h % 4 == c) for c in range(4)}


def _set(values) -> str:
    return "{" + ", ".join(str(v) for v in values) + "}"


def _combos_formula(combos: tuple[Combo, ...], indent: str) -> str:
    """A formula over the action variables that holds exactly for ``combos``."""
    if not combos:
        return "false"
    groups: dict[tuple[HeadingChange, bool], list[tuple[StepLength, StepHeight]]] = {}
    for hc, length, height, stop in combos:
        groups.setdefault((hc, stop), []).append((length, height))
    terms = []
    for (hc, stop), pairs in sorted(groups.items(), key=lambda kv: (HEADING_CHANGES.index(kv[0][0]), kv[0][1])):
        head = f"heading_change = {hc.value} & {'stop' if stop else '!stop'}"
        lengths = [ln for ln in STEP_LENGTHS if any(p[0] is ln for p in pairs)]
        per_length = {ln: tuple(h for h in STEP_HEIGHTS if (ln, h) in pairs) for ln in lengths}
        if len(pairs) == len(STEP_LENGTHS) * len(STEP_HEIGHTS):
            terms.append(f"({head})")
        elif len(set(per_length.values())) == 1:
            heights = next(iter(per_length.values()))
            h_part = "" if len(heights) == len(STEP_HEIGHTS) else f" & step_height in {_set(h.value for h in heights)}"
            terms.append(f"({head} & step_length in {_set(ln.value for ln in lengths)}{h_part})")
        else:
            parts = []
            for ln in lengths:
                heights = per_length[ln]
                h_part = "" if len(heights) == len(STEP_HEIGHTS) else f" & step_height in {_set(h.value for h in heights)}"
                parts.append(f"(step_length = {ln.value}{h_part})")
            terms.append(f"({head} & ({' | '.join(parts)}))")
    return (" |\n" + indent).join(terms)


def render(analysis: Analysis) -> str:
    """The spec fragment (docs/language.md, *Imports and generated fragments*) for ``analysis``: deterministic text
    (fixed orders everywhere, no timestamps)."""
    lines = [
        "# keyframe_policy.ltl -- GENERATED by `gaitkeeper policy --emit`; do not edit.",
        "#",
        "# The keyframe policy's safe actions (paper Sec. III-B and V, bottom-up link), derived by",
        "# psp's viability analysis (psp/emit.py): an action is allowed in a situation when the",
        "# keyframe policy finds a viable transition (Theorem 3.1) from every concrete keyframe state",
        "# the robot can reach there from standing with the allowed actions (the reachable set",
        f"# closes after {analysis.depth} steps: no further step reaches a new state).",
        f"# Keyframe policy: cruising apex velocity {analysis.v_target} m/s; pendulum h_apex = {K.H_APEX} m;",
        f"# step height levels of {K.STEP_RISE} m.",
        "#",
        "# Semantics of the C7 variables at step t: heading and stance describe keyframe t (heading",
        "# before the step, the stance foot of the step); heading_change, step_length, step_height",
        "# and stop are the action taken there.  The situation of a step is (heading mod 4, stance,",
        "# the previous heading change, standing = the previous action stopped).  It assumes the",
        "# action spec moves heading' = heading + heading_change (mod 16) and alternates the stance",
        "# foot on every step except while standing still (stop after stop).",
        "#",
        "# Use:  guarantee initially keyframe_initial_ok",
        "#       guarantee always keyframe_policy_ok",
        "",
    ]
    # situations -> formula text; merge heading classes with the same allowed actions
    by_key: dict[tuple[Foot, HeadingChange, bool, str], list[int]] = {}
    for sit in SITUATIONS:
        hclass, stance, prev, standing = sit
        body = _combos_formula(analysis.allowed[sit], "        ") if analysis.reachable[sit] else "false"
        by_key.setdefault((stance, prev, standing, body), []).append(hclass)
    names = []
    for (stance, prev, standing, body), classes in sorted(
            by_key.items(), key=lambda kv: (FEET.index(kv[0][0]), HEADING_CHANGES.index(kv[0][1]), kv[0][2], min(kv[1]))):
        headings = sorted(h for c in classes for h in _HEADINGS_OF_CLASS[c])
        cls = "".join(str(c) for c in sorted(classes))
        name = f"kf_{stance.value}_after_{prev.value}_{'standing' if standing else 'walking'}_h{cls}"
        names.append((name, stance, prev, standing, headings))
        lines.append(f"# stance {stance.value}, previous heading change {prev.value}, "
                     f"{'standing' if standing else 'walking'}, heading in {_set(headings)}")
        lines.append(f"define {name} =")
        lines.append(f"        {body}")
        lines.append("")
    lines.append("# the action of the next step is allowed in the situation the next keyframe is in")
    lines.append("define keyframe_policy_ok =")
    clauses = []
    for name, stance, prev, standing, headings in names:
        cond = (f"heading_change = {prev.value} & {'stop' if standing else '!stop'} & "
                f"next(stance) = {stance.value} & next(heading) in {_set(headings)}")
        clauses.append(f"    ({cond} -> next({name}))")
    lines.append(" &\n".join(clauses))
    lines.append("")
    initial = [name for name, _s, prev, standing, headings in names
               if standing and prev is HeadingChange.NONE and 0 in headings]
    lines.append("# the first action, from standing at a cardinal heading")
    lines.append("define keyframe_initial_ok =")
    lines.append("    heading in {0, 4, 8, 12} & (" + " | ".join(
        f"(stance = {n.split('_')[1]} & {n})" for n in initial) + ")")
    lines.append("")
    return "\n".join(lines)


def emit() -> str:
    """Run the analysis with the default policy and render the fragment."""
    return render(analyse())
