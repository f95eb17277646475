"""A plan walked under physics, with its video, figures and metrics (``gaitkeeper sim``).

:func:`run_physics` builds the world, runs :func:`sim.physics.walker.simulate` (psp's walker, the
default) or, with ``walker="cadence"``, :func:`sim.physics.cadence.simulate_cadence` with
:func:`sim.physics.cadence.keyframe_cadence` (the walker of scenarios 2-4), renders the
physical Cassie (``sim.render.render_video`` on the simulated frames), draws Fig. 8 with the
planned and the physical CoM and footholds, and returns the ``"physics"`` metrics of
``build/sim/metrics.json`` (issue 12's keys).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from sim.plan import LEFT, MotionPlan, Terrain

TRAJECTORY_NAME = "trajectory3d.png"
WALKERS = ("psp", "cadence")  # ``gaitkeeper sim --physics --walker``; the first is the default


def animation_of(run, com_target=None):
    """The simulated frames as a :class:`sim.cassie.Animation` (what the video renders)."""
    from sim.cassie import Animation

    n = len(run.frames_t)
    return Animation(times=run.frames_t, qpos=run.frames_qpos, mocap=run.frames_mocap,
                     com_target=run.com_plan if com_target is None else com_target,
                     foot_target=np.zeros((n, 2, 3)), stance=np.zeros((n, 2), dtype=bool), com=run.com,
                     feet=np.zeros((n, 2, 3)), com_offset=0.0)


def physics_figure(terrain: Terrain, plan: MotionPlan, run, path: Path) -> str:
    """Fig. 8 for a physics run: terrain, planned CoM (black) and the physical CoM (purple),
    planned footholds (blue left, red right) and the physical touch-downs (crosses), the
    obstacle's path; the fall, if any, marked.  Returns the path written."""
    from sim.render import finish_axes_3d, terrain_axes_3d

    plt, fig, ax = terrain_axes_3d(terrain)
    ax.plot(plan.com_pos[:, 0], plan.com_pos[:, 1], plan.com_pos[:, 2], color="black", lw=1.0, label="CoM (plan)")
    if len(run.com):
        ax.plot(run.com[:, 0], run.com[:, 1], run.com[:, 2], color="#6a1b9a", lw=1.4,
                label="CoM (Cassie, physics)")
    for foot, color in ((LEFT, "#1e88e5"), ("right", "#e53935")):
        pts = np.array([f.position for f in plan.foot_sequence(foot)])
        ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=8, color=color, depthshade=False, label=f"{foot} foothold (plan)")
        act = [td["actual"] for td in run.touchdowns if td["foot"] == foot]
        if act:
            a = np.array(act)
            ax.scatter(a[:, 0], a[:, 1], terrain.heights_at(a), s=22, marker="x",
                       color=color, depthshade=False, label=f"{foot} touch-down (physics)")
    if plan.obstacle_times.size:
        oz = terrain.heights_at(plan.obstacle_xy) + 0.3
        ax.plot(plan.obstacle_xy[:, 0], plan.obstacle_xy[:, 1], oz, color="#fb8c00", lw=1.5, label="obstacle")
    fall = run.metrics.get("fall")
    if fall is not None and len(run.com):
        c = run.com[-1]
        ax.scatter([c[0]], [c[1]], [c[2]], s=60, marker="*", color="#d50000", label=f"fall at {fall['time']} s")
    return finish_axes_3d(plt, fig, ax, terrain, plan, path)


def run_physics(plan: MotionPlan, terrain: Terrain, out_dir: Path, *, video: bool = True,
                progress: bool = False, workers: int = 2, walker: str = WALKERS[0]) -> dict:
    """Walk ``plan`` on ``terrain`` under physics with ``walker`` (one of :data:`WALKERS`: "psp"
    is :func:`sim.physics.walker.simulate`, "cadence" is
    :func:`sim.physics.cadence.simulate_cadence` with :func:`sim.physics.cadence.keyframe_cadence`;
    docs/sim-mujoco.md, "The default mission under physics (session 13)"); write the video, Fig. 7
    and Fig. 8 into ``out_dir``.  Returns {"physics": metrics, "video", "topdown", "trajectory",
    "skipped", "touchdowns"}; raises :class:`sim.world.ModelUnavailable` without a Cassie model and
    ValueError for an unknown ``walker``."""
    if walker not in WALKERS:
        raise ValueError(f"walker {walker!r}: expected one of {', '.join(WALKERS)}")
    if walker == "cadence":
        from sim.physics.cadence import keyframe_cadence, simulate_cadence

        def simulate(world, plan, progress=None):
            return simulate_cadence(world, plan, keyframe_cadence(), progress=progress)
    else:
        from sim.physics.walker import simulate
    from sim.render import VIDEO_NAME, render_video, topdown_figure, TOPDOWN_NAME
    from sim.world import build_world

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    world = build_world(terrain)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=round(plan.duration, 1), unit="s", desc="physics", file=sys.stderr, leave=False)

        def report(done, total):
            bar.n = round(max(done, 0.0), 1)
            bar.refresh()
    else:
        report = None
    run = simulate(world, plan, progress=report)
    if bar is not None:
        bar.close()
    result = {"physics": run.metrics, "skipped": [], "touchdowns": run.touchdowns, "video": None}
    result["topdown"] = topdown_figure(terrain, plan, out_dir / TOPDOWN_NAME)
    result["trajectory"] = physics_figure(terrain, plan, run, out_dir / TRAJECTORY_NAME)
    if video and len(run.frames_t) > 1:
        try:
            info = render_video(world, animation_of(run), out_dir / VIDEO_NAME, workers=workers, plan=plan)
            result["video"] = info["path"]
        except (RuntimeError, OSError) as exc:
            result["skipped"].append(f"video: {exc}")
    return result
