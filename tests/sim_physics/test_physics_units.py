"""Pieces of the physics controller against hand-derived values (no simulation)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from psp import constants as K
from sim.physics.gains import Gains
from sim.physics.walker import gait_schedule, physical_criteria, placement
from sim.plan import Foothold, MotionPlan, Terrain


def test_placement_is_the_capture_point_error_at_touchdown():
    # LIP about the stance foot: xi = c + v/omega evolves as xi(t) = p + (xi0 - p) e^{omega t}.
    omega, dt = 3.5, 0.3
    E = math.exp(omega * dt)
    com, vel = np.array([0.02, 0.01, 0.8]), np.array([0.3, -0.1, 0.0])
    plan_com, plan_vel = np.array([0.0, 0.0, 0.8]), np.array([0.3, 0.0, 0.0])
    xi, xi_p = com[:2] + vel[:2] / omega, plan_com[:2] + plan_vel[:2] / omega
    want = xi * E - xi_p * E  # same stance foot in plan and reality
    got = placement(com, vel, (0.0, 0.0), plan_com, plan_vel, (0.0, 0.0), dt, omega, bound=1.0)
    assert got == pytest.approx(want, abs=1e-12)
    # a stance foot 1 cm off the plan shifts the prediction by (1 - E) * 1 cm
    got2 = placement(com, vel, (0.01, 0.0), plan_com, plan_vel, (0.0, 0.0), dt, omega, bound=1.0)
    assert got2[0] - got[0] == pytest.approx(0.01 * (1 - E))


def test_placement_never_exceeds_its_bound():
    rng = np.random.default_rng(3)
    for _ in range(200):
        e = placement(rng.normal(size=3), rng.normal(size=3), rng.normal(size=2), np.zeros(3), np.zeros(3),
                      (0.0, 0.0), rng.uniform(0, 1), K.OMEGA, bound=0.06)
        assert np.hypot(*e) <= 0.06 + 1e-12


def _plan(td):
    """Feet alternating with touch-downs ``td`` (1 s apart), lift-offs 0.05 s after the other foot lands."""
    feet = [Foothold((0.0, 0.1, 0.0), 0.0, "left", 0.0, td[0] + 0.05),
            Foothold((0.0, -0.1, 0.0), 0.0, "right", 0.0, 0.05)]
    for k, t in enumerate(td):
        side = "right" if k % 2 == 0 else "left"
        nxt = td[k + 1] + 0.05 if k + 1 < len(td) else math.inf
        feet.append(Foothold((0.4 * (k + 1), 0.1 if side == "left" else -0.1, 0.0), 0.0, side, t, nxt))
    times = np.array([0.0, td[-1]])
    return MotionPlan(times=times, com_pos=np.zeros((2, 3)), com_vel=np.zeros((2, 3)), footholds=tuple(feet))


def test_gait_schedule_keeps_touchdowns_and_shortens_single_support():
    g = Gains()
    plan = _plan([1.0, 2.0, 3.0])
    sched = gait_schedule(plan, g)
    for foot in ("left", "right"):
        seq = plan.foot_sequence(foot)
        for (lift, td), nxt in zip(sched[foot], seq[1:]):
            assert td == nxt.touchdown
            assert td - lift == pytest.approx(g.swing_time)
    swings = sorted(w for ws in sched.values() for w in ws)
    for a, b in zip(swings, swings[1:]):
        assert b[0] >= a[1]  # never two feet in the air


def test_physical_criteria_flag_a_step_that_breaks_prop_2_2():
    omega = K.OMEGA
    a = Foothold((0.0, 0.0, 0.0), 0.0, "left", 0.0, 1.0)
    b = Foothold((0.3, -0.2, 0.0), 0.0, "right", 1.0, 2.0)
    ok_vn = 0.5
    bad_vn = math.sqrt(0.5 ** 2 + omega ** 2 * 0.3 ** 2) + 0.05  # beyond |vn^2 - vc^2| <= omega^2 d^2
    for vn, expect in ((ok_vn, 0), (bad_vn, 1)):
        apex = {("left", 0): {"state": (0.5, 0.5, 0.1, a)}, ("right", 1): {"state": (1.5, vn, 0.1, b)}}
        checked, violations, details = physical_criteria(apex, {}, omega)
        assert checked == 1 and violations == expect, details


def test_cop_regularisation_centres_the_stance_feet_pressure(cassie_xml):
    """``Gains.cop_w`` penalises each foot's toe-heel normal-force difference: asked to move the
    CoM forwards while standing (the QP then pushes on the toes), the QP with it keeps the
    pressure nearer mid-foot than without, and with it 0 the cost is the one it always was."""
    import mujoco

    from sim.cassie import initial_qpos
    from sim.physics.osc import OSC
    from sim.world import build_world

    world = build_world(Terrain.flat(1, 2, 0.0), cassie_xml)
    m = world.model
    diffs = {}
    for w in (0.0, 1e-2):
        d = mujoco.MjData(m)
        d.qpos[:] = initial_qpos(world, np.array([1.0, 1.0, 0.0]), 0.0)
        mujoco.mj_forward(m, d)
        osc = OSC(m, world.home_qpos, Gains(cop_w=w))
        com = d.subtree_com[world.pelvis_body].copy()
        ref = {"com": com + np.array([0.05, 0.0, 0.0]), "com_vel": np.zeros(3), "com_acc": np.zeros(3), "yaw": 0.0,
               "yaw_rate": 0.0, "stance": {"left": 1.0, "right": 1.0}, "swing": None,
               "touching": {"left": True, "right": True}}
        mujoco.mj_step1(m, d)
        osc.solve(d, ref)
        f = osc.last_f.reshape(4, 3)[:, 2]  # left toe, left heel, right toe, right heel
        diffs[w] = abs(f[0] - f[1]) + abs(f[2] - f[3])
        if w == 0.0:
            assert np.allclose(osc.R, np.diag(np.diag(osc.R)))  # no coupling term without it
    assert diffs[0.0] > 5.0  # the forward CoM acceleration really loads the toes...
    assert diffs[1e-2] < 0.5 * diffs[0.0]  # ...and the regularisation halves the imbalance at least


def test_stand_blend_starts_at_the_measured_velocity_and_ends_at_rest():
    # the stand's Hermite blend (Cadence.stand_match): p(s) = h00 p0 + h10 T v0 + h01 p1, end
    # slope 0; checked at the ends and against central differences of its own values
    from sim.physics.cadence import _hermite01

    T, p0, v0, p1 = 1.0, 0.2, -0.8, 0.05

    def pos(s):
        (h00, h10, h01), _ = _hermite01(s)
        return h00 * p0 + h10 * T * v0 + h01 * p1

    def vel(s):
        _, (d00, d10, d01) = _hermite01(s)
        return (d00 * p0 + d10 * T * v0 + d01 * p1) / T

    assert pos(0.0) == pytest.approx(p0) and vel(0.0) == pytest.approx(v0)
    assert pos(1.0) == pytest.approx(p1) and vel(1.0) == pytest.approx(0.0, abs=1e-12)
    assert pos(2.0) == pytest.approx(p1) and vel(-1.0) == pytest.approx(v0)  # clipped to [0, 1]
    for s in (0.1, 0.37, 0.5, 0.81):
        h = 1e-6
        assert vel(s) == pytest.approx((pos(s + h) - pos(s - h)) / (2 * h * T), abs=1e-6)
