"""The campaign's options beyond the episode itself: executor, results file, resume, physics.

Kept apart from ``sim/cli.py`` so the command's episode options (obstacle policies, patience,
missions) and these options grow independently. ``gaitkeeper campaign`` calls, in order:
:func:`add_campaign_options` (argparse), :func:`check_options` (before any work),
:func:`campaign_config` (what the results of a seed depend on), :func:`episode_function` and
:func:`open_results` (docs/sim.md, "Campaigns on a cluster" and "Results that survive").
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

from gaitkeeper.errors import UsageError
from sim.obstacle import default_patience
from sim.results import DEFAULT_RESULTS, ResultsFile, check_resume_flags

#: Options that say how or where a campaign runs, not what an episode does: they are left out
#: of the configuration hash, so a campaign may be resumed with other workers or on a cluster.
NOT_CONFIG = {"episodes", "seed", "workers", "out", "no_progress", "executor", "address", "results", "resume",
              "batch", "build_dir"}

#: The module and function of physics episodes (the MuJoCo physics controller,
#: docs/sim-mujoco.md); where it cannot be imported, ``--physics`` is refused.
PHYSICS_EPISODE = ("sim.physics.campaign", "physics_episode")


def add_campaign_options(p, physics_steps: int) -> None:
    p.add_argument("--executor", choices=("local", "ray"), default="local",
                   help="local processes (default) or Ray tasks ('pip install gaitkeeper[cluster]')")
    p.add_argument("--address", metavar="ADDR",
                   help="with --executor ray: join this cluster ('auto', 'ray://host:port'); "
                        "default: start a local one")
    p.add_argument("--results", default=DEFAULT_RESULTS, metavar="FILE.jsonl",
                   help=f"append each finished episode as one JSON line (default {DEFAULT_RESULTS})")
    p.add_argument("--resume", action="store_true",
                   help="skip the seeds already in --results (refused when the configuration changed)")
    p.add_argument("--batch", type=int, metavar="K",
                   help="with --executor ray: seeds per Ray task (default: about 50 tasks per CPU)")
    p.add_argument("--physics", action="store_true",
                   help=f"walk each mission under MuJoCo physics (default --steps {physics_steps}, as make sim)")


def physics_episode():
    """The physics episode function, or None while it does not exist."""
    import importlib

    module, name = PHYSICS_EPISODE
    try:
        return getattr(importlib.import_module(module), name, None)
    except ModuleNotFoundError as exc:
        if exc.name == module:
            return None
        raise


def check_options(args) -> None:
    """Refuse, before any work, what cannot run: ``--physics`` without the physics episodes,
    ``--executor ray`` without Ray, ``--address`` without Ray, ``--resume`` without a file."""
    if args.physics and physics_episode() is None:
        raise UsageError("--physics: physics episodes are not available in this installation (no "
                         f"{PHYSICS_EPISODE[0]}.{PHYSICS_EPISODE[1]}); run kinematic episodes without --physics")
    if args.physics and args.action_spec in ("none", ""):
        raise UsageError("--physics needs the action planner's spec (not --action-spec none)")
    if args.address and args.executor != "ray":
        raise UsageError("--address needs --executor ray")
    if args.batch is not None and args.batch < 1:
        raise UsageError("--batch must be positive")
    if args.executor == "ray":
        from sim.executors import ray_available

        if not ray_available():
            raise UsageError("--executor ray: Ray is not installed; install it with "
                             "\"pip install 'gaitkeeper[cluster]'\" (make setup does)")
    check_resume_flags(args.resume, args.results)


def campaign_config(args, nav, action, action_automaton, episode_automaton=None) -> tuple[dict, dict]:
    """(configuration, spec hashes). The configuration is every option an episode's result
    depends on (all but :data:`NOT_CONFIG`) and the hashes of the compiled specs the automata
    were synthesized from, so an edited spec is a changed configuration too.
    ``episode_automaton``: the navigation automaton the episodes play (``--strategy``'s; default
    ``nav``), from which the default patience is derived exactly as each episode derives it."""
    spec_hashes = {"spec": nav.slugsin_sha256,
                   "action_spec": None if action_automaton is None else action_automaton.slugsin_sha256}
    config = {k: v for k, v in sorted(vars(args).items()) if k not in NOT_CONFIG}
    config["action_spec"] = action
    if args.patience is None:  # the mission's own (sim/patience.py), as every episode derives it
        from sim.mission import load_mission

        played = nav if episode_automaton is None else episode_automaton
        config["patience"] = default_patience(args.steps, load_mission(args.spec), played)
    else:
        config["patience"] = args.patience
    config["spec_hashes"] = spec_hashes
    return config, spec_hashes


def episode_function(args, nav_path: str, action: str | None, recovery: str | None = None,
                     action_automaton: str | None = None):
    """The picklable ``seed -> dict`` of this campaign. Paths are made absolute, so the episode
    reads the same files whatever the worker's current folder (Ray workers run elsewhere)."""
    from sim.episode import run_episode

    absolute = lambda p: None if p is None else os.path.abspath(p)  # noqa: E731
    if args.physics:  # plans the mission itself, as gaitkeeper sim --physics does
        return functools.partial(physics_episode(), spec=absolute(args.spec), action_spec=absolute(action),
                                 obstacle=args.obstacle, steps=args.steps, patience=args.patience)
    return functools.partial(run_episode, spec=absolute(args.spec), automaton=absolute(nav_path),
                             obstacle=args.obstacle, steps=args.steps, action_spec=absolute(action),
                             action_automaton=absolute(action_automaton), patience=args.patience, recovery=absolute(recovery),
                             choose="clearance" if args.strategy == "permissive" else None)


def open_results(args, config: dict) -> ResultsFile:
    return ResultsFile(Path(args.results), config, resume=args.resume)
