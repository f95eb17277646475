"""The physics controller's QP as it was written before session 13's speed work (speed13): the
plain implementation of :meth:`sim.physics.osc.OSC.solve`, kept as the second implementation
that ``test_physics_speed.py`` checks the fast one against, bit for bit.  Same derivation and
docstring as ``sim/physics/osc.py``; only ``solve`` (and the contact points it reads) is
replaced, the constructor is the fast class's."""

from __future__ import annotations

import daqp
import mujoco
import numpy as np

from sim.physics.osc import FOOT_CAPSULE_RADIUS, FOOT_ENDS, INF, OSC
from sim.world import FEET


def _vee_log(r: np.ndarray) -> np.ndarray:
    """The rotation vector (axis * angle) of the rotation matrix ``r``."""
    w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    c = min(max((r[0, 0] + r[1, 1] + r[2, 2] - 1.0) * 0.5, -1.0), 1.0)
    angle = np.arccos(c)
    s = np.sin(angle)
    return w * (0.5 if s < 1e-9 else 0.5 * angle / s)


def rot_z(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _foot_points(d: mujoco.MjData, b: int) -> list[np.ndarray]:
    """World positions of the two contact points of foot body ``b``."""
    R = d.xmat[b].reshape(3, 3)
    out = []
    for e in FOOT_ENDS:
        p = d.xpos[b] + R @ np.asarray(e)
        p[2] -= FOOT_CAPSULE_RADIUS
        out.append(p)
    return out


class ReferenceOSC(OSC):
    """:class:`sim.physics.osc.OSC` with the plain ``solve`` of before the speed work."""

    def solve(self, d: mujoco.MjData, ref: dict) -> np.ndarray:  # noqa: C901
        """Motor commands for the current state (``d`` after ``mj_step1``).

        ``ref`` holds: ``com`` (3), ``com_vel`` (3), ``com_acc`` (3); ``yaw``, ``yaw_rate``;
        ``stance`` {side: force scale in [0, 1] or 0 for swing}; ``swing`` None or (side,
        pos (3), vel (3), acc (3), yaw).  Returns ``u`` (nu,), also kept as ``last_u``."""
        m, g, nv = self.m, self.g, self.nv
        qd = d.qvel
        T, a_des, w = self.T, self.a_des, self.w
        # --- CoM
        # rows in the heading frame (sagittal, lateral, up), so the weights mean the same in a turn
        mujoco.mj_jacSubtreeCom(m, d, self.jacp, self.pelvis)
        cy, sy = np.cos(ref["yaw"]), np.sin(ref["yaw"])
        Rh = self._Rh
        Rh[0, 0], Rh[0, 1], Rh[1, 0], Rh[1, 1] = cy, sy, -sy, cy
        np.matmul(Rh, self.jacp, out=T[0:3])
        com = d.subtree_com[self.pelvis]
        vcom = self.jacp @ qd
        a_des[0:3] = Rh @ (ref["com_acc"] + np.multiply(g.com_kp, ref["com"] - com)
                           + np.multiply(g.com_kd, ref["com_vel"] - vcom))
        # in single support the line foot cannot push the CoM sideways: the lateral reference is
        # the pendulum about the stance foot's line, tracked lightly; foot placement does the rest
        w[0:3] = g.com_w if ref.get("swing") is None else g.com_w_single
        # --- pelvis orientation
        mujoco.mj_jacBody(m, d, None, self.jacr, self.pelvis)
        T[3:6] = self.jacr
        R = d.xmat[self.pelvis].reshape(3, 3)
        err = _vee_log(rot_z(ref["yaw"]) @ R.T)
        omega = self.jacr @ qd
        a_des[3:6] = np.multiply(g.pelvis_kp, err) + np.multiply(g.pelvis_kd, np.array([0.0, 0.0, ref["yaw_rate"]]) - omega)
        w[3:6] = g.pelvis_w
        # --- contacts and force bounds
        nu = self.nu
        for i, side in enumerate(FEET):
            scale = ref["stance"].get(side, 0.0)
            touching = ref.get("touching", {}).get(side, True)
            # Gains.fz_min_foot: the foot's two points together, on a loaded stance foot
            self.bl_s[self.nz + 16 + i] = g.fz_min_foot if scale >= 0.5 and touching else -INF
            pts = _foot_points(d, self.foot_body[side])
            for j in range(2):
                row = 6 + 6 * i + 3 * j
                mujoco.mj_jac(m, d, self.jacp, None, pts[j], self.foot_body[side])
                T[row:row + 3] = self.jacp
                base = nu + 6 * i + 3 * j
                if scale > 0.0:
                    # held where it stood down (a stance foot the QP unloads must not be flung
                    # off the ground by the springs the controller's model treats as rigid)
                    anc = self.anchor[side]
                    a_des[row:row + 3] = -g.contact_kd * (self.jacp @ qd)
                    if touching:
                        anc[j] = pts[j].copy()
                    elif anc[j] is not None:  # lifted off while in stance: back where it stood
                        a_des[row:row + 3] += g.contact_kp * (anc[j] - pts[j])
                        a_des[row + 2] -= g.press_acc
                    else:  # scheduled stance, not yet down: press down
                        a_des[row + 2] -= g.press_acc
                    w[row:row + 3] = g.contact_w
                else:
                    self.anchor[side][j] = None
                if scale > 0.0 and touching:
                    self.bl[base:base + 2] = -INF
                    self.bu[base:base + 2] = INF
                    lo = g.fz_min if scale >= 0.5 else 0.0
                    hi = g.fz_max * scale
                    # gradual weight transfer: a loaded foot's normal force falls at most
                    # fz_rate per tick (unloaded at once, the leg's springs, rigid in this
                    # model, fling the foot off the ground)
                    lo = min(max(lo, self.last_f[6 * i + 3 * j + 2] - g.fz_rate), hi)
                    self.bl[base + 2] = lo
                    self.bu[base + 2] = hi
                    self.sense[base:base + 3] = 0
                else:
                    if scale <= 0.0:
                        a_des[row:row + 3] = 0.0
                        w[row:row + 3] = 0.0
                    self.bl[base:base + 3] = 0.0
                    self.bu[base:base + 3] = 0.0
                    self.sense[base:base + 3] = 5  # equality: no force off the ground
                self.Y[self.nl + nu + 6 * i + 3 * j:self.nl + nu + 6 * i + 3 * j + 3] = self.jacp
        # --- swing foot
        sw = ref.get("swing")
        if sw is not None:
            side, p, v, a, yaw = sw
            site = self.sole_site[side]
            mujoco.mj_jacSite(m, d, self.jacp, self.jacr, site)
            T[18:21] = self.jacp
            T[21:24] = self.jacr
            if g.swing_rigid:
                p_sw, v_sw, w_sw = self.rigid_sole(d, side, jac_done=True)
            else:
                p_sw, v_sw, w_sw = d.site_xpos[site], self.jacp @ qd, self.jacr @ qd
            a_des[18:21] = a + g.swing_kp * (p - p_sw) + g.swing_kd * (v - v_sw)
            Rs = d.site_xmat[site].reshape(3, 3)
            a_des[21:24] = g.swing_rot_kp * _vee_log(rot_z(yaw) @ Rs.T) - g.swing_rot_kd * w_sw
            w[18:21] = g.swing_w
            w[21:24] = g.swing_rot_w
        else:
            w[18:24] = 0.0
        # --- posture
        q = d.qpos[self.act_qpos]
        a_des[24:34] = g.posture_kp * (self.q_nom - q) - g.posture_kd * qd[self.act_dofs]
        w[24:34] = g.posture_w
        # --- constrained dynamics qdd = A z + c
        nl = self.nl
        efc = d.efc_J.reshape(-1, nv) if d.nefc else None
        self.Jl[:self.neq_rows] = efc[:self.neq_rows]
        self.Y[:nl] = self.Jl
        self.Y[-1] = d.qfrc_bias - d.qfrc_passive
        mujoco.mj_solveM(m, d, self.X, self.Y)
        Xl = self.X[:nl]                     # (nl, nv) = (M^-1 J_l')'
        Xz = self.X[nl:nl + self.nz].T       # (nv, nz)
        Xh = self.X[-1]
        if self.have_prev and self.g.use_bias:
            bl = (self.Jl - self.Jl_prev) @ qd / self.dt
            bias = (T - self.T_prev) @ qd / self.dt
        else:
            bl = np.zeros(nl)
            bias = np.zeros(self.N_TASK)
        JMJ = self.Jl @ Xl.T
        JMJ[np.diag_indices_from(JMJ)] += 1e-7
        rhs = np.empty((nl, self.nz + 1))
        rhs[:, :self.nz] = self.Jl @ Xz
        rhs[:, self.nz] = bl - self.Jl @ Xh
        sol = np.linalg.solve(JMJ, rhs)
        A = Xz - Xl.T @ sol[:, :self.nz]
        c = -Xh - Xl.T @ sol[:, self.nz]
        TA = T @ A
        r0 = T @ c + bias - a_des
        WTA = TA * w[:, None]
        H = TA.T @ WTA + self.R
        f = WTA.T @ r0
        # input smoothing: w_du |u - u_prev|^2 (the springs make fast torque changes ring)
        H[np.arange(nu), np.arange(nu)] += self.g.du_w
        f[:nu] -= self.g.du_w * self.last_u
        # and of the contact forces: a leg unloaded in one tick lets its spring fling the foot
        idx = np.arange(nu, self.nz)
        H[idx, idx] += self.g.df_w
        f[nu:] -= self.g.df_w * self.last_f
        # torque bounds
        self.bl[:nu] = self.u_lo
        self.bu[:nu] = self.u_hi
        # Jacobi scaling z = D y (the foot motors and light links make H badly scaled)
        dsc = 1.0 / np.sqrt(np.diag(H))
        Hs = H * dsc[:, None] * dsc[None, :]
        fs = f * dsc
        nz = self.nz
        bu, bl = self.bu_s, self.bl_s
        bu[:nz] = self.bu[:nz] / dsc
        bl[:nz] = self.bl[:nz] / dsc
        if g.fz_min_foot > 0.0:
            As = self.A_foot * dsc[None, :]
            y, _, flag, _ = daqp.solve(Hs, fs, As, bu, bl, self.sense)
        else:  # without the foot rows (the runs before session 12, unchanged)
            As = self.A_cone * dsc[None, :]
            k = nz + 16
            y, _, flag, _ = daqp.solve(Hs, fs, As, bu[:k], bl[:k], self.sense[:k])
        x = y * dsc
        self.last_flag = flag
        self.last_TA, self.last_r0 = TA, r0  # task residual TA x + r0 (diagnostics)
        np.copyto(self.T_prev, T)
        self.Jl_prev = self.Jl.copy()
        self.have_prev = True
        if flag < 1:
            self.failures += 1
            return self.last_u
        self.last_u = x[:nu]
        self.last_f = x[nu:]
        self.reference_qdd = A @ x + c
        return self.last_u
