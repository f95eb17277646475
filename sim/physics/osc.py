"""The operational-space QP of the physics controller: one per control tick.

Decision variables ``z = (u, f)``: the 10 motor commands ``u`` (the model's ``ctrl``, bounded by
its ``ctrlrange``; joint torque = gear * u) and 3D forces ``f`` at the two ends of each foot's
line contact (4 points, world frame).  The controller's model is MuJoCo's own at the current
state (after ``mj_step1``): mass matrix (its factor ``qLD`` through ``mj_solveM``), bias and
passive forces, and the rows of the four loop-closure equalities (``efc_J``); the shin and heel
springs are rigid (``qdd = 0`` rows).  With ``J_l`` those 16 constraint rows, the constrained
dynamics ``M qdd + h = S' u + J_f' f + J_l' lam``, ``J_l qdd + dJ_l qd = 0`` give

    qdd = A z + c,   A = X_z - M^-1 J_l' L J_l X_z,   c = -X_h - M^-1 J_l' L (dJ_l qd - J_l X_h)

with ``X_z = M^-1 [S' J_f']``, ``X_h = M^-1 h``, ``L = (J_l M^-1 J_l')^-1`` (lightly damped:
each planar four-bar's out-of-plane row is redundant).  Every task row ``y'' = J qdd + dJ qd``
is then affine in ``z``; the QP minimises the weighted squared task errors plus a small
regularisation, subject to friction pyramids (``|fx|, |fy| <= mu fz``), ``0 <= fz <= fz_max``
(0 for a foot not in stance), with ``Gains.fz_min_foot`` each loaded foot's two normal forces
together at least that, and the torque limits.  ``dJ qd`` terms come from the change of
each Jacobian over the last tick (finite difference).  Solved with daqp.
"""

from __future__ import annotations

import daqp
import mujoco
import numpy as np

from sim.physics.gains import Gains
from sim.world import FEET, PREFIX

#: Ends of each foot's collision capsule in the foot body's frame (menagerie ``cassie.xml``).
FOOT_ENDS = ((-0.052821, 0.092622, 0.0), (0.069746, -0.010224, 0.0))
FOOT_CAPSULE_RADIUS = 0.02
SPRINGS = ("left-shin", "left-heel-spring", "right-shin", "right-heel-spring")
INF = 1e30


def _vee_log(r: np.ndarray) -> np.ndarray:
    """The rotation vector (axis * angle) of the rotation matrix ``r``."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = r.tolist()  # plain floats: the same sums
    w = np.array([r21 - r12, r02 - r20, r10 - r01])
    c = min(max((r00 + r11 + r22 - 1.0) * 0.5, -1.0), 1.0)
    angle = np.arccos(c)
    s = np.sin(angle)
    return w * (0.5 if s < 1e-9 else 0.5 * angle / s)


def rot_z(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class OSC:
    """The QP of one control tick.  Construct once per model; :meth:`solve` per tick.

    Row layout of the task stack (fixed, weights zero for inactive rows): CoM 0-2, pelvis 3-5,
    contact points 6-17 (left toe, left heel, right toe, right heel), swing position 18-20,
    swing orientation 21-23, posture 24-33."""

    N_TASK = 34

    def __init__(self, model: mujoco.MjModel, home_qpos: np.ndarray, gains: Gains = Gains()):
        self.m, self.g = model, gains
        m = model
        nv, nu = m.nv, m.nu
        self.nv, self.nu = nv, nu
        self.nz = nu + 12
        self.pelvis = m.body(PREFIX + "cassie-pelvis").id
        self.foot_body = {s: m.body(f"{PREFIX}{s}-foot").id for s in FEET}
        self.foot_geom = {s: next(gg for gg in range(m.ngeom) if m.geom_bodyid[gg] == self.foot_body[s]
                                  and m.geom_contype[gg] != 0) for s in FEET}
        self.sole_site = {s: m.site(f"{PREFIX}{s}-sole").id for s in FEET}
        self.spring_dofs = [int(m.jnt_dofadr[m.joint(PREFIX + n).id]) for n in SPRINGS]
        self.spring_qpos = [int(m.jnt_qposadr[m.joint(PREFIX + n).id]) for n in SPRINGS]
        self.act_dofs = np.array([int(m.jnt_dofadr[m.actuator_trnid[a, 0]]) for a in range(nu)])
        self.act_qpos = np.array([int(m.jnt_qposadr[m.actuator_trnid[a, 0]]) for a in range(nu)])
        self.act_side = ["left" if m.actuator(a).name.startswith(PREFIX + "left") else "right" for a in range(nu)]
        self.q_nom = home_qpos[self.act_qpos].copy()
        self.u_lo = m.actuator_ctrlrange[:, 0].copy()
        self.u_hi = m.actuator_ctrlrange[:, 1].copy()
        self.neq_rows = 3 * m.neq  # connect equalities: 3 rows each, first in efc
        nl = self.neq_rows + len(self.spring_dofs)
        self.nl = nl
        self.Jl = np.zeros((nl, nv))
        for k, dof in enumerate(self.spring_dofs):
            self.Jl[self.neq_rows + k, dof] = 1.0
        self.Jl_prev = None
        # rows to push through M^-1: J_l' (nl), S' (nu), J_f' (12), h (1)
        self.Y = np.zeros((nl + nu + 12 + 1, nv))
        self.X = np.zeros_like(self.Y)
        for a in range(nu):
            self.Y[nl + a, self.act_dofs[a]] = m.actuator_gear[a, 0]
        self.T = np.zeros((self.N_TASK, nv))
        self.T_prev = np.zeros((self.N_TASK, nv))
        self.have_prev = False
        self.a_des = np.zeros(self.N_TASK)
        self.w = np.zeros(self.N_TASK)
        for k, a in enumerate(self.act_dofs):
            self.T[24 + k, a] = 1.0
        self.jacp = np.zeros((3, nv))
        self.jacr = np.zeros((3, nv))
        self._Rh = np.eye(3)
        self.anchor = {s: [None, None] for s in FEET}
        # friction pyramid rows (constant): for point k, +-fx - mu fz <= 0, +-fy - mu fz <= 0
        A = np.zeros((16, self.nz))
        for k in range(4):
            base = nu + 3 * k
            for r, (i, sgn) in enumerate(((0, 1), (0, -1), (1, 1), (1, -1))):
                A[4 * k + r, base + i] = sgn
                A[4 * k + r, base + 2] = -gains.mu
        self.A_cone = A
        # and each foot's two normal forces together (Gains.fz_min_foot; rows 16-17, used only then)
        Af = np.zeros((2, self.nz))
        for i in range(2):
            Af[i, nu + 6 * i + 2] = Af[i, nu + 6 * i + 5] = 1.0
        self.A_foot = np.vstack([A, Af])
        self.bu = np.concatenate([np.zeros(self.nz), np.zeros(16), np.full(2, INF)])
        self.bl = np.concatenate([np.zeros(self.nz), np.full(16, -INF), np.full(2, -INF)])
        self.bu_s = self.bu.copy()
        self.bl_s = self.bl.copy()
        self.R = np.diag(np.concatenate([np.full(nu, gains.u_reg), np.full(12, gains.f_reg)]))
        # centre-of-pressure regularisation cop_w (fz_toe - fz_heel)^2 per foot: keeps the CoP
        # near the middle of each line foot, the pivot the ALIP foot placement assumes (a stance
        # ankle torque that ALIP does not model is m g times the CoP's offset from it)
        self._cop_w = 0.0
        self.set_cop_w(gains.cop_w)
        self.sense = np.zeros(self.nz + 18, dtype=np.int32)
        self.last_u = np.zeros(nu)
        self.last_f = np.zeros(12)
        self.failures = 0
        self.last_flag = 1
        self.last_TA = self.last_r0 = None
        self.dt = m.opt.timestep * gains.control_every
        # -- the per-tick work's buffers and constants, built once (speed13: the solve does the
        # same floating-point operations as before, in the same order, with fewer Python-level
        # allocations and calls; tests/sim_physics/test_physics_speed.py)
        self._ends = [np.array(e) for e in FOOT_ENDS]
        self._Rz = np.eye(3)
        self._yr3 = np.zeros(3)
        self._zl = np.zeros(nl)                  # the dJ_l qd term without Gains.use_bias
        self._zt = np.zeros(self.N_TASK)         # ... and the tasks' dJ qd
        self._rhs = np.empty((nl, self.nz + 1))
        self._JMJ = np.empty((nl, nl))
        self._JMJ_diag = np.einsum("ii->i", self._JMJ)   # writeable views of the diagonals
        self._H = np.empty((self.nz, self.nz))
        self._H_diag = np.einsum("ii->i", self._H)
        self._qdd_parts = None
        self._Jl_prev = np.zeros((nl, nv))
        self._gains_arrays: dict = {}
        self._d = None
        self.bl[:nu] = self.u_lo                 # the torque bounds (constant)
        self.bu[:nu] = self.u_hi

    # ----------------------------------------------------------------------------------------

    def _bind(self, d: mujoco.MjData) -> None:
        """Keep ``d``'s fixed-address arrays (state, kinematics: MuJoCo allocates them once per
        ``MjData``) as attributes, so a tick does not look each up through the bindings.  The
        arena's arrays (``efc_J``, ``contact``) move with the constraints and are read per tick."""
        self._d = d
        self._qpos, self._qvel = d.qpos, d.qvel
        self._xpos, self._xmat = d.xpos, d.xmat
        self._site_xpos, self._site_xmat = d.site_xpos, d.site_xmat
        self._com = d.subtree_com[self.pelvis]
        self._qfrc_bias, self._qfrc_passive = d.qfrc_bias, d.qfrc_passive

    def _gain_arrays(self, g: Gains) -> dict:
        """``g``'s tuple-valued gains as float arrays (converted once per ``Gains`` object; the
        walkers switch ``self.g`` between a few)."""
        ent = self._gains_arrays.get(id(g))
        if ent is None or ent[0] is not g:
            arr = {k: np.array(getattr(g, k), dtype=float) for k in
                   ("com_kp", "com_kd", "com_w", "com_w_single", "pelvis_kp", "pelvis_kd", "pelvis_w")}
            ent = self._gains_arrays[id(g)] = (g, arr)
        return ent[1]

    def foot_points(self, d: mujoco.MjData, side: str) -> list[np.ndarray]:
        """World positions of the two contact points (capsule ends, at the capsule's bottom)."""
        b = self.foot_body[side]
        R = d.xmat[b].reshape(3, 3)
        out = []
        for e in self._ends:
            p = d.xpos[b] + R @ e
            p[2] -= FOOT_CAPSULE_RADIUS
            out.append(p)
        return out

    def touching(self, d: mujoco.MjData) -> dict[str, bool]:
        """Which feet MuJoCo reports in contact (with anything) now."""
        n = d.ncon
        if not n:
            return {s: False for s in FEET}
        geoms = set(d.contact.geom[:n].ravel().tolist())
        return {s: self.foot_geom[s] in geoms for s in FEET}

    def rigid_sole(self, d: mujoco.MjData, side: str, jac_done: bool = False):
        """The sole of ``side`` on the controller's rigid model (``Gains.swing_rigid``): its
        position, linear and angular velocity [m, m/s, rad/s] with the four springs' deflection
        from their rest (``qpos_spring``) and their rates taken out to first order through
        their Jacobian columns, so the springs' ringing in the light swing leg is not fed back
        through the motors.  ``jac_done``: ``self.jacp``/``jacr`` already hold the sole's
        Jacobians at ``d`` (else they are computed here)."""
        site = self.sole_site[side]
        if not jac_done:
            mujoco.mj_jacSite(self.m, d, self.jacp, self.jacr, site)
        sd, qd = self.spring_dofs, d.qvel
        dq = d.qpos[self.spring_qpos] - self.m.qpos_spring[self.spring_qpos]
        p = d.site_xpos[site] - self.jacp[:, sd] @ dq
        v = self.jacp @ qd - self.jacp[:, sd] @ qd[sd]
        w = self.jacr @ qd - self.jacr[:, sd] @ qd[sd]
        return p, v, w

    def set_cop_w(self, cop_w: float) -> None:
        """Set the centre-of-pressure regularisation weight (``Gains.cop_w``, [1/N^2]) in the
        QP's cost: ``cop_w (fz_toe - fz_heel)^2`` per foot (it is built into ``R``, so changing
        ``self.g`` alone does not change it)."""
        nu = self.nu
        for toe, heel in ((0, 1), (2, 3)):
            a = np.zeros(self.nz)
            a[nu + 3 * toe + 2], a[nu + 3 * heel + 2] = 1.0, -1.0
            self.R += (cop_w - self._cop_w) * np.outer(a, a)
        self._cop_w = cop_w

    def solve(self, d: mujoco.MjData, ref: dict) -> np.ndarray:
        """Motor commands for the current state (``d`` after ``mj_step1``).

        ``ref`` holds: ``com`` (3), ``com_vel`` (3), ``com_acc`` (3); ``yaw``, ``yaw_rate``;
        ``stance`` {side: force scale in [0, 1] or 0 for swing}; ``swing`` None or (side,
        pos (3), vel (3), acc (3), yaw).  Returns ``u`` (nu,), also kept as ``last_u``."""
        m, g, nv = self.m, self.g, self.nv
        if d is not self._d:
            self._bind(d)
        ga = self._gain_arrays(g)
        qd = self._qvel
        T, a_des, w = self.T, self.a_des, self.w
        # --- CoM
        # rows in the heading frame (sagittal, lateral, up), so the weights mean the same in a turn
        mujoco.mj_jacSubtreeCom(m, d, self.jacp, self.pelvis)
        yaw = ref["yaw"]
        cy, sy = np.cos(yaw), np.sin(yaw)
        Rh = self._Rh
        Rh[0, 0], Rh[0, 1], Rh[1, 0], Rh[1, 1] = cy, sy, -sy, cy
        np.matmul(Rh, self.jacp, out=T[0:3])
        com = self._com
        vcom = self.jacp @ qd
        a_des[0:3] = Rh @ (ref["com_acc"] + np.multiply(ga["com_kp"], ref["com"] - com)
                           + np.multiply(ga["com_kd"], ref["com_vel"] - vcom))
        # in single support the line foot cannot push the CoM sideways: the lateral reference is
        # the pendulum about the stance foot's line, tracked lightly; foot placement does the rest
        sw = ref.get("swing")
        w[0:3] = ga["com_w"] if sw is None else ga["com_w_single"]
        # --- pelvis orientation
        mujoco.mj_jacBody(m, d, None, self.jacr, self.pelvis)
        T[3:6] = self.jacr
        R = self._xmat[self.pelvis].reshape(3, 3)
        Rz = self._Rz  # rot_z(yaw)
        Rz[0, 0], Rz[0, 1], Rz[1, 0], Rz[1, 1] = cy, -sy, sy, cy
        err = _vee_log(Rz @ R.T)
        omega = self.jacr @ qd
        yr3 = self._yr3
        yr3[2] = ref["yaw_rate"]
        a_des[3:6] = np.multiply(ga["pelvis_kp"], err) + np.multiply(ga["pelvis_kd"], yr3 - omega)
        w[3:6] = ga["pelvis_w"]
        # --- contacts and force bounds
        nu, nz, nl = self.nu, self.nz, self.nl
        bl_, bu_, sense, Y = self.bl, self.bu, self.sense, self.Y
        stance = ref["stance"]
        touch = ref.get("touching", {})
        last_f = self.last_f.tolist()
        xpos, xmat = self._xpos, self._xmat
        for i, side in enumerate(FEET):
            scale = stance.get(side, 0.0)
            touching = touch.get(side, True)
            loaded = scale > 0.0 and touching
            # Gains.fz_min_foot: the foot's two points together, on a loaded stance foot
            self.bl_s[nz + 16 + i] = g.fz_min_foot if scale >= 0.5 and touching else -INF
            b = self.foot_body[side]
            Rf = xmat[b].reshape(3, 3)
            anc = self.anchor[side]
            r6, b6 = 6 + 6 * i, nu + 6 * i  # the foot's task rows and force variables
            for j in range(2):
                pt = xpos[b] + Rf @ self._ends[j]  # the contact point (foot_points)
                pt[2] -= FOOT_CAPSULE_RADIUS
                row = r6 + 3 * j
                Tj = T[row:row + 3]
                mujoco.mj_jac(m, d, Tj, None, pt, b)
                if scale > 0.0:
                    # held where it stood down (a stance foot the QP unloads must not be flung
                    # off the ground by the springs the controller's model treats as rigid)
                    a_des[row:row + 3] = -g.contact_kd * (Tj @ qd)
                    if touching:
                        anc[j] = pt
                    elif anc[j] is not None:  # lifted off while in stance: back where it stood
                        a_des[row:row + 3] += g.contact_kp * (anc[j] - pt)
                        a_des[row + 2] -= g.press_acc
                    else:  # scheduled stance, not yet down: press down
                        a_des[row + 2] -= g.press_acc
                else:
                    anc[j] = None
                if loaded:
                    base = b6 + 3 * j
                    lo = g.fz_min if scale >= 0.5 else 0.0
                    hi = g.fz_max * scale
                    # gradual weight transfer: a loaded foot's normal force falls at most
                    # fz_rate per tick (unloaded at once, the leg's springs, rigid in this
                    # model, fling the foot off the ground)
                    lo = min(max(lo, last_f[6 * i + 3 * j + 2] - g.fz_rate), hi)
                    bl_[base] = bl_[base + 1] = -INF
                    bu_[base] = bu_[base + 1] = INF
                    bl_[base + 2] = lo
                    bu_[base + 2] = hi
            if scale > 0.0:
                w[r6:r6 + 6] = g.contact_w
            else:
                a_des[r6:r6 + 6] = 0.0
                w[r6:r6 + 6] = 0.0
            if loaded:
                sense[b6:b6 + 6] = 0
            else:
                bl_[b6:b6 + 6] = 0.0
                bu_[b6:b6 + 6] = 0.0
                sense[b6:b6 + 6] = 5  # equality: no force off the ground
            Y[nl + b6:nl + b6 + 6] = T[r6:r6 + 6]
        # --- swing foot
        if sw is not None:
            side, p, v, a, yaw_sw = sw
            site = self.sole_site[side]
            mujoco.mj_jacSite(m, d, self.jacp, self.jacr, site)
            T[18:21] = self.jacp
            T[21:24] = self.jacr
            if g.swing_rigid:
                p_sw, v_sw, w_sw = self.rigid_sole(d, side, jac_done=True)
            else:
                p_sw, v_sw, w_sw = self._site_xpos[site], self.jacp @ qd, self.jacr @ qd
            a_des[18:21] = a + g.swing_kp * (p - p_sw) + g.swing_kd * (v - v_sw)
            Rs = self._site_xmat[site].reshape(3, 3)
            c_sw, s_sw = np.cos(yaw_sw), np.sin(yaw_sw)
            Rz[0, 0], Rz[0, 1], Rz[1, 0], Rz[1, 1] = c_sw, -s_sw, s_sw, c_sw
            a_des[21:24] = g.swing_rot_kp * _vee_log(Rz @ Rs.T) - g.swing_rot_kd * w_sw
            w[18:21] = g.swing_w
            w[21:24] = g.swing_rot_w
        else:
            w[18:24] = 0.0
        # --- posture
        q = self._qpos[self.act_qpos]
        a_des[24:34] = g.posture_kp * (self.q_nom - q) - g.posture_kd * qd[self.act_dofs]
        w[24:34] = g.posture_w
        # --- constrained dynamics qdd = A z + c
        Jl = self.Jl
        Jl[:self.neq_rows] = d.efc_J.reshape(-1, nv)[:self.neq_rows]
        Y[:nl] = Jl
        np.subtract(self._qfrc_bias, self._qfrc_passive, out=Y[-1])
        mujoco.mj_solveM(m, d, self.X, Y)
        Xl = self.X[:nl]                     # (nl, nv) = (M^-1 J_l')'
        Xz = self.X[nl:nl + nz].T            # (nv, nz)
        Xh = self.X[-1]
        if self.have_prev and g.use_bias:
            bl = (Jl - self.Jl_prev) @ qd / self.dt
            bias = (T - self.T_prev) @ qd / self.dt
        else:
            bl, bias = self._zl, self._zt
        JMJ = np.matmul(Jl, Xl.T, out=self._JMJ)
        self._JMJ_diag += 1e-7
        rhs = self._rhs
        rhs[:, :nz] = Jl @ Xz
        rhs[:, nz] = bl - Jl @ Xh
        sol = _solve(JMJ, rhs)
        A = Xz - Xl.T @ sol[:, :nz]
        c = -Xh - Xl.T @ sol[:, nz]
        TA = T @ A
        r0 = T @ c + bias - a_des
        WTA = TA * w[:, None]
        H = np.matmul(TA.T, WTA, out=self._H)
        H += self.R
        f = WTA.T @ r0
        # input smoothing: w_du |u - u_prev|^2 (the springs make fast torque changes ring)
        Hd = self._H_diag
        Hd[:nu] += g.du_w
        f[:nu] -= g.du_w * self.last_u
        # and of the contact forces: a leg unloaded in one tick lets its spring fling the foot
        Hd[nu:] += g.df_w
        f[nu:] -= g.df_w * self.last_f
        # Jacobi scaling z = D y (the foot motors and light links make H badly scaled)
        dsc = 1.0 / np.sqrt(Hd)
        Hs = H * dsc[:, None] * dsc[None, :]
        fs = f * dsc
        bu, bl = self.bu_s, self.bl_s
        np.divide(bu_[:nz], dsc, out=bu[:nz])
        np.divide(bl_[:nz], dsc, out=bl[:nz])
        if g.fz_min_foot > 0.0:
            As = self.A_foot * dsc[None, :]
            y, _, flag, _ = daqp.solve(Hs, fs, As, bu, bl, sense)
        else:  # without the foot rows (the runs before session 12, unchanged)
            As = self.A_cone * dsc[None, :]
            k = nz + 16
            y, _, flag, _ = daqp.solve(Hs, fs, As, bu[:k], bl[:k], sense[:k])
        x = y * dsc
        self.last_flag = flag
        self.last_TA, self.last_r0 = TA, r0  # task residual TA x + r0 (diagnostics)
        np.copyto(self.T_prev, T)
        np.copyto(self._Jl_prev, Jl)
        self.Jl_prev = self._Jl_prev
        self.have_prev = True
        if flag < 1:
            self.failures += 1
            return self.last_u
        self.last_u = x[:nu]
        self.last_f = x[nu:]
        self._qdd_parts = (A, x, c)
        return self.last_u

    @property
    def last_qdd(self) -> np.ndarray:
        """The accelerations (nv,) the last solved QP planned, ``A z + c`` (computed on demand)."""
        if self._qdd_parts is None:
            return np.zeros(self.nv)
        A, x, c = self._qdd_parts
        return A @ x + c


try:  # numpy's own LAPACK solve (gesv) without np.linalg.solve's Python checks: the same result
    from numpy.linalg import _umath_linalg

    def _solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """``np.linalg.solve(a, b)`` for a square ``a`` and a matrix ``b``, without its Python-level
        checks; a singular ``a`` (or non-finite input), which the gufunc answers with NaNs where
        ``np.linalg.solve`` raises, raises ``np.linalg.LinAlgError`` here too."""
        x = _umath_linalg.solve(a, b, signature="dd->d")
        if not np.isfinite(x).all():
            raise np.linalg.LinAlgError("the OSC's constrained mass matrix is singular or not finite")
        return x
except ImportError:  # pragma: no cover (a numpy without the private module)
    _solve = np.linalg.solve
