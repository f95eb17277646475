"""Belief declarations: ``belief NAME { key: value ... }`` (docs/language.md, *Beliefs*).

The belief abstraction itself (paper Sec. IV-E, after Bharadwaj, Dimitrova and Topcu,
CDC 2018) is :mod:`compiler.belief` (belief-specs). This module reads a declaration's items,
evaluates them in the spec's namespace, builds a :class:`compiler.belief.BeliefModel`, declares
the belief variable ``NAME`` (an environment variable whose values are the reachable beliefs)
and adds the environment clauses that :func:`compiler.belief.emit_belief` writes. The
predicates ``may_be_at(NAME, c)``, ``may_reach(NAME, c)``, ``closest_within(NAME, d)`` and
``seen(NAME)`` are built here over the same reachable (belief, robot cell) pairs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from compiler.diagnostics import SpecError
from compiler.frontend import formula as fm
from compiler.frontend.types import ERR, CasesT, CellType, Const, IntType, SetVal, Type, VarInfo, VarT

KEYS = ("robot", "range", "robot_start", "obstacle_start", "partition", "obstacle_cells",
        "robot_cells", "track", "safe_moves_only")


@dataclass(frozen=True)
class BeliefRef:
    """A belief declaration passed as an argument of a parameterised define (``define
    clear_of(B) = ... may_reach(B, robot') ...``, applied as ``clear_of(obstacle)``): ``name`` is
    the declaration's name. Only the belief predicates accept it."""

    name: str


@dataclass(eq=False)
class BeliefType(Type):
    """The type of a belief variable: ``model`` (BeliefModel), ``emission`` (BeliefEmission),
    ``robot`` (the robot's VarInfo)."""

    model: Any
    emission: Any
    robot: VarInfo

    def describe(self) -> str:
        return "belief"


def expand_beliefs(ck) -> None:
    """For every belief declaration in checker ``ck`` (in statement order): declare its
    variable and add its clauses, reporting every problem."""
    order = [item for _, item in ck.items if item.data == "belief_decl"]
    if not order:
        return
    try:
        from compiler.belief import BeliefModel, emit_belief
    except ImportError:
        for item in order:
            ck.error(ck.pos(item.children[0]), "belief declarations need compiler/belief.py, which is not available")
        return
    for path, item in ck.items:
        if item.data != "belief_decl":
            continue
        ck.path = path
        sym = ck.globals.get(str(item.children[0]))
        if sym is None or sym.node is not item:
            continue
        values: dict[str, tuple] = {}
        for entry in item.children[1:]:
            key_tok, *exprs = entry.children
            key = str(key_tok)
            if key not in KEYS:
                ck.error(ck.pos(key_tok), f"unknown belief item '{key}' (known: {', '.join(KEYS)})")
                continue
            if key in values:
                ck.error(ck.pos(key_tok), f"belief item '{key}' is given twice")
                continue
            values[key] = (key_tok, exprs)
        model_args = _model_arguments(ck, sym, values)
        if model_args is None:
            continue
        robot = model_args.pop("robot_var")
        try:
            model = BeliefModel(where=sym.pos, **model_args)
            emission = emit_belief(model, belief=sym.name, robot=robot.name,
                                   cell_value=lambda c, r=robot: r.encode(c))
        except SpecError as exc:
            ck.diags.extend(exc.diagnostics)
            continue
        except (ValueError, KeyError, TypeError, IndexError) as exc:
            # compiler/belief.py reports inconsistent declarations as SpecError; anything else it
            # raises on an odd declaration still becomes a located error, never a traceback
            ck.error(sym.pos, f"belief '{sym.name}' cannot be built: {exc}")
            continue
        var = emission.variable
        info = VarInfo(sym.name, "env", BeliefType(model, emission, robot),
                       tuple(_reachable(emission).values), 0, sym.pos, value_names=dict(var.value_names))
        ck.variables.append(info)
        ck.beliefs[sym.name] = (model, emission)
        sym.value = info
        for text in emission.env_init:
            ck.raw_clauses.append(("ENV_INIT", text, sym.pos))
        for text in emission.env_trans:
            ck.raw_clauses.append(("ENV_TRANS", text, sym.pos))


def _model_arguments(ck, sym, values) -> dict | None:
    ok = True

    def one(key, required=True):
        nonlocal ok
        if key not in values:
            if required:
                ck.error(sym.pos, f"belief '{sym.name}' needs an item '{key}:'")
                ok = False
            return None
        tok, exprs = values[key]
        if len(exprs) != 1 and key != "partition":
            ck.error(ck.pos(tok), f"belief item '{key}' takes one value")
            ok = False
            return None
        value = ck.ev(exprs[0], {}) if key != "partition" else [ck.ev(e, {}) for e in exprs]
        if value is ERR or (isinstance(value, list) and ERR in value):
            ok = False          # already reported
        return value

    robot = one("robot")
    if robot is not None and robot is not ERR:
        if not (isinstance(robot, VarT) and isinstance(robot.type, CellType) and not robot.primed):
            ck.error(ck.pos(values["robot"][1][0]), "'robot:' must name a cell variable")
            ok = False
    args: dict = {}
    if not ok or robot is None or robot is ERR:
        return None
    info = robot.var
    mapinfo = info.type.grid
    args["robot_var"] = info
    args["grid"] = mapinfo.grid
    rng = one("range", required=mapinfo.visibility_range is None)
    if rng is None:
        args["range"] = float(mapinfo.visibility_range) if mapinfo.visibility_range is not None else 0.0
    elif isinstance(rng, Const) and isinstance(rng.type, IntType):
        args["range"] = float(rng.value)
    elif rng is not ERR:
        ck.error(ck.pos(values["range"][1][0]), "'range:' must be a number")
        ok = False
    for key in ("robot_start", "obstacle_start"):
        v = one(key)
        if isinstance(v, Const) and isinstance(v.type, CellType) and v.type.grid is mapinfo:
            args[key] = v.value
        elif v is not None and v is not ERR:
            ck.error(ck.pos(values[key][1][0]), f"'{key}:' must be a cell of map '{mapinfo.name}'")
            ok = False
    if "partition" in values:
        regions = []
        for expr, v in zip(values["partition"][1], one("partition")):
            if isinstance(v, SetVal) and isinstance(v.elem, CellType) and v.elem.grid is mapinfo:
                name = str(expr.children[0]) if getattr(expr, "data", "") == "name" else f"region{len(regions)}"
                regions.append((name, frozenset(v.values)))
            elif v is not ERR:
                ck.error(ck.pos(expr), "partition items must be regions of the robot's map")
                ok = False
        args["regions"] = tuple(regions)
    for key in ("obstacle_cells", "robot_cells"):
        v = one(key, required=False)
        if isinstance(v, SetVal) and isinstance(v.elem, CellType):
            args[key] = frozenset(v.values)
        elif v is not None and v is not ERR:
            ck.error(ck.pos(values[key][1][0]), f"'{key}:' must be a region")
            ok = False
    for key in ("track", "safe_moves_only"):
        v = one(key, required=False)
        if v is fm.TRUE or v is fm.FALSE:
            args[key] = v is fm.TRUE
        elif v is not None and v is not ERR:
            ck.error(ck.pos(values[key][1][0]), f"'{key}:' must be true or false")
            ok = False
    return args if ok else None


def _reachable(emission):
    return getattr(emission, "reachable", None) or emission._reach


def predicate(ck, name: str, args_nodes: list, t, env=None):
    """``may_be_at(B, c)``, ``may_reach(B, c)``, ``closest_within(B, d)``, ``seen(B)``: formulas
    over belief variable B and its robot variable (and the variables of ``c``), true exactly on
    the reachable (belief, robot cell) pairs where the BeliefModel's relation holds. ``env``
    holds the quantifier bindings of the call site."""
    env = env or {}
    arity = {"may_be_at": 2, "may_reach": 2, "closest_within": 2, "seen": 1}[name]
    if len(args_nodes) != arity:
        return ck.error(ck.pos(t), f"{name}() takes {arity} argument(s), {len(args_nodes)} given")
    first = args_nodes[0]
    sym = None
    if getattr(first, "data", "") == "name":
        fname = str(first.children[0])
        bound = env.get(fname)
        if isinstance(bound, BeliefRef):           # a define's parameter bound to a belief
            sym = ck.globals.get(bound.name)
        elif fname not in env:
            sym = ck.globals.get(fname)
    if sym is None or sym.kind != "belief":
        return ck.error(ck.pos(first), f"the first argument of {name}() must name a belief declaration")
    info = sym.value
    if not isinstance(info, VarInfo):
        return ERR
    ck.uses.setdefault(info.name, ck.pos(first))
    ty: BeliefType = info.type
    model, reach = ty.model, _reachable(ty.emission)
    pairs = reach.pairs
    bvar, rvar = VarT(info), VarT(ty.robot)

    def prune(i, vals):
        # only reachable (belief, robot cell) pairs are ever true: cut the tree at depth 2
        return i == 2 and (vals[0], vals[1]) not in pairs

    if name == "seen":
        return ck.var_in(bvar, {b for b in reach.values if isinstance(b, tuple)})
    arg = ck.ev(args_nodes[1], env)
    if arg is ERR:
        return ERR
    if name == "closest_within":
        if not (isinstance(arg, Const) and isinstance(arg.type, IntType)):
            return ck.error(ck.pos(args_nodes[1]), "closest_within() needs a distance known at compile time")
        d = arg.value

        def near(b, r):
            c = model.closest(b, r)
            return c is not None and c <= d
        return ck.enumerate((bvar, rvar), lambda vals: (vals[0], vals[1]) in pairs and near(*vals), t, prune)
    if not (hasattr(arg, "type") and isinstance(arg.type, CellType) and arg.type.grid.grid is model.grid):
        return ck.error(ck.pos(args_nodes[1]), f"{name}() needs a cell of the belief's map as its second argument")
    rel = model.poss if name == "may_be_at" else (lambda b, r: model.next_cells(b, r, None))
    memo: dict = {}

    def cells_of(b, r):
        key = (b, r)
        if key not in memo:
            memo[key] = rel(b, r) if key in pairs else frozenset()
        return memo[key]

    return _cell_predicate(ck, bvar, rvar, arg, cells_of, prune, t)


def _cell_predicate(ck, bvar, rvar, arg, cells_of, prune, t):
    """``arg in cells_of(belief, robot)`` as a formula, for a cell term ``arg``."""
    if isinstance(arg, CasesT):
        parts = []
        for guard, term in arg.cases:
            sub = _cell_predicate(ck, bvar, rvar, term, cells_of, prune, t)
            if sub is ERR:
                return ERR
            parts.append(fm.conj((guard, sub)))
        return fm.disj(parts)
    if isinstance(arg, Const):
        cell = arg.value
        return ck.enumerate((bvar, rvar), lambda vals: cell in cells_of(vals[0], vals[1]), t, prune)
    if isinstance(arg, VarT) and arg.key not in (bvar.key, rvar.key):
        # the common case may_reach(B, robot'): per (belief, robot) pair the set of cells at once
        return ck.enumerate((bvar, rvar, arg), lambda vals: vals[2] in cells_of(vals[0], vals[1]), t, prune,
                            lambda vals: cells_of(vals[0], vals[1]))
    # any other cell term: the belief and robot variables first, then the term's own variables
    others = tuple(v for v in ck.term_vars(arg) if v.key not in (bvar.key, rvar.key))
    vars_ = (bvar, rvar) + others
    f = ck.leaf(arg, vars_)
    return ck.enumerate(vars_, lambda vals: f(vals) in cells_of(vals[0], vals[1]), t, prune)
