"""Speed of the MuJoCo stage (sim/cassie.py, sim/render.py) on the synthetic scenario.

Baselines measured in the same run:
- IK: our warm-started differential IK (3 daqp QP steps per frame from the previous frame)
  against a cold start from the ``home`` keyframe at every frame, iterated to the same
  accuracy (what one would do without temporal coherence);
- rendering: 2 worker processes against 1, on the same frames.
Skips (exit 0, with a message) without a Cassie model or a headless GL backend.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np


def _cold_start_fps(world, plan, frames: int, tol: float = 2e-3) -> tuple[float, int]:
    """Frames per second when each frame's IK starts from the home pose (re-placed under the
    CoM) and iterates until CoM and feet are within ``tol`` of their targets."""
    import mink

    from sim import cassie as C

    opt = C.IKOptions()
    model = world.model
    total_iters = 0
    times = np.linspace(plan.times[0], plan.times[-1], frames)
    start = time.perf_counter()
    for t in times:
        c = plan.com_at(t)
        ground = world.terrain.height_at(c[0], c[1])
        conf = mink.Configuration(model, C.initial_qpos(world, np.array([c[0], c[1], ground]), plan.torso_yaw(t)))
        com = mink.ComTask(cost=opt.com_cost)
        pelvis = mink.FrameTask("cassie/cassie-pelvis", "body", position_cost=0.0, orientation_cost=opt.pelvis_cost)
        pelvis.set_target(mink.SE3.from_rotation_and_translation(C._yaw_rotation(plan.torso_yaw(t)), np.zeros(3)))
        feet = {}
        targets = {}
        for side in ("left", "right"):
            pos, yaw, _ = C.foot_target(plan, world.terrain, side, t, opt.swing_clearance)
            feet[side] = mink.FrameTask(f"cassie/{side}-sole", "site", position_cost=opt.foot_position_cost,
                                        orientation_cost=opt.foot_orientation_cost)
            targets[side] = pos + np.array([0, 0, 0.02])
            feet[side].set_target(mink.SE3.from_rotation_and_translation(C._yaw_rotation(yaw), targets[side]))
        c = c + np.array([0, 0, C.com_offset(plan, world.terrain, opt.com_height)])
        com.set_target(c)
        posture = mink.PostureTask(model, cost=opt.posture_cost)
        posture.set_target(world.home_qpos)
        loops = mink.EqualityConstraintTask(model, cost=1.0)
        springs = mink.DofFreezingTask(model, dof_indices=[int(model.jnt_dofadr[model.joint("cassie/" + j).id])
                                                            for j in C.SPRING_JOINTS])
        tasks = [com, pelvis, feet["left"], feet["right"], posture]
        for _ in range(100):
            v = mink.solve_ik(conf, tasks, 1.0, "daqp", damping=opt.damping,
                              limits=[mink.ConfigurationLimit(model)], constraints=[loops, springs])
            conf.integrate_inplace(v, 1.0)
            total_iters += 1
            err = max(np.linalg.norm(conf.data.subtree_com[1] - c),
                      *(np.linalg.norm(conf.data.site_xpos[world.sole_sites[s]] - targets[s]) for s in targets))
            if err < tol:
                break
    return frames / (time.perf_counter() - start), total_iters


def main(args) -> int:
    from sim.cassie import IKOptions, animate
    from sim.menagerie import cassie_model_path
    from sim.plan import synthetic_scenario
    from sim.render import choose_gl_backend, render_video
    from sim.world import build_world

    xml = cassie_model_path(download=False)
    if xml is None:
        print("skipped: no Cassie model (set MENAGERIE_ROOT)")
        return 0
    terrain, plan = synthetic_scenario()
    world = build_world(terrain, xml)
    start = time.perf_counter()
    anim = animate(world, plan, IKOptions())
    wall = time.perf_counter() - start
    rep = anim.report
    warm = rep["ik_frames_per_second"]
    print(f"IK warm start: {len(anim.times)} frames, {warm:.0f} frames/s, {rep['ik_ms_per_solve']:.2f} ms per QP step, "
          f"{plan.duration / wall:.1f}x real time (plan {plan.duration:.1f} s in {wall:.2f} s wall incl. checks)")
    print(f"  accuracy: CoM {1e3 * rep['max_com_error']:.1f} mm, stance foot {1e3 * rep['max_stance_foot_error']:.2f} mm, "
          f"loop residual {rep['max_loop_residual']:.1e} m, ok={rep['ok']}")
    cold, iters = _cold_start_fps(world, plan, 40)
    print(f"IK cold start (baseline): {cold:.0f} frames/s ({iters / 40:.1f} QP steps per frame); "
          f"warm/cold speed ratio {warm / cold:.1f}x")

    backend = choose_gl_backend()
    if backend is None:
        print("rendering skipped: no headless GL backend")
        return 0 if rep["ok"] else 1
    n = 48
    idx = np.linspace(0, len(anim.times) - 1, n).astype(int)
    from dataclasses import replace

    sub = replace(anim, times=anim.times[idx] - anim.times[idx][0], qpos=anim.qpos[idx], mocap=anim.mocap[idx],
                  com=anim.com[idx])
    fps = (n - 1) / max(sub.times[-1], 1e-9)
    with tempfile.TemporaryDirectory() as tmp:
        r1 = render_video(world, sub, Path(tmp) / "w1.mp4", fps=fps, workers=1, backend=backend, max_frames=n)
        r2 = render_video(world, sub, Path(tmp) / "w2.mp4", fps=fps, workers=2, backend=backend, max_frames=n)
        same = Path(tmp, "w1.mp4").read_bytes() == Path(tmp, "w2.mp4").read_bytes()
    print(f"render 640x480 ({backend}): 1 worker {r1['frames'] / r1['seconds']:.2f} frames/s, "
          f"2 workers {r2['frames'] / r2['seconds']:.2f} frames/s, speed-up {r1['seconds'] / r2['seconds']:.2f}x "
          f"(incl. process start-up; llvmpipe itself already renders on all cores); identical bytes: {same}")
    per_frame = r2["seconds"] / r2["frames"]
    print(f"  => the default 450-frame video takes about {450 * per_frame / 60:.1f} min at this load")
    return 0 if rep["ok"] and same else 1
