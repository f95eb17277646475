"""One seeded mission planned down to psp's CoM and footholds, shared by ``gaitkeeper sim``
(kinematic and ``--physics``) and ``gaitkeeper campaign --physics``, so that every mode walks the
same plan for the same seed."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache


@dataclass(frozen=True)
class PlannedMission:
    """The navigation run, the terrain, the motion plan, the motion layer's checks, and per
    goal label the cells it holds in (:func:`sim.goals.goal_cells`, what the figures frame)."""

    mission: object
    run: object
    terrain: object
    plan: object
    motion: dict
    goal_cells: dict


def play_navigation(mission, nav_automaton, *, obstacle: str, seed: int, steps: int, patience: int | None,
                    recovery: str | None = None, recovery_automaton: str | None = None,
                    choose: str | None = None, goal_cells: tuple | None = None):
    """The navigation run (:class:`sim.navigation.NavigationExecutor`) of ``steps`` steps against
    the seeded obstacle (assumption (c)'s patience, default :func:`sim.obstacle.default_patience`;
    it yields to the distance of the spec's assumption (c), ``mission.yield_distance``), which
    knows the cells where the spec's goals hold; ``obstacle``: one policy for every obstacle
    of the spec (one per ``belief``) or a comma-separated list, one each (:mod:`sim.obstacles`) (``goal_cells``, default
    :func:`sim.goals.all_goal_cells` of the automaton).
    ``recovery``: the recovery relation beside ``recovery_automaton`` (``synth --recovery``,
    sim/recovery.py) followed after assumption breaks; ``choose="clearance"``: the permissive
    automaton's move with the most clearance (sim/strategies.py)."""
    from sim.goals import all_goal_cells
    from sim.navigation import NavigationExecutor
    from sim.obstacle import default_patience
    from sim.obstacles import make_team

    cells = all_goal_cells(mission, nav_automaton) if goal_cells is None else goal_cells
    policy = make_team(mission, obstacle, seed, goals=cells,
                       patience=default_patience(steps, mission, nav_automaton) if patience is None else patience)
    chooser = None
    if choose == "clearance":
        from sim.strategies import most_clearance

        chooser = most_clearance
    rec = _recovery(recovery, recovery_automaton) if recovery else None
    return NavigationExecutor(mission, nav_automaton, policy, recovery=rec, choose=chooser).run(steps)


@lru_cache(maxsize=2)
def _recovery(path: str, automaton: str):
    from sim.recovery import RecoveryStrategy
    from synthesis import read_automaton

    return RecoveryStrategy.load(path, read_automaton(automaton).variables)


def plan_mission(mission, nav_automaton, game, *, obstacle: str, seed: int, steps: int,
                 patience: int | None, recovery: str | None = None, recovery_automaton: str | None = None,
                 choose: str | None = None) -> PlannedMission:
    """Reads a loaded mission, its navigation automaton and the action game; plays the
    navigation game (:func:`play_navigation`) and runs the action game, the keyframe policy and
    psp on every move (:func:`sim.motion.build_motion`, which may raise ``ActionGameError``)."""
    from sim.goals import goal_cells, union_of
    from sim.motion import build_motion

    per_goal = goal_cells(mission, nav_automaton)
    cells = union_of(per_goal)
    run = play_navigation(mission, nav_automaton, obstacle=obstacle, seed=seed, steps=steps, patience=patience,
                          recovery=recovery, recovery_automaton=recovery_automaton, choose=choose, goal_cells=cells)
    terrain = mission.terrain(cells)
    plan, motion = build_motion(mission, game, run, terrain)
    return PlannedMission(mission, run, terrain, plan, motion, per_goal)
