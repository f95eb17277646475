"""An independent re-check of the executed motion against the safety criteria (paper Sec. II-B:
Propositions 2.1-2.2, Corollaries 1-2), by numerical integration of the prismatic inverted
pendulum.

It reads only what is executed, in the world frame: the CoM samples (time, position, velocity),
the keyframes (their times and headings) and the footholds (position, side, touch-down time).
It shares no code with ``psp.transition`` or ``psp.criteria``: the pendulum is integrated with
``scipy.integrate.solve_ivp`` (RK45) and every criterion is evaluated from measured quantities.

One walking step k runs from the apex of keyframe k (time t_k, CoM p_k, velocity v_k) to the
apex of keyframe k+1.  Its stance foot f_c is the foot down at t_k nearest the CoM; its next foot
f_n is the first foothold touching down in (t_k, t_{k+1}), at the switch time t_s.  Horizontally
the pendulum obeys p'' = omega^2 (p - f) on its stance foot (Sec. II-A; on the CoM plane of a
step up or down the horizontal dynamics are the same), with omega = sqrt(g / h_apex).  Checks:

``dynamics``  integrating from (p_k, v_k) on f_c to t_s and on f_n to t_{k+1} reproduces the
              executed state at t_{k+1} (the executed CoM is a pendulum motion on these feet);
``switch``    Eq. (5): the switch lies between the two apexes along the new heading, with the CoM
              moving forward all the way (the phase curves meet where Prop. 2.2 says they must);
``prop_2_1``  Eq. (2) for a heading change dtheta: |dy2| omega tan|dtheta| <= v_c <=
              |dy2| omega / tan|dtheta|, dy2 = lateral offset of p_k from f_c (old frame);
``velocity``  Prop. 2.2, Eq. (3), without a heading change: |v_n^2 - v_c^2| <= omega^2 d^2; with
              one Corollary 1 (Eq. 7, CoM ahead of its foot in the new frame: steering away from
              the stance foot) or 2 (Eq. 8, behind it): -omega^2 d^2 <= v_n^2 - (v_c cos dtheta)^2
              <= omega^2 d_+-^2, d_+-^2 = d^2 +- 2 |dy2 sin dtheta| d; d is the apex-to-apex
              distance along the new heading, measured;
``dy2``       |dy2| <= 0.2 m at the next apex (Sec. III-A, Cassie's legs).

A stop ends at rest over its next foot; its next "apex" is the executed end (v_n about 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

#: Gravity [m/s^2] and the pendulum height [m] the plan was made for (docs/psp.md: h_apex = 0.8 m).
GRAVITY = 9.81
H_APEX = 0.8
#: Viable |dy2| [m] (paper Sec. III-A).
DY2_LIMIT = 0.2
#: How closely the integration must reproduce the executed state [m, m/s].
DYNAMICS_TOL = 2e-3
#: Slack of the inequality checks (numerical noise of measured quantities).
SLACK = 1e-6

#: Samples per stance phase at which the forward motion is checked.
SAMPLES = 9

CHECKS = ("dynamics", "switch", "prop_2_1", "velocity", "dy2")


@dataclass(frozen=True)
class Footholds:
    """Executed footholds: ``xy`` (F, 2) [m], ``sides`` (F,), ``times`` (F,) touch-down [s]."""

    xy: np.ndarray
    sides: tuple[str, ...]
    times: np.ndarray


@dataclass
class Recheck:
    """The verdict: ``checked`` keyframe transitions, ``failures`` (text per failed check)."""

    checked: int = 0
    failures: list[str] = field(default_factory=list)


def _state_at(t: np.ndarray, com: np.ndarray, vel: np.ndarray, when: float, last: bool) -> tuple[np.ndarray, np.ndarray]:
    """The executed CoM position and velocity (horizontal) at time ``when``: the sample at that
    time (``last``: the last such sample, else the first; samples repeat at step boundaries)."""
    hits = np.flatnonzero(np.abs(t - when) <= 1e-9)
    if hits.size == 0:
        i = int(np.argmin(np.abs(t - when)))
    else:
        i = int(hits[-1] if last else hits[0])
    return com[i, :2].astype(float), vel[i, :2].astype(float)


def _integrate(p0: np.ndarray, v0: np.ndarray, feet: np.ndarray, durations: np.ndarray, omega: float):
    """solve_ivp (DOP853) of p'' = omega^2 (p - foot) for a batch of N independent stance phases
    at once: phase i starts at (p0[i], v0[i]) (N, 2) on foot ``feet[i]`` and lasts
    ``durations[i]`` [s].  Time is normalised per phase (tau = t / duration in [0, 1]), so one
    call integrates them all.  Returns positions and velocities (N, S, 2) at S equally spaced
    tau (the last is the end of the phase)."""
    n = len(durations)
    T = np.asarray(durations, dtype=float)
    if n == 0:
        return np.zeros((0, 1, 2)), np.zeros((0, 1, 2))

    def rhs(_tau, y):
        p, v = y[: 2 * n].reshape(n, 2), y[2 * n:].reshape(n, 2)
        return np.concatenate([(T[:, None] * v).ravel(), (T[:, None] * omega**2 * (p - feet)).ravel()])

    taus = np.linspace(0.0, 1.0, SAMPLES)
    sol = solve_ivp(rhs, (0.0, 1.0), np.concatenate([np.ravel(p0), np.ravel(v0)]), method="DOP853",
                    rtol=1e-9, atol=1e-11, t_eval=taus)
    y = sol.y  # (4n, S)
    pos = y[: 2 * n].reshape(n, 2, -1).transpose(0, 2, 1)
    vel = y[2 * n:].reshape(n, 2, -1).transpose(0, 2, 1)
    return pos, vel


def _unit(theta: float) -> np.ndarray:
    return np.array([math.cos(theta), math.sin(theta)])


def _normal(theta: float) -> np.ndarray:
    return np.array([-math.sin(theta), math.cos(theta)])


@dataclass(frozen=True)
class Walk:
    """One executed walk from standing to standing (a coarse move): samples ``t`` (M,) [s],
    ``com`` (M, 3) [m], ``vel`` (M, 3) [m/s]; ``keyframe_times`` (K+1,) [s] and ``headings``
    (K+1,) [rad]; ``label`` prefixes its failures."""

    t: np.ndarray
    com: np.ndarray
    vel: np.ndarray
    keyframe_times: np.ndarray
    headings: np.ndarray
    label: str = ""


def recheck_move(t: np.ndarray, com: np.ndarray, vel: np.ndarray, keyframe_times: np.ndarray,
                 headings: np.ndarray, feet: Footholds, label: str = "", h_apex: float = H_APEX) -> Recheck:
    """:func:`recheck_walks` of a single walk."""
    return recheck_walks([Walk(np.asarray(t), np.asarray(com), np.asarray(vel), np.asarray(keyframe_times),
                               np.asarray(headings), label)], feet, h_apex)


def recheck_walks(walks: list[Walk], feet: Footholds, h_apex: float = H_APEX) -> Recheck:
    """Check every keyframe transition of the executed walks (see the module docstring) against
    the executed footholds; all steps are integrated in one batch.  Returns the checked count
    and the failures."""
    omega = math.sqrt(GRAVITY / h_apex)
    out = Recheck()
    steps = []  # (k, t0, t1, ts, p0, v0, p1, v1, fc, fn, th_c, th_n, label)
    for w in walks:
        t, com, vel = np.asarray(w.t, float), np.asarray(w.com, float), np.asarray(w.vel, float)
        label = w.label
        for k in range(len(w.keyframe_times) - 1):
            t0, t1 = float(w.keyframe_times[k]), float(w.keyframe_times[k + 1])
            if t1 - t0 <= 1e-9:
                continue  # standing still: no step
            out.checked += 1
            p0, v0 = _state_at(t, com, vel, t0, last=True)
            p1, v1 = _state_at(t, com, vel, t1, last=False)
            latest = {}
            for i in np.flatnonzero(feet.times <= t0 + 1e-9):
                latest[feet.sides[i]] = i
            nxt = np.flatnonzero((feet.times > t0 + 1e-9) & (feet.times < t1 - 1e-9))
            if not latest or nxt.size == 0:
                out.failures.append(f"{label}keyframe {k}: {'no foot down' if not latest else 'no next foothold'}")
                continue
            stance = min(latest.values(), key=lambda i: float(np.hypot(*(feet.xy[i] - p0))))
            n = int(nxt[np.argmin(feet.times[nxt])])
            steps.append((k, t0, t1, float(feet.times[n]), p0, v0, p1, v1, feet.xy[stance], feet.xy[n],
                          float(w.headings[k]), float(w.headings[k + 1]), label))
    if not steps:
        return out
    col = lambda j: np.array([s[j] for s in steps], dtype=float)  # noqa: E731
    t0s, t1s, tss = col(1), col(2), col(3)
    P0, V0, P1, V1, FC, FN = (col(j) for j in range(4, 10))
    pos_a, vel_a = _integrate(P0, V0, FC, tss - t0s, omega)
    pos_b, vel_b = _integrate(pos_a[:, -1], vel_a[:, -1], FN, t1s - tss, omega)
    for i, (k, *_rest) in enumerate(steps):
        th_c, th_n, label = steps[i][10], steps[i][11], steps[i][12]
        p0, v0, p1, v1, fc, fn = P0[i], V0[i], P1[i], V1[i], FC[i], FN[i]
        dth = math.atan2(math.sin(th_n - th_c), math.cos(th_n - th_c))
        failed = []
        if np.hypot(*(pos_b[i, -1] - p1)) > DYNAMICS_TOL or np.hypot(*(vel_b[i, -1] - v1)) > DYNAMICS_TOL:
            failed.append("dynamics")
        u = _unit(th_n)
        d = float((p1 - p0) @ u)
        x_switch = float((pos_a[i, -1] - p0) @ u)
        forward = min(float(np.min(vel_a[i] @ u)), float(np.min(vel_b[i, :-1] @ u)))
        standing = float(np.hypot(*v0)) < 0.05  # a start: the CoM leaves its foot from rest
        if not (-SLACK <= x_switch <= d + SLACK) or (forward <= 0.0 and not standing):
            failed.append("switch")
        v_c = float(v0 @ _unit(th_c))
        v_n = float(np.hypot(*v1))
        dy2_c = float((p0 - fc) @ _normal(th_c))
        tan = abs(math.tan(dth))
        if tan > 1e-9:
            lo, hi = abs(dy2_c) * omega * tan, abs(dy2_c) * omega / tan
            if not (lo - SLACK <= v_c <= hi + SLACK):
                failed.append("prop_2_1")
            s = float((p0 - fc) @ u)  # CoM ahead of (> 0) or behind its foot in the new frame
            sign = 1.0 if s > 0.0 else -1.0
            d_eff2 = d * d + sign * 2.0 * abs(dy2_c * math.sin(dth)) * d
            value = v_n**2 - (v_c * math.cos(dth)) ** 2
            if not (-omega**2 * d * d - SLACK <= value <= omega**2 * d_eff2 + SLACK):
                failed.append("velocity")
        elif abs(v_n**2 - v_c**2) > omega**2 * d * d + SLACK:
            failed.append("velocity")
        dy2_n = float((p1 - fn) @ _normal(th_n))
        if abs(dy2_n) > DY2_LIMIT + SLACK:
            failed.append("dy2")
        if failed:
            out.failures.append(f"{label}keyframe {k}: {', '.join(failed)}")
    return out
