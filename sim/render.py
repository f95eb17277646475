"""Pictures of a run: the MuJoCo video of Cassie, a top-down grid figure (paper Fig. 7) and a
3D trajectory figure (paper Fig. 8); and :func:`render_run`, the one call the executor makes.

Video: headless MuJoCo rendering (``MUJOCO_GL=egl`` through Mesa; ``osmesa`` when EGL cannot
make a context), frames rendered by ``workers`` processes in order and encoded to H.264 MP4 by
imageio-ffmpeg with bit-exact flags, so the same inputs give the same bytes.  Rendering costs
about 0.2 s per 640x480 frame per core here (0.4 s with shadows), so the video is capped at
``max_frames`` frames: a plan longer than ``max_frames / fps`` seconds plays faster than real
time (the speed-up is reported).

Figures: matplotlib (Agg), PNG without the software-version metadata.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import subprocess
import sys
import time
from functools import lru_cache
from pathlib import Path
from typing import Callable

import numpy as np

from sim.plan import LEFT, CoarseState, MotionPlan, Terrain, plan_to_dict, terrain_to_dict
from gaitkeeper import fileio, interrupt
from sim.workers import WorkerPool, ordered

VIDEO_NAME = "cassie.mp4"
TOPDOWN_NAME = "topdown.png"
TRAJECTORY_NAME = "trajectory3d.png"
CHECKS_NAME = "mujoco_checks.json"
ANIMATION_NAME = "topdown.gif"


# --------------------------------------------------------------------------------------------
# Headless GL
# --------------------------------------------------------------------------------------------

_PROBE = (
    "import mujoco\n"
    "m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom size=\"1\"/></worldbody></mujoco>')\n"
    "r = mujoco.Renderer(m, 8, 8); d = mujoco.MjData(m); r.update_scene(d); r.render(); r.close()\n"
)


@lru_cache(maxsize=None)
def choose_gl_backend(preferred: str | None = None) -> str | None:
    """The first of ``preferred`` / ``$MUJOCO_GL`` / egl / osmesa with which MuJoCo can render
    a tiny scene in a fresh process (a process cannot switch GL backends once it has rendered),
    or None when none works.  The answer is cached for the process."""
    order = []
    for b in (preferred, os.environ.get("MUJOCO_GL"), "egl", "osmesa"):
        if b and b not in order:
            order.append(b)
    for backend in order:
        env = dict(os.environ, MUJOCO_GL=backend, PYOPENGL_PLATFORM=backend)
        try:
            ok = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True,
                                timeout=60).returncode == 0
        except (OSError, subprocess.TimeoutExpired):
            ok = False
        if ok:
            return backend
    return None


# --------------------------------------------------------------------------------------------
# Video
# --------------------------------------------------------------------------------------------


def camera_track(com: np.ndarray, yaw: np.ndarray, fps: float, smooth_seconds: float = 1.5,
                 distance: float = 3.8, elevation: float = -22.0, side: float = 55.0) -> np.ndarray:
    """Free-camera parameters per video frame: rows (lookat x, y, z, distance, azimuth [deg],
    elevation [deg]).  The camera looks at the CoM and from behind-and-beside the robot
    (``side`` degrees off its heading); both are smoothed by a moving average over
    ``smooth_seconds`` so the view does not shake with each step."""
    n = len(com)
    k = max(1, int(round(smooth_seconds * fps)))
    pad = lambda a: np.concatenate([np.repeat(a[:1], k, 0), a, np.repeat(a[-1:], k, 0)])  # noqa: E731
    kernel = np.ones(2 * k + 1) / (2 * k + 1)
    look = np.column_stack([np.convolve(pad(com[:, i]), kernel, "valid") for i in range(3)])
    yaw_s = np.convolve(pad(np.unwrap(yaw)), kernel, "valid")
    out = np.zeros((n, 6))
    out[:, :3] = look
    out[:, 2] -= 0.2
    out[:, 3] = distance
    out[:, 4] = np.degrees(yaw_s) + side
    out[:, 5] = elevation
    return out


def _worker_init(terrain_dict, cassie_xml, size, backend, shadows=False, obstacles=1):
    interrupt.worker_init()  # ignore Ctrl-C (the parent stops the pool), die with the parent
    os.environ["MUJOCO_GL"] = backend
    os.environ["PYOPENGL_PLATFORM"] = backend
    import mujoco

    from sim.plan import terrain_from_dict
    from sim.world import build_world

    global _W, _R, _D, _CAM, _OPT
    _W = build_world(terrain_from_dict(terrain_dict), Path(cassie_xml), offscreen=size, obstacles=obstacles)
    _R = mujoco.Renderer(_W.model, size[1], size[0])
    _D = mujoco.MjData(_W.model)
    _CAM = mujoco.MjvCamera()
    global _OPT, _SHADOWS, _BASE_RGBA
    _SHADOWS = bool(shadows)
    _BASE_RGBA = _W.model.geom_rgba.copy()
    _OPT = mujoco.MjvOption()
    # Cassie's collision capsules (geom group 3) when the model has no visual meshes (offline)
    _OPT.geomgroup[3] = 0 if _W.cassie_has_visuals else 1


def _render_chunk(job):
    import mujoco

    out = []
    for qpos, mocap, cam, shade, more in zip(*job):
        _tint_cells(shade)
        _D.qpos[:] = qpos
        _D.mocap_pos[_W.obstacle_mocap] = mocap
        for m_id, pos in zip(_W.other_obstacle_mocaps, more):
            _D.mocap_pos[m_id] = pos
        mujoco.mj_forward(_W.model, _D)  # also places the lights (mj_camlight), not just the bodies
        _CAM.lookat[:] = cam[:3]
        _CAM.distance, _CAM.azimuth, _CAM.elevation = cam[3], cam[4], cam[5]
        # twice: one update of the abstract scene depends slightly on the previous frame's
        # (faint differences in the far floor), so a frame would depend on which worker
        # rendered what before it; the second update depends on this frame only
        _R.update_scene(_D, _CAM, _OPT)
        _R.update_scene(_D, _CAM, _OPT)
        _R.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = _SHADOWS
        out.append(_R.render().tobytes())
    return out


#: Cell shades of the video, as in the top-down figure: none (no coarse state yet), seen by the
#: robot, believed to hold the obstacle, hidden.
SHADE_NONE, SHADE_VISIBLE, SHADE_BELIEF, SHADE_HIDDEN = 0, 1, 2, 3


def cell_shades(terrain, plan: MotionPlan, times: np.ndarray) -> np.ndarray:
    """(len(times), rows*cols) int8 shades, row-major: each frame takes the last coarse state at
    or before its time (paper Fig. 7 colours: visible, belief, hidden); static obstacle cells
    keep SHADE_NONE."""
    out = np.zeros((len(times), terrain.rows * terrain.cols), dtype=np.int8)
    starts = np.array([c.time for c in plan.coarse])
    for k, t in enumerate(times):
        i = int(np.searchsorted(starts, t + 1e-9)) - 1 if len(starts) else -1
        if i < 0:
            continue
        snap = plan.coarse[i]
        for r in range(terrain.rows):
            for c in range(terrain.cols):
                if (r, c) in terrain.obstacles:
                    continue
                cell = (r, c)
                believed = cell in snap.belief_cells or any(cell in b for _, _, b in snap.others)
                out[k, r * terrain.cols + c] = (SHADE_VISIBLE if cell in snap.visible_cells else
                                                SHADE_BELIEF if believed else SHADE_HIDDEN)
    return out


def _tint_cells(shade) -> None:
    """Colour the worker's floor boxes by ``shade`` (see :func:`cell_shades`)."""
    cols = _W.terrain.cols
    for (r, c), g in _W.cell_geoms.items():
        base = _BASE_RGBA[g]
        s = int(shade[r * cols + c])
        rgb = base[:3]
        if s == SHADE_VISIBLE:
            rgb = 0.75 * rgb + 0.25
        elif s == SHADE_BELIEF:
            rgb = 0.4 * rgb + 0.6 * np.array([0.45, 0.45, 0.45])
        elif s == SHADE_HIDDEN:
            rgb = 0.45 * rgb
        _W.model.geom_rgba[g, :3] = rgb


def render_video(world, anim, path: Path, *, width: int = 640, height: int = 480, fps: float = 15.0,
                 max_frames: int = 450, workers: int = 2, backend: str | None = None,
                 shadows: bool = False, plan: MotionPlan | None = None,
                 progress: Callable[[int, int], None] | None = None) -> dict:
    """Render the :class:`~sim.cassie.Animation` ``anim`` of ``world`` to an MP4 at ``path``.

    Frames are taken at ``fps`` per second of plan time, or sparser when that would exceed
    ``max_frames`` (then the video is a time-lapse).  ``workers`` processes render (each builds
    its own copy of the world); ``backend`` is the GL backend (default :func:`choose_gl_backend`);
    ``plan``: when given, the floor of each cell is tinted by the plan's coarse states like the
    top-down figure (light: seen, grey: believed obstacle cells, dark: hidden).
    ``shadows=True`` adds the spotlight's shadows at about twice the cost (0.44 against 0.21 s per
    frame per core measured here), so they are off by default.
    Returns {"path", "frames", "fps", "speedup", "backend", "seconds", "seconds_per_frame"}.
    Raises RuntimeError when no GL backend works."""
    import imageio_ffmpeg

    backend = backend or choose_gl_backend()
    if backend is None:
        raise RuntimeError("no headless GL backend works (tried egl and osmesa)")
    duration = float(anim.times[-1] - anim.times[0])
    frames = int(min(max_frames, max(1, math.floor(duration * fps) + 1)))
    speedup = max(1.0, duration * fps / max(frames - 1, 1)) if frames > 1 else 1.0
    sample_t = anim.times[0] + np.arange(frames) * speedup / fps
    idx = np.clip(np.searchsorted(anim.times, sample_t - 1e-9), 0, len(anim.times) - 1)
    yaw = np.array([_yaw_of_quat(q[3:7]) for q in anim.qpos[idx]])
    cams = camera_track(anim.com[idx], yaw, fps)
    if plan is not None and plan.coarse:
        shades = cell_shades(world.terrain, plan, anim.times[idx])
    else:
        shades = np.zeros((frames, world.terrain.rows * world.terrain.cols), dtype=np.int8)
    chunk = 6
    more = anim.other_mocap if anim.other_mocap is not None else np.zeros((len(anim.times), 0, 3))
    jobs = [(anim.qpos[idx[i:i + chunk]], anim.mocap[idx[i:i + chunk]], cams[i:i + chunk], shades[i:i + chunk],
             more[idx[i:i + chunk]]) for i in range(0, frames, chunk)]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with fileio.replacing(path) as tmp:  # a killed run leaves no half video
        writer = imageio_ffmpeg.write_frames(
            str(tmp), (width, height), fps=fps, codec="libx264", pix_fmt_out="yuv420p",
            macro_block_size=8, ffmpeg_log_level="error",
            output_params=["-threads", "1", "-preset", "veryfast", "-crf", "23",
                           "-fflags", "+bitexact", "-flags:v", "+bitexact", "-map_metadata", "-1"])
        writer.send(None)
        start = time.perf_counter()
        done = 0
        init = (terrain_to_dict(world.terrain), str(world.cassie_xml), (width, height), backend, shadows,
                1 + len(world.other_obstacle_mocaps))
        # spawned children read MUJOCO_GL when they first import mujoco, which may happen before
        # _worker_init runs (when they re-import the parent's main module), so set it in the
        # environment they inherit
        saved = {k: os.environ.get(k) for k in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
        os.environ["MUJOCO_GL"] = os.environ["PYOPENGL_PLATFORM"] = backend
        # sim.workers (not a ProcessPoolExecutor): a worker that dies is an error here, and an
        # interrupt kills the workers at once (they ignore SIGINT and die with this process,
        # see gaitkeeper.interrupt) and ffmpeg too; fileio removes the half video.
        try:
            with WorkerPool(_render_chunk, workers, context="spawn", initializer=_worker_init,
                            initargs=init) as pool:
                for images in ordered(pool.run([[job] for job in jobs]), [1] * len(jobs)):
                    for img in images:
                        writer.send(img)
                    done += len(images)
                    if progress is not None:
                        progress(done, frames)
        except RuntimeError as exc:
            writer.close()
            raise RuntimeError(f"rendering failed: {exc}") from None
        except BaseException:
            with contextlib.suppress(BaseException):
                writer.throw(KeyboardInterrupt())  # imageio-ffmpeg kills ffmpeg without waiting
            raise
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
        writer.close()
    seconds = time.perf_counter() - start
    return {"path": str(path), "frames": frames, "fps": fps, "speedup": speedup, "backend": backend,
            "size": [width, height], "seconds": seconds, "seconds_per_frame": seconds / frames}


def _yaw_of_quat(q) -> float:
    w, x, y, z = q
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


# --------------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------------


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> str:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with fileio.replacing(path) as tmp:
        fig.savefig(tmp, dpi=120, metadata={"Software": None}, bbox_inches="tight")
    return str(path)


def pick_snapshot(plan: MotionPlan) -> CoarseState | None:
    """The coarse snapshot the top-down figure shows by default: the first one after the start
    in which the obstacle is out of sight and believed in more than one cell (the belief case
    of Fig. 7a; at the start if only then),
    else the first with the obstacle visible, else the last, else None."""
    if not plan.coarse:
        return None
    for c in plan.coarse:  # after the start: at t = 0 nothing has happened yet
        if c.time > 0 and not c.obstacle_visible and len(c.belief_cells) > 1:
            return c
    for c in plan.coarse:
        if not c.obstacle_visible and len(c.belief_cells) > 1:
            return c
    for c in plan.coarse:
        if c.obstacle_visible:
            return c
    return plan.coarse[-1]


def closest_belief_point(terrain: Terrain, robot_xy, cells) -> tuple[float, float] | None:
    """Centre of the belief cell nearest (Euclidean, ties by (row, col)) to ``robot_xy``: the
    closest the obstacle could be, as the planner believes (the pink circle of Fig. 7)."""
    if not cells:
        return None
    best = min(sorted(cells), key=lambda c: math.dist(terrain.cell_center(c), robot_xy))
    return terrain.cell_center(best)


def snapshot_at(plan: MotionPlan, t: float) -> CoarseState | None:
    """The coarse decision in force at plan time ``t``: the last one at or before ``t``."""
    best = None
    for c in plan.coarse:
        if c.time <= t + 1e-9:
            best = c
    return best if best is not None else (plan.coarse[0] if plan.coarse else None)


_VISIBLE, _BELIEF, _HIDDEN, _WALL = "white", "#9e9e9e", "#303030", "#c62828"


#: Colours of the second and further obstacles (the first is orange) in the top-down figure.
OTHER_OBSTACLE_COLOURS = ("#00897b", "#8e24aa", "#6d4c41", "#546e7a")


class _TopDown:
    """The top-down figure of paper Fig. 7, drawn once and updated per moment (so the animation
    redraws only what moves).  Reads the terrain, the plan and the goals [(label, cells)]."""

    def __init__(self, terrain: Terrain, plan: MotionPlan, goals=None):
        plt = _pyplot()
        from matplotlib.lines import Line2D
        from matplotlib.patches import Circle, Patch, Rectangle

        self.plt, self.terrain, self.plan = plt, terrain, plan
        w, h = terrain.extent
        goals = list(goals) if goals is not None else [("", [g]) for g in terrain.goals]
        extra = 0.25 * len(goals)
        self.fig, ax = plt.subplots(figsize=(max(6.0, 2.0 + 1.1 * terrain.cols), 2.0 + 1.1 * terrain.rows + extra))
        self.ax = ax
        self.cells, self.labels = {}, {}
        for r in range(terrain.rows):
            for c in range(terrain.cols):
                cell = (r, c)
                x0, x1, y0, y1 = terrain.cell_bounds(cell)
                wall = cell in terrain.obstacles
                self.cells[cell] = ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor=_WALL if wall else _VISIBLE,
                                                          edgecolor="black", lw=1.0))
                self.labels[cell] = ax.text(x0 + 0.1, y0 + 0.1, f"r{r}c{c}  z={terrain.ground[r][c]:+.2f}", fontsize=6,
                                            color="white" if wall else "black")
        for i, (label, cells) in enumerate(goals):
            for cell in cells:
                x0, x1, y0, y1 = terrain.cell_bounds(cell)
                ax.add_patch(Rectangle((x0 + 0.15, y0 + 0.15), x1 - x0 - 0.3, y1 - y0 - 0.3,
                                       facecolor="none", edgecolor="#2e7d32", lw=4))
                ax.text(x1 - 0.2, y1 - 0.25, f"G{i + 1}", ha="right", va="top", fontsize=8, color="#2e7d32",
                        weight="bold", zorder=7)
        for name, cell in sorted(terrain.names.items()):
            x, y = terrain.cell_center(cell)
            ax.text(x, y + 0.9, name, ha="center", fontsize=7, color="#2e7d32", weight="bold")
        for st in terrain.stairs:
            ax.add_patch(Rectangle((st.x_min, st.y_min), st.x_max - st.x_min, st.y_max - st.y_min,
                                   facecolor="none", edgecolor="#8d6e63", hatch="///", lw=0.6))
        self.com_line, = ax.plot([], [], color="#1565c0", lw=0.8, alpha=0.6)
        self.track, = ax.plot([], [], color="#fb8c00", lw=0.8, ls=":", alpha=0.8)
        self.robot = ax.add_patch(Circle((0, 0), 0.55, facecolor="#1e88e5", edgecolor="black", zorder=5, visible=False))
        self.obstacle = ax.add_patch(Circle((0, 0), 0.5, facecolor="#fb8c00", edgecolor="black", zorder=5,
                                            visible=False))
        self.pink = ax.add_patch(Circle((0, 0), 0.6, facecolor="none", edgecolor="#ec407a", lw=3, zorder=6,
                                        visible=False))
        names = list(plan.info.get("obstacle_names", ())) or ["obstacle"] + [
            f"obstacle {k + 2}" for k in range(len(plan.other_obstacles))]
        self.others = []  # per further obstacle: (circle, track, closest believed, believed-cell dots)
        for k in range(max(len(plan.other_obstacles), max((len(c.others) for c in plan.coarse), default=0))):
            colour = OTHER_OBSTACLE_COLOURS[k % len(OTHER_OBSTACLE_COLOURS)]
            track, = ax.plot([], [], color=colour, lw=0.8, ls=":", alpha=0.8)
            dots, = ax.plot([], [], ls="", marker="x", color=colour, ms=6, mew=1.5, zorder=4)
            self.others.append((ax.add_patch(Circle((0, 0), 0.5, facecolor=colour, edgecolor="black", zorder=5,
                                                    visible=False)), track,
                                ax.add_patch(Circle((0, 0), 0.7, facecolor="none", edgecolor=colour, lw=3, ls="--",
                                                    zorder=6, visible=False)), dots))
        handles = [Patch(facecolor=_VISIBLE, edgecolor="black", label="visible"),
                   Patch(facecolor=_BELIEF, edgecolor="black", label="believed obstacle cells"),
                   Patch(facecolor=_HIDDEN, edgecolor="black", label="hidden"),
                   Patch(facecolor=_WALL, edgecolor="black", label="static obstacle"),
                   Patch(facecolor="none", edgecolor="#2e7d32", lw=3, label="goal"),
                   Line2D([], [], marker="o", ls="", color="#1e88e5", markeredgecolor="black", ms=9, label="robot"),
                   Line2D([], [], marker="o", ls="", color="#fb8c00", markeredgecolor="black", ms=9,
                          label=names[0] if self.others else "obstacle"),
                   Line2D([], [], marker="o", ls="", color="none", markeredgecolor="#ec407a", mew=2, ms=10,
                          label="closest believed obstacle" + (f" ({names[0]})" if self.others else ""))]
        for k in range(len(self.others)):
            colour = OTHER_OBSTACLE_COLOURS[k % len(OTHER_OBSTACLE_COLOURS)]
            name = names[k + 1] if k + 1 < len(names) else f"obstacle {k + 2}"
            handles += [Line2D([], [], marker="o", ls="", color=colour, markeredgecolor="black", ms=9, label=name),
                        Line2D([], [], marker="x", ls="--", color=colour, mew=1.5, ms=6,
                               label=f"{name}: believed cells, closest")]
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=4, fontsize=7, frameon=False)
        if any(label for label, _ in goals):
            text = "\n".join(f"G{i + 1}: {label}" for i, (label, _) in enumerate(goals))
            ax.text(0.0, -0.24, text, transform=ax.transAxes, fontsize=7, va="top",
                    color="#2e7d32")
        ax.set_xlim(0, w)
        ax.set_ylim(0, h)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        self.title = ax.set_title("coarse grid", fontsize=9)
        self.fig.tight_layout()

    def update(self, t: float | None, snap: CoarseState | None) -> None:
        """Show the moment ``t`` [s] of the plan under the coarse decision ``snap`` (None: the
        bare grid and the whole CoM path)."""
        terrain, plan = self.terrain, self.plan
        for cell, patch in self.cells.items():
            if cell in terrain.obstacles:
                continue
            believed = snap is not None and (cell in snap.belief_cells or any(cell in b for _, _, b in snap.others))
            color = (_VISIBLE if snap is None or cell in snap.visible_cells else
                     _BELIEF if believed else _HIDDEN)
            patch.set_facecolor(color)
            self.labels[cell].set_color("white" if color == _HIDDEN else "black")
        if t is None or snap is None:
            self.com_line.set_data(plan.com_pos[:, 0], plan.com_pos[:, 1])
            for artist in (self.robot, self.obstacle, self.pink, *(o[0] for o in self.others), *(o[2] for o in self.others)):
                artist.set_visible(False)
            for line in (self.track, *(o[1] for o in self.others), *(o[3] for o in self.others)):
                line.set_data([], [])
            self.title.set_text("coarse grid")
            return
        self.com_line.set_data(plan.com_pos[:, 0], plan.com_pos[:, 1])
        com = plan.com_at(t)  # the robot where it really is, inside its coarse cell
        robot_xy = (float(com[0]), float(com[1]))
        self.robot.set_center(robot_xy)
        self.robot.set_visible(True)
        obst = plan.obstacle_at(t)
        if plan.obstacle_times.size:  # the obstacle's track up to this moment
            past = plan.obstacle_times <= t
            track = np.vstack([plan.obstacle_xy[past], plan.obstacle_at(t)])
            self.track.set_data(track[:, 0], track[:, 1])
        if obst is None and snap.obstacle_cell is not None:
            obst = terrain.cell_center(snap.obstacle_cell)
        self.obstacle.set_visible(obst is not None)
        if obst is not None:
            self.obstacle.set_center(tuple(obst))
            self.obstacle.set_alpha(1.0 if snap.obstacle_visible else 0.45)
        pink = None if snap.obstacle_visible else closest_belief_point(terrain, robot_xy, snap.belief_cells)
        self.pink.set_visible(pink is not None)
        if pink is not None:
            self.pink.set_center(pink)
        seen = [snap.obstacle_visible]
        for k, (circle, line, closest, dots) in enumerate(self.others):
            times, xy = plan.other_obstacles[k] if k < len(plan.other_obstacles) else (np.zeros(0), np.zeros((0, 2)))
            cell, visible, believed = snap.others[k] if k < len(snap.others) else (None, False, frozenset())
            seen.append(visible)
            at = None
            if times.size:
                at = np.array([np.interp(t, times, xy[:, i]) for i in range(2)])
                past = times <= t
                trail = np.vstack([xy[past], at])
                line.set_data(trail[:, 0], trail[:, 1])
            elif cell is not None:
                at = np.asarray(terrain.cell_center(cell))
            circle.set_visible(at is not None)
            if at is not None:
                circle.set_center(tuple(at))
                circle.set_alpha(1.0 if visible else 0.45)
            near = None if visible else closest_belief_point(terrain, robot_xy, believed)
            closest.set_visible(near is not None)
            if near is not None:
                closest.set_center(near)
            centres = [terrain.cell_center(c) for c in sorted(believed)] if not visible else []
            dots.set_data([x for x, _ in centres], [y for _, y in centres])
        if self.others:
            self.title.set_text(f"t = {t:.1f} s, robot {snap.robot_cell}, obstacles seen "
                                f"{sum(seen)} of {len(seen)}")
            return
        self.title.set_text(f"t = {t:.1f} s, robot {snap.robot_cell}, obstacle "
                            f"{'seen' if snap.obstacle_visible else 'out of sight'}")

    def save(self, path: Path) -> str:
        return _save(self.fig, path)

    def rgb(self) -> np.ndarray:
        """The current figure as an RGB array (for the animation)."""
        self.fig.canvas.draw()
        return np.asarray(self.fig.canvas.buffer_rgba())[:, :, :3].copy()

    def close(self) -> None:
        self.plt.close(self.fig)


def topdown_figure(terrain: Terrain, plan: MotionPlan, path: Path, *,
                   snapshot: CoarseState | None = None, at: float | None = None, goals=None) -> str:
    """Draw the coarse grid at one moment, like paper Fig. 7, to ``path`` (PNG).

    White: cells the robot sees; grey: out-of-sight cells where the obstacle may be (the belief);
    dark: other out-of-sight cells; red: static obstacles; green: goals (numbered G1.., their
    source text listed below); blue circle: the robot; orange circle: the obstacle; pink
    circle: the closest believed obstacle position (when out of sight); thin blue line: the CoM
    path; dotted orange: the obstacle's track so far; labels: cell names and ground heights.
    ``at``: the plan time shown (the coarse decision in force then, :func:`snapshot_at`);
    otherwise ``snapshot`` (default :func:`pick_snapshot`) at its own time.  ``goals``:
    [(label, cells)] (default: the terrain's goal cells, unlabelled).  Returns the path written."""
    if at is not None:
        snap = snapshot_at(plan, at)
        t = at
    else:
        snap = snapshot if snapshot is not None else pick_snapshot(plan)
        t = None if snap is None else snap.time
    view = _TopDown(terrain, plan, goals)
    try:
        view.update(t, snap)
        return view.save(path)
    finally:
        view.close()


def topdown_animation(terrain: Terrain, plan: MotionPlan, path: Path, *, frames: int = 40,
                      seconds: float = 10.0, goals=None, dpi: float = 60.0) -> str:
    """The top-down view of the whole run as an animated GIF at ``path`` (Fig. 7 in motion):
    ``frames`` moments evenly spread over the plan, played in ``seconds``, drawn at ``dpi``.  Written with
    Pillow (matplotlib's own dependency), so the same plan gives the same bytes."""
    from PIL import Image

    t0, t1 = float(plan.times[0]), float(plan.times[-1])
    n = max(1, int(frames))
    times = [t0 + (t1 - t0) * k / max(n - 1, 1) for k in range(n)]
    view = _TopDown(terrain, plan, goals)
    view.fig.set_dpi(dpi)  # frames at a screen resolution: drawing them is the cost
    images = []
    try:
        for t in times:
            view.update(t, snapshot_at(plan, t))
            images.append(Image.fromarray(view.rgb()).quantize(colors=32, method=Image.Quantize.FASTOCTREE,
                                                                dither=Image.Dither.NONE))
    finally:
        view.close()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with fileio.replacing(path) as tmp:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:],
                       duration=max(20, int(1000 * seconds / n)), loop=0, optimize=False)
    return str(path)


def trajectory_figure(terrain: Terrain, plan: MotionPlan, path: Path, *, anim=None) -> str:
    """Draw the run in 3D, like paper Fig. 8, to ``path`` (PNG): the terrain (cell plateaus,
    stair treads, static obstacles), the planned CoM trajectory (and Cassie's IK CoM when
    ``anim`` is given), the footholds (blue left, red right) and the obstacle trajectory
    (orange).  Returns the path written."""
    plt, fig, ax = terrain_axes_3d(terrain)
    ax.plot(plan.com_pos[:, 0], plan.com_pos[:, 1], plan.com_pos[:, 2], color="black", lw=1.2, label="CoM (plan)")
    if anim is not None:
        ax.plot(anim.com[:, 0], anim.com[:, 1], anim.com[:, 2], color="#6a1b9a", lw=0.8, ls="--",
                label="CoM (Cassie IK)")
    for foot, color in ((LEFT, "#1e88e5"), ("right", "#e53935")):
        pts = np.array([f.position for f in plan.foot_sequence(foot)])
        ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=8, color=color, depthshade=False, label=f"{foot} foothold")
    if plan.obstacle_times.size:
        oz = terrain.heights_at(plan.obstacle_xy) + 0.3
        ax.plot(plan.obstacle_xy[:, 0], plan.obstacle_xy[:, 1], oz, color="#fb8c00", lw=1.5, label="obstacle")
    names = list(plan.info.get("obstacle_names", ()))
    for k, (_, xy) in enumerate(plan.other_obstacles):  # the second and further obstacles
        name = names[k + 1] if k + 1 < len(names) else f"obstacle {k + 2}"
        ax.plot(xy[:, 0], xy[:, 1], terrain.heights_at(xy) + 0.3, color=OTHER_OBSTACLE_COLOURS[k % len(OTHER_OBSTACLE_COLOURS)],
                lw=1.5, label=name)
    return finish_axes_3d(plt, fig, ax, terrain, plan, path)


def terrain_axes_3d(terrain: Terrain):
    """(pyplot, figure, 3D axes) with the terrain of Fig. 8 drawn: the cell plateaus, the stair
    treads and the static obstacles."""
    plt = _pyplot()
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    fig = plt.figure(figsize=(9, 6))
    ax = fig.add_subplot(projection="3d")
    polys, colors = [], []
    for r in range(terrain.rows):
        for c in range(terrain.cols):
            x0, x1, y0, y1 = terrain.cell_bounds((r, c))
            z = terrain.ground[r][c]
            polys.append([(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)])
            colors.append("#b0bec5" if (r + c) % 2 else "#cfd8dc")
    for st in terrain.stairs:
        z = st.top
        polys.append([(st.x_min, st.y_min, z), (st.x_max, st.y_min, z), (st.x_max, st.y_max, z), (st.x_min, st.y_max, z)])
        colors.append("#a1887f")
    ax.add_collection3d(Poly3DCollection(polys, facecolors=colors, edgecolors="#78909c", linewidths=0.3, alpha=0.5))
    for r, c in sorted(terrain.obstacles):
        x0, x1, y0, y1 = terrain.cell_bounds((r, c))
        m = 0.05 * terrain.cell_size
        ax.bar3d(x0 + m, y0 + m, terrain.ground[r][c], x1 - x0 - 2 * m, y1 - y0 - 2 * m,
                 terrain.obstacle_height, color="#e53935", alpha=0.35, shade=True)
    return plt, fig, ax


def finish_axes_3d(plt, fig, ax, terrain: Terrain, plan: MotionPlan, path: Path) -> str:
    """Limits (the map, the ground and the CoM's heights), labels, view and legend of a Fig. 8
    figure; saves it to ``path`` and returns the path written."""
    w, h = terrain.extent
    zs = [v for row in terrain.ground for v in row] + list(plan.com_pos[:, 2])
    z0, z1 = min(zs) - 0.1, max(max(zs), terrain.obstacle_height) + 0.1
    ax.set_xlim(0, w)
    ax.set_ylim(0, h)
    ax.set_zlim(z0, z1)
    ax.set_box_aspect((w, h, max(1.5 * (z1 - z0), 0.15 * max(w, h))))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.view_init(elev=35, azim=-60)
    ax.legend(loc="upper left", fontsize=7)
    fig.tight_layout()
    out = _save(fig, path)
    plt.close(fig)
    return out


# --------------------------------------------------------------------------------------------
# The executor's entry point
# --------------------------------------------------------------------------------------------


def render_run(plan: MotionPlan, terrain: Terrain, out_dir: Path, *, video: bool = True,
               ik_options=None, width: int = 640, height: int = 480, fps: float = 15.0,
               max_frames: int = 450, workers: int = 2, cassie_xml: Path | None = None,
               snapshot: CoarseState | None = None, shadows: bool = False, progress: bool = False,
               cassie: bool = True, snapshots: tuple[float, ...] = (), animation: bool = False,
               goals=None) -> dict:
    """Turn a plan into checks and pictures under ``out_dir`` (docs/sim-mujoco.md).

    Reads: ``plan`` and ``terrain`` (``sim/plan.py``); ``video``: also render the MP4 (the slow
    part); ``ik_options``: :class:`sim.cassie.IKOptions`; video size, ``fps``, ``max_frames``,
    ``workers`` and ``shadows`` as in :func:`render_video`; ``cassie_xml`` (default: from the menagerie);
    ``snapshot``: the coarse decision the top-down figure shows (default :func:`pick_snapshot`);
    ``progress``: show tqdm bars on stderr; ``cassie``: False skips the Cassie model (and so
    the IK checks and the video) on purpose; ``snapshots``: plan times [s] of extra top-down
    figures ``topdown_t<T>.png``; ``animation``: also write ``topdown.gif`` (the whole run);
    ``goals``: [(label, cells)] drawn and listed in the top-down figures.
    Writes ``topdown.png`` (Fig. 7), ``trajectory3d.png`` (Fig. 8), ``mujoco_checks.json``
    (the IK checks, keys sorted; no timings, so the file is deterministic) and, when ``video`` and a GL backend exist,
    ``cassie.mp4``.
    Returns a dict: ``topdown``, ``trajectory``, ``checks_json``, ``video`` (paths as strings, or
    None for what was not written), ``checks`` (:func:`sim.cassie.summarise` report, or None
    when no Cassie model could be had), ``ok`` (checks passed; None without a model),
    ``skipped`` (list of reasons for what was not done), ``timing`` (seconds, frames per
    second of IK and rendering)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    result: dict = {"video": None, "checks": None, "ok": None, "skipped": [], "timing": {}}
    anim = world = None
    bars = _progress_bars(progress)
    if not cassie:  # skipped on purpose: MuJoCo and mink are not even imported
        result["skipped"].append("Cassie: not loaded (--no-cassie)")
    else:
        from sim.cassie import IKOptions, animate
        from sim.world import ModelUnavailable, build_world

        try:
            start = time.perf_counter()
            world = build_world(terrain, cassie_xml, offscreen=(width, height),
                                obstacles=1 + len(plan.other_obstacles))
            result["timing"]["build_world_s"] = time.perf_counter() - start
            start = time.perf_counter()
            anim = animate(world, plan, ik_options or IKOptions(), progress=bars("IK"))
            result["timing"]["ik_s"] = time.perf_counter() - start
            result["timing"]["ik_frames_per_second"] = anim.report["ik_frames_per_second"]
            result["timing"]["ik_ms_per_solve"] = anim.report["ik_ms_per_solve"]
            result["checks"] = {k: v for k, v in anim.report.items() if not k.startswith("ik_")}
            result["ok"] = bool(anim.report["ok"])
        except ModelUnavailable as exc:
            result["skipped"].append(f"Cassie: {exc}")
    result["topdown"] = topdown_figure(terrain, plan, out_dir / TOPDOWN_NAME, snapshot=snapshot, goals=goals)
    result["snapshots"] = [topdown_figure(terrain, plan, out_dir / f"topdown_t{t:g}.png", at=t, goals=goals)
                           for t in snapshots]
    result["animation"] = (topdown_animation(terrain, plan, out_dir / ANIMATION_NAME, goals=goals)
                           if animation else None)
    result["trajectory"] = trajectory_figure(terrain, plan, out_dir / TRAJECTORY_NAME, anim=anim)
    if video and anim is not None:
        try:
            info = render_video(world, anim, out_dir / VIDEO_NAME, width=width, height=height, fps=fps,
                                max_frames=max_frames, workers=workers, shadows=shadows, plan=plan,
                                progress=bars("render"))
            result["video"] = info["path"]
            result["timing"].update({"render_s": info["seconds"], "render_frames": info["frames"],
                                     "render_frames_per_second": info["frames"] / info["seconds"],
                                     "video_speedup": info["speedup"], "gl_backend": info["backend"]})
        except (RuntimeError, OSError) as exc:  # no GL backend, a dead renderer, no ffmpeg
            result["skipped"].append(f"video: {exc}")
    elif video:
        result["skipped"].append("video: no Cassie model")
    checks_path = out_dir / CHECKS_NAME
    # timings vary between runs; the JSON keeps only deterministic content
    payload = {"checks": result["checks"], "ok": result["ok"], "skipped": result["skipped"],
               "com_offset": None if anim is None else anim.com_offset,
               "frames": None if anim is None else len(anim.times)}
    fileio.write_text(checks_path, json.dumps(payload, indent=2, sort_keys=True) + "\n")
    result["checks_json"] = str(checks_path)
    return result


def _progress_bars(enabled: bool):
    """A factory of ``progress(done, total)`` callables drawing tqdm bars (or None)."""
    def make(label):
        if not enabled:
            return None
        from tqdm import tqdm

        state = {}

        def update(done, total):
            bar = state.get("bar")
            if bar is None:
                bar = state["bar"] = tqdm(total=total, desc=label, unit="frame", leave=False)
            bar.update(done - bar.n)
            if done >= total:
                bar.close()
        return update
    return make


def _load_json(path: str, kind: str, reader):
    """Read ``path`` with ``reader`` (terrain_from_dict / plan_from_dict); a one-line error
    ``path: error: ...`` (SystemExit) for a missing file or a malformed document."""
    try:
        return reader(json.loads(Path(path).read_text()))
    except OSError as exc:
        raise SystemExit(f"{path}: error: cannot read the {kind}: {exc.strerror or exc}") from None
    except json.JSONDecodeError as exc:
        raise SystemExit(f"{path}:{exc.lineno}:{exc.colno}: error: not JSON: {exc.msg}") from None
    except (KeyError, TypeError, ValueError) as exc:
        raise SystemExit(f"{path}: error: not a {kind} ({type(exc).__name__}: {exc})") from None


def main(argv: list[str] | None = None) -> int:
    """``python -m sim.render [OUT_DIR] [--plan PLAN.json --terrain TERRAIN.json] [--no-video]
    [--shadows]``: render a saved run (the JSON of :func:`sim.plan.plan_to_dict` and
    :func:`sim.plan.terrain_to_dict`), or by default the synthetic scenario of
    :func:`sim.plan.synthetic_scenario`.  Prints where the files are; exit 1 when a check fails."""
    import argparse

    from sim.plan import plan_from_dict, synthetic_scenario, terrain_from_dict

    class _Parser(argparse.ArgumentParser):
        def error(self, message):
            raise SystemExit(f"{self.prog}: error: {message}")

    p = _Parser(prog="python -m sim.render", description="Cassie in MuJoCo: checks, video and figures of a run.")
    p.add_argument("out", nargs="?", default="build/sim/synthetic", help="output folder")
    p.add_argument("--plan", help="a MotionPlan as JSON (with --terrain)")
    p.add_argument("--terrain", help="a Terrain as JSON (with --plan)")
    p.add_argument("--no-video", action="store_true", help="checks and figures only")
    p.add_argument("--shadows", action="store_true", help="render shadows (about twice as slow)")
    try:
        args = p.parse_args(sys.argv[1:] if argv is None else argv)
        if (args.plan is None) != (args.terrain is None):
            p.error("--plan and --terrain go together")
        if args.plan is not None:
            terrain = _load_json(args.terrain, "terrain", terrain_from_dict)
            plan = _load_json(args.plan, "motion plan", plan_from_dict)
        else:
            terrain, plan = synthetic_scenario()
    except SystemExit as exc:
        if isinstance(exc.code, str):
            print(exc.code, file=sys.stderr)
            return 2
        return int(exc.code or 0)
    out = Path(args.out)
    res = render_run(plan, terrain, out, video=not args.no_video, shadows=args.shadows, progress=True)
    if args.plan is None:
        fileio.write_text(out / "plan.json", json.dumps(plan_to_dict(plan), sort_keys=True) + "\n")
        fileio.write_text(out / "terrain.json", json.dumps(terrain_to_dict(terrain), sort_keys=True) + "\n")
    for key in ("video", "topdown", "trajectory", "checks_json"):
        if res.get(key):
            print(f"{key}: {res[key]}")
    for reason in res["skipped"]:
        print(f"skipped {reason}")
    if res["checks"] is not None and not res["ok"]:
        for when, kind, detail, duration in res["checks"]["first_violations"]:
            print(f"violation from t={when} s for {duration} s: {kind}: {detail}")
    print("timing: " + ", ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}"
                                for k, v in sorted(res["timing"].items())))
    return 0 if res["ok"] in (True, None) else 1


if __name__ == "__main__":
    sys.exit(main())
