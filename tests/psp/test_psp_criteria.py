"""Eqs. (2)-(8) against independent derivations: the pendulum is integrated numerically
(scipy solve_ivp, no closed form) and each bound is recovered from the simulated motion."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from psp.constants import OMEGA
from psp.criteria import (corollary_1, corollary_2, proposition_2_1, proposition_2_2,
                          steering_velocity_criterion, switch_bounds, switch_position)

W = OMEGA


def _rhs(_t, s):
    return [s[1], W**2 * s[0]]


def _run(u0, v0, stop_at_u=None, t_max=20.0):
    """Integrate one stance (offset u from the foot) until u reaches ``stop_at_u`` ("reach")
    or the velocity changes sign ("turn").  Returns (reason, u, v) at the end."""
    if stop_at_u is not None and abs(u0 - stop_at_u) < 1e-15:
        return "reach", u0, v0

    def turn(_t, s):
        return s[1]

    events, names = [turn], ["turn"]
    if stop_at_u is not None:
        def reach(_t, s):
            return s[0] - stop_at_u
        events.append(reach)
        names.append("reach")
    for e in events:
        e.terminal = True
    sol = solve_ivp(_rhs, (0.0, t_max), [u0, v0], events=events, rtol=1e-12, atol=1e-14,
                    method="DOP853")
    for name, te, ye in zip(names, sol.t_events, sol.y_events):
        if te.size:
            return name, ye[0][0], ye[0][1]
    return "timeout", sol.y[0, -1], sol.y[1, -1]


def _arrival_velocity(x_foot_c, v0, d, x_switch):
    """Simulated sagittal step in the new frame: CoM at x = 0 with velocity v0 on the foot at
    ``x_foot_c``; switch to the foot at x = d when x = x_switch; returns the velocity with which
    the CoM reaches x = d (the next apex), or 0.0 when it turns back before (falls backwards)."""
    why, u, v = _run(0.0 - x_foot_c, v0, stop_at_u=x_switch - x_foot_c)
    if why != "reach":
        return 0.0
    why, u, v = _run(x_switch - d, v, stop_at_u=0.0)
    return v if why == "reach" else 0.0


def _simulated_velocity_range(x_foot_c, v0, d):
    """Range of next apex velocities reachable by switching anywhere in [0, d] (Eq. (5)); the
    arrival velocity grows with the switch position, so the ends give the range."""
    return _arrival_velocity(x_foot_c, v0, d, 0.0), _arrival_velocity(x_foot_c, v0, d, d)


@pytest.mark.parametrize("v_c,d", [(0.1, 0.2), (0.3, 0.4), (0.45, 0.5), (0.2, 0.3)])
def test_proposition_2_2_bounds_are_the_simulated_range(v_c, d):
    lo, hi = _simulated_velocity_range(0.0, v_c, d)
    # Eq. (3): v_n^2 in [v_c^2 - w^2 d^2, v_c^2 + w^2 d^2] (clipped at 0: cannot go negative)
    assert lo == pytest.approx(math.sqrt(max(v_c**2 - W**2 * d**2, 0.0)), abs=1e-7)
    assert hi == pytest.approx(math.sqrt(v_c**2 + W**2 * d**2), rel=1e-7)
    for v_n in np.linspace(0.0, 1.2 * hi, 25):
        if min(abs(v_n - lo), abs(v_n - hi)) < 1e-6:
            continue
        safe, margin = proposition_2_2(v_c, v_n, d, W)
        assert bool(safe) == (lo <= v_n <= hi)
        assert (float(margin) >= 0) == bool(safe)


def test_proposition_2_2_rejects_hand_made_unsafe_transitions():
    # a 0.1 m step cannot take the CoM from 0.1 m/s to 1.0 m/s, nor stop it from 1.0 m/s
    assert not bool(proposition_2_2(0.1, 1.0, 0.1, W)[0])
    assert not bool(proposition_2_2(1.0, 0.0, 0.1, W)[0])
    assert bool(proposition_2_2(0.3, 0.3, 0.4, W)[0])


@pytest.mark.parametrize("v_c,dy2,dtheta_deg,d", [
    (0.3, 0.05, 22.5, 0.5), (0.3, -0.05, -22.5, 0.45), (0.2, 0.1, 22.5, 0.3),   # away: Cor. 1
    (0.3, 0.05, -22.5, 0.3), (0.25, -0.08, 22.5, 0.25), (0.4, 0.12, -22.5, 0.2),  # towards: Cor. 2
])
def test_corollaries_are_the_simulated_range_of_a_steering_step(v_c, dy2, dtheta_deg, d):
    th = math.radians(dtheta_deg)
    s = dy2 * math.sin(th)  # the CoM's sagittal offset from its foot in the new frame
    lo, hi = _simulated_velocity_range(-s, v_c * math.cos(th), d)
    which = corollary_1 if s > 0 else corollary_2
    for v_n in np.linspace(0.0, 1.2 * hi, 31):
        if min(abs(v_n - lo), abs(v_n - hi)) < 1e-6:
            continue
        safe, _ = which(v_c, v_n, d, th, dy2, W)
        assert bool(safe) == (lo <= v_n <= hi), (v_n, lo, hi)
        assert bool(steering_velocity_criterion(v_c, v_n, d, th, dy2, W)[0]) == bool(safe)


def _bisect(pred, lo, hi, iters=60):
    """Threshold where pred switches from pred(lo) to not pred(lo)."""
    p_lo = pred(lo)
    assert pred(hi) != p_lo
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if pred(mid) == p_lo:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("dy2,dtheta_deg", [(0.05, 22.5), (0.1, 22.5), (0.15, 30.0), (0.08, 10.0)])
def test_proposition_2_1_bounds_are_simulated_fall_thresholds(dy2, dtheta_deg):
    th = math.radians(dtheta_deg)

    def climbs(v):
        # steering towards the stance foot: in the new frame the CoM starts behind its foot
        # (offset -dy2 sin th) and must cross the foot's sagittal apex with positive velocity
        why, _, _ = _run(-dy2 * math.sin(th), v * math.cos(th), stop_at_u=0.0)
        return why == "reach"

    def turns_back(v):
        # steering away from the stance foot: laterally the CoM (offset dy2 cos th) moves towards
        # the foot with speed v sin th; its lateral velocity must reach zero before the foot
        why, _, _ = _run(dy2 * math.cos(th), -v * math.sin(th), stop_at_u=0.0)
        return why == "turn"

    v_lo = _bisect(climbs, 1e-6, 5.0)
    v_hi = _bisect(turns_back, 1e-6, 5.0)
    safe, _ = proposition_2_1(0.5 * (v_lo + v_hi), dy2, th, W)
    assert bool(safe)
    assert v_lo == pytest.approx(dy2 * W * math.tan(th), rel=1e-6)
    assert v_hi == pytest.approx(dy2 * W / math.tan(th), rel=1e-6)
    for v in (0.999 * v_lo, 1.001 * v_hi):
        assert not bool(proposition_2_1(v, dy2, th, W)[0])
        assert not bool(proposition_2_1(v, -dy2, -th, W)[0])  # mirrored step
    assert bool(proposition_2_1(1.001 * v_lo, dy2, th, W)[0])


def test_proposition_2_1_is_vacuous_without_a_turn():
    safe, margin = proposition_2_1(np.array([0.0, 0.4, 3.0]), 0.05, 0.0, W)
    assert safe.all() and np.all(margin >= 0)


@pytest.mark.parametrize("x_apex_c,x_foot_c,v_c,d,v_n", [
    (0.0, 0.0, 0.3, 0.4, 0.35), (0.0, 0.0, 0.45, 0.5, 0.2), (0.0, 0.02, 0.3, 0.3, 0.3),
    (0.0, -0.03, 0.25, 0.45, 0.3),
])
def test_switch_position_eq4_reproduces_the_next_apex_in_simulation(x_apex_c, x_foot_c, v_c, d, v_n):
    x_n = x_apex_c + d
    xs = float(switch_position(x_apex_c, x_foot_c, v_c, x_n, x_n, v_n, W))
    assert x_apex_c <= xs <= x_n  # Eq. (5) holds for these
    v_arr = _arrival_velocity(x_foot_c - x_apex_c, v_c, d, xs - x_apex_c)
    assert v_arr == pytest.approx(v_n, rel=1e-6)


def test_eq6_bounds_agree_with_eq5_on_random_steps():
    rng = np.random.default_rng(7)
    n = 2000
    xac = rng.uniform(-0.1, 0.1, n)
    xfc = xac + rng.uniform(-0.08, 0.08, n)
    xan = xac + rng.uniform(0.15, 0.6, n)
    xfn = xan + rng.uniform(-0.05, 0.05, n)
    vc = rng.uniform(0.05, 0.6, n)
    vn = rng.uniform(0.0, 0.8, n)
    xs = switch_position(xac, xfc, vc, xan, xfn, vn, W)
    eq5 = (xs >= xac) & (xs <= xan)
    lo, hi = switch_bounds(xac, xfc, xan, xfn, W)
    diff = vn**2 - vc**2
    eq6 = (diff >= lo) & (diff <= hi)
    far = np.minimum(np.abs(diff - lo), np.abs(diff - hi)) > 1e-9
    assert np.array_equal(eq5[far], eq6[far])
    # with the apexes over the feet, Eq. (6) is Eq. (3)
    lo, hi = switch_bounds(0.0, 0.0, 0.4, 0.4, W)
    assert float(lo) == pytest.approx(-(W * 0.4) ** 2) and float(hi) == pytest.approx((W * 0.4) ** 2)
