"""CoM trajectories and foot placements in world coordinates (paper Sec. II-A, Fig. 4a).

From a keyframe sequence (the keyframe policy's decisions), each step is sampled in closed
form in its own local frame (psp.transition: origin at the current CoM apex, x along the new
heading) and mapped to the world frame; at every heading change the local frame turns by
dtheta about the current apex (Fig. 4a's red dashed frame).

Units: metres, seconds, radians; world frame x east, y north, z up; yaw counter-clockwise
from +x (contract C7's heading * 22.5 deg).  Everything is numpy arrays and vectorised over
steps; only the chaining of world poses runs once per step (a cumulative sum).

Stops and starts: a stop (v_apex,n = 0) brings the CoM to rest over the next foot along the
stable asymptotes; the sampled motion ends when the CoM is within ``STOP_OFFSET`` of its foot
in both directions, and the other foot is then set down beside it (``STANCE_HALF_WIDTH``).  A
start leaves along the unstable asymptotes (psp.transition).  Standing still (a stop while
standing) holds the pose for ``STAND_HOLD_TIME``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from psp import constants as K
from psp.keyframe import ApexState, DiscreteAction, Foot, KeyframeAction
from psp.pendulum import propagate
from psp.policy import KeyframePolicy, standing_state
from psp.transition import Transition, transition
from gaitkeeper.errors import GaitkeeperError

Array = NDArray[np.float64]

#: Duration of a "keep standing" keyframe [s].
STAND_HOLD_TIME = 0.5


class InfeasibleStep(GaitkeeperError, ValueError):
    """The keyframe policy found no viable transition for step ``index``; ``reason`` says why."""

    def __init__(self, index: int, reason: str):
        super().__init__(f"step {index}: {reason}")
        self.index = index
        self.reason = reason


@dataclass(frozen=True)
class LocalSamples:
    """Samples of N steps in their local frames, shape (N, S) each (S = 2 * per_phase):
    ``t`` [s] from the step's start; ``x``, ``y`` CoM position [m] (origin: current apex);
    ``vx``, ``vy`` [m/s]; ``ux``, ``uy`` offsets from the stance foot of each sample [m];
    ``stance_next`` (N, S) bool, True on the next foot (after the switch); ``duration`` (N,)."""

    t: Array
    x: Array
    y: Array
    vx: Array
    vy: Array
    ux: Array
    uy: Array
    stance_next: NDArray[np.bool_]
    duration: Array


def sample_local(step: Transition, per_phase: int = 20, omega: float = K.OMEGA) -> LocalSamples:
    """Closed-form samples of a batch of steps (a :class:`psp.transition.Transition` of shape
    (N,)), ``per_phase`` samples on the current foot (t in [0, t1]) and as many on the next
    (t in [t1, t1 + t2], t2 cut at the stop offset for stops).  Vectorised over N."""
    t1 = np.asarray(step.t1, dtype=float).reshape(-1)
    t2 = np.asarray(step.t2, dtype=float).reshape(-1)
    d = np.asarray(step.d, dtype=float).reshape(-1)
    xfc, yfc = (np.asarray(a, dtype=float).reshape(-1) for a in step.foot_c)
    yfn = np.asarray(step.foot_n[1], dtype=float).reshape(-1)
    u0x, v0x = np.asarray(step.u0x).reshape(-1), np.asarray(step.v0x).reshape(-1)
    u0y, v0y = np.asarray(step.u0y).reshape(-1), np.asarray(step.v0y).reshape(-1)
    x_sw, v_sw = np.asarray(step.x_switch).reshape(-1), np.asarray(step.v_switch).reshape(-1)
    y_sw, vy_sw = np.asarray(step.y_switch).reshape(-1), np.asarray(step.vy_switch).reshape(-1)
    # stops: end when both offsets from the next foot are within STOP_OFFSET (stable asymptote)
    us_x, us_y = x_sw - d, y_sw - yfn
    worst = np.maximum(np.abs(us_x), np.abs(us_y))
    t_stop = np.log(np.maximum(worst, K.STOP_OFFSET) / K.STOP_OFFSET) / omega
    t2 = np.where(np.isinf(t2), t_stop, t2)
    s = np.linspace(0.0, 1.0, per_phase)[None, :]
    ta = t1[:, None] * s
    tb = t2[:, None] * s
    ux_a, vx_a = propagate(u0x[:, None], v0x[:, None], ta, omega)
    uy_a, vy_a = propagate(u0y[:, None], v0y[:, None], ta, omega)
    ux_b, vx_b = propagate(us_x[:, None], v_sw[:, None], tb, omega)
    uy_b, vy_b = propagate(us_y[:, None], vy_sw[:, None], tb, omega)
    cat = lambda a, b: np.concatenate([a, b], axis=1)  # noqa: E731
    t = cat(ta, t1[:, None] + tb)
    x = cat(xfc[:, None] + ux_a, d[:, None] + ux_b)
    y = cat(yfc[:, None] + uy_a, yfn[:, None] + uy_b)
    nxt = np.zeros(t.shape, dtype=bool)
    nxt[:, per_phase:] = True
    return LocalSamples(t=t, x=x, y=y, vx=cat(vx_a, vx_b), vy=cat(vy_a, vy_b), ux=cat(ux_a, ux_b),
                        uy=cat(uy_a, uy_b), stance_next=nxt, duration=t1 + t2)


@dataclass(frozen=True)
class Trajectory:
    """A planned walk in world coordinates.

    ``t`` (M,) [s]; ``com`` (M, 3) [m]; ``com_vel`` (M, 3) [m/s]; ``step_index`` (M,) which
    keyframe transition each sample belongs to; ``local`` (M, 4): the sagittal offset from the
    stance foot [m], sagittal velocity [m/s], lateral offset [m] and lateral velocity [m/s] in
    the step's local frame (the phase-space coordinates of Fig. 4b-c).
    ``footholds`` (F, 3) [m], ``foot_sides`` (F,) "left"/"right", ``foot_times`` (F,) [s]
    (touch-down times; the initial feet at 0).
    ``apex_times`` (K+1,) [s], ``apex_positions`` (K+1, 3) [m], ``headings`` (K+1,) [rad]: the
    keyframes, the first being the start; ``states`` (K+1,) ApexState; ``actions`` (K,)
    KeyframeAction (the concrete actions executed).
    """

    t: Array
    com: Array
    com_vel: Array
    step_index: NDArray[np.int64]
    local: Array
    on_next_foot: NDArray[np.bool_]
    footholds: Array
    foot_sides: tuple[str, ...]
    foot_times: Array
    apex_times: Array
    apex_positions: Array
    headings: Array
    states: tuple[ApexState, ...]
    actions: tuple[KeyframeAction, ...]


def plan(actions: Sequence[DiscreteAction | KeyframeAction], start: ApexState | None = None,
         x: float = 0.0, y: float = 0.0, yaw: float = 0.0, z_foot: float = 0.0,
         policy: KeyframePolicy | None = None, per_phase: int = 20) -> Trajectory:
    """Run the keyframe policy over ``actions`` (discrete C7 actions or concrete ones) from
    ``start`` (default: standing) with the CoM apex at world (``x``, ``y``), heading ``yaw``
    [rad] and the stance foot at height ``z_foot`` [m]; sample every step.  The stance foot
    of each action must alternate as the steps do (standing still keeps it).
    Raises :class:`InfeasibleStep` when the policy finds no viable transition, or
    ``ValueError`` for a stance that does not match the step sequence."""
    policy = policy or KeyframePolicy(v_target=0.3)
    state = start or standing_state(z_foot + K.H_APEX)
    states, executed, rows = [state], [], []
    expected: Foot | None = None
    for i, act in enumerate(actions):
        if expected is not None and act.i_st is not expected:
            raise ValueError(f"step {i}: stance {act.i_st.value} but the robot stands on {expected.value}")
        dec = policy.decide_discrete(state, act) if isinstance(act, DiscreteAction) else policy.decide(state, act)
        if not dec.ok:
            raise InfeasibleStep(i, dec.reason)
        keep_standing = state.standing and dec.action.c_stop
        rows.append((state, dec.action, dec.v_n, keep_standing))
        executed.append(dec.action)
        state = dec.next_state
        states.append(state)
        expected = act.i_st if keep_standing else act.i_st.other
    return _assemble(rows, states, executed, x, y, yaw, z_foot, policy, per_phase)


def _assemble(rows, states, executed, x0, y0, yaw0, z_foot0, policy, per_phase) -> Trajectory:
    n = len(rows)
    if n == 0:
        raise ValueError("plan needs at least one action")
    moving = np.array([not r[3] for r in rows])
    idx = np.flatnonzero(moving)
    v_c = np.array([rows[i][0].v_apex for i in idx])
    dy2 = np.array([rows[i][0].dy2 for i in idx])
    sgn = np.array([rows[i][1].i_st.lateral_sign for i in idx], dtype=float)
    d = np.array([rows[i][1].d for i in idx])
    dth = np.array([rows[i][1].dtheta for i in idx])
    dz = np.array([rows[i][1].dz_foot for i in idx])
    v_n = np.array([rows[i][2] for i in idx])
    step = transition(v_c, dy2, sgn, d, dth, v_n, dz, policy.omega, policy.h_apex)
    loc = sample_local(step, per_phase, policy.omega)

    # chain the world poses: origin and heading of each step's local frame
    t_list, com_list, vel_list, si_list, local_list, next_list = [], [], [], [], [], []
    feet, sides, ftimes = [], [], []
    apex_t, apex_p, heads = [0.0], [], [yaw0]
    ox, oy, yaw, zf, clock = x0, y0, yaw0, z_foot0, 0.0
    first = rows[0]
    st0 = first[1].i_st
    c, s = math.cos(yaw0), math.sin(yaw0)
    # initial feet: the stance foot under the apex (offset -dy2 across), the other beside it
    fx, fy = ox - (-s) * first[0].dy2, oy - c * first[0].dy2
    feet.append((fx, fy, zf)), sides.append(st0.value), ftimes.append(0.0)
    if first[0].standing:
        off = 2 * K.STANCE_HALF_WIDTH * (1 if st0.other is Foot.LEFT else -1)
        feet.append((fx - s * off, fy + c * off, zf)), sides.append(st0.other.value), ftimes.append(0.0)
    apex_p.append((ox, oy, zf + K.H_APEX))
    k = 0
    for i, (st, act, _vn, keep) in enumerate(rows):
        if keep:
            m = max(2, per_phase)
            tt = clock + np.linspace(0.0, STAND_HOLD_TIME, m)
            t_list.append(tt)
            com_list.append(np.tile([ox, oy, zf + K.H_APEX], (m, 1)))
            vel_list.append(np.zeros((m, 3)))
            si_list.append(np.full(m, i))
            local_list.append(np.zeros((m, 4)))
            next_list.append(np.zeros(m, dtype=bool))
            clock += STAND_HOLD_TIME
            apex_t.append(clock), apex_p.append((ox, oy, zf + K.H_APEX)), heads.append(yaw)
            continue
        if st.standing:
            # start: put the frame so that the current foot is where the robot stands
            c, s = math.cos(yaw), math.sin(yaw)
            fxc, fyc = float(step.foot_c[0][k]), float(step.foot_c[1][k])
            ox, oy = feet_of(sides, feet, act.i_st) - np.array([c * fxc - s * fyc, s * fxc + c * fyc])
        yaw = yaw + act.dtheta
        c, s = math.cos(yaw), math.sin(yaw)
        lx, ly = loc.x[k], loc.y[k]
        wx, wy = ox + c * lx - s * ly, oy + s * lx + c * ly
        slope = act.dz_foot / act.d
        wz = zf + K.H_APEX + slope * lx
        vx, vy = loc.vx[k], loc.vy[k]
        t_list.append(clock + loc.t[k])
        com_list.append(np.stack([wx, wy, wz], axis=1))
        vel_list.append(np.stack([c * vx - s * vy, s * vx + c * vy, slope * vx], axis=1))
        si_list.append(np.full(lx.shape, i))
        local_list.append(np.stack([loc.ux[k], vx, loc.uy[k], vy], axis=1))
        next_list.append(loc.stance_next[k])
        # next foot, touching down at the switch
        fnx, fny = act.d, float(step.foot_n[1][k])
        zf_n = zf + act.dz_foot
        foot_n = (ox + c * fnx - s * fny, oy + s * fnx + c * fny, zf_n)
        feet.append(foot_n), sides.append(act.i_st.other.value), ftimes.append(clock + float(step.t1[k]))
        clock += float(loc.duration[k])
        if act.c_stop:
            off = 2 * K.STANCE_HALF_WIDTH * (1 if act.i_st is Foot.LEFT else -1)
            feet.append((foot_n[0] - s * off, foot_n[1] + c * off, zf_n))
            sides.append(act.i_st.value), ftimes.append(clock)
            ox, oy = float(wx[-1]), float(wy[-1])
        else:
            yan = float(step.y_apex_n[k])
            ox, oy = ox + c * act.d - s * yan, oy + s * act.d + c * yan
        zf = zf_n
        apex_t.append(clock), apex_p.append((ox, oy, zf + K.H_APEX)), heads.append(yaw)
        k += 1
    return Trajectory(
        t=np.concatenate(t_list), com=np.concatenate(com_list), com_vel=np.concatenate(vel_list),
        step_index=np.concatenate(si_list).astype(np.int64), local=np.concatenate(local_list), on_next_foot=np.concatenate(next_list),
        footholds=np.asarray(feet, dtype=float), foot_sides=tuple(sides), foot_times=np.asarray(ftimes),
        apex_times=np.asarray(apex_t), apex_positions=np.asarray(apex_p, dtype=float), headings=np.asarray(heads),
        states=tuple(states), actions=tuple(executed))


def feet_of(sides: list[str], feet: list[tuple[float, float, float]], foot: Foot) -> NDArray[np.float64]:
    """World (x, y) of the latest placement of ``foot`` in the lists being built."""
    for side, pos in zip(reversed(sides), reversed(feet)):
        if side == foot.value:
            return np.array(pos[:2])
    raise ValueError(f"no placement of the {foot.value} foot yet")
