"""Keyframe states, actions and apex states (paper Definition 2.1) and the discrete action
vocabulary of the action planner (Sec. IV-B; the variables of specs/action.ltl).

Conventions (used in all of psp):

* Each step has a local frame: origin at the CoM apex of the step's keyframe, x along the
  walking heading, y to the left, z up.  Angles are counter-clockwise positive (radians).
* ``Delta y_2 := y_apex - y_foot`` (Sec. II-A) is negative on the left foot (the CoM apex lies
  to the right of, i.e. inside, the left stance foot) and positive on the right foot.
* ``Delta y_1`` is the lateral distance from the CoM apex to the waypoint line,
  ``Delta y_1 := y_w - y_apex``, signed so that it matches the sign of ``Delta y_2`` in
  regular walking (Theorem 3.1 (iii)): on the left foot the apex lies left of the path
  centre but right of the foot, so both y_w - y_apex and y_apex - y_foot are negative.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from psp.constants import DTHETA_STEP, STEP_RISE


class Foot(str, Enum):
    """The stance foot index i_st (Definition 2.1)."""

    LEFT = "left"
    RIGHT = "right"

    @property
    def other(self) -> "Foot":
        """The swing foot, i.e. the stance foot of the next step."""
        return Foot.RIGHT if self is Foot.LEFT else Foot.LEFT

    @property
    def lateral_sign(self) -> int:
        """Sign of Delta y_1 and Delta y_2 while this foot is in stance: -1 left, +1 right."""
        return -1 if self is Foot.LEFT else 1


@dataclass(frozen=True)
class KeyframeAction:
    """a = (d, dtheta, dz_foot, i_st, c_stop) (Definition 2.1).

    ``d`` [m]: distance from this apex to the next along the new heading (footnote 1);
    ``dtheta`` [rad]: heading change to the next apex (counter-clockwise positive);
    ``dz_foot`` [m]: z_foot,n - z_foot,c; ``i_st``: stance foot of the current step;
    ``c_stop``: stop at the next keyframe (its apex velocity is 0).
    """

    d: float
    dtheta: float = 0.0
    dz_foot: float = 0.0
    i_st: Foot = Foot.LEFT
    c_stop: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "i_st", Foot(self.i_st))
        for name in ("d", "dtheta", "dz_foot"):
            value = float(getattr(self, name))
            if not math.isfinite(value):
                raise ValueError(f"KeyframeAction.{name} must be finite, got {value!r}")
            object.__setattr__(self, name, value)
        if not self.d > 0.0:
            raise ValueError(f"KeyframeAction.d must be positive, got {self.d!r}")
        if abs(self.dtheta) >= math.pi / 2:
            raise ValueError(f"KeyframeAction.dtheta must be within (-90, 90) degrees, got {self.dtheta!r}")
        object.__setattr__(self, "c_stop", bool(self.c_stop))


@dataclass(frozen=True)
class ApexState:
    """s = (v_apex, z_apex) (Definition 2.1) with the lateral indicators of Sec. III-A.

    ``v_apex`` [m/s]: sagittal CoM velocity at the apex (0 when standing still);
    ``z_apex`` [m]: absolute CoM apex height; ``dy1`` [m]: tracking indicator Delta y_1;
    ``dy2`` [m]: safety indicator Delta y_2 (both in the step's local frame, signs as in
    the module docstring; both 0 when standing still over the stance foot).
    """

    v_apex: float
    z_apex: float
    dy1: float
    dy2: float

    def __post_init__(self) -> None:
        for name in ("v_apex", "z_apex", "dy1", "dy2"):
            value = float(getattr(self, name))
            if not math.isfinite(value):
                raise ValueError(f"ApexState.{name} must be finite, got {value!r}")
            object.__setattr__(self, name, value)
        if self.v_apex < 0.0:
            raise ValueError(f"ApexState.v_apex must be >= 0, got {self.v_apex!r}")

    @property
    def standing(self) -> bool:
        """True for the stopped state (v_apex = 0)."""
        return self.v_apex == 0.0


@dataclass(frozen=True)
class KeyframeState:
    """k = (d, dtheta, dz_foot, i_st, c_stop, v_apex, z_apex) (Definition 2.1): the action
    that leads to a keyframe together with the apex state reached there."""

    d: float
    dtheta: float
    dz_foot: float
    i_st: Foot
    c_stop: bool
    v_apex: float
    z_apex: float

    @classmethod
    def from_parts(cls, action: KeyframeAction, state: ApexState) -> "KeyframeState":
        """Join an action and the apex state it leads to."""
        return cls(action.d, action.dtheta, action.dz_foot, action.i_st, action.c_stop,
                   state.v_apex, state.z_apex)

    @property
    def action(self) -> KeyframeAction:
        """The action part a of k."""
        return KeyframeAction(self.d, self.dtheta, self.dz_foot, self.i_st, self.c_stop)


# --------------------------------------------------------------------------------------------
# The discrete vocabulary of the action planner (the variables of specs/action.ltl; paper Sec. IV-B)
# --------------------------------------------------------------------------------------------


class HeadingChange(str, Enum):
    """Delta theta in {left, none, right} = {+22.5, 0, -22.5} degrees (specs/action.ltl's order)."""

    LEFT = "left"
    NONE = "none"
    RIGHT = "right"

    @property
    def radians(self) -> float:
        return {"left": DTHETA_STEP, "none": 0.0, "right": -DTHETA_STEP}[self.value]

    @property
    def heading_steps(self) -> int:
        """Change of the heading index of specs/action.ltl (1 index = 22.5 degrees)."""
        return {"left": 1, "none": 0, "right": -1}[self.value]


class StepLength(str, Enum):
    """d in {small, medium, large} (footnote 4; ranges in psp.constants)."""

    SMALL = "small"
    MEDIUM = "medium"
    LARGE = "large"


class StepHeight(str, Enum):
    """Delta z_foot in {down2, down1, flat, up1, up2} (specs/action.ltl's order), in stair levels of
    :data:`psp.constants.STEP_RISE`."""

    DOWN2 = "down2"
    DOWN1 = "down1"
    FLAT = "flat"
    UP1 = "up1"
    UP2 = "up2"

    @property
    def levels(self) -> int:
        return {"down2": -2, "down1": -1, "flat": 0, "up1": 1, "up2": 2}[self.value]

    @property
    def metres(self) -> float:
        return self.levels * STEP_RISE


@dataclass(frozen=True)
class DiscreteAction:
    """One action of the action planner (specs/action.ltl): stance foot, heading change, step length,
    step height and stop."""

    i_st: Foot
    heading_change: HeadingChange = HeadingChange.NONE
    step_length: StepLength = StepLength.LARGE
    step_height: StepHeight = StepHeight.FLAT
    c_stop: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "i_st", Foot(self.i_st))
        object.__setattr__(self, "heading_change", HeadingChange(self.heading_change))
        object.__setattr__(self, "step_length", StepLength(self.step_length))
        object.__setattr__(self, "step_height", StepHeight(self.step_height))
        object.__setattr__(self, "c_stop", bool(self.c_stop))
