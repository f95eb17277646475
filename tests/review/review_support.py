"""Shared pieces of the review tests: a tiny navigation spec, its variants, and synthesis of
them into a temporary folder with the real pipeline (``gaitkeeper synth``)."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

from synthesis.synth import synth_main

#: 2 x 5 floor, one wall cell; the robot (a system variable) visits ``far`` and ``home``
#: forever and may not enter r1c2 while the door is shut.
CORRIDOR = """\
# a robot on a 2 x 5 floor that must visit two cells forever
spec corridor

map hall {
    cell_size = 1.0
    layout = "A..#B"
             "....."
    cell home = "A"
    cell far  = "B"
}

env door : bool
assume always eventually !door
sys robot : cell in free
guarantee initially robot = home
guarantee always robot' = robot | adjacent(robot, robot')
guarantee always door -> robot' != r1c2
guarantee always eventually robot = far
guarantee always eventually robot = home
"""

#: the 1-based line of the first goal in CORRIDOR
GOAL_LINE = CORRIDOR.splitlines().index("guarantee always eventually robot = far") + 1


def moved_goal(text: str = CORRIDOR) -> str:
    """CORRIDOR with its first goal moved from ``far`` (r0c4) to r1c4, one cell south."""
    return text.replace("guarantee always eventually robot = far", "guarantee always eventually robot = r1c4")


def synth(spec: Path, out: Path, build: Path) -> str:
    """Synthesize ``spec`` to ``out`` with the real pipeline; returns what it printed."""
    sink = io.StringIO()
    with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
        status = synth_main([str(spec), "-o", str(out), "--build-dir", str(build), "--quiet"])
    assert status == 0, sink.getvalue()
    return sink.getvalue()
