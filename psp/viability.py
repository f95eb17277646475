"""Viability maps of the keyframe transition map (paper Sec. III-A, Theorem 3.1, Fig. 5).

For a given action (step length d, heading change dtheta, stance foot), sample the current
safety indicator Delta y_2,c and the apex velocity v_apex (v_apex,c = v_apex,n, as in
Fig. 5), compute the transition with psp.transition and keep the samples that satisfy every
check of Theorem 3.1.  As in Fig. 5, Delta y_1,n is a function of (v_apex, Delta y_2,c) for a
given action (psp.transition, step 5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from psp import constants as K
from psp.keyframe import Foot
from psp.transition import Transition, transition

#: Default sampling of Fig. 5: v_apex in [0.1, 0.45] m/s, |Delta y_2,c| in [0, 0.2] m.
V_SAMPLES = np.round(np.linspace(0.10, 0.45, 36), 9)
DY2_SAMPLES = np.round(np.linspace(0.0, K.DY2_MAX, 41), 9)


@dataclass(frozen=True)
class ViabilityMap:
    """Samples of one action's transition map.

    ``v_apex`` (n,) [m/s] and ``dy2_c`` (m,) [m] (signed, the stance foot's sign) are the
    axes; ``dy1_n``, ``dy2_n`` (n, m) [m] the resulting indicators; ``viable`` (n, m) the
    Theorem 3.1 verdicts; ``d`` [m], ``dtheta`` [rad], ``stance`` the action.
    """

    v_apex: NDArray[np.float64]
    dy2_c: NDArray[np.float64]
    dy1_n: NDArray[np.float64]
    dy2_n: NDArray[np.float64]
    viable: NDArray[np.bool_]
    d: float
    dtheta: float
    stance: Foot
    result: Transition

    @property
    def count(self) -> int:
        """Number of viable samples."""
        return int(self.viable.sum())

    @property
    def fraction(self) -> float:
        """Share of the sampled (v_apex, Delta y_2,c) grid that is viable."""
        return self.count / self.viable.size

    def v_range(self) -> tuple[float, float] | None:
        """Smallest and largest viable v_apex [m/s], or None when nothing is viable."""
        rows = np.flatnonzero(self.viable.any(axis=1))
        return None if rows.size == 0 else (float(self.v_apex[rows[0]]), float(self.v_apex[rows[-1]]))

    def dy2_range(self, v_apex: float) -> tuple[float, float] | None:
        """Viable Delta y_2,c range [m] at the sampled velocity nearest ``v_apex`` (the red
        dotted line of Fig. 5), or None."""
        i = int(np.argmin(np.abs(self.v_apex - v_apex)))
        cols = np.flatnonzero(self.viable[i])
        return None if cols.size == 0 else (float(self.dy2_c[cols[0]]), float(self.dy2_c[cols[-1]]))


def viability_map(d: float, dtheta: float, stance: Foot | str = Foot.RIGHT,
                  v_apex: NDArray[np.float64] | None = None,
                  dy2_magnitude: NDArray[np.float64] | None = None) -> ViabilityMap:
    """Sample T(s_c, a) for step length ``d`` [m] and heading change ``dtheta`` [rad] on
    ``stance`` over ``v_apex`` [m/s] x ``dy2_magnitude`` [m] (defaults :data:`V_SAMPLES`,
    :data:`DY2_SAMPLES`).  Returns a :class:`ViabilityMap`."""
    stance = Foot(stance)
    v = V_SAMPLES if v_apex is None else np.asarray(v_apex, dtype=float)
    mag = DY2_SAMPLES if dy2_magnitude is None else np.asarray(dy2_magnitude, dtype=float)
    sgn = stance.lateral_sign
    vv, mm = np.meshgrid(v, mag, indexing="ij")
    dy2 = sgn * mm
    res = transition(vv, dy2, sgn, d, dtheta, vv)
    return ViabilityMap(v_apex=v, dy2_c=sgn * mag, dy1_n=res.dy1_n, dy2_n=res.dy2_n,
                        viable=res.viable, d=float(d), dtheta=float(dtheta), stance=stance, result=res)


def fig5_maps() -> dict[str, tuple[ViabilityMap, ViabilityMap]]:
    """The two panels of Fig. 5 (right steering on the right foot): (a) dtheta = -22.5 deg
    with d = 0.3 m against 0.4 m; (b) d = 0.3 m with dtheta = -22.5 deg against -30 deg (the
    turn a three-step 90-degree turn would need).  The first map of each pair is the
    paper's "blue surface"."""
    r = math.radians
    return {
        "a": (viability_map(0.3, -r(22.5)), viability_map(0.4, -r(22.5))),
        "b": (viability_map(0.3, -r(22.5)), viability_map(0.3, -r(30.0))),
    }
