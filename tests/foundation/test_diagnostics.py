"""Located diagnostics render as ``file:line:col: error: msg`` plus line and caret."""

from compiler.diagnostics import Diagnostic, SpecError


def test_render_puts_caret_under_column():
    source = "system x : 0..3\nguarantee always x = 7\n"
    d = Diagnostic("m.ltl", 2, 22, "constant 7 is outside 0..3")
    headline, shown, caret = d.render(source).splitlines()
    assert headline == "m.ltl:2:22: error: constant 7 is outside 0..3"
    assert shown.strip() == "guarantee always x = 7"
    # the caret sits under the offending character of the shown line
    assert shown[caret.index("^")] == "7"


def test_render_without_source_or_past_end_is_one_line():
    d = Diagnostic("m.ltl", 9, 1, "oops")
    assert d.render() == "m.ltl:9:1: error: oops"
    assert d.render("one line\n") == "m.ltl:9:1: error: oops"


def test_spec_error_reports_all_in_order():
    errs = SpecError([Diagnostic("b.ltl", 1, 1, "second"), Diagnostic("a.ltl", 3, 2, "first")])
    assert [d.message for d in errs.diagnostics] == ["first", "second"]
    assert errs.render().splitlines() == ["a.ltl:3:2: error: first", "b.ltl:1:1: error: second"]
