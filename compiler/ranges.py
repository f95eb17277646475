"""Comparisons of an integer variable with a constant outside its range.

SLUGS's structuredslugs compiler turns ``x = 9`` for ``x: 0...5`` into FALSE (no encoding of
``x`` has the value 9) without a word, and so does the lowering here (it is the exact
meaning). Such a clause is almost always a typo or a stale range, and a FALSE guarantee or
assumption changes the verdict silently, so :func:`out_of_range_constants` names each one.
The ``.ltl`` frontend rejects them outright (tests/flawed_specs/constant_out_of_range.ltl).
"""

from __future__ import annotations

import re

from compiler.diagnostics import Diagnostic
from compiler.structured import SECTIONS, FormulaError, Scope, StructuredSpec, parse_formula, parsed_trees

_FLIP = {"=": "=", "!=": "!=", "<": ">", "<=": ">=", ">": "<", ">=": "<="}
_HOLDS = {"=": lambda a, b: a == b, "!=": lambda a, b: a != b, "<": lambda a, b: a < b,
          "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b}


def _comparisons(tree):
    """Every ``("cmp", op, ("i", var, primed), ("n", value))`` node of ``tree`` (either side),
    as ``(op as if the variable were on the left, variable, primed, value)``."""
    stack = [tree]
    while stack:
        n = stack.pop()
        tag = n[0]
        if tag in ("&", "|", "^"):
            stack.extend(n[1])
        elif tag in ("!", "->", "<->"):
            stack.extend(n[1:])
        elif tag == "cmp":
            op, a, b = n[1], n[2], n[3]
            if a[0] == "i" and b[0] == "n":
                yield op, a[1], a[2], b[1]
            elif a[0] == "n" and b[0] == "i":
                yield _FLIP[op], b[1], b[2], a[1]


def _column(text: str, name: str, primed: bool, value: int) -> int:
    """0-based offset of the constant in ``name op value`` or ``value op name`` in ``text``
    (0 when it cannot be found)."""
    var = re.escape(name) + ("'" if primed else r"(?!')")
    op = r"\s*(?:!=|<=|>=|=|<|>)\s*"
    num = r"(?<![\w.])" + re.escape(str(value)) + r"(?![\w.])"
    m = re.search(r"(?<![\w.@])" + var + op + "(" + num + ")", text)
    if m:
        return m.start(1)
    m = re.search("(" + num + ")" + op + var, text)
    return m.start(1) if m else 0


def out_of_range_constants(spec: StructuredSpec) -> list[Diagnostic]:
    """Warnings (severity ``warning``) for every comparison of an integer variable with a
    constant outside its declared range, located at the constant (the clause's origin for
    generated clauses), saying what the comparison reduces to."""
    out: list[Diagnostic] = []
    scope = Scope(spec.inputs, spec.outputs)
    trees = parsed_trees(spec)
    for sec in SECTIONS:
        for clause in spec.section(sec):
            tree = trees.get((sec, clause.text))
            if tree is None:
                try:
                    tree = parse_formula(clause.text, scope, sec)
                except FormulaError:
                    continue  # an error the lowering reports
            for op, var, primed, value in _comparisons(tree):
                if var.lo <= value <= var.hi:
                    continue
                outcomes = {_HOLDS[op](x, value) for x in (var.lo, var.hi)}
                meaning = ("always true" if outcomes == {True} else "always false") if len(outcomes) == 1 else "?"
                shown = var.name + ("'" if primed else "")
                path, line, col = clause.origin or (f"<{spec.name}>", 1, 1)
                offset = _column(clause.text, var.name, primed, value) if clause.origin else 0
                out.append(Diagnostic(path, line, col + offset,
                                      f"{value} is outside the range {var.lo}...{var.hi} of {shown}, so "
                                      f"`{shown} {op} {value}` is {meaning} (SLUGS compiles it so without a word)",
                                      "warning"))
    return out
