"""``gaitkeeper campaign --physics``: seeded missions walked under MuJoCo physics (issue 12).

Each episode plans the mission as ``gaitkeeper sim`` does (navigation automaton against the
seeded obstacle, action automaton, keyframe policy, psp) and walks the plan with
:func:`sim.physics.walker.simulate` (no video).  A fall ends the episode and is counted;
contacts between Cassie and the mobile or static obstacles are collisions, added to the
navigation game's own.
"""

from __future__ import annotations

from functools import lru_cache


@lru_cache(maxsize=2)
def _loaded(spec: str, action_spec: str):
    from sim.automata_io import ensure_automaton
    from sim.mission import load_mission
    from sim.motion import ActionGame

    mission = load_mission(spec)
    return mission, ensure_automaton(spec), ActionGame.load(action_spec, ensure_automaton(action_spec))


def physics_episode(seed: int, *, spec: str, action_spec: str, obstacle: str, steps: int,
                    patience: int | None = None) -> dict:
    """The JSON-able result of one physics mission (the campaign's keys plus ``falls``,
    ``completed``, ``fall`` and the physics metrics).  The mission is planned by
    :func:`sim.mission_run.plan_mission`, exactly as ``gaitkeeper sim --physics`` plans it."""
    from sim.mission_run import plan_mission
    from sim.physics.walker import simulate
    from sim.world import build_world

    mission, nav, game = _loaded(spec, action_spec)
    planned = plan_mission(mission, nav, game, obstacle=obstacle, seed=seed, steps=steps, patience=patience)
    motion = planned.motion
    phys = simulate(build_world(planned.terrain), planned.plan, fps=1.0).metrics
    nav_summary = planned.run.summary()
    return {"seed": seed, **nav_summary,
            "collisions": nav_summary["collisions"] + motion["continuous_collisions"] + motion["static_contacts"]
            + phys["collisions"], "static_contacts": motion["static_contacts"],
            "violations": motion["violations"] + phys["criteria_violations"],
            "keyframes": motion["keyframes"], "checked": motion["checked"], "falls": phys["falls"],
            "fall": phys["fall"], "completed": phys["completed"], "steps_taken": phys["steps_taken"],
            "steps_planned": phys["steps_planned"], "sim_time_s": phys["sim_time_s"],
            "wall_s": phys["wall_s"], "assist": phys["assist"]}
