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
