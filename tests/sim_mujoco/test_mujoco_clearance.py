"""The clearance check's wall boxes (sim/clearance.py) are the boxes the MuJoCo world builds."""

from __future__ import annotations

import numpy as np

from sim.clearance import WALL_HALF_FRACTION
from sim.plan import Terrain

S = 2.7
TERRAIN = Terrain.flat(3, 3, cell_size=S, obstacles=frozenset({(1, 1)}))


def test_the_wall_boxes_are_the_mujoco_worlds(cassie_xml):
    from sim.world import build_world

    world = build_world(TERRAIN, cassie_xml)
    sizes = {tuple(np.round(world.model.geom_size[g][:2], 9)) for g in world.static_obstacle_geoms}
    assert sizes == {(round(WALL_HALF_FRACTION * S, 9),) * 2}
