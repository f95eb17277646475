"""The viability-kernel-guided keyframe policy s_n = P(s_c, a) (paper Def. 3.2, Sec. III-B).

The transition map T of Def. 3.1 is non-deterministic (many next apex velocities are
viable); the policy picks one, deterministically, and only among transitions that pass every
check of Theorem 3.1 (psp.transition).  When no candidate passes it returns None and says why.

Rules (Def. 3.2 with footnotes 2-4):

* Next apex velocities are multiples of 0.05 m/s in [0.1, 0.45] m/s (footnote 2).
* Straight walking keeps the apex velocity continuous: the preferred v_n is the current one,
  or one 0.05 m/s increment towards the policy's ``v_target`` when it has one.
* Steering (dtheta != 0) needs a **small** v_n (in [0.1, 0.3] m/s).  Among the viable ones
  the policy first regulates the lateral gait: it prefers the v_n whose gait ratio
  r_n = omega |Delta y_2,n| / v_n is nearest GAIT_RATIO (0.58) after a step steering away from
  the stance foot and GAIT_RATIO_TOWARD (1.35) after one steering towards it (within 3 %),
  then the small value nearest the straight-walking preference.  In straight walking r is
  nearly invariant (r_n = r_c x_switch / (d - x_switch)), so turns are where it can be
  steered; without this, r drifts up by ~12 % per 90-degree turn until a turn fails Prop. 2.1
  (psp.emit relies on the regulation for its reachable set to close).
* A stop (c_stop) has v_n = 0; from standing, a stop keeps standing, and a start needs
  dtheta = 0 and begins at the lowest velocity (0.1 m/s), or at the policy's ``v_start``.

``v_start`` (opt-in, None by default) is a departure from the paper: its footnote 2 gives the
apex velocities a 0.05 m/s granularity between consecutive keyframes, which this policy reads
as a start at the lowest velocity and one increment per step.  At a short step length that
start is slow: 0.2 m steps towards 0.4 m/s take 1.14, 0.91, 0.76, ... s from 0.1 m/s, and the
walk reaches its 0.45 s period only after eight steps.  With ``v_start`` the first apex after
standing is that grid velocity instead (every transition still passes Theorem 3.1's checks; a
start the checks reject falls back to the nearest viable velocity, as any preference does);
sim.physics.scenarios uses it for physics plans at Cassie's pace only (docs/sim-mujoco.md,
Physics, session 13).
* A discrete action (the vocabulary of specs/action.ltl) names a step-length range; the policy tries the lengths
  of that range (multiples of 0.1 m for straight walking, footnote 3; 0.05 m when steering)
  nearest the nominal one first: 0.4 m for straight walking (Def. 3.2), the middle of the
  range when steering.  The step-length rules of Def. 3.2 (large d when steering away from
  the stance foot, small d when steering towards it) are not imposed: they follow from the
  viability checks, and psp.emit derives them for the action planner.

Ties are broken towards the smaller velocity and the shorter step, so the choice is unique.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from psp import constants as K
from psp.keyframe import ApexState, DiscreteAction, Foot, KeyframeAction
from psp.transition import CHECKS, Transition, transition

_V_GRID = np.asarray(K.velocity_grid())
#: candidate next velocities: the grid, then 0 (stop)
_CANDIDATES = np.concatenate([_V_GRID, [0.0]])
_SMALL_HI = K.V_APEX_RANGES["small"][1]
_LENGTH_NAMES = ("small", "medium", "large")


@dataclass(frozen=True)
class Decision:
    """The policy's answer for one (state, action).

    ``next_state`` is None when no viable transition exists; then ``reason`` names the checks
    that reject the preferred candidate.  ``action`` is the concrete action executed (its
    ``d`` chosen inside the commanded range for discrete actions); ``v_n`` [m/s]."""

    next_state: ApexState | None
    action: KeyframeAction
    v_n: float
    reason: str = ""

    @property
    def ok(self) -> bool:
        return self.next_state is not None


def _preferences(v_c: NDArray, steering: NDArray, stop: NDArray, v_target: float | None,
                 v_start: float | None = None) -> NDArray:
    """Rank (lower is better, inf = not allowed) of each candidate velocity, shape (N, C);
    ``v_start``: the preferred first apex velocity after standing (None: the lowest)."""
    v_c = v_c[:, None]
    cand = _CANDIDATES[None, :]
    step = K.V_APEX_STEP
    if v_target is None:
        goal = np.where(v_c > 0.0, v_c, _V_GRID[0])
    else:
        goal = np.clip(v_target, v_c - step, v_c + step)
    if v_start is not None:
        goal = np.where(v_c > 0.0, goal, v_start)
    goal = np.where(steering[:, None], np.minimum(goal, _SMALL_HI), goal)
    rank = np.abs(cand - goal) + 1e-6 * cand  # ties towards the smaller velocity
    allowed = np.where(stop[:, None], cand == 0.0, cand > 0.0)
    allowed &= ~(steering[:, None] & (cand > _SMALL_HI + 1e-9))
    return np.where(allowed, rank, np.inf)


class KeyframePolicy:
    """Deterministic keyframe policy P(s_c, a) of Definition 3.2.

    ``v_target`` [m/s] (optional): the cruising apex velocity straight walking moves towards
    by one 0.05 m/s increment per step; without it straight walking keeps its velocity.
    ``v_start`` [m/s] (optional, a grid velocity): the preferred first apex velocity of a start
    from standing, instead of the lowest (a departure from the paper's footnote 2, module
    docstring).
    ``omega`` [1/s], ``h_apex`` [m]: the pendulum (defaults in psp.constants).
    """

    def __init__(self, v_target: float | None = None, omega: float = K.OMEGA, h_apex: float = K.H_APEX,
                 v_start: float | None = None):
        if v_target is not None and not (_V_GRID[0] <= v_target <= _V_GRID[-1]):
            raise ValueError(f"v_target must lie in [{_V_GRID[0]}, {_V_GRID[-1]}] m/s, got {v_target!r}")
        if v_start is not None and not np.any(np.abs(_V_GRID - v_start) < 1e-9):
            raise ValueError(f"v_start must be one of the grid velocities {', '.join(f'{v:g}' for v in _V_GRID)} m/s, "
                             f"got {v_start!r}")
        self.v_target = v_target
        self.v_start = v_start
        self.omega = omega
        self.h_apex = h_apex

    # -- vectorised core ------------------------------------------------------------------

    def choose(self, v_c: ArrayLike, dy2_c: ArrayLike, stance_sign: ArrayLike,
               d: ArrayLike, dtheta: ArrayLike, dz_foot: ArrayLike, c_stop: ArrayLike
               ) -> tuple[NDArray[np.float64], NDArray[np.bool_], Transition]:
        """Vectorised decision for N (state, concrete action) pairs (1-D arrays that
        broadcast to N).  Returns ``(v_n, ok, step)``: the chosen next apex velocity [m/s]
        (NaN where nothing is viable), the mask of pairs with a viable transition, and the
        :class:`Transition` of the chosen candidates (shape (N,); its fields for rows
        without a viable choice describe the preferred, rejected candidate).
        Standing + stop ("keep standing") rows are reported ok with v_n = 0 and a zero-length
        step; callers treat them as "no motion"."""
        vc, dy2, sgn, dd, dth, dz, stop = np.broadcast_arrays(
            *(np.atleast_1d(np.asarray(a, dtype=float)) for a in (v_c, dy2_c, stance_sign, d, dtheta, dz_foot, c_stop)))
        score, rank = self._scores(vc, dy2, sgn, dd, dth, dz, stop)
        return self._pick(score, rank, vc, dy2, sgn, dd, dth, dz, stop)

    def _scores(self, vc, dy2, sgn, dd, dth, dz, stop) -> tuple[NDArray, NDArray]:
        """Preference rank of every candidate velocity (N, C) and the same with inf where the
        transition is not viable."""
        stop = stop.astype(bool)
        steering = np.abs(dth) > 1e-12
        rank = _preferences(vc, steering, stop, self.v_target, self.v_start)
        col = lambda a: a[:, None]  # noqa: E731
        res = transition(col(vc), col(dy2), col(sgn), col(dd), col(dth), _CANDIDATES[None, :],
                         col(dz), self.omega, self.h_apex)
        # lateral regulation on steering steps (module docstring): gait-ratio error first, in
        # steps of GAIT_RATIO_TOL, then the usual speed preference
        s = (dy2 * np.sin(dth))[:, None]
        target = np.where(s > 0.0, K.GAIT_RATIO, K.GAIT_RATIO_TOWARD)
        with np.errstate(divide="ignore", invalid="ignore"):
            err = np.abs(np.log(self.omega * np.abs(res.dy2_n) / (target * _CANDIDATES[None, :])))
        err = np.floor(np.where(np.isfinite(err), err, 1e3) / K.GAIT_RATIO_TOL)
        rank = np.where((s != 0.0) & np.isfinite(rank), err + rank, rank)
        return np.where(res.viable, rank, np.inf), rank

    def _pick(self, score, rank, vc, dy2, sgn, dd, dth, dz, stop):
        best = np.argmin(score, axis=1)
        rows = np.arange(vc.shape[0])
        ok = np.isfinite(score[rows, best])
        pick = np.where(ok, best, np.argmin(rank, axis=1))
        v_n = _CANDIDATES[pick]
        chosen = transition(vc, dy2, sgn, dd, dth, v_n, dz, self.omega, self.h_apex)
        ok = ok | ((vc <= 0.0) & (stop > 0.0))  # keep standing
        return np.where(ok, v_n, np.nan), ok, chosen

    # -- one decision ---------------------------------------------------------------------

    def decide(self, state: ApexState, action: KeyframeAction) -> Decision:
        """P(s_c, a) for one concrete action, with the reason when nothing is viable."""
        if state.standing and action.c_stop:
            return Decision(state, action, 0.0)
        v_n, ok, step = self.choose(state.v_apex, state.dy2, action.i_st.lateral_sign,
                                    action.d, action.dtheta, action.dz_foot, action.c_stop)
        if not ok[0]:
            failed = step.failed(0) or ("no allowed next velocity",)
            return Decision(None, action, math.nan,
                            "no viable transition: the preferred candidate fails " + ", ".join(failed))
        nxt = ApexState(v_apex=float(v_n[0]), z_apex=state.z_apex + action.dz_foot,
                        dy1=float(step.dy1_n[0]), dy2=float(step.dy2_n[0]))
        return Decision(nxt, action, float(v_n[0]))

    def next_state(self, state: ApexState, action: KeyframeAction) -> ApexState | None:
        """The keyframe policy (docs/psp.md, *Keyframe policy*): the next apex state, or None when no viable transition exists."""
        return self.decide(state, action).next_state

    def choose_discrete(self, v_c: ArrayLike, dy2_c: ArrayLike, stance_sign: ArrayLike,
                        dtheta: ArrayLike, length_index: ArrayLike, dz_foot: ArrayLike, c_stop: ArrayLike
                        ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_], Transition]:
        """Vectorised decision for N (state, discrete action) pairs: like :meth:`choose` but
        the step length is a range, ``length_index`` 0/1/2 = small/medium/large, and the
        policy tries that range's lengths (:func:`step_lengths`) best first.
        Returns ``(d, v_n, ok, step)`` with ``d`` [m] the chosen length (the nominal one where
        nothing is viable)."""
        arrs = np.broadcast_arrays(*(np.atleast_1d(np.asarray(a, dtype=float))
                                     for a in (v_c, dy2_c, stance_sign, dtheta, length_index, dz_foot, c_stop)))
        vc, dy2, sgn, dth, li, dz, stop = arrs
        n = vc.shape[0]
        steering = np.abs(dth) > 1e-12
        # candidate lengths per row, best first, padded with NaN: shape (n, L)
        width = 3
        table = {}
        for i, name in enumerate(_LENGTH_NAMES):
            for steer in (False, True):
                row = list(step_lengths(name, steer))
                table[(i, steer)] = row + [math.nan] * (width - len(row))
        cand = np.empty((n, width))
        for (i, steer), row in table.items():
            cand[(li == i) & (steering == steer)] = row
        rep = lambda a: np.repeat(a, width)  # noqa: E731
        flat_d = cand.reshape(-1)
        valid = np.isfinite(flat_d)
        score, rank = self._scores(rep(vc), rep(dy2), rep(sgn), np.where(valid, flat_d, 0.3),
                                   rep(dth), rep(dz), rep(stop))
        score = np.where(valid[:, None], score, np.inf)
        keep = rep((vc <= 0.0) & (stop > 0.0))
        ok = (np.isfinite(score).any(axis=1) | keep).reshape(n, width) & valid.reshape(n, width)
        first = np.where(ok.any(axis=1), np.argmax(ok, axis=1), 0)
        rows = np.arange(n)
        sel = rows * width + first
        d = cand[rows, first]
        v_n, ok, step = self._pick(score[sel], rank[sel], vc, dy2, sgn, d, dth, dz, stop)
        return d, v_n, ok, step

    def decide_discrete(self, state: ApexState, action: DiscreteAction) -> Decision:
        """P(s_c, a) for an action of the action planner (specs/action.ltl's vocabulary): tries the step
        lengths of the commanded range in the order of the module docstring and returns the
        first viable decision (or the rejection of the nominal length)."""
        dtheta = action.heading_change.radians
        d, v_n, ok, _ = self.choose_discrete(state.v_apex, state.dy2, action.i_st.lateral_sign,
                                             dtheta, _LENGTH_NAMES.index(action.step_length.value),
                                             action.step_height.metres, action.c_stop)
        concrete = KeyframeAction(d=float(d[0]), dtheta=dtheta, dz_foot=action.step_height.metres,
                                  i_st=action.i_st, c_stop=action.c_stop)
        return self.decide(state, concrete)


def step_lengths(range_name: str, steering: bool) -> tuple[float, ...]:
    """Step lengths [m] the policy tries for a step-length range, best first (module
    docstring): multiples of 0.1 m nearest 0.4 m for straight walking, multiples of 0.05 m
    nearest the middle of the range when steering; ties towards the shorter step."""
    lo, hi = K.STEP_LENGTH_RANGES[range_name]
    cands = K.step_length_candidates(range_name)
    if steering:
        nominal = 0.5 * (lo + hi)
    else:
        cands = tuple(c for c in cands if abs(round(c / 0.1) * 0.1 - c) < 1e-9)
        nominal = K.STRAIGHT_STEP_LENGTH
    return tuple(sorted(cands, key=lambda c: (round(abs(c - nominal), 9), c)))


def steady_state(v_apex: float, stance: Foot | str, dy2_magnitude: float = 0.05, z_apex: float = K.H_APEX,
                 d: float = K.STRAIGHT_STEP_LENGTH) -> ApexState:
    """The apex state of periodic straight walking at ``v_apex`` [m/s] on ``stance`` with
    |Delta y_2| = ``dy2_magnitude`` [m] (default 5 cm, a Cassie-like stance width) and step
    length ``d`` [m]."""
    from psp.transition import steady_indicators

    sgn = Foot(stance).lateral_sign
    dy2 = sgn * dy2_magnitude
    return ApexState(v_apex=v_apex, z_apex=z_apex, dy1=float(steady_indicators(v_apex, dy2, d)), dy2=dy2)


def standing_state(z_apex: float = K.H_APEX) -> ApexState:
    """The stopped state: CoM at rest over the stance foot (v_apex = 0, indicators 0)."""
    return ApexState(v_apex=0.0, z_apex=z_apex, dy1=0.0, dy2=0.0)


__all__ = ["CHECKS", "Decision", "KeyframePolicy", "standing_state", "steady_state", "step_lengths"]
