"""The transition map T(s_c, a) (psp.transition) against a step simulated with solve_ivp."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from psp.constants import DTHETA_STEP, OMEGA
from psp.transition import CHECKS, steady_indicators, transition

W = OMEGA


def _simulate_step(res):
    """Integrate the planar pendulum of one step: on the current foot until the sagittal
    position reaches the switch, then on the next foot (placed where psp says) until the next
    apex (x = d).  Returns (t1, t2, state at the apex) from the integration alone."""
    (xfc, yfc), (xfn, yfn) = (float(a) for a in res.foot_c), (float(a) for a in res.foot_n)
    x_sw = float(res.x_switch)

    def rhs_for(fx, fy):
        return lambda _t, s: [s[2], s[3], W**2 * (s[0] - fx), W**2 * (s[1] - fy)]

    def at_x(target):
        def ev(_t, s):
            return s[0] - target
        ev.terminal = True
        ev.direction = 1
        return ev

    s0 = [0.0, 0.0, float(res.v0x), float(res.v0y)]
    a = solve_ivp(rhs_for(xfc, yfc), (0, 10), s0, events=at_x(x_sw), rtol=1e-12, atol=1e-14, method="DOP853")
    t1, s1 = a.t_events[0][0], a.y_events[0][0]
    b = solve_ivp(rhs_for(xfn, yfn), (0, 10), s1, events=at_x(float(res.d)), rtol=1e-12, atol=1e-14,
                  method="DOP853")
    return t1, b.t_events[0][0], b.y_events[0][0]


CASES = [
    # v_c, dy2_c (sign = stance), d, dtheta, v_n
    (0.3, -0.05, 0.4, 0.0, 0.3),
    (0.3, -0.05, 0.4, 0.0, 0.35),
    (0.45, 0.05, 0.5, 0.0, 0.2),
    (0.3, 0.06, 0.25, -DTHETA_STEP, 0.3),   # right foot, steering right (towards it)
    (0.2, -0.05, 0.25, DTHETA_STEP, 0.2),   # left foot, steering left (towards it)
    (0.3, 0.05, 0.45, DTHETA_STEP, 0.25),   # right foot, steering left (away)
]


@pytest.mark.parametrize("v_c,dy2,d,dth,v_n", CASES)
def test_step_matches_simulation(v_c, dy2, d, dth, v_n):
    sgn = 1 if dy2 > 0 else -1
    res = transition(v_c, dy2, sgn, d, dth, v_n)
    t1, t2, apex = _simulate_step(res)
    assert float(res.t1) == pytest.approx(t1, rel=1e-6)
    assert float(res.t2) == pytest.approx(t2, rel=1e-6)
    assert apex[2] == pytest.approx(v_n, rel=1e-6)           # next sagittal apex velocity
    assert abs(apex[3]) < 1e-6                                # lateral velocity zero at the apex
    assert float(res.dy2_n) == pytest.approx(apex[1] - float(res.foot_n[1]), abs=1e-7)
    assert float(res.dy1_n) == pytest.approx(float(res.waypoint_y) - apex[1], abs=1e-7)
    # the current foot, seen from the new frame, is the apex foot rotated by -dtheta
    assert float(res.foot_c[0]) == pytest.approx(-dy2 * math.sin(dth))
    assert float(res.foot_c[1]) == pytest.approx(-dy2 * math.cos(dth))


def test_steady_straight_walking_is_periodic():
    for v in (0.15, 0.3, 0.45):
        dy2 = -0.05
        res = transition(v, dy2, -1, 0.4, 0.0, v)
        assert float(res.dy2_n) == pytest.approx(-dy2, rel=1e-9)
        assert float(res.dy1_n) == pytest.approx(-float(steady_indicators(v, dy2)), rel=1e-9)
        assert float(res.x_switch) == pytest.approx(0.2, rel=1e-12)
        assert bool(res.viable), res.failed()


def test_stop_comes_to_rest_over_the_next_foot():
    res = transition(0.3, -0.05, -1, 0.3, 0.0, 0.0)
    assert bool(res.viable), res.failed()
    assert np.isinf(res.t2) and float(res.dy2_n) == 0.0
    # the state at the switch lies on the stable asymptotes of the next foot in both directions
    assert float(res.v_switch) == pytest.approx(-W * (float(res.x_switch) - 0.3), rel=1e-9)
    u_y = float(res.y_switch) - float(res.foot_n[1])
    assert float(res.vy_switch) == pytest.approx(-W * u_y, rel=1e-9)


def test_start_from_standing_needs_a_straight_step():
    straight = transition(0.0, 0.0, 1, 0.3, 0.0, 0.1)
    assert bool(straight.viable), straight.failed()
    turning = transition(0.0, 0.0, 1, 0.3, DTHETA_STEP, 0.1)
    assert not bool(turning.viable) and "prop_2_1" in turning.failed()


def test_hand_made_unsafe_transitions_are_rejected():
    # too fast for a 45-degree turn on a narrow stance (Prop. 2.1's upper bound is 0.18 m/s)
    r = transition(0.4, 0.05, 1, 0.3, math.radians(45), 0.3)
    assert "prop_2_1" in r.failed()
    # stopping from 0.45 m/s within 0.1 m is impossible (Prop. 2.2 lower bound)
    r = transition(1.5, 0.05, 1, 0.1, 0.0, 0.0)
    assert "velocity" in r.failed()
    # a 0.2 m riser on a 0.2 m step is steeper than the CoM plane may be
    assert bool(transition(0.3, 0.05, 1, 0.2, 0.0, 0.3, dz_foot=0.0).viable)
    r = transition(0.3, 0.05, 1, 0.2, 0.0, 0.3, dz_foot=0.2)
    assert r.failed() == ("slope",)


def test_broadcasting_and_check_names():
    res = transition(np.array([0.2, 0.3, 0.4])[:, None], 0.05, 1, 0.4, 0.0, np.array([0.2, 0.3]))
    assert res.viable.shape == (3, 2)
    assert set(res.checks) == set(CHECKS)
