"""Getting the strategy automaton of a spec for the simulator (docs/sim.md, "Paths").

The committed automaton (``<project>/automata/<stem>.gka`` of the spec's project, written by
``gaitkeeper synth``; :mod:`gaitkeeper.resources`) is used when its header's hash equals the
hash of the spec compiled now.  Otherwise the automaton cached in the build folder
(``<project>/build/automata/<stem>.gka``, or under ``--build-dir``) is used when it is current,
and else the spec is synthesized again into that cache (``synthesis.synth``), so the simulator
never runs a stale strategy and never writes into the working directory or over a committed
automaton.  A project that cannot be written to (package data of an installed wheel) caches
under ``$XDG_CACHE_HOME/gaitkeeper``.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
from pathlib import Path

from synthesis import EXTENSION, Automaton, read_automaton
from gaitkeeper import resources
from gaitkeeper.errors import SimulationError


class AutomatonUnavailable(SimulationError):
    """The spec could not be synthesized (error or unrealizable); the message says why."""


def automaton_path(spec: str | Path) -> Path:
    """The committed automaton of ``spec``: ``<project>/automata/<stem>.gka``."""
    return resources.automaton_of(spec, EXTENSION)


def cache_dir(spec: str | Path, build_dir: str | Path | None = None) -> Path:
    """The build folder the simulator synthesizes ``spec`` into: ``build_dir`` when given,
    else the project's ``build/``, else (not writable) the user's cache."""
    if build_dir is not None:
        return Path(build_dir)
    build = resources.build_dir_of(spec)
    if resources.writable(build):
        return build
    root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "gaitkeeper"
    return root / resources.project_of(spec).name


def current_hash(spec: str | Path) -> str:
    """sha256 of the spec's .slugsin as compiled now (the automaton header's ``slugsin-sha256``).
    A ``.slugsin`` spec is loaded (and so checked) as ``gaitkeeper synth`` loads it; any other
    spec is compiled (``compiler.compile_spec``, remembered per process) and its lowered text
    hashed, without parsing that text again: the simulator only reads the automaton."""
    from synthesis.loading import SLUGSIN_SUFFIXES, load_spec

    if Path(spec).suffix in SLUGSIN_SUFFIXES:
        return load_spec(Path(spec)).sha256
    from compiler.api import compile_spec
    from compiler.symbols import sha256_text

    return sha256_text(compile_spec(str(Path(spec))).slugsin_text)


def _current(path: Path, sha: str) -> Automaton | None:
    if path.is_file():
        automaton = read_automaton(path)
        if automaton.slugsin_sha256 == sha:
            return automaton
    return None


def locate_automaton(spec: str | Path, quiet: bool = False,
                     build_dir: str | Path | None = None) -> tuple[Path, Automaton]:
    """The path and the up-to-date automaton of ``spec`` (module docstring), synthesizing it
    into the build folder when neither the committed nor the cached one is current."""
    sha = current_hash(spec)
    committed = automaton_path(spec)
    found = _current(committed, sha)
    if found is not None:
        return committed, found
    build = cache_dir(spec, build_dir)
    cached = build / "automata" / f"{Path(spec).stem}{EXTENSION}"
    found = _current(cached, sha)
    if found is not None:
        return cached, found
    from synthesis.synth import synth_main

    err = io.StringIO()
    with contextlib.redirect_stderr(err if quiet else sys.stderr):
        status = synth_main([str(spec), "-o", str(cached), "--build-dir", str(build)]
                            + (["--quiet"] if quiet else []))
    if status != 0:
        reason = "unrealizable" if status == 3 else f"gaitkeeper synth failed (status {status})"
        raise AutomatonUnavailable(f"{spec}: {reason}; see 'gaitkeeper synth {spec}'")
    return cached, read_automaton(cached)


def ensure_automaton(spec: str | Path, quiet: bool = False, build_dir: str | Path | None = None) -> Automaton:
    """The up-to-date automaton of ``spec`` (see :func:`locate_automaton`)."""
    return locate_automaton(spec, quiet, build_dir)[1]
