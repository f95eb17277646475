"""The prismatic inverted pendulum in closed form (paper Sec. II-A, Eq. (1)).

With the CoM constrained to a plane h = k (x - x_foot) + h_apex above the stance foot, the
pendulum's equation of motion x'' = (g + z'') (x - x_foot) / h becomes, because z'' = k x'',

    x'' = omega^2 (x - x_foot),   omega = sqrt(g / h_apex),

whatever the slope k (a step up or down changes the CoM height, not the horizontal motion).
Because the CoM plane depends on x only, the lateral motion obeys the same law,
y'' = omega^2 (y - y_foot).  Everything below works on one such coordinate, written
``u = p - p_foot`` (offset from the stance foot [m]) and ``v = p'`` [m/s]:

* solution:  u(t) = u0 cosh(w t) + (v0 / w) sinh(w t),  v(t) = u0 w sinh(w t) + v0 cosh(w t);
* invariant (orbital energy): v^2 - w^2 u^2 = v0^2 - w^2 u0^2, which is Eq. (1) solved for v;
* time: the divergent component u + v / w grows as exp(w t) and the convergent component
  u - v / w decays as exp(-w t), so the time between two states of one orbit is
  t = ln(dcm1 / dcm0) / w = -ln(ccm1 / ccm0) / w; the form with less cancellation is used.

All functions take numpy arrays (or floats) and broadcast; none loops in Python.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def propagate(u0: ArrayLike, v0: ArrayLike, t: ArrayLike, omega: float) -> tuple[Array, Array]:
    """State after time ``t`` [s] from offset ``u0`` [m] and velocity ``v0`` [m/s] on one
    stance foot (closed-form solution of x'' = omega^2 x).  Returns ``(u, v)``."""
    u0 = np.asarray(u0, dtype=float)
    v0 = np.asarray(v0, dtype=float)
    wt = omega * np.asarray(t, dtype=float)
    c, s = np.cosh(wt), np.sinh(wt)
    return u0 * c + (v0 / omega) * s, u0 * omega * s + v0 * c


def orbital_energy(u: ArrayLike, v: ArrayLike, omega: float) -> Array:
    """The invariant v^2 - omega^2 u^2 [m^2/s^2] of Eq. (1).  Positive: the CoM passes over
    the foot (sagittal apex exists); negative: it turns back before the foot (lateral apex)."""
    u = np.asarray(u, dtype=float)
    v = np.asarray(v, dtype=float)
    return v * v - (omega * u) ** 2


def phase_velocity(p: ArrayLike, p0: ArrayLike, v0: ArrayLike, p_foot: ArrayLike, omega: float,
                   sign: ArrayLike = 1.0) -> Array:
    """Eq. (1): the CoM velocity [m/s] at position ``p`` [m] on the phase curve through the
    apex state ``(p0, v0)`` around the foot at ``p_foot``; ``sign`` picks the branch.
    NaN where the curve does not reach ``p`` (negative radicand)."""
    p, p0, pf = (np.asarray(a, dtype=float) for a in (p, p0, p_foot))
    v0 = np.asarray(v0, dtype=float)
    rad = omega**2 * ((p - pf) ** 2 - (p0 - pf) ** 2) + v0**2
    with np.errstate(invalid="ignore"):
        return np.asarray(sign, dtype=float) * np.sqrt(np.where(rad >= 0.0, rad, np.nan))


def divergent(u: ArrayLike, v: ArrayLike, omega: float) -> Array:
    """The divergent component u + v / omega [m] (grows as exp(omega t))."""
    return np.asarray(u, dtype=float) + np.asarray(v, dtype=float) / omega


def convergent(u: ArrayLike, v: ArrayLike, omega: float) -> Array:
    """The convergent component u - v / omega [m] (decays as exp(-omega t))."""
    return np.asarray(u, dtype=float) - np.asarray(v, dtype=float) / omega


def time_between(u0: ArrayLike, v0: ArrayLike, u1: ArrayLike, v1: ArrayLike, omega: float) -> Array:
    """Closed-form time [s] to go from state ``(u0, v0)`` to state ``(u1, v1)`` of the same
    orbit on one foot.  Reads offsets [m] and velocities [m/s]; returns t = ln(dcm1/dcm0)/omega
    or -ln(ccm1/ccm0)/omega, whichever has the better-conditioned components; NaN when the
    second state does not follow the first (different orbit branch or negative time)."""
    u0, v0, u1, v1 = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (u0, v0, u1, v1)))
    dcm0, dcm1 = divergent(u0, v0, omega), divergent(u1, v1, omega)
    ccm0, ccm1 = convergent(u0, v0, omega), convergent(u1, v1, omega)
    scale0 = np.abs(u0) + np.abs(v0) / omega
    scale1 = np.abs(u1) + np.abs(v1) / omega
    tiny = 1e-300
    # relative size of each component against the size of its terms (1 = no cancellation)
    q_d = np.minimum(np.abs(dcm0) / (scale0 + tiny), np.abs(dcm1) / (scale1 + tiny))
    q_c = np.minimum(np.abs(ccm0) / (scale0 + tiny), np.abs(ccm1) / (scale1 + tiny))
    with np.errstate(divide="ignore", invalid="ignore"):
        t_d = np.log(dcm1 / dcm0) / omega
        t_c = -np.log(ccm1 / ccm0) / omega
    t = np.where(q_d >= q_c, t_d, t_c)
    return np.where(t >= -1e-12, np.maximum(t, 0.0), np.nan)


def time_to_position(u0: ArrayLike, v0: ArrayLike, u1: ArrayLike, omega: float) -> Array:
    """First time t >= 0 [s] at which the CoM starting at ``(u0, v0)`` reaches offset ``u1``
    [m], in closed form.  With E = exp(omega t), u(t) = a E + b / E, a = dcm0 / 2,
    b = ccm0 / 2, so E solves a E^2 - u1 E + b = 0, whose roots are
    E = (u1 +- |v1| / omega) / dcm0 with |v1| from Eq. (1).  NaN when never reached."""
    u0, v0, u1 = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (u0, v0, u1)))
    e = orbital_energy(u0, v0, omega) + (omega * u1) ** 2  # = v1^2
    with np.errstate(invalid="ignore"):
        speed = np.sqrt(np.where(e >= 0.0, e, np.nan))
    best = np.full(u0.shape, np.inf)
    for sgn in (1.0, -1.0):
        t = time_between(u0, v0, u1, sgn * speed, omega)
        best = np.where(np.isfinite(t) & (t < best), t, best)
    return np.where(np.isfinite(best), best, np.nan)
