"""The package build's one extra step: compile our C++ synthesizer (``slugs/``) into the wheel.

``pip install .`` (and a wheel or an sdist built by ``python -m build``) runs setuptools'
``build_py``; this subclass also runs ``make -C slugs`` (g++ and BuDDy, ``libbdd-dev`` on
Debian) in a scratch copy of the sources and installs the binary as package data
``gaitkeeper/bin/slugs``, and copies the bundled specs and committed automata to
``gaitkeeper/share/`` (found there by ``gaitkeeper/resources.py`` when there is no checkout).
An editable install (``make setup``) skips the step: ``make build`` builds ``slugs/build/slugs``
in place.  Everything else is in pyproject.toml.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from setuptools import Distribution, setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
#: Bundled files copied into the wheel (relative to the source tree).
SHARED = ("specs", "automata")


class BuildWithSynthesizer(build_py):
    """``build_py`` plus the synthesizer and the bundled specs (module docstring)."""

    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):
            return
        package = Path(self.build_lib) / "gaitkeeper"
        self._build_synthesizer(package / "bin")
        for name in SHARED:
            target = package / "share" / name
            if target.exists():
                shutil.rmtree(target)
            shutil.copytree(HERE / name, target, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))

    def _build_synthesizer(self, bin_dir: Path) -> None:
        make = shutil.which("make")
        if make is None:
            raise SystemExit("gaitkeeper build: 'make' is needed to compile the synthesizer "
                             "(apt-get install g++ make libbdd-dev)")
        with tempfile.TemporaryDirectory(prefix="gaitkeeper-slugs-") as tmp:
            src = Path(tmp) / "slugs"
            shutil.copytree(HERE / "slugs", src, ignore=shutil.ignore_patterns("build"))
            jobs = str(max(1, min(2, os.cpu_count() or 1)))
            proc = subprocess.run([make, "-C", str(src), "-j", jobs], capture_output=True, text=True)
            if proc.returncode != 0:
                sys.stderr.write(proc.stdout + proc.stderr)
                raise SystemExit("gaitkeeper build: compiling the synthesizer failed (output above); "
                                 "it needs g++ and BuDDy: apt-get install g++ make libbdd-dev")
            bin_dir.mkdir(parents=True, exist_ok=True)
            target = bin_dir / "slugs"
            shutil.copy2(src / "build" / "slugs", target)
            target.chmod(0o755)


class BinaryDistribution(Distribution):
    """The wheel carries a native binary: tag it for the platform, not ``any``."""

    def has_ext_modules(self):
        return True


setup(cmdclass={"build_py": BuildWithSynthesizer}, distclass=BinaryDistribution)
