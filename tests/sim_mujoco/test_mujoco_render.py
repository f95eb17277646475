"""sim/render.py: figures, the executor's entry point without a model, a tiny deterministic video."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

from sim.plan import Terrain
from sim.render import closest_belief_point, pick_snapshot, render_run, topdown_figure, trajectory_figure


def _sha(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def test_closest_belief_point_is_the_nearest_cell_centre():
    t = Terrain.flat(3, 3)
    robot = t.cell_center((0, 0))
    assert closest_belief_point(t, robot, {(2, 2), (0, 2), (1, 1)}) == t.cell_center((1, 1))
    assert closest_belief_point(t, robot, set()) is None


def test_snapshot_prefers_the_belief_case(scenario):
    plan = scenario[1]
    snap = pick_snapshot(plan)
    assert snap is not None and not snap.obstacle_visible and len(snap.belief_cells) > 1


def test_figures_are_deterministic(tmp_path, scenario):
    terrain, plan = scenario
    a = topdown_figure(terrain, plan, tmp_path / "a.png")
    b = topdown_figure(terrain, plan, tmp_path / "b.png")
    assert _sha(a) == _sha(b)
    c = trajectory_figure(terrain, plan, tmp_path / "c.png")
    d = trajectory_figure(terrain, plan, tmp_path / "d.png")
    assert _sha(c) == _sha(d)
    assert open(a, "rb").read(8) == b"\x89PNG\r\n\x1a\n"


def test_render_run_without_a_model_still_draws(tmp_path, scenario):
    terrain, plan = scenario
    res = render_run(plan, terrain, tmp_path, video=True, cassie_xml=tmp_path / "missing.xml")
    assert res["checks"] is None and res["ok"] is None and res["video"] is None
    assert any(r.startswith("Cassie:") for r in res["skipped"])
    assert (tmp_path / "topdown.png").is_file() and (tmp_path / "trajectory3d.png").is_file()
    assert json.loads((tmp_path / "mujoco_checks.json").read_text())["checks"] is None


def test_tiny_video_is_deterministic(tmp_path, world, scenario):
    """Eight 160x120 frames rendered by one process and by two give byte-identical MP4s
    (skips without GL)."""
    from sim.cassie import IKOptions, animate
    from sim.render import choose_gl_backend, render_video

    backend = choose_gl_backend()
    if backend is None:
        pytest.skip("no headless GL backend (egl, osmesa)")
    terrain, plan = scenario
    anim = animate(world, plan, IKOptions(rate=2.0))
    anim.times, anim.qpos, anim.mocap, anim.com = anim.times[:8], anim.qpos[:8], anim.mocap[:8], anim.com[:8]
    infos = [render_video(world, anim, tmp_path / f"v{i}.mp4", width=160, height=120, fps=2.0,
                          workers=1 + i, backend=backend, plan=plan) for i in range(2)]
    assert infos[0]["frames"] == 8
    assert _sha(tmp_path / "v0.mp4") == _sha(tmp_path / "v1.mp4")
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(tmp_path / "v0.mp4"))
    meta = next(reader)
    frames = [np.frombuffer(f, dtype=np.uint8) for f in reader]
    assert meta["size"] == (160, 120) and len(frames) == 8
    assert frames[0].std() > 5  # not a blank image


def test_cli_renders_a_saved_run_like_the_api(tmp_path, cassie_xml, scenario):
    """``python -m sim.render --plan --terrain --no-video`` on the JSON of a run gives the same
    checks as render_run on the objects (a round trip through the files)."""
    from sim.plan import plan_to_dict, terrain_to_dict
    from sim.render import main

    terrain, plan = scenario
    (tmp_path / "p.json").write_text(json.dumps(plan_to_dict(plan)))
    (tmp_path / "t.json").write_text(json.dumps(terrain_to_dict(terrain)))
    assert main([str(tmp_path / "cli"), "--plan", str(tmp_path / "p.json"), "--terrain",
                 str(tmp_path / "t.json"), "--no-video"]) == 0
    render_run(plan, terrain, tmp_path / "api", video=False, cassie_xml=cassie_xml)
    assert (tmp_path / "cli" / "mujoco_checks.json").read_bytes() == (tmp_path / "api" / "mujoco_checks.json").read_bytes()
    assert _sha(tmp_path / "cli" / "topdown.png") == _sha(tmp_path / "api" / "topdown.png")


def test_cli_bad_input_is_one_line(tmp_path, capsys):
    from sim.render import main

    bad = tmp_path / "bad.json"
    bad.write_text('{"rows": 1,\n  oops}')
    assert main([str(tmp_path), "--plan", str(bad), "--terrain", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"{bad}:2:") and "error: not JSON" in err[0]
    assert main([str(tmp_path), "--plan", str(bad)]) == 2
    assert "go together" in capsys.readouterr().err


def test_cell_shades_follow_the_coarse_states(scenario):
    """Each video frame shades cells by the last coarse state at or before its time."""
    from sim.render import SHADE_BELIEF, SHADE_HIDDEN, SHADE_NONE, SHADE_VISIBLE, cell_shades

    terrain, plan = scenario
    first, second = plan.coarse[0], plan.coarse[1]
    times = np.array([first.time, (first.time + second.time) / 2, second.time, plan.times[-1]])
    shades = cell_shades(terrain, plan, times)
    idx = lambda cell: cell[0] * terrain.cols + cell[1]  # noqa: E731
    for k, snap in ((0, first), (1, first), (2, second), (3, second)):
        for r in range(terrain.rows):
            for c in range(terrain.cols):
                cell = (r, c)
                want = (SHADE_NONE if cell in terrain.obstacles else SHADE_VISIBLE if cell in snap.visible_cells
                        else SHADE_BELIEF if cell in snap.belief_cells else SHADE_HIDDEN)
                assert shades[k, idx(cell)] == want
    assert shades[0, idx((1, 2))] == SHADE_BELIEF and shades[2, idx((1, 2))] == SHADE_VISIBLE
    assert not cell_shades(terrain, plan, np.array([first.time - 1.0])).any()


def test_gl_backend_falls_back_past_a_broken_one():
    """A backend that cannot render is skipped for the next one (egl, then osmesa), never returned."""
    from sim.render import choose_gl_backend

    assert choose_gl_backend("no-such-gl") in ("egl", "osmesa", None)
    assert choose_gl_backend("no-such-gl") == choose_gl_backend()
