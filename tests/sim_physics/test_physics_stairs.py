"""The stairs (session 11, docs/sim-mujoco.md "Physics, session 11 (stairs)"): the tread windows
along the heading and the foothold plan over them, against hand values and a brute-force search
walked by ALIP's own flow."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.physics import scenarios
from sim.physics.alip import G, alip_flow, alip_foothold
from sim.physics.cadence import stair_preview, tread_windows

MASS, HEIGHT = 31.0, 0.8
OMEGA = math.sqrt(G / HEIGHT)


def _two_treads():
    """An upper tread 0.4 m high for x in [0, 1), a lower one 0.3 m for [1, 1.4), ground beyond."""
    from sim.plan import StairStep, Terrain

    return Terrain.flat(1, 2, 0.0, stairs=(StairStep(0.0, 1.0, 0.0, 2.7, 0.4), StairStep(1.0, 1.4, 0.0, 2.7, 0.3)))


def test_tread_windows_are_the_treads_less_the_foot_and_the_nose_margin():
    terrain = _two_treads()
    # walking down from (0.5, 0.5): the upper tread with the whole 0.2 m foot on it (centre 0.1-0.9
    # m), the lower one from 0.16 m past its nose to 0.1 m before its edge (1.16-1.30 m), the
    # ground from 0.16 m past the last nose (1.56 m) on; 5 mm samples
    wins = tread_windows((0.5, 0.5), (1.0, 0.0), terrain, 0.16, 0.12, 0.10, -0.45, 1.5)
    assert len(wins) == 3
    for (a, b), (lo, hi) in zip(wins, [(-0.4, 0.4), (0.66, 0.80), (1.06, 1.5)]):
        assert lo - 1e-9 <= a <= lo + 0.005 + 1e-9 and hi - 0.005 - 1e-9 <= b <= hi + 1e-9
    # flat ground: one stretch, the whole range
    from sim.plan import Terrain

    assert tread_windows((0.5, 0.5), (1.0, 0.0), Terrain.flat(1, 2, 0.0), 0.16, 0.12, 0.10, -0.4, 0.6) == \
        [(-0.4, pytest.approx(0.6))]


def _natural_cost(p, x_rel, L, t_switch, T_step, T_aim, L_des, first=None):
    """The plan's cost walked step by step through ALIP's flow (independent of the QP's algebra):
    each step's own ALIP foothold from the state at its pivot switch (alip_foothold), then the
    flow over the step about the contact it took."""
    x_s, L_s = alip_flow(x_rel, L, t_switch, OMEGA, MASS, HEIGHT)  # at the switch onto step 1, from p_0 = 0
    prev, cost = 0.0, 0.0
    for i, p_i in enumerate(p):
        nat = prev + float(alip_foothold(x_s, L_s, 0.0, T_aim, L_des[i], OMEGA, MASS, HEIGHT))
        ref = first if (i == 0 and first is not None) else nat
        cost += (p_i - ref) ** 2
        # the state at the next switch, about the new contact p_i
        x_s, L_s = alip_flow(x_s - (p_i - prev), L_s, T_step, OMEGA, MASS, HEIGHT)
        prev = p_i
    return cost


@pytest.mark.parametrize("first", [None, 0.27])
def test_stair_preview_is_the_least_cost_of_a_brute_force_grid(first):
    T_step, T_aim, t_sw = 0.45, 0.40, 0.2
    x_rel, L = -0.03, MASS * HEIGHT * 0.45
    L_des = [MASS * HEIGHT * 0.35] * 2
    windows = [[(-0.2, 0.0), (0.20, 0.30)], [(0.20, 0.30), (0.60, 0.70)]]
    reach = (0.4, 0.5)
    z, cost = stair_preview(x_rel, L, t_sw, T_step, T_aim, L_des, windows, OMEGA, MASS, HEIGHT, reach, first)
    assert cost == pytest.approx(_natural_cost(z, x_rel, L, t_sw, T_step, T_aim, L_des, first), rel=1e-6, abs=1e-9)
    assert any(a - 1e-9 <= z[0] <= b + 1e-9 for a, b in windows[0])
    assert any(a - 1e-9 <= z[1] <= b + 1e-9 for a, b in windows[1])
    assert -reach[0] - 1e-9 <= z[0] <= reach[1] + 1e-9 and -reach[0] - 1e-9 <= z[1] - z[0] <= reach[1] + 1e-9
    best = math.inf
    grid = [np.arange(a, b + 1e-9, 0.002) for a, b in windows[0]], [np.arange(a, b + 1e-9, 0.002) for a, b in windows[1]]
    for p1 in np.concatenate(grid[0]):
        for p2 in np.concatenate(grid[1]):
            if -reach[0] <= p1 <= reach[1] and -reach[0] <= p2 - p1 <= reach[1]:
                best = min(best, _natural_cost((p1, p2), x_rel, L, t_sw, T_step, T_aim, L_des, first))
    assert cost <= best + 1e-9  # no grid point costs less...
    assert best - cost < 1e-3  # ...and the grid's best is within its resolution of the plan's
    # the treads matter: with one free window the plan is the natural footholds, cost 0
    free = [[(-1.0, 2.0)], [(-1.0, 2.0)]]
    z_free, c_free = stair_preview(x_rel, L, t_sw, T_step, T_aim, L_des, free, OMEGA, MASS, HEIGHT, (5.0, 5.0), first)
    assert c_free == pytest.approx(0.0, abs=1e-10) and cost > 1e-4
    if first is not None:
        assert z_free[0] == pytest.approx(first, abs=1e-6)


def test_stair_preview_without_a_reachable_tread_is_none():
    windows = [[(0.9, 1.0)], [(1.2, 1.3)]]  # step 1 beyond the 0.5 m reach
    assert stair_preview(0.0, 0.0, 0.1, 0.45, 0.4, [0.0, 0.0], windows, OMEGA, MASS, HEIGHT, (0.4, 0.5)) is None
    # every choice of windows is tried: the reachable one is taken
    z, _ = stair_preview(0.0, 0.0, 0.1, 0.45, 0.4, [0.0, 0.0], [[(0.9, 1.0), (0.1, 0.2)], [(0.3, 0.4)]], OMEGA,
                         MASS, HEIGHT, (0.4, 0.5))
    assert 0.1 - 1e-9 <= z[0] <= 0.2 + 1e-9 and 0.3 - 1e-9 <= z[1] <= 0.4 + 1e-9


@pytest.mark.parametrize("dz, vz", [(0.1, -0.3), (-0.1, 0.25), (0.1, 0.0), (0.0, -0.3)])
def test_alip_foothold_drop_ends_the_step_with_the_wanted_momentum(dz, vz):
    from sim.physics.cadence import alip_foothold_drop

    # at the switch (t_left 0): the CoM 0.08 m ahead of the old contact at height H, moving 0.4 m/s
    x, v, T, L_des = 0.08, 0.4, 0.4, MASS * HEIGHT * 0.3
    L = MASS * (HEIGHT * v - x * vz)  # a point mass's, about the old contact
    p = float(alip_foothold_drop(x, L, 0.0, T, L_des, OMEGA, MASS, HEIGHT, dz, vz))
    # independently: the point mass's momentum about the new contact (p ahead, dz lower), from its
    # position and velocity (L = m (z v - x vz) about a point), then ALIP's flow over the step
    L_new = MASS * ((HEIGHT + dz) * v - (x - p) * vz)
    _, L_end = alip_flow(x - p, L_new, T, OMEGA, MASS, HEIGHT)
    assert float(L_end) == pytest.approx(L_des, rel=1e-9)
    plain = float(alip_foothold(x, L, 0.0, T, L_des, OMEGA, MASS, HEIGHT))
    if dz == 0.0 and vz == 0.0:
        assert p == pytest.approx(plain)
    if dz == 0.0:  # a CoM still descending carries it away from the new foot: the foot goes nearer
        assert abs(p - x) < abs(plain - x)


def test_ground_ramp_is_the_box_average_of_the_treads_and_its_slope():
    from sim.physics.cadence import ground_ramp

    terrain = _two_treads()
    fw = np.array([1.0, 0.0])
    assert ground_ramp((0.5, 0.5), fw, terrain, 0.4, 0.2) == (pytest.approx(0.4), pytest.approx(0.0))
    # over the nose at x 1.0: half the window on each tread; the trapezoid rule's error on a step
    # is at most riser x spacing / (2 window) = 0.0025 m (reached with a sample on the nose)
    z, slope = ground_ramp((0.8, 0.5), fw, terrain, 0.4, 0.2)
    assert z == pytest.approx(0.35, abs=0.0025 + 1e-9) and slope == pytest.approx(-0.25)
    # the slope is the ramp's own: finite differences across the nose (one riser over one window)
    (za, _), (zb, _) = ground_ramp((0.85, 0.5), fw, terrain, 0.4, 0.0), ground_ramp((1.15, 0.5), fw, terrain, 0.4, 0.0)
    assert (zb - za) / 0.3 == pytest.approx(-0.1 / 0.4, abs=0.01)


def test_stair_plan_puts_every_planned_step_on_a_tread_down_to_the_third(cassie_xml):
    """Scenario 5 short with keyframe mode's setting, session 10's stairs fields and the treads'
    plan over two steps with ``alip_drop`` (docs/sim-mujoco.md, Physics, session 11 (stairs)):
    every step the plan placed has its target on one tread, the whole foot on it and the riser's
    nose 0.16 m behind clear (checked here on the terrain itself, 1 cm samples), the plan really
    moves steps, and Cassie steps down to the third tread (measured: 6.8 s, then it falls; the
    scenario's strict xfail stays).  Pinned steps keep psp's bound."""
    from sim.physics import scenarios
    from sim.physics.cadence import keyframe_cadence, simulate_cadence
    from sim.world import build_world

    cad = keyframe_cadence(tread_back=0.16, tread_front=0.12, terrain_apex=True, height_blend=True, stair_plan=2,
                           alip_drop=True)
    terrain, plan, _ = scenarios.build("stairs", short=True)
    r = simulate_cadence(build_world(terrain, cassie_xml), plan, cad, fps=5)
    m = r.metrics
    assert m["assist"] == "none" and m["qp_failures"] == 0 and m["collisions"] == 0
    planned = [td for td in r.touchdowns if "stair_shift" in td]
    assert len(planned) >= 8 and max(abs(td["stair_shift"]) for td in planned) > 0.05

    def on_one_tread(x, y):  # heading +x: the foot 0.1 m each way, no higher ground 0.16 behind / 0.12 ahead
        h = terrain.height_at(x, y)
        for u in np.arange(-0.16, 0.12 + 1e-9, 0.01):
            hu = terrain.height_at(x + u, y)
            if hu > h + 1e-6 or (abs(u) <= 0.1 and hu < h - 1e-6):
                return False
        return True
    for td in planned:
        assert on_one_tread(*td["target"]), td
    assert max(td["target"][0] for td in planned) > 2.81  # the third tread (2.81-3.21 m)
    assert m["foothold_correction_max"] <= cad.psp_bound


# -- session 13 (stairs13): psp's plan of the stair cell at Cassie's pace ---------------------------

#: the short plan's sagittal footholds by hand (treads 2.01-2.41, 2.41-2.81, 2.81-3.21 m at 0.3,
#: 0.2, 0.1 m; the ground from 3.21 m): 0.2 m steps on top from 1.21 m while the toe stays 0.1 m
#: short of the nose (1.81 + 0.1 <= 1.91), two footholds 0.17 and 0.27 m past each nose, 0.2 m
#: steps on the ground for 0.6 m, then psp's 0.2 m stop (both feet together)
_PACED_SHORT = [(1.21, 0.4), (1.41, 0.4), (1.61, 0.4), (1.81, 0.4), (2.18, 0.3), (2.28, 0.3), (2.58, 0.2),
                (2.68, 0.2), (2.98, 0.1), (3.08, 0.1), (3.38, 0.0), (3.58, 0.0), (3.78, 0.0), (3.98, 0.0), (3.98, 0.0)]


@pytest.mark.parametrize("short,pace", [(True, "cassie"), (False, "cassie"), (True, "cassie_quick")])
def test_paced_stairs_are_psps_own_plan_of_the_same_cell_two_footholds_a_tread(short, pace):
    """``build("stairs", pace="cassie")``: the default plan's stair cell (the same boxes), psp's
    plan on it (every transition recomputed by psp's transition map is viable, Theorem 3.1's
    checks, and the plan's touch-downs are the trajectory's), every foothold with the whole 0.2 m
    foot on one level at the foothold's own height (the terrain sampled every 1 cm), two footholds
    on each tread of the cell, and the short plan's footholds the hand-derived ones."""
    from psp.transition import transition

    terrain, plan, push = scenarios.build("stairs", short=short, pace=pace)
    default_terrain, default_plan, _ = scenarios.build("stairs", short=short)
    assert push is None and terrain.stairs == default_terrain.stairs
    traj = scenarios.paced_stairs_trajectory(terrain, short, pace)
    assert np.allclose(sorted(f.touchdown for f in plan.footholds), sorted(traj.foot_times))
    moving = [(s, a, n) for s, a, n in zip(traj.states, traj.actions, traj.states[1:]) if not (s.standing and a.c_stop)]
    assert len(moving) >= 13
    for s, a, n in moving:
        step = transition(s.v_apex, s.dy2, a.i_st.lateral_sign, a.d, a.dtheta, n.v_apex, a.dz_foot)
        assert bool(np.all(step.viable)), step.failed()
    feet = sorted((f for f in plan.footholds if f.touchdown > 0.0), key=lambda f: f.touchdown)
    for f in feet:
        x, y, z = f.position
        for u in np.arange(-0.1, 0.1 + 1e-9, 0.01):
            assert terrain.height_at(x + u, y) == pytest.approx(z, abs=1e-9), (f, u)
    for st in terrain.stairs:
        if st.x_max - st.x_min < 0.5:  # a tread
            on = [f.position[0] for f in feet if st.x_min <= f.position[0] < st.x_max]
            assert len(on) == 2 and on[1] - on[0] == pytest.approx(0.1)
    if short:
        assert [(round(f.position[0], 6), round(f.position[2], 6)) for f in feet] == _PACED_SHORT
        assert len(feet) > len([f for f in default_plan.footholds if f.touchdown > 0.0]) + 4
    else:  # down and up: the same cell's eight treads walked, ending 0.4 m up
        assert max(f.position[0] for f in feet) > 5.61 and feet[-1].position[2] == pytest.approx(0.4)



#: session 13's best setting on psp's stairs at Cassie's pace (docs/sim-mujoco.md, Physics, session
#: 13 (stairs at Cassie's pace)): keyframe mode, session 10's stairs fields, psp's footholds aimed at
#: psp's own times
PACED_STAIRS = dict(tread_back=0.16, tread_front=0.12, terrain_apex=True, height_blend=True, psp_delay=0.0)


@pytest.fixture(scope="module")
def paced_stairs_run(cassie_xml):
    """Scenario 5 short planned by psp at Cassie's pace, walked in :data:`PACED_STAIRS` (one run for
    the two tests below): (terrain, plan, cadence, run)."""
    from sim.physics.cadence import keyframe_cadence, simulate_cadence
    from sim.world import build_world

    terrain, plan, _ = scenarios.build("stairs", short=True, pace="cassie")
    cad = keyframe_cadence(**PACED_STAIRS)
    return terrain, plan, cad, simulate_cadence(build_world(terrain, cassie_xml), plan, cad, fps=5)


def test_paced_stairs_are_walked_down_all_four_risers(paced_stairs_run):
    """On psp's stairs at Cassie's pace the keyframe walker steps down all four risers: a foot
    touches down on the ground past the last nose (3.21 m; the default plan's best setting never
    passes the third tread, docs: 6.8 s), each psp foothold handled at most once, every claimed one
    within psp's bound and every other reported as released; no assistance, QP failure or
    collision.  Measured: it then falls on the ground at 7.70 s (the xfail below)."""
    terrain, plan, cad, r = paced_stairs_run
    m = r.metrics
    assert m["assist"] == "none" and m["qp_failures"] == 0 and m["collisions"] == 0
    nose = max(st.x_max for st in terrain.stairs)
    down = [td for td in r.touchdowns if td["actual"][0] > nose + 0.1]
    assert down and all(terrain.height_at(*td["actual"]) == 0.0 for td in down)
    handled = [tuple(td["psp"]) for td in r.touchdowns if "psp" in td] + \
        [tuple(td["released"]) for td in r.touchdowns if "released" in td]
    assert len(handled) == len(set(handled)) and len(handled) >= 8
    for td in r.touchdowns:
        if "psp" in td:
            assert td["correction_norm"] <= cad.psp_bound + 1e-9, td
    assert m["foothold_correction_max"] <= cad.psp_bound


@pytest.mark.xfail(strict=True, reason="session 13: psp's stairs at Cassie's pace are walked down all four "
                                       "risers, then Cassie runs away on the ground and falls (7.70 s); "
                                       "docs/sim-mujoco.md, Physics, session 13 (stairs at Cassie's pace)")
def test_paced_stairs_walked_without_a_fall(paced_stairs_run):
    """Issue 12's aim for scenario 5 short on psp's plan at Cassie's pace: no fall, every psp
    foothold stepped on within the bound or released (each reported once)."""
    from tests.sim_physics.walking import walked_every_psp_foothold

    _terrain, plan, cad, r = paced_stairs_run
    assert r.metrics["falls"] == 0, r.metrics["fall"]
    assert walked_every_psp_foothold(plan, r)
    assert r.metrics["foothold_correction_max"] <= cad.psp_bound
