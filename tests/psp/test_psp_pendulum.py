"""The closed-form pendulum (Eq. (1)) against numerical integration with scipy's solve_ivp."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from psp.constants import GRAVITY, H_APEX, OMEGA
from psp.pendulum import orbital_energy, phase_velocity, propagate, time_between, time_to_position

RTOL = 1e-6


def _integrate_3d(p0, v0, foot, k, h_apex, t_end, t_eval):
    """A point mass pushed along its leg (force lambda (p - foot)) whose magnitude keeps the CoM
    on the plane z - z_foot = k (x - x_foot) + h_apex: lambda/m = (g + z'') / (z - z_foot) with
    z'' = k x''.  Integrated without using the closed form; returns the solve_ivp solution."""

    def rhs(_t, s):
        p, v = s[:3], s[3:]
        r = p - foot
        # x'' = lam r_x, z'' = lam r_z - g and z'' = k x''  =>  lam = g / (r_z - k r_x)
        lam = GRAVITY / (r[2] - k * r[0])
        a = lam * r - np.array([0.0, 0.0, GRAVITY])
        return np.concatenate([v, a])

    return solve_ivp(rhs, (0.0, t_end), np.concatenate([p0, v0]), t_eval=t_eval,
                     rtol=1e-11, atol=1e-13, method="DOP853")


@pytest.mark.parametrize("k", [0.0, 0.25, -0.4])
def test_closed_form_matches_integrated_3d_pendulum(k):
    foot = np.array([0.0, 0.0, 0.0])
    x0, y0, vx0, vy0 = -0.12, 0.06, 0.55, -0.21
    z0 = k * x0 + H_APEX
    p0 = np.array([x0, y0, z0])
    v0 = np.array([vx0, vy0, k * vx0])
    t = np.linspace(0.0, 0.6, 61)
    sol = _integrate_3d(p0, v0, foot, k, H_APEX, t[-1], t)
    x, vx = propagate(x0, vx0, t, OMEGA)
    y, vy = propagate(y0, vy0, t, OMEGA)
    scale_p = np.max(np.abs(sol.y[0])) + np.max(np.abs(sol.y[1]))
    np.testing.assert_allclose(x, sol.y[0], rtol=RTOL, atol=RTOL * scale_p)
    np.testing.assert_allclose(y, sol.y[1], rtol=RTOL, atol=RTOL * scale_p)
    np.testing.assert_allclose(vx, sol.y[3], rtol=RTOL, atol=RTOL * np.max(np.abs(sol.y[3])))
    np.testing.assert_allclose(vy, sol.y[4], rtol=RTOL, atol=RTOL * np.max(np.abs(sol.y[4])))
    # the CoM stayed on its plane (the constraint the closed form assumes)
    np.testing.assert_allclose(sol.y[2], k * sol.y[0] + H_APEX, atol=1e-9)


def test_phase_curve_eq1_along_integrated_motion():
    t = np.linspace(0.0, 0.5, 26)
    sol = _integrate_3d(np.array([0.0, 0.0, H_APEX]), np.array([0.3, 0.0, 0.0]), np.zeros(3), 0.0,
                        H_APEX, t[-1], t)
    # Eq. (1) through the apex (p0 = foot, v0 = 0.3) gives the velocity at every position
    v = phase_velocity(sol.y[0], 0.0, 0.3, 0.0, OMEGA)
    np.testing.assert_allclose(v, sol.y[3], rtol=RTOL)
    e = orbital_energy(sol.y[0], sol.y[3], OMEGA)
    np.testing.assert_allclose(e, 0.09, rtol=RTOL)


@pytest.mark.parametrize("u0,v0,u1", [
    (0.0, 0.3, 0.2),        # apex to ahead of the foot
    (-0.2, 0.9, 0.0),       # behind the foot, crossing it
    (-0.2, 0.9, 0.15),
    (0.05, -0.4, 0.02),     # lateral: moving towards the foot, turning back before it
    (0.05, -0.4, 0.03),     # reached twice: the first time is wanted
    (0.01, 0.035, 0.3),     # leaving along the unstable asymptote (start from standing)
])
def test_time_to_position_matches_event_of_integration(u0, v0, u1):
    def rhs(_t, s):
        return [s[1], OMEGA**2 * s[0]]

    def hit(_t, s):
        return s[0] - u1

    hit.terminal = True
    sol = solve_ivp(rhs, (0.0, 5.0), [u0, v0], events=hit, rtol=1e-12, atol=1e-14, method="DOP853")
    t_ref = sol.t_events[0][0]
    t = float(time_to_position(u0, v0, u1, OMEGA))
    assert t == pytest.approx(t_ref, rel=RTOL)
    u, v = propagate(u0, v0, t, OMEGA)
    assert float(u) == pytest.approx(u1, abs=1e-12)
    assert float(time_between(u0, v0, u1, float(v), OMEGA)) == pytest.approx(t_ref, rel=RTOL)


def test_time_to_unreached_position_is_nan():
    # turns back 4 cm short of the foot: never reaches the foot
    u0, v0 = 0.1, -OMEGA * np.sqrt(0.1**2 - 0.04**2)
    assert np.isnan(time_to_position(u0, v0, 0.0, OMEGA))
    assert float(time_to_position(u0, v0, 0.04, OMEGA)) > 0.0


def test_vectorised_and_scalar_agree():
    u0 = np.linspace(-0.1, 0.1, 7)
    v0 = np.full(7, 0.6)
    t = time_to_position(u0, v0, 0.2, OMEGA)
    for i in range(7):
        assert t[i] == pytest.approx(float(time_to_position(u0[i], v0[i], 0.2, OMEGA)), rel=1e-14)
