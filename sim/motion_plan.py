"""From psp's trajectory to the simulator's MotionPlan (docs/psp.md, *Trajectories* -> docs/sim-mujoco.md, *Inputs*).

psp (``psp.trajectory.plan``) gives the prismatic-inverted-pendulum CoM samples and the foot
placements with their touch-down times; the pendulum switches stance instantly (Sec. II-A).
The MuJoCo animation needs, per foothold, when the foot stands: a foot touches down at its
placement time and lifts off ``DOUBLE_SUPPORT`` seconds after the other foot has touched down
for the step that this foot then swings through, i.e. for the k-th placement of a foot at T_k::

    liftoff_k = max(T_k, O_k) + DOUBLE_SUPPORT,   O_k = the other foot's last touch-down before T_{k+1}

(clipped below T_{k+1}); the last placement of each foot stays down.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from sim.plan import CoarseState, Foothold, MotionPlan

#: Time both feet are down at each stance switch [s] (the pendulum model has none; a short one
#: keeps the animation physical).
DOUBLE_SUPPORT = 0.05


def footholds_from(positions: np.ndarray, sides: Sequence[str], times: np.ndarray,
                   yaws: np.ndarray) -> tuple[Foothold, ...]:
    """Footholds with touch-down and lift-off times (see the module docstring), in input order."""
    order = {side: [i for i, s in enumerate(sides) if s == side] for side in ("left", "right")}
    out: list[Foothold | None] = [None] * len(sides)
    for side, idx in order.items():
        other = order["right" if side == "left" else "left"]
        for k, i in enumerate(idx):
            t_k = float(times[i])
            if k + 1 < len(idx):
                t_next = float(times[idx[k + 1]])
                before = [float(times[j]) for j in other if float(times[j]) < t_next]
                o_k = max(before) if before else t_k
                liftoff = min(max(t_k, o_k) + DOUBLE_SUPPORT, t_next)
            else:
                liftoff = math.inf
            x, y, z = (float(v) for v in positions[i])
            out[i] = Foothold((x, y, z), float(yaws[i]), side, t_k, liftoff)
    return tuple(f for f in out if f is not None)


def motion_plan(traj, *, obstacle_times: np.ndarray | None = None, obstacle_xy: np.ndarray | None = None,
                coarse: Sequence[CoarseState] = (), info: dict | None = None) -> MotionPlan:
    """The MotionPlan of a ``psp.trajectory.Trajectory`` (samples with repeated times at step
    boundaries are dropped), with the obstacle's motion and the coarse snapshots."""
    t = np.asarray(traj.t, dtype=float)
    keep = np.concatenate([[True], np.diff(t) > 1e-9])
    heads = np.unwrap(np.asarray(traj.headings, dtype=float))
    yaws = np.interp(np.asarray(traj.foot_times, dtype=float), np.asarray(traj.apex_times, dtype=float), heads)
    feet = footholds_from(np.asarray(traj.footholds), traj.foot_sides, np.asarray(traj.foot_times), yaws)
    heading = np.interp(t[keep], np.asarray(traj.apex_times, dtype=float), heads)
    return MotionPlan(times=t[keep], com_pos=np.asarray(traj.com)[keep], com_vel=np.asarray(traj.com_vel)[keep],
                      footholds=feet, heading=heading,
                      obstacle_times=np.zeros(0) if obstacle_times is None else obstacle_times,
                      obstacle_xy=np.zeros((0, 2)) if obstacle_xy is None else obstacle_xy,
                      coarse=tuple(coarse), info=dict(info or {}))
