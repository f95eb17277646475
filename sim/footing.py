"""Footing: every planned foothold stands on the ground the map builds under it.

The action game chooses each step's height change (``step_height``, specs/action.ltl) from its
model of the terrain; psp accumulates those changes into the footholds' heights; MuJoCo builds
the floors and stair treads from the map (``sim/terrain.py``).  This check compares the two on
the motion plan, wherever one exists (sim and every campaign episode with the motion layer), so
a terrain model that disagrees with the map's geometry -- a stair whose flight the game thinks
runs the other way, a move onto a stair planned as flat -- is a failure even without MuJoCo:

- *into the ground*: the ground under the sole (its centre and either end, ``SOLE_HALF_LENGTH``
  along the foot's yaw) is higher than the foothold by more than ``TOLERANCE``: the foot would
  stand inside a tread or a riser;
- *unsupported*: the ground under all three points is lower than the foothold by more than
  ``TOLERANCE``: the foot would stand in the air.

Every such foothold is a footing error, reported with its time, foot, position and heights.
"""

from __future__ import annotations

import math

#: Half the length of Cassie's foot sole [m]: the collision capsule of ``left-foot`` in MuJoCo
#: Menagerie's ``agility_cassie/cassie.xml`` is 0.16 m long with radius 0.02 m.
SOLE_HALF_LENGTH = 0.10
#: Height agreement required between a foothold and the ground [m].
TOLERANCE = 0.005


def check_footing(plan, terrain) -> dict:
    """Footholds of ``plan`` (a MotionPlan) against ``terrain``'s ground heights (module
    docstring).  Returns ``{"footing_errors": n, "footing_details": up to 10 lines}``."""
    errors, details = 0, []
    for f in plan.footholds:
        x, y, z = (float(v) for v in f.position)
        c, s = math.cos(f.yaw), math.sin(f.yaw)
        under = [terrain.height_at(x + u * c, y + u * s) for u in (-SOLE_HALF_LENGTH, 0.0, SOLE_HALF_LENGTH)]
        what = None
        if max(under) > z + TOLERANCE:
            what = f"{max(under) - z:.3f} m into the ground"
        elif max(under) < z - TOLERANCE:
            what = f"unsupported, {z - max(under):.3f} m above the ground"
        if what is not None:
            errors += 1
            if len(details) < 10:
                details.append(f"t={f.touchdown:.2f} s: {f.foot} foot at ({x:.2f}, {y:.2f}, z={z:.2f}) {what} "
                               f"(ground {under[0]:.2f}/{under[1]:.2f}/{under[2]:.2f} heel/centre/toe)")
    return {"footing_errors": errors, "footing_details": details}
