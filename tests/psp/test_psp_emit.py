"""The generated keyframe-policy fragment (Sec. V; imported by specs/action.ltl)."""

from __future__ import annotations

import importlib.util

import pytest

from psp.cli import figures_main, policy_main
from psp.constants import OMEGA
from psp.emit import HORIZON, SITUATIONS, analyse, render
from psp.keyframe import ApexState, DiscreteAction, Foot, HeadingChange, StepHeight, StepLength
from psp.policy import KeyframePolicy

C7_VARIABLES = """
sys heading : 0..15
sys stance : {left, right}
sys heading_change : {left, none, right}
sys step_length : {small, medium, large}
sys step_height : {down2, down1, flat, up1, up2}
sys stop : bool
"""


@pytest.fixture(scope="module")
def analysis():
    return analyse()


@pytest.fixture(scope="module")
def text(analysis):
    return render(analysis)


def test_committed_fragment_equals_a_fresh_emit(repo, text):
    committed = (repo / "specs" / "generated" / "keyframe_policy.ltl").read_text(encoding="utf-8")
    assert committed == text, "run `gaitkeeper policy --emit specs/generated/keyframe_policy.ltl`"


def test_emit_is_deterministic(text):
    assert render(analyse.__wrapped__()) == text


def test_fragment_declares_nothing_and_defines_the_c7_names(text):
    statements = [ln.split()[0] for ln in text.splitlines() if ln and not ln.startswith((" ", "#"))]
    assert set(statements) == {"define"}
    assert "define keyframe_policy_ok =" in text and "define keyframe_initial_ok =" in text


def _sit(hclass, stance, prev="none", standing=False):
    return (hclass, Foot(stance), HeadingChange(prev), standing)


def test_def_3_2_turning_rules_are_derived(analysis):
    al = analysis.allowed
    flat = StepHeight.FLAT
    # first step of a turn from straight walking at a cardinal heading (Eqs. (9)-(10)):
    # towards the stance foot with a small step; the away-first turn is not viable here
    assert (HeadingChange.LEFT, StepLength.SMALL, flat, False) in al[_sit(0, "left")]
    assert (HeadingChange.RIGHT, StepLength.SMALL, flat, False) in al[_sit(0, "right")]
    for length in StepLength:
        assert (HeadingChange.LEFT, length, flat, False) not in al[_sit(0, "right")]
        assert (HeadingChange.LEFT, length, flat, False) not in al[_sit(0, "left")] or length is StepLength.SMALL
    # the next step of the left turn (now on the right foot, steering away from it) is large
    assert (HeadingChange.LEFT, StepLength.LARGE, flat, False) in al[_sit(1, "right", "left")]
    assert (HeadingChange.LEFT, StepLength.SMALL, flat, False) not in al[_sit(1, "right", "left")]
    # straight walking and stopping at cardinal headings stay allowed
    for foot in ("left", "right"):
        assert (HeadingChange.NONE, StepLength.LARGE, flat, False) in al[_sit(0, foot)]
        assert (HeadingChange.NONE, StepLength.MEDIUM, flat, True) in al[_sit(0, foot)]


def test_every_allowed_action_is_viable_from_every_reachable_state(analysis):
    """Sampled re-check with the one-decision API, and closure: every allowed action from every
    reachable state leads to a state that is itself in the reachable set."""
    policy = KeyframePolicy(v_target=analysis.v_target)
    checked = 0
    for sit in SITUATIONS:
        _h, stance, _p, standing = sit
        for v, a in analysis.reachable[sit][::11]:
            state = ApexState(v, 0.8, 0.0, stance.lateral_sign * a)
            for hc, length, height, stop in analysis.allowed[sit][::7]:
                dec = policy.decide_discrete(state, DiscreteAction(stance, hc, length, height, stop))
                assert dec.ok, (sit, (v, a), hc, length, height, stop, dec.reason)
                checked += 1
    assert checked > 100
    # the reachable set closed: more than a start, a ramp to cruising speed and a 90-degree turn
    assert 9 <= analysis.depth < HORIZON


def test_fragment_compiles_with_the_compiler(tmp_path, text):
    if importlib.util.find_spec("compiler.api") is None:
        pytest.skip("the compiler has not landed")
    from compiler.api import compile_spec

    (tmp_path / "generated").mkdir()
    (tmp_path / "generated" / "keyframe_policy.ltl").write_text(text, encoding="utf-8")
    spec = tmp_path / "harness.ltl"
    spec.write_text('spec harness\nimport "generated/keyframe_policy.ltl"\n' + C7_VARIABLES
                    + "guarantee initially keyframe_initial_ok\nguarantee always keyframe_policy_ok\n",
                    encoding="utf-8")
    compiled = compile_spec(spec)
    assert compiled.slugsin_text.strip()
    assert any(v["name"] == "heading" for v in compiled.symbols["variables"])



def test_compiled_fragment_allows_exactly_the_analysed_actions(tmp_path, analysis, text):
    """Round trip through the compiler: the compiled ``keyframe_policy_ok``, evaluated in the
    compiler's reference semantics (compiler.structured.evaluate), allows an action in a
    situation exactly when the viability analysis allows it there (every situation, every
    heading of its class, every discrete action)."""
    if importlib.util.find_spec("compiler.api") is None:
        pytest.skip("the compiler has not landed")
    from compiler.api import compile_spec
    from compiler.structured import Scope, evaluate, parse_formula

    from psp.emit import _HEADINGS_OF_CLASS, ALL_COMBOS

    (tmp_path / "generated").mkdir()
    (tmp_path / "generated" / "keyframe_policy.ltl").write_text(text, encoding="utf-8")
    spec = tmp_path / "harness.ltl"
    spec.write_text('spec harness\nimport "generated/keyframe_policy.ltl"\n' + C7_VARIABLES
                    + "guarantee always keyframe_policy_ok\n", encoding="utf-8")
    st = compile_spec(spec).structured
    variables = list(st.inputs) + list(st.outputs)
    scope = Scope(list(st.inputs), list(st.outputs))
    trees = [parse_formula(c.text, scope, "SYS_TRANS") for c in st.sys_trans]
    code = {v.name: {name: k for k, name in v.value_names.items()} for v in variables}
    verdicts = {True: 0, False: 0}
    for sit in SITUATIONS:
        hclass, stance, prev, standing = sit
        allowed = set(analysis.allowed[sit]) if analysis.reachable[sit] else set()
        for heading in _HEADINGS_OF_CLASS[hclass]:
            for combo in ALL_COMBOS:
                hc, length, height, stop = combo
                values = {"heading": 0, "stance": 0, "heading_change": code["heading_change"][prev.value],
                          "step_length": 1, "step_height": 2, "stop": standing,
                          "heading'": heading, "stance'": code["stance"][stance.value],
                          "heading_change'": code["heading_change"][hc.value],
                          "step_length'": code["step_length"][length.value],
                          "step_height'": code["step_height"][height.value], "stop'": stop}
                got = all(evaluate(t, values, scope) for t in trees)
                assert got == (combo in allowed), (sit, heading, combo)
                verdicts[got] += 1
    assert verdicts[True] > 100 and verdicts[False] > 100  # both kinds of answer were checked


def test_policy_cli_emit_and_check(tmp_path, capsys, text):
    out = tmp_path / "sub" / "kp.ltl"
    assert policy_main(["--emit", str(out)], "gaitkeeper policy") == 0
    assert out.read_text(encoding="utf-8") == text
    assert policy_main(["--check", str(out)], "gaitkeeper policy") == 0
    out.write_text(text + "# edited\n", encoding="utf-8")
    assert policy_main(["--check", str(out)], "gaitkeeper policy") == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error:" in err
    assert policy_main(["--check", str(tmp_path / "missing.ltl")], "gaitkeeper policy") == 1
    assert "missing.ltl: error:" in capsys.readouterr().err
    binary = tmp_path / "binary.ltl"
    binary.write_bytes(b"define x = \x8e\xff\n")
    assert policy_main(["--check", str(binary)], "gaitkeeper policy") == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{binary}: error: not UTF-8") and err.count("\n") == 1
    assert policy_main([], "gaitkeeper policy") == 0
    assert "situation" in capsys.readouterr().out


def test_figures_cli_writes_fig4_and_fig5(tmp_path, capsys):
    assert figures_main(["--out", str(tmp_path / "fig")], "gaitkeeper figures") == 0
    names = sorted(p.name for p in (tmp_path / "fig").iterdir())
    assert names == ["fig4a_steering_topview.png", "fig4b_sagittal_phase.png", "fig4c_lateral_phase.png",
                     "fig5a_step_length.png", "fig5b_heading_change.png"]
    assert all((tmp_path / "fig" / n).stat().st_size > 10_000 for n in names)
    blocked = tmp_path / "file"
    blocked.write_text("x")
    assert figures_main(["--out", str(blocked / "fig")], "gaitkeeper figures") == 1
    assert "error:" in capsys.readouterr().err


def test_reachable_set_is_closed_under_the_allowed_actions(analysis):
    policy = KeyframePolicy(v_target=analysis.v_target)
    from psp.emit import _successor

    for sit in SITUATIONS:
        states = analysis.reachable[sit]
        if not states or not analysis.allowed[sit]:
            continue
        _h, stance, _p, standing = sit
        for v, a in states[::5]:
            for combo in analysis.allowed[sit][::3]:
                hc, length, height, stop = combo
                if standing and stop:
                    continue
                state = ApexState(v, 0.8, 0.0, stance.lateral_sign * a)
                dec = policy.decide_discrete(state, DiscreteAction(stance, hc, length, height, stop))
                key = (0.0, 0.0) if stop else (round(dec.next_state.v_apex, 9), round(abs(dec.next_state.dy2), 3))
                target = {(round(x, 9), round(y, 3)) for x, y in analysis.reachable[_successor(sit, combo)]}
                assert key in target, (sit, combo, (v, a), key)


def test_turning_repeatedly_does_not_drift(analysis):
    """Lateral regulation: eight 90-degree turns in a row stay viable (the gait ratio settles)."""
    policy = KeyframePolicy(v_target=0.3)
    state, foot = ApexState(0.3, 0.8, 0.0, 0.05), Foot.RIGHT
    ratios = []
    for k in range(32):
        toward = foot is Foot.RIGHT
        dec = policy.decide_discrete(state, DiscreteAction(foot, "right", "small" if toward else "large"))
        assert dec.ok, (k, dec.reason)
        state, foot = dec.next_state, foot.other
        if k % 4 == 3:
            ratios.append(OMEGA * abs(state.dy2) / state.v_apex)
    assert max(ratios) - min(ratios) < 0.1
