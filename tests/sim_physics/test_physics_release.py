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
