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
                 patience: int | None, recovery: str | None = None, recovery_automaton: str | None = None,
                 choose: str | None = None) -> PlannedMission:
    """Reads a loaded mission, its navigation automaton and the action game; plays ``steps``
    navigation steps against the seeded obstacle (assumption (c)'s patience, default
    :func:`sim.obstacle.default_patience`) and runs the action game, the keyframe policy and psp
    on every move (:func:`sim.motion.build_motion`, which may raise ``ActionGameError``)."""
    from sim.motion import build_motion
    from sim.navigation import NavigationExecutor
    from sim.obstacle import ObstaclePolicy, default_patience

    policy = ObstaclePolicy(mission.belief, obstacle, seed, goals=tuple(c for _, c in mission.goals),
                            patience=default_patience(steps) if patience is None else patience)
    rec = None
    if recovery:  # the recovery relation beside the automaton (synth --recovery, sim/recovery.py)
        from sim.episode import _recovery

        rec = _recovery(recovery, recovery_automaton)
    chooser = None
    if choose == "clearance":  # a permissive strategy: the move with the most clearance
        from sim.strategies import most_clearance

        chooser = most_clearance
    run = NavigationExecutor(mission, nav_automaton, policy, recovery=rec, choose=chooser).run(steps)
    terrain = mission.terrain()
    plan, motion = build_motion(mission, game, run, terrain)
    return PlannedMission(mission, run, terrain, plan, motion)
