"""Getting the strategy automaton of a spec for the simulator.

The committed automaton (``automata/<stem>.gka``, written by ``gaitkeeper synth``) is used when
its header's hash equals the hash of the spec compiled now; otherwise the spec is synthesized
again (``synthesis.synth``), so the simulator never runs a stale strategy.
"""

from __future__ import annotations

import contextlib
import io
import sys
from pathlib import Path

from synthesis import EXTENSION, Automaton, read_automaton
from gaitkeeper.errors import SimulationError


class AutomatonUnavailable(SimulationError):
    """The spec could not be synthesized (error or unrealizable); the message says why."""


def automaton_path(spec: str | Path) -> Path:
    return Path("automata") / f"{Path(spec).stem}{EXTENSION}"


def current_hash(spec: str | Path) -> str:
    """sha256 of the spec's .slugsin as compiled now (the automaton header's ``slugsin-sha256``)."""
    from synthesis.loading import load_spec

    return load_spec(Path(spec)).sha256


def ensure_automaton(spec: str | Path, quiet: bool = False) -> Automaton:
    """The up-to-date automaton of ``spec``, synthesizing it when missing or stale."""
    path = automaton_path(spec)
    if path.is_file():
        automaton = read_automaton(path)
        if automaton.slugsin_sha256 == current_hash(spec):
            return automaton
    from synthesis.synth import synth_main

    err = io.StringIO()
    with contextlib.redirect_stderr(err if quiet else sys.stderr):
        status = synth_main([str(spec), "-o", str(path)] + (["--quiet"] if quiet else []))
    if status != 0:
        reason = "unrealizable" if status == 3 else f"gaitkeeper synth failed (status {status})"
        raise AutomatonUnavailable(f"{spec}: {reason}; see 'gaitkeeper synth {spec}'")
    return read_automaton(path)
