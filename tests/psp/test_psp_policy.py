"""The keyframe policy (Def. 3.2): the paper's examples, hand-made unsafe actions, and a
property test that every returned transition passes an independent simulated check."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from psp.constants import DY1_MAX, DY2_MAX, OMEGA, V_APEX_RANGES, velocity_grid
from psp.keyframe import ApexState, DiscreteAction, Foot, HeadingChange, KeyframeAction
from psp.policy import KeyframePolicy, standing_state, steady_state, step_lengths
from psp.transition import transition

W = OMEGA


@pytest.mark.parametrize("v", [0.2, 0.35, 0.45])  # one velocity in each range of footnote 2
def test_straight_walking_at_0_4_m_in_each_velocity_range(v):
    policy = KeyframePolicy(v_target=v)
    state, foot = steady_state(v, Foot.LEFT), Foot.LEFT
    for _ in range(8):
        dec = policy.decide(state, KeyframeAction(d=0.4, i_st=foot))
        assert dec.ok, dec.reason
        assert dec.next_state.v_apex == pytest.approx(v)  # continuous: it keeps its velocity
        state, foot = dec.next_state, foot.other
    assert {name for name, (lo, hi) in V_APEX_RANGES.items() if lo <= v <= hi}


def test_four_step_90_degree_turn():
    policy = KeyframePolicy(v_target=0.3)
    state, foot = steady_state(0.3, Foot.RIGHT), Foot.RIGHT
    heading = 0.0
    for k in range(4):
        toward = foot is Foot.RIGHT  # steering right: towards the right stance foot
        act = DiscreteAction(foot, HeadingChange.RIGHT, "small" if toward else "large")
        dec = policy.decide_discrete(state, act)
        assert dec.ok, (k, dec.reason)
        assert dec.next_state.v_apex <= V_APEX_RANGES["small"][1] + 1e-9  # steering needs small v
        assert dec.action.d <= 0.3 + 1e-9 if toward else dec.action.d >= 0.4 - 1e-9
        heading += dec.action.dtheta
        state, foot = dec.next_state, foot.other
    assert math.degrees(heading) == pytest.approx(-90.0)
    dec = policy.decide_discrete(state, DiscreteAction(foot, HeadingChange.NONE, "large"))
    assert dec.ok and dec.action.d == pytest.approx(0.4)


def test_hand_made_unsafe_actions_are_refused_with_a_reason():
    policy = KeyframePolicy()
    narrow_fast = ApexState(v_apex=0.45, z_apex=0.8, dy1=0.0, dy2=0.02)
    dec = policy.decide(narrow_fast, KeyframeAction(d=0.3, dtheta=math.radians(22.5), i_st=Foot.RIGHT))
    assert dec.next_state is None and "prop_2_1" in dec.reason
    assert policy.next_state(narrow_fast, dec.action) is None
    # a 45-degree heading change is never viable (Sec. IV-B)
    for v in (0.1, 0.2, 0.3):
        s = steady_state(v, Foot.RIGHT)
        for d in (0.2, 0.3, 0.4, 0.5):
            assert policy.next_state(s, KeyframeAction(d=d, dtheta=-math.radians(45), i_st=Foot.RIGHT)) is None
    # starting to walk from standing needs a straight step
    dec = policy.decide(standing_state(), KeyframeAction(d=0.3, dtheta=math.radians(22.5), i_st=Foot.LEFT))
    assert not dec.ok and dec.reason


def test_stop_and_keep_standing():
    policy = KeyframePolicy()
    s = steady_state(0.3, Foot.LEFT)
    dec = policy.decide(s, KeyframeAction(d=0.3, i_st=Foot.LEFT, c_stop=True))
    assert dec.ok and dec.next_state.standing and dec.next_state.dy2 == 0.0
    again = policy.decide(dec.next_state, KeyframeAction(d=0.3, i_st=Foot.RIGHT, c_stop=True))
    assert again.next_state == dec.next_state
    start = policy.decide(dec.next_state, KeyframeAction(d=0.3, i_st=Foot.RIGHT))
    assert start.ok and start.next_state.v_apex == pytest.approx(0.1)


def test_step_up_and_down_change_the_apex_height():
    policy = KeyframePolicy()
    s = steady_state(0.3, Foot.LEFT)
    up = policy.decide_discrete(s, DiscreteAction(Foot.LEFT, "none", "large", "up2"))
    assert up.ok and up.next_state.z_apex == pytest.approx(s.z_apex + 0.2)
    down = policy.decide_discrete(s, DiscreteAction(Foot.LEFT, "none", "large", "down1"))
    assert down.ok and down.next_state.z_apex == pytest.approx(s.z_apex - 0.1)
    # two stair levels on a 0.2-0.3 m step is steeper than the CoM plane may be
    steep = policy.decide_discrete(s, DiscreteAction(Foot.LEFT, "none", "small", "up2"))
    assert not steep.ok and "slope" in steep.reason


def test_step_lengths_follow_footnotes_3_and_4():
    assert step_lengths("large", steering=False) == (0.4, 0.5)
    assert step_lengths("medium", steering=False) == (0.4, 0.3)
    assert step_lengths("small", steering=True) == (0.25, 0.2, 0.3)
    assert all(0.4 <= d <= 0.5 for d in step_lengths("large", steering=True))


def _simulate(res, i):
    """Independent check of one chosen step by integration (no closed form): the CoM crosses
    the next apex with the chosen velocity and the lateral velocity is zero there."""
    xfc, yfc = float(res.foot_c[0][i]), float(res.foot_c[1][i])
    d, yfn = float(res.foot_n[0][i]), float(res.foot_n[1][i])

    def rhs(fx, fy):
        return lambda _t, s: [s[2], s[3], W**2 * (s[0] - fx), W**2 * (s[1] - fy)]

    def at(x):
        def ev(_t, s):
            return s[0] - x
        ev.terminal, ev.direction = True, 1
        return ev

    a = solve_ivp(rhs(xfc, yfc), (0, 20), [0, 0, float(res.v0x[i]), float(res.v0y[i])],
                  events=at(float(res.x_switch[i])), rtol=1e-10, atol=1e-12)
    b = solve_ivp(rhs(d, yfn), (0, 20), a.y_events[0][0], events=at(d), rtol=1e-10, atol=1e-12)
    return b.y_events[0][0]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(v=st.sampled_from((0.0,) + velocity_grid()), a=st.floats(0.0, 0.2), foot=st.sampled_from(list(Foot)),
       hc=st.sampled_from(list(HeadingChange)), length=st.sampled_from(["small", "medium", "large"]),
       height=st.sampled_from(["down2", "down1", "flat", "up1", "up2"]))
def test_policy_never_returns_an_unsafe_transition(v, a, foot, hc, length, height):
    state = standing_state() if v == 0.0 else ApexState(v, 0.8, 0.0, foot.lateral_sign * a)
    dec = KeyframePolicy(v_target=0.3).decide_discrete(state, DiscreteAction(foot, hc, length, height))
    if not dec.ok:
        assert dec.reason
        return
    act, nxt = dec.action, dec.next_state
    res = transition(np.array([state.v_apex]), state.dy2, foot.lateral_sign, act.d, act.dtheta,
                     np.array([dec.v_n]), act.dz_foot)
    assert bool(res.viable[0])
    apex = _simulate(res, 0)
    assert apex[2] == pytest.approx(nxt.v_apex, rel=1e-5) and nxt.v_apex > 0
    assert abs(apex[3]) < 1e-5
    assert abs(nxt.dy2) <= DY2_MAX and abs(nxt.dy1) <= DY1_MAX
    assert np.sign(nxt.dy2) == np.sign(nxt.dy1) == foot.other.lateral_sign
    if act.dtheta:
        assert abs(state.dy2) * W * math.tan(abs(act.dtheta)) <= state.v_apex <= abs(state.dy2) * W / math.tan(abs(act.dtheta))


def _viable_velocities(state, act):
    """The grid velocities whose transition from ``state`` under ``act`` passes every check of
    Theorem 3.1, straight from psp.transition (independent of the policy's ranking)."""
    grid = np.asarray(velocity_grid())
    res = transition(np.full(grid.shape, state.v_apex), state.dy2, act.i_st.lateral_sign, act.d, act.dtheta, grid,
                     act.dz_foot)
    return grid[res.viable]


def test_v_start_sets_the_first_apex_velocity_after_standing_then_one_increment_per_step():
    """``v_start`` (session 13, a departure from footnote 2's start at the lowest velocity): the
    first apex after standing is v_start, the next ones one 0.05 m/s increment each towards
    v_target, every chosen step viable and, integrated, arriving at its apex with that velocity;
    without v_start the start is still 0.1 m/s."""
    act = KeyframeAction(d=0.2, i_st=Foot.LEFT)
    assert KeyframePolicy(v_target=0.4).decide(standing_state(), act).v_n == pytest.approx(0.1)
    policy = KeyframePolicy(v_target=0.4, v_start=0.3)
    state, foot, got = standing_state(), Foot.LEFT, []
    for _ in range(4):
        act = KeyframeAction(d=0.2, i_st=foot)
        dec = policy.decide(state, act)
        assert dec.ok, dec.reason
        res = transition(np.array([state.v_apex]), state.dy2, foot.lateral_sign, act.d, 0.0, np.array([dec.v_n]))
        assert bool(res.viable[0])
        assert _simulate(res, 0)[2] == pytest.approx(dec.v_n, rel=1e-5)
        got.append(dec.v_n)
        state, foot = dec.next_state, foot.other
    assert got == pytest.approx([0.3, 0.35, 0.4, 0.4])
    # a stop and a restart start at v_start again
    stop = policy.decide(state, KeyframeAction(d=0.2, i_st=foot, c_stop=True))
    assert stop.ok and stop.next_state.standing
    assert policy.decide(stop.next_state, KeyframeAction(d=0.2, i_st=foot.other)).v_n == pytest.approx(0.3)


@pytest.mark.parametrize("v_start", velocity_grid())
@pytest.mark.parametrize("d", [0.2, 0.3, 0.4])
def test_v_start_takes_the_viable_velocity_nearest_it(v_start, d):
    """A start whose preferred v_start fails a check takes, as any preference, the viable grid
    velocity nearest it (ties towards the smaller), found here by scanning psp.transition over
    the grid; e.g. 0.4 m/s from standing over a 0.2 m step fails the sign check."""
    act = KeyframeAction(d=d, i_st=Foot.RIGHT)
    viable = _viable_velocities(standing_state(), act)
    dec = KeyframePolicy(v_target=0.45, v_start=v_start).decide(standing_state(), act)
    if viable.size == 0:
        assert not dec.ok
        return
    want = viable[np.lexsort((viable, np.round(np.abs(viable - v_start), 9)))[0]]
    assert dec.ok and dec.v_n == pytest.approx(want)
    if d == 0.2 and v_start == pytest.approx(0.4):
        assert 0.4 not in np.round(viable, 9) and dec.v_n == pytest.approx(0.35)


def test_v_start_off_the_grid_is_refused():
    for bad in (0.0, 0.12, 0.5):
        with pytest.raises(ValueError, match="v_start"):
            KeyframePolicy(v_target=0.4, v_start=bad)
