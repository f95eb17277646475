"""What the keyframe walking tests of tests/sim_physics assert about every run, in one place:
the run itself (:func:`keyframe_walk`), every psp foothold handled once
(:func:`walked_every_psp_foothold`), psp's order of footholds (:func:`psp_order`) and the stand
at the end (:func:`stood_at_rest`)."""

from __future__ import annotations

import numpy as np


def walked_every_psp_foothold(plan, r) -> bool:
    """Every psp foothold was stepped on (within the bound) or released (reported), each once,
    and none missed silently."""
    seqs = {f: plan.foot_sequence(f) for f in ("left", "right")}
    every = sorted([f, k] for f in seqs for k in range(1, len(seqs[f])))
    handled = sorted([td["psp"] for td in r.touchdowns if "psp" in td]
                     + [td["released"] for td in r.touchdowns if "released" in td])
    return handled == every


def psp_order(plan) -> list[tuple]:
    """psp's footholds after each foot's first, as ``(touchdown, foot, index)`` in the order of
    their touch-down times (``[foot, index]`` is what a one-to-one walk's touch-downs record under
    ``"psp"``)."""
    return sorted((fh.touchdown, f, k) for f in ("left", "right") for k, fh in enumerate(plan.foot_sequence(f))
                  if k >= 1)


def keyframe_walk(cassie_xml, terrain, plan, cad):
    """``simulate_cadence`` on ``terrain`` and ``plan`` with cadence ``cad`` (5 frames per second),
    asserting what every walk must hold: no fall, no assistance, no QP failure, no collision;
    every psp foothold stepped on or released, each once; the plan's whole time walked after the
    settle; every correction within psp's bound. Returns ``(result, metrics)``."""
    from sim.physics.cadence import simulate_cadence
    from sim.world import build_world

    r = simulate_cadence(build_world(terrain, cassie_xml), plan, cad, fps=5)
    m = r.metrics
    assert m["falls"] == 0, m["fall"]
    assert m["assist"] == "none" and m["qp_failures"] == 0 and m["collisions"] == 0
    assert walked_every_psp_foothold(plan, r)
    assert m["sim_time_s"] >= float(plan.times[-1] - plan.times[0]) + cad.settle
    assert m["foothold_correction_max"] <= cad.psp_bound
    return r, m


def stood_at_rest(r) -> None:
    """The run ended standing: no step for its last 2 s or more, the CoM still (within 1 cm over
    the last second) and within 5 cm of the middle of the feet's last touch-downs."""
    assert r.frames_t[-1] - r.touchdowns[-1]["time"] >= 2.0
    feet = {td["foot"]: np.array(td["actual"]) for td in r.touchdowns}
    mid = 0.5 * (feet["left"] + feet["right"])
    tail = r.frames_t >= r.frames_t[-1] - 1.0
    assert np.max(np.ptp(r.com[tail, :2], axis=0)) < 0.01
    assert float(np.hypot(*(r.com[-1, :2] - mid))) < 0.05
