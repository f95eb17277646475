"""psp: time 10,000 keyframe transitions with their trajectories (target < 1 s, vectorised).

Workload: 10,000 (keyframe state, discrete action) pairs drawn with a fixed seed from the
states the viability analysis found reachable and the actions it allows there (psp.emit), so
every pair has a viable transition.  For each pair the keyframe policy picks the step length
and the next apex velocity (psp.policy, all candidates checked against Theorem 3.1), and the
step is sampled (40 CoM samples, psp.trajectory.sample_local) and placed in the world frame.

* vectorised: one ``KeyframePolicy.choose_discrete`` call and one ``sample_local`` call on
  all 10,000 pairs;
* baseline, measured in the same run: the scalar API in a Python loop
  (``choose_discrete`` and ``sample_local`` called once per pair) on the first
  ``BASELINE_N`` pairs, scaled to 10,000; both paths, and the one-decision API
  ``decide_discrete`` on 100 pairs, must agree on every decision.

With ``--quick`` the baseline loop runs on ``QUICK_BASELINE_N`` pairs (it dominates the run
time); the vectorised path still runs on all 10,000.
"""

from __future__ import annotations

import time

import numpy as np

N = 10_000
BASELINE_N = 1_000
QUICK_BASELINE_N = 200
TARGET_S = 1.0


def _workload(rng):
    from psp.emit import SITUATIONS, STEP_LENGTHS, analyse

    an = analyse()
    pairs = []
    sits = [s for s in SITUATIONS if an.reachable[s] and an.allowed[s] and not s[3]]
    for _ in range(N):
        sit = sits[rng.integers(len(sits))]
        v, a = an.reachable[sit][rng.integers(len(an.reachable[sit]))]
        combo = an.allowed[sit][rng.integers(len(an.allowed[sit]))]
        pairs.append((sit[1], v, a, combo))
    stance = np.array([p[0].lateral_sign for p in pairs], dtype=float)
    v = np.array([p[1] for p in pairs])
    dy2 = stance * np.array([p[2] for p in pairs])
    hc = np.array([p[3][0].radians for p in pairs])
    li = np.array([STEP_LENGTHS.index(p[3][1]) for p in pairs], dtype=float)
    dz = np.array([p[3][2].metres for p in pairs])
    stop = np.array([p[3][3] for p in pairs], dtype=float)
    yaw = rng.uniform(-np.pi, np.pi, N)
    return pairs, (v, dy2, stance, hc, li, dz, stop), yaw


def _to_world(loc, yaw):
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    return c * loc.x - s * loc.y, s * loc.x + c * loc.y


def main(args) -> int:
    from psp.keyframe import ApexState, DiscreteAction
    from psp.policy import KeyframePolicy
    from psp.trajectory import sample_local

    baseline_n = QUICK_BASELINE_N if getattr(args, "quick", False) else BASELINE_N
    rng = np.random.default_rng(0)
    pairs, arrays, yaw = _workload(rng)
    policy = KeyframePolicy(v_target=0.3)
    policy.choose_discrete(*(a[:10] for a in arrays))  # warm-up

    t0, c0 = time.perf_counter(), time.process_time()
    d, v_n, ok, step = policy.choose_discrete(*arrays)
    loc = sample_local(step, per_phase=20)
    wx, wy = _to_world(loc, yaw)
    t_vec, c_vec = time.perf_counter() - t0, time.process_time() - c0
    assert ok.all(), "every pair of the workload should be viable"
    samples = wx.size

    t0 = time.perf_counter()
    loop_d, loop_v = np.empty(baseline_n), np.empty(baseline_n)
    for i in range(baseline_n):
        row = [float(a[i]) for a in arrays]
        di, vi, _ok, one = policy.choose_discrete(*row)
        one_loc = sample_local(one, per_phase=20)
        _to_world(one_loc, yaw[i:i + 1])
        loop_d[i], loop_v[i] = di[0], vi[0]
    t_loop = (time.perf_counter() - t0) * N / baseline_n
    mismatches = int(np.sum((np.abs(loop_d - d[:baseline_n]) > 1e-12) | (np.abs(loop_v - v_n[:baseline_n]) > 1e-12)))
    # and the public one-decision API agrees too (not timed)
    for i in range(100):
        foot, v, a, (hc, length, height, stop) = pairs[i]
        dec = policy.decide_discrete(ApexState(v, 0.8, 0.0, foot.lateral_sign * a),
                                     DiscreteAction(foot, hc, length, height, stop))
        if not dec.ok or abs(dec.v_n - v_n[i]) > 1e-12 or abs(dec.action.d - d[i]) > 1e-12:
            mismatches += 1

    print(f"psp: {N} keyframe transitions with trajectories ({samples} CoM samples)")
    print(f"  vectorised            {t_vec:8.3f} s   ({N / t_vec:,.0f} transitions/s, {c_vec:.3f} s CPU)"
          f"   target < {TARGET_S} s")
    print(f"  scalar loop baseline  {t_loop:8.3f} s   (measured on {baseline_n}, scaled to {N})")
    print(f"  speed-up              {t_loop / t_vec:8.1f} x")
    print(f"  decisions that differ between the paths: {mismatches} of {baseline_n + 100}")
    if mismatches:
        return 1
    if t_vec >= TARGET_S:
        print(f"  note: above the {TARGET_S} s target on this machine")
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main(None))
