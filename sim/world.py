"""The MuJoCo world of a run, built from a :class:`~sim.plan.Terrain` with ``mujoco.MjSpec``.

Its inputs are docs/sim-mujoco.md, *Inputs*.  No XML is written by hand: the floor of every coarse cell, the stair steps, the
static obstacles and the goal markers are geoms added to the world body of an ``MjSpec``; the
mobile-robot obstacle is a mocap body (moved by setting ``data.mocap_pos``); Cassie is the
menagerie model (``agility_cassie/cassie.xml``, via :func:`sim.menagerie.cassie_model_path`)
attached under the prefix ``cassie/`` with ``MjSpec.attach``.

Scene layout (paper Sec. V: two rooms at different ground heights joined by stairs, static
obstacles, one dynamic obstacle):

* each cell is a box whose top is the cell's ground height (so a room is a plateau); cells are
  shaded in a checkerboard so the 2.7 m coarse grid is visible in the video;
* stair steps are boxes from below the lowest ground up to the step's top;
* static obstacle cells hold a red box of ``terrain.obstacle_height``;
* goals are thin green visual-only tiles;
* collision bits: Cassie's capsules use contype 1/2/4 (pelvis / left / right leg); terrain and
  obstacles have contype 0 and conaffinity 7, so MuJoCo's collision detection reports exactly
  the robot-versus-world contacts (used by the penetration check in ``sim/cassie.py``).

Cassie is attached first so that it is body 1, which ``mink.ComTask`` takes as the robot's
subtree.  Two sites are added to Cassie's feet, ``cassie/left-sole`` and ``cassie/right-sole``:
at the centre of the foot's collision capsule, oriented so that at the ``home`` keyframe (Cassie
standing flat) they are aligned with the world axes; a foothold with yaw psi is then the site
frame Rz(psi) at height ``terrain + FOOT_RADIUS``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from sim.menagerie import cassie_model_path
from sim.plan import Terrain
from gaitkeeper.errors import SimulationError

PREFIX = "cassie/"
FEET = ("left", "right")
#: Radius of Cassie's foot collision capsule in the menagerie model [m].
FOOT_RADIUS = 0.02

#: Colours of the second and further mobile robots (the first is orange), as the top-down figure's.
_OTHER_RGBA = ((0.0, 0.54, 0.48, 1.0), (0.56, 0.14, 0.67, 1.0), (0.43, 0.3, 0.25, 1.0), (0.33, 0.43, 0.48, 1.0))
_TERRAIN_AFFINITY = 7  # collides with Cassie's contype bits 1 (pelvis), 2 (left), 4 (right)


class ModelUnavailable(SimulationError):
    """No Cassie model can be had (no ``MENAGERIE_ROOT``, no cache, no internet)."""


@dataclass
class World:
    """A compiled world.  ``model`` is the MjModel; ``terrain`` the terrain it was built from;
    ``home_qpos`` Cassie's ``home`` keyframe (standing at the origin, feet flat on z = 0);
    the id sets name the geoms of each kind (used by the checks); ``obstacle_mocap`` is the
    mocap index of the mobile robot, ``obstacle_height`` its body's height [m]; ``cell_geoms``
    maps each cell (row, col) to the id of its floor box (the video tints them by visibility);
    ``cassie_has_visuals``: the model has Cassie's visual meshes (the full menagerie model; the
    offline one has only its collision capsules, geom group 3, which the video then shows)."""

    model: mujoco.MjModel
    terrain: Terrain
    home_qpos: np.ndarray
    pelvis_body: int
    sole_sites: dict[str, int]
    terrain_geoms: frozenset[int]
    static_obstacle_geoms: frozenset[int]
    mobile_obstacle_geoms: frozenset[int]
    cassie_geoms: frozenset[int]
    obstacle_mocap: int
    cassie_xml: Path
    obstacle_height: float = 0.6
    other_obstacle_mocaps: tuple = ()  # the mocap indices of the second and further mobile robots
    cell_geoms: dict = field(default_factory=dict)
    cassie_has_visuals: bool = False
    info: dict = field(default_factory=dict)

    @staticmethod
    def name(cassie_name: str) -> str:
        """The world's name of a Cassie element (``"left-foot"`` -> ``"cassie/left-foot"``)."""
        return PREFIX + cassie_name


def _add_sole_sites(cassie: mujoco.MjSpec) -> None:
    """Add the ``<side>-sole`` sites to Cassie's foot bodies (see the module docstring)."""
    model = cassie.compile()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    for side in FEET:
        body = model.body(f"{side}-foot").id
        rot = data.xmat[body].reshape(3, 3)
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == body
                 and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE]
        if len(geoms) != 1:
            raise ModelUnavailable(f"{side}-foot should have one capsule, has {len(geoms)}")
        local = rot.T @ (data.geom_xpos[geoms[0]] - data.xpos[body])
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, rot.T.copy().reshape(-1))
        site = cassie.body(f"{side}-foot").add_site()
        site.name = f"{side}-sole"
        site.pos = local
        site.quat = quat
        site.size = [0.012, 0.0, 0.0]
        site.rgba = [0.1, 0.3, 0.9, 1.0]


def _box(body, name, center, half, rgba, *, collide=True):
    """A box geom; collision boxes in geom group 0, visual-only ones in group 1."""
    g = body.add_geom()
    g.name = name
    g.type = mujoco.mjtGeom.mjGEOM_BOX
    g.pos = [float(v) for v in center]
    g.size = [float(v) for v in half]
    g.rgba = rgba
    g.contype = 0
    g.conaffinity = _TERRAIN_AFFINITY if collide else 0
    g.group = 0 if collide else 1
    return g


def build_world(terrain: Terrain, cassie_xml: Path | None = None, *,
                offscreen: tuple[int, int] = (640, 480), obstacles: int = 1) -> World:
    """Build and compile the world of ``terrain`` with Cassie in it.

    Reads: ``terrain`` (:class:`~sim.plan.Terrain`); ``cassie_xml``, the menagerie's
    ``cassie.xml`` (default: :func:`~sim.menagerie.cassie_model_path`); ``offscreen``, the
    largest (width, height) the renderer will ask for; ``obstacles``: how many mobile robots
    (one per belief of the spec; the second and further are ``obstacle2``, ... in other colours).
    Returns a :class:`World`.  Raises :class:`ModelUnavailable` when no Cassie model is found.
    The result depends only on the arguments (deterministic)."""
    path = Path(cassie_xml) if cassie_xml is not None else cassie_model_path()
    if path is None or not Path(path).is_file():
        raise ModelUnavailable("no Cassie model: set MENAGERIE_ROOT to an offline menagerie root "
                               "(e.g. ../shared/menagerie) or go online for mujoco-menagerie")
    cassie = mujoco.MjSpec.from_file(str(path))
    _add_sole_sites(cassie)

    spec = mujoco.MjSpec()
    spec.modelname = "gaitkeeper"
    spec.option.timestep = cassie.option.timestep  # keep the model's 0.5 ms (avoids an attach conflict)
    spec.visual.global_.offwidth = max(offscreen[0], 640)
    spec.visual.global_.offheight = max(offscreen[1], 480)
    spec.visual.quality.shadowsize = 1024  # 2048 costs ~40% more render time on llvmpipe
    spec.visual.headlight.diffuse = [0.55, 0.55, 0.55]
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.specular = [0.0, 0.0, 0.0]
    spec.stat.center = [terrain.extent[0] / 2, terrain.extent[1] / 2, 0.0]
    spec.stat.extent = float(max(terrain.extent))

    # Cassie first: body 1 must be its pelvis (mink.ComTask uses subtree 1).
    frame = spec.worldbody.add_frame()
    spec.attach(cassie, frame=frame, prefix=PREFIX)

    world = spec.worldbody
    s = terrain.cell_size
    heights = [h for row in terrain.ground for h in row] + [st.top for st in terrain.stairs]
    base = min(heights) - 0.5

    sky = spec.add_texture()
    sky.name = "sky"
    sky.type = mujoco.mjtTexture.mjTEXTURE_SKYBOX
    sky.builtin = mujoco.mjtBuiltin.mjBUILTIN_GRADIENT
    sky.rgb1, sky.rgb2 = [0.55, 0.7, 0.85], [0.1, 0.12, 0.18]
    sky.width, sky.height = 256, 1536
    checker = spec.add_texture()
    checker.name = "floor"
    checker.type = mujoco.mjtTexture.mjTEXTURE_2D
    checker.builtin = mujoco.mjtBuiltin.mjBUILTIN_CHECKER
    checker.rgb1, checker.rgb2 = [0.22, 0.26, 0.3], [0.18, 0.21, 0.25]
    checker.width = checker.height = 256
    floor_mat = spec.add_material()
    floor_mat.name = "floor"
    floor_mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "floor"
    floor_mat.texrepeat = [1.0, 1.0]
    floor_mat.texuniform = True
    # the floor around the grid, below every room (the rooms are the plateaus on it)
    floor = world.add_geom()
    floor.name = "floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [0.0, 0.0, 0.1]
    floor.pos = [terrain.extent[0] / 2, terrain.extent[1] / 2, base]
    floor.material = "floor"
    floor.contype, floor.conaffinity = 0, _TERRAIN_AFFINITY
    hi, lo = max(heights), min(heights)
    names: dict[str, list[str]] = {"terrain": [], "static": [], "mobile": []}
    for r in range(terrain.rows):
        for c in range(terrain.cols):
            h = terrain.ground[r][c]
            x0, x1, y0, y1 = terrain.cell_bounds((r, c))
            level = 0.0 if hi == lo else (h - lo) / (hi - lo)
            shade = 0.06 if (r + c) % 2 else 0.0
            rgba = [0.30 + 0.25 * level + shade, 0.34 + 0.12 * level + shade, 0.40 - 0.05 * level + shade, 1.0]
            name = f"cell_r{r}c{c}"
            _box(world, name, ((x0 + x1) / 2, (y0 + y1) / 2, (h + base) / 2),
                 ((x1 - x0) / 2, (y1 - y0) / 2, (h - base) / 2), rgba)
            names["terrain"].append(name)
    names["terrain"].append("floor")
    for k, st in enumerate(terrain.stairs):
        name = f"stair{k}"
        _box(world, name, ((st.x_min + st.x_max) / 2, (st.y_min + st.y_max) / 2, (st.top + base) / 2),
             ((st.x_max - st.x_min) / 2, (st.y_max - st.y_min) / 2, (st.top - base) / 2),
             [0.62, 0.55, 0.45, 1.0])
        names["terrain"].append(name)
    for r, c in sorted(terrain.obstacles):
        h = terrain.ground[r][c]
        x, y = terrain.cell_center((r, c))
        name = f"static_r{r}c{c}"
        _box(world, name, (x, y, h + terrain.obstacle_height / 2),
             (0.45 * s, 0.45 * s, terrain.obstacle_height / 2), [0.75, 0.12, 0.12, 1.0])
        names["static"].append(name)
    for k, (r, c) in enumerate(terrain.goals):
        x, y = terrain.cell_center((r, c))
        _box(world, f"goal{k}", (x, y, terrain.ground[r][c] + 0.002), (0.4 * s, 0.4 * s, 0.002),
             [0.2, 0.55, 0.25, 1.0], collide=False)  # opaque: transparent geoms are depth-sorted, which made frames depend on the previous one

    # The mobile robot: a mocap body (kinematic, placed by data.mocap_pos), a cylinder with a cap.
    obstacle_height = 0.6
    mobile = world.add_body()
    mobile.name = "obstacle"
    mobile.mocap = True
    cx, cy = terrain.cell_center((0, 0))
    mobile.pos = [cx, cy, terrain.ground[0][0]]
    cyl = mobile.add_geom()
    cyl.name = "obstacle_body"
    cyl.type = mujoco.mjtGeom.mjGEOM_CYLINDER
    cyl.size = [terrain.obstacle_radius, obstacle_height / 2, 0.0]
    cyl.pos = [0.0, 0.0, obstacle_height / 2 + 0.05]
    cyl.rgba = [0.95, 0.55, 0.1, 1.0]
    cyl.contype, cyl.conaffinity = 0, _TERRAIN_AFFINITY
    cap = mobile.add_geom()
    cap.name = "obstacle_cap"
    cap.type = mujoco.mjtGeom.mjGEOM_BOX
    cap.size = [0.5 * terrain.obstacle_radius, 0.15 * terrain.obstacle_radius, 0.04]
    cap.pos = [0.6 * terrain.obstacle_radius, 0.0, obstacle_height + 0.09]
    cap.rgba = [0.2, 0.2, 0.2, 1.0]
    cap.contype, cap.conaffinity = 0, 0
    names["mobile"].append("obstacle_body")
    for k in range(2, max(1, int(obstacles)) + 1):  # further mobile robots, parked until placed
        body = world.add_body()
        body.name = f"obstacle{k}"
        body.mocap = True
        body.pos = [cx, cy, terrain.ground[0][0]]
        g = body.add_geom()
        g.name = f"obstacle{k}_body"
        g.type = mujoco.mjtGeom.mjGEOM_CYLINDER
        g.size = [terrain.obstacle_radius, obstacle_height / 2, 0.0]
        g.pos = [0.0, 0.0, obstacle_height / 2 + 0.05]
        g.rgba = list(_OTHER_RGBA[(k - 2) % len(_OTHER_RGBA)])
        g.contype, g.conaffinity = 0, _TERRAIN_AFFINITY
        names["mobile"].append(g.name)

    top = world.add_light()
    top.name = "sun"
    top.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    top.pos = [terrain.extent[0] / 2, terrain.extent[1] / 2, 10.0]
    top.dir = [0.3, 0.2, -1.0]
    top.diffuse = [0.5, 0.5, 0.5]
    top.castshadow = False

    model = spec.compile()
    if model.body(1).name != PREFIX + "cassie-pelvis":
        raise RuntimeError("Cassie's pelvis must be body 1")
    home = model.key(PREFIX + "home").qpos.copy()
    cassie_body_ids = {b for b in range(model.nbody) if model.body(b).name.startswith(PREFIX)}
    gid = lambda n: model.geom(n).id  # noqa: E731
    return World(
        model=model,
        terrain=terrain,
        home_qpos=home,
        pelvis_body=model.body(PREFIX + "cassie-pelvis").id,
        sole_sites={side: model.site(f"{PREFIX}{side}-sole").id for side in FEET},
        terrain_geoms=frozenset(map(gid, names["terrain"])),
        static_obstacle_geoms=frozenset(map(gid, names["static"])),
        mobile_obstacle_geoms=frozenset(map(gid, names["mobile"])),
        cassie_geoms=frozenset(g for g in range(model.ngeom) if model.geom_bodyid[g] in cassie_body_ids
                               and model.geom_contype[g] != 0),
        obstacle_mocap=int(model.body_mocapid[model.body("obstacle").id]),
        cassie_xml=Path(path),
        obstacle_height=obstacle_height,
        other_obstacle_mocaps=tuple(int(model.body_mocapid[model.body(f"obstacle{k}").id])
                                    for k in range(2, max(1, int(obstacles)) + 1)),
        cell_geoms={(r, c): gid(f"cell_r{r}c{c}") for r in range(terrain.rows) for c in range(terrain.cols)},
        cassie_has_visuals=any(model.geom_bodyid[g] in cassie_body_ids and model.geom_contype[g] == 0
                               and model.geom_conaffinity[g] == 0 and model.geom_group[g] == 2
                               for g in range(model.ngeom)),
    )
