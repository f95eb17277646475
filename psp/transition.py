"""The keyframe transition map s_n = T(s_c, a) and its viability (paper Def. 3.1, Thm. 3.1).

:func:`transition` computes, for arrays of current apex states, actions and candidate next
apex velocities, the whole walking step in closed form and every viability check of
Theorem 3.1.  One step, in the new local frame (origin at the current CoM apex, x along the
new heading theta_c + dtheta, y to the left):

1. The current apex state seen in the new frame (see psp.criteria): sagittal offset from the
   current foot u0x = dy2_c sin(dtheta), velocity v_c cos(dtheta); lateral offset
   u0y = dy2_c cos(dtheta), velocity -v_c sin(dtheta).  From standing (v_c = 0) the CoM
   leaves its foot along the unstable asymptotes from an offset of ``STOP_OFFSET``.
2. The next apex is at x = d over the next foot (sagittal apex: x_apex,n = x_foot,n), with
   velocity v_n.  The switch position follows from Eq. (4) and must satisfy Eq. (5).
3. t1 (current apex -> switch) and t2 (switch -> next apex) in closed form
   (psp.pendulum.time_between); t2 is infinite for a stop (v_n = 0).
4. Lateral: the CoM is propagated on the current foot for t1; the next lateral foot position
   is the unique one for which the lateral velocity is zero at the next apex, t2 later
   (Sec. II-B: "the lateral CoM velocity should reach zero at the next apex"):
   y_s - y_foot,n = -ydot_s coth(omega t2) / omega, which gives
   Delta y_2,n = -ydot_s / (omega sinh(omega t2)).  For a stop (t2 -> inf) the CoM lands on
   the stable asymptote and comes to rest over the foot (Delta y_2,n = 0).
5. Waypoints: the waypoint of the next apex lies on the line the feet straddle, midway
   between the current and the next foothold (in the new frame, y_w = (y_foot,c + y_foot,n)/2),
   and Delta y_1,n = y_w - y_apex,n.  So Delta y_1 measures the lateral sway of the CoM about
   the walking line ("to limit the amplitude of the lateral CoM oscillations", Sec. III-A),
   and, as in Fig. 5, it is a function of (v_apex, Delta y_2,c) and the action only.

Checks (Theorem 3.1 and kinematics; each a boolean array in ``Transition.checks``):
``prop_2_1`` (Eq. (2)); ``velocity`` (Eqs. (3)/(7)/(8), equal to Eq. (5)); ``climb``
(the CoM keeps moving forward to the switch); ``dy1``/``dy2`` (|Delta y_1,n| <= 0.3 m,
|Delta y_2,n| <= 0.2 m); ``sign`` (Delta y_1,n and Delta y_2,n have the sign of the next
stance foot, i.e. they match and alternate); ``feet`` (feet do not cross:
lateral separation >= FOOT_SEPARATION_MIN); ``leg`` (leg lengths at the switch <=
LEG_LENGTH_MAX); ``slope`` (|dz_foot| / d <= COM_SLOPE_MAX).  Starting from standing needs
dtheta = 0 (``prop_2_1`` carries that).

Approximation: the CoM plane of a step passes through both apexes and omega uses h_apex;
for a steering step with a height change the plane's height over the foot differs from
h_apex by |dz/d * dy2 sin dtheta| (< 3 cm in the admissible ranges).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from psp import constants as K
from psp.criteria import proposition_2_1, steering_velocity_criterion, switch_position
from psp.pendulum import propagate, time_between

Array = NDArray[np.float64]

CHECKS = ("prop_2_1", "velocity", "climb", "dy1", "dy2", "sign", "feet", "leg", "slope")


@dataclass(frozen=True)
class Transition:
    """One batch of walking steps, as numpy arrays of one common shape, in the new local frame.

    Reads: see :func:`transition`.  Fields (units m, s, m/s):
    ``u0x, v0x, u0y, v0y`` current CoM offset from/velocity relative to the current foot;
    ``foot_c`` (x, y) and ``foot_n`` (x, y) of the current and next foot (CoM at the origin at
    the current keyframe); ``x_switch``, ``v_switch`` (sagittal), ``y_switch``, ``vy_switch``;
    ``t1``, ``t2`` (inf for a stop); ``y_apex_n``, ``dy1_n``, ``dy2_n``; ``waypoint_y`` (the
    path line); ``leg_c``, ``leg_n`` (leg lengths at the switch); ``v_n``, ``d``, ``dtheta``,
    ``dz_foot``, ``stance_sign``; ``checks`` (name -> bool array); ``viable`` (all checks).
    """

    u0x: Array
    v0x: Array
    u0y: Array
    v0y: Array
    foot_c: tuple[Array, Array]
    foot_n: tuple[Array, Array]
    x_switch: Array
    v_switch: Array
    y_switch: Array
    vy_switch: Array
    t1: Array
    t2: Array
    y_apex_n: Array
    dy1_n: Array
    dy2_n: Array
    waypoint_y: Array
    leg_c: Array
    leg_n: Array
    v_n: Array
    d: Array
    dtheta: Array
    dz_foot: Array
    stance_sign: Array
    checks: dict[str, NDArray[np.bool_]] = field(repr=False)
    viable: NDArray[np.bool_] = field(repr=False)

    def failed(self, index: int | tuple = ()) -> tuple[str, ...]:
        """Names of the checks that fail at ``index`` (a flat index or an index tuple)."""
        return tuple(name for name in CHECKS if not bool(np.asarray(self.checks[name])[index]))


def transition(v_c: ArrayLike, dy2_c: ArrayLike, stance_sign: ArrayLike,
               d: ArrayLike, dtheta: ArrayLike, v_n: ArrayLike, dz_foot: ArrayLike = 0.0,
               omega: float = K.OMEGA, h_apex: float = K.H_APEX) -> Transition:
    """Evaluate T(s_c, a) for candidate next apex velocities, vectorised.

    Reads (arrays that broadcast together): current apex velocity ``v_c`` [m/s] (0 =
    standing), safety indicator ``dy2_c`` [m] in the current local frame,
    ``stance_sign`` (-1 left, +1 right: the current stance foot), step length ``d`` [m],
    heading change ``dtheta`` [rad], next apex velocity ``v_n`` [m/s] (0 = stop),
    ``dz_foot`` [m]; ``omega`` [1/s] and ``h_apex`` [m] of the pendulum.
    Returns a :class:`Transition` (module docstring for the construction and the checks).
    """
    vc, dy2, sgn, d, dth, vn, dz = np.broadcast_arrays(
        *(np.asarray(a, dtype=float) for a in (v_c, dy2_c, stance_sign, d, dtheta, v_n, dz_foot)))
    w = omega
    standing = vc <= 0.0
    stopping = vn <= 0.0
    sin, cos = np.sin(dth), np.cos(dth)
    eps = K.STOP_OFFSET

    # 1. current state in the new frame, relative to the current foot
    u0x = np.where(standing, eps, dy2 * sin)
    v0x = np.where(standing, w * eps, vc * cos)
    eps_y = K.START_LATERAL_RATIO * eps
    u0y = np.where(standing, sgn * eps_y, dy2 * cos)
    v0y = np.where(standing, sgn * w * eps_y, -vc * sin)
    xfc, yfc = -u0x, -u0y

    # 2. switch position, Eq. (4), and Eq. (5)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_sw = switch_position(0.0, xfc, v0x, d, d, vn, w)
    switch_ok = (x_sw >= 0.0) & (x_sw <= d)
    vsw2 = v0x**2 + w**2 * ((x_sw - xfc) ** 2 - u0x**2)
    energy_c = v0x**2 - (w * u0x) ** 2
    # the CoM must move forward all the way to the switch: either it passes over its foot
    # (energy > 0 or already ahead of it) or the switch comes before its turning point
    turn_back = np.sqrt(np.maximum(-energy_c, 0.0)) / w  # |offset| of the turning point
    climb = (v0x > 0.0) & (vsw2 > 0.0) & ((u0x >= 0.0) | (energy_c > 0.0) | (x_sw - xfc < -turn_back))
    v_sw = np.sqrt(np.maximum(vsw2, 0.0))

    # 3. times
    t1 = time_between(u0x, v0x, x_sw - xfc, v_sw, w)
    with np.errstate(divide="ignore", invalid="ignore"):
        t2 = np.where(stopping, np.inf, time_between(x_sw - d, v_sw, 0.0, vn, w))

    # 4. lateral motion and the next lateral foot
    uy_s, vy_s = propagate(u0y, v0y, np.where(np.isfinite(t1), t1, 0.0), w)
    y_sw = yfc + uy_s
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        wt2 = w * t2
        coth = np.where(stopping, 1.0, 1.0 / np.tanh(wt2))
        dy2_n = np.where(stopping, 0.0, -vy_s / (w * np.sinh(wt2)))
    yfn = y_sw + vy_s * coth / w
    y_apex_n = yfn + dy2_n

    # 5. waypoints
    y_w = 0.5 * (yfc + yfn)
    dy1_n = y_w - y_apex_n

    # kinematics at the switch
    k = dz / d
    h_c = h_apex + k * x_sw
    h_n = h_c - dz
    leg_c = np.sqrt((x_sw - xfc) ** 2 + (y_sw - yfc) ** 2 + h_c**2)
    leg_n = np.sqrt((x_sw - d) ** 2 + (y_sw - yfn) ** 2 + h_n**2)

    p21, _ = proposition_2_1(vc, dy2, dth, w)
    p21 = np.where(standing, np.abs(dth) < 1e-12, p21)
    vel, _ = steering_velocity_criterion(vc, vn, d, dth, dy2, w)
    vel = np.where(standing, switch_ok, vel)
    finite = np.isfinite(t1) & ~np.isnan(t2)
    next_sign = -sgn
    sign_ok = stopping | ((np.sign(dy2_n) == next_sign) & (np.sign(dy1_n) == next_sign))
    checks = {
        "prop_2_1": p21,
        "velocity": vel & switch_ok,
        "climb": climb & finite,
        "dy1": np.abs(dy1_n) <= K.DY1_MAX,
        "dy2": np.abs(dy2_n) <= K.DY2_MAX,
        "sign": sign_ok,
        "feet": sgn * (yfn - yfc) >= K.FOOT_SEPARATION_MIN,
        "leg": (leg_c <= K.LEG_LENGTH_MAX) & (leg_n <= K.LEG_LENGTH_MAX),
        "slope": np.abs(k) <= K.COM_SLOPE_MAX + 1e-12,
    }
    viable = np.ones(vc.shape, dtype=bool)
    for name in CHECKS:
        checks[name] = np.asarray(checks[name] & np.isfinite(x_sw), dtype=bool)
        viable &= checks[name]
    return Transition(
        u0x=u0x, v0x=v0x, u0y=u0y, v0y=v0y, foot_c=(xfc, yfc), foot_n=(d.copy(), yfn),
        x_switch=x_sw, v_switch=v_sw, y_switch=y_sw, vy_switch=vy_s, t1=t1, t2=t2,
        y_apex_n=y_apex_n, dy1_n=dy1_n, dy2_n=dy2_n, waypoint_y=y_w, leg_c=leg_c, leg_n=leg_n,
        v_n=vn, d=d, dtheta=dth, dz_foot=dz, stance_sign=sgn, checks=checks, viable=viable,
    )


def steady_indicators(v_apex: ArrayLike, dy2: ArrayLike, d: ArrayLike = K.STRAIGHT_STEP_LENGTH,
                      omega: float = K.OMEGA) -> Array:
    """Delta y_1 [m] of periodic straight walking at apex velocity ``v_apex`` [m/s], step
    length ``d`` [m] and safety indicator ``dy2`` [m]: with the switch half-way
    (t1 = t2 = tau, sinh(omega tau) = omega d / (2 v)), the feet sit at +-dy2 cosh(omega tau)
    from the path and the apex at dy2 (cosh(omega tau) - 1) from it, so
    Delta y_1 = dy2 (cosh(omega tau) - 1) = dy2 (sqrt(1 + (omega d / 2 v)^2) - 1)."""
    v = np.asarray(v_apex, dtype=float)
    ratio = omega * np.asarray(d, dtype=float) / (2.0 * v)
    return np.asarray(dy2, dtype=float) * (np.sqrt(1.0 + ratio**2) - 1.0)
