"""sim/world.py: the compiled world matches the Terrain it was built from."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from sim.plan import Terrain
from sim.world import FOOT_RADIUS, ModelUnavailable, build_world


def _ray_height(model, data, x, y):
    """Height of the first geom of group 0 (terrain and obstacles) hit by a ray cast straight
    down from z = 10 at (x, y): MuJoCo's own ray-geom intersection, independent of height_at."""
    geomid = np.zeros(1, dtype=np.int32)
    group = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)
    dist = mujoco.mj_ray(model, data, np.array([x, y, 10.0]), np.array([0.0, 0.0, -1.0]),
                         group, 1, -1, geomid)
    return None if dist < 0 else 10.0 - dist


def test_terrain_heights_match_raycasts(world, scenario):
    terrain = scenario[0]
    data = mujoco.MjData(world.model)
    data.mocap_pos[world.obstacle_mocap] = [-50, -50, -50]
    mujoco.mj_forward(world.model, data)
    rng = np.random.default_rng(7)
    w, h = terrain.extent
    pts = rng.uniform([0.01, 0.01], [w - 0.01, h - 0.01], size=(300, 2))
    # plus points on each stair tread
    pts = np.vstack([pts, [[(s.x_min + s.x_max) / 2, (s.y_min + s.y_max) / 2] for s in terrain.stairs]])
    checked = 0
    for x, y in pts:
        if terrain.cell_of(x, y) in terrain.obstacles:
            continue
        z = _ray_height(world.model, data, x, y)
        assert z == pytest.approx(terrain.height_at(x, y), abs=1e-6), (x, y)
        checked += 1
    assert checked > 150


def test_static_obstacles_and_layout(world, scenario):
    terrain = scenario[0]
    m = world.model
    assert m.body(1).name == "cassie/cassie-pelvis"
    assert m.nq == 35 and m.nv == 32 and m.neq == 4
    assert len(world.static_obstacle_geoms) == len(terrain.obstacles)
    for g in world.static_obstacle_geoms:
        cell = terrain.cell_of(*m.geom_pos[g][:2])
        assert cell in terrain.obstacles
        top = m.geom_pos[g][2] + m.geom_size[g][2]
        assert top == pytest.approx(terrain.ground_height(cell) + terrain.obstacle_height)


def test_obstacle_is_a_mocap_body(world):
    data = mujoco.MjData(world.model)
    data.mocap_pos[world.obstacle_mocap] = [3.0, 1.0, 0.0]
    mujoco.mj_forward(world.model, data)
    g = next(iter(world.mobile_obstacle_geoms))
    assert data.geom_xpos[g][:2] == pytest.approx([3.0, 1.0])


def test_home_feet_are_flat_on_the_ground(world):
    data = mujoco.MjData(world.model)
    data.qpos[:] = world.home_qpos
    mujoco.mj_forward(world.model, data)
    for site in world.sole_sites.values():
        assert data.site_xpos[site][2] == pytest.approx(FOOT_RADIUS, abs=2e-3)
        assert data.site_xmat[site].reshape(3, 3) == pytest.approx(np.eye(3), abs=1e-2)


def test_missing_model_is_reported(tmp_path):
    with pytest.raises(ModelUnavailable):
        build_world(Terrain.flat(1, 1), tmp_path / "nothing.xml")


def test_visual_meshes_are_detected(world, cassie_xml, tmp_path):
    """The offline model has only collision capsules (so the video shows group 3); a model with a
    visual geom of class "cassie" (group 2, no contacts) is recognised as having visuals."""
    assert world.cassie_has_visuals is False
    text = cassie_xml.read_text()
    marker = '<body name="cassie-pelvis"'
    head, tail = text.split(marker, 1)
    body_open, rest = tail.split(">", 1)
    patched = head + marker + body_open + '><geom type="sphere" size="0.05" class="cassie"/>' + rest
    (tmp_path / "cassie.xml").write_text(patched)
    assert build_world(Terrain.flat(1, 1), tmp_path / "cassie.xml").cassie_has_visuals is True
