"""The CoM reference the physics controller tracks: psp's CoM made reachable on line feet.

psp's pendulum pivots on the stance foot (paper Sec. III, the prismatic inverted pendulum), and
its lateral CoM passes within 1-2 cm of the stance foot's line, on an orbit whose lateral
orbital energy about that foot, ``E = v^2/2 - omega^2 s^2/2`` (``s`` the CoM's offset inwards
from the foot's line, ``v`` its rate), is slightly positive: with the centre of pressure on the
foot's line (all Cassie's line foot can give laterally) such a state can only be reached from
*outside* the foot.  Played as it stands, the first single support starts on the edge of the
support polygon and any lateral error grows as ``exp(omega t)`` over psp's ~1 s swings.

This module keeps psp's CoM wherever it is reachable and changes it only laterally, and only
by what the line feet require (each change is measured as CoM error against psp's plan):

* **single support** ``[lift, touchdown]`` of the walker's gait schedule (short, about 0.4 s):
  psp's sagittal motion along the stance foot's yaw is kept; the lateral coordinate is the
  linear inverted pendulum about the stance foot's line with its apex ``margin`` inside the
  foot at mid-swing, ``s(t) = margin cosh(omega (t - t_mid))`` (LIP, Kajita et al.; the
  lateral half of Gong and Grizzle's ALIP), i.e. an orbit with ``E < 0`` that the centre of
  pressure on the foot's line produces exactly;
* **double support** (both feet down, the rest of each step): psp's CoM clamped laterally to
  ``margin`` inside the two feet's lines, plus a quintic correction that joins the
  single-support pieces with continuous position, velocity and acceleration (so the weight
  moves from one foot to the other smoothly, without a jump of the centre of pressure);
  in a long double support (a stop or psp's initial wait) the correction decays within
  ``blend`` seconds and psp's (clamped) CoM is tracked.

The CoM height is psp's.  Everything is precomputed on a 2 ms grid; :meth:`CoMReference.at`
is a lookup with linear interpolation (no allocation per control tick).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.plan import Foothold, MotionPlan

GRID = 0.002  # [s]


@dataclass(frozen=True)
class SingleSupport:
    """One single-support window of the walker's schedule: ``stance`` carries the robot while
    ``swing_to`` is in the air from ``lift`` to ``touchdown``."""

    lift: float
    touchdown: float
    stance: Foothold
    swing_to: Foothold


def single_supports(plan: MotionPlan, windows: dict[str, list[tuple[float, float]]]) -> list[SingleSupport]:
    """The schedule's swing windows as :class:`SingleSupport` s in time order: for the swing
    of foot ``f`` into its foothold ``k + 1``, the stance foothold is the other foot's latest
    foothold touched down by the lift-off."""
    out = []
    for foot, wins in windows.items():
        other = "right" if foot == "left" else "left"
        seq, oseq = plan.foot_sequence(foot), plan.foot_sequence(other)
        for k, (lift, td) in enumerate(wins):
            down = [fh for fh in oseq if fh.touchdown <= lift + 1e-9]
            stance = down[-1] if down else oseq[0]
            out.append(SingleSupport(lift, td, stance, seq[k + 1]))
    return sorted(out, key=lambda s: s.lift)


def _quintic(t0: float, t1: float, y0, y1):
    """Coefficients (6, d) of the quintic on [t0, t1] (in local time ``tau = t - t0``) with
    position, velocity, acceleration ``y0 = (p, v, a)`` at t0 and ``y1`` at t1."""
    T = t1 - t0
    p0, v0, a0 = (np.asarray(v, float) for v in y0)
    p1, v1, a1 = (np.asarray(v, float) for v in y1)
    c0, c1, c2 = p0, v0, a0 / 2
    M = np.array([[T ** 3, T ** 4, T ** 5], [3 * T ** 2, 4 * T ** 3, 5 * T ** 4], [6 * T, 12 * T ** 2, 20 * T ** 3]])
    rhs = np.stack([p1 - (c0 + c1 * T + c2 * T * T), v1 - (c1 + 2 * c2 * T), a1 - 2 * c2])
    c345 = np.linalg.solve(M, rhs)
    return np.vstack([c0, c1, c2, c345])


def _eval_quintic(c, tau):
    """(p, v, a) of quintic ``c`` at local times ``tau`` (n,) -> three (n, d) arrays."""
    tau = tau[:, None]
    p = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))))
    v = c[1] + tau * (2 * c[2] + tau * (3 * c[3] + tau * (4 * c[4] + tau * 5 * c[5])))
    a = 2 * c[2] + tau * (6 * c[3] + tau * (12 * c[4] + tau * 20 * c[5]))
    return p, v, a


def _quintic_pieces(pieces, tg: np.ndarray, t_start: float, lo: int, hi: int, eps: float = 1e-9):
    """Each quintic piece ``(pa, pb, y0, y1)`` of ``pieces`` (:func:`_quintic`'s boundary
    states at its times ``pa`` < ``pb``) evaluated on the control grid ``tg`` (spacing
    :data:`GRID` from ``t_start``): yields ``(k0, k1, dp, dv, da)``, the grid indices
    ``k0..k1`` (inclusive, within ``[lo, hi]``) inside ``[pa, pb]`` (``eps`` grid steps of
    rounding slack at both ends) and the piece's position, velocity and acceleration there
    (each ``(k1 - k0 + 1, d)``).  Pieces with no grid point are skipped.  The callers assign or
    add the values."""
    for pa, pb, y0, y1 in pieces:
        k0 = max(lo, int(math.ceil((pa - t_start) / GRID - eps)))
        k1 = min(hi, int(math.floor((pb - t_start) / GRID + eps)))
        if k1 < k0:
            continue
        dp, dv, da = _eval_quintic(_quintic(pa, pb, y0, y1), tg[k0:k1 + 1] - pa)
        yield k0, k1, dp, dv, da


class CoMReference:
    """psp's CoM made reachable on line feet (module docstring).  ``at(t)`` returns views of
    (position (3,), velocity (3,), acceleration (3,)) [m, m/s, m/s^2]."""

    def __init__(self, plan: MotionPlan, supports: list[SingleSupport], start_com: np.ndarray, t_start: float,
                 omega: float, margin: float = 0.035, blend: float = 0.8, settle_end: float | None = None,
                 min_inset: float = 0.015, late: float = 0.15, apex_next: float = 0.04, widen: float = 0.0,
                 ds_margin: float | None = None, apex_orbit: bool = False, ds_direct: bool = False):
        self.omega, self.margin = omega, margin
        t_end = float(plan.times[-1]) + 2.0
        n = int(math.ceil((t_end - t_start) / GRID)) + 1
        self.t_start, self.n = t_start, n
        tg = t_start + GRID * np.arange(n)
        self.tg = tg
        t0 = float(plan.times[0])
        # psp's CoM (before its first time: its first point, at rest), cubic Hermite through its
        # positions and velocities, so velocity and acceleration are consistent and bounded
        pos, vel, acc = _hermite(plan.times, plan.com_pos, plan.com_vel, tg)
        self.psp = pos.copy()
        ref_p, ref_v, ref_a = pos.copy(), vel.copy(), acc.copy()
        fixed = np.zeros(n, dtype=bool)  # grid points set by a single support
        for ss in supports:
            i0 = max(int(math.ceil((ss.lift - t_start) / GRID)), 0)
            i1 = min(int(math.floor((ss.touchdown - t_start) / GRID)), n - 1)
            if i1 < i0:
                continue
            yaw = ss.stance.yaw
            nrm = np.array([-math.sin(yaw), math.cos(yaw)])
            foot_l = float(np.dot(ss.stance.position[:2], nrm))
            side = math.copysign(1.0, float(np.dot(np.asarray(ss.swing_to.position[:2]) - ss.stance.position[:2], nrm))
                                 or 1.0)
            tau = tg[i0:i1 + 1] - 0.5 * (ss.lift + ss.touchdown)
            lat = foot_l + side * margin * np.cosh(omega * tau)
            dlat = side * margin * omega * np.sinh(omega * tau)
            ddlat = side * margin * omega * omega * np.cosh(omega * tau)
            for arr, new in ((ref_p, lat), (ref_v, dlat), (ref_a, ddlat)):
                xy = arr[i0:i1 + 1, :2]
                xy += (new - xy @ nrm)[:, None] * nrm[None, :]
            fixed[i0:i1 + 1] = True
        # double support: psp's CoM clamped into the two feet's lines, plus the joining quintic
        base = pos.copy()
        for i0, i1 in _runs(~fixed):
            tm = 0.5 * (tg[i0] + tg[i1])
            feet = _feet_down(plan, tm)
            if len(feet) == 2:
                a, b = feet
                yaw = math.atan2(math.sin(a.yaw) + math.sin(b.yaw), math.cos(a.yaw) + math.cos(b.yaw))
                nrm = np.array([-math.sin(yaw), math.cos(yaw)])
                la, lb = float(np.dot(a.position[:2], nrm)), float(np.dot(b.position[:2], nrm))
                lo, hi = min(la, lb) + margin, max(la, lb) - margin
                if lo > hi:
                    lo = hi = 0.5 * (la + lb)
                xy = base[i0:i1 + 1, :2]
                lat = xy @ nrm
                xy += (_soft_clip(lat, lo, hi, 0.01) - lat)[:, None] * nrm[None, :]
        bvel, bacc = vel.copy(), acc.copy()
        for i0, i1 in _runs(~fixed):
            # the clamp's own rates, by differences (within the run; the soft clip is smooth)
            if i1 - i0 >= 2:
                dc = base[i0:i1 + 1] - pos[i0:i1 + 1]
                g1 = np.gradient(dc, GRID, axis=0)
                bvel[i0:i1 + 1] += g1
                bacc[i0:i1 + 1] += np.gradient(g1, GRID, axis=0)
            ref_p[i0:i1 + 1], ref_v[i0:i1 + 1], ref_a[i0:i1 + 1] = base[i0:i1 + 1], bvel[i0:i1 + 1], bacc[i0:i1 + 1]
            # the corrections at both ends (what the neighbouring single supports need)
            if i0 == 0:
                d0 = (np.array([start_com[0], start_com[1]]) - base[0, :2], -bvel[0, :2], -bacc[0, :2])
            else:
                # psp's acceleration jumps at a touch-down (its pivot changes feet); the
                # correction is what the single support adds to psp at the same instant
                j = i0 - 1
                d0 = (ref_p[j, :2] - base[i0, :2], ref_v[j, :2] - bvel[i0, :2],
                      ref_a[j, :2] - acc[j, :2] - (bacc[i0, :2] - acc[i0, :2]))
            if i1 == n - 1:
                d1 = (np.zeros(2), np.zeros(2), np.zeros(2))
            else:
                j = i1 + 1
                d1 = (ref_p[j, :2] - base[i1, :2], ref_v[j, :2] - bvel[i1, :2],
                      ref_a[j, :2] - acc[j, :2] - (bacc[i1, :2] - acc[i1, :2]))
            ta, tb = tg[max(i0 - 1, 0)], tg[min(i1 + 1, n - 1)]
            if tb - ta > 2 * blend + 0.2:  # long double support: decay, track psp, grow
                pieces = [(ta, ta + blend, d0, (np.zeros(2),) * 3), (tb - blend, tb, (np.zeros(2),) * 3, d1)]
            else:
                pieces = [(ta, tb, d0, d1)]
            for k0, k1, dp, dv, da in _quintic_pieces(pieces, tg, t_start, i0, i1, eps=0.0):
                ref_p[k0:k1 + 1, :2] += dp
                ref_v[k0:k1 + 1, :2] += dv
                ref_a[k0:k1 + 1, :2] += da
        # height: psp's, reached from the start pose by the end of the settle phase
        z_end = t0 if settle_end is None else settle_end
        k = int(math.floor((z_end - t_start) / GRID))
        if k > 0:
            c = _quintic(t_start, tg[k], ([start_com[2]], [0.0], [0.0]), ([pos[k, 2]], [vel[k, 2]], [0.0]))
            dp, dv, da = _eval_quintic(c, tg[:k + 1] - t_start)
            ref_p[:k + 1, 2], ref_v[:k + 1, 2], ref_a[:k + 1, 2] = dp[:, 0], dv[:, 0], da[:, 0]
        # one (n, 3, 3) array [grid row, pos/vel/acc, axis] behind the three, so that at() blends
        # all of them in one operation (element by element the same arithmetic; speed13)
        self._pva = np.stack([ref_p, ref_v, ref_a], axis=1)
        self.pos, self.vel, self.acc = self._pva[:, 0], self._pva[:, 1], self._pva[:, 2]
        self.psp_pos, self.psp_vel, self.psp_acc = pos, vel, acc
        self.blend = blend
        self.min_inset = min_inset
        self.late = late
        self.apex_next = apex_next
        self.widen = widen
        self.ds_margin = margin if ds_margin is None else ds_margin
        self.apex_orbit, self.ds_direct = apex_orbit, ds_direct
        self.supports = list(supports)
        self._out = np.zeros((3, 3))

    def replan(self, t_now: float, feet: dict, ss: SingleSupport | None, side: float = 0.0) -> None:
        """Recompute the reference from ``t_now`` (a touch-down, or the start) up to the end of
        the next single support ``ss`` (to the end of the plan when None) from the feet where
        they really are: ``feet`` maps each foot to its (sole xy (2,), yaw) now; the next
        single support stands on ``ss.stance.foot``, and ``side`` (+-1) is the direction, along
        the stance foot's left normal, of the swing foot's target.  The current reference state
        at ``t_now`` is kept, so the reference stays continuous (position, velocity,
        acceleration)."""
        tg, n, w = self.tg, self.n, self.omega
        i_now = min(max(int(round((t_now - self.t_start) / GRID)), 0), n - 1)
        p0, v0, a0 = self.pos[i_now, :2].copy(), self.vel[i_now, :2].copy(), self.acc[i_now, :2].copy()
        if ss is None:
            i_lo = i_td = n - 1
        else:
            i_lo = min(max(int(math.ceil((ss.lift - self.t_start) / GRID)), i_now + 1), n - 1)
            i_td = min(max(int(math.floor((ss.touchdown - self.t_start) / GRID)), i_lo), n - 1)
            # the pendulum goes on past the planned touch-down until the foot is really down
            i_late = min(i_td + int(round(self.late / GRID)), n - 1)
        pos, vel, acc = self.psp_pos, self.psp_vel, self.psp_acc
        # single support: the pendulum about the stance foot's real line
        if ss is not None and i_td > i_lo:
            sxy, syaw = feet[ss.stance.foot]
            nrm = np.array([-math.sin(syaw), math.cos(syaw)])
            foot_l = float(np.dot(sxy, nrm))
            sl = slice(i_lo, i_late + 1)
            # the orbit that reaches psp's lateral state at the touch-down...
            s_td = side * (float(pos[i_td, :2] @ nrm) - foot_l)
            v_td = side * float(vel[i_td, :2] @ nrm)
            # psp's CoM passes its next foot's line within 1-2 cm (its orbit about that foot has
            # an apex that small); the touch-down velocity is lowered so the apex is at least
            # `apex_next` (then a small velocity error does not carry the CoM across the line)
            gap = side * (float(np.dot(ss.swing_to.position[:2], nrm)) - foot_l) + self.widen - s_td
            if gap > self.apex_next and gap * gap - (v_td / w) ** 2 < self.apex_next ** 2:
                v_td = math.copysign(w * math.sqrt(gap * gap - self.apex_next ** 2), v_td)
            tau = tg[sl] - tg[i_td]
            s_t = s_td * np.cosh(w * tau) + (v_td / w) * np.sinh(w * tau)
            if not self.apex_orbit and float(np.min(s_t)) >= self.min_inset:
                lat = foot_l + side * s_t
                dlat = side * (s_td * w * np.sinh(w * tau) + v_td * np.cosh(w * tau))
                ddlat = side * w * w * s_t
            else:  # ...unless it passes too close to the foot's line: apex `margin` inside
                tau = tg[sl] - 0.5 * (ss.lift + ss.touchdown)
                m = self.margin
                lat = foot_l + side * m * np.cosh(w * tau)
                dlat = side * m * w * np.sinh(w * tau)
                ddlat = side * m * w * w * np.cosh(w * tau)
            for arr, src, new in ((self.pos, pos, lat), (self.vel, vel, dlat), (self.acc, acc, ddlat)):
                xy = src[sl, :2].copy()
                xy += (new - xy @ nrm)[:, None] * nrm[None, :]
                arr[sl, :2] = xy
            if self.apex_orbit:
                # sagittally too: the pendulum over the real stance foot, apex at mid-swing, at
                # the apex velocity v_a that covers the plan's step in the time between this
                # single support's middle and the next one's (psp's own sagittal speed swings
                # 0.1-0.7 m/s within a step; braking that at a touch-down needs the whole weight
                # on the new foot's toe at once, which flings the trailing foot)
                fwd = np.array([math.cos(syaw), math.sin(syaw)])
                x_f = float(np.dot(sxy, fwd))
                t_mid = 0.5 * (ss.lift + ss.touchdown)
                nxt = next((q for q in self.supports if q.lift > ss.lift + 1e-6), None)
                if nxt is not None:
                    d_step = float(np.dot(np.asarray(nxt.stance.position[:2]) - ss.stance.position[:2], fwd))
                    v_a = max(d_step, 0.0) / max(0.5 * (nxt.lift + nxt.touchdown) - t_mid, 0.2)
                else:
                    v_a = 0.0
                # the CoM must be ahead of the foot it lifts (from standing, beside the stance
                # foot): then the apex comes earlier, at the lift-off at the latest
                x_trail = float(np.dot(feet[ss.swing_to.foot][0], fwd))
                s_lift = x_f - (v_a / w) * math.sinh(w * (t_mid - ss.lift))
                want = min(x_trail + 0.03, x_f)
                t_apex = t_mid
                if s_lift < want and v_a > 1e-6:
                    v_a *= 0.6 if x_trail > x_f - 0.1 else 1.0  # the first step from standing: slower
                    t_apex = ss.lift - math.asinh((want - x_f) * w / v_a) / w
                tau = tg[sl] - t_apex
                sag = x_f + (v_a / w) * np.sinh(w * tau)
                dsag = v_a * np.cosh(w * tau)
                ddsag = v_a * w * np.sinh(w * tau)
                for arr, new in ((self.pos, sag), (self.vel, dsag), (self.acc, ddsag)):
                    xy = arr[sl, :2]
                    xy += (new - xy @ fwd)[:, None] * fwd[None, :]
        # double support [t_now, lift): psp clamped into the two real feet's lines + quintic
        j0, j1 = i_now, i_lo - 1 if ss is not None else n - 1
        if j1 < j0:
            return
        if self.ds_direct and ss is not None:
            # quintics from the reference's state now to the next single support's start:
            # psp's pivot switch at the touch-down (a jump of its acceleration) is not copied,
            # so the weight moves to the new foot gradually (docs/sim-mujoco.md, Physics); a
            # long double support comes to rest between the feet and starts again
            ta, tb = tg[j0], tg[j1 + 1]
            end = (self.pos[j1 + 1, :2].copy(), self.vel[j1 + 1, :2].copy(), self.acc[j1 + 1, :2].copy())
            if tb - ta <= 2 * self.blend + 0.2:
                pieces = [(ta, tb, (p0, v0, a0), end)]
            else:
                (axy, _), (bxy, _) = feet["left"], feet["right"]
                mid = 0.5 * (np.asarray(axy) + np.asarray(bxy))
                hold = (mid, np.zeros(2), np.zeros(2))
                pieces = [(ta, ta + self.blend, (p0, v0, a0), hold), (ta + self.blend, tb - self.blend, hold, hold),
                          (tb - self.blend, tb, hold, end)]
            for k0, k1, dp, dv, da in _quintic_pieces(pieces, tg, self.t_start, j0, j1):
                self.pos[k0:k1 + 1, :2], self.vel[k0:k1 + 1, :2], self.acc[k0:k1 + 1, :2] = dp, dv, da
            return
        (axy, ayaw), (bxy, byaw) = feet["left"], feet["right"]
        yaw = math.atan2(math.sin(ayaw) + math.sin(byaw), math.cos(ayaw) + math.cos(byaw))
        nrm = np.array([-math.sin(yaw), math.cos(yaw)])
        la, lb = float(np.dot(axy, nrm)), float(np.dot(bxy, nrm))
        lo_, hi_ = min(la, lb) + self.ds_margin, max(la, lb) - self.ds_margin
        if lo_ > hi_:
            lo_ = hi_ = 0.5 * (la + lb)
        sl = slice(j0, j1 + 1)
        base = pos[sl, :2].copy()
        lat = base @ nrm
        base += (_soft_clip(lat, lo_, hi_, 0.01) - lat)[:, None] * nrm[None, :]
        bvel, bacc = vel[sl, :2].copy(), acc[sl, :2].copy()
        if j1 - j0 >= 2:
            g1 = np.gradient(base - pos[sl, :2], GRID, axis=0)
            bvel += g1
            bacc += np.gradient(g1, GRID, axis=0)
        self.pos[sl, :2], self.vel[sl, :2], self.acc[sl, :2] = base, bvel, bacc
        # at a touch-down the centre of pressure may move to the new foot at once (psp's pivot
        # does): the correction starts with position and velocity only
        d0 = (p0 - base[0], v0 - bvel[0], np.zeros(2))
        if ss is None:
            d1 = (np.zeros(2),) * 3
        else:
            # (the double support's base one grid step on, at the lift-off's own grid point)
            d1 = (self.pos[i_lo, :2] - (base[-1] + GRID * bvel[-1]), self.vel[i_lo, :2] - (bvel[-1] + GRID * bacc[-1]),
                  self.acc[i_lo, :2] - acc[i_lo, :2] - (bacc[-1] - acc[j1, :2]))
        ta, tb = tg[j0], tg[min(j1 + 1, n - 1)]
        if tb - ta > 2 * self.blend + 0.2:
            pieces = [(ta, ta + self.blend, d0, (np.zeros(2),) * 3)]
            if ss is not None:
                pieces.append((tb - self.blend, tb, (np.zeros(2),) * 3, d1))
        else:
            pieces = [(ta, tb, d0, d1)]
        for k0, k1, dp, dv, da in _quintic_pieces(pieces, tg, self.t_start, j0, j1):
            self.pos[k0:k1 + 1, :2] += dp
            self.vel[k0:k1 + 1, :2] += dv
            self.acc[k0:k1 + 1, :2] += da

    def psp_at(self, t: float) -> np.ndarray:
        """psp's own CoM position (3,) at ``t`` (nearest grid point; for the measurements)."""
        i = min(max(int(round((t - self.t_start) / GRID)), 0), self.n - 1)
        return self.psp_pos[i]

    def at(self, t: float):
        """(pos, vel, acc) at time ``t`` (clamped to the grid)."""
        x = (t - self.t_start) / GRID
        i = int(x)
        if i < 0:
            i, s = 0, 0.0
        elif i >= self.n - 1:
            i, s = self.n - 2, 1.0
        else:
            s = x - i
        o = self._out
        np.multiply(self._pva[i], 1.0 - s, out=o)
        o += s * self._pva[i + 1]
        return o[0], o[1], o[2]


def _hermite(times: np.ndarray, p: np.ndarray, v: np.ndarray, tq: np.ndarray):
    """Cubic Hermite interpolation of samples ``p``, ``v`` (n, d) at ``times`` (n,) evaluated at
    ``tq``: (position, velocity, acceleration), each (m, d); constant (at rest) outside."""
    times = np.asarray(times, float)
    i = np.clip(np.searchsorted(times, tq, side="right") - 1, 0, len(times) - 2)
    h = times[i + 1] - times[i]
    s = np.clip((tq - times[i]) / h, 0.0, 1.0)[:, None]
    h = h[:, None]
    p0, p1, v0, v1 = p[i], p[i + 1], v[i] * h, v[i + 1] * h
    h00, h10, h01, h11 = 2 * s ** 3 - 3 * s ** 2 + 1, s ** 3 - 2 * s ** 2 + s, -2 * s ** 3 + 3 * s ** 2, s ** 3 - s ** 2
    d00, d10, d01, d11 = 6 * s ** 2 - 6 * s, 3 * s ** 2 - 4 * s + 1, -6 * s ** 2 + 6 * s, 3 * s ** 2 - 2 * s
    e00, e10, e01, e11 = 12 * s - 6, 6 * s - 4, -12 * s + 6, 6 * s - 2
    pos = h00 * p0 + h10 * v0 + h01 * p1 + h11 * v1
    vel = (d00 * p0 + d10 * v0 + d01 * p1 + d11 * v1) / h
    acc = (e00 * p0 + e10 * v0 + e01 * p1 + e11 * v1) / (h * h)
    outside = ((tq < times[0]) | (tq > times[-1]))[:, None]
    vel = np.where(outside, 0.0, vel)
    acc = np.where(outside, 0.0, acc)
    return pos, vel, acc


def _runs(mask: np.ndarray):
    """(start, end) index pairs (inclusive) of the True runs of ``mask``."""
    idx = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return [(int(a), int(b) - 1) for a, b in zip(idx[::2], idx[1::2])]


def _feet_down(plan: MotionPlan, t: float) -> list[Foothold]:
    """The latest foothold of each foot touched down by ``t`` (its first one before that)."""
    out = []
    for foot in ("left", "right"):
        seq = plan.foot_sequence(foot)
        down = [fh for fh in seq if fh.touchdown <= t + 1e-9]
        out.append(down[-1] if down else seq[0])
    return out


def _soft_clip(x: np.ndarray, lo: float, hi: float, w: float) -> np.ndarray:
    """``x`` clipped to [lo, hi] with corners rounded over ``w`` (softplus), so the clipped
    trajectory keeps a continuous velocity."""
    if hi - lo < 1e-9:
        return np.full_like(x, lo)
    y = lo + w * np.logaddexp(0.0, (x - lo) / w)
    return hi - w * np.logaddexp(0.0, (hi - y) / w)
