"""``gaitkeeper sim`` and ``gaitkeeper campaign`` (docs/sim.md)."""

from __future__ import annotations

import argparse
import functools
import json
import os
import sys
from pathlib import Path
from gaitkeeper import fileio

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
    p.add_argument("--spec", default=DEFAULT_SPEC, help=f"navigation spec (default {DEFAULT_SPEC})")
    skip = "; 'none' checks the navigation game only" if optional_motion else ""
    p.add_argument("--action-spec", default=DEFAULT_ACTION_SPEC,
                   help=f"action planner spec (default {DEFAULT_ACTION_SPEC}{skip})")
    p.add_argument("--obstacle", choices=("random", "adversarial", "ambush", "reckless", "sparse"), default="adversarial",
                   help="the dynamic obstacle's policy (default adversarial; reckless breaks assumptions "
                        "(a)/(b) on purpose, a negative control)")
    p.add_argument("--strategy", choices=("default", "recovery", "bias-for-action", "permissive"), default="default",
                   help="the navigation strategy (sim/strategies.py): recovery follows SLUGS's recovery relation "
                        "after assumption breaks; permissive takes the move with the most clearance")
    p.add_argument("--patience", type=int, default=None,
                   help="navigation steps the obstacle blocks a waiting robot before it yields (default: "
                        "the longest assumption (c) allows for the episode length, docs/sim.md)")


def _prepare(args):
    """Up-to-date automata for the specs.  Returns (navigation automaton path, its automaton,
    the action spec or None, its automaton or None)."""
    from sim.automata_io import automaton_path, ensure_automaton

    nav = ensure_automaton(args.spec)
    action = None if args.action_spec in ("none", "") else args.action_spec
    action_automaton = None
    if action is not None:
        if not Path(action).is_file():
            print(f"{action}: not found; running without the motion layer", file=sys.stderr)
            action = None
        else:
            action_automaton = ensure_automaton(action)
    return str(automaton_path(args.spec)), nav, action, action_automaton


def _strategy_files(args, nav_path: str) -> dict:
    """``{"automaton", "recovery"}`` of ``--strategy``: the default is the automaton
    :func:`_prepare` made up to date; the others are made by :func:`sim.strategies.prepare`."""
    if args.strategy == "default":
        return {"automaton": nav_path, "recovery": None}
    from sim.strategies import prepare

    return prepare(args.spec, args.strategy)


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
        except (MissionError, AutomatonUnavailable, SimulationError) as exc:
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
    p.add_argument("--out", default="build/campaign/summary.json", help="the JSON summary to write")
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
    nav_path, nav, action, action_automaton = _prepare(args)
    config, spec_hashes = campaign_config(args, nav, action, action_automaton)
    files = _strategy_files(args, nav_path)
    episode = episode_function(args, files["automaton"], action, recovery=files["recovery"])
    seeds = list(range(args.seed, args.seed + args.episodes))
    with open_results(args, config) as results:
        episodes = run_recorded(episode, seeds, results, executor=args.executor, workers=args.workers,
                                address=args.address, spec_hashes=spec_hashes, progress=not args.no_progress,
                                batch=args.batch)
    summary = summarise(episodes)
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
    if args.physics:
        print(f"physics: falls={summary['falls']} completed={summary['completed']}/{len(episodes)} "
              f"physics wall time (all workers) {summary['physics_wall_s']} s")
    print(summary_line(summary))
    failed = (summary["collisions"] or summary["violations"] or summary["assumption_breaks"] or summary["errors"]
              or summary.get("falls") or (args.physics and summary["completed"] < len(episodes)))
    if summary["checked"] is None:
        print(f"{prog}: error: not checked: the motion layer did not run (no action spec), so no executed "
              "keyframe was re-checked", file=sys.stderr)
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
    p.add_argument("--out", default="build/sim", help="output folder (default build/sim)")
    p.add_argument("--no-video", action="store_true", help="checks and figures only")
    p.add_argument("--no-cassie", action="store_true",
                   help="plan and figures only: no Cassie model, no MuJoCo checks, no video")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--kinematic", action="store_true",
                      help="play the plan back by inverse kinematics (the default while Cassie cannot yet "
                           "walk under physics, docs/sim-mujoco.md)")
    mode.add_argument("--physics", action="store_true",
                      help="walk the plan under MuJoCo physics with the torque controller (issue 12; "
                           "fails the run when Cassie falls)")
    args = p.parse_args(argv)
    if args.steps < 1:
        p.error("--steps must be positive")
    if args.patience is not None and args.patience < 1:
        p.error("--patience must be positive")
    if args.physics and args.no_cassie:
        p.error("--physics needs the Cassie model; drop --no-cassie")
    out = Path(args.out)
    started = time.perf_counter()
    if args.action_spec in ("none", "") or not Path(args.action_spec).is_file():
        p.error(f"--action-spec {args.action_spec!r}: the simulation needs the action planner's spec")
    nav_path, nav, action, action_automaton = _prepare(args)
    mission = load_mission(args.spec)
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
    planned = time.perf_counter() - started
    print(f"planned {len(run.steps)} navigation steps, {motion['keyframes']} keyframes, "
          f"{motion['duration']:.0f} s of walking in {planned:.1f} s", file=sys.stderr)
    if args.physics:
        from sim.physics.cli import physics_sim

        return physics_sim(prog, args, plan, terrain, run, motion, action, out)
    from sim.render import render_run

    rendered = render_run(plan, terrain, out, video=not (args.no_video or args.no_cassie), progress=True,
                          cassie=not args.no_cassie)
    nav_summary = run.summary()
    metrics = {
        "spec": args.spec, "action_spec": action, "seed": args.seed, "obstacle": args.obstacle,
        **({"strategy": args.strategy} if args.strategy != "default" else {}),
        "navigation": nav_summary, "motion": motion,
        "mujoco": {"ok": rendered["ok"], "checks": rendered["checks"], "skipped": rendered["skipped"]},
        "files": {k: rendered.get(k) for k in ("video", "topdown", "trajectory", "checks_json")},
    }
    metrics_path = out / "metrics.json"
    fileio.write_text(metrics_path, json.dumps(metrics, indent=1, sort_keys=True, default=str) + "\n")
    for label, path in (("video", rendered.get("video")), ("top-down figure (Fig. 7)", rendered.get("topdown")),
                        ("3D figure (Fig. 8)", rendered.get("trajectory")), ("metrics", str(metrics_path))):
        if path:
            print(f"{label}: {path}")
    for reason in rendered["skipped"]:
        print(f"skipped: {reason}")
    bad = (nav_summary["collisions"] + nav_summary["assumption_breaks"] + motion["violations"]
           + motion["continuous_collisions"])
    print(f"collisions={nav_summary['collisions'] + motion['continuous_collisions']} "
          f"violations={motion['violations']} assumption_breaks={nav_summary['assumption_breaks']} "
          + (f"recovered={nav_summary['recovered']} collisions_recovering="
             f"{nav_summary['collisions_recovering'] + run.recovering_collisions(motion['continuous_collision_steps'])} "
             if "recovered" in nav_summary else "") +
          f"goal_visits={nav_summary['goal_visits']} keyframes={motion['keyframes']} checked={motion['checked']} "
          f"max_tracking_error={motion['max_tracking_error']:.3f} mujoco_ok={rendered['ok']}")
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
    return 1 if bad or rendered["ok"] is False or missing else 0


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
