"""The per-tick speed work (session 13, speed13) left the controller's numerics bit-identical.

The fast :meth:`sim.physics.osc.OSC.solve` against the plain one it replaced
(``osc_reference.ReferenceOSC``), tick by tick along a closed-loop run through double support,
a swing, a lifted stance foot and both QP variants (with and without the per-foot force rows,
``Gains.use_bias`` on and off); ``touching`` against a loop over MuJoCo's contacts; and
``angular_momentum_about`` against ``np.cross``.  Whole walks are compared by their trajectory
digests in ``bench/bench_physics_speed.py`` (docs/sim-mujoco.md, Physics, session 13).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from sim.plan import Terrain


def _touching_by_loop(d, osc) -> dict:
    """Which feet have a contact, read one ``d.contact[i]`` at a time (the plain way)."""
    out = {s: False for s in osc.foot_geom}
    for i in range(d.ncon):
        c = d.contact[i]
        for s, fg in osc.foot_geom.items():
            if int(c.geom1) == fg or int(c.geom2) == fg:
                out[s] = True
    return out


def test_fast_solve_equals_the_plain_one_bit_for_bit(cassie_xml):
    import mujoco

    from sim.cassie import initial_qpos
    from sim.physics.cadence import SETTLE_GAINS
    from sim.physics.gains import Gains
    from sim.physics.osc import OSC
    from sim.world import build_world
    from tests.sim_physics.osc_reference import ReferenceOSC

    world = build_world(Terrain.flat(1, 2, 0.0), cassie_xml)
    m = world.model
    variants = (Gains(), dataclasses.replace(SETTLE_GAINS, fz_min_foot=70.0, use_bias=True, swing_rigid=True))
    for gains in variants:
        d = mujoco.MjData(m)
        d.qpos[:] = initial_qpos(world, np.array([1.0, 1.0, 0.0]), 0.3)
        mujoco.mj_forward(m, d)
        fast, plain = OSC(m, world.home_qpos, gains), ReferenceOSC(m, world.home_qpos, gains)
        com0 = d.subtree_com[world.pelvis_body].copy()
        sole0 = d.site_xpos[world.sole_sites["left"]].copy()
        seen = set()
        for tick in range(600):
            mujoco.mj_step1(m, d)
            touching = fast.touching(d)
            assert touching == _touching_by_loop(d, fast)
            ref = {"com": com0 + np.array([0.02 * np.sin(tick / 50), 0.01, -0.03]), "com_vel": np.zeros(3),
                   "com_acc": np.zeros(3), "yaw": 0.3, "yaw_rate": 0.1, "touching": touching, "swing": None,
                   "stance": {"left": 1.0, "right": 1.0}}
            if 200 <= tick < 400:  # the left foot swings up
                lift = min((tick - 200) / 100, 1.0)
                ref["stance"] = {"left": 0.0, "right": 1.0}
                ref["swing"] = ("left", sole0 + np.array([0.0, 0.0, 0.04 * lift]), np.array([0.0, 0.0, 0.4]),
                                np.zeros(3), 0.3)
            elif tick >= 400:  # ... and is a light stance foot again, touching or not
                ref["stance"] = {"left": 0.3, "right": 1.0}
            seen.add((ref["swing"] is None, touching["left"], ref["stance"]["left"]))
            u_fast = fast.solve(d, ref).copy()
            u_plain = plain.solve(d, ref).copy()
            assert np.array_equal(u_fast, u_plain), f"tick {tick}: u differs by {np.abs(u_fast - u_plain).max()}"
            assert np.array_equal(fast.last_f, plain.last_f) and fast.last_flag == plain.last_flag
            assert np.array_equal(fast.last_qdd, plain.reference_qdd)
            d.ctrl[:] = u_fast
            mujoco.mj_step2(m, d)
            mujoco.mj_step(m, d)
        # the run went through double support, the swing and a light stance foot
        assert {s for s in seen if s[0] and s[2] == 1.0} and {s for s in seen if not s[0]}
        assert {s for s in seen if s[2] == 0.3}
        assert fast.failures == plain.failures == 0


def test_angular_momentum_about_equals_the_np_cross_form_bit_for_bit():
    from sim.physics.alip import angular_momentum_about

    rng = np.random.default_rng(13)
    for _ in range(2000):
        point, com, vel, L_com = (rng.normal(size=3) * s for s in (0.5, 1.0, 0.7, 3.0))
        mass = float(rng.uniform(20.0, 40.0))
        Lp = L_com + mass * np.cross(com - point, vel)
        assert np.array_equal(angular_momentum_about(point, com, vel, L_com, mass), np.array([Lp[1], -Lp[0]]))


def test_the_osc_linear_solve_equals_numpys_and_refuses_a_singular_matrix():
    """osc._solve (LAPACK's gesv without np.linalg.solve's checks) gives np.linalg.solve's bits on
    a regular system, and raises LinAlgError, as np.linalg.solve does, on a singular one (the bare
    gufunc would answer NaNs that would flow into the QP and the torques)."""
    import pytest

    from sim.physics.osc import _solve

    rng = np.random.default_rng(7)
    a, b = rng.standard_normal((6, 6)), rng.standard_normal((6, 3))
    assert np.array_equal(_solve(a, b), np.linalg.solve(a, b))
    singular = a.copy()
    singular[5] = singular[0] + singular[1]
    singular[:, 4] = 0.0
    with pytest.raises(np.linalg.LinAlgError):
        np.linalg.solve(singular, b)
    with pytest.raises(np.linalg.LinAlgError), np.errstate(invalid="ignore", divide="ignore"):
        _solve(singular, b)
