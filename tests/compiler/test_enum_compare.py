"""Comparing values of two enumerations that share value names (docs/language.md, "Comparing
enumerations"): ``nav = d`` holds exactly when both have the same name; checked by evaluating
the compiled formula on every pair of values against name equality computed here."""

from __future__ import annotations

import itertools

import pytest

from compiler.api import compile_spec
from compiler.diagnostics import SpecError
from compiler.structured import Scope, evaluate, parse_formula

HEAD = """spec enums
type Dir = {north, east, south, west}
sys nav : {stop, north, east, south, west}
sys d : Dir
"""
NAV = ("stop", "north", "east", "south", "west")
DIR = ("north", "east", "south", "west")


def _compiled(tmp_path, body: str):
    path = tmp_path / "enums.ltl"
    path.write_text(HEAD + body)
    return compile_spec(path)


def _truth_table(compiled):
    s = compiled.structured
    scope = Scope(s.inputs, s.outputs)
    (clause,) = s.sys_trans
    tree = parse_formula(clause.text, scope, "SYS_TRANS")
    code = {v.name: {name: k for k, name in v.value_names.items()} for v in s.outputs}
    out = {}
    for a, b in itertools.product(NAV, DIR):
        values = {"nav": code["nav"][a], "d": code["d"][b]}
        values.update({f"{k}'": v for k, v in values.items()})
        out[a, b] = bool(evaluate(tree, values, scope))
    return out


@pytest.mark.parametrize("op, expected", [("=", lambda a, b: a == b), ("!=", lambda a, b: a != b)])
def test_variables_of_two_enumerations_compare_by_value_name(tmp_path, op, expected):
    table = _truth_table(_compiled(tmp_path, f"guarantee always nav {op} d\n"))
    assert table == {(a, b): expected(a, b) for a, b in itertools.product(NAV, DIR)}


def test_a_bound_value_of_the_other_enumeration_is_translated(tmp_path):
    # `forall e in Dir: nav = e -> d = e` -- each e is a Dir constant compared with nav
    table = _truth_table(_compiled(tmp_path, "guarantee always forall e in Dir: nav = e -> d = e\n"))
    assert table == {(a, b): a == "stop" or a == b for a, b in itertools.product(NAV, DIR)}


def test_enumerations_without_a_shared_name_and_ordering_are_errors(tmp_path):
    with pytest.raises(SpecError) as exc:
        _compiled(tmp_path, "type Side = {left, right}\nsys s : Side\nguarantee always s = d\n")
    assert "they share no value name" in exc.value.render()
    with pytest.raises(SpecError) as exc:
        _compiled(tmp_path, "guarantee always nav < d\n")
    assert "enumeration values only have = and !=" in exc.value.render()
