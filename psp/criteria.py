"""Step switching and the balancing safety criteria (paper Sec. II-B).

* :func:`switch_position` — Eq. (4): where the phase curves of two consecutive stance feet
  meet; :func:`switch_bounds` — Eq. (6), the range of v_n^2 - v_c^2 that keeps the switch
  between the two apexes (Eq. (5)).
* :func:`proposition_2_1` — Eq. (2), steering: bounds on v_apex,c from Delta y_2,c, omega
  and Delta theta.
* :func:`proposition_2_2` — Eq. (3), straight walking: |v_n^2 - v_c^2| <= omega^2 d^2.
* :func:`corollary_1`, :func:`corollary_2` — Eqs. (7)-(8), steering with d_+ and d_-.

Each criterion returns ``(safe, margin)``: ``safe`` is a boolean array and ``margin`` the
signed distance to the nearest violated/active bound (positive inside, negative outside) in
the unit of the bounded quantity, stated per function.  Inputs broadcast as numpy arrays.

Geometry of a steering step (derivation of Corollaries 1-2, used by psp.transition): in the
new local frame, rotated by Delta theta, the current apex state (CoM at the origin, its
foot at (0, -dy2) in the old frame, velocity (v, 0)) has the CoM at sagittal offset s = dy2 sin(dtheta) from its foot, sagittal velocity v cos(dtheta),
lateral offset dy2 cos(dtheta) and lateral velocity -v sin(dtheta).  Eq. (6) with
x_apex,c = 0, x_foot,c = -s and x_apex,n = x_foot,n = d gives
-omega^2 d^2 <= v_n^2 - (v_c cos dtheta)^2 <= omega^2 (d^2 + 2 s d).  When s > 0 (the CoM is
already ahead of its foot: steering away from the stance foot) this is Corollary 1 with
d_+^2 = d^2 + 2 |dy2 sin dtheta| d; when s < 0 (steering towards the stance foot) it is
Corollary 2 with d_-^2 = d^2 - 2 |dy2 sin dtheta| d.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def _f(a: ArrayLike) -> Array:
    return np.asarray(a, dtype=float)


def switch_position(x_apex_c: ArrayLike, x_foot_c: ArrayLike, v_c: ArrayLike,
                    x_apex_n: ArrayLike, x_foot_n: ArrayLike, v_n: ArrayLike, omega: float) -> Array:
    """Eq. (4): the sagittal position [m] where the phase curve of the current foot through
    ``(x_apex_c, v_c)`` meets the curve of the next foot through ``(x_apex_n, v_n)``.
    ``x_apex_c, v_c`` may be any state of the current curve (not only its apex)."""
    xac, xfc, vc, xan, xfn, vn = (_f(a) for a in (x_apex_c, x_foot_c, v_c, x_apex_n, x_foot_n, v_n))
    c = (xac - xfc) ** 2 - (xan - xfn) ** 2 + (vn**2 - vc**2) / omega**2
    return 0.5 * (c / (xfn - xfc) + (xfc + xfn))


def switch_bounds(x_apex_c: ArrayLike, x_foot_c: ArrayLike, x_apex_n: ArrayLike,
                  x_foot_n: ArrayLike, omega: float) -> tuple[Array, Array]:
    """Eq. (6): the bounds ``(lo, hi)`` [m^2/s^2] on v_n^2 - v_c^2 for which the switch
    position of Eq. (4) lies in [x_apex,c, x_apex,n] (Eq. (5)); needs x_foot,n > x_foot,c."""
    xac, xfc, xan, xfn = (_f(a) for a in (x_apex_c, x_foot_c, x_apex_n, x_foot_n))
    lo = omega**2 * (xan - xac) * (xac + xan - 2.0 * xfn)
    hi = omega**2 * (xan - xac) * (xac + xan - 2.0 * xfc)
    return lo, hi


def _interval(value: Array, lo: Array, hi: Array) -> tuple[NDArray[np.bool_], Array]:
    margin = np.minimum(value - lo, hi - value)
    return margin >= 0.0, margin


def proposition_2_2(v_c: ArrayLike, v_n: ArrayLike, d: ArrayLike, omega: float
                    ) -> tuple[NDArray[np.bool_], Array]:
    """Proposition 2.2, Eq. (3): straight walking from apex velocity ``v_c`` to ``v_n``
    [m/s] over step length ``d`` [m] (apexes over the feet) is safe iff
    -omega^2 d^2 <= v_n^2 - v_c^2 <= omega^2 d^2.  Margin in m^2/s^2."""
    vc, vn, d = _f(v_c), _f(v_n), _f(d)
    bound = omega**2 * d**2
    return _interval(vn**2 - vc**2, -bound, bound)


def proposition_2_1(v_c: ArrayLike, dy2_c: ArrayLike, dtheta: ArrayLike, omega: float
                    ) -> tuple[NDArray[np.bool_], Array]:
    """Proposition 2.1, Eq. (2): for a heading change ``dtheta`` [rad] the current apex
    velocity ``v_c`` [m/s] must satisfy |dy2| omega tan|dtheta| <= v_c <= |dy2| omega / tan|dtheta|
    (``dy2_c`` [m] the safety indicator).  The lower bound keeps the sagittal CoM able to climb
    over its foot in the new frame (binding when steering towards the stance foot); the upper
    bound keeps the lateral CoM velocity able to reach zero before the foot (binding when
    steering away from it).  The paper states both for every steering step, so do we.
    Without a heading change the criterion is vacuous.  Margin in m/s."""
    vc, dy2, dth = _f(v_c), np.abs(_f(dy2_c)), np.abs(_f(dtheta))
    tan = np.tan(dth)
    lo = dy2 * omega * tan
    with np.errstate(divide="ignore"):
        hi = np.where(tan > 0.0, dy2 * omega / np.where(tan > 0.0, tan, 1.0), np.inf)
    return _interval(vc, lo, hi)


def _steering(v_c, v_n, d, dtheta, dy2_c, omega, sign):
    vc, vn, d, dth, dy2 = (_f(a) for a in (v_c, v_n, d, dtheta, dy2_c))
    d_eff2 = d**2 + sign * 2.0 * np.abs(dy2 * np.sin(dth)) * d
    return _interval(vn**2 - (vc * np.cos(dth)) ** 2, -omega**2 * d**2, omega**2 * d_eff2)


def corollary_1(v_c: ArrayLike, v_n: ArrayLike, d: ArrayLike, dtheta: ArrayLike, dy2_c: ArrayLike,
                omega: float) -> tuple[NDArray[np.bool_], Array]:
    """Corollary 1, Eq. (7): -omega^2 d^2 <= v_n^2 - (v_c cos dtheta)^2 <= omega^2 d_+^2 with
    d_+^2 = d^2 + 2 |dy2_c sin dtheta| d (steering away from the stance foot, where the CoM
    starts ahead of its foot in the new frame).  Margin in m^2/s^2."""
    return _steering(v_c, v_n, d, dtheta, dy2_c, omega, +1.0)


def corollary_2(v_c: ArrayLike, v_n: ArrayLike, d: ArrayLike, dtheta: ArrayLike, dy2_c: ArrayLike,
                omega: float) -> tuple[NDArray[np.bool_], Array]:
    """Corollary 2, Eq. (8): as :func:`corollary_1` with d_-^2 = d^2 - 2 |dy2_c sin dtheta| d
    (steering towards the stance foot, CoM behind its foot in the new frame).  Margin m^2/s^2."""
    return _steering(v_c, v_n, d, dtheta, dy2_c, omega, -1.0)


def steering_velocity_criterion(v_c: ArrayLike, v_n: ArrayLike, d: ArrayLike, dtheta: ArrayLike,
                                dy2_c: ArrayLike, omega: float) -> tuple[NDArray[np.bool_], Array]:
    """The apex-velocity criterion of any step: Corollary 1 where dy2_c sin(dtheta) > 0
    (steering away from the stance foot), Corollary 2 where it is < 0 (towards it) and
    Proposition 2.2 without a heading change (both corollaries reduce to it).  Margin m^2/s^2."""
    s = _f(dy2_c) * np.sin(_f(dtheta))
    ok1, m1 = corollary_1(v_c, v_n, d, dtheta, dy2_c, omega)
    ok2, m2 = corollary_2(v_c, v_n, d, dtheta, dy2_c, omega)
    return np.where(s > 0.0, ok1, ok2), np.where(s > 0.0, m1, m2)
