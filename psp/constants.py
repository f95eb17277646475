"""Physical constants and the pendulum's asymptote slope."""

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
