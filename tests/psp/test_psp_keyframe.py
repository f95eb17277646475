"""Keyframe types (Def. 2.1) and the vectorised step sampler."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from psp.constants import OMEGA, STEP_RISE, velocity_grid
from psp.keyframe import (ApexState, DiscreteAction, Foot, HeadingChange, KeyframeAction, KeyframeState,
                          StepHeight)
from psp.pendulum import propagate
from psp.transition import transition
from psp.trajectory import sample_local


def test_types_are_immutable_and_validated():
    a = KeyframeAction(d=0.4, dtheta=0.1, dz_foot=0.1, i_st="left", c_stop=0)
    assert a.i_st is Foot.LEFT and a.c_stop is False
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.d = 0.3  # type: ignore[misc]
    for bad in (dict(d=0.0), dict(d=float("nan")), dict(d=0.3, dtheta=math.pi / 2)):
        with pytest.raises(ValueError):
            KeyframeAction(**bad)
    with pytest.raises(ValueError):
        ApexState(v_apex=-0.1, z_apex=0.8, dy1=0.0, dy2=0.0)
    s = ApexState(0.3, 0.8, -0.07, -0.05)
    k = KeyframeState.from_parts(a, s)
    assert k.action == a and (k.v_apex, k.z_apex) == (0.3, 0.8)
    assert {k.d, k.dtheta, k.dz_foot} == {0.4, 0.1, 0.1}


def test_c7_vocabulary_values():
    assert [h.value for h in HeadingChange] == ["left", "none", "right"]
    assert HeadingChange("left").radians == pytest.approx(math.radians(22.5))
    assert HeadingChange("right").heading_steps == -1
    assert [h.value for h in StepHeight] == ["down2", "down1", "flat", "up1", "up2"]
    assert StepHeight("up2").metres == pytest.approx(2 * STEP_RISE)
    assert Foot.LEFT.other is Foot.RIGHT and Foot.LEFT.lateral_sign == -1
    assert DiscreteAction("right", "left", "small", "up1").step_height is StepHeight.UP1
    assert velocity_grid() == (0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45)


def test_sample_local_batch_equals_rows_and_closed_form():
    v = np.array([0.2, 0.3, 0.45])
    dy2, sgn, dth = [0.04, -0.05, 0.06], [1, -1, 1], [0.0, 0.0, -0.39]
    res = transition(v, np.array(dy2), np.array(sgn), 0.4, np.array(dth), v)
    batch = sample_local(res, per_phase=7)
    for i in range(3):
        one = sample_local(transition(v[i], dy2[i], sgn[i], 0.4, dth[i], v[i]), per_phase=7)
        assert np.allclose(one.x, batch.x[i]) and np.allclose(one.vy, batch.vy[i])
    # the first phase is the closed form from the current state; the last sample is the next apex
    u, vel = propagate(res.u0x[0], res.v0x[0], batch.t[0, :7], OMEGA)
    assert np.allclose(batch.x[0, :7], res.foot_c[0][0] + u) and np.allclose(batch.vx[0, :7], vel)
    assert batch.x[0, -1] == pytest.approx(0.4, abs=1e-12)
    assert batch.vx[0, -1] == pytest.approx(0.2, rel=1e-9)
    assert abs(batch.vy[0, -1]) < 1e-9
    assert np.all(np.diff(batch.t, axis=1) >= 0)
