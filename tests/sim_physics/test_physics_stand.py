"""Standing after a walk and the stairs (session 10, docs/sim-mujoco.md "Physics, session 10"):
the support polygon's margin, the capture-point stop step, and the stand's gains; session 12: the
centre of pressure's reach under a per-foot force floor and that floor in the QP."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from sim.physics.alip import G
from sim.physics.cadence import (SETTLE_GAINS, Cadence, capture_stop_foothold, cop_floor_polygon, cop_reach_polygon,
                                 stand_gains, stop_step_inwards, support_margin)


def test_support_margin_of_a_square_against_hand_values():
    sq = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
    assert support_margin((0.0, 0.0), sq) == pytest.approx(1.0)
    assert support_margin((0.5, 0.9), sq + [(0.0, 0.0)]) == pytest.approx(0.1)  # an inner point changes nothing
    assert support_margin((2.0, 0.0), sq) == pytest.approx(-1.0)
    # outside a corner: the distance to the corner, not to the nearer edge's line
    assert support_margin((2.0, 3.0), sq) == pytest.approx(-math.hypot(1.0, 2.0))
    # the order of the points does not matter
    assert support_margin((0.3, -0.2), sq[::-1]) == pytest.approx(support_margin((0.3, -0.2), sq))


def test_support_margin_of_two_staggered_line_feet_by_brute_force():
    """Two parallel line feet 0.2 m apart, 8 cm staggered (scenario 3's stand): the margin is
    the distance to the hull's boundary, checked against a dense sampling of that boundary."""
    feet = np.array([(0.0, 0.05), (0.0, -0.07), (0.2, 0.13), (0.2, 0.01)])
    hull = [feet[0], feet[1], feet[3], feet[2]]  # counter-clockwise by hand
    border = np.concatenate([np.linspace(a, b, 4001) for a, b in zip(hull, hull[1:] + hull[:1])])
    rng = np.random.default_rng(3)
    for q in rng.uniform((-0.1, -0.15), (0.3, 0.2), size=(200, 2)):
        dist = float(np.min(np.hypot(*(border - q).T)))
        # inside iff on the inner side of every counter-clockwise edge
        inside = all((b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]) > 0
                     for a, b in zip(hull, hull[1:] + hull[:1]))
        assert support_margin(q, feet) == pytest.approx(dist if inside else -dist, abs=1e-4)


def test_support_margin_of_a_degenerate_hull_is_never_inside():
    assert support_margin((0.0, 0.0), [(-1.0, 0.0), (1.0, 0.0)]) == pytest.approx(0.0)
    assert support_margin((0.0, 0.5), [(-1.0, 0.0), (1.0, 0.0), (0.0, 0.0)]) == pytest.approx(-0.5)
    assert support_margin((3.0, 4.0), [(0.0, 0.0)]) == pytest.approx(-5.0)


def _lip_rk4(x, v, p, t, omega, n=4000):
    """A linear inverted pendulum x'' = omega^2 (x - p) integrated by RK4 over ``t`` (per axis)."""
    x, v = np.array(x, float), np.array(v, float)
    h = t / n
    for _ in range(n):
        k1x, k1v = v, omega ** 2 * (x - p)
        k2x, k2v = v + 0.5 * h * k1v, omega ** 2 * (x + 0.5 * h * k1x - p)
        k3x, k3v = v + 0.5 * h * k2v, omega ** 2 * (x + 0.5 * h * k2x - p)
        k4x, k4v = v + h * k3v, omega ** 2 * (x + h * k3x - p)
        x = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        v = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return x, v


def test_capture_stop_foothold_brings_the_pendulum_to_rest_between_the_feet():
    """Walked by a separate RK4 pendulum: on the stance contact until the switch, then with the
    centre of pressure at the feet's middle, the CoM comes to rest there (the capture point is
    the only rest point; any other middle diverges)."""
    mass, H = 31.0, 0.8
    omega = math.sqrt(G / H)
    x0, v0 = np.array([0.03, 0.06]), np.array([0.35, -0.25])  # sagittal ahead, lateral inwards
    t_sw = 0.25
    p = capture_stop_foothold(x0, mass * H * v0, t_sw, omega, mass, H)
    xs, vs = _lip_rk4(x0, v0, 0.0, t_sw, omega)
    mid = 0.5 * p
    np.testing.assert_allclose(mid, xs + vs / omega, atol=1e-6)  # the middle is the capture point
    xe, ve = _lip_rk4(xs, vs, mid, 3.0, omega)
    np.testing.assert_allclose(xe, mid, atol=1e-4)
    np.testing.assert_allclose(ve, 0.0, atol=1e-3)
    # a middle 1 cm off it does not come to rest: the pendulum diverges from it
    xf, _ = _lip_rk4(xs, vs, mid + 0.01, 3.0, omega)
    assert np.all(np.abs(xf - (mid + 0.01)) > 1.0)


def test_capture_stop_foothold_at_rest_is_twice_the_com_offset():
    assert capture_stop_foothold(np.array([0.02, -0.11]), np.zeros(2), 0.0, 3.5, 31.0, 0.8) == pytest.approx([0.04, -0.22])


def test_stop_step_inwards_against_hand_values():
    """``Cadence.stand_max_width``: the right foot swings (outwards is -y, heading +x)."""
    e = np.array([0.0, -1.0])
    # a 0.5 m wide step with the capture point 0.2 m out: in to 0.25 m, its sagittal part kept
    np.testing.assert_allclose(stop_step_inwards([0.05, -0.5], [0.02, -0.2], e, 0.25, 0.03), [0.05, -0.25])
    # the capture point 0.3 m out: only in to 0.33 m (it stays 3 cm inside the new foot's line)
    np.testing.assert_allclose(stop_step_inwards([0.05, -0.5], [0.02, -0.3], e, 0.25, 0.03), [0.05, -0.33])
    # a step already narrower is unchanged, even with the capture point outside it
    np.testing.assert_allclose(stop_step_inwards([0.05, -0.15], [0.02, -0.3], e, 0.25, 0.03), [0.05, -0.15])
    # a turned heading (outwards +x-ish for the left foot)
    c, s_ = math.cos(0.4), math.sin(0.4)
    fw, out = np.array([c, s_]), np.array([-s_, c])
    p = stop_step_inwards(0.1 * fw + 0.45 * out, 0.05 * fw + 0.1 * out, out, 0.3, 0.03)
    np.testing.assert_allclose([p @ fw, p @ out], [0.1, 0.3], atol=1e-12)


def test_stop_step_inwards_keeps_the_capture_point_inside_the_line_feet():
    """Checked by the independent hull margin (:func:`support_margin`): stance and new foot as
    line feet 0.2 m long along the heading, the capture point between their toes and heels; after
    the step it lies at least the margin inside their support polygon whenever it lay at least
    that far outwards of the stance foot's line."""
    rng = np.random.default_rng(11)
    fw, out = np.array([1.0, 0.0]), np.array([0.0, -1.0])
    ends = np.array([-0.1, 0.1])
    checked = 0
    for _ in range(300):
        xi = np.array([rng.uniform(-0.03, 0.03), -rng.uniform(0.0, 0.5)])
        p = np.array([rng.uniform(-0.02, 0.02), -rng.uniform(0.1, 0.8)])
        q = stop_step_inwards(p, xi, out, 0.25, 0.03)
        assert q @ fw == p @ fw and q @ out <= max(0.25, xi @ out + 0.03) + 1e-12
        if q @ out <= xi @ out + 0.03 - 1e-9 or xi @ out < 0.03:
            continue  # a step already too narrow (left unchanged), or the capture point inside the stance foot
        feet = [(x, 0.0) for x in ends] + [(q[0] + x, q[1]) for x in ends]
        assert support_margin(xi, feet) >= 0.03 - 1e-6
        checked += 1
    assert checked > 100


def test_cop_floor_polygon_is_where_floored_forces_put_the_centre_of_pressure():
    """Against the centre of pressure of sampled forces (each point at least the floor, the
    total the weight): every one lies inside the shrunk polygon, and the extremes (all the
    force above the floor on one point) are its corners; two line feet 0.45 m across with 40 N
    on each of four points of 327 N (Cassie's weight) keep it 0.110 m off each foot's line (hand value)."""
    rng = np.random.default_rng(12)
    feet = np.array([[-0.1, 0.0], [0.1, 0.0], [-0.05, 0.45], [0.15, 0.45]])
    fz_min, weight = 40.0, 327.0
    poly = cop_floor_polygon(feet, fz_min, weight)
    for _ in range(500):
        f = fz_min + (weight - 4 * fz_min) * rng.dirichlet(np.ones(4) * 0.3)
        cop = f @ feet / f.sum()
        assert support_margin(cop, poly) >= -1e-9
    for i in range(4):
        f = np.full(4, fz_min)
        f[i] += weight - 4 * fz_min
        np.testing.assert_allclose(f @ feet / weight, poly[i], atol=1e-12)
    # laterally: from 0.45 * 80 / 327 to 0.45 * (1 - 80 / 327)
    assert poly[:, 1].min() == pytest.approx(0.1101, abs=1e-4) and poly[:, 1].max() == pytest.approx(0.45 - 0.1101, abs=1e-4)
    # no floor: the feet's own polygon; a floor that takes the whole weight: one point
    np.testing.assert_allclose(cop_floor_polygon(feet, 0.0, weight), feet)
    assert np.ptp(cop_floor_polygon(feet, 100.0, weight), axis=0) == pytest.approx([0.0, 0.0])


def test_stand_gains_change_only_the_force_floor_and_the_press():
    assert stand_gains(Cadence()) is SETTLE_GAINS
    g = stand_gains(Cadence(stand_hold=True, stand_fz_min=40.0, stand_press=5.0))
    assert (g.fz_min, g.press_acc) == (40.0, 5.0)
    assert dataclasses.replace(g, fz_min=SETTLE_GAINS.fz_min, press_acc=SETTLE_GAINS.press_acc) == SETTLE_GAINS
    # session 12: and the floor on each foot's two points together
    g = stand_gains(Cadence(stand_hold=True, stand_fz_min=5.0, stand_fz_foot=80.0))
    assert (g.fz_min, g.fz_min_foot) == (5.0, 80.0) and SETTLE_GAINS.fz_min_foot == 0.0
    assert dataclasses.replace(g, fz_min=SETTLE_GAINS.fz_min, fz_min_foot=0.0, press_acc=SETTLE_GAINS.press_acc) \
        == SETTLE_GAINS


def test_cop_reach_polygon_is_where_point_and_foot_floors_put_the_centre_of_pressure():
    """Against an LP (scipy's linprog over the four normal forces: each point at least
    ``fz_point``, each foot's two at least ``fz_foot``, the total the weight): in 16 directions the
    polygon reaches exactly as far as the optimal forces put the centre of pressure, and sampled
    feasible forces all land inside it; without an active foot floor it is
    :func:`cop_floor_polygon`; hand values of Cassie's line feet (+-0.079 m long, 0.45 m apart,
    327 N) under session 12's floors (5 N per point, 80 N per foot): along the feet
    0.079 (1 - 4 x 5 / 327) = 0.0742 m from the middle (both heels at 5 N, the toes the rest), and
    across them 80 / 327 of the width from either foot's line."""
    from scipy.optimize import linprog

    rng = np.random.default_rng(12)
    left = np.array([[0.079, 0.45], [-0.079, 0.45]])
    right = np.array([[0.079, 0.0], [-0.079, 0.0]])
    pts = np.vstack([left, right])
    weight = 327.0
    for a, F in ((5.0, 80.0), (40.0, 0.0), (0.0, 150.0), (20.0, 100.0)):
        poly = cop_reach_polygon(left, right, a, F, weight)
        A_ub = -np.array([[1.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.0]])
        for ang in np.linspace(0.0, 2 * math.pi, 16, endpoint=False):
            dvec = np.array([math.cos(ang), math.sin(ang)])
            lp = linprog(-(pts @ dvec) / weight, A_ub=A_ub, b_ub=[-F, -F], A_eq=np.ones((1, 4)), b_eq=[weight],
                         bounds=[(a, None)] * 4)
            assert lp.status == 0
            assert float(np.max(poly @ dvec)) == pytest.approx(-lp.fun, abs=1e-9)
        inside = []
        for _ in range(2000):
            f = a + (weight - 4 * a) * rng.dirichlet(np.ones(4) * 0.3)
            if f[0] + f[1] >= F and f[2] + f[3] >= F:
                inside.append(support_margin(f @ pts / weight, poly))
        assert len(inside) > 50 and min(inside) >= -1e-9
    # no active foot floor (80 <= 2 x 40): the shrunk polygon of cop_floor_polygon
    a40 = cop_reach_polygon(left, right, 40.0, 80.0, weight)
    assert set(map(tuple, np.round(a40, 9))) == set(map(tuple, np.round(cop_floor_polygon(pts, 40.0, weight), 9)))
    poly = cop_reach_polygon(left, right, 5.0, 80.0, weight)
    assert poly[:, 0].max() == pytest.approx(0.079 * (1 - 4 * 5.0 / weight), abs=1e-12)
    assert poly[:, 0].max() == pytest.approx(0.0742, abs=1e-4)
    assert poly[:, 1].min() == pytest.approx(0.45 * 80.0 / weight, abs=1e-12)
    assert poly[:, 1].max() == pytest.approx(0.45 * (1 - 80.0 / weight), abs=1e-12)
    # floors heavier than the weight: no such forces, the points' mean
    np.testing.assert_allclose(cop_reach_polygon(left, right, 0.0, 200.0, weight), [pts.mean(axis=0)])


def test_the_qp_keeps_each_foot_at_its_floor_but_frees_the_points(cassie_xml):
    """``Gains.fz_min_foot`` in the QP (one solve, standing in the home pose, asked to move the
    CoM 10 cm backwards: the QP pushes the centre of pressure ahead of it, onto the toes): with
    40 N per point the heels are held at 40 N; with 5 N per point and 80 N per foot each foot
    still carries at least 80 N, but the heels go down to their 5 N and the toes take more."""
    import mujoco

    from sim.cassie import initial_qpos
    from sim.physics.osc import OSC
    from sim.plan import Terrain
    from sim.world import build_world

    world = build_world(Terrain.flat(1, 2, 0.0), cassie_xml)
    m = world.model
    forces = {}
    for a, F in ((40.0, 0.0), (5.0, 80.0)):
        d = mujoco.MjData(m)
        d.qpos[:] = initial_qpos(world, np.array([1.0, 1.0, 0.0]), 0.0)
        mujoco.mj_forward(m, d)
        osc = OSC(m, world.home_qpos, dataclasses.replace(SETTLE_GAINS, fz_min=a, fz_min_foot=F))
        com = d.subtree_com[world.pelvis_body].copy()
        ref = {"com": com + np.array([-0.1, 0.0, 0.0]), "com_vel": np.zeros(3), "com_acc": np.zeros(3), "yaw": 0.0,
               "yaw_rate": 0.0, "stance": {"left": 1.0, "right": 1.0}, "swing": None,
               "touching": {"left": True, "right": True}}
        mujoco.mj_step1(m, d)
        osc.solve(d, ref)
        assert osc.last_flag >= 1
        forces[F] = osc.last_f.reshape(4, 3)[:, 2]  # left toe, left heel, right toe, right heel
    pt = forces[0.0]
    assert pt[[1, 3]] == pytest.approx([40.0, 40.0], abs=1e-6)  # the heels held at the point floor
    f = forces[80.0]
    assert f[0] + f[1] >= 80.0 - 1e-6 and f[2] + f[3] >= 80.0 - 1e-6  # each foot at its floor or above...
    assert f[[1, 3]] == pytest.approx([5.0, 5.0], abs=1e-6)  # ...its heel down to the point's 5 N...
    assert f[0] + f[2] > pt[0] + pt[2] + 50.0  # ...and the toes take the rest


def _two_treads():
    """An upper tread 0.4 m high for x in [0, 1), a lower one 0.3 m for [1, 1.4), ground beyond."""
    from sim.plan import StairStep, Terrain

    return Terrain.flat(1, 2, 0.0, stairs=(StairStep(0.0, 1.0, 0.0, 2.7, 0.4), StairStep(1.0, 1.4, 0.0, 2.7, 0.3)))


def test_tread_foothold_keeps_the_riser_nose_behind_the_foot_clear():
    from sim.physics.cadence import tread_foothold

    terrain = _two_treads()
    fw = np.array([1.0, 0.0])  # walking down
    # 5 cm ahead of the nose: moved forwards to 0.16 m ahead of it (the least shift; 5 mm grid)
    xy, shift = tread_foothold((1.05, 0.5), fw, terrain, 0.16, 0.12, 0.10)
    assert 1.16 - 1e-9 <= xy[0] <= 1.165 + 1e-9 and xy[1] == 0.5 and shift == pytest.approx(xy[0] - 1.05)
    # already clear: unchanged
    xy, shift = tread_foothold((1.2, 0.5), fw, terrain, 0.16, 0.12, 0.10)
    assert tuple(xy) == (1.2, 0.5) and shift == 0.0
    # the foot's front end over the lower edge (1.4): moved back until the whole foot is on the tread
    xy, _ = tread_foothold((1.34, 0.5), fw, terrain, 0.16, 0.12, 0.10)
    assert 1.295 - 1e-9 <= xy[0] < 1.30
    # walking up (heading -x on the ground beyond x 1.4, the 0.3 m tread ahead): the foot's
    # centre kept 12 cm before that riser
    xy, _ = tread_foothold((1.45, 0.5), -fw, terrain, 0.16, 0.12, 0.10)
    assert 1.52 - 1e-9 <= xy[0] <= 1.525 + 1e-9


def test_tread_foothold_stays_in_the_bound_or_leaves_the_foothold_unmoved():
    from sim.physics.cadence import tread_foothold

    terrain = _two_treads()
    fw = np.array([1.0, 0.0])
    # a step onto psp's foothold (1.2, 0.5) within 0.08 m: the least shift inside the disc too
    xy, _ = tread_foothold((1.13, 0.56), fw, terrain, 0.16, 0.12, 0.10, within=(np.array([1.2, 0.5]), 0.08))
    assert xy[0] >= 1.16 - 1e-9 and float(np.hypot(*(xy - (1.2, 0.5)))) <= 0.08 + 1e-9
    # no point of the tread is clear within reach: unmoved, shift 0
    xy, shift = tread_foothold((1.05, 0.5), fw, terrain, 0.16, 0.12, 0.10, reach=0.05)
    assert tuple(xy) == (1.05, 0.5) and shift == 0.0


def test_path_apex_is_the_highest_ground_under_the_foot_along_the_swing():
    from sim.physics.cadence import path_apex

    terrain = _two_treads()
    assert path_apex((0.5, 0.5), (1.2, 0.5), terrain, 0.10) == pytest.approx(0.4)
    assert path_apex((1.15, 0.5), (1.28, 0.5), terrain, 0.10) == pytest.approx(0.3)
    # a swing on the lower tread whose foot (0.1 m beyond its start) reaches back over the nose
    assert path_apex((1.08, 0.5), (1.28, 0.5), terrain, 0.10) == pytest.approx(0.4)
    assert path_apex((1.5, 0.5), (1.9, 0.5), terrain, 0.05) == pytest.approx(0.0)


def test_tread_foothold_ahead_first_walks_on_rather_than_back():
    from sim.physics.cadence import tread_foothold

    terrain = _two_treads()
    fw = np.array([1.0, 0.0])
    # 3 cm behind the nose, on the upper tread: the least shift is back (the whole foot on it,
    # centre <= 0.90), ahead first it is onto the lower tread, 0.16 m past the nose
    xy, _ = tread_foothold((0.97, 0.5), fw, terrain, 0.16, 0.12, 0.10)
    assert 0.895 - 1e-9 <= xy[0] < 0.90
    xy, _ = tread_foothold((0.97, 0.5), fw, terrain, 0.16, 0.12, 0.10, ahead_first=True)
    assert 1.16 - 1e-9 <= xy[0] <= 1.165 + 1e-9
