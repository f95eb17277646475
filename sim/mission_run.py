"""One seeded mission planned down to psp's CoM and footholds, shared by ``gaitkeeper sim``
(kinematic and ``--physics``) and ``gaitkeeper campaign --physics``, so that every mode walks the
same plan for the same seed."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PlannedMission:
    """The navigation run, the terrain, the motion plan and the motion layer's checks."""

    mission: object
    run: object
    terrain: object
    plan: object
    motion: dict


def plan_mission(mission, nav_automaton, game, *, obstacle: str, seed: int, steps: int,
                 patience: int | None) -> PlannedMission:
    """Reads a loaded mission, its navigation automaton and the action game; plays ``steps``
    navigation steps against the seeded obstacle (assumption (c)'s patience, default
    :func:`sim.obstacle.default_patience`) and runs the action game, the keyframe policy and psp
    on every move (:func:`sim.motion.build_motion`, which may raise ``ActionGameError``)."""
    from sim.motion import build_motion
    from sim.navigation import NavigationExecutor
    from sim.obstacle import ObstaclePolicy, default_patience

    policy = ObstaclePolicy(mission.belief, obstacle, seed, goals=tuple(c for _, c in mission.goals),
                            patience=default_patience(steps) if patience is None else patience)
    run = NavigationExecutor(mission, nav_automaton, policy).run(steps)
    terrain = mission.terrain()
    plan, motion = build_motion(mission, game, run, terrain)
    return PlannedMission(mission, run, terrain, plan, motion)
