"""``gaitkeeper explore SPEC``: step through a strategy in source terms (issue 19).

SLUGS's ``--interactiveStrategy`` shell speaks bits (``XMAKETRANS 0110``); this one speaks the
spec's words: cells, belief values and action names, as the automaton's symbol table names
them. It reads the spec's up-to-date automaton (``automata/<stem>.gka``, synthesized when
missing or stale; ``--automaton`` names another) and keeps a path of states:

- ``start [VAR=VALUE ...]``: begin at the first initial state with these inputs;
- ``state``: the current state, and how many next inputs the strategy answers;
- ``inputs``: every next input the environment's assumptions allow here, with the answer;
- ``move VAR=VALUE ...``: the environment's next input (inputs left out must be the same in
  every allowed move); prints the system's answer and makes it the current state;
- ``back``: undo the last move; ``path``: the states so far; ``help``; ``quit`` (or end of
  input).

Tab completion (readline, when the terminal has it) completes commands, ``VAR=`` and, after
``VAR=``, the values that variable takes in the moves allowed from here.

An unrealizable spec has no system strategy: after synth's report (the environment's
counterstrategy in source terms and a play it forces), explore exits 1 naming the
counterstrategy file and the ``slugs --interactiveStrategy`` command that steps through it in
bits (SLUGS's counterstrategy shell). It does not yet step through it in source terms.
"""

from __future__ import annotations

import argparse
import cmd
import sys
from pathlib import Path

from gaitkeeper.errors import GaitkeeperError
from synthesis.model import Automaton


class ExploreShell(cmd.Cmd):
    """The command loop over ``automaton`` (see the module docstring)."""

    intro = "Exploring the strategy; 'help' lists the commands, tab completes them."
    prompt = "explore> "

    def __init__(self, automaton: Automaton, stdin=None, stdout=None):
        super().__init__(stdin=stdin, stdout=stdout)
        if stdin is not None:
            self.use_rawinput = False
        self.a = automaton
        self.inputs = [v for v in automaton.variables if v.owner == "input"]
        self.path: list[int] = []

    # -- helpers ------------------------------------------------------------------------
    def say(self, text: str = "") -> None:
        self.stdout.write(text + "\n")

    def _show(self, state: int, owner: str | None = None) -> str:
        return " ".join(f"{v.name}={v.show(self.a.values[state][i])}" for i, v in enumerate(self.a.variables)
                        if owner is None or v.owner == owner) or "(none)"

    def _assignments(self, arg: str) -> dict[str, str] | None:
        out = {}
        names = {v.name for v in self.inputs}
        for item in arg.split():
            name, eq, value = item.partition("=")
            if not eq or name not in names:
                self.say(f"error: '{item}' is not INPUT=VALUE (inputs: {', '.join(sorted(names))})")
                return None
            out[name] = value
        return out

    def _matching(self, candidates: list[int], given: dict[str, str]) -> list[int]:
        index = {v.name: i for i, v in enumerate(self.a.variables)}
        return [t for t in candidates
                if all(self.a.variables[index[n]].show(self.a.values[t][index[n]]) == x for n, x in given.items())]

    def _candidates(self) -> list[int]:
        return list(self.a.successors[self.path[-1]]) if self.path else list(self.a.initial)

    def _values_of(self, name: str) -> list[str]:
        index = next(i for i, v in enumerate(self.a.variables) if v.name == name)
        v = self.a.variables[index]
        return sorted({v.show(self.a.values[t][index]) for t in self._candidates()})

    def _complete_assignments(self, text: str) -> list[str]:
        name, eq, value = text.partition("=")
        if not eq:
            return [f"{v.name}=" for v in self.inputs if v.name.startswith(name)]
        if name not in {v.name for v in self.inputs}:
            return []
        return [f"{name}={x} " for x in self._values_of(name) if x.startswith(value)]

    def completenames(self, text, *ignored):
        # readline as Python sets it up appends nothing to a completion: a command gets its space
        return [name + " " for name in super().completenames(text, *ignored)]

    # -- commands -----------------------------------------------------------------------
    def preloop(self) -> None:
        try:
            import readline

            readline.set_completer_delims(" \t\n")
        except ImportError:  # no readline: the shell works, without completion
            pass
        if self.a.initial:
            self.path = [self.a.initial[0]]
            self.say(f"start: {self._show(self.path[-1])}")
        else:
            self.say("the automaton has no initial state (the environment's initial condition is unsatisfiable)")

    def emptyline(self) -> bool:
        return False

    def default(self, line: str) -> bool:
        self.say(f"error: unknown command '{line.split()[0]}' (try help)")
        return False

    def do_start(self, arg: str) -> None:
        """start [INPUT=VALUE ...]: begin at the first initial state with these inputs."""
        given = self._assignments(arg)
        if given is None:
            return
        found = self._matching(list(self.a.initial), given)
        if not found:
            self.say("error: no initial state has these inputs")
            return
        self.path = [found[0]]
        self.say(f"start: {self._show(found[0])}")

    def complete_start(self, text, line, begidx, endidx):
        return self._complete_assignments(text)

    def do_state(self, arg: str) -> None:
        """state: the current state and how many next inputs the strategy answers."""
        if not self.path:
            self.say("no current state")
            return
        s = self.path[-1]
        self.say(f"state {self.a.label(s)}: {self._show(s)}")
        self.say(f"{len(self.a.successors[s])} allowed next inputs (see 'inputs')")

    def do_inputs(self, arg: str) -> None:
        """inputs: every next input the assumptions allow from here, with the system's answer."""
        if not self.path:
            self.say("no current state")
            return
        for t in self.a.successors[self.path[-1]]:
            self.say(f"  {self._show(t, 'input')}  ->  {self._show(t, 'output')}")

    def do_move(self, arg: str) -> None:
        """move INPUT=VALUE ...: the environment's next input; prints the system's answer."""
        if not self.path:
            self.say("no current state")
            return
        given = self._assignments(arg)
        if given is None:
            return
        found = self._matching(self._candidates(), given)
        if not found:
            self.say("error: the environment's assumptions allow no such move here (see 'inputs')")
            return
        inputs = {self._show(t, "input") for t in found}
        if len(inputs) > 1:
            self.say(f"error: {len(inputs)} allowed moves match; give more inputs: " + "; ".join(sorted(inputs)[:5]))
            return
        self.path.append(found[0])
        self.say(f"answer: {self._show(found[0], 'output')}")
        self.say(f"now: {self._show(found[0])}")

    def complete_move(self, text, line, begidx, endidx):
        return self._complete_assignments(text)

    def do_back(self, arg: str) -> None:
        """back: undo the last move."""
        if len(self.path) <= 1:
            self.say("at the start")
            return
        self.path.pop()
        self.say(f"now: {self._show(self.path[-1])}")

    def do_path(self, arg: str) -> None:
        """path: the states so far."""
        for k, s in enumerate(self.path):
            self.say(f"{k:3d}  {self._show(s)}")

    def do_quit(self, arg: str) -> bool:
        """quit: leave the shell."""
        return True

    do_exit = do_quit

    def do_EOF(self, arg: str) -> bool:  # noqa: N802 (cmd's name for the end of input)
        self.say()
        return True


def _up_to_date(spec: Path) -> Automaton | None:
    """The committed automaton of ``spec`` (automata/<stem>.gka) when it was made from the spec
    as compiled now, else a fresh one from ``gaitkeeper synth`` (None when that fails: it has
    said why)."""
    from synthesis import EXTENSION, read_automaton
    from synthesis.loading import load_spec
    from synthesis.synth import synth_main

    path = Path("automata") / f"{spec.stem}{EXTENSION}"
    if path.is_file() and read_automaton(path).slugsin_sha256 == load_spec(spec).sha256:
        return read_automaton(path)
    if synth_main([str(spec), "-o", str(path), "--quiet"]) != 0:
        return None
    return read_automaton(path)


def _counterstrategy_hint(spec: Path) -> str | None:
    """Reads ``spec`` (compiled now) and build/<stem>.synth.json and .slugsin (the last
    synthesis, run from this directory). Returns, when that synthesis found this very spec
    unrealizable, the lines saying where its counterstrategy can be stepped through (there is
    no system strategy to explore); else None."""
    import json

    from compiler.symbols import sha256_text
    from synthesis.loading import load_spec

    build = Path("build")
    try:
        loaded = load_spec(spec)
        stamp = json.loads((build / f"{spec.stem}.synth.json").read_text(encoding="utf-8"))
        slugsin = (build / f"{spec.stem}.slugsin").read_text(encoding="utf-8")
    except (GaitkeeperError, OSError, ValueError):
        return None
    if not isinstance(stamp, dict) or stamp.get("verdict") != "unrealizable" or sha256_text(slugsin) != loaded.sha256:
        return None
    return (f"{spec}: unrealizable: there is no strategy of the system to explore. The environment's "
            f"counterstrategy is in {build / (spec.stem + '.counterstrategy.txt')} (source terms); to step "
            f"through it, SLUGS's counterstrategy shell (in bits): "
            f"slugs/build/slugs --interactiveStrategy {build / (spec.stem + '.slugsin')}")


def explore_main(argv: list[str], prog: str = "gaitkeeper explore") -> int:
    """``gaitkeeper explore SPEC [--automaton PATH]``: the shell of the module docstring."""
    p = argparse.ArgumentParser(prog=prog, description="Step through a strategy automaton in the spec's terms.")
    p.add_argument("spec", help="the spec (.ltl)")
    p.add_argument("--automaton", help="the automaton to explore (default: the spec's, synthesized when stale)")
    try:
        args = p.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    from synthesis import read_automaton

    if args.automaton:
        automaton = read_automaton(Path(args.automaton))
    else:
        automaton = _up_to_date(Path(args.spec))
        if automaton is None:
            hint = _counterstrategy_hint(Path(args.spec))
            if hint:
                print(f"{prog}: {hint}", file=sys.stderr)
            return 1
    try:
        ExploreShell(automaton).cmdloop()
    except KeyboardInterrupt:
        print(file=sys.stderr)
        return 130
    return 0


__all__ = ["ExploreShell", "explore_main", "GaitkeeperError"]
