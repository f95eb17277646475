"""Physical constants, the pendulum's asymptote slope, and every number psp chooses.

Numbers the paper states are cited; numbers it leaves open are chosen here, once, with a
Cassie-plausible value and the reason.  Nothing else in psp/ hard-codes a physical number.

Units everywhere in psp: metres, seconds, radians (velocities m/s).
"""

from __future__ import annotations

import math

#: Standard gravity [m/s^2].
GRAVITY = 9.81


def asymptote_slope(h_apex: float, gravity: float = GRAVITY) -> float:
    """omega = sqrt(g / h_apex) [1/s], the slope of the phase-space asymptotes of the
    prismatic inverted pendulum (paper, Eq. (1)). ``h_apex`` [m] must be positive."""
    if not h_apex > 0.0:
        raise ValueError(f"h_apex must be positive, got {h_apex!r}")
    return math.sqrt(gravity / h_apex)


# --------------------------------------------------------------------------------------------
# Chosen model parameters (the paper does not give them)
# --------------------------------------------------------------------------------------------

#: CoM apex height above the stance foot h_apex [m].  Not given in the paper; Cassie stands
#: with its pelvis near 0.9-1.0 m and its CoM somewhat lower, so 0.8 m (omega = 3.50 1/s).
H_APEX = 0.8

#: omega for :data:`H_APEX` [1/s] (Eq. (1)).
OMEGA = asymptote_slope(H_APEX)

#: Longest admissible stance-leg length, foot to CoM [m].  Cassie's fully extended leg is
#: roughly 1.0 m from hip to toe; the pendulum's leg is the foot-to-CoM distance.
LEG_LENGTH_MAX = 1.0

#: Smallest lateral distance between the two feet at a step [m], measured across the walking
#: direction of the step.  Cassie's feet must not collide or cross (hip spacing ~0.27 m; the
#: feet may come closer than the hips, but not much closer than a foot's width).
FOOT_SEPARATION_MIN = 0.08

#: Steepest CoM surface h = k (x - x_foot) + h_apex for a step up or down, |k| = |dz| / d.
#: A steeper surface asks the telescopic leg for more vertical speed than Cassie has;
#: 0.5 (a 26.6 degree CoM path) is the chosen limit.
COM_SLOPE_MAX = 0.5

#: Height of one stair level of the action planner's vocabulary (specs/action.ltl: step_height
#: down2..up2 = -2..+2 levels) [m].
STEP_RISE = 0.1

#: How close (metres of remaining sagittal offset) the CoM gets to the stance foot before a
#: stop (v_apex = 0, reached only asymptotically) is declared complete, and how far from the
#: foot a start from standing begins.  1 cm of a 0.8 m pendulum is 0.7 degrees of lean.
STOP_OFFSET = 0.01

#: A start from standing leaves the stance foot along the unstable asymptotes, from a
#: sagittal offset of STOP_OFFSET and a lateral offset (towards the swing foot) of this
#: ratio times it; the ratio sets the lateral sway of the first step.
START_LATERAL_RATIO = 0.5

#: Gait ratios r = omega |Delta y_2| / v_apex the keyframe policy steers towards on steering
#: steps (psp.policy): after a step steering away from the stance foot (which ends each half
#: of a turn) and after one steering towards it.  A start from standing gives 0.49-0.62 and a
#: drift-free 90-degree turn passes through about 1.35 and 0.58; Prop. 2.1 needs
#: tan(22.5 deg) <= r <= 1 / tan(22.5 deg) for the next turn.
GAIT_RATIO = 0.58
GAIT_RATIO_TOWARD = 1.35

#: Relative tolerance (on ln r) within which two gait ratios count as equally good.
GAIT_RATIO_TOL = 0.03

#: Lateral half distance between the feet when the robot stands still [m].
STANCE_HALF_WIDTH = 0.12

# --------------------------------------------------------------------------------------------
# Numbers from the paper
# --------------------------------------------------------------------------------------------

#: Heading change of one steering step (Sec. IV-B): +-22.5 degrees.
DTHETA_STEP = math.radians(22.5)

#: Viable range of the tracking indicator Delta y_1 [m] (Sec. III-A): [-0.3, 0.3].
DY1_MAX = 0.3

#: Viable range of the safety indicator Delta y_2 [m] (Sec. III-A, Cassie's legs): [-0.2, 0.2].
DY2_MAX = 0.2

#: Apex velocity ranges [m/s] (footnote 2).
V_APEX_RANGES: dict[str, tuple[float, float]] = {
    "small": (0.1, 0.3),
    "medium": (0.3, 0.4),
    "large": (0.4, 0.45),
}

#: Granularity of the apex velocity between consecutive keyframes [m/s] (footnote 2): the
#: keyframe velocities are multiples of this step.
V_APEX_STEP = 0.05

#: Step-length ranges [m] (footnote 4).
STEP_LENGTH_RANGES: dict[str, tuple[float, float]] = {
    "small": (0.2, 0.3),
    "medium": (0.3, 0.4),
    "large": (0.4, 0.5),
}

#: Step length of straight, obstacle-free walking on level ground [m] (Def. 3.2, footnote 3).
STRAIGHT_STEP_LENGTH = 0.4

#: Resolution of the step lengths the keyframe policy may pick inside a range [m].
STEP_LENGTH_STEP = 0.05


def velocity_grid() -> tuple[float, ...]:
    """The keyframe apex velocities [m/s]: multiples of :data:`V_APEX_STEP` from the lowest to
    the highest end of :data:`V_APEX_RANGES` (0.10, 0.15, ..., 0.45), rounded to 1e-9."""
    lo = min(r[0] for r in V_APEX_RANGES.values())
    hi = max(r[1] for r in V_APEX_RANGES.values())
    n = int(round((hi - lo) / V_APEX_STEP))
    return tuple(round(lo + i * V_APEX_STEP, 9) for i in range(n + 1))


def step_length_candidates(name: str) -> tuple[float, ...]:
    """The step lengths [m] inside the named range of :data:`STEP_LENGTH_RANGES`, at
    :data:`STEP_LENGTH_STEP` resolution, ends included (small: 0.20, 0.25, 0.30)."""
    lo, hi = STEP_LENGTH_RANGES[name]
    n = int(round((hi - lo) / STEP_LENGTH_STEP))
    return tuple(round(lo + i * STEP_LENGTH_STEP, 9) for i in range(n + 1))
