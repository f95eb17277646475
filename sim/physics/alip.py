"""ALIP foot placement (Gong and Grizzle): the angular momentum about the contact point as state.

Per horizontal axis, with ``x`` the CoM's offset from the stance contact point and ``L`` the
angular momentum about that point (sign such that ``L = m H v`` for a point mass moving at ``v``
at height ``H``), the angular-momentum linear inverted pendulum is

    x' = L / (m H),   L' = m g x      (omega^2 = g / H)

(Gong and Grizzle, "Angular momentum about the contact point for control of bipedal locomotion:
validation in a LIP-based controller", 2020/2022; the state they use on Cassie).  Its flow over
``t`` is ``x(t) = cosh(w t) x0 + sinh(w t) L0 / (m H w)``, ``L(t) = m H w sinh(w t) x0 +
cosh(w t) L0``.  ``L`` about the contact point does not jump at a touch-down on level ground
(the impulse acts through the new contact point), which is why it makes a better feedback state
than the CoM velocity, which rings with the contact forces.

Foot placement: predict ``(x, L)`` at the touch-down ``T_left`` seconds ahead; the new foot at
offset ``x0' = c_td - p`` from the CoM starts a step of duration ``T_next`` that ends with
``L_end = m H w sinh(w T_next) x0' + cosh(w T_next) L_td``; choosing ``L_end = L_des`` gives

    p = c_td - (L_des - cosh(w T_next) L_td) / (m H w sinh(w T_next)).
"""

from __future__ import annotations

import math

import numpy as np

G = 9.81


def alip_flow(x0, L0, t: float, omega: float, mass: float, height: float):
    """(x, L) after ``t`` [s] of the ALIP from (x0 [m], L0 [kg m^2/s]) (arrays per axis)."""
    c, s = math.cosh(omega * t), math.sinh(omega * t)
    k = mass * height * omega
    x0, L0 = np.asarray(x0, float), np.asarray(L0, float)
    return c * x0 + s * L0 / k, k * s * x0 + c * L0


def alip_foothold(x_rel, L, t_left: float, t_next: float, L_des, omega: float, mass: float, height: float):
    """The next contact point's offset [m] from the *current* stance contact (per axis), so that
    the step after the touch-down ends with angular momentum ``L_des``.  ``x_rel``: CoM minus
    stance contact now; ``L``: angular momentum about the stance contact now; ``t_left``: time to
    the touch-down; ``t_next``: duration of the next step (module docstring)."""
    x_td, L_td = alip_flow(x_rel, L, max(t_left, 0.0), omega, mass, height)
    k = mass * height * omega
    x0n = (np.asarray(L_des, float) - math.cosh(omega * t_next) * L_td) / (k * math.sinh(omega * max(t_next, 1e-3)))
    return x_td - x0n


def angular_momentum_about(point, com, com_vel, L_com, mass: float) -> np.ndarray:
    """(L_sag_x, L_sag_y): the horizontal angular momentum about ``point`` in the convention of
    the module (per world axis x and y, ``L = m H v`` for a point mass), from the CoM position
    and velocity and the angular momentum about the CoM ``L_com`` (MuJoCo's
    ``subtree_angmom`` of the root after ``mj_subtreeVel``).  The world vector is
    ``L_p = L_com + m (c - p) x v``; axis x's pendulum turns about world y (``L_p[1]``), axis
    y's about world -x (``-L_p[0]``)."""
    # plain floats, the operations of np.cross and the sums in the same order (speed13)
    cx, cy, cz = np.asarray(com, float).tolist()
    px, py, pz = np.asarray(point, float).tolist()
    rx, ry, rz = cx - px, cy - py, cz - pz
    vx, vy, vz = np.asarray(com_vel, float).tolist()
    lx, ly, _ = np.asarray(L_com, float).tolist()
    return np.array([ly + mass * (rz * vx - rx * vz), -(lx + mass * (ry * vz - rz * vy))])


def alip_foothold_preview(x_rel, L, t_left: float, t_one: float, t_two: float, target_two, L_des,
                          omega: float, mass: float, height: float):
    """Two-step preview: the next contact point's offset [m] from the current stance contact (per
    axis) such that, after a step of ``t_one`` [s] on it, :func:`alip_foothold` (aiming the step
    after at ``L_des``, lasting ``t_two``) places the foot after it exactly at ``target_two``
    (offset from the current stance contact).  Linear in the first foothold ``p1``: with
    ``(x_td, L_td)`` the state at the touch-down, ``x1 = x_td - p1``, the second foothold is
    ``p1 + a x1 + b`` with ``a = cosh(w t1) + cosh(w t2) sinh(w t1) / sinh(w t2)`` and
    ``b = L_td/(m H w) (sinh(w t1) + cosh(w t1) cosh(w t2) / sinh(w t2)) - L_des / (m H w sinh(w t2))``,
    so ``p1 = (target_two - a x_td - b) / (1 - a)`` (``a > 1``)."""
    x_td, L_td = alip_flow(x_rel, L, max(t_left, 0.0), omega, mass, height)
    k = mass * height * omega
    c1, s1 = math.cosh(omega * t_one), math.sinh(omega * t_one)
    c2, s2 = math.cosh(omega * t_two), math.sinh(omega * max(t_two, 1e-3))
    a = c1 + c2 * s1 / s2
    b = (L_td / k) * (s1 + c1 * c2 / s2) - np.asarray(L_des, float) / (k * s2)
    return (np.asarray(target_two, float) - a * x_td - b) / (1.0 - a)



def alip_step_map(T: float, omega: float, mass: float, height: float):
    """ALIP's linear step-to-step map of one axis for a step of ``T`` [s] on a contact ``p``
    (:func:`alip_multistep_preview`): with ``c`` the CoM and ``L`` the angular momentum about
    the contact at the step's start, and ``k = m H omega``,

        c_end = p + cosh(w T) (c - p) + sinh(w T) L / k,
        L_end = k sinh(w T) (c - p) + cosh(w T) L,

    i.e. ``(c_end, L_end) = A (c, L) + B p`` with ``A = [[C, S/k], [k S, C]]`` and
    ``B = (1 - C, -k S)``.  Returns ``(A (2, 2), B (2,))``."""
    a00, a01, a10, a11, b0, b1 = _step_map_entries(T, omega, mass * height * omega)
    return np.array([[a00, a01], [a10, a11]]), np.array([b0, b1])


def _step_map_entries(T: float, omega: float, k: float) -> tuple:
    """:func:`alip_step_map`'s entries as plain floats ``(A00, A01, A10, A11, B0, B1)``, with
    ``k = m H omega`` (the multi-step preview's inner loop reads them without building arrays)."""
    C, S = math.cosh(omega * T), math.sinh(omega * T)
    return C, S / k, k * S, C, 1.0 - C, -k * S


def alip_multistep_preview(x_rel: float, L: float, t_left: float, durations, L_des, target: float,
                           omega: float, mass: float, height: float, step_lo=None, step_hi=None,
                           terminal_weight: float = 1e4, max_dev: float | None = None, step_map=None):
    """The footholds of the next ``n - 1`` steps (one axis), planned so that psp's foothold
    ``target`` is ALIP's own (natural) foothold of step ``n``, each step moving part of the way.

    Reads (one horizontal axis, offsets from the *current* stance contact, which is ``p_0 = 0``):
    ``x_rel`` the CoM and ``L`` [kg m^2/s] the angular momentum about that contact now;
    ``t_left`` [s] to the pivot switch onto step 1; ``durations`` (n,) the steps' durations,
    ``durations[-1]`` the one the natural foothold of step ``n`` aims over; ``L_des`` (n,) the
    momentum each step should end with; ``target`` step n's contact (psp's foothold);
    ``step_lo``/``step_hi`` (n,) bounds on each step ``u_i = p_i - p_(i-1)`` (``u_n = target -
    p_(n-1)``; None: unbounded); ``max_dev`` [m] (or None) bounds each step's change of its own
    ALIP foothold, ``|d_i|`` below (a trust region: the model's prediction over several steps is
    only as good as the robot follows ALIP).  When no plan keeps every bound, step n's width is
    dropped first, then ``max_dev`` (the bounds of the steps 1..n-1 always hold).  Returns ``(p (n-1,), natural_n)``: the contacts of steps
    1..n-1 and ALIP's natural foothold of step n after them (``target`` when the bounds allow).

    Derivation.  ALIP's step-to-step map (:func:`alip_step_map`; Gong and Grizzle's flow,
    module docstring, with ``L`` continuous across a pivot switch on level ground) is linear:
    ``s_(i+1) = A_i s_i + B_i p_i`` for the state ``s = (c, L)`` at the switch onto step i and
    its contact ``p_i``.  The natural foothold of step i, the one :func:`alip_foothold` would
    choose from ``s_i`` so that the step ends with ``L_des_i``, solves ``L_end = L_des_i`` in the
    map's second row:

        nat_i(s_i) = c_i - (L_des_i - C_i L_i) / (k S_i)          (linear in s_i).

    So with ``z = (p_1 .. p_(n-1))`` every ``s_i``, hence every deviation ``d_i = p_i - nat_i``
    and ``nat_n``, is affine in ``z``.  The plan is the least-squares problem

        min_z  sum_(i<n) d_i(z)^2 + rho (nat_n(z) - target)^2
        s.t.   step_lo_i <= p_i - p_(i-1) <= step_hi_i   (i = 1..n, p_n = target),

    a QP in n - 1 variables (daqp).  ``d_i`` is the change step i makes to its own foothold
    (equivalently ``-k S_i d_i`` its momentum error), so the correction that moves ``nat_n`` onto
    ``target`` is spread over the steps, smallest in the sum of squares; ``rho`` =
    ``terminal_weight`` makes the terminal condition hold to ``|d|^2 / rho`` when the bounds
    allow it.  For n = 2 there is one step and one condition: the solution is
    :func:`alip_foothold_preview`'s.  A deviation of step i moves every later natural foothold
    (step i + 1's by ``1 - C_i - C_(i+1) S_i / S_(i+1)``, about -3.3 at Cassie's 0.4 s steps):
    a few centimetres spread over two steps move step n's natural foothold by the 7-8 cm the
    single preview step had to give at once.

    ``step_map`` (None: ALIP's, above) replaces ALIP's step-to-step map by a given affine one,
    e.g. the walker's own, identified (:mod:`sim.physics.stepmap`): ``n - 1`` triples ``(M (2, 2),
    G (2,), e (2,))``, one per step 1..n-1, in the coordinates of that fit, the state at the
    switch onto step i relative to the contact before it, ``s_i = (c_i - p_(i-1), L_i / (m H))``,
    and the step ``u_i = p_i - p_(i-1)``: ``s_(i+1) = M s_i + G u_i + e``.  ALIP's own map is
    ``M = [[C, S/w], [w S, C]]``, ``G = -(C, w S)``, ``e = 0``.  The natural footholds are still
    ALIP's rule applied to the predicted states (the rule the walker applies to its own), so the
    returned ``natural_n`` is step n's natural foothold in the given map."""
    import daqp

    # the affine coefficients (length n - 1) are plain float lists: element by element the same
    # arithmetic as numpy's on arrays of that length, without its per-call cost (speed13)
    T = np.asarray(durations, float).tolist()
    Ld = np.asarray(L_des, float).tolist()
    n = len(T)
    if n < 2 or len(Ld) != n:
        raise ValueError("alip_multistep_preview needs n >= 2 steps and one L_des per step")
    k = mass * height * omega
    nz = n - 1
    # state at the switch onto step 1, then affine in z: c = c0 + gc z, L = l0 + gl z
    c0, l0 = (float(v) for v in alip_flow(x_rel, L, max(t_left, 0.0), omega, mass, height))
    gc, gl = [0.0] * nz, [0.0] * nz
    if step_map is not None and len(step_map) < nz:
        raise ValueError("alip_multistep_preview: step_map needs one (M, G, e) per step 1..n-1")
    mh = mass * height
    qg, q0 = [0.0] * nz, 0.0  # the contact before the current step (p_0 = 0), affine in z
    rows, rhs = [], []  # residual rows: r = R z - q
    for i in range(n):
        # alip_step_map(max(T[i], 1e-3), ...): A = [[a00, a01], [a10, a11]], B = (b0, b1)
        a00, a01, a10, a11, b0, b1 = _step_map_entries(max(T[i], 1e-3), omega, k)
        C, S = a00, a10 / k
        # nat_i = c - (L_des - C L) / (k S)
        cg = C / (k * S)
        nat_g = [x + cg * y for x, y in zip(gc, gl)]
        nat_0 = c0 - (Ld[i] - C * l0) / (k * S)
        if i < nz:
            e = [0.0] * nz
            e[i] = 1.0
            rows.append([x - y for x, y in zip(e, nat_g)])   # d_i = p_i - nat_i
            rhs.append(nat_0)
            pg, p0 = e, 0.0
        else:
            sq = math.sqrt(terminal_weight)
            rows.append([sq * x for x in nat_g])            # sqrt(rho) (nat_n - target)
            rhs.append(sq * (float(target) - nat_0))
            nat_n = (np.array(nat_g), nat_0)
            break
        if step_map is None:
            c0, l0, gc, gl = (a00 * c0 + a01 * l0 + b0 * p0, a10 * c0 + a11 * l0 + b1 * p0,
                              [a00 * x + a01 * y + b0 * z for x, y, z in zip(gc, gl, pg)],
                              [a10 * x + a11 * y + b1 * z for x, y, z in zip(gc, gl, pg)])
        else:
            # s = (c - p_(i-1), L/(m H)), u = p_i - p_(i-1); the next state relative to p_i
            (m00, m01), (m10, m11) = np.asarray(step_map[i][0], float).tolist()
            g0, g1 = np.asarray(step_map[i][1], float).tolist()
            e0, e1 = np.asarray(step_map[i][2], float).tolist()
            x0, v0, u0 = c0 - q0, l0 / mh, p0 - q0
            xg = [x - y for x, y in zip(gc, qg)]
            vg = [y / mh for y in gl]
            ug = [x - y for x, y in zip(pg, qg)]
            xn0 = m00 * x0 + m01 * v0 + g0 * u0 + e0
            xng = [m00 * x + m01 * v + g0 * u for x, v, u in zip(xg, vg, ug)]
            vn0 = m10 * x0 + m11 * v0 + g1 * u0 + e1
            vng = [m10 * x + m11 * v + g1 * u for x, v, u in zip(xg, vg, ug)]
            c0, gc, l0, gl = p0 + xn0, [x + y for x, y in zip(pg, xng)], mh * vn0, [mh * v for v in vng]
        q0, qg = p0, pg
    R, q = np.array(rows), np.array(rhs)
    H = R.T @ R
    f = -R.T @ q
    # step bounds: u_i = p_i - p_(i-1) for i < n, and u_n = target - p_(n-1)
    D = np.zeros((n, nz))
    for i in range(nz):
        D[i, i] = 1.0
        if i > 0:
            D[i, i - 1] = -1.0
    D[n - 1, nz - 1] = -1.0
    off = np.zeros(n)
    off[n - 1] = float(target)   # D z + off = u
    lo = np.full(n, -1e9) if step_lo is None else np.asarray(step_lo, float)
    hi = np.full(n, 1e9) if step_hi is None else np.asarray(step_hi, float)
    hi_u, lo_u = hi - off, lo - off
    # constraint blocks (matrix, upper, lower) on z
    blocks = {"steps": (D[:nz], hi_u[:nz], lo_u[:nz]),          # steps 1..n-1
              "last": (D[nz:], hi_u[nz:], lo_u[nz:])}          # step n onto target
    if max_dev is not None:  # -max_dev <= d_i = R_i z - q_i <= max_dev, steps i < n
        blocks["dev"] = (R[:nz], q[:nz] + max_dev, q[:nz] - max_dev)
    tries = [("steps", "dev", "last"), ("steps", "dev"), ("steps",)] if max_dev is not None \
        else [("steps", "last"), ("steps",)]
    for names in tries:  # the last, the steps' own bounds, is always feasible
        parts = [blocks[b] for b in names]
        Ak = np.concatenate([p[0] for p in parts])
        z, _, flag, _ = daqp.solve(H, f, Ak, np.concatenate([p[1] for p in parts]),
                                   np.concatenate([p[2] for p in parts]), np.zeros(len(Ak), dtype=np.int32))
        if flag >= 1:
            break
    return np.asarray(z, float), float(nat_n[0] @ z + nat_n[1])
