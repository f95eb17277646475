"""The walker's identified step-to-step map (sim/physics/stepmap.py) and the preview planned with
a given map (sim/physics/alip.py, alip_multistep_preview's step_map)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.physics.alip import alip_flow, alip_multistep_preview
from sim.physics.stepmap import alip_axis_map, fit_axis, fit_step_map, from_json, step_pairs, to_json

M_KG, H = 31.0, 0.8
W = math.sqrt(9.81 / H)
# a map that is not ALIP's (a robot responding to its foothold by 60 %, with a bias)
M_TRUE = np.array([[-0.7, -0.65], [-1.5, -2.5]])
G_TRUE = np.array([1.3, 3.8])
E_TRUE = {"left": np.array([0.10, 0.29]), "right": np.array([0.08, 0.25])}


def _synthetic(n, noise, rng):
    s = rng.normal([0.0, 0.2], [0.05, 0.15], size=(n, 2))
    u = rng.normal(0.3, 0.05, size=n)
    foot = ["left" if k % 2 == 0 else "right" for k in range(n)]
    e = np.array([E_TRUE[f] for f in foot])
    s_next = s @ M_TRUE.T + np.outer(u, G_TRUE) + e + rng.normal(0.0, noise, size=(n, 2))
    return s, u, s_next, foot


def test_fit_recovers_a_known_linear_map_exactly_without_noise():
    s, u, s_next, foot = _synthetic(40, 0.0, np.random.default_rng(1))
    c = np.array(fit_axis(s, u, s_next, foot).coef)
    truth = np.column_stack([M_TRUE, G_TRUE, E_TRUE["left"], E_TRUE["right"]])
    np.testing.assert_allclose(c, truth, atol=1e-9)


def test_fit_with_noise_recovers_the_map_within_its_confidence_and_reports_the_noise():
    s, u, s_next, foot = _synthetic(400, 0.01, np.random.default_rng(2))
    fit = fit_axis(s, u, s_next, foot)
    c, se = np.array(fit.coef), np.array(fit.stderr)
    truth = np.column_stack([M_TRUE, G_TRUE, E_TRUE["left"], E_TRUE["right"]])
    assert np.all(np.abs(c - truth) <= 4.0 * se)          # within 4 standard errors
    assert np.all(se > 0) and np.all(se < 0.2)
    assert fit.residual_rms == pytest.approx((0.01, 0.01), rel=0.15)
    assert fit.n == 400 and all(0.0 < r <= 1.0 for r in fit.r2)


def test_fit_needs_both_feet_and_enough_pairs():
    s, u, s_next, foot = _synthetic(5, 0.0, np.random.default_rng(3))
    with pytest.raises(ValueError, match="more than 5"):
        fit_axis(s, u, s_next, foot)
    s, u, s_next, _ = _synthetic(20, 0.0, np.random.default_rng(3))
    with pytest.raises(ValueError, match="both feet"):
        fit_axis(s, u, s_next, ["left"] * 20)


def test_touchdowns_of_a_walk_in_alip_mirrored_give_back_alip_unmirrored():
    """A lateral walk by ALIP's own map (unmirrored, world-left positive) with a per-foot bias,
    recorded as the walker records it (mirrored towards the swing side), with one late step
    that must be dropped: the fit, turned back by axis_maps, is ALIP's map and the bias."""
    rng = np.random.default_rng(4)
    Ma, Ga, _ = alip_axis_map(0.4, W)
    bias = {"left": np.array([0.01, 0.03]), "right": np.array([-0.02, -0.01])}
    s = np.array([0.1, 0.3])  # relative to the stance (right) foot, the swing foot the left one
    tds, foot = [], "left"
    for k in range(60):
        sg = 1.0 if foot == "left" else -1.0
        # the chosen step: one that puts the next CoM offset near a random one (keeps the walk
        # bounded: ALIP alone diverges), so the regressors vary independently
        u = (rng.normal(0.0, 0.05) - Ma[0] @ s - bias[foot][0]) / Ga[0]
        ss = rng.normal([0.0, 0.0], [0.02, 0.05])  # the sagittal axis, independent
        tds.append({"foot": foot, "late": k == 30, "switch_state": [ss[0], ss[1], sg * s[0], sg * s[1]],
                    "step": [0.2, sg * u]})
        s = Ma @ s + Ga * u + bias[foot]
        foot = "right" if foot == "left" else "left"
    data = step_pairs(tds)
    assert len(data["u"]) == 57  # 59 pairs less the two with the late step
    sm = fit_step_map({"s": data["s"], "u": data["u"], "s_next": data["s_next"], "foot": data["foot"]})
    for f in ("left", "right"):
        (Mf, Gf, ef), = sm.axis_maps(1, [f])
        np.testing.assert_allclose(Mf, Ma, atol=1e-6)
        np.testing.assert_allclose(Gf, Ga, atol=1e-6)
        np.testing.assert_allclose(ef, bias[f], atol=1e-6)
    assert from_json(to_json(sm)).lateral.n == sm.lateral.n


def _walk_map(x_rel, L, t_left, p, maps):
    """The state at the switch onto each contact, walked step by step with the given maps (a
    second implementation of the preview's propagation): returns (c, L) at the switch onto the
    contact after ``p[-1]``, absolute (the current stance contact at 0)."""
    c, Lc = (float(v) for v in alip_flow(x_rel, L, t_left, W, M_KG, H))
    prev = 0.0
    for pi, (Mi, Gi, ei) in zip(p, maps):
        x, v = c - prev, Lc / (M_KG * H)
        xn, vn = Mi @ np.array([x, v]) + Gi * (pi - prev) + ei
        c, Lc, prev = pi + xn, vn * M_KG * H, pi
    return c, Lc


def _natural(c, Lc, T, L_des):
    """ALIP's foothold rule from the state at the switch (the walker's own rule)."""
    C, S = math.cosh(W * T), math.sinh(W * T)
    return c - (L_des - C * Lc) / (M_KG * H * W * S)


@pytest.mark.parametrize("n", [2, 3, 4])
def test_preview_with_a_given_map_lands_the_terminal_foothold_exactly_in_that_map(n):
    x_rel, L, t_left = -0.03, 5.0, 0.12
    T = [0.4] * (n - 1) + [0.35]
    L_des = [(-1) ** i * 4.5 for i in range(n)]
    maps = [(M_TRUE * (-1) ** i, G_TRUE * (-1) ** i, E_TRUE["left" if i % 2 else "right"] * 0.1) for i in range(n - 1)]
    target = 0.21 if n % 2 == 0 else -0.05
    p, nat = alip_multistep_preview(x_rel, L, t_left, T, L_des, target, W, M_KG, H, step_map=maps)
    c, Lc = _walk_map(x_rel, L, t_left, p, maps)
    assert _natural(c, Lc, T[-1], L_des[-1]) == pytest.approx(target, abs=1e-4)
    assert nat == pytest.approx(target, abs=1e-4)
    # planned with ALIP's map instead, the same footholds miss the target in the given map
    p_alip, _ = alip_multistep_preview(x_rel, L, t_left, T, L_des, target, W, M_KG, H)
    c, Lc = _walk_map(x_rel, L, t_left, p_alip, maps)
    assert abs(_natural(c, Lc, T[-1], L_des[-1]) - target) > 0.01


def test_preview_with_alips_map_given_explicitly_is_the_default():
    x_rel, L, t_left = 0.02, -4.0, 0.1
    T, L_des = [0.4, 0.4, 0.4, 0.35], [4.5, -4.5, 4.5, -4.5]
    maps = [alip_axis_map(t, W) for t in T[:-1]]
    for kw in ({}, {"max_dev": 0.03}, {"step_lo": [0.1, -0.45, 0.1, -0.45], "step_hi": [0.45, -0.1, 0.45, -0.1]}):
        p0, n0 = alip_multistep_preview(x_rel, L, t_left, T, L_des, -0.18, W, M_KG, H, **kw)
        p1, n1 = alip_multistep_preview(x_rel, L, t_left, T, L_des, -0.18, W, M_KG, H, step_map=maps, **kw)
        np.testing.assert_allclose(p1, p0, atol=1e-7)
        assert n1 == pytest.approx(n0, abs=1e-7)


def test_preview_rejects_a_map_of_the_wrong_length():
    with pytest.raises(ValueError, match="step_map"):
        alip_multistep_preview(0.0, 0.0, 0.1, [0.4, 0.4, 0.35], [1.0, -1.0, 1.0], 0.2, W, M_KG, H,
                               step_map=[alip_axis_map(0.4, W)])
