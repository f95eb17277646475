"""``gaitkeeper sim`` and ``gaitkeeper campaign`` (docs/sim.md)."""

from __future__ import annotations

import argparse
import functools
import json
import os
import sys
from pathlib import Path
from gaitkeeper import fileio

#: The bundled mission and the action planner's spec, found from the checkout or the installed
#: package data (gaitkeeper/resources.py), never from the working directory.
DEFAULT_SPEC = "specs/pickup.ltl"
DEFAULT_ACTION_SPEC = "specs/action.ltl"
#: Navigation steps per campaign episode.  The shortest pick-up -> drop-off -> pick-up round trip
#: of specs/pickup.ltl is 20 coarse moves; 200 steps leave room for several round trips even when
#: the obstacle makes the robot wait (it yields after 3 waiting steps, assumption (c)).
EPISODE_STEPS = 200


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # usage errors: one line, status 2
        raise SystemExit(f"{self.prog}: error: {message}")


def _usage_exit(exc: SystemExit) -> int:
    if isinstance(exc.code, str):
        print(exc.code, file=sys.stderr)
        return 2
    return int(exc.code or 0)


def _common(p: argparse.ArgumentParser, optional_motion: bool) -> None:
    p.add_argument("--spec", help=f"navigation spec (default: the bundled {DEFAULT_SPEC})")
    skip = "; 'none' runs without it, which fails unless --navigation-only" if optional_motion else ""
    p.add_argument("--action-spec", help="action planner spec (default: specs/action.ltl of the spec's project, "
                                         f"else action.ltl beside the spec, else the bundled one{skip})")
    if optional_motion:
        p.add_argument("--navigation-only", action="store_true",
                       help="check the navigation game only, without the motion layer (said in the summary)")
    p.add_argument("--build-dir", help="where re-synthesized automata and intermediates go "
                                       "(default: build/ of each spec's project)")
    p.add_argument("--obstacle", type=_obstacle_policies, default="adversarial", metavar="POLICY[,POLICY...]",
                   help="the dynamic obstacles' policy: random, adversarial, ambush, reckless or sparse "
                        "(default adversarial; reckless breaks assumptions (a)/(b) on purpose, a negative "
                        "control). One name applies to every obstacle (one per 'belief' of the spec); a "
                        "comma-separated list gives one per obstacle in the spec's declaration order, e.g. "
                        "adversarial,random. Adversarial obstacles coordinate (pinch from two sides)")
    p.add_argument("--strategy", choices=("default", "recovery", "bias-for-action", "permissive"), default="default",
                   help="the navigation strategy (sim/strategies.py): recovery follows SLUGS's recovery relation "
                        "after assumption breaks; permissive takes the move with the most clearance")
    p.add_argument("--patience", type=int, default=None,
                   help="navigation steps the obstacle blocks a waiting robot before it yields (default: "
                        "the longest assumption (c) allows for the episode length, docs/sim.md)")


def _obstacle_policies(text: str) -> str:
    """argparse type of --obstacle: the text itself, once every name in it is a policy."""
    import argparse

    from sim.obstacles import PolicyListError, parse_policies

    try:
        parse_policies(text)
    except PolicyListError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return ",".join(n.strip() for n in text.split(","))


def _check_policies(args) -> None:
    """Refuse, before any synthesis or episode, an --obstacle list whose length is neither 1
    nor the spec's number of obstacles (belief declarations): PolicyListError, a usage error."""
    from sim.mission import load_mission
    from sim.obstacles import policies_for

    if "," in args.obstacle:
        policies_for(args.obstacle, load_mission(_spec_of(args)).obstacle_names)


def _spec_of(args) -> str:
    """The navigation spec: as given (relative to the working directory) or the bundled one."""
    from gaitkeeper import resources

    return args.spec if args.spec else str(resources.bundled(DEFAULT_SPEC))


def _action_spec_of(args, p, spec: str) -> str | None:
    """The action planner's spec, or None for a navigation-only run (asked for explicitly)."""
    from gaitkeeper import resources

    if getattr(args, "navigation_only", False) or args.action_spec in ("none", ""):
        return None
    if args.action_spec:
        if not Path(args.action_spec).is_file():
            p.error(f"--action-spec {args.action_spec!r}: no such file")
        return args.action_spec
    found = resources.companion(spec, DEFAULT_ACTION_SPEC)
    if found is None:
        project = resources.project_of(spec)
        p.error(f"no action planner spec for {spec}: none at {project / DEFAULT_ACTION_SPEC}, beside the spec, "
                "or bundled; pass --action-spec PATH"
                + (" or --navigation-only" if hasattr(args, "navigation_only") else ""))
    return str(found)


def _prepare(args, p):
    """Up-to-date automata for the specs.  Returns (spec, navigation automaton path, its
    automaton, the action spec or None, its automaton path or None, its automaton or None)."""
    from sim.automata_io import locate_automaton
    from sim.mission import load_mission

    spec = _spec_of(args)
    action = _action_spec_of(args, p, spec)
    mission = load_mission(spec)  # the contract first: a spec the simulator cannot run is not synthesized
    nav_path, nav = locate_automaton(spec, build_dir=args.build_dir)
    from sim.goals import unreached_goals

    for label in unreached_goals(mission, nav):
        print(f"{p.prog}: warning: goal {label} holds in no state of {nav_path}: no play reaches it "
              "(the strategy wins by making the environment break its assumptions; run 'gaitkeeper "
              "explain' on the spec)", file=sys.stderr)
    action_path = action_automaton = None
    if action is not None:
        action_path, action_automaton = locate_automaton(action, build_dir=args.build_dir)
    return spec, str(nav_path), nav, action, None if action_path is None else str(action_path), action_automaton


def _goal_lines(goal_visits: dict, reached: dict | None = None, episodes: int | None = None) -> list[str]:
    """One line per goal: its label (source text and line) and its count."""
    out = []
    for label, n in goal_visits.items():
        tail = f", reached in {reached[label]}/{episodes} episodes" if reached is not None else ""
        out.append(f"goal {label}: {'min ' if reached is not None else ''}{n} visit(s){tail}")
    return out


def _strategy_files(args, nav_path: str) -> dict:
    """``{"automaton", "recovery"}`` of ``--strategy``: the default is the automaton
    :func:`_prepare` made up to date; the others are made by :func:`sim.strategies.prepare`."""
    if args.strategy == "default":
        return {"automaton": nav_path, "recovery": None}
    from sim.automata_io import cache_dir
    from sim.strategies import prepare

    return prepare(args.spec, args.strategy, cache_dir(args.spec, args.build_dir))


def _errors(fn):
    """Report spec, mission and automaton errors in one line (or with carets), never a traceback."""

    @functools.wraps(fn)
    def wrapper(argv, prog):
        from compiler.diagnostics import SpecError
        from gaitkeeper.errors import GaitkeeperError, SimulationError
        from sim.automata_io import AutomatonUnavailable
        from sim.mission import MissionError

        try:
            return fn(argv, prog)
        except SystemExit as exc:
            return _usage_exit(exc)
        except SpecError as exc:
            print(exc.render(), file=sys.stderr)
            return 1
        except MissionError as exc:
            print(exc.render(), file=sys.stderr)
            return 1
        except (AutomatonUnavailable, SimulationError) as exc:
            print(f"{prog}: error: {exc}", file=sys.stderr)
            return 1
        except GaitkeeperError as exc:  # usage (campaign options), results file, output files
            print(exc.render(prog), file=sys.stderr)
            return exc.exit_status
        except OSError as exc:
            print(f"{prog}: error: {exc.filename or ''}: {exc.strerror or exc}", file=sys.stderr)
            return 1

    return wrapper


@_errors
def campaign_main(argv: list[str], prog: str = "gaitkeeper campaign") -> int:
    """``gaitkeeper campaign --episodes N --obstacle adversarial [--executor local|ray]``: N seeded
    episodes on all cores or a Ray cluster; each one appended to ``--results`` as it finishes."""
    from sim.campaign import run_recorded, summarise, summary_line, write_summary
    from sim.campaign_setup import (add_campaign_options, campaign_config, check_options, episode_function,
                                    open_results)

    p = _Parser(prog=prog, description="Run many seeded episodes and summarise collisions, "
                                        "safety-criterion violations, assumption breaks and goal visits.")
    _common(p, optional_motion=True)
    p.add_argument("--episodes", type=int, default=100, help="number of episodes (default 100)")
    p.add_argument("--steps", type=int, default=EPISODE_STEPS,
                   help=f"navigation steps per episode (default {EPISODE_STEPS})")
    p.add_argument("--seed", type=int, default=0, help="first seed (episodes use seed, seed+1, ...)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="processes (default: all cores)")
    p.add_argument("--out", default="build/campaign/summary.json",
                   help="the JSON summary to write (relative to the working directory)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_campaign_options(p, physics_steps=SIM_STEPS)
    args = p.parse_args(argv)
    if args.physics and "--steps" not in argv:
        args.steps = SIM_STEPS
    if args.episodes < 1 or args.steps < 1:
        p.error("--episodes and --steps must be positive")
    if args.patience is not None and args.patience < 1:
        p.error("--patience must be positive")
    check_options(args)
    _check_policies(args)
    spec, nav_path, nav, action, action_path, action_automaton = _prepare(args, p)
    args.spec = spec  # resolved (the bundled one by default): what the episodes and the config read
    files = _strategy_files(args, nav_path)
    played = None
    if files["automaton"] != nav_path:  # --strategy's automaton: the episodes derive patience from it
        from synthesis import read_automaton

        played = read_automaton(files["automaton"])
    config, spec_hashes = campaign_config(args, nav, action, action_automaton, episode_automaton=played)
    episode = episode_function(args, files["automaton"], action, recovery=files["recovery"],
                               action_automaton=action_path)
    seeds = list(range(args.seed, args.seed + args.episodes))
    with open_results(args, config) as results:
        episodes = run_recorded(episode, seeds, results, executor=args.executor, workers=args.workers,
                                address=args.address, spec_hashes=spec_hashes, progress=not args.no_progress,
                                batch=args.batch)
    summary = summarise(episodes)
    summary["motion_layer"] = action is not None
    if args.physics:
        walked = [e for e in episodes if not e.get("error")]
        summary["falls"] = sum(e["falls"] for e in walked)
        summary["completed"] = sum(bool(e["completed"]) for e in walked)
        summary["physics_wall_s"] = round(sum(e["wall_s"] for e in walked), 1)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_summary(out, episodes, summary, {**config, "episodes": args.episodes, "first_seed": args.seed})
    print(f"wrote {out}; results: {args.results}")
    for e in episodes:
        if e.get("error"):
            print(f"{prog}: episode {e['seed']} failed: {e['error']}", file=sys.stderr)
    for line in _goal_lines(summary["goal_min_visits"], summary["goal_reached_episodes"], summary["episodes"]):
        print(line)
    if action is None:
        why = "--navigation-only" if args.navigation_only else "no action spec"
        print(f"motion layer: not checked ({why}): no keyframe criteria, no clearance to walls, no footing")
    else:
        clearance = summary.get("min_static_clearance")
        print(f"motion layer: {action}: keyframe criteria, clearance and footing checked; static contacts "
              f"{summary['static_contacts']}, closest footprint-wall clearance "
              + ("n/a" if clearance is None else f"{clearance:.2f} m")
              + f", footing errors {summary.get('footing_errors', 0)} (counted as violations)")
        for detail in summary.get("static_contact_details", [])[:5]:
            print(f"static contact: {detail}")
    if args.physics:
        print(f"physics: falls={summary['falls']} completed={summary['completed']}/{len(episodes)} "
              f"physics wall time (all workers) {summary['physics_wall_s']} s")
    print(summary_line(summary))
    failed = (summary["collisions"] or summary["violations"] or summary["assumption_breaks"] or summary["errors"]
              or summary.get("falls") or (args.physics and summary["completed"] < len(episodes)))
    if summary["checked"] is None and not args.navigation_only:
        print(f"{prog}: error: not checked: the motion layer did not run (no action spec), so no executed "
              "keyframe was re-checked; pass --navigation-only to check the navigation game alone", file=sys.stderr)
        return 1
    return 1 if failed else 0


#: Navigation steps of the ``make sim`` run: about two pick-up/drop-off legs.
SIM_STEPS = 40


@_errors
def sim_main(argv: list[str], prog: str = "gaitkeeper sim") -> int:
    """``gaitkeeper sim``: one seeded run of the whole hierarchy on Cassie in MuJoCo."""
    import time

    from sim.mission import load_mission
    from sim.motion import ActionGame, ActionGameError

    p = _Parser(prog=prog, description="Run the navigation and action automata, the keyframe policy and "
                                        "the phase-space planner on Cassie in MuJoCo; write a video, figures "
                                        "and the run's metrics.")
    _common(p, optional_motion=False)
    p.add_argument("--seed", type=int, default=0, help="the obstacle's seed (default 0)")
    p.add_argument("--steps", type=int, default=SIM_STEPS, help=f"navigation steps (default {SIM_STEPS})")
    p.add_argument("--out", default="build/sim", help="output folder (default build/sim of the working directory)")
    p.add_argument("--no-video", action="store_true", help="checks and figures only")
    p.add_argument("--no-cassie", action="store_true",
                   help="plan and figures only: no Cassie model, no MuJoCo checks, no video (said in the summary)")
    p.add_argument("--snapshot", type=float, action="append", default=[], metavar="T",
                   help="also draw the top-down figure at plan time T seconds (repeatable): topdown_t<T>.png")
    p.add_argument("--animation", action="store_true",
                   help="also write an animated top-down view of the whole run (topdown.gif)")
    p.add_argument("--allow-unreached", action="store_true",
                   help="a goal the run does not reach is a warning, not a failure (a run shorter than "
                        "the mission, on purpose)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--kinematic", action="store_true",
                      help="play the plan back by inverse kinematics (the default while Cassie cannot yet "
                           "walk under physics, docs/sim-mujoco.md)")
    mode.add_argument("--physics", action="store_true",
                      help="walk the plan under MuJoCo physics with the torque controller (issue 12; "
                           "fails the run when Cassie falls)")
    from sim.physics.run import WALKERS

    p.add_argument("--walker", choices=WALKERS, default=None,
                   help="with --physics: the walker, psp's (the default) or the cadence walker of the "
                        "straight, turn and stop scenarios (docs/sim-mujoco.md, session 13)")
    args = p.parse_args(argv)
    if args.steps < 1:
        p.error("--steps must be positive")
    if any(t < 0 for t in args.snapshot):
        p.error("--snapshot times must be >= 0")
    if args.patience is not None and args.patience < 1:
        p.error("--patience must be positive")
    if args.physics and args.no_cassie:
        p.error("--physics needs the Cassie model; drop --no-cassie")
    if args.walker is not None and not args.physics:
        p.error("--walker chooses the physics walker; it needs --physics")
    if args.action_spec in ("none", ""):
        p.error(f"--action-spec {args.action_spec!r}: the simulation needs the action planner's spec")
    out = Path(args.out)
    started = time.perf_counter()
    _check_policies(args)
    spec, nav_path, nav, action, _, action_automaton = _prepare(args, p)
    args.spec = spec  # resolved (the bundled one by default)
    mission = load_mission(spec)
    game = ActionGame.load(action, action_automaton)
    from sim.mission_run import plan_mission

    files = _strategy_files(args, nav_path)
    if args.strategy != "default":
        from synthesis import read_automaton

        nav = read_automaton(files["automaton"])
    try:
        planned_run = plan_mission(mission, nav, game, obstacle=args.obstacle, seed=args.seed, steps=args.steps,
                                   patience=args.patience, recovery=files["recovery"],
                                   recovery_automaton=files["automaton"],
                                   choose="clearance" if args.strategy == "permissive" else None)
    except ActionGameError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 1
    run, terrain, plan, motion = planned_run.run, planned_run.terrain, planned_run.plan, planned_run.motion
    cells = planned_run.goal_cells
    planned = time.perf_counter() - started
    print(f"planned {len(run.steps)} navigation steps, {motion['keyframes']} keyframes, "
          f"{motion['duration']:.0f} s of walking in {planned:.1f} s", file=sys.stderr)
    nav_summary = run.summary()
    goal_visits = nav_summary["goal_visits"]
    missed = [label for label, n in goal_visits.items() if n == 0]
    if args.physics:
        from sim.physics.cli import physics_sim

        status = physics_sim(prog, args, plan, terrain, run, motion, action, out)
        failed_goals = _report_unreached(prog, args, missed, len(goal_visits), len(run.steps))
        return status or (1 if failed_goals else 0)
    from sim.render import render_run

    goals = [(label, sorted(cells.get(label, ()))) for label in mission.goal_labels]
    rendered = render_run(plan, terrain, out, video=not (args.no_video or args.no_cassie), progress=True,
                          cassie=not args.no_cassie, snapshots=tuple(args.snapshot),
                          animation=args.animation, goals=goals)
    metrics = {
        "spec": spec, "action_spec": action, "seed": args.seed, "obstacle": args.obstacle,
        **({"strategy": args.strategy} if args.strategy != "default" else {}),
        "navigation": nav_summary, "motion": motion,
        "goals": [{"goal": label, "visits": nav_summary["goal_visits"][label],
                   "cells": [mission.grid.value_name(c) for c in cs]} for label, cs in goals],
        "unreached_goals": missed,
        "mujoco": {"ok": rendered["ok"], "checks": rendered["checks"], "skipped": rendered["skipped"]},
        "files": {k: rendered.get(k) for k in ("video", "topdown", "trajectory", "checks_json", "animation",
                                               "snapshots")},
    }
    metrics_path = out / "metrics.json"
    fileio.write_text(metrics_path, json.dumps(metrics, indent=1, sort_keys=True, default=str) + "\n")
    for label, path in (("video", rendered.get("video")), ("top-down figure (Fig. 7)", rendered.get("topdown")),
                        ("3D figure (Fig. 8)", rendered.get("trajectory")),
                        ("animated top-down view", rendered.get("animation")), ("metrics", str(metrics_path))):
        if path:
            print(f"{label}: {path}")
    for path in rendered.get("snapshots") or ():
        print(f"snapshot: {path}")
    for reason in rendered["skipped"]:
        print(f"skipped: {reason}")
    for line in _goal_lines(nav_summary["goal_visits"]):
        print(line)
    for detail in motion.get("static_contact_details", [])[:5]:
        print(f"static contact: {detail}", file=sys.stderr)
    for detail in motion.get("footing_details", [])[:5]:
        print(f"footing: {detail}", file=sys.stderr)
    collisions = nav_summary["collisions"] + motion["continuous_collisions"] + motion["static_contacts"]
    bad = collisions + nav_summary["assumption_breaks"] + motion["violations"]
    mujoco = "skipped (--no-cassie)" if args.no_cassie else ("ok" if rendered["ok"] else
                                                            "skipped (no Cassie)" if rendered["ok"] is None else "FAILED")
    print(f"collisions={collisions} static_contacts={motion['static_contacts']} "
          f"violations={motion['violations']} assumption_breaks={nav_summary['assumption_breaks']} "
          + (f"recovered={nav_summary['recovered']} collisions_recovering="
             f"{nav_summary['collisions_recovering'] + run.recovering_collisions(motion['continuous_collision_steps'])} "
             if "recovered" in nav_summary else "") +
          f"goal_visits={nav_summary['goal_visits']} keyframes={motion['keyframes']} checked={motion['checked']} "
          f"max_tracking_error={motion['max_tracking_error']:.3f} mujoco_ok={rendered['ok']} mujoco={mujoco}")
    if motion["checked"] != motion["keyframes"]:
        print(f"{prog}: error: {motion['keyframes'] - motion['checked']} executed keyframes were not re-checked",
              file=sys.stderr)
        bad += 1
    # The main job must not pass silently when it could not run: without Cassie (or without
    # the video, when one was asked for) the run fails and names the fix, unless --no-cassie
    # or --no-video said so on purpose.
    missing = _missing_main_job(rendered["skipped"], args)
    for line in missing:
        print(f"{prog}: error: {line}", file=sys.stderr)
    failed_goals = _report_unreached(prog, args, missed, len(goal_visits), len(run.steps))
    return 1 if bad or rendered["ok"] is False or missing or failed_goals else 0


def _report_unreached(prog: str, args, missed: list[str], goals: int, steps: int) -> bool:
    """A goal the run never reached is the mission not done (docs/sim.md, "Nothing silent"):
    one line naming the ``missed`` goal labels of the ``goals``, reached in none of the run's
    ``steps`` navigation steps, an error unless ``--allow-unreached`` made it a warning.
    Returns whether it fails the run; prints nothing when every goal was reached."""
    if not missed:
        return False
    remedies = "more --steps or a lower --patience" + ("" if args.allow_unreached else ", or --allow-unreached to accept it")
    line = (f"{len(missed)} of {goals} goal(s) not reached in {steps} navigation steps: "
            + "; ".join(missed) + f" (the environment may keep a goal from being reached in a finite run: {remedies})")
    print(f"{prog}: {'warning' if args.allow_unreached else 'error'}: {line}", file=sys.stderr)
    return not args.allow_unreached


def _missing_main_job(skipped: list[str], args) -> list[str]:
    """What the run was asked for but could not do, each with the fix (empty when all ran)."""
    problems = []
    for reason in skipped:
        if reason.startswith("Cassie:") and not args.no_cassie:
            problems.append(f"{reason}; point MENAGERIE_ROOT at a mujoco-menagerie checkout (or "
                            "`pip install mujoco-menagerie`), or pass --no-cassie to skip Cassie")
        elif reason.startswith("video:") and not (args.no_video or args.no_cassie) \
                and "no Cassie model" not in reason:
            problems.append(f"{reason}; headless rendering needs EGL or OSMesa (`apt-get install libegl1 "
                            "libegl-mesa0 libgl1-mesa-dri libosmesa6`, MUJOCO_GL=egl or osmesa), or pass "
                            "--no-video")
    return problems
