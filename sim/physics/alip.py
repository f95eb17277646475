"""ALIP foot placement (Gong and Grizzle): the angular momentum about the contact point as state.

Per horizontal axis, with ``x`` the CoM's offset from the stance contact point and ``L`` the
angular momentum about that point (sign such that ``L = m H v`` for a point mass moving at ``v``
at height ``H``), the angular-momentum linear inverted pendulum is

    x' = L / (m H),   L' = m g x      (omega^2 = g / H)

(Gong and Grizzle, "Angular momentum about the contact point for control of bipedal locomotion:
validation in a LIP-based controller", 2020/2022; the state they use on Cassie).  Its flow over
``t`` is ``x(t) = cosh(w t) x0 + sinh(w t) L0 / (m H w)``, ``L(t) = m H w sinh(w t) x0 +
cosh(w t) L0``.  ``L`` about the contact point does not jump at a touch-down on level ground
(the impulse acts through the new contact point), which is why it makes a better feedback state
than the CoM velocity, which rings with the contact forces.

Foot placement: predict ``(x, L)`` at the touch-down ``T_left`` seconds ahead; the new foot at
offset ``x0' = c_td - p`` from the CoM starts a step of duration ``T_next`` that ends with
``L_end = m H w sinh(w T_next) x0' + cosh(w T_next) L_td``; choosing ``L_end = L_des`` gives

    p = c_td - (L_des - cosh(w T_next) L_td) / (m H w sinh(w T_next)).
"""

from __future__ import annotations

import math

import numpy as np

G = 9.81


def alip_flow(x0, L0, t: float, omega: float, mass: float, height: float):
    """(x, L) after ``t`` [s] of the ALIP from (x0 [m], L0 [kg m^2/s]) (arrays per axis)."""
    c, s = math.cosh(omega * t), math.sinh(omega * t)
    k = mass * height * omega
    x0, L0 = np.asarray(x0, float), np.asarray(L0, float)
    return c * x0 + s * L0 / k, k * s * x0 + c * L0


def alip_foothold(x_rel, L, t_left: float, t_next: float, L_des, omega: float, mass: float, height: float):
    """The next contact point's offset [m] from the *current* stance contact (per axis), so that
    the step after the touch-down ends with angular momentum ``L_des``.  ``x_rel``: CoM minus
    stance contact now; ``L``: angular momentum about the stance contact now; ``t_left``: time to
    the touch-down; ``t_next``: duration of the next step (module docstring)."""
    x_td, L_td = alip_flow(x_rel, L, max(t_left, 0.0), omega, mass, height)
    k = mass * height * omega
    x0n = (np.asarray(L_des, float) - math.cosh(omega * t_next) * L_td) / (k * math.sinh(omega * max(t_next, 1e-3)))
    return x_td - x0n


def angular_momentum_about(point, com, com_vel, L_com, mass: float) -> np.ndarray:
    """(L_sag_x, L_sag_y): the horizontal angular momentum about ``point`` in the convention of
    the module (per world axis x and y, ``L = m H v`` for a point mass), from the CoM position
    and velocity and the angular momentum about the CoM ``L_com`` (MuJoCo's
    ``subtree_angmom`` of the root after ``mj_subtreeVel``).  The world vector is
    ``L_p = L_com + m (c - p) x v``; axis x's pendulum turns about world y (``L_p[1]``), axis
    y's about world -x (``-L_p[0]``)."""
    r = np.asarray(com, float) - np.asarray(point, float)
    Lp = np.asarray(L_com, float) + mass * np.cross(r, np.asarray(com_vel, float))
    return np.array([Lp[1], -Lp[0]])


def alip_foothold_preview(x_rel, L, t_left: float, t_one: float, t_two: float, target_two, L_des,
                          omega: float, mass: float, height: float):
    """Two-step preview: the next contact point's offset [m] from the current stance contact (per
    axis) such that, after a step of ``t_one`` [s] on it, :func:`alip_foothold` (aiming the step
    after at ``L_des``, lasting ``t_two``) places the foot after it exactly at ``target_two``
    (offset from the current stance contact).  Linear in the first foothold ``p1``: with
    ``(x_td, L_td)`` the state at the touch-down, ``x1 = x_td - p1``, the second foothold is
    ``p1 + a x1 + b`` with ``a = cosh(w t1) + cosh(w t2) sinh(w t1) / sinh(w t2)`` and
    ``b = L_td/(m H w) (sinh(w t1) + cosh(w t1) cosh(w t2) / sinh(w t2)) - L_des / (m H w sinh(w t2))``,
    so ``p1 = (target_two - a x_td - b) / (1 - a)`` (``a > 1``)."""
    x_td, L_td = alip_flow(x_rel, L, max(t_left, 0.0), omega, mass, height)
    k = mass * height * omega
    c1, s1 = math.cosh(omega * t_one), math.sinh(omega * t_one)
    c2, s2 = math.cosh(omega * t_two), math.sinh(omega * max(t_two, 1e-3))
    a = c1 + c2 * s1 / s2
    b = (L_td / k) * (s1 + c1 * c2 / s2) - np.asarray(L_des, float) / (k * s2)
    return (np.asarray(target_two, float) - a * x_td - b) / (1.0 - a)

