"""psp's plans at Cassie's pace and the one-to-one keyframe claims (docs/sim-mujoco.md, Physics,
session 12)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from psp import constants as K
from psp.transition import transition
from sim.physics import scenarios
from sim.physics.cadence import PspFootholds, hold_lateral
from tests.sim_physics.walking import keyframe_walk, psp_order


def _touchdowns(plan):
    """psp's touch-down times after the start, in order (the two initial feet left out)."""
    return np.array(sorted(f.touchdown for f in plan.footholds if f.touchdown > 0.0))


@pytest.mark.parametrize("pace", ["cassie", "cassie_quick"])
@pytest.mark.parametrize("name,short", [("straight", True), ("straight", False), ("stop_restart", True)])
def test_cassie_pace_plan_is_psps_own_and_passes_its_checks(name, short, pace):
    """Every step of the paced plan, recomputed by psp's transition map from the apex states and
    the executed actions, is viable (Theorem 3.1's checks), uses the pace's step length, and lands
    each foot where the plan has it (a round trip through psp.transition); the quick start's plan
    too (session 13)."""
    from psp.policy import KeyframePolicy
    from psp.trajectory import plan as psp_plan

    _, plan, _ = scenarios.build(name, short=short, pace=pace)
    rows = [("none", "large", "flat", False)] * (12 if short else 50) + [("none", "small", "flat", True)]
    if name == "stop_restart":
        rows = ([("none", "large", "flat", False)] * 6 + [("none", "small", "flat", True)]) * 2
    policy = KeyframePolicy(v_target=scenarios.CASSIE_PACE["v_target"],
                            v_start=scenarios.CASSIE_QUICK["v_start"] if pace == "cassie_quick" else None)
    traj = psp_plan(scenarios.paced_actions(rows, scenarios.CASSIE_PACE["d"]), x=1.0, y=1.35, policy=policy)
    starts = [n.v_apex for s, n in zip(traj.states, traj.states[1:]) if s.standing and n.v_apex > 0.0]
    assert starts and np.allclose(starts, 0.35 if pace == "cassie_quick" else 0.1)
    assert np.allclose(sorted(f.touchdown for f in plan.footholds), sorted(traj.foot_times))
    # the step lengths and every transition's viability, from psp's own map
    moving = [(s, a, n) for s, a, n in zip(traj.states, traj.actions, traj.states[1:]) if not (s.standing and a.c_stop)]
    assert moving
    for s, a, n in moving:
        assert a.d == scenarios.CASSIE_PACE["d"]
        step = transition(s.v_apex, s.dy2, a.i_st.lateral_sign, a.d, a.dtheta, n.v_apex, a.dz_foot)
        assert bool(np.all(step.viable)), step.failed()


def test_cassie_pace_steady_step_time_is_the_pendulums_and_the_walkers():
    """In steady straight walking psp switches feet half-way between apexes over the feet, so a
    step lasts 2 asinh(omega d / (2 v)) / omega (hand-derived from x(t) = (v / omega) sinh(omega t)
    about the foot); at the pace's d 0.2 m and v 0.4 m/s that is 0.451 s, the cadence walker's
    T_ss + T_ds = 0.35 + 0.1 s within 2 ms, where psp's default walk (0.4 m at 0.3 m/s) takes
    0.905 s."""
    d, v = scenarios.CASSIE_PACE["d"], scenarios.CASSIE_PACE["v_target"]
    hand = 2.0 * math.asinh(K.OMEGA * d / (2.0 * v)) / K.OMEGA
    _, plan, _ = scenarios.build("straight", pace="cassie")
    gaps = np.diff(_touchdowns(plan))
    steady = gaps[10:-3]  # after the speed-up, before the stop
    assert np.allclose(steady, hand, atol=2e-3), (steady, hand)
    assert abs(hand - 0.45) < 2e-3
    assert abs(2.0 * math.asinh(K.OMEGA * 0.4 / 0.6) / K.OMEGA - 0.905) < 3e-3
    # the speed-up from rest is psp's policy: one 0.05 m/s increment per step from 0.1 m/s
    assert gaps[0] > 1.0 and np.all(np.diff(gaps[:7]) < 0.0)


def test_quick_start_steps_fit_the_walkers_step_from_the_first_one():
    """psp's quick start (``pace="cassie_quick"``, ``KeyframePolicy(v_start=0.35)``): every
    touch-down interval of scenario 2's plan up to the stop lies within 0.03 s of the walker's
    T_ss + T_ds = 0.45 s, where from rest at 0.1 m/s (``pace="cassie"``) the first lasts 1.14 s.
    The first two intervals against the pendulum by hand (x(t) = (v / omega) sinh(omega t) from an
    apex at v; the switch where both feet's orbital energies agree, v_a^2 + (omega x)^2 =
    v_b^2 + (omega (D - x))^2 for feet D apart, x from the first; the start leaves on the
    asymptote, v_a = 0, from STOP_OFFSET ahead of its foot, so its feet are d + STOP_OFFSET apart):
    interval k is the rest of one step after its switch plus the next step up to its switch."""
    d, w, eps = scenarios.CASSIE_PACE["d"], K.OMEGA, K.STOP_OFFSET
    _, slow, _ = scenarios.build("straight", short=True, pace="cassie")
    assert np.diff(_touchdowns(slow))[0] > 1.1
    _, plan, _ = scenarios.build("straight", short=True, pace="cassie_quick")
    gaps = np.diff(_touchdowns(plan))[:-2]  # up to the stop
    assert np.all(np.abs(gaps - 0.45) < 0.03), gaps

    def switch(v_a, v_b, D):
        return (v_b ** 2 - v_a ** 2 + (w * D) ** 2) / (2 * w ** 2 * D)

    def t_to(x, v):  # from the apex at v to x ahead of the foot, or from -x behind it to the apex
        return math.asinh(w * x / v) / w

    v1, v2 = scenarios.CASSIE_QUICK["v_start"], scenarios.CASSIE_QUICK["v_target"]
    D1 = d + eps
    x1 = switch(0.0, v1, D1)  # the start, from the standing foot
    x2 = switch(v1, v2, d)
    x3 = switch(v2, v2, d)
    hand = (t_to(D1 - x1, v1) + t_to(x2, v1), t_to(d - x2, v2) + t_to(x3, v2))
    assert np.allclose(gaps[:2], hand, atol=2e-3), (gaps[:2], hand)


def test_cassie_pace_is_offered_for_the_straight_scenarios_only():
    with pytest.raises(ValueError):
        scenarios.build("turns", short=True, pace="cassie")
    with pytest.raises(ValueError):
        scenarios.build("straight", short=True, pace="trot")
    with pytest.raises(ValueError):  # the stairs take both paces since session 13 (stairs13): test_physics_stairs.py
        scenarios.build("turns", short=True, pace="cassie_quick")
    _, default, _ = scenarios.build("straight", short=True)
    _, paced, _ = scenarios.build("straight", short=True, pace="cassie")
    span = lambda p: max(f.position[0] for f in p.footholds) - min(f.position[0] for f in p.footholds)  # noqa: E731
    assert abs(span(paced) - span(default)) < 0.25  # about the same walk, in twice the steps
    assert len(paced.footholds) > len(default.footholds) + 5


def test_claim_next_hands_each_foots_footholds_out_in_order_whatever_the_time():
    _, plan, _ = scenarios.build("straight", short=True, pace="cassie")
    feet = PspFootholds(plan, window=0.45)
    order = {f: [fh.position for k, fh in enumerate(plan.foot_sequence(f)) if k >= 1] for f in ("left", "right")}
    got = {"left": [], "right": []}
    for foot in ["right", "left"] * 20:
        nxt = feet.next(foot)
        st = feet.claim_next(foot)
        assert (nxt is None) == (st is None)
        if st is not None:
            assert st is nxt
            got[foot].append(st.position)
    for f in ("left", "right"):
        assert np.allclose(got[f], order[f])
    assert feet.done()
    assert feet.claim_next("left") is None


@pytest.mark.parametrize("name,n_stops", [("straight", 1), ("stop_restart", 2)])
def test_beside_finds_the_foot_psp_sets_down_beside_its_stop_foot(name, n_stops):
    """``PspFootholds.beside`` (session 13, stop13) holds for exactly the psp footholds set down
    beside the foot before them (along the heading within 5 cm of it, where psp's walking steps
    are 0.2 m apart: the geometry, not psp's order of feet): scenario 2 has one (its end), scenario
    4 two (its stop in the middle, then the end)."""
    _, plan, _ = scenarios.build(name, short=True, pace="cassie_quick")
    feet = PspFootholds(plan, window=0.45)
    prev, found = None, 0
    while not feet.done():
        st = feet.earliest()
        side_by_side = prev is not None and prev.foot != st.foot and abs(st.position[0] - prev.position[0]) < 0.05
        assert feet.beside(st) == side_by_side, (st.psp, st.position, prev and prev.position)
        found += side_by_side
        prev = feet.claim_next(st.foot)
        assert prev is st
    assert found == n_stops


def test_stop_capture_foothold_takes_the_capture_point_along_the_heading_first():
    """``stop_capture_foothold`` against hand values on a heading of 30 degrees: the change from
    psp's foothold along the heading is the wanted foothold's (clipped to the bound), across it
    ALIP's within the room the bound leaves (sqrt(0.08^2 - 0.05^2) = 0.06245 m)."""
    from sim.physics.cadence import stop_capture_foothold

    fw = np.array([math.cos(math.pi / 6), math.sin(math.pi / 6)])
    nl = np.array([-fw[1], fw[0]])
    nom = np.array([1.0, 2.0])
    got = stop_capture_foothold(nom + 0.1 * nl, nom, nom + 0.05 * fw + 0.3 * nl, fw, 0.08)
    assert np.allclose(got, nom + 0.05 * fw + math.sqrt(0.08 ** 2 - 0.05 ** 2) * nl, atol=1e-12)
    got = stop_capture_foothold(nom - 0.03 * nl, nom, nom + 0.02 * fw, fw, 0.08)  # both within: as asked
    assert np.allclose(got, nom + 0.02 * fw - 0.03 * nl, atol=1e-12)
    got = stop_capture_foothold(nom + 0.05 * nl, nom, nom - 0.2 * fw, fw, 0.08)  # behind, past the bound
    assert np.allclose(got, nom - 0.08 * fw, atol=1e-12)
    assert np.linalg.norm(got - nom) <= 0.08 + 1e-12


def test_stop_capture_foothold_keeps_the_no_crossing_line():
    """With the stance contact given, the aimed stop foothold stays ``min_width`` outwards of it.
    Hand values (heading +x, swing side +y, contact at the origin, min_width 0.1, bound 0.08):
    psp's foothold 0.05 m out, ALIP's 0.1 m out, the capture point 0.07 m ahead. Clipped across
    to the room sqrt(0.08^2 - 0.07^2) = 0.0387 m the foothold would lie 0.0887 m out, inside the
    line; it moves onto the line (0.1 m out), as far ahead as the bound allows there:
    sqrt(0.08^2 - 0.05^2) = 0.06245 m. A foothold already outside the line is unchanged."""
    from sim.physics.cadence import stop_capture_foothold

    fw, out, contact, nom = np.array([1.0, 0.0]), np.array([0.0, 1.0]), np.zeros(2), np.array([0.3, 0.05])
    alip = nom + np.array([0.0, 0.05])
    free = stop_capture_foothold(alip, nom, nom + 0.07 * fw, fw, 0.08)
    assert abs(free[1] - (0.05 + math.sqrt(0.08 ** 2 - 0.07 ** 2))) < 1e-12 and free[1] < 0.1  # it would cross
    got = stop_capture_foothold(alip, nom, nom + 0.07 * fw, fw, 0.08, contact, out, 0.1)
    assert np.allclose(got, [0.3 + math.sqrt(0.08 ** 2 - 0.05 ** 2), 0.1], atol=1e-12)
    assert np.linalg.norm(got - nom) <= 0.08 + 1e-12
    wide = stop_capture_foothold(alip, nom, nom + 0.07 * fw, fw, 0.08, contact, out, 0.05)
    assert np.array_equal(wide, free)


def test_hold_launch_lands_the_capture_point_half_way_to_the_next_foot():
    """hold_lateral's launch, integrated as the linear inverted pendulum it is (a centre of
    pressure D behind the middle, then the new stance foot's line for ``t_touch``), ends with the
    capture point half-way between the new stance foot and the next foot; it starts at the feet's
    middle at rest, and along the heading it is psp's reference unchanged."""
    omega, launch, t_touch = K.OMEGA, 0.3, 0.45
    new, old = np.array([1.2, 1.24]), np.array([1.0, 1.365])
    nxt_across = 0.13  # the next foot lies 0.13 m across from the new stance foot, on the old one's side
    yaw = 0.0
    ref_xy, ref_v = np.array([1.11, 9.0]), np.array([0.2, 9.0])
    p0, v0 = hold_lateral(ref_xy, ref_v, new, old, yaw, launch + 0.2, launch, omega, t_touch, nxt_across)
    assert abs(p0[1] - 0.5 * (new[1] + old[1])) < 1e-12 and abs(v0[1]) < 1e-12
    assert abs(p0[0] - 1.11) < 1e-12 and abs(v0[0] - 0.2) < 1e-12
    # the reference over the launch, against a fine Euler integration of y'' = omega^2 (y - cop)
    ts = np.linspace(launch, 0.0, 3001)
    ys = [hold_lateral(ref_xy, ref_v, new, old, yaw, t, launch, omega, t_touch, nxt_across) for t in ts]
    y = np.array([p[1] for p, _ in ys])
    vy = np.array([v[1] for _, v in ys])
    dt = ts[0] - ts[1]
    acc = np.diff(vy) / dt
    cop = y[:-1] - acc / omega ** 2
    assert np.ptp(cop) < 1e-3  # one centre of pressure throughout: a pendulum
    assert min(new[1], old[1]) < cop.mean() < max(new[1], old[1])  # between the feet
    # then the pendulum about the new foot's line: its capture point at the touch-down
    u, du = y[-1] - new[1], vy[-1]
    c, s = math.cosh(omega * t_touch), math.sinh(omega * t_touch)
    u_td, du_td = u * c + du / omega * s, u * omega * s + du * c
    xi = u_td + du_td / omega
    assert abs(xi - nxt_across / 2) < 1e-3  # half-way to the next foot (on the old foot's side)


#: the one-to-one setting measured best in session 12 (docs/sim-mujoco.md, Physics, session 12)
ONE_TO_ONE = dict(one_to_one=True, psp_delay=0.0, release_next=False, hold_pin=0.05, hold_launch=0.4,
                  hold_com_w=200.0, hold_cop_w=0.0)


@pytest.fixture(scope="module")
def paced_run(cassie_xml):
    """Scenario 2 short planned at Cassie's pace, walked in the :data:`ONE_TO_ONE` setting (one run
    for the tests below): (plan, cadence, run)."""
    from sim.physics.cadence import keyframe_cadence, simulate_cadence
    from sim.world import build_world

    terrain, plan, _ = scenarios.build("straight", short=True, pace="cassie")
    cad = keyframe_cadence(**ONE_TO_ONE)
    return plan, cad, simulate_cadence(build_world(terrain, cassie_xml), plan, cad, fps=5)


def test_one_to_one_steps_on_psps_footholds_in_order_at_psps_times(paced_run):
    """Each own step takes its foot's next psp foothold (no free step between, none skipped), lands
    near psp's touch-down time, and holds the double support after it until psp's next foothold is
    T_ss + T_ds away (the recorded ``hold`` against the recorded times, by hand); a step followed by
    a hold lands on psp's foothold uncorrected (``hold_pin``), within the swing's own miss."""
    plan, cad, r = paced_run
    tds = r.touchdowns
    assert len(tds) >= 3
    order = psp_order(plan)
    for td, (t_psp, f, k) in zip(tds, order):
        assert td["psp"] == [f, k] and td["foot"] == f
        assert abs(td["time"] - t_psp) < 0.05, (td["time"], t_psp)
    for td, (t_next, _, _) in zip(tds, order[1:]):
        hand = max(t_next - cad.T_ss - (td["time"] + cad.T_ds), 0.0)
        assert abs(td["hold"] - hand) < 1e-3
        assert td["hold"] > cad.hold_pin and td["correction_norm"] == 0.0
    for td in tds[:2]:
        assert math.hypot(td["actual"][0] - td["planned"][0], td["actual"][1] - td["planned"][1]) < 0.05


#: the one-to-one setting on psp's quick start (session 13; docs/sim-mujoco.md, Physics, session 13):
#: session 12's holds, psp's unaveraged CoM as the foot placement's goal, each step landing 25 ms
#: before psp's touch-down and no hold after a touch-down longer than 0.05 s
QUICK = dict(ONE_TO_ONE, v_window=0.02, v_window_lat=0.02, W=0.0, psp_delay=-0.025, hold_max=0.05)


@pytest.fixture(scope="module")
def quick_run(cassie_xml):
    """Scenario 2 short planned at Cassie's pace with psp's quick start (``pace="cassie_quick"``),
    walked in the :data:`QUICK` setting: (plan, cadence, run)."""
    from sim.physics.cadence import keyframe_cadence, simulate_cadence
    from sim.world import build_world

    terrain, plan, _ = scenarios.build("straight", short=True, pace="cassie_quick")
    cad = keyframe_cadence(**QUICK)
    return plan, cad, simulate_cadence(build_world(terrain, cassie_xml), plan, cad, fps=5)


def test_one_to_one_walks_scenario_2_short_with_psps_quick_start_completed(quick_run):
    """Issue 12's `completed` for scenario 2 short, planned by psp at Cassie's pace with its quick
    start: no fall, no assistance, the whole run walked and stood, and every psp foothold stepped
    on by one own step each, in psp's order, none released, every correction within psp's bound;
    the holds are psp's times (by hand, against the recorded times) capped at ``hold_max``; the
    paper's criteria hold on the physical CoM at every checked step."""
    plan, cad, r = quick_run
    m = r.metrics
    assert m["falls"] == 0, m["fall"]
    assert m["completed"] and m["assist"] == "none" and m["qp_failures"] == 0 and m["collisions"] == 0
    assert m["footholds_unmatched"] == 0 and m["keyframes_released"] == 0
    assert m["foothold_correction_max"] <= cad.psp_bound
    assert m["criteria_violations"] == 0 and m["checked"] > 0
    order = psp_order(plan)
    tds = r.touchdowns
    assert [td.get("psp") for td in tds[:len(order)]] == [[f, k] for _, f, k in order]
    assert all("psp" not in td and "released" not in td for td in tds[len(order):])  # the stop steps
    for td, (t_next, _, _) in zip(tds, order[1:]):
        hand = min(max(t_next + cad.psp_delay - cad.T_ss - (td["time"] + cad.T_ds), 0.0), cad.hold_max)
        assert abs(td["hold"] - hand) < 1e-3


@pytest.mark.xfail(strict=True, reason="session 13: completed, but foothold error 0.037 m mean, 0.086 m max and "
                                       "CoM RMS 0.23 m; docs/sim-mujoco.md, Physics, session 13")
def test_one_to_one_quick_start_meets_issue_12s_foothold_and_com_bounds(quick_run):
    """Issue 12's bounds on the same run: foothold error within 0.03 m mean and 0.08 m max, CoM
    RMS error within 0.05 m."""
    _plan, _cad, r = quick_run
    m = r.metrics
    assert m["foothold_error_mean"] <= 0.03 and m["foothold_error_max"] <= 0.08
    assert m["com_rms_error"] <= 0.05


def test_keyframe_setting_walks_scenario_2_short_at_cassies_pace_without_a_fall(cassie_xml):
    """``keyframe_cadence()`` (session 12's stop and stand, stand12) with psp's footholds aimed
    at psp's own times (``psp_delay`` 0: the default 0.2 s is 44 % of a step at this pace) walks
    scenario 2 short planned at Cassie's pace and stands to the run's end without a fall
    (docs/sim-mujoco.md, Physics, session 12). Not *completed*: 9 of its 14 footholds are
    released (measured; more is a regression), each one reported, every other one stepped on
    within the bound."""
    from sim.physics.cadence import keyframe_cadence

    terrain, plan, _ = scenarios.build("straight", short=True, pace="cassie")
    cad = keyframe_cadence(psp_delay=0.0)
    _r, m = keyframe_walk(cassie_xml, terrain, plan, cad)  # each psp foothold stepped on or released, once
    assert m["footholds_unmatched"] == m["keyframes_released"] <= 9
    assert m["criteria_violations"] == 0 and m["checked"] > 0


#: psp's stop aimed at the CoM's own capture point (session 13, stop13; docs/sim-mujoco.md,
#: Physics, session 13 (the stop; stop13)): :data:`QUICK`, twice the sagittal position feedback
#: (which the full walk needs: with ``k_pos`` 1 it drifts behind and falls walking) and
#: ``stop_capture``
STOP = dict(QUICK, k_pos=(2.0, 1.0), stop_capture=True)


@pytest.mark.parametrize("short", [True, False])
def test_stop_capture_walks_scenario_2_with_psps_quick_start_completed(cassie_xml, short):
    """Issue 12's `completed` for scenario 2, short and full (10 m), planned by psp at Cassie's
    pace with its quick start, walked in the :data:`STOP` setting: no fall, no assistance, every one of psp's
    footholds stepped on by one own step each in psp's order, none released, every correction
    within psp's bound, and the stand after psp's last foothold reached without a stop step (psp's
    stop foot and the foot beside it aimed at the CoM's own capture point: before, the walker
    stepped back and forth there: the full walk fell at 26.68 s, the short one at 8.57 s in this
    setting without ``stop_capture``); the paper's criteria hold on the physical
    CoM at every checked step."""
    from sim.physics.cadence import keyframe_cadence

    terrain, plan, _ = scenarios.build("straight", short=short, pace="cassie_quick")
    cad = keyframe_cadence(**STOP)
    r, m = keyframe_walk(cassie_xml, terrain, plan, cad)  # no fall, no assistance, psp's bound, ...
    assert m["completed"]
    assert m["footholds_unmatched"] == 0 and m["keyframes_released"] == 0
    assert m["criteria_violations"] == 0 and m["checked"] > 0
    tds = r.touchdowns
    assert [td.get("psp") for td in tds] == [[f, k] for _, f, k in psp_order(plan)]  # and no stop step after them
    assert all(td["correction_norm"] <= cad.psp_bound + 1e-9 for td in tds)
