"""Semantics of ``.ltl``: names, types, section rules, the GR(1) fragment, expansion.

:func:`check_file` reads a spec (and its imports), checks it and returns a
:class:`compiler.structured.StructuredSpec` (contract C3), or raises :class:`SpecError` with
every problem found. The language is documented in ``docs/language.md``.

How it works. Statements are collected from every file (imports inlined where they appear,
each file once). Declarations are registered first so that names can be used before their
statement. Each clause is then *evaluated* by a compile-time interpreter over the parse tree:
constants fold, quantifiers and parameterised macros expand, and what is left is a formula
over the declared variables (:mod:`compiler.frontend.formula`). Integer arithmetic that
structuredslugs can express stays symbolic (``x + 1 <= y'``); anything else over variables
(built-ins such as ``adjacent(robot, robot')``, comparisons between differently encoded
cells) is expanded over the finite domains of the variables involved into a decision tree
whose equal branches are merged, so ``adjacent(robot, robot')`` becomes, per current cell,
the compact set of allowed next cells. ``next(e)`` primes every variable of the value of
``e``; a second prime is the "nested next" error.

The GR(1) shape of a clause (paper Sec. IV-C; SLUGS's sections) is read off the top of its
tree: ``initially F``/``F``, ``always F``, ``always eventually F``, with ``forall`` and ``&``
over such clauses splitting into several clauses; every other temporal operator is reported.
"""

from __future__ import annotations

import difflib
import sys
from fractions import Fraction
from pathlib import Path
from typing import Any, Callable

from lark import Token, Tree

from compiler.diagnostics import Diagnostic, SpecError
from compiler.frontend import formula as fm
from compiler.frontend.beliefs import BeliefRef
from compiler.frontend.builtins import BUILTINS, Builtins
from compiler.frontend.common import CELL_NAME as _CELL_NAME, ClauseOut, MapInfo, Pos, Sym
from compiler.frontend.common import describe as _describe, line_col as _line_col
from compiler.frontend.expansion import MAX_EXPANSION, Expansion  # noqa: F401  (re-exported)
from compiler.frontend.mapblocks import MapBlocks
from compiler.frontend.parser import parse_text
from compiler.frontend.types import (
    BOOL, ERR, _Err, AmbiguousEnum, CasesT, CellType, Const, EnumType, IntType, LinT, OpaqueT,
    SetVal, Term, VarInfo, VarT, same_family,
)

#: Python recursion limit while checking (deeply nested expressions recurse).
RECURSION_LIMIT = 20_000

_BELIEF_PREDICATES = ("may_be_at", "may_reach", "closest_within", "seen")
_TEMPORAL = ("always", "eventually", "initially")
#: Words the structuredslugs reader reserves (compiler.structured.RESERVED); variables keep
#: their names in the output, so they cannot be used.
_STRUCTURED_RESERVED = frozenset({"TRUE", "FALSE", "X", "F", "G", "U", "W"})


class Checker(MapBlocks, Builtins, Expansion):
    """One compilation: collects diagnostics, symbols, variables and clauses."""

    def __init__(self) -> None:
        self.diags: list[Diagnostic] = []
        self.warnings: list[Diagnostic] = []
        self.sources: dict[str, str] = {}
        self.globals: dict[str, Sym] = {}
        self.items: list[tuple[str, Tree]] = []
        self.variables: list[VarInfo] = []
        self.maps: list[MapInfo] = []
        self.clauses: list[ClauseOut] = []
        self.raw_clauses: list[tuple[str, str, Pos]] = []
        self.beliefs: dict[str, tuple] = {}      # belief name -> (BeliefModel, BeliefEmission)
        self.spec_name: str | None = None
        self.path = ""
        self.uses: dict[str, Pos] = {}
        self.expanding: list[str] = []
        self.enum_of_node: dict[int, EnumType] = {}
        self.loaded: set[str] = set()
        self.syntax_failed = False
        self.define_depth = 0
        self.broken_maps = False      # a map that could not be built: later name errors would only cascade
        self.render_cache: dict[fm.Node, str] = {}
        self._handlers: dict[str, Callable | None] = {}
        self.call_memo: dict[tuple, Any] = {}
        #: per define name, the argument positions (tuples of bools) left unknown in the
        #: wildcard keys of call_memo
        self.wild_masks: dict[str, set[tuple[bool, ...]]] = {}

    # ------------------------------------------------------------------ diagnostics
    def error(self, where, message: str):
        if isinstance(where, tuple):
            path, line, col = where
        else:
            path, (line, col) = self.path, _line_col(where)
        self.diags.append(Diagnostic(path, line, col, message))
        return ERR

    def pos(self, node) -> Pos:
        line, col = _line_col(node)
        return (self.path, line, col)

    # ------------------------------------------------------------------ loading
    def load(self, path: str, display: str, stack: tuple[str, ...], site: Pos | None) -> None:
        """Read and parse ``path`` (shown as ``display``) and, depth first, every file it
        imports (each once; ``stack`` detects cycles), appending their statements in order."""
        real = str(Path(path).resolve())
        if real in stack:
            chain = " -> ".join(Path(p).name for p in stack[stack.index(real):] + (real,))
            self.error(site, f"cyclic import: {chain}")
            return
        if real in self.loaded:
            return
        self.loaded.add(real)
        try:
            text = Path(path).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else "cannot be read as UTF-8 text"
            if site is None:
                self.diags.append(Diagnostic(display, 1, 1, f"cannot read the spec: {reason}"))
            else:
                self.error(site, f"cannot import {display!r}: {reason}")
            return
        self.sources[display] = text
        try:
            tree = parse_text(text, display)
        except SpecError as exc:
            self.diags.extend(exc.diagnostics)
            self.syntax_failed = True
            return
        for item in tree.children:
            if item.data == "import_decl":
                self.path = display
                tok = item.children[0]
                target = str(tok)[1:-1]
                target_path = str(Path(path).parent / target)
                target_display = str(Path(display).parent / target) if Path(display).parent != Path(".") else target
                self.load(target_path, target_display, stack + (real,), self.pos(tok))
            else:
                self.items.append((display, item))

    # ------------------------------------------------------------------ registration
    def declare(self, sym: Sym, node) -> None:
        if sym.name in BUILTINS and sym.kind != "define":
            self.error(self.pos(node), f"'{sym.name}' is a built-in name; only a define may replace it")
            return
        old = self.globals.get(sym.name)
        if old is not None:
            if old.kind == "enumval" and sym.kind == "enumval":
                old.value = old.value + sym.value
                return
            self.error(self.pos(node), f"'{sym.name}' is already declared at "
                                       f"{old.pos[0]}:{old.pos[1]}:{old.pos[2]}")
            return
        self.globals[sym.name] = sym

    def register(self) -> None:
        """First pass: declare every global name (constants, types, variables, defines, enum
        values, maps with their cells and regions, beliefs) so later uses may precede them."""
        for path, item in self.items:
            self.path = path
            kind = item.data
            ch = item.children
            if kind == "spec_decl":
                self.spec_name = str(ch[0])
            elif kind == "const_decl":
                self.declare(Sym("const", str(ch[0]), self.pos(ch[0]), node=ch[1], path=path), ch[0])
            elif kind == "type_decl":
                self.declare(Sym("type", str(ch[0]), self.pos(ch[0]), node=ch[1], path=path), ch[0])
                self.register_enum(ch[1], str(ch[0]))
            elif kind == "var_decl":
                for tok in ch[1:-1]:
                    if str(tok) in _STRUCTURED_RESERVED:
                        self.error(self.pos(tok), f"'{tok}' is a reserved word of structuredslugs and cannot "
                                                  "name a variable")
                        continue
                    self.declare(Sym("var", str(tok), self.pos(tok), node=item, path=path), tok)
                self.register_enum(ch[-1], str(ch[1]))
            elif kind == "define_decl":
                params = None
                body = ch[-1]
                if len(ch) == 3:
                    params = tuple(str(p) for p in ch[1].children)
                    if len(set(params)) != len(params):
                        self.error(self.pos(ch[1]), f"repeated parameter name in define '{ch[0]}'")
                self.declare(Sym("define", str(ch[0]), self.pos(ch[0]), node=body, path=path,
                                 params=params), ch[0])
            elif kind == "map_decl":
                self.build_map(item)
            elif kind == "belief_decl":
                if str(ch[0]) in _STRUCTURED_RESERVED:
                    self.error(self.pos(ch[0]), f"'{ch[0]}' is a reserved word of structuredslugs and cannot "
                                                "name a belief variable")
                    continue
                self.declare(Sym("belief", str(ch[0]), self.pos(ch[0]), node=item, path=path), ch[0])

    def register_enum(self, type_node, label: str) -> None:
        if isinstance(type_node, Tree) and type_node.data == "enum_type":
            names = [str(t) for t in type_node.children]
            enum = EnumType(tuple(names), label)
            self.enum_of_node[id(type_node)] = enum
            seen: set[str] = set()
            for i, tok in enumerate(type_node.children):
                if str(tok) in seen:
                    self.error(self.pos(tok), f"enum value '{tok}' is listed twice")
                    continue
                seen.add(str(tok))
                self.declare(Sym("enumval", str(tok), self.pos(tok), value=((enum, i),)), tok)

    # ------------------------------------------------------------------ variables
    def declare_variables(self) -> None:
        """Evaluate each variable declaration's type and create its VarInfo, in statement order."""
        done: set[int] = set()
        for path, item in self.items:
            if item.data != "var_decl" or id(item) in done:
                continue
            done.add(id(item))
            self.path = path
            owner = item.children[0].data
            ty = self.eval_type(item.children[-1])
            for tok in item.children[1:-1]:
                sym = self.globals.get(str(tok))
                if sym is None or sym.node is not item:
                    continue
                if ty is ERR:
                    sym.value = ERR
                    continue
                sym.value = self.make_var(str(tok), owner, ty, self.pos(tok))

    def make_var(self, name: str, owner: str, ty, pos: Pos) -> VarInfo:
        if ty is BOOL:
            info = VarInfo(name, owner, BOOL, (False, True), 0, pos)
        elif isinstance(ty, IntType):
            info = VarInfo(name, owner, ty, range(int(ty.lo), int(ty.hi) + 1), int(ty.lo), pos)
        elif isinstance(ty, EnumType):
            info = VarInfo(name, owner, ty, tuple(range(len(ty.values))), 0, pos,
                           value_names={i: v for i, v in enumerate(ty.values)})
        else:
            cells, ctype = ty
            grid = ctype.grid.grid
            info = VarInfo(name, owner, ctype, tuple(cells), 0, pos,
                           value_names={i: grid.value_name(c) for i, c in enumerate(cells)})
        self.variables.append(info)
        return info

    def eval_type(self, node):
        """The type denoted by a ``type_expr`` tree: BOOL, an IntType, an EnumType, or for cells
        ``(cells, CellType)`` (the domain in row-major order); ERR after reporting."""
        kind = node.data
        if kind == "bool_type":
            return BOOL
        if kind == "range_type":
            lo, hi = (self.const_int(c) for c in node.children)
            if lo is ERR or hi is ERR:
                return ERR
            if lo > hi:
                return self.error(self.pos(node), f"empty range {lo}..{hi}")
            return IntType(lo, hi)
        if kind == "enum_type":
            return self.enum_of_node[id(node)]
        if kind in ("cell_type", "cell_of_type"):
            if kind == "cell_type":
                info = self.the_map(self.pos(node))
            else:
                sym = self.globals.get(str(node.children[0]))
                info = sym.value if sym is not None and sym.kind == "map" else None
                if info is None:
                    return self.error(self.pos(node.children[0]), f"'{node.children[0]}' is not a map")
            if info is None or info.grid is None:
                return ERR
            return (info.grid.cells, info.ctype)
        if kind == "cell_in_type":
            value = self.ev(node.children[0], {})
            if value is ERR:
                return ERR
            if not (isinstance(value, SetVal) and isinstance(value.elem, CellType)):
                return self.error(self.pos(node.children[0]), "'cell in' needs a region (a set of cells)")
            if not value.values:
                return self.error(self.pos(node.children[0]), "the region is empty")
            return (tuple(sorted(value.values)), value.elem)
        if kind == "named_type":
            sym = self.globals.get(str(node.children[0]))
            if sym is None or sym.kind != "type":
                return self.error(self.pos(node.children[0]), f"unknown type '{node.children[0]}'" +
                                  self.suggest(str(node.children[0]), ("type",)))
            if sym.state == "busy":
                return self.error(sym.pos, f"type '{sym.name}' is defined in terms of itself")
            if sym.state != "done":
                sym.state = "busy"
                saved, self.path = self.path, sym.path
                sym.value = self.eval_type(sym.node)
                self.path = saved
                sym.state = "done"
            return sym.value
        return self.error(self.pos(node), "unknown type")

    def const_int(self, node):
        value = self.ev(node, {})
        if value is ERR:
            return ERR
        if isinstance(value, Const) and isinstance(value.type, IntType) and Fraction(value.value).denominator == 1:
            return int(value.value)
        return self.error(self.pos(node), "expected an integer constant")

    def check_unused(self) -> None:
        """Evaluate every constant and parameterless define once, so that errors in them are
        reported even when nothing uses them."""
        for sym in list(self.globals.values()):
            if sym.kind == "const" or (sym.kind == "define" and not sym.params):
                self.lazy(sym, "constant" if sym.kind == "const" else "define")

    # ------------------------------------------------------------------ clauses
    def check_clauses(self) -> None:
        """Evaluate every assume/guarantee, split into GR(1) clauses, check the section rules."""
        for path, item in self.items:
            if item.data != "clause":
                continue
            self.path = path
            role = item.children[0].data
            for kind, tree, env, where in self.clause_parts(item.children[1], {}, self.pos(item)):
                self.uses = {}
                value = self.ev(tree, env)
                node = self.as_formula(value, tree)
                if node is ERR:
                    continue
                section = ("ENV_" if role == "assume" else "SYS_") + kind
                if node is fm.FALSE:
                    # A false guarantee is not proof of unrealizability: the environment may be
                    # unable to satisfy its own assumptions, or the false guarantee may sit under
                    # a condition (an implication's premise) the environment can make false.
                    consequence = ("the environment can make it vacuous by breaking its assumptions; "
                                   "otherwise no play satisfies it" if role == "guarantee"
                                   else "the environment can never satisfy it: every guarantee holds vacuously")
                    noun = "assumption" if role == "assume" else "guarantee"
                    self.warnings.append(Diagnostic(where[0], where[1], where[2],
                                                    f"this {noun} is always false ({consequence})", "warning"))
                if self.section_ok(section, node, where, role):
                    self.clauses.append(ClauseOut(section, node, where))

    def clause_parts(self, tree, env, where):
        """Yield ``(kind, formula tree, env, origin)`` per GR(1) clause of a clause body, kind in
        INIT/TRANS/LIVENESS (SLUGS's sections); ``forall`` and ``&`` over temporal clauses split,
        every other use of a temporal operator at this level is reported."""
        if isinstance(tree, Tree):
            kind = tree.data
            if kind == "forall" and _has_temporal(tree):
                for env2 in self.bindings(tree, env):
                    yield from self.clause_parts(tree.children[-1], env2, where)
                return
            if kind in ("exists", "disj") and _has_temporal(tree):
                what = "'exists'" if kind == "exists" else "'|'"
                self.error(self.pos(tree), f"{what} over temporal clauses is not GR(1) (GR(1) conjoins "
                                           "clauses); move it inside: 'always eventually (A | B)', "
                                           "'always eventually (exists x in D: F)'")
                return
            if kind == "conj" and _has_temporal(tree):
                for sub in tree.children:
                    yield from self.clause_parts(sub, env, self.pos(sub))
                return
            if kind == "always":
                body = tree.children[0]
                if isinstance(body, Tree) and body.data == "eventually":
                    yield "LIVENESS", body.children[0], env, where
                else:
                    yield "TRANS", body, env, where
                return
            if kind == "initially":
                yield "INIT", tree.children[0], env, where
                return
            if kind == "eventually":
                body = tree.children[0]
                if isinstance(body, Tree) and body.data == "always":
                    self.error(self.pos(tree), "'eventually always' (persistence) is not GR(1); a GR(1) "
                               "clause is 'initially F', 'always F' or 'always eventually F'")
                else:
                    self.error(self.pos(tree), "'eventually' without 'always' is not GR(1): a goal must "
                               "recur; write 'always eventually F'")
                return
        yield "INIT", tree, env, where

    def section_ok(self, section: str, node: fm.Node, where: Pos, role: str) -> bool:
        """Check SLUGS's rules for which variables (and next values) ``section`` may mention;
        report each violation at the variable's first use in the clause."""
        ok = True
        owners = {v.name: v.owner for v in self.variables}
        for name, primed in sorted(fm.variables(node)):
            at = self.uses.get(name, where)
            owner = owners.get(name)
            if section.endswith("INIT") and primed:
                self.error(at, f"next value of '{name}' in an initial condition: 'initially' clauses "
                               "describe the first state only")
                ok = False
            elif section == "ENV_INIT" and owner == "sys":
                self.error(at, f"system variable '{name}' in an environment initial condition: "
                               "'assume initially' may only mention environment variables")
                ok = False
            elif section == "ENV_TRANS" and owner == "sys" and primed:
                self.error(at, f"next value of system variable '{name}' in an environment assumption: "
                               "the environment moves first, so 'assume always' may only use next() "
                               "of environment variables")
                ok = False
        return ok

    # ------------------------------------------------------------------ evaluation
    def ev(self, t, env: dict):
        """The value of expression tree ``t``: a formula Node, a Term, a SetVal, or ERR."""
        if isinstance(t, Token):
            return self.ev_name(t, env)
        handler = self._handlers.get(t.data)
        if handler is None:
            handler = self._handlers[t.data] = getattr(self, "ev_" + t.data, None)
        if handler is None:
            return self.error(self.pos(t), f"unexpected '{t.data}' in an expression")
        return handler(t, env)

    def ev_int(self, t, env):
        return Const(IntType(int(t.children[0]), int(t.children[0])), int(t.children[0]), literal=self.pos(t))

    def ev_decimal(self, t, env):
        v = Fraction(str(t.children[0]))
        return Const(IntType(v, v), v, literal=self.pos(t))

    def ev_true(self, t, env):
        return fm.TRUE

    def ev_false(self, t, env):
        return fm.FALSE

    def ev_name(self, t, env):
        tok = t.children[0] if isinstance(t, Tree) else t
        name = str(tok)
        if name in env:
            value = env[name]
            if isinstance(value, BeliefRef):
                return self.error(self.pos(tok), f"'{name}' is a belief ('{value.name}'): use may_be_at({name}, c), "
                                                 f"may_reach({name}, c), closest_within({name}, d) or seen({name})")
            return value
        sym = self.globals.get(name)
        if sym is None:
            m = _CELL_NAME.match(name)
            if m is not None:
                cell = (int(m.group(1)), int(m.group(2)))
                owners = [mi for mi in self.maps if mi.grid is not None and mi.grid.in_bounds(cell)]
                if len(owners) == 1:
                    return Const(owners[0].ctype, cell, literal=self.pos(tok))
                if len(owners) > 1:
                    return self.error(self.pos(tok), f"cell '{name}' exists in several maps")
                if self.maps:
                    sizes = ", ".join(f"{mi.name} is {mi.grid.rows} x {mi.grid.cols}" for mi in self.maps if mi.grid)
                    return self.error(self.pos(tok), f"cell '{name}' is outside the map ({sizes})")
            if name in ("cells", "free", "obstacles"):
                info = self.the_map(self.pos(tok))
                return self.builtin_region(name, info) if info else ERR
            if name in BUILTINS:
                return self.error(self.pos(tok), f"built-in '{name}' needs arguments: {BUILTINS[name]}")
            return self.error(self.pos(tok), f"unknown name '{name}'" + self.suggest(name, None, env))
        kind = sym.kind
        if kind == "var":
            info = sym.value
            if info is None or info is ERR:
                return ERR
            self.uses.setdefault(name, self.pos(tok))
            if info.type is BOOL:
                return fm.boolvar(name)
            return VarT(info)
        if kind == "const":
            return self.lazy(sym, "constant")
        if kind == "define":
            if sym.params:
                return self.error(self.pos(tok), f"'{name}' needs {len(sym.params)} argument(s): "
                                                 f"{name}({', '.join(sym.params)})")
            return self.lazy(sym, "define")
        if kind == "enumval":
            cands = sym.value
            if len(cands) == 1:
                return Const(cands[0][0], cands[0][1], literal=self.pos(tok))
            return Const(AmbiguousEnum(name, cands), None, literal=self.pos(tok))
        if kind == "cell":
            return Const(sym.value.type, sym.value.value, literal=self.pos(tok))
        if kind == "region":
            value = self.region_value(sym) if sym.state != "done" else sym.value
            return value
        if kind == "type":
            ty = self.eval_type(sym.node) if sym.state != "done" else sym.value
            if isinstance(ty, EnumType):
                return SetVal(ty, tuple(range(len(ty.values))))
            if isinstance(ty, IntType):
                return SetVal(IntType(ty.lo, ty.hi), tuple(range(int(ty.lo), int(ty.hi) + 1)))
            return self.error(self.pos(tok), f"type '{name}' cannot be used as a value here")
        if kind == "map":
            return self.error(self.pos(tok), f"'{name}' is a map, not a value")
        if kind == "belief":
            return self.error(self.pos(tok), f"'{name}' is a belief: use may_be_at({name}, c), "
                                             f"may_reach({name}, c), closest_within({name}, d) or seen({name})")
        return self.error(self.pos(tok), f"'{name}' cannot be used here")

    def suggest(self, name: str, kinds, env=None) -> str:
        pool = [n for n, s in self.globals.items() if kinds is None or s.kind in kinds]
        if env:
            pool += list(env)
        close = difflib.get_close_matches(name, pool, n=1)
        return f" (did you mean '{close[0]}'?)" if close else ""

    def lazy(self, sym: Sym, what: str):
        """The value of a constant or parameterless define, evaluated once (cycles reported)."""
        if sym.state == "done":
            return sym.value
        if sym.state == "busy":
            sym.value, sym.state = self.error(sym.pos, f"cyclic {what}: '{sym.name}' depends on itself"), "done"
            return ERR
        sym.state = "busy"
        saved_path, saved_uses = self.path, self.uses
        self.path = sym.path
        self.uses = {}
        self.define_depth += what == "define"
        value = self.ev(sym.node, {})
        self.define_depth -= what == "define"
        if what == "constant" and value is not ERR and not _is_constant(value):
            value = self.error(self.pos(sym.node), f"constant '{sym.name}' must be known at compile time")
        self.path = saved_path
        for k, v in self.uses.items():
            saved_uses.setdefault(k, v)
        self.uses = saved_uses
        if sym.state == "busy":
            sym.value, sym.state = value, "done"
        return sym.value

    # ---- temporal operators inside expressions
    def _in_define(self) -> str:
        return ("; a define holds a formula without temporal operators: put them in the clause "
                "that uses it") if self.define_depth else ""

    def ev_always(self, t, env):
        return self.error(self.pos(t), "'always' may only begin a clause (GR(1) clauses are "
                                       "'initially F', 'always F' and 'always eventually F')" + self._in_define())

    def ev_eventually(self, t, env):
        return self.error(self.pos(t), "'eventually' is only allowed as 'always eventually' at the "
                                       "beginning of a clause (GR(1))" + self._in_define())

    def ev_initially(self, t, env):
        return self.error(self.pos(t), "'initially' may only begin a clause" + self._in_define())

    def ev_until(self, t, env):
        return self.error(self.pos(t), "'until' is not GR(1); express the obligation with an "
                                       "auxiliary system variable and 'always eventually'")

    # ---- quantifiers
    def bindings(self, t, env, status: list | None = None):
        """Every environment extending ``env`` with one value per binder of quantifier ``t``,
        in order. Each binder's ``where`` filter is checked as soon as its name is bound, and a
        later binder's filter is tried early too, with the names not yet bound standing for
        "unknown" (ERR, which every operation propagates): when it is already false, as
        ``adjacent(c, n)`` in ``where adjacent(c, n) & ...`` with ``d`` unbound, the inner loops
        are skipped. ``status[0]`` becomes True when a domain or filter has an error."""
        binders = [c for c in t.children if isinstance(c, Tree) and c.data == "binder"]
        bound = [str(b.children[0]) for b in binders]
        wheres = [(k, b.children[2].children[0]) for k, b in enumerate(binders) if len(b.children) > 2]
        # a domain that mentions none of the earlier binders is the same for every outer value
        fixed: dict[int, Any] = {}
        for i, b in enumerate(binders):
            if not _mentions(b.children[1], set(bound[:i])):
                fixed[i] = None

        def failed():
            if status is not None:
                status[0] = True

        def doomed(i, cur) -> bool:
            for k, where in wheres:
                if k <= i:
                    continue
                trial = dict(cur)
                for j in range(i + 1, k + 1):
                    trial[bound[j]] = ERR
                mark = len(self.diags)
                cond = self.ev(where, trial)
                del self.diags[mark:]          # a trial never reports anything
                if cond is fm.FALSE:
                    return True
            return False

        def rec(i, cur):
            if i == len(binders):
                yield cur
                return
            name_tok, dom, *rest = binders[i].children
            if i in fixed:
                if fixed[i] is None:
                    fixed[i] = self.domain(dom, cur)
                values = fixed[i]
            else:
                values = self.domain(dom, cur)
            if values is ERR:
                failed()
                return
            where = rest[0].children[0] if rest else None
            for v in values:
                nxt = dict(cur)
                nxt[str(name_tok)] = v
                if where is not None:
                    cond = self.ev(where, nxt)
                    if cond is ERR:
                        failed()
                        return
                    if cond is not fm.TRUE and cond is not fm.FALSE:
                        self.error(self.pos(where), "the 'where' condition must be known at "
                                                    "compile time (it may not use variables)")
                        failed()
                        return
                    if cond is fm.FALSE:
                        continue
                if i + 1 < len(binders) and doomed(i, nxt):
                    continue
                yield from rec(i + 1, nxt)

        yield from rec(0, env)

    def domain(self, dom: Tree, env):
        if dom.data == "range_domain":
            lo, hi = (self.ev(c, env) for c in dom.children)
            if lo is ERR or hi is ERR:
                return ERR
            for v, c in ((lo, dom.children[0]), (hi, dom.children[1])):
                if not (isinstance(v, Const) and isinstance(v.type, IntType)):
                    return self.error(self.pos(c), "range bounds must be integer constants")
            return [Const(IntType(i, i), i) for i in range(int(lo.value), int(hi.value) + 1)]
        value = self.ev(dom.children[0], env)
        if value is ERR:
            return ERR
        if not isinstance(value, SetVal):
            return self.error(self.pos(dom.children[0]), "a quantifier ranges over a region, an enum type, "
                                                         "a set {a, b} or a range lo..hi")
        elem = value.elem
        out = []
        for v in value.values:
            ty = IntType(v, v) if isinstance(elem, IntType) else elem
            out.append(fm.const(v) if elem is BOOL else Const(ty, v))
        return out

    def _quantified(self, t, env, combine):
        """Expand a bounded quantifier: the body once per binding, joined by ``combine``
        (conjunction for ``forall``, disjunction for ``exists``); ERR on any error."""
        body = t.children[-1]
        parts = []
        status = [False]
        for env2 in self.bindings(t, env, status):
            v = self.as_formula(self.ev(body, env2), body)
            if v is ERR:
                return ERR
            parts.append(v)
        return ERR if status[0] else combine(parts)

    def ev_forall(self, t, env):
        return self._quantified(t, env, fm.conj)

    def ev_exists(self, t, env):
        return self._quantified(t, env, fm.disj)

    # ---- boolean connectives
    def as_formula(self, v, t):
        if v is ERR or isinstance(v, fm.Node):
            return v
        return self.error(self.pos(t), f"expected a formula, found {_describe(v)}")

    def _binary_formula(self, t, env, build, short=None):
        """Evaluate both operands and combine them; when the left operand is the compile-time
        constant ``short`` the right one cannot matter and is skipped (this is what makes
        ``forall c in free, n in free: adjacent(c, n) & ...`` cheap)."""
        a = self.as_formula(self.ev(t.children[0], env), t.children[0])
        if a is ERR:
            return ERR
        if a is short:
            return build(a, fm.TRUE)
        b = self.as_formula(self.ev(t.children[-1], env), t.children[-1])
        if b is ERR:
            return ERR
        return build(a, b)

    def _chain(self, t, env, kind: str, short, build):
        """A left-nested chain ``a & b & c ...`` evaluated without recursion (long chains are
        common in generated specs); stops at the first constant ``short`` operand."""
        operands = []
        node = t
        while isinstance(node, Tree) and node.data == kind:
            operands.append(node.children[1])
            node = node.children[0]
        operands.append(node)
        parts = []
        for sub in reversed(operands):
            v = self.as_formula(self.ev(sub, env), sub)
            if v is ERR:
                return ERR
            if v is short:
                return short
            parts.append(v)
        return build(parts)

    def ev_conj(self, t, env):
        return self._chain(t, env, "conj", fm.FALSE, fm.conj)

    def ev_disj(self, t, env):
        return self._chain(t, env, "disj", fm.TRUE, fm.disj)

    def ev_xor(self, t, env):
        return self._binary_formula(t, env, fm.xor)

    def ev_implies(self, t, env):
        return self._binary_formula(t, env, fm.implies, fm.FALSE)

    def ev_iff(self, t, env):
        return self._binary_formula(t, env, fm.iff)

    def ev_neg(self, t, env):
        a = self.as_formula(self.ev(t.children[0], env), t.children[0])
        return ERR if a is ERR else fm.neg(a)

    # ---- conditionals
    def ev_ite(self, t, env):
        ch = t.children
        conds = [(ch[0], ch[1])]
        for e in ch[2:-1]:
            conds.append((e.children[0], e.children[1]))
        result = self.ev(ch[-1], env)
        for cnode, vnode in reversed(conds):
            c = self.as_formula(self.ev(cnode, env), cnode)
            v = self.ev(vnode, env)
            if ERR in (c, v, result):
                return ERR
            result = self.ite(c, v, result, t)
        return result

    def ite(self, c, a, b, t):
        """``if c then a else b``: a formula for formula branches, else a CasesT term."""
        if c is fm.TRUE:
            return a
        if c is fm.FALSE:
            return b
        if isinstance(a, fm.Node) and isinstance(b, fm.Node):
            return fm.conj((fm.implies(c, a), fm.implies(fm.neg(c), b)))
        if isinstance(a, fm.Node) or isinstance(b, fm.Node) or isinstance(a, SetVal) or isinstance(b, SetVal):
            return self.error(self.pos(t), "both branches of 'if' must be formulas, or both terms")
        ty = a.type if not isinstance(a.type, AmbiguousEnum) else b.type
        if not isinstance(a.type, AmbiguousEnum) and not isinstance(b.type, AmbiguousEnum) \
                and not same_family(a.type, b.type):
            return self.error(self.pos(t), f"the branches of 'if' have different types "
                                           f"({a.type.describe()} and {b.type.describe()})")
        if isinstance(a.type, IntType) and isinstance(b.type, IntType):
            ty = IntType(min(a.type.lo, b.type.lo), max(a.type.hi, b.type.hi))
        cases = []
        for guard, term in ((c, a), (fm.neg(c), b)):
            if isinstance(term, CasesT):
                cases.extend((fm.conj((guard, g)), x) for g, x in term.cases)
            else:
                cases.append((guard, term))
        return CasesT(ty, tuple(cases))

    # ---- next
    def ev_next(self, t, env):
        return self.prime(self.ev(t.children[0], env), t)

    def ev_prime(self, t, env):
        return self.prime(self.ev(t.children[0], env), t)

    def prime(self, v, t):
        """``next(v)``: every variable of value ``v`` replaced by its next value; a variable that
        is already primed is the nested-next error (outside GR(1))."""
        if v is ERR or isinstance(v, SetVal):
            return v
        nested = lambda: self.error(self.pos(t), "nested next: a GR(1) formula may look at most one "
                                                 "step ahead")
        if isinstance(v, fm.Node):
            p = fm.prime(v)
            return nested() if p is None else p
        if isinstance(v, Const):
            return v
        if isinstance(v, VarT):
            return nested() if v.primed else VarT(v.var, True)
        if isinstance(v, LinT):
            if any(k[1] for k in v.terms):
                return nested()
            return LinT({(k[0], True): x for k, x in v.terms.items()}, v.const, v.type)
        if isinstance(v, OpaqueT):
            if any(x.primed for x in v.vars):
                return nested()
            return OpaqueT(v.type, tuple(VarT(x.var, True) for x in v.vars), v.fn)
        if isinstance(v, CasesT):
            cases = []
            for g, x in v.cases:
                pg, px = self.prime(g, t), self.prime(x, t)
                if pg is ERR or px is ERR:
                    return ERR
                cases.append((pg, px))
            return CasesT(v.type, tuple(cases))
        return v

    # ---- sets
    def ev_set(self, t, env):
        values = []
        for c in t.children:
            v = self.ev(c, env)
            if v is ERR:
                return ERR
            if v is fm.TRUE or v is fm.FALSE:
                values.append(Const(BOOL, v is fm.TRUE))
                continue
            if not isinstance(v, Const):
                return self.error(self.pos(c), "the elements of a set {...} must be known at compile time")
            values.append(v)
        typed = [v.type for v in values if not isinstance(v.type, AmbiguousEnum)]
        elem = typed[0] if typed else None
        out = []
        for v, c in zip(values, t.children):
            if isinstance(v.type, AmbiguousEnum):
                if not isinstance(elem, EnumType):
                    # stays ambiguous: resolved when compared with a variable
                    out.append(v)
                    continue
                idx = v.type.resolve(elem)
                if idx is None:
                    return self.error(self.pos(c), f"'{v.type.name}' is not a value of {elem.describe()}")
                out.append(Const(elem, idx))
            elif not (v.type is BOOL and elem is BOOL) and not same_family(v.type, elem):
                return self.error(self.pos(c), f"a set mixes {elem.describe()} and {v.type.describe()}")
            else:
                out.append(v)
        if elem is None:
            return SetVal(values[0].type, tuple(v for v in out))
        if isinstance(elem, IntType):
            vals = [v.value for v in out]
            elem = IntType(min(vals), max(vals))
        return SetVal(elem, tuple(dict.fromkeys(v.value for v in out)), literal=self.pos(t))

    def ev_member(self, t, env):
        a = self.ev(t.children[0], env)
        s = self.ev(t.children[1], env)
        if a is ERR or s is ERR:
            return ERR
        if not isinstance(s, SetVal):
            return self.error(self.pos(t.children[1]), f"'in' needs a region or a set on its right, found {_describe(s)}")
        return self.member(a, s, t)

    def member(self, a, s: SetVal, t):
        """``a in s`` as a formula (``s`` a compile-time set, ambiguous enum names resolved by ``a``)."""
        if isinstance(s.elem, AmbiguousEnum):     # {left, right} with nothing to resolve it yet
            target = a.type if isinstance(a, Term) else None
            if not isinstance(target, EnumType):
                return self.error(self.pos(t), f"cannot tell which enumeration '{s.elem.name}' belongs to")
            vals = []
            for c in s.values:
                idx = c.type.resolve(target)
                if idx is None:
                    return self.error(self.pos(t), f"'{c.type.name}' is not a value of {target.describe()}")
                vals.append(idx)
            s = SetVal(target, tuple(vals))
        if isinstance(a, fm.Node):
            if s.elem is not BOOL:
                return self.error(self.pos(t), "a formula can only be a member of a set of booleans")
            return fm.disj(fm.iff(a, fm.const(v)) for v in s.values)
        if isinstance(a, SetVal):
            return self.error(self.pos(t), "'in' needs a value on its left, found a set")
        if isinstance(a, CasesT):
            return _guarded((g, self.member(x, s, t)) for g, x in a.cases)
        if not self.compatible(a.type, s.elem):
            return self.error(self.pos(t), f"cannot test whether {a.type.describe()} is in a set of "
                                           f"{s.elem.describe()}")
        if isinstance(a, Const):
            return fm.const(a.value in s.values)
        if isinstance(a, VarT):
            return self.var_in(a, set(s.values))
        members = set(s.values)
        return self.enumerate(self.term_vars(a), lambda vals, f=self.leaf(a, self.term_vars(a)): f(vals) in members, t)

    def compatible(self, a, b) -> bool:
        if isinstance(a, IntType) and isinstance(b, IntType):
            return True
        return same_family(a, b)

    # ---- comparisons and arithmetic
    def ev_cmp(self, t, env):
        a = self.ev(t.children[0], env)
        op = str(t.children[1].children[0])
        b = self.ev(t.children[2], env)
        if a is ERR or b is ERR:
            return ERR
        return self.compare(op, a, b, t)

    def compare(self, op: str, a, b, t):
        """``a op b`` as a formula: booleans as <->/^, conditional terms distributed, constants
        folded, linear integer terms kept symbolic (structuredslugs arithmetic), variables of one
        encoding compared directly, anything else expanded over the variables' domains."""
        if isinstance(a, SetVal) or isinstance(b, SetVal):
            return self.error(self.pos(t), f"cannot compare sets with '{op}' (use 'in' for membership)")
        if isinstance(a, fm.Node) or isinstance(b, fm.Node):
            if not (isinstance(a, fm.Node) and isinstance(b, fm.Node)):
                other = b if isinstance(a, fm.Node) else a
                return self.error(self.pos(t), f"cannot compare a formula with {_describe(other)}")
            if op == "=":
                return fm.iff(a, b)
            if op == "!=":
                return fm.xor(a, b)
            return self.error(self.pos(t), f"'{op}' needs integers; booleans only have = and !=")
        if isinstance(a, CasesT):
            return _guarded((g, self.compare(op, x, b, t)) for g, x in a.cases)
        if isinstance(b, CasesT):
            return _guarded((g, self.compare(op, a, x, t)) for g, x in b.cases)
        a, b = self.resolve_enums(a, b, t)
        if a is ERR or b is ERR:
            return ERR
        ta, tb = a.type, b.type
        if isinstance(ta, EnumType) and isinstance(tb, EnumType) and ta is not tb:
            return self.compare_enums(op, a, b, t)
        if not self.compatible(ta, tb):
            return self.error(self.pos(t), f"cannot compare {ta.describe()} with {tb.describe()}")
        if op not in ("=", "!=") and not isinstance(ta, IntType):
            return self.error(self.pos(t), f"'{op}' needs integers; {ta.describe()} values only have = and !=")
        if isinstance(a, Const) and isinstance(b, Const):
            return fm.const(_cmp_values(op, a.value, b.value))
        if op in ("=", "!="):
            for x, y in ((a, b), (b, a)):
                if isinstance(x, VarT) and isinstance(y, Const) and y.literal is not None \
                        and x.var.encode(y.value) is None:
                    return self.error(y.literal, f"{_value_text(y)} is not a value of '{x.var.name}' "
                                                 f"({_domain_text(x.var)})")
        if isinstance(ta, IntType):
            la, lb = self.linear(a), self.linear(b)
            if la is not None and lb is not None:
                terms: dict = {}
                bounds = {}
                for lin, sign in ((la, 1), (lb, -1)):
                    for k, (info, coef) in lin.terms.items():
                        terms[k] = terms.get(k, 0) + sign * coef
                        bounds[k] = (info.lo, info.hi)
                c = la.const - lb.const
                if isinstance(c, int) or Fraction(c).denominator == 1:
                    return fm.compare(op, terms, int(c), bounds)
        else:
            if isinstance(a, Const):
                a, b = b, a
            if isinstance(a, VarT) and isinstance(b, Const):
                enc = a.var.encode(b.value)
                if enc is None:
                    return fm.const(op == "!=")
                return fm.compare(op, {a.key: 1}, -enc, {a.key: (a.var.lo, a.var.hi)})
            if isinstance(a, VarT) and isinstance(b, VarT) and a.var.values == b.var.values:
                return fm.compare(op, {a.key: 1, b.key: -1} if a.key != b.key else {}, 0,
                                  {a.key: (a.var.lo, a.var.hi), b.key: (b.var.lo, b.var.hi)})
        vars_ = self.term_vars(a, b)
        fa, fb = self.leaf(a, vars_), self.leaf(b, vars_)
        return self.enumerate(vars_, lambda vals: _cmp_values(op, fa(vals), fb(vals)), t)

    def compare_enums(self, op: str, a, b, t):
        """``a op b`` for values of two different enumerations (docs/language.md, "Comparing
        enumerations"): they are compared by value name, so ``nav = d`` with ``nav : {stop,
        north, ...}`` and ``d : Dir = {north, ...}`` holds when both are ``north``; a name only
        one of them has equals nothing of the other.  Only ``=`` and ``!=``, and only when
        the two share at least one name (else the comparison is surely a mistake)."""
        ta, tb = a.type, b.type
        if not set(ta.values) & set(tb.values):
            return self.error(self.pos(t), f"cannot compare {ta.describe()} with {tb.describe()}: "
                                           "they share no value name")
        if op not in ("=", "!="):
            return self.error(self.pos(t), f"'{op}' needs integers; enumeration values only have = and !=")
        if isinstance(a, Const) and isinstance(b, Const):
            return fm.const(_cmp_values(op, ta.values[a.value], tb.values[b.value]))
        for x, y in ((a, b), (b, a)):
            if isinstance(y, Const):  # the constant's name in the other enumeration
                name = y.type.values[y.value]
                if name not in x.type.values:
                    return fm.const(op == "!=")
                return self.compare(op, x, Const(x.type, x.type.values.index(name), literal=y.literal), t)
        vars_ = self.term_vars(a, b)
        fa, fb = self.leaf(a, vars_), self.leaf(b, vars_)
        na, nb = ta.values, tb.values
        return self.enumerate(vars_, lambda vals: _cmp_values(op, na[fa(vals)], nb[fb(vals)]), t)

    def resolve_enums(self, a, b, t):
        """Resolve an enum value name shared by several enumerations from the other operand."""
        for x, y in ((a, b), (b, a)):
            if isinstance(x.type, AmbiguousEnum):
                if isinstance(y.type, EnumType):
                    idx = x.type.resolve(y.type)
                    if idx is None:
                        self.error(x.literal or self.pos(t), f"'{x.type.name}' is not a value of {y.type.describe()}")
                        return ERR, ERR
                    fixed = Const(y.type, idx, literal=x.literal)
                    return (fixed, b) if x is a else (a, fixed)
                if isinstance(y.type, AmbiguousEnum):
                    self.error(self.pos(t), f"cannot tell which enumeration '{x.type.name}' and "
                                            f"'{y.type.name}' belong to")
                    return ERR, ERR
                self.error(self.pos(t), f"cannot compare enum value '{x.type.name}' with {y.type.describe()}")
                return ERR, ERR
        return a, b

    def linear(self, v) -> LinT | None:
        if isinstance(v, Const) and isinstance(v.type, IntType):
            return LinT({}, v.value)
        if isinstance(v, VarT) and isinstance(v.type, IntType):
            return LinT({v.key: (v.var, 1)}, 0)
        if isinstance(v, LinT):
            return v
        return None

    def int_term(self, v, t):
        if v is ERR:
            return ERR
        if isinstance(v, Term) and isinstance(v.type, IntType):
            return v
        return self.error(self.pos(t), f"expected an integer, found {_describe(v)}")

    def arith(self, t, env, sign: int):
        a = self.ev(t.children[0], env)
        b = self.ev(t.children[1], env)
        if a is ERR or b is ERR:
            return ERR
        if isinstance(a, SetVal) and isinstance(b, SetVal):
            if not same_family(a.elem, b.elem) and a.values and b.values:
                return self.error(self.pos(t), "cannot combine sets of different kinds")
            if sign > 0:
                return SetVal(a.elem, tuple(dict.fromkeys(a.values + b.values)))
            drop = set(b.values)
            return SetVal(a.elem, tuple(v for v in a.values if v not in drop))
        a, b = self.int_term(a, t.children[0]), self.int_term(b, t.children[1])
        if a is ERR or b is ERR:
            return ERR
        return self.combine(a, b, sign)

    def combine(self, a, b, sign: int):
        """``a + b`` (sign 1) or ``a - b`` (sign -1) of integer terms."""
        if isinstance(a, CasesT):
            return CasesT(a.type, tuple((g, self.combine(x, b, sign)) for g, x in a.cases))
        if isinstance(b, CasesT):
            return CasesT(b.type, tuple((g, self.combine(a, x, sign)) for g, x in b.cases))
        lo = a.type.lo + (b.type.lo if sign > 0 else -b.type.hi)
        hi = a.type.hi + (b.type.hi if sign > 0 else -b.type.lo)
        ty = IntType(lo, hi)
        if isinstance(a, Const) and isinstance(b, Const):
            v = a.value + sign * b.value
            return Const(IntType(v, v), v)
        la, lb = self.linear(a), self.linear(b)
        if la is not None and lb is not None:
            terms = dict(la.terms)
            for k, (info, coef) in lb.terms.items():
                old = terms.get(k, (info, 0))[1]
                terms[k] = (info, old + sign * coef)
            return LinT({k: v for k, v in terms.items() if v[1] != 0}, la.const + sign * lb.const, ty)
        vars_ = self.term_vars(a, b)
        fa, fb = self.leaf(a, vars_), self.leaf(b, vars_)
        return OpaqueT(ty, vars_, lambda *vals: fa(vals) + sign * fb(vals))

    def ev_mul(self, t, env):
        return self.product(t, env, "*")

    def ev_div(self, t, env):
        return self.product(t, env, "/")

    def ev_mod(self, t, env):
        return self.product(t, env, "mod")

    def product(self, t, env, op: str):
        """``a * b`` (one side a constant keeps a linear term linear), ``a / k`` (integer
        division rounding down) and ``a mod k`` (result in 0..k-1) for a positive constant k;
        over variables they are expanded over the variables' domains when compared."""
        a = self.int_term(self.ev(t.children[0], env), t.children[0])
        b = self.int_term(self.ev(t.children[1], env), t.children[1])
        if a is ERR or b is ERR:
            return ERR
        if op != "*":
            if not (isinstance(b, Const) and b.value == int(b.value) and b.value > 0):
                return self.error(self.pos(t.children[1]), f"the right side of '{op}' must be a positive "
                                                           "integer constant")
            k = int(b.value)
            fn = (lambda x: x // k) if op == "/" else (lambda x: x % k)
            ty = IntType(0, k - 1) if op == "mod" else IntType(a.type.lo // k, a.type.hi // k)
            return self.map_term(a, fn, ty)
        if isinstance(a, Const) and isinstance(b, Const):
            return Const(IntType(a.value * b.value, a.value * b.value), a.value * b.value)
        if isinstance(a, Const):
            a, b = b, a
        if isinstance(b, Const) and Fraction(b.value).denominator == 1:
            k = int(b.value)
            lo, hi = sorted((a.type.lo * k, a.type.hi * k))
            lin = self.linear(a)
            if lin is not None:
                return LinT({key: (info, coef * k) for key, (info, coef) in lin.terms.items() if coef * k},
                            lin.const * k, IntType(lo, hi))
            return self.map_term(a, lambda x: x * k, IntType(lo, hi))
        if isinstance(a, CasesT):
            return CasesT(a.type, tuple((g, self.product_terms(x, b)) for g, x in a.cases))
        if isinstance(b, CasesT):
            return CasesT(b.type, tuple((g, self.product_terms(a, x)) for g, x in b.cases))
        return self.product_terms(a, b)

    def product_terms(self, a, b):
        corners = [x * y for x in (a.type.lo, a.type.hi) for y in (b.type.lo, b.type.hi)]
        vars_ = self.term_vars(a, b)
        fa, fb = self.leaf(a, vars_), self.leaf(b, vars_)
        return OpaqueT(IntType(min(corners), max(corners)), vars_, lambda *vals: fa(vals) * fb(vals))

    def map_term(self, a, fn, ty):
        if isinstance(a, Const):
            v = fn(a.value)
            return Const(IntType(v, v), v)
        if isinstance(a, CasesT):
            return CasesT(ty, tuple((g, self.map_term(x, fn, ty)) for g, x in a.cases))
        vars_ = self.term_vars(a)
        f = self.leaf(a, vars_)
        return OpaqueT(ty, vars_, lambda *vals: fn(f(vals)))

    def ev_add(self, t, env):
        return self.arith(t, env, 1)

    def ev_sub(self, t, env):
        return self.arith(t, env, -1)

    def ev_minus(self, t, env):
        a = self.int_term(self.ev(t.children[0], env), t.children[0])
        if a is ERR:
            return ERR
        value = self.combine(Const(IntType(0, 0), 0), a, -1)
        if isinstance(a, Const) and a.literal is not None:
            value.literal = self.pos(t)
        return value

    # ---- calls: built-ins and parameterised defines
    def define_argument(self, a, env):
        """The value of call argument ``a``; a bare belief name becomes a :class:`BeliefRef`, so a
        define can state a rule once and be applied to each obstacle (``clear_of(obstacle)``):
        inside the body the parameter is usable only as the first argument of a belief predicate."""
        if isinstance(a, Tree) and a.data == "name":
            name = str(a.children[0])
            sym = self.globals.get(name)
            if name not in env and sym is not None and sym.kind == "belief":
                return BeliefRef(name)
        return self.ev(a, env)

    def ev_call(self, t, env):
        name_tok = t.children[0]
        name = str(name_tok)
        if name in _BELIEF_PREDICATES and name not in env and name not in self.globals:
            from compiler.frontend.beliefs import predicate

            return predicate(self, name, list(t.children[1:]), t, env)
        args = [self.define_argument(a, env) for a in t.children[1:]]
        if name in env:
            return self.error(self.pos(name_tok), f"'{name}' is not a function")
        sym = self.globals.get(name)
        if sym is None:
            if name in BUILTINS:
                if ERR in args:
                    return ERR
                return self.builtin(name, args, t)
            return self.error(self.pos(name_tok), f"unknown function '{name}'" +
                              self.suggest(name, ("define",)))
        if sym.kind != "define" or sym.params is None:
            return self.error(self.pos(name_tok), f"'{name}' is not a parameterised define")
        if len(args) != len(sym.params):
            return self.error(self.pos(name_tok), f"'{name}' takes {len(sym.params)} argument(s), "
                                                  f"{len(args)} given")
        # An argument that is ERR (an error already reported, or an unknown value while a
        # quantifier filter is tried early) is passed on: the body may not need it, as in
        # `adjacent(c, n) & ...` when adjacent(c, n) is false; otherwise the result is ERR.
        if name in self.expanding:
            return self.error(sym.pos, f"cyclic define: '{name}' uses itself")
        key = _memo_key(name, args)
        hit = self._memo_lookup(name, args, key)
        if hit is not None:
            value, uses = hit
            for k, v in uses.items():
                self.uses.setdefault(k, v)
            return value
        # A call with unknown (ERR) arguments, as tried by `bindings` before the names are
        # bound, is remembered under a wildcard key when it still gives a constant: see
        # _memo_lookup.
        wild = (_memo_key(name, args, unknown_ok=True)
                if key is None and any(a is ERR for a in args) else None)
        self.expanding.append(name)
        saved, saved_uses = self.path, self.uses
        self.path = sym.path
        if key is not None or wild is not None:
            self.uses = {}
        mark = len(self.diags)
        self.define_depth += 1
        value = self.ev(sym.node, dict(zip(sym.params, args)))
        self.define_depth -= 1
        if key is not None:
            for k, v in self.uses.items():
                saved_uses.setdefault(k, v)
            self.call_memo[key] = (value, self.uses)
        elif wild is not None:
            for k, v in self.uses.items():
                saved_uses.setdefault(k, v)
            if (value is fm.TRUE or value is fm.FALSE) and len(self.diags) == mark:
                self.call_memo[wild] = (value, self.uses)
                mask = tuple(a is ERR for a in args)
                self.wild_masks.setdefault(name, set()).add(mask)
        self.path, self.uses = saved, saved_uses
        self.expanding.pop()
        return value

    def _memo_lookup(self, name: str, args: list, key):
        """The remembered ``(value, uses)`` of a define call, or None.

        First the exact ``key``; then every wildcard key of ``name`` recorded so far: a call
        whose arguments at some positions were unknown (ERR) and that still evaluated to
        TRUE or FALSE without an error. ERR propagates through every operation (the same
        fact :meth:`bindings` relies on to skip loops), so such a body never read those
        arguments, and the constant holds for any values there. This is what makes
        ``exists n in free where step(c, n, d)`` cheap once ``step(c, n, ?)`` is known false."""
        memo = self.call_memo
        if key is not None:
            hit = memo.get(key)
            if hit is not None:
                return hit
        masks = self.wild_masks.get(name)
        if masks and key is not None:
            for mask in masks:
                wild = tuple(_UNKNOWN if m else part for m, part in zip((False,) + mask, key))
                hit = memo.get(wild)
                if hit is not None:
                    return hit
        return None

# ---------------------------------------------------------------------- helpers
#: Stands for an unknown (ERR) argument in a wildcard memo key (see Checker._memo_lookup).
_UNKNOWN = ("unknown",)


def _memo_key(name: str, args: list, unknown_ok: bool = False) -> tuple | None:
    """A cache key for a define call, when every argument has a value-based identity: a
    compile-time value, a formula (hash-consed) or a variable reference. The call is then a
    pure function of the key. Other terms (sums, conditional or expanded terms) give None.
    With ``unknown_ok`` an ERR argument becomes :data:`_UNKNOWN` (a wildcard key)."""
    parts: list = [name]
    for a in args:
        if unknown_ok and a is ERR:
            parts.append(_UNKNOWN)
        elif isinstance(a, fm.Node):
            parts.append(a)
        elif isinstance(a, Const) and not isinstance(a.type, AmbiguousEnum):
            parts.append((id(a.type) if not isinstance(a.type, IntType) else "int", a.value))
        elif isinstance(a, VarT):
            parts.append(("var", a.var.name, a.primed))
        elif isinstance(a, BeliefRef):
            parts.append(("belief", a.name))
        else:
            return None
    return tuple(parts)


def _mentions(tree, names: set) -> bool:
    """Does ``tree`` contain a NAME token among ``names``?"""
    if not names:
        return False
    stack = [tree]
    while stack:
        n = stack.pop()
        if isinstance(n, Token):
            if n.type == "NAME" and str(n) in names:
                return True
        elif isinstance(n, Tree):
            stack.extend(n.children)
    return False


def _guarded(pairs) -> fm.Node | _Err:
    """``|(guard & value)`` over (guard, formula) pairs; ERR if any value is ERR."""
    parts = []
    for g, v in pairs:
        if v is ERR:
            return ERR
        parts.append(fm.conj((g, v)))
    return fm.disj(parts)


def _has_temporal(t) -> bool:
    stack = [t]
    while stack:
        n = stack.pop()
        if isinstance(n, Tree):
            if n.data in _TEMPORAL:
                return True
            stack.extend(n.children)
    return False


def _is_constant(v) -> bool:
    return v is fm.TRUE or v is fm.FALSE or isinstance(v, (Const, SetVal))


def _cmp_values(op: str, a, b) -> bool:
    if op == "=":
        return a == b
    if op == "!=":
        return a != b
    if op == "<":
        return a < b
    if op == "<=":
        return a <= b
    if op == ">":
        return a > b
    return a >= b


def _value_text(c: Const) -> str:
    if isinstance(c.type, CellType):
        return f"cell {c.type.grid.grid.value_name(c.value)}"
    if isinstance(c.type, EnumType):
        return f"'{c.type.values[c.value]}'"
    return str(c.value)


def _domain_text(info: VarInfo) -> str:
    ty = info.type
    if isinstance(ty, IntType):
        return f"range {info.values[0]}..{info.values[-1]}"
    if isinstance(ty, CellType):
        return f"{len(info.values)} cells of {ty.map_name}"
    return ty.describe()




def check_file(path: str | Path, display: str | None = None):
    """Check ``.ltl`` file ``path`` (and its imports); returns ``(checker, StructuredSpec)`` or
    raises SpecError with every diagnostic (sources attached for carets)."""
    from compiler.structured import Clause, StructuredSpec, Variable

    display = display or str(path)
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, RECURSION_LIMIT))
    try:
        return _check_file(path, display)
    except RecursionError:
        raise SpecError([Diagnostic(display, 1, 1, "the spec nests expressions too deeply to compile "
                                                   f"(more than about {RECURSION_LIMIT // 8} levels)")]) from None
    finally:
        sys.setrecursionlimit(limit)


def _check_file(path, display: str):
    from compiler.structured import Clause, StructuredSpec, Variable

    ck = Checker()
    ck.load(str(path), display, (), None)
    if ck.syntax_failed or ck.diags:
        raise SpecError(sorted(set(ck.diags)), ck.sources)
    ck.register()
    if ck.broken_maps:
        raise SpecError(sorted(set(ck.diags)), ck.sources)
    ck.finish_maps()
    ck.declare_variables()
    ck.check_unused()
    from compiler.frontend.beliefs import expand_beliefs
    expand_beliefs(ck)
    ck.check_clauses()
    if ck.diags:
        raise SpecError(sorted(set(ck.diags)), ck.sources)
    spec = StructuredSpec(name=ck.spec_name or Path(display).stem)
    for info in ck.variables:
        kind = "bool" if info.type is BOOL else "int"
        var = Variable(info.name, kind, info.lo if kind == "int" else 0, info.hi if kind == "int" else 1,
                       dict(info.value_names))
        (spec.inputs if info.owner == "env" else spec.outputs).append(var)
    for section, text, origin in ck.raw_clauses:
        spec.section(section).append(Clause(text, origin))
    for out in ck.clauses:
        if out.node is fm.TRUE:
            continue
        spec.section(out.section).append(Clause(fm.render(out.node, ck.render_cache), out.origin))
    return ck, spec
