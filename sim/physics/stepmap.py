"""The cadence walker's own step-to-step map, identified from its touch-downs (issue 12).

ALIP's step-to-step map (:func:`sim.physics.alip.alip_step_map`) is what the keyframe preview
plans with, but the robot does not follow it (docs/sim-mujoco.md, Physics, session 7: its ALIP
foothold misses the model's one-step prediction by 3-10 cm, and its lateral response to a
deviation is about two thirds of ALIP's).  This module fits the robot's own map instead, per
heading axis, by ordinary least squares over consecutive touch-downs:

    s_(k+1) = M s_k + G u_k + e_(foot_k)

with ``s_k = (x, v)`` the state the foot placement of step k sees at its last update (the CoM
relative to the stance contact and ``L / (m H)`` about it, predicted to the pivot switch onto
step k; ``switch_state`` of a touch-down), ``u_k`` the chosen foothold of step k relative to the
stance contact (``step``), and one intercept per swing foot (the robot is not symmetric).  The
lateral axis is mirrored per step (positive towards the swing foot's side), so left and right
steps share ``M`` and ``G``; :meth:`StepMap.axis_maps` turns the fit back into the unmirrored
per-step triples :func:`sim.physics.alip.alip_multistep_preview` takes.  In ALIP, with ``C, S =
cosh, sinh(w T)``, ``M = [[C, S/w], [w S, C]]`` and ``G = -(C, w S)`` unmirrored; mirrored
laterally both change sign (the next step's side is the other one).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

AXES = ("sagittal", "lateral")


@dataclass(frozen=True)
class AxisFit:
    """One axis's fit: ``coef`` (2, 5) rows x' and v', columns ``(x, v, u, e_left, e_right)``
    (``e_foot``: the intercept of a step swinging that foot); ``stderr`` the same shape (OLS
    standard errors, ``sigma^2 (X^T X)^-1``); ``residual_rms`` (2,) [m, m/s]; ``r2`` (2,); ``n``
    the pairs fitted."""

    coef: tuple
    stderr: tuple
    residual_rms: tuple
    r2: tuple
    n: int


@dataclass(frozen=True)
class StepMap:
    """The identified map of both heading axes (:func:`fit_step_map`)."""

    sagittal: AxisFit
    lateral: AxisFit

    def axis_maps(self, axis: int, swing_feet) -> list:
        """The per-step ``(M, G, e)`` of heading axis ``axis`` (0 sagittal, 1 lateral, unmirrored:
        world-left positive across the heading) for steps swinging ``swing_feet`` in turn, in
        :func:`sim.physics.alip.alip_multistep_preview`'s coordinates."""
        fit = self.sagittal if axis == 0 else self.lateral
        c = np.asarray(fit.coef, float)
        M, G = c[:, :2], c[:, 2]
        out = []
        for f in swing_feet:
            e = c[:, 3] if f == "left" else c[:, 4]
            if axis == 0:
                out.append((M, G, e))
            else:
                # mirrored by the swing side sg (left +1), the next step's by -sg:
                # -sg s_(k+1) = M sg s + G sg u + e, so s_(k+1) = -(M s + G u) - sg e
                sg = 1.0 if f == "left" else -1.0
                out.append((-M, -G, -sg * e))
        return out


def step_pairs(touchdowns) -> dict:
    """The regression's data from a run's touch-downs (:func:`sim.physics.cadence.simulate_cadence`):
    consecutive touch-downs that both carry ``switch_state`` and ``step``, of alternating feet,
    neither late.  Returns ``{"s": (N, 4), "u": (N, 2), "s_next": (N, 4), "foot": [N]}`` (state
    columns x_sag, v_sag, x_lat, v_lat; lateral mirrored as recorded)."""
    s, u, s_next, foot = [], [], [], []
    for a, b in zip(touchdowns, touchdowns[1:]):
        if "switch_state" not in a or "switch_state" not in b or a["late"] or b["late"]:
            continue
        if a["foot"] == b["foot"]:
            continue
        s.append(a["switch_state"])
        u.append(a["step"])
        s_next.append(b["switch_state"])
        foot.append(a["foot"])
    return {"s": np.array(s, float).reshape(-1, 4), "u": np.array(u, float).reshape(-1, 2),
            "s_next": np.array(s_next, float).reshape(-1, 4), "foot": foot}


def fit_axis(s, u, s_next, foot) -> AxisFit:
    """OLS fit of one axis: ``s`` (N, 2), ``u`` (N,), ``s_next`` (N, 2), ``foot`` [N] the swing
    foot of each step ("left"/"right").  Needs more pairs than the 5 regressors, of both feet."""
    s, u, s_next = np.asarray(s, float), np.asarray(u, float).ravel(), np.asarray(s_next, float)
    n = len(u)
    left = np.array([f == "left" for f in foot], float)
    if n <= 5 or left.sum() == 0 or left.sum() == n:
        raise ValueError(f"fit_axis needs more than 5 step pairs of both feet (got {n})")
    X = np.column_stack([s[:, 0], s[:, 1], u, left, 1.0 - left])
    coef, *_ = np.linalg.lstsq(X, s_next, rcond=None)   # (5, 2)
    res = s_next - X @ coef
    dof = n - X.shape[1]
    sigma2 = (res ** 2).sum(axis=0) / dof
    cov = np.linalg.pinv(X.T @ X)
    se = np.sqrt(np.outer(np.diag(cov), sigma2))        # (5, 2)
    ss_tot = ((s_next - s_next.mean(axis=0)) ** 2).sum(axis=0)
    r2 = 1.0 - (res ** 2).sum(axis=0) / np.maximum(ss_tot, 1e-300)
    rms = np.sqrt((res ** 2).mean(axis=0))
    return AxisFit(tuple(map(tuple, coef.T)), tuple(map(tuple, se.T)), tuple(float(v) for v in rms),
                   tuple(float(v) for v in r2), n)


def fit_step_map(data) -> StepMap:
    """Both axes from :func:`step_pairs`'s data (or several runs' concatenated)."""
    s, u, sn, foot = data["s"], data["u"], data["s_next"], data["foot"]
    return StepMap(fit_axis(s[:, 0:2], u[:, 0], sn[:, 0:2], foot), fit_axis(s[:, 2:4], u[:, 1], sn[:, 2:4], foot))


def merge_pairs(*datas) -> dict:
    """Several :func:`step_pairs` results as one."""
    return {"s": np.vstack([d["s"] for d in datas]), "u": np.vstack([d["u"] for d in datas]),
            "s_next": np.vstack([d["s_next"] for d in datas]), "foot": [f for d in datas for f in d["foot"]]}


def alip_axis_map(T: float, omega: float, axis: int = 0):
    """ALIP's map in this module's coordinates, unmirrored (module docstring), as one
    ``(M, G, e)`` triple (an independent reference for tests and the docs)."""
    C, S = math.cosh(omega * T), math.sinh(omega * T)
    return np.array([[C, S / omega], [omega * S, C]]), -np.array([C, omega * S]), np.zeros(2)


def to_json(sm: StepMap) -> dict:
    """The map as plain lists (rounded to 6 digits: a deterministic artefact)."""
    def ax(f: AxisFit):
        r = lambda a: [[round(float(v), 6) for v in row] for row in a]  # noqa: E731
        return {"coef": r(f.coef), "stderr": r(f.stderr), "residual_rms": [round(v, 6) for v in f.residual_rms],
                "r2": [round(v, 6) for v in f.r2], "n": f.n, "columns": ["x", "v", "u", "e_left", "e_right"]}
    return {"sagittal": ax(sm.sagittal), "lateral": ax(sm.lateral)}


def from_json(obj: dict) -> StepMap:
    """:func:`to_json`'s inverse."""
    def ax(d):
        return AxisFit(tuple(map(tuple, d["coef"])), tuple(map(tuple, d["stderr"])), tuple(d["residual_rms"]),
                       tuple(d["r2"]), int(d["n"]))
    return StepMap(ax(obj["sagittal"]), ax(obj["lateral"]))
