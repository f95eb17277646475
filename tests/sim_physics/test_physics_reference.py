"""The physics controller's CoM reference and swing curve against the physics they claim
(sim/physics/reference.py, sim/physics/walker.py's swing_curve); no simulation, no Cassie."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.physics import scenarios
from sim.physics.gains import Gains
from sim.physics.reference import GRID, CoMReference, _quintic, _eval_quintic, single_supports
from sim.physics.walker import gait_schedule, swing_curve

OMEGA = math.sqrt(9.81 / 0.8)


def test_quintic_meets_its_boundary_states():
    y0 = (np.array([0.1, -0.2]), np.array([0.3, 0.0]), np.array([-1.0, 2.0]))
    y1 = (np.array([0.5, 0.1]), np.array([0.0, -0.4]), np.array([0.5, 0.0]))
    c = _quintic(2.0, 2.7, y0, y1)
    for tau, want in ((0.0, y0), (0.7, y1)):
        got = _eval_quintic(c, np.array([tau]))
        for g, w in zip(got, want):
            assert g[0] == pytest.approx(w, abs=1e-9)


@pytest.fixture(scope="module")
def straight():
    """psp's straight walk, its single supports, and the reference replanned on the planned feet
    (what the walker does at every touch-down, with the real feet)."""
    _, plan, _ = scenarios.build("straight", short=True)
    g = Gains()
    supports = single_supports(plan, gait_schedule(plan, g))
    t_start = float(plan.times[0]) - 1.5
    ref = CoMReference(plan, supports, np.array([1.0, 1.23, 0.877]), t_start, OMEGA, margin=g.com_margin,
                       blend=g.com_blend, settle_end=float(plan.times[0]) - 0.3, apex_next=g.apex_next,
                       ds_margin=g.ds_margin)
    for k, ss in enumerate([None] + supports):
        t_now = t_start if ss is None else ss.touchdown
        feet = {}
        for foot in ("left", "right"):
            seq = plan.foot_sequence(foot)
            down = [fh for fh in seq if fh.touchdown <= t_now + 1e-9] or [seq[0]]
            feet[foot] = (np.array(down[-1].position[:2]), down[-1].yaw)
        nxt = next((s for s in supports if s.lift > t_now + 1e-6), None)
        side = 0.0
        if nxt is not None:
            sxy, syaw = feet[nxt.stance.foot]
            nrm = np.array([-math.sin(syaw), math.cos(syaw)])
            side = math.copysign(1.0, float(np.dot(np.asarray(nxt.swing_to.position[:2]) - sxy, nrm)))
        ref.replan(t_now, feet, nxt, side)
    return plan, supports, ref


def test_single_support_is_the_pendulum_about_the_stance_foot(straight):
    """In every single support the lateral reference obeys y'' = omega^2 (y - p), p the stance
    foot's line (the centre of pressure a line foot can give), checked by finite differences of
    the positions alone, and stays inside the foot's line."""
    plan, supports, ref = straight
    for ss in supports:
        i0 = int(math.ceil((ss.lift - ref.t_start) / GRID)) + 2
        i1 = int(math.floor((ss.touchdown - ref.t_start) / GRID)) - 2
        nrm = np.array([-math.sin(ss.stance.yaw), math.cos(ss.stance.yaw)])
        lat = ref.pos[i0 - 1:i1 + 2, :2] @ nrm
        p = float(np.dot(ss.stance.position[:2], nrm))
        acc = (lat[2:] - 2 * lat[1:-1] + lat[:-2]) / GRID ** 2
        assert acc == pytest.approx(OMEGA ** 2 * (lat[1:-1] - p), abs=2e-3)
        side = math.copysign(1.0, float(np.dot(np.asarray(ss.swing_to.position[:2]) - ss.stance.position[:2], nrm)))
        assert np.min(side * (lat - p)) >= 0.015 - 1e-9


def test_the_reference_is_continuous(straight):
    """No jump in position or velocity anywhere (the weight moves between the feet smoothly)."""
    _, _, ref = straight
    assert np.max(np.abs(np.diff(ref.pos[:, :2], axis=0))) < 2e-3  # < 1 m/s * 2 ms
    assert np.max(np.abs(np.diff(ref.vel[:, :2], axis=0))) < 0.04  # < 20 m/s^2 * 2 ms
    # and the velocity is the derivative of the position
    fd = np.gradient(ref.pos[:, :2], GRID, axis=0)
    assert np.max(np.abs(fd - ref.vel[:, :2])[5:-5]) < 0.02


def test_a_long_double_support_keeps_inside_the_feet(straight):
    """The last stop (both feet down to the end): psp rests the CoM over one foot, the reference
    stays ds_margin inside the two feet's lines."""
    plan, supports, ref = straight
    g = Gains()
    t = supports[-1].touchdown + 2 * g.com_blend + 0.3
    i = int((t - ref.t_start) / GRID)
    left, right = plan.foot_sequence("left")[-1], plan.foot_sequence("right")[-1]
    ys = sorted((left.position[1], right.position[1]))
    assert ys[0] + g.ds_margin - 0.011 <= ref.pos[i, 1] <= ys[1] - g.ds_margin + 0.011
    assert np.max(np.abs(ref.vel[i:, :2])) < 1e-6 or t > float(plan.times[-1])


def test_swing_curve_ends_at_rest_and_clears_its_apex():
    g = Gains()
    a, b, apex, T = np.array([0.0, 0.0, 0.0]), np.array([0.4, -0.05, 0.1]), 0.18, 0.4
    p0, v0, a0, _ = swing_curve(a, b, apex, 0.0, T, g)
    p1, v1, a1, _ = swing_curve(a, b, apex, 1.0, T, g)
    assert p0 == pytest.approx(a) and p1 == pytest.approx(b)
    assert np.abs(v0).max() < 1e-9 and np.abs(v1).max() < 1e-9
    taus = np.linspace(0.0, 1.0, 401)
    pts = np.array([swing_curve(a, b, apex, s, T, g)[0] for s in taus])
    assert pts[:, 2].max() == pytest.approx(apex)
    # the foot does not move horizontally before the travel window nor after it
    h0, h1 = g.swing_travel
    assert np.allclose(pts[taus <= h0, :2], a[:2]) and np.allclose(pts[taus >= h1, :2], b[:2])
    # velocity and acceleration are the derivatives of the position
    h = 1e-5
    for s in (0.2, 0.5, 0.8):
        pa, va, aa, _ = swing_curve(a, b, apex, s, T, g)
        pp, vp, _, _ = swing_curve(a, b, apex, s + h, T, g)
        pm, vm, _, _ = swing_curve(a, b, apex, s - h, T, g)
        assert va == pytest.approx((pp - pm) / (2 * h * T), abs=1e-4)
        assert aa == pytest.approx((vp - vm) / (2 * h * T), abs=1e-2)
