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
* 90-degree turns: the turn's lateral sway rotated into the new heading, 6-18 cm along and
  5-19 cm across, which depends on the play's step count and velocity history.

So each play is realised with the d_i (one per keyframe transition, each inside its range) that
put psp's stop foot -- the foot the CoM comes to rest over, where the next move starts -- on the
game's arrival point: a Newton iteration on the two coordinates of that foot with the
minimum-norm correction of the d_i (finite-difference Jacobian, Broyden updates), started from the
projection.  The corrections are small (at most 2.7 cm for every play of specs/action.ltl, under
half a fine cell), so each psp step still advances as the game's step does to within its fine
cell, and the moves join exactly: no error carries over from one move to the next.  The result
is rounded to 1e-6 m, so it is the same on every run.

Reads a :class:`sim.motion.Play`; returns psp's :class:`psp.trajectory.Trajectory` and the
remaining distance from the stop foot to the arrival point [m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from psp import constants as K
from psp.keyframe import KeyframeAction
from psp.trajectory import InfeasibleStep, plan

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
    [m] of every action (None: left alone), ``d_fine`` the projections of the fine displacements
    they started from, and ``residual`` the distance [m] from the stop foot to the game's arrival
    point."""

    traj: object
    d: tuple
    d_fine: tuple
    residual: float

    def actions(self, concrete) -> list:
        """``concrete`` (the play's actions, as given to :func:`realise`) with the solved lengths."""
        return _actions(concrete, self.d)


def _actions(template, d) -> list[KeyframeAction]:
    return [a if dd is None else KeyframeAction(d=float(dd), dtheta=a.dtheta, dz_foot=a.dz_foot, i_st=a.i_st,
                                                  c_stop=a.c_stop)
            for a, dd in zip(template, d)]


def rest_foot(traj) -> np.ndarray:
    """(x, y) [m] of the foot the CoM stands over at the end of ``traj`` (the stop's foot; the
    other foot is set beside it afterwards), relative to the start's stance foot."""
    feet = np.asarray(traj.footholds, dtype=float)
    last = feet[-2] if traj.actions and traj.actions[-1].c_stop else feet[-1]
    return last[:2] - feet[0, :2]


def realise(concrete, ranges, target, yaw: float) -> Realisation:
    """Solve the step lengths of ``concrete`` (psp KeyframeActions of a play, d = the fine
    projection; entries that are not KeyframeActions -- keep standing -- are left alone),
    each within its ``ranges`` entry (lo, hi) [m] (None for those left alone), so that the stop
    foot lands on ``target`` (x, y) [m] relative to the start foot, the robot facing ``yaw``
    [rad] at the start.  Raises :class:`psp.trajectory.InfeasibleStep` when psp refuses the
    projection itself; a correction psp refuses is shortened until it accepts it."""
    target = np.asarray(target, dtype=float)
    movable = [i for i, a in enumerate(concrete) if isinstance(a, KeyframeAction) and ranges[i] is not None]
    d0 = np.array([concrete[i].d for i in movable])
    lo = np.array([ranges[i][0] for i in movable])
    hi = np.array([ranges[i][1] for i in movable])

    def run(x):
        full = [None] * len(concrete)
        for i, v in zip(movable, x):
            full[i] = v
        traj = plan(_actions(concrete, full), yaw=yaw)
        return traj, rest_foot(traj) - target

    x = np.clip(d0, lo, hi)
    traj, err = run(x)
    best = (float(np.hypot(*err)), x, traj)
    J = None
    for _ in range(MAX_ITERATIONS):
        if best[0] <= TOLERANCE or not movable:
            break
        if J is None:
            J = np.empty((2, len(x)))
            for j in range(len(x)):
                h = FD_STEP if x[j] + FD_STEP <= hi[j] else -FD_STEP
                xj = x.copy()
                xj[j] += h
                try:
                    _, ej = run(xj)
                except InfeasibleStep:
                    ej = err
                J[:, j] = (ej - err) / h
        free = (x > lo + 1e-12) | (J.T @ err < 0)  # a length at its lower end may only grow ...
        free &= (x < hi - 1e-12) | (J.T @ err > 0)  # ... and one at its upper end only shrink
        if not free.any():
            break
        step = np.zeros_like(x)
        step[free] = -np.linalg.lstsq(J[:, free], err, rcond=None)[0]
        scale, moved = 1.0, False
        while scale > 1e-3:
            xn = np.clip(x + scale * step, lo, hi)
            try:
                tn, en = run(xn)
            except InfeasibleStep:
                scale *= 0.5
                continue
            if np.hypot(*en) < np.hypot(*err):
                moved = True
                break
            scale *= 0.5
        if not moved:
            break
        # Broyden's rank-one update of the Jacobian
        dx = xn - x
        J = J + np.outer(en - err - J @ dx, dx) / float(dx @ dx)
        x, err, traj = xn, en, tn
        if np.hypot(*err) < best[0]:
            best = (float(np.hypot(*err)), x, traj)
    x = np.clip(np.round(best[1] / RESOLUTION) * RESOLUTION, lo, hi)
    traj, err = run(x)
    d, d_fine = [None] * len(concrete), [None] * len(concrete)
    for i, v, v0 in zip(movable, x, d0):
        d[i], d_fine[i] = float(v), float(v0)
    return Realisation(traj, tuple(d), tuple(d_fine), float(np.hypot(*err)))


def step_ranges(actions) -> list[tuple[float, float]]:
    """The concrete range [m] of each discrete action's step length (footnote 4)."""
    return [K.STEP_LENGTH_RANGES[a.step_length.value] for a in actions]


def rotate(v, yaw: float) -> tuple[float, float]:
    """``v`` (x, y) rotated by ``yaw`` [rad] counter-clockwise."""
    c, s = math.cos(yaw), math.sin(yaw)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1])
