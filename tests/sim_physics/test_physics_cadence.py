"""The cadence walker (sim/physics/cadence.py): a psp walk under honest physics without a fall."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from psp.trajectory import plan as psp_plan
from sim.motion_plan import motion_plan
from sim.physics.cadence import Cadence, smoothed_velocity
from sim.physics.scenarios import alternating_actions
from sim.physics.walker import simulate
from sim.plan import Terrain
from sim.world import build_world
from tests.sim_physics.walking import keyframe_walk, stood_at_rest


def test_smoothed_velocity_of_a_uniform_motion_is_its_speed():
    times = np.linspace(0.0, 4.0, 41)
    com = np.stack([0.3 * times, -0.1 * times, np.full_like(times, 0.8)], axis=1)
    v = smoothed_velocity(times, com, np.array([1.0, 2.0, 3.0]), 1.2)
    assert v == pytest.approx(np.array([[0.3, -0.1]] * 3))
    # at the plan's end the window is clamped: the CoM stands still after it
    assert smoothed_velocity(times, com, np.array([4.6]), 1.2) == pytest.approx(np.zeros((1, 2)))


def test_cadence_walks_two_psp_steps_without_a_fall(cassie_xml):
    rows = [("none", "large", "flat", False)] * 2 + [("none", "small", "flat", True)]
    plan = motion_plan(psp_plan(alternating_actions(rows), x=1.0, y=1.35, yaw=0.0, z_foot=0.0))
    r = simulate(build_world(Terrain.flat(1, 2, 0.0), cassie_xml), plan, fps=5, gait="cadence")
    m = r.metrics
    assert m["falls"] == 0 and m["completed"], m["fall"]
    assert m["assist"] == "none" and m["qp_failures"] == 0 and m["collisions"] == 0
    # about three of its own steps per psp step, every one on MuJoCo's contact
    t_plan = float(plan.times[-1] - plan.times[0])
    assert m["steps_taken"] >= int(t_plan / (Cadence().T_ss + Cadence().T_ds + 0.1))
    assert m["late_touchdowns"] == 0
    # in steady walking no step limit is the active constraint (the counters fire in
    # test_step_limit_counters_fire_and_name_the_limit)
    assert m["width_clips"] == 0 and m["reach_clips"] == 0
    # it went where psp's CoM went (measured, not a threshold of the issue: see docs)
    assert abs(r.com[-1][0] - plan.com_pos[-1][0]) < 0.3


def test_psp_footholds_go_to_the_own_step_nearest_in_time():
    """PspFootholds hands each psp foothold to the first own step of its foot landing within
    the window of its time, skips one whose time has passed, and is done when none is left."""
    from sim.physics.cadence import PspFootholds

    rows = [("none", "large", "flat", False)] * 2 + [("none", "small", "flat", True)]
    plan = motion_plan(psp_plan(alternating_actions(rows), x=1.0, y=1.35, yaw=0.0, z_foot=0.0))
    seq = {f: plan.foot_sequence(f) for f in ("left", "right")}
    pf = PspFootholds(plan, 0.4)
    r1 = seq["right"][1]
    assert pf.peek("right", r1.touchdown - 0.5) is None  # too early: a step on the way
    got = pf.claim("right", r1.touchdown + 0.3)
    assert got is not None and got.psp == ("right", 1) and got.position == pytest.approx(r1.position)
    assert pf.peek("right", r1.touchdown + 0.3) is None or pf.peek("right", r1.touchdown + 0.3).psp != ("right", 1)
    # the left's first foothold is missed by a step that lands long after it: skipped, the next taken
    l2 = seq["left"][2]
    got = pf.claim("left", l2.touchdown)
    assert got is not None and got.psp == ("left", 2)
    assert all(st.psp != ("left", 1) for st in pf.pending["left"])
    for f in ("left", "right"):
        while pf.pending[f]:
            assert pf.claim(f, pf.pending[f][0].time) is not None
    assert pf.done()


def test_psp_goal_drops_psp_sway_across_the_heading_only():
    """A CoM walking at 0.3 m/s along a heading of 30 degrees while swaying +-8 cm across it
    with a 2.4 s period: averaged over one period across the heading (the integral of a sine
    over its period is 0), the goal is the straight line and the velocity the walking speed;
    along the heading a 1.2 s window leaves the uniform motion unchanged."""
    from sim.physics.cadence import psp_goal

    yaw = math.radians(30.0)
    fw, nl = np.array([math.cos(yaw), math.sin(yaw)]), np.array([-math.sin(yaw), math.cos(yaw)])
    times = np.linspace(0.0, 12.0, 1201)
    s, y = 0.3 * times, 0.08 * np.sin(2 * math.pi * times / 2.4)
    com = np.column_stack([s * fw[0] + y * nl[0], s * fw[1] + y * nl[1], np.full_like(times, 0.8)])
    grid = np.array([3.0, 4.1, 6.55, 8.0])
    v, goal = psp_goal(times, com, np.full(grid.size, yaw), grid, 1.2, 2.4)
    assert v @ fw == pytest.approx(np.full(grid.size, 0.3), abs=1e-6)
    assert v @ nl == pytest.approx(np.zeros(grid.size), abs=1e-3)
    assert goal @ fw == pytest.approx(0.3 * grid, abs=1e-6)
    assert goal @ nl == pytest.approx(np.zeros(grid.size), abs=1e-3)
    # session 5's window (1.2 s across as well) kept the sway: sinc(1/2) = 2/pi of it
    _, goal_old = psp_goal(times, com, np.full(grid.size, yaw), grid, 1.2, 1.2)
    sway = 0.08 * np.sin(2 * math.pi * grid / 2.4)
    assert goal_old @ nl == pytest.approx(2 / math.pi * sway, abs=2e-3)


def test_step_limit_counters_fire_and_name_the_limit(cassie_xml):
    """``width_clips`` counts the steps whose ALIP foothold the width limits clipped: with a
    0.2 m ``max_width`` (ALIP asks for 0.3-0.4 m at this cadence) it fires, every counted step's
    raw lateral foothold is beyond the limit it names, and every other step's within both."""
    from sim.physics.cadence import simulate_cadence

    rows = [("none", "large", "flat", False)] * 2 + [("none", "small", "flat", True)]
    plan = motion_plan(psp_plan(alternating_actions(rows), x=1.0, y=1.35, yaw=0.0, z_foot=0.0))
    r = simulate_cadence(build_world(Terrain.flat(1, 2, 0.0), cassie_xml), plan, Cadence(max_width=0.2), fps=5)
    m = r.metrics
    wide = [td for td in r.touchdowns if "wide" in td["clip"]]
    narrow = [td for td in r.touchdowns if "narrow" in td["clip"]]
    assert len(wide) >= 1
    # the counter against the raw footholds and the limits themselves (not the clip names it
    # is computed from): a step is clipped when its raw width lies outside [min_width, 0.2]
    outside = [td for td in r.touchdowns if not Cadence().min_width <= td["raw"][1] <= 0.2]
    assert m["width_clips"] == len(outside)
    assert all(td["raw"][1] > 0.2 for td in wide)
    assert all(td["raw"][1] < Cadence().min_width for td in narrow)
    assert all(Cadence().min_width <= td["raw"][1] <= 0.2 for td in r.touchdowns if not td["clip"])


def test_cadence_walks_stop_and_restart_short(cassie_xml):
    """Scenario 4 short (three psp steps, a stop, three more, a stop) under honest physics: the
    cadence walker's lateral loop held (until session 6 its CoM ran away sideways from 9.5 s and
    it fell at 10.86 s; docs/sim-mujoco.md, Physics, session 6), no step-width limit active."""
    from sim.physics import scenarios

    terrain, plan, push = scenarios.build("stop_restart", short=True)
    r = simulate(build_world(terrain, cassie_xml), plan, push=push, fps=5, gait="cadence")
    m = r.metrics
    assert m["falls"] == 0 and m["completed"], m["fall"]
    assert m["assist"] == "none" and m["qp_failures"] == 0 and m["collisions"] == 0
    assert m["width_clips"] == 0 and m["late_touchdowns"] == 0


def _nearest_feasible_by_grid(q, n, c, e, bound, min_width):
    """Reference for keyframe_foothold sharing no code with it: the nearest of ~60 000 points of
    a polar grid of the disc |p - n| <= bound that keep (p - c) . e >= min_width, or None."""
    r = np.linspace(0.0, bound, 121)
    a = np.linspace(-math.pi, math.pi, 500, endpoint=False)
    R, A = np.meshgrid(r, a)
    P = np.stack([n[0] + R * np.cos(A), n[1] + R * np.sin(A)], axis=-1).reshape(-1, 2)
    P = P[(P - c) @ e >= min_width]
    if len(P) == 0:
        return None
    return P[np.argmin(np.hypot(*(P - q).T))]


def test_keyframe_foothold_keeps_the_bound_and_the_no_crossing_line_together():
    """The session-5/6 defect: the no-crossing push came after the bound, so a step was reported
    (and applied) up to 0.347 m from psp's foothold with a 0.08 m bound.  By hand: stance at the
    origin, outwards +y, psp's foothold (0, 0.05) is 0.05 m inside the 0.10 m line; ALIP wants
    (0.3, 0.10).  The old order gave (0.0789, 0.10), 0.093 m from psp's; the nearest point within
    both limits is on the chord y = 0.10 at x = sqrt(0.08^2 - 0.05^2) = 0.06245, 0.08 m away."""
    from sim.physics.cadence import keyframe_foothold

    c, e = np.zeros(2), np.array([0.0, 1.0])
    xy, ok = keyframe_foothold((0.3, 0.10), (0.0, 0.05), c, e, 0.08, 0.10)
    assert ok
    assert xy == pytest.approx([math.sqrt(0.08 ** 2 - 0.05 ** 2), 0.10], abs=1e-9)
    assert math.hypot(xy[0], xy[1] - 0.05) == pytest.approx(0.08, abs=1e-9)
    # within the bound and outside the line: unchanged
    xy, ok = keyframe_foothold((0.02, 0.27), (0.0, 0.24), c, e, 0.08, 0.10)
    assert ok and xy == pytest.approx([0.02, 0.27], abs=1e-12)
    # far off and well outside the line: the bound's circle, towards ALIP's foothold
    xy, ok = keyframe_foothold((0.0, 0.44), (0.0, 0.24), c, e, 0.08, 0.10)
    assert ok and xy == pytest.approx([0.0, 0.32], abs=1e-12)
    # psp's foothold 0.10 m inside the line (on the stance foot): no step within 0.08 m of it
    # keeps the feet apart, the step is released rather than reported within a bound it broke
    xy, ok = keyframe_foothold((0.1, 0.2), (0.0, 0.0), c, e, 0.08, 0.10)
    assert not ok and xy is None


def test_keyframe_foothold_is_the_nearest_feasible_point_of_a_grid_search():
    """Against a brute-force grid (1 mm radial, 0.72 degree), over random headings, stance
    contacts, psp footholds and ALIP footholds around them (seeded)."""
    from sim.physics.cadence import keyframe_foothold

    rng = np.random.default_rng(12)
    bound, min_width = 0.08, 0.10
    released = 0
    for _ in range(40):
        yaw = rng.uniform(-math.pi, math.pi)
        e = np.array([-math.sin(yaw), math.cos(yaw)])
        c = rng.uniform(-1.0, 1.0, 2)
        n = c + rng.uniform(-0.1, 0.3) * e + rng.uniform(-0.2, 0.2) * np.array([e[1], -e[0]])
        q = n + rng.uniform(-0.3, 0.3, 2)
        if (q - c) @ e < min_width:  # ALIP's foothold comes after the width limit
            q = q + (min_width - (q - c) @ e) * e
        xy, ok = keyframe_foothold(q, n, c, e, bound, min_width)
        ref = _nearest_feasible_by_grid(q, n, c, e, bound, min_width)
        if ref is None:
            assert not ok
            released += 1
            continue
        assert ok
        assert np.hypot(*(xy - n)) <= bound + 1e-9
        assert (xy - c) @ e >= min_width - 1e-9
        # no grid point is nearer ALIP's foothold (up to the grid's resolution)
        assert np.hypot(*(xy - q)) <= np.hypot(*(ref - q)) + 1e-9
        assert np.hypot(*(xy - ref)) < 0.01
    assert 0 < released < 40  # both branches exercised


def test_keyframe_mode_reports_the_correction_it_applied_and_releases_the_rest(cassie_xml):
    """In the walking loop (keyframe mode): every step pinned to psp's foothold is reported
    within the 0.08 m bound (session 6 reported 0.347 m: the no-crossing push came after the
    bound), and the release counter fires.  To make it fire, ``min_width`` 0.35 m: psp's
    footholds are ~0.24 m apart, so with the stance foot near psp's one of them lies more than the
    bound inside the no-crossing line.  (This run falls at 2.9 s; its subject is the report.)"""
    from sim.physics.cadence import simulate_cadence

    rows = [("none", "large", "flat", False)] * 2 + [("none", "small", "flat", True)]
    plan = motion_plan(psp_plan(alternating_actions(rows), x=1.0, y=1.35, yaw=0.0, z_foot=0.0))
    cad = Cadence(keyframes=True, min_width=0.35)
    r = simulate_cadence(build_world(Terrain.flat(1, 2, 0.0), cassie_xml), plan, cad, fps=5)
    m = r.metrics
    pinned = [td for td in r.touchdowns if "psp" in td]
    released = [td for td in r.touchdowns if "released" in td]
    assert pinned and released
    assert m["keyframes_released"] == len(released)
    # the reported maximum is the largest distance between a pinned step's swing target and
    # psp's foothold, recomputed here from the touch-downs' own coordinates
    largest = max(math.hypot(td["target"][0] - td["planned"][0], td["target"][1] - td["planned"][1])
                  for td in pinned)
    assert m["foothold_correction_max"] == pytest.approx(largest, abs=2e-4)
    assert m["foothold_correction_max"] <= cad.psp_bound
    for td in pinned:
        # the reported correction is where the swing was sent, less psp's foothold
        assert [td["target"][k] - td["planned"][k] for k in range(2)] == pytest.approx(td["correction"], abs=2e-4)
        assert td["correction_norm"] <= cad.psp_bound
        assert math.hypot(*td["correction"]) == pytest.approx(td["correction_norm"], abs=1e-4)
    # a released step is not counted as psp's: its foothold stays unmatched
    claimed = {tuple(td["psp"]) for td in pinned}
    assert all(tuple(td["released"]) not in claimed for td in released)
    assert m["footholds_unmatched"] >= len(released) and not m["completed"]


def _alip_as_step_map(T: float, omega: float):
    """ALIP's step-to-step map written as an identified one (sim.physics.stepmap's coordinates:
    lateral mirrored, so both its rows change sign there; no intercepts)."""
    from sim.physics.stepmap import AxisFit, StepMap, alip_axis_map

    M, G, _ = alip_axis_map(T, omega)
    sag = tuple(tuple(float(v) for v in (M[r, 0], M[r, 1], G[r], 0.0, 0.0)) for r in range(2))
    lat = tuple(tuple(-v for v in row[:3]) + (0.0, 0.0) for row in sag)
    zero = ((0.0,) * 5,) * 2
    return StepMap(AxisFit(sag, zero, (0.0, 0.0), (1.0, 1.0), 10), AxisFit(lat, zero, (0.0, 0.0), (1.0, 1.0), 10))


def test_next_foothold_through_alip_written_as_a_map_is_alips_flow():
    """:func:`next_foothold` has two paths, ALIP's flow and an identified step map; with ALIP's
    own map as the identified one they must agree (a round trip through stepmap's mirrored
    coordinates), for both swing feet and a turned heading; and a CoM at rest over the new
    contact that should leave the next step with momentum k S d steps back by d (hand-derived
    from L_end = C L + k S (c - p))."""
    from sim.physics.cadence import next_foothold

    mass, h = 31.0, 0.8
    w = math.sqrt(9.81 / h)
    T, T_aim = 0.4, 0.35
    sm = _alip_as_step_map(T, w)
    rng = np.random.default_rng(3)
    for yaw in (0.0, 0.7, -2.0):
        fw = np.array([math.cos(yaw), math.sin(yaw)])
        nl = np.array([-fw[1], fw[0]])
        for foot, side in (("left", 1.0), ("right", -1.0)):
            for _ in range(5):
                x_sw, u = rng.normal(0, 0.15, 2), rng.normal(0, 0.3, 2)
                L_sw, L_des = rng.normal(0, 10.0, 2), rng.normal(0, 10.0, 2)
                a = next_foothold(x_sw, L_sw, u, L_des, T, T_aim, fw, nl, side, w, mass, h)
                b = next_foothold(x_sw, L_sw, u, L_des, T, T_aim, fw, nl, side, w, mass, h, sm, foot)
                assert a == pytest.approx(b, abs=1e-9)
    # at rest over the new contact (x_sw = u, L = 0), aiming at momentum k S d along the heading
    k, S = mass * h * w, math.sinh(w * T_aim)
    fw, nl = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    d = 0.12
    ahead, out = next_foothold([0.3, 0.2], [0.0, 0.0], [0.3, 0.2], [k * S * d, 0.0], T, T_aim, fw, nl, 1.0, w, mass, h)
    assert ahead == pytest.approx(-d) and out == pytest.approx(0.0)


def test_release_next_fires_and_leaves_the_released_footholds_unmatched(cassie_xml):
    """``Cadence.release_next`` in the walking loop: with a margin of -1 m every prediction lies
    "outside" the limits, so every step aimed at a psp foothold is released with reason "next",
    is counted in ``keyframes_released_next``, and its foothold stays unmatched (the counter
    can fire; with margin 0 it fires only on a real out-of-range prediction)."""
    from sim.physics.cadence import simulate_cadence

    rows = [("none", "large", "flat", False)] * 2 + [("none", "small", "flat", True)]
    plan = motion_plan(psp_plan(alternating_actions(rows), x=1.0, y=1.35, yaw=0.0, z_foot=0.0))
    cad = Cadence(keyframes=True, release_next=True, release_margin=-1.0)
    r = simulate_cadence(build_world(Terrain.flat(1, 2, 0.0), cassie_xml), plan, cad, fps=5)
    m = r.metrics
    released = [td for td in r.touchdowns if "released" in td]
    assert released and not any("psp" in td for td in r.touchdowns)
    assert all(td["release_reason"] == "next" and len(td["release_pred"]) == 2 for td in released)
    assert m["keyframes_released_next"] == m["keyframes_released"] == len(released)
    assert m["footholds_unmatched"] == m["steps_planned"] and not m["completed"]


def test_release_limit_names_the_broken_limit_and_the_turn_back_against_hand_values():
    """``release_limit`` (session 11): a predicted next foothold (ahead, outwards) beyond a step
    limit by more than ``release_margin`` names that limit (``_clip_name``), whatever
    ``release_back``; inside the limits it is "back" exactly when ``release_back`` is set and the
    prediction lies more than that far behind the pinned foothold, else ""."""
    from sim.physics.cadence import release_limit

    cad = Cadence(release_margin=0.1)  # max_ahead 0.5, max_behind 0.4, widths 0.10-0.45
    assert release_limit((0.2, 0.25), cad) == ""
    assert release_limit((-0.36, 0.25), cad) == ""          # behind, but within max_behind + margin
    assert release_limit((-0.51, 0.25), cad) == "behind"
    assert release_limit((0.2, -0.01), cad) == "narrow"     # 0.10 - 0.1 = 0.0 is the edge
    back = dataclasses.replace(cad, release_back=0.2)
    assert release_limit((-0.36, 0.25), back) == "back"
    assert release_limit((-0.19, 0.25), back) == ""
    assert release_limit((-0.21, 0.25), back) == "back"
    assert release_limit((-0.51, 0.25), back) == "behind"   # a step limit is named first
    assert release_limit((0.61, 0.25), back) == "ahead"
    assert release_limit((-0.01, 0.25), dataclasses.replace(cad, release_back=0.0)) == "back"


def test_release_back_fires_in_the_walking_loop_and_reports_the_turn_back(cassie_xml):
    """``Cadence.release_back`` in the walking loop: with the step limits' margin at 10 m none
    fires, and with ``release_back`` -10 m every prediction lies "behind" (less than 10 m
    ahead), so every step aimed at a psp foothold is released with reason "next" and limit
    "back", its prediction recorded, and its foothold stays unmatched."""
    from sim.physics.cadence import simulate_cadence

    rows = [("none", "large", "flat", False)] * 2 + [("none", "small", "flat", True)]
    plan = motion_plan(psp_plan(alternating_actions(rows), x=1.0, y=1.35, yaw=0.0, z_foot=0.0))
    cad = Cadence(keyframes=True, release_next=True, release_margin=10.0, release_back=-10.0)
    r = simulate_cadence(build_world(Terrain.flat(1, 2, 0.0), cassie_xml), plan, cad, fps=5)
    released = [td for td in r.touchdowns if "released" in td]
    assert released and not any("psp" in td for td in r.touchdowns)
    assert all(td["release_reason"] == "next" and td["release_limit"] == "back" and td["release_pred"][0] < 10.0
               for td in released)
    assert r.metrics["keyframes_released_next"] == len(released)
    assert r.metrics["footholds_unmatched"] == r.metrics["steps_planned"]


def test_retime_moves_a_pinned_step_towards_psps_time_within_its_bound(cassie_xml):
    """``Cadence.retime``: every single support stays within its bounds; a step aimed at
    psp's foothold takes the single support that lands it at psp's touch-down time, clipped to
    that bound (hand-derived from its recorded start), and at least one step is really retimed
    (the option can act)."""
    from sim.physics.cadence import simulate_cadence

    rows = [("none", "large", "flat", False)] * 2 + [("none", "small", "flat", True)]
    plan = motion_plan(psp_plan(alternating_actions(rows), x=1.0, y=1.35, yaw=0.0, z_foot=0.0))
    cad = Cadence(keyframes=True, retime=(0.04, 0.08))
    lo, hi = cad.T_ss - cad.retime[0], cad.T_ss + cad.retime[1]
    r = simulate_cadence(build_world(Terrain.flat(1, 2, 0.0), cassie_xml), plan, cad, fps=5)
    tds = r.touchdowns
    assert tds and all(lo - 1e-9 <= td["single_support"] <= hi + 1e-9 for td in tds)
    pinned = [td for td in tds if "psp" in td]
    assert pinned
    for td in pinned:
        want = float(np.clip(td["planned_time"] - td["swing_start"], lo, hi))
        assert td["single_support"] == pytest.approx(want, abs=1e-3)
    assert any(abs(td["single_support"] - cad.T_ss) > 0.01 for td in tds)


@pytest.mark.parametrize("name, released", [("straight", 1), ("stop_restart", 3)])
def test_keyframe_setting_walks_straight_and_stop_restart_short_without_a_fall(cassie_xml, name, released):
    """Keyframe mode's one setting (``keyframe_cadence``, session 10: session 9's scenario-4
    setting with a 0.35 s single support and psp's footholds aimed at 0.2 s after psp's times) walks scenarios 2 and 4 short without a fall, where
    session 9 needed a different swing weight for each (docs/sim-mujoco.md, Physics, session 10).
    It is not *completed*: the released footholds stay unmatched (``released`` of them, measured;
    more is a regression), and every unmatched foothold is a reported release."""
    from sim.physics import scenarios
    from sim.physics.cadence import keyframe_cadence

    cad = keyframe_cadence()
    terrain, plan, _ = scenarios.build(name, short=True)
    _r, m = keyframe_walk(cassie_xml, terrain, plan, cad)  # the whole plan walked, no fall
    assert m["footholds_unmatched"] == m["keyframes_released"] == m["keyframes_released_next"]
    assert m["footholds_unmatched"] <= released


@pytest.mark.parametrize("name, released", [("straight", 3), ("turns", 5), ("stop_restart", 4)])
def test_stand11_walks_and_stands_in_scenarios_2_3_4_short_without_a_fall(cassie_xml, name, released):
    """Session 10's keyframe setting with session 11's stop and stand (``STAND11``: the swing
    weight 35 and session 10's stand under session 11's stop rule, the capture point inside the
    polygon the floored centre of pressure can reach) walks scenarios 2, 3 and 4 short without a
    fall and stands after each to the run's end (docs/sim-mujoco.md, Physics, session 11 (the stop
    and the stand)).  Not *completed*: ``released`` footholds released (measured; more is a
    regression)."""
    from sim.physics import scenarios
    from sim.physics.cadence import SESSION10_KEYFRAME, STAND11, keyframe_cadence

    cad = keyframe_cadence(**SESSION10_KEYFRAME, **STAND11)
    terrain, plan, _ = scenarios.build(name, short=True)
    r, m = keyframe_walk(cassie_xml, terrain, plan, cad)
    assert m["footholds_unmatched"] == m["keyframes_released"]
    assert m["footholds_unmatched"] <= released
    # ...then it stood: no step for 2 s or more to the run's end, at rest, between its feet (the
    # last touch-down of each foot)
    assert r.touchdowns[-1]["time"] >= float(plan.times[-1]) - 0.5
    stood_at_rest(r)


def test_keyframe_setting_walks_the_turns_short_and_stands_without_a_fall(cassie_xml):
    """Keyframe mode's one setting since session 11 (``release_back`` 0.28 m) walks scenario 3
    short and stands to the run's end without a fall, where session 10's setting tripped at
    8.44 s (docs/sim-mujoco.md, Physics, session 11: two of its releases are "back"); since
    session 12 with :data:`sim.physics.cadence.STAND12`'s stop and stand (Physics, session 12).  Not
    completed: 5 of psp's 10 footholds are released (measured; more is a regression), one of
    them for crossing, so here the releases are not all "next"; every one is reported and every
    psp foothold is stepped on or released exactly once."""
    from sim.physics import scenarios
    from sim.physics.cadence import keyframe_cadence

    cad = keyframe_cadence()
    terrain, plan, _ = scenarios.build("turns", short=True)
    r, m = keyframe_walk(cassie_xml, terrain, plan, cad)
    assert m["footholds_unmatched"] == m["keyframes_released"] <= 5
    # session 12 (STAND12 in the default): the first stop steps after psp's last foothold are
    # ALIP's walking steps (``stop_settle``), then Cassie stands 2 s or more to the run's end, at
    # rest between its feet (measured: two ALIP stop steps, then a capture step, feet 0.56 m apart)
    stops = [td["stop"] for td in r.touchdowns if "stop" in td]
    assert len(stops) >= cad.stop_settle == 2 and stops[:2] == ["alip", "alip"]
    stood_at_rest(r)


def test_walk_gains_take_the_swing_weight_and_nothing_else():
    from sim.physics.cadence import WALK_GAINS, walk_gains

    assert walk_gains(Cadence()) is WALK_GAINS
    g = walk_gains(Cadence(swing_w=50.0))
    assert g.swing_w == 50.0 and WALK_GAINS.swing_w == 20.0
    assert dataclasses.replace(g, swing_w=WALK_GAINS.swing_w) == WALK_GAINS
    g = walk_gains(Cadence(swing_rigid=True))
    assert g.swing_rigid and not WALK_GAINS.swing_rigid
    assert dataclasses.replace(g, swing_rigid=False) == WALK_GAINS


def test_replan_quintic_meets_its_end_conditions_and_keeps_a_minimum_jerk_curve():
    """:func:`replan_quintic` (Cadence.swing_replan): from any state it ends at rest on the goal
    after T (checked by evaluating at T), its derivatives are those of its own position (finite
    differences), and replanning every tick from a point of walker.swing_curve's minimum-jerk
    travel to the same target stays on that curve (the min-jerk blend is such a quintic)."""
    from sim.physics.cadence import replan_quintic
    from sim.physics.gains import Gains
    from sim.physics.walker import swing_curve

    p0, v0, a0, goal = np.array([0.1, -0.2]), np.array([1.5, -0.4]), np.array([-20.0, 7.0]), np.array([0.6, 0.3])
    T = 0.17
    pe, ve, ae = replan_quintic(p0, v0, a0, goal, T, T)
    assert np.allclose(pe, goal, atol=1e-12) and np.allclose(ve, 0, atol=1e-10) and np.allclose(ae, 0, atol=1e-8)
    p00, v00, a00 = replan_quintic(p0, v0, a0, goal, T, 0.0)
    assert np.allclose(p00, p0) and np.allclose(v00, v0) and np.allclose(a00, a0)
    h = 1e-6
    for s in (0.03, 0.09, 0.15):
        pm, vm, _ = replan_quintic(p0, v0, a0, goal, T, s - h)
        pp, vp, _ = replan_quintic(p0, v0, a0, goal, T, s + h)
        _, v, a = replan_quintic(p0, v0, a0, goal, T, s)
        assert np.allclose((pp - pm) / (2 * h), v, atol=1e-5) and np.allclose((vp - vm) / (2 * h), a, atol=1e-3)
    # the walker's travel (Gains.swing_travel of WALK_GAINS) replanned each 1 ms tick, constant target
    g = Gains(swing_travel=(0.05, 0.9))
    Tsw, dt = 0.3, 1e-3
    a_pt, b_pt = np.array([0.0, 0.1, 0.0]), np.array([0.45, 0.35, 0.0])
    state, t_prev = None, 0.0
    worst = 0.0
    for i in range(int(0.9 * Tsw / dt) + 1):
        t = i * dt
        p, v, _, _ = swing_curve(a_pt, b_pt, 0.08, t / Tsw, Tsw, g)
        if state is None or t <= g.swing_travel[0] * Tsw:
            state = (a_pt[:2].copy(), np.zeros(2), np.zeros(2))
        else:
            state = replan_quintic(*state, b_pt[:2], max(g.swing_travel[1] * Tsw - t_prev, 1e-9), t - t_prev)
        t_prev = t
        worst = max(worst, float(np.max(np.abs(state[0] - p[:2]))), float(np.max(np.abs(state[1] - v[:2]))) * 1e-2)
    assert worst < 1e-6


def test_rigid_sole_is_the_sole_with_the_springs_at_rest_to_first_order(cassie_xml):
    """``OSC.rigid_sole`` (Gains.swing_rigid) against MuJoCo's own kinematics with the four
    springs set to their rest (``qpos_spring``): the same sole to second order in the
    deflection, where the measured sole is off by the deflection's first-order effect; spring
    rates alone give a zero rigid velocity."""
    import mujoco

    from sim.physics.osc import OSC
    from sim.world import FEET

    world = build_world(Terrain.flat(1, 2, 0.0), cassie_xml)
    m = world.model
    osc = OSC(m, world.home_qpos)
    d = mujoco.MjData(m)
    d.qpos[:] = world.home_qpos
    for k, qa in enumerate(osc.spring_qpos):
        d.qpos[qa] = m.qpos_spring[qa] + (0.02 if k % 2 == 0 else -0.015)
    d.qvel[:] = 0.0
    for dof in osc.spring_dofs:
        d.qvel[dof] = 1.0
    mujoco.mj_forward(m, d)
    rest = mujoco.MjData(m)
    rest.qpos[:] = d.qpos
    rest.qpos[osc.spring_qpos] = m.qpos_spring[osc.spring_qpos]
    mujoco.mj_kinematics(m, rest)
    for side in FEET:
        p, v, w = osc.rigid_sole(d, side)
        truth = rest.site_xpos[osc.sole_site[side]]
        measured = d.site_xpos[osc.sole_site[side]]
        assert np.linalg.norm(measured - truth) > 5e-3  # the deflection moves the sole
        assert np.linalg.norm(p - truth) < 5e-4
        assert np.allclose(v, 0.0, atol=1e-12) and np.allclose(w, 0.0, atol=1e-12)


def test_phase_lock_shares_the_time_to_psps_next_foothold_within_the_bounds(cassie_xml):
    """``Cadence.phase_lock``: every single support stays within the retime bounds; a pinned
    step takes the one that lands it at psp's time (clipped), and the step before it half of
    the time to that touch-down less one double support (hand-derived from the recorded
    starts), so the cadence is shifted by small changes over several steps."""
    from sim.physics.cadence import simulate_cadence

    rows = [("none", "large", "flat", False)] * 2 + [("none", "small", "flat", True)]
    plan = motion_plan(psp_plan(alternating_actions(rows), x=1.0, y=1.35, yaw=0.0, z_foot=0.0))
    cad = Cadence(keyframes=True, retime=(0.04, 0.08), phase_lock=True)
    lo, hi = cad.T_ss - cad.retime[0], cad.T_ss + cad.retime[1]
    r = simulate_cadence(build_world(Terrain.flat(1, 2, 0.0), cassie_xml), plan, cad, fps=5)
    tds = r.touchdowns
    assert tds and all(lo - 1e-9 <= td["single_support"] <= hi + 1e-9 for td in tds)
    pinned = [i for i, td in enumerate(tds) if "psp" in td]
    assert pinned
    checked = 0
    for i in pinned:
        td = tds[i]
        assert td["single_support"] == pytest.approx(float(np.clip(td["planned_time"] - td["swing_start"], lo, hi)),
                                                     abs=1e-3)
        if i > 0 and "psp" not in tds[i - 1]:
            prev = tds[i - 1]
            want = float(np.clip((td["planned_time"] - prev["swing_start"] - cad.T_ds) / 2, lo, hi))
            assert prev["single_support"] == pytest.approx(want, abs=1e-3)
            checked += 1
    assert checked
