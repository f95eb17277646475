"""ALIP foot placement (sim/physics/alip.py) against the pendulum it models, integrated numerically."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.physics.alip import alip_flow, alip_foothold, angular_momentum_about

M, H = 31.0, 0.8
W = math.sqrt(9.81 / H)


def _integrate(x, L, t, n=20000):
    """x' = L/(mH), L' = m g x by classical RK4 (an independent solution of the same ODE)."""
    h = t / n
    f = lambda x, L: (L / (M * H), M * 9.81 * x)  # noqa: E731
    for _ in range(n):
        k1 = f(x, L)
        k2 = f(x + h / 2 * k1[0], L + h / 2 * k1[1])
        k3 = f(x + h / 2 * k2[0], L + h / 2 * k2[1])
        k4 = f(x + h * k3[0], L + h * k3[1])
        x += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        L += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return x, L


def test_flow_is_the_pendulum():
    x, L = alip_flow(-0.05, 10.0, 0.3, W, M, H)
    xr, Lr = _integrate(-0.05, 10.0, 0.3)
    assert float(x) == pytest.approx(xr, rel=1e-9) and float(L) == pytest.approx(Lr, rel=1e-9)


def test_foothold_reaches_the_wanted_momentum_after_the_next_step():
    x_rel, L, t_left, t_next, L_des = np.array([0.02, -0.03]), np.array([8.0, -2.0]), 0.15, 0.4, np.array([9.0, 1.5])
    p = alip_foothold(x_rel, L, t_left, t_next, L_des, W, M, H)
    for k in range(2):
        x_td, L_td = _integrate(x_rel[k], L[k], t_left)
        # L about the new contact equals L about the old one at the touch-down (level ground)
        _, L_end = _integrate(x_td - (p[k] - 0.0), L_td, t_next)
        # the CoM's offset from the new contact is x_td + (old contact - new contact) = x_td - p
        assert L_end == pytest.approx(L_des[k], rel=1e-7, abs=1e-9)


def test_momentum_of_a_point_mass():
    # a point mass 0.8 m above the contact moving forward at 0.5 m/s and left at 0.2 m/s
    L = angular_momentum_about((0, 0, 0), (0.1, 0.0, 0.8), (0.5, 0.2, 0.0), np.zeros(3), M)
    assert L == pytest.approx([M * H * 0.5, M * H * 0.2])


def test_preview_places_the_step_after_next_on_its_target():
    """alip_foothold_preview's first foothold, walked by the RK4 pendulum, makes alip_foothold's
    next foothold (the step after aiming at L_des) land on the target."""
    from sim.physics.alip import alip_foothold_preview

    x_rel, L, t_left, t_one, t_two = np.array([0.03, -0.06]), np.array([9.0, 3.0]), 0.12, 0.4, 0.35
    target, L_des = np.array([0.55, 0.05]), np.array([8.0, -4.0])
    p1 = alip_foothold_preview(x_rel, L, t_left, t_one, t_two, target, L_des, W, M, H)
    for k in range(2):
        x_td, L_td = _integrate(x_rel[k], L[k], t_left)
        x1, L1 = _integrate(x_td - p1[k], L_td, t_one)  # the step on p1, to its end
        # the next foothold from that state (no time left), relative to p1, plus p1
        q = alip_foothold(np.array([x1]), np.array([L1]), 0.0, t_two, np.array([L_des[k]]), W, M, H)
        assert p1[k] + float(q[0]) == pytest.approx(target[k], abs=1e-6)


def _natural_by_rk4(x_rel, L, T, L_des):
    """The contact offset (from the CoM) of a step of ``T`` that ends with ``L_des``, by RK4:
    the end momentum is affine in the offset, so two integrations give it exactly."""
    _, La = _integrate(0.0, L, T, n=4000)
    _, Lb = _integrate(0.1, L, T, n=4000)
    return (L_des - La) / ((Lb - La) / 0.1)  # the CoM's offset x0 from the contact


def _walk_by_rk4(x_rel, L, t_left, durations, feet):
    """The CoM and momentum (about the last contact) at the switch onto the step after
    ``feet`` (contacts from the current one), by RK4 step after step; L is continuous."""
    c, Lc = _integrate(x_rel, L, t_left, n=4000)      # c: CoM offset from the current contact 0
    for T, p in zip(durations, feet):
        x, Lc = _integrate(c - p, Lc, T, n=4000)
        c = p + x
    return c, Lc


def test_multistep_preview_with_two_steps_is_the_two_step_preview():
    """n = 2 leaves one step for one condition: alip_foothold_preview's closed form."""
    from sim.physics.alip import alip_foothold_preview, alip_multistep_preview

    for x_rel, L, t_left, target, L2 in ((0.03, 9.0, 0.12, 0.55, -4.0), (-0.02, -3.0, 0.25, -0.3, 5.0)):
        p, nat = alip_multistep_preview(x_rel, L, t_left, [0.4, 0.35], [7.0, L2], target, W, M, H)
        ref = alip_foothold_preview(np.array([x_rel]), np.array([L]), t_left, 0.4, 0.35, np.array([target]),
                                    np.array([L2]), W, M, H)
        assert p[0] == pytest.approx(float(ref[0]), abs=1e-5)
        assert nat == pytest.approx(target, abs=1e-5)


def test_multistep_preview_makes_the_target_the_natural_foothold_of_the_pendulum():
    """Walked by the RK4 pendulum (no code shared with the preview's map) on the planned
    contacts, the state at the switch onto step n makes the target the foothold whose step ends
    with L_des_n; and the correction is spread: every intermediate step moves."""
    from sim.physics.alip import alip_multistep_preview

    x_rel, L, t_left = 0.02, -4.0, 0.1  # lateral: the CoM moving towards the stance foot's inside
    T = [0.4, 0.4, 0.4, 0.35]
    L_des = [4.5, -4.5, 4.5, -4.5]
    target = -0.18  # psp's foothold, 7 cm outwards of a 0.25 m gait's (-0.25 + 0.5 - 0.25 ... )
    p, nat = alip_multistep_preview(x_rel, L, t_left, T, L_des, target, W, M, H)
    assert nat == pytest.approx(target, abs=1e-4)
    c, Lc = _walk_by_rk4(x_rel, L, t_left, T[:-1], p)
    assert c - _natural_by_rk4(c, Lc, T[-1], L_des[-1]) == pytest.approx(target, abs=1e-4)
    # each intermediate step's own natural foothold, by RK4, differs from the plan by a part
    c, Lc = _integrate(x_rel, L, t_left, n=4000)
    devs = []
    for i, pi in enumerate(p):
        devs.append(pi - (c - _natural_by_rk4(c, Lc, T[i], L_des[i])))
        x, Lc = _integrate(c - pi, Lc, T[i], n=4000)
        c = pi + x
    assert all(abs(dv) > 1e-3 for dv in devs)


def test_multistep_preview_is_the_least_squares_plan_of_a_grid_search_with_step_limits():
    """Three steps (two free contacts), a lateral gait with no-crossing and width limits, free
    and binding: the preview's plan against a brute-force grid (1 mm) of the cost it states,
    each candidate walked with the step map from scipy's matrix exponential of the ODE (not
    cosh/sinh): no grid point within the limits costs less, and the plan keeps the limits."""
    from scipy.linalg import expm

    from sim.physics.alip import alip_multistep_preview

    F = np.array([[0.0, 1.0 / (M * H)], [M * 9.81, 0.0]])  # d/dt (x, L) about a fixed contact
    # lateral axis: the right foot stands at 0, the CoM 0.1 m to its left moving left; steps 1
    # and 3 are the left foot's (0.10-0.45 m outwards = +y), step 2 the right's
    x_rel, L, t_left = 0.1, 3.0, 0.12
    T = [0.4, 0.4, 0.35]
    L_des = [-4.0, 4.0, -4.0]
    lo, hi = [0.10, -0.45, 0.10], [0.45, -0.10, 0.45]
    E = [expm(F * t) for t in T]
    s0 = expm(F * t_left) @ np.array([x_rel, L])

    def cost(P1, P2, tgt):
        """The stated cost of contacts (P1, P2) (arrays), walked with the matrix exponential;
        and the natural foothold of step 3."""
        c, Lc = np.full(P1.shape, s0[0]), np.full(P1.shape, s0[1])
        total = np.zeros(P1.shape)
        for i, pi in enumerate((P1, P2)):
            nat_i = c - (L_des[i] - E[i][1, 1] * Lc) / E[i][1, 0]  # E[1,0] x0 + E[1,1] L = L_des
            total += (pi - nat_i) ** 2
            x0 = c - pi
            c, Lc = pi + E[i][0, 0] * x0 + E[i][0, 1] * Lc, E[i][1, 0] * x0 + E[i][1, 1] * Lc
        nat = c - (L_des[2] - E[2][1, 1] * Lc) / E[2][1, 0]
        return total + 1e4 * (nat - tgt) ** 2, nat

    g1 = np.arange(-0.8, 0.8, 0.001)
    G1, G2 = (a.ravel() for a in np.meshgrid(g1, g1, indexing="ij"))
    results = {}
    cases = (("free", 0.30, None), ("limits", 0.30, (lo, hi)), ("narrow", 0.5, (lo, hi)), ("wide", 0.0, (lo, hi)))
    for name, tgt, bounds in cases:
        kw = {} if bounds is None else {"step_lo": bounds[0], "step_hi": bounds[1]}
        p, nat = alip_multistep_preview(x_rel, L, t_left, T, L_des, tgt, W, M, H, **kw)
        P1, P2 = G1, G2
        if bounds is not None:
            u = (P1, P2 - P1, tgt - P2)
            ok = np.all([(bounds[0][i] - 1e-9 <= u[i]) & (u[i] <= bounds[1][i] + 1e-9) for i in range(3)], axis=0)
            P1, P2 = P1[ok], P2[ok]
            u = (p[0], p[1] - p[0], tgt - p[1])
            assert all(bounds[0][i] - 1e-6 <= u[i] <= bounds[1][i] + 1e-6 for i in range(3)), (name, p)
        grid_cost, _ = cost(P1, P2, tgt)
        own_cost, own_nat = cost(np.array([p[0]]), np.array([p[1]]), tgt)
        assert own_nat[0] == pytest.approx(nat, abs=1e-6)
        assert own_cost[0] <= grid_cost.min() + 1e-9, (name, own_cost, grid_cost.min())
        results[name] = (p, nat)
    # the target is met in every case: with the limits not binding (the same plan as without),
    # and where one binds (step 2 at the 0.10 m no-crossing line, step 3 at it), the others
    # take the correction
    for name, tgt, _ in cases:
        assert results[name][1] == pytest.approx(tgt, abs=1e-4), name
    assert results["limits"][0] == pytest.approx(results["free"][0], abs=1e-6)
    p = results["narrow"][0]
    free, _ = alip_multistep_preview(x_rel, L, t_left, T, L_des, 0.5, W, M, H)
    assert free[1] - free[0] > -0.10 + 0.02  # unbounded, step 2 would cross the line
    assert p[1] - p[0] == pytest.approx(-0.10, abs=1e-6)
    p = results["wide"][0]
    assert 0.0 - p[1] == pytest.approx(0.10, abs=1e-6)
    # a target no plan can step onto within the limits (0.9 m with 0.30 m wide steps): the
    # steps taken before it keep theirs, and step 3's (dropped) is the one broken
    p, nat = alip_multistep_preview(x_rel, L, t_left, T, L_des, 0.9, W, M, H, step_lo=lo,
                                    step_hi=[0.30, -0.10, 0.30])
    assert 0.10 - 1e-6 <= p[0] <= 0.30 + 1e-6 and -0.30 - 1e-6 <= p[1] - p[0] <= -0.10 + 1e-6
    assert 0.9 - p[1] > 0.30 + 1e-3
