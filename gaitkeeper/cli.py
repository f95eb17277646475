"""The ``gaitkeeper`` command: a dispatcher over the subcommands of each package.

Each subcommand lives in the package that owns its work and is registered here as
``name -> ("module:function", one-line help)``. The function reads the
remaining arguments ``argv`` and the program name ``prog`` and returns the exit
status. Modules are imported only when their subcommand runs, so ``gaitkeeper
--help`` stays fast and one package's import cost never burdens another's command.
"""

from __future__ import annotations

import importlib
import os
import sys
from typing import Callable

# name -> (entry point "module:function", help)
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "compile": ("compiler.cli:compile_main", "check a spec and lower it to .structuredslugs or .slugsin"),
    "synth": ("synthesis.synth:synth_main", "compile, synthesize, decode and verify a strategy automaton"),
    "explain": ("synthesis.explain:explain_main", "why a spec is unrealizable (a minimal core), or vacuous / not well-separated"),
    "verify": ("synthesis.cli:verify_main", "check independently that an automaton is a winning strategy"),
    "diff": ("synthesis.cli:diff_main", "behavioural difference between two automata (also git's diff driver)"),
    "show": ("synthesis.decisions:show_main", "draw an automaton's decisions on its map (--png)"),
    "policy": ("psp.cli:policy_main", "keyframe policy; --emit writes the spec fragment for specs/action.ltl"),
    "figures": ("psp.cli:figures_main", "phase portraits (Fig. 4) and viability surfaces (Fig. 5)"),
    "sim": ("sim.cli:sim_main", "run the automata on Cassie in MuJoCo; video, figures and metrics"),
    "campaign": ("sim.cli:campaign_main", "many seeded episodes against a (possibly adversarial) obstacle"),
    "doctor": ("sim.doctor:doctor_main", "check this installation: synthesizer, BuDDy, MuJoCo GL, Cassie model"),
    "plays": ("sim.plays:plays_main", "every play of the action game: keyframes, shortest, heading changes"),
    "explore": ("synthesis.explore:explore_main", "step through a strategy in the spec's terms (cells, beliefs, actions)"),
}


def _usage() -> str:
    width = max(len(name) for name in SUBCOMMANDS)
    lines = ["usage: gaitkeeper COMMAND [ARGS...]", "", "commands:"]
    for name, (_, text) in SUBCOMMANDS.items():
        lines.append(f"  {name.ljust(width)}  {text}")
    lines.append("")
    lines.append("Run 'gaitkeeper COMMAND --help' for the arguments of one command.")
    return "\n".join(lines)


def resolve(name: str) -> Callable[[list[str], str], int] | None:
    """Return the entry point of subcommand ``name``, or None when its module or
    function does not exist yet (the feature has not landed)."""
    target, _ = SUBCOMMANDS[name]
    module_name, _, function_name = target.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        # Only a missing module of our own means "not landed"; a missing
        # third-party dependency is a real error and must be reported as such.
        if exc.name is not None and (module_name == exc.name or module_name.startswith(exc.name + ".")):
            return None
        raise
    return getattr(module, function_name, None)


def _quiet_interrupts() -> None:
    """After an interrupt: a second Ctrl-C or SIGTERM during the last cleanup (interpreter
    shutdown, atexit handlers of libraries) must not print a traceback."""
    import signal

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)


def main(argv: list[str] | None = None) -> int:
    """Dispatch ``gaitkeeper COMMAND ARGS...``; returns the exit status."""
    args = sys.argv[1:] if argv is None else list(argv)
    if not args or args[0] in ("-h", "--help", "help"):
        print(_usage())
        return 0 if args else 2
    if args[0] == "--version":
        from gaitkeeper import __version__

        print(f"gaitkeeper {__version__}")
        return 0
    name, rest = args[0], args[1:]
    if name not in SUBCOMMANDS:
        print(f"gaitkeeper: unknown command '{name}' (commands: {', '.join(SUBCOMMANDS)})", file=sys.stderr)
        return 2
    from gaitkeeper import interrupt
    from gaitkeeper.errors import EXIT_INTERRUPTED, EXIT_USAGE, GaitkeeperError
    from gaitkeeper.usage import report_error

    interrupt.install()  # SIGTERM ends a run like Ctrl-C: cleanup, "interrupted", exit 130
    try:
        entry = resolve(name)
        if entry is None:
            print(f"gaitkeeper: '{name}' is not part of this installation", file=sys.stderr)
            return EXIT_USAGE
        return int(entry(rest, f"gaitkeeper {name}") or 0)
    except GaitkeeperError as exc:  # the family: its own message and exit status (errors.py)
        return report_error(exc, f"gaitkeeper {name}")
    except KeyboardInterrupt:
        _quiet_interrupts()
        print(f"gaitkeeper {name}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return 0
    except MemoryError:  # gaitkeeper itself (not a child) ran out: one line, not "internal error"
        print(f"gaitkeeper {name}: error: out of memory in gaitkeeper itself (Python); give it more memory "
              "(raise 'ulimit -v', close other jobs)", file=sys.stderr)
        return 1
    except Exception as exc:  # noqa: BLE001 - last line of defence: never a traceback
        if os.environ.get("GAITKEEPER_DEBUG"):
            raise
        print(f"gaitkeeper {name}: internal error: {type(exc).__name__}: {exc} "
              "(set GAITKEEPER_DEBUG=1 for a traceback)", file=sys.stderr)
        return 1


def entry() -> None:
    """The ``gaitkeeper`` program (console script and ``python -m gaitkeeper``): :func:`main`,
    and after an interrupt an immediate exit. By then every ``finally`` block has run (children
    stopped, temporary files removed); what remains is the interpreter's teardown of MuJoCo,
    matplotlib and numpy, which on a loaded machine takes seconds and would break the promise
    to stop within a second."""
    from gaitkeeper.errors import EXIT_INTERRUPTED

    status = main()
    if status == EXIT_INTERRUPTED:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(EXIT_INTERRUPTED)
    sys.exit(status)


if __name__ == "__main__":
    entry()
