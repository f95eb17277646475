"""The GR(1) fragment (docs/language.md, *Clauses*; paper Sec. IV-C; SLUGS's sections).

:class:`ClauseChecker` reads each ``assume``/``guarantee`` statement, splits it into GR(1)
clauses by the shape of the top of its tree (``initially F``/``F``, ``always F``, ``always
eventually F``; ``forall`` and ``&`` over such clauses split, every other temporal operator is
reported), evaluates each clause with the :class:`.evaluator.Evaluator` it is given, checks
which variables (and next values) each section may mention, and collects the clauses
(:class:`.common.ClauseOut`) and the always-false warnings. It reads the spec's variables and
the first use of each variable (``EvalState.uses``, filled by evaluation) for the locations.
"""

from __future__ import annotations

from lark import Tree

from compiler.diagnostics import Diagnostic
from compiler.frontend import formula as fm
from compiler.frontend.common import ClauseOut, Pos
from compiler.frontend.evaluator import Evaluator
from compiler.frontend.quantifiers import bindings
from compiler.frontend.types import ERR, VarInfo

_TEMPORAL = ("always", "eventually", "initially")


class ClauseChecker:
    """Checking the clauses of one spec: ``evaluator`` (with its report and state),
    ``variables`` (owners for the section rules). Results: ``clauses``, ``warnings``."""

    def __init__(self, evaluator: Evaluator, variables: list[VarInfo]) -> None:
        self.evaluator = evaluator
        self.report = evaluator.report
        self.state = evaluator.state
        self.variables = variables
        self.clauses: list[ClauseOut] = []
        self.warnings: list[Diagnostic] = []

    def check(self, items: list[tuple[str, Tree]]) -> None:
        """Evaluate every assume/guarantee of ``items``, split into GR(1) clauses, check the
        section rules; appends to ``clauses`` and ``warnings``."""
        for path, item in items:
            if item.data != "clause":
                continue
            self.report.path = path
            role = item.children[0].data
            for kind, tree, env, where in self.clause_parts(item.children[1], {}, self.report.pos(item)):
                self.state.uses = {}
                value = self.evaluator.ev(tree, env)
                node = self.evaluator.terms.as_formula(value, tree)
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
                for env2 in bindings(tree, env, self.evaluator.ev, self.report):
                    yield from self.clause_parts(tree.children[-1], env2, where)
                return
            if kind in ("exists", "disj") and _has_temporal(tree):
                what = "'exists'" if kind == "exists" else "'|'"
                self.report.error(self.report.pos(tree), f"{what} over temporal clauses is not GR(1) (GR(1) conjoins "
                                  "clauses); move it inside: 'always eventually (A | B)', "
                                  "'always eventually (exists x in D: F)'")
                return
            if kind == "conj" and _has_temporal(tree):
                for sub in tree.children:
                    yield from self.clause_parts(sub, env, self.report.pos(sub))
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
                    self.report.error(self.report.pos(tree), "'eventually always' (persistence) is not GR(1); a GR(1) "
                                      "clause is 'initially F', 'always F' or 'always eventually F'")
                else:
                    self.report.error(self.report.pos(tree), "'eventually' without 'always' is not GR(1): a goal must "
                                      "recur; write 'always eventually F'")
                return
        yield "INIT", tree, env, where

    def section_ok(self, section: str, node: fm.Node, where: Pos, role: str) -> bool:
        """Check SLUGS's rules for which variables (and next values) ``section`` may mention;
        report each violation at the variable's first use in the clause."""
        ok = True
        owners = {v.name: v.owner for v in self.variables}
        for name, primed in sorted(fm.variables(node)):
            at = self.state.uses.get(name, where)
            owner = owners.get(name)
            if section.endswith("INIT") and primed:
                self.report.error(at, f"next value of '{name}' in an initial condition: 'initially' clauses "
                                  "describe the first state only")
                ok = False
            elif section == "ENV_INIT" and owner == "sys":
                self.report.error(at, f"system variable '{name}' in an environment initial condition: "
                                  "'assume initially' may only mention environment variables")
                ok = False
            elif section == "ENV_TRANS" and owner == "sys" and primed:
                self.report.error(at, f"next value of system variable '{name}' in an environment assumption: "
                                  "the environment moves first, so 'assume always' may only use next() "
                                  "of environment variables")
                ok = False
        return ok


def _has_temporal(t) -> bool:
    stack = [t]
    while stack:
        n = stack.pop()
        if isinstance(n, Tree):
            if n.data in _TEMPORAL:
                return True
            stack.extend(n.children)
    return False
