"""Keyframe mode at Cassie's pace, session 13 (release13): the CoM error's integral in the foot
placement (``Cadence.k_int``) and the retime of psp's steady steps (``Cadence.retime_steady``)
(docs/sim-mujoco.md, Physics, session 13)."""

from __future__ import annotations

import math

import numpy as np

from sim.physics.cadence import goal_integral_velocity, integrate_goal_error


def test_goal_error_integral_is_the_heading_frames_and_does_not_wind_up():
    """A constant error integrated for 1 s is the error times 1 s in the heading frame (by hand:
    at yaw 90 degrees the world's +y is ahead and its -x is to the left); the velocity is gain
    times integral, turned back into the world; past the clip the integral stops growing, so an
    error of the other sign acts at once: 0.1 m for 1 s held at the clip's 0.04 m s, then -0.1 m
    for 0.2 s leaves 0.02 m s (an unclipped integral would still be at 0.08)."""
    dt = 0.002
    e = np.zeros(2)
    for _ in range(500):
        integrate_goal_error(e, np.array([-0.02, 0.1]), math.pi / 2, dt, (0.5, 0.5), 1.0)
    assert np.allclose(e, [0.1, 0.02], atol=1e-9)  # sagittal 0.1 m s, lateral 0.02 m s
    v = goal_integral_velocity(e, math.pi / 2, (0.5, 0.5), 1.0)
    assert np.allclose(v, [-0.01, 0.05], atol=1e-9)  # 0.05 ahead (+y), 0.01 to the left (-x)

    # the clip: gain 1, 0.04 m/s at most -> the integral stops at 0.04 m s
    e = np.zeros(2)
    for _ in range(500):  # 0.1 m for 1 s would be 0.1 m s
        integrate_goal_error(e, np.array([0.1, 0.0]), 0.0, dt, (1.0, 0.0), 0.04)
    assert abs(e[0] - 0.04) < 1e-12 and e[1] == 0.0
    assert np.allclose(goal_integral_velocity(e, 0.0, (1.0, 0.0), 0.04), [0.04, 0.0])
    for _ in range(100):  # -0.1 m for 0.2 s
        integrate_goal_error(e, np.array([-0.1, 0.0]), 0.0, dt, (1.0, 0.0), 0.04)
    assert abs(e[0] - 0.02) < 1e-9
    # an axis without gain integrates unclipped (and contributes nothing)
    e = np.zeros(2)
    for _ in range(500):
        integrate_goal_error(e, np.array([0.0, 0.3]), 0.0, dt, (1.0, 0.0), 0.04)
    assert abs(e[1] - 0.3) < 1e-9
    assert np.allclose(goal_integral_velocity(e, 0.0, (1.0, 0.0), 0.04), [0.0, 0.0])


def test_k_int_closes_the_free_walkers_com_lag_at_cassies_pace(cassie_xml):
    """The free cadence walker (no keyframes) on scenario 2 short planned at Cassie's pace, with
    the CoM error's integral (``k_int`` (0.5, 0)): no fall, and over psp's steady walking (5-8 s)
    its CoM stays within 0.08 m of psp's along the heading on average; with ``k_pos`` alone it
    lags 0.16 m there (measured, docs/sim-mujoco.md, Physics, session 13), because its steps end
    slower than ALIP aims them."""
    from sim.physics.cadence import keyframe_cadence, simulate_cadence
    from sim.physics import scenarios
    from sim.world import build_world

    terrain, plan, _ = scenarios.build("straight", short=True, pace="cassie")
    cad = keyframe_cadence(keyframes=False, psp_delay=0.0, k_int=(0.5, 0.0))
    r = simulate_cadence(build_world(terrain, cassie_xml), plan, cad, fps=20)
    m = r.metrics
    assert m["falls"] == 0 and m["assist"] == "none" and m["qp_failures"] == 0
    steady = (r.frames_t >= 5.0) & (r.frames_t < 8.0)
    assert steady.sum() > 50
    lag = float(np.mean(r.com[steady, 0] - r.com_plan[steady, 0]))  # psp walks along +x here
    assert abs(lag) < 0.08, lag


#: the setting that walks scenario 2 short at Cassie's pace with every psp foothold of psp's
#: steady walking stepped on (docs/sim-mujoco.md, Physics, session 13): the CoM error's integral
#: along the heading, and the periodic lateral term's width narrowed so that the walker's own
#: steps are about psp's 0.29 m apart (0.32 m measured, 0.36 m with the default 0.24)
STEADY_PACE = dict(psp_delay=0.0, k_int=(0.5, 0.0), W=0.16)


def test_steady_pace_setting_steps_on_every_footholds_of_psps_steady_walk(cassie_xml):
    """``keyframe_cadence(**STEADY_PACE)`` on scenario 2 short planned at Cassie's pace walks and
    stands without a fall, every psp foothold stepped on within the bound or released (each once,
    reported), and the only footholds released are in psp's start from rest, where psp's step
    (its touch-down less the one before) lasts more than 0.6 s, a third longer than the walker's
    0.45 s (measured: 3 of 14, against 9 with ``keyframe_cadence(psp_delay=0.0)``)."""
    from sim.physics import scenarios
    from sim.physics.cadence import keyframe_cadence
    from tests.sim_physics.walking import keyframe_walk, psp_order, stood_at_rest

    terrain, plan, _ = scenarios.build("straight", short=True, pace="cassie")
    cad = keyframe_cadence(**STEADY_PACE)
    r, m = keyframe_walk(cassie_xml, terrain, plan, cad)
    stood_at_rest(r)
    tds = psp_order(plan)
    psp_step = {(f, k): t - (tds[i - 1][0] if i else 0.0) for i, (t, f, k) in enumerate(tds)}
    released = [tuple(td["released"]) for td in r.touchdowns if "released" in td]
    assert all(psp_step[key] > 0.6 for key in released), released
    assert m["footholds_unmatched"] == len(released) <= 3
    steady = [key for key in psp_step if psp_step[key] <= 0.6]
    assert len(steady) >= 8  # psp's steady walk and its last stop step: all stepped on
    assert m["criteria_violations"] == 0 and m["checked"] > 0
