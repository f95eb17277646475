"""psp's concrete step lengths for a play of the action game, chosen so that the play's stop
lands exactly on the game's arrival point (paper Def. 3.2 and footnote 4: a discrete step length
is a *range*, small/medium/large = [0.2, 0.3] / [0.3, 0.4] / [0.4, 0.5] m, and the keyframe
policy picks the concrete d inside it).

The game (``specs/action.ltl``) moves the CoM's walking line by whole fine cells (0.104 m) per
step; psp's pendulum sways about that line and, in a turn, drifts across it by a few
centimetres that no fine cell can represent.  Where the error comes from, per play (measured
with the projection d = the fine displacement's component along the new heading, the executor
before this module):

* straight moves: 1 cm along (the stop ends ``STOP_OFFSET`` short of its foot) and 10 cm across
  (the CoM comes to rest over a foot beside the line) -- the game now models the second
  (its stop rests one fine cell to the stop foot's side);
* 90-degree turns: the turn's lateral sway rotated into the new heading, 8-18 cm along and
  5-19 cm across, which depends on the play's step count and velocity history.

So each play is realised with the d_i (one per keyframe transition, each inside its range) that
put psp's stop foot -- the foot the CoM comes to rest over, where the next move starts -- on the
game's arrival point: a Newton iteration on the two coordinates of that foot with the
minimum-norm correction of the d_i (finite-difference Jacobian, Broyden updates), started from the
projection; the keyframe policy runs on all variants of an iteration at once (:func:`stop_feet`).
The corrections are small (at most 5.0 cm for the 364 plays of specs/action.ltl, under half a fine
cell of 5.2 cm), so each psp step still advances as the game's step does to within its fine
cell, and the moves join exactly: no error carries over from one move to the next.  The result
is rounded to 1e-6 m, so it is the same on every run.

:func:`realise` reads a play's concrete actions (:meth:`sim.motion.Play.concrete_actions`) and
the arrival point; it returns psp's trajectory, the step lengths and the remaining distance from
the stop foot to the arrival point [m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from psp import constants as K
from psp.keyframe import KeyframeAction
from psp.trajectory import plan

#: Distance [m] from the stop foot to the arrival point at which the iteration stops.
TOLERANCE = 1e-5
#: Newton/Broyden iterations before giving up (the plays of specs/action.ltl need 2-4).
MAX_ITERATIONS = 12
#: Finite-difference step for the Jacobian [m].
FD_STEP = 1e-4
#: Resolution the solved step lengths are rounded to [m].
RESOLUTION = 1e-6


@dataclass(frozen=True)
class Realisation:
    """``traj`` (psp's trajectory from standing at the origin), ``d`` the concrete step length
    [m] of every action, ``d_fine`` the projections of the fine displacements they started from,
    and ``residual`` the distance [m] from the stop foot to the game's arrival point."""

    traj: object
    d: tuple
    d_fine: tuple
    residual: float

    def actions(self, concrete) -> list:
        """``concrete`` (the play's actions, as given to :func:`realise`) with the solved lengths."""
        return _actions(concrete, self.d)


def _actions(template, d) -> list[KeyframeAction]:
    return [KeyframeAction(d=float(dd), dtheta=a.dtheta, dz_foot=a.dz_foot, i_st=a.i_st, c_stop=a.c_stop)
            for a, dd in zip(template, d)]


def rest_foot(traj) -> np.ndarray:
    """(x, y) [m] of the foot the CoM stands over at the end of ``traj`` (the stop's foot; the
    other foot is set beside it afterwards), relative to the start's stance foot."""
    feet = np.asarray(traj.footholds, dtype=float)
    last = feet[-2] if traj.actions and traj.actions[-1].c_stop else feet[-1]
    return last[:2] - feet[0, :2]


def stop_feet(concrete, lengths: np.ndarray, yaw: float, policy=None) -> np.ndarray:
    """The stop foot (x, y) [m] of ``concrete`` (a play's KeyframeActions from standing, the last
    one the stopping step) for each row of ``lengths`` (V, n) of step lengths, relative to the
    start's stance foot, the robot facing ``yaw`` at the start; NaN where psp refuses a step.
    The keyframe policy runs on all V variants at once (its vectorised ``choose``), and the feet
    are chained as :func:`psp.trajectory.plan` chains them, so row by row this is ``plan``'s
    stop foot (``tests/sim_executor/test_motion.py`` compares them)."""
    from psp.policy import KeyframePolicy

    policy = policy or KeyframePolicy(v_target=0.3)
    lengths = np.atleast_2d(np.asarray(lengths, dtype=float))
    rows = lengths.shape[0]
    vc, dy2 = np.zeros(rows), np.zeros(rows)
    ox, oy, th = np.zeros(rows), np.zeros(rows), float(yaw)
    feet = {a: (np.zeros(rows), np.zeros(rows)) for a in ("left", "right")}
    first = concrete[0].i_st
    other = first.other
    off = 2 * K.STANCE_HALF_WIDTH * (1 if other.value == "left" else -1)
    feet[other.value] = (np.full(rows, -math.sin(th) * off), np.full(rows, math.cos(th) * off))
    bad = np.zeros(rows, dtype=bool)
    foot = (np.zeros(rows), np.zeros(rows))
    for k, act in enumerate(concrete):
        sgn = act.i_st.lateral_sign
        v_n, ok, step = policy.choose(vc, dy2, sgn, lengths[:, k], act.dtheta, act.dz_foot, float(act.c_stop))
        bad |= ~ok
        standing = vc <= 0.0
        c, s = math.cos(th), math.sin(th)
        fxc, fyc = np.asarray(step.foot_c[0], dtype=float), np.asarray(step.foot_c[1], dtype=float)
        cur = feet[act.i_st.value]
        ox = np.where(standing, cur[0] - (c * fxc - s * fyc), ox)
        oy = np.where(standing, cur[1] - (s * fxc + c * fyc), oy)
        th += act.dtheta
        c, s = math.cos(th), math.sin(th)
        d, yfn, yan = lengths[:, k], np.asarray(step.foot_n[1], dtype=float), np.asarray(step.y_apex_n, dtype=float)
        foot = (ox + c * d - s * yfn, oy + s * d + c * yfn)
        feet[act.i_st.other.value] = foot
        ox, oy = ox + c * d - s * yan, oy + s * d + c * yan
        vc, dy2 = np.where(ok, v_n, 0.0), np.where(ok, np.asarray(step.dy2_n, dtype=float), 0.0)
    out = np.stack(foot, axis=1)
    out[bad] = np.nan
    return out


def realise(concrete, ranges, target, yaw: float) -> Realisation:
    """Solve the step lengths of ``concrete`` (psp KeyframeActions of a play from standing, d =
    the fine projection, the last action the stopping step), each within its ``ranges`` entry
    (lo, hi) [m], so that the stop foot lands on ``target`` (x, y) [m] relative to the start
    foot, the robot facing ``yaw`` [rad] at the start.  Raises
    :class:`psp.trajectory.InfeasibleStep` when psp refuses the projection itself; a correction
    psp refuses is shortened until it accepts it."""
    target = np.asarray(target, dtype=float)
    d0 = np.array([a.d for a in concrete])
    lo = np.array([r[0] for r in ranges])
    hi = np.array([r[1] for r in ranges])
    n = len(d0)
    x = np.clip(d0, lo, hi)

    def errors(variants):
        return stop_feet(concrete, variants, yaw) - target

    err = errors(x)[0]
    if not np.isfinite(err).all():
        plan(concrete, yaw=yaw)  # psp refuses the projection: raise its InfeasibleStep and reason
    J = None
    for _ in range(MAX_ITERATIONS):
        if not np.isfinite(err).all() or np.hypot(*err) <= TOLERANCE:
            break
        if J is None:  # finite differences, all columns in one vectorised pass
            h = np.where(x + FD_STEP <= hi, FD_STEP, -FD_STEP)
            e = errors(x[None, :] + np.diag(h))
            J = np.where(np.isfinite(e), (e - err[None, :]), 0.0).T / h[None, :]
        g = J.T @ err
        free = ((x > lo + 1e-12) | (g < 0)) & ((x < hi - 1e-12) | (g > 0))
        if not free.any():
            break
        step = np.zeros(n)
        step[free] = -np.linalg.lstsq(J[:, free], err, rcond=None)[0]
        scales = 0.5 ** np.arange(10)
        trials = np.clip(x[None, :] + scales[:, None] * step[None, :], lo, hi)
        te = errors(trials)
        norms = np.where(np.isfinite(te).all(axis=1), np.hypot(te[:, 0], te[:, 1]), np.inf)
        better = np.flatnonzero(norms < np.hypot(*err))
        if not better.size:
            break
        xn, en = trials[better[0]], te[better[0]]
        dx = xn - x  # Broyden's rank-one update of the Jacobian
        J = J + np.outer(en - err - J @ dx, dx) / float(dx @ dx)
        x, err = xn, en
    x = np.clip(np.round(x / RESOLUTION) * RESOLUTION, lo, hi)
    traj = plan(_actions(concrete, x), yaw=yaw)
    residual = float(np.hypot(*(rest_foot(traj) - target)))
    return Realisation(traj, tuple(float(v) for v in x), tuple(float(v) for v in d0), residual)


def step_ranges(actions) -> list[tuple[float, float]]:
    """The concrete range [m] of each discrete action's step length (footnote 4), cut to the
    lengths psp can walk with the action's step height: its CoM surface is at most
    COM_SLOPE_MAX steep (psp.transition's ``slope`` check), so a step of height dz is at least
    |dz| / COM_SLOPE_MAX long (a 0.2 m riser: 0.4 m, a medium step only at its top end)."""
    out = []
    for a in actions:
        lo, hi = K.STEP_LENGTH_RANGES[a.step_length.value]
        lo = max(lo, abs(a.step_height.metres) / K.COM_SLOPE_MAX)
        if lo > hi + 1e-12:
            raise ValueError(f"a {a.step_length.value} step of {a.step_height.metres:+.1f} m is steeper than "
                             f"psp's CoM slope limit {K.COM_SLOPE_MAX}")
        out.append((min(lo, hi), hi))
    return out


def rotate(v, yaw: float) -> tuple[float, float]:
    """``v`` (x, y) rotated by ``yaw`` [rad] counter-clockwise."""
    c, s = math.cos(yaw), math.sin(yaw)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1])
