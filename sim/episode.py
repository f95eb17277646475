"""One seeded episode of the whole hierarchy, as a picklable function for campaigns.

An episode plays ``steps`` navigation steps of the navigation automaton against the obstacle
policy and checks, per step, collisions and assumptions (:mod:`sim.navigation`); when a motion
layer is given it also executes every navigation move with the action planner and the keyframe
policy and checks the keyframe transitions against psp's safety criteria
(:mod:`sim.motion`).  Loaded specs and automata are cached per process.
"""

from __future__ import annotations

from functools import lru_cache

from sim.mission import load_mission
from sim.mission_run import play_navigation


@lru_cache(maxsize=4)
def _loaded(spec: str, automaton: str):
    from synthesis import read_automaton

    return load_mission(spec), read_automaton(automaton)


@lru_cache(maxsize=4)
def _goal_cells(spec: str, automaton: str) -> tuple:
    """Every cell in which one of the mission's goals holds (sim.goals.goal_cells), row-major:
    what the ambush obstacle must separate."""
    from sim.goals import all_goal_cells

    return all_goal_cells(*_loaded(spec, automaton))


@lru_cache(maxsize=2)
def _motion(action_spec: str | None, action_automaton: str | None):
    if action_spec is None:
        return None
    from sim.motion import MotionLayer

    return MotionLayer.load(action_spec, action_automaton)


def run_episode(seed: int, *, spec: str, automaton: str, obstacle: str, steps: int,
                action_spec: str | None = None, action_automaton: str | None = None,
                patience: int | None = None, recovery: str | None = None, choose: str | None = None) -> dict:
    """The JSON-able result of episode ``seed`` (see :mod:`sim.campaign` for the keys);
    ``checked`` is None without a motion layer (nothing was re-checked).
    ``action_automaton``: the action spec's automaton (default: its committed one). ``recovery``:
    the recovery relation to follow after assumption breaks; ``choose="clearance"``: pick the
    permissive automaton's move with the most clearance (sim/strategies.py)."""
    mission, nav = _loaded(spec, automaton)
    run = play_navigation(mission, nav, obstacle=obstacle, seed=seed, steps=steps, patience=patience,
                          recovery=recovery, recovery_automaton=automaton, choose=choose,
                          goal_cells=_goal_cells(spec, automaton))
    result = {"seed": seed, **run.summary(), "violations": 0, "keyframes": 0, "checked": None}
    motion = _motion(action_spec, action_automaton)
    if motion is not None:
        checked = motion.check_run(mission, run)
        result["violations"] = checked["violations"]
        result["keyframes"] = checked["keyframes"]
        result["checked"] = checked["checked"]
        # every contact of the footprint with a wall is a collision (sim/clearance.py)
        result["static_contacts"] = checked.get("static_contacts", 0)
        # every foothold on the ground the map builds (sim/footing.py); counted in violations too
        result["footing_errors"] = checked.get("footing_errors", 0)
        result["terrain_moves"] = checked.get("terrain_moves", {})
        result["collisions"] += checked["continuous_collisions"] + result["static_contacts"]
        if run.recovery:
            result["collisions_recovering"] += run.recovering_collisions(checked.get("continuous_collision_steps", ()))
        result["violation_details"] = checked["details"][:5]
        # every collision says where: the cell-level ones (sim.navigation), then the continuous
        # check's approaches and the footprint's wall contacts (time, step, play, part, wall, depth)
        from sim.motion import SAFETY_RADIUS

        steps = checked.get("continuous_collision_steps", ())
        whom = checked.get("continuous_collision_obstacles", [0] * len(steps))
        names = mission.obstacle_names
        result["collision_details"] = (list(result.get("collision_details", []))
                                       + [f"step {k}: CoM within {SAFETY_RADIUS} m of "
                                          + ("the obstacle" if len(names) < 2 else names[j]) for k, j in zip(steps, whom)]
                                       + [f"static contact {d}" for d in checked.get("static_contact_details", [])])[:5]
        if checked.get("static_contact_details"):
            result["static_contact_details"] = checked["static_contact_details"][:5]
            result["static_contact_records"] = checked.get("static_contact_records", [])[:5]
        for key in ("min_obstacle_distance", "max_tracking_error", "duration", "min_static_clearance"):
            if key in checked:
                result[key] = checked[key]
        for name, per in checked.get("obstacles", {}).items():  # several obstacles: each one's approaches
            if name in result.get("obstacles", {}):
                result["obstacles"][name]["collisions"] += per["continuous_collisions"]
                result["obstacles"][name]["min_obstacle_distance"] = per["min_obstacle_distance"]
    return result
