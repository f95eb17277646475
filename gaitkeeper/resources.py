"""Where gaitkeeper finds its own files and a spec's companions (docs/sim.md, "Paths").

Rules, like any command-line tool:

- a path given on the command line is relative to the working directory (nothing here
  touches those);
- a spec's *project* is the nearest directory, from the spec's own directory upwards, that
  holds an ``automata/`` folder of ``.gka`` files, a ``pyproject.toml`` or a ``.git``; a spec lying alone is its
  own project (its directory).  The project's ``automata/`` holds its committed automata and
  its ``build/`` the synthesis cache;
- the bundled files (``specs/action.ltl``, ``specs/generated/keyframe_policy.ltl``, the
  committed ``automata/``) come from the source checkout when gaitkeeper runs from one, and
  otherwise from the package data a wheel installs under ``gaitkeeper/share/``;
- our synthesizer is ``slugs/build/slugs`` of a checkout, or ``gaitkeeper/bin/slugs`` that
  the package build compiled (``setup.py``), or ``$GAITKEEPER_SYNTHESIZER``.

Like ``errors`` and ``fileio`` this module imports nothing of ours.
"""

from __future__ import annotations

import os
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
#: The source checkout this package runs from, or None for an installed wheel.
CHECKOUT = PACKAGE.parent if (PACKAGE.parent / "slugs" / "src").is_dir() \
    and (PACKAGE.parent / "specs").is_dir() else None
#: Package data of a wheel (written by setup.py's build step).
SHARE = PACKAGE / "share"


def data_root() -> Path:
    """The folder holding the bundled ``specs/`` and ``automata/``: the checkout, else the
    installed package data."""
    return CHECKOUT if CHECKOUT is not None else SHARE


def bundled(relative: str) -> Path:
    """A bundled file, e.g. ``bundled("specs/action.ltl")`` (it may not exist)."""
    return data_root() / relative


def synthesizer() -> Path:
    """Our synthesizer binary (it may not exist: see :func:`synthesizer_fix`)."""
    env = os.environ.get("GAITKEEPER_SYNTHESIZER")
    if env:
        return Path(env).absolute()
    if CHECKOUT is not None:
        return CHECKOUT / "slugs" / "build" / "slugs"
    return PACKAGE / "bin" / "slugs"


def synthesizer_fix() -> str:
    """The command that builds our synthesizer where :func:`synthesizer` looks for it."""
    if os.environ.get("GAITKEEPER_SYNTHESIZER"):
        return "point GAITKEEPER_SYNTHESIZER at a built slugs binary"
    if CHECKOUT is not None:
        return f"make -C {CHECKOUT} build"
    return ("reinstall gaitkeeper so that its build compiles the synthesizer "
            "(apt-get install g++ make libbdd-dev; pip install --force-reinstall --no-binary gaitkeeper gaitkeeper)")


def _is_project(d: Path) -> bool:
    automata = d / "automata"
    return (d / "pyproject.toml").is_file() or (d / ".git").exists() \
        or (automata.is_dir() and any(automata.glob("*.gka")))


def project_of(spec: str | os.PathLike) -> Path:
    """The project of ``spec`` (module docstring: the nearest folder from the spec's own
    upwards with an ``automata/`` of ``.gka`` files, a ``pyproject.toml`` or a ``.git``; else
    the spec's folder): an absolute directory."""
    here = Path(spec).absolute().parent
    for d in (here, *here.parents):
        if _is_project(d):
            return d
    return here


def automaton_of(spec: str | os.PathLike, extension: str = ".gka") -> Path:
    """Where the committed automaton of ``spec`` lives: ``<project>/automata/<stem>.gka``."""
    return project_of(spec) / "automata" / f"{Path(spec).stem}{extension}"


def build_dir_of(spec: str | os.PathLike) -> Path:
    """The synthesis cache of ``spec``'s project: ``<project>/build``."""
    return project_of(spec) / "build"


def writable(directory: Path) -> bool:
    """Can files be created in ``directory`` (or in the nearest existing parent)?"""
    d = Path(directory)
    while not d.exists() and d != d.parent:
        d = d.parent
    return os.access(d, os.W_OK)


def companion(spec: str | os.PathLike, relative: str) -> Path | None:
    """A companion file of ``spec``, e.g. ``companion(spec, "specs/action.ltl")``: in the
    spec's project (``<project>/specs/action.ltl``, or ``action.ltl`` beside the spec), else
    the bundled one; None when none exists."""
    project = project_of(spec)
    name = Path(relative).name
    for candidate in (project / relative, Path(spec).absolute().parent / name, bundled(relative)):
        if candidate.is_file():
            return candidate
    return None
