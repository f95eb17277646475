"""``gaitkeeper doctor``: is this installation healthy?  Each check prints ``ok``, ``MISSING``
or ``skip`` with what it found, and for what is missing the command that fixes it.

Checks: the Python packages; our synthesizer (it must decide a two-variable game); BuDDy (the
synthesizer's shared library resolves); the bundled specs and automata; a headless MuJoCo GL
backend (egl or osmesa renders a tiny scene in a fresh process); the Cassie model (offline
``MENAGERIE_ROOT`` or the ``mujoco-menagerie`` cache); ffmpeg for the video; and a real SLUGS when
one is configured (``--slugs PATH`` or ``$SLUGS``).  Exit 0 when everything required is there,
1 otherwise.
"""

from __future__ import annotations

import argparse
import importlib
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from gaitkeeper import resources

#: A game every GR(1) synthesizer must call realizable: the output copies the next input.
TINY_GAME = "[INPUT]\na\n[OUTPUT]\nc\n[SYS_TRANS]\n! ^ c' a'\n"
PACKAGES = ("lark", "numpy", "scipy", "networkx", "matplotlib", "mujoco", "imageio_ffmpeg", "tqdm", "PIL")
DEB_FIX = "apt-get install g++ make libbdd-dev libegl1 libegl-mesa0 libgl1-mesa-dri libosmesa6"


def _decides(binary: Path) -> tuple[bool, str]:
    """Run ``binary`` on TINY_GAME; (True, timing) when it answers realizable."""
    with tempfile.TemporaryDirectory(prefix="gaitkeeper-doctor-") as tmp:
        game = Path(tmp) / "tiny.slugsin"
        game.write_text(TINY_GAME)
        start = time.perf_counter()
        try:
            proc = subprocess.run([str(binary), str(game)], capture_output=True, text=True, timeout=60)
        except (OSError, subprocess.TimeoutExpired) as exc:
            return False, f"cannot run it: {exc}"
        seconds = time.perf_counter() - start
    text = proc.stdout + proc.stderr
    if "Specification is realizable" in text:
        return True, f"decides a two-variable game in {seconds:.2f} s"
    return False, f"wrong answer on a two-variable game (exit {proc.returncode}): {text.strip()[:200]}"


def _linked_buddy(binary: Path) -> tuple[bool | None, str]:
    ldd = shutil.which("ldd")
    if ldd is None:
        return None, "ldd not available to inspect the binary"
    proc = subprocess.run([ldd, str(binary)], capture_output=True, text=True)
    lines = [ln.strip() for ln in proc.stdout.splitlines() if "libbdd" in ln]
    if not lines:
        return None, "the synthesizer links BuDDy statically or not at all"
    if any("not found" in ln for ln in lines):
        return False, lines[0]
    return True, lines[0]


def checks(slugs: str | None) -> list[tuple[str, str, str, str]]:
    """(status, what, detail, fix) for every check; status in ok / MISSING / skip."""
    out = []
    missing = []
    for name in PACKAGES:
        try:
            importlib.import_module(name)
        except ImportError:
            missing.append(name)
    out.append(("MISSING" if missing else "ok", "Python packages",
                f"cannot import {', '.join(missing)}" if missing else ", ".join(PACKAGES),
                "pip install gaitkeeper (its dependencies)" if missing else ""))
    binary = resources.synthesizer()
    if binary.is_file() and os.access(binary, os.X_OK):
        ok, detail = _decides(binary)
        out.append(("ok" if ok else "MISSING", "synthesizer", f"{binary}: {detail}",
                    "" if ok else resources.synthesizer_fix()))
        linked, detail = _linked_buddy(binary)
        out.append(({True: "ok", False: "MISSING", None: "skip"}[linked], "BuDDy", detail,
                    "apt-get install libbdd0c2 (or libbdd-dev)" if linked is False else ""))
    else:
        out.append(("MISSING", "synthesizer", f"{binary} is not an executable file", resources.synthesizer_fix()))
        header = any(Path(d, "bdd.h").is_file() for d in ("/usr/include", "/usr/local/include"))
        out.append(("ok" if header else "MISSING", "BuDDy", "bdd.h found (to build the synthesizer)" if header
                    else "no bdd.h: the synthesizer cannot be built", "" if header else "apt-get install libbdd-dev"))
    bundled = [resources.bundled(p) for p in ("specs/pickup.ltl", "specs/action.ltl",
                                              "specs/generated/keyframe_policy.ltl", "automata/action.gka")]
    absent = [str(p) for p in bundled if not p.is_file()]
    out.append(("MISSING" if absent else "ok", "bundled specs and automata",
                "absent: " + ", ".join(absent) if absent else str(resources.data_root()),
                "reinstall gaitkeeper" if absent else ""))
    from sim.render import choose_gl_backend

    backend = choose_gl_backend()
    out.append(("ok" if backend else "MISSING", "MuJoCo GL backend",
                f"MUJOCO_GL={backend} renders headless" if backend else "neither egl nor osmesa can render",
                "" if backend else f"{DEB_FIX}; then MUJOCO_GL=egl (or osmesa)"))
    from sim.menagerie import cassie_model_path

    cassie = cassie_model_path(download=False)
    out.append(("ok" if cassie else "MISSING", "Cassie model", str(cassie) if cassie else
                "no agility_cassie under MENAGERIE_ROOT and none cached by mujoco-menagerie",
                "" if cassie else "export MENAGERIE_ROOT=/path/to/mujoco_menagerie (offline), or run "
                                  "'gaitkeeper sim' once with internet (mujoco-menagerie downloads it)"))
    try:
        import imageio_ffmpeg

        ffmpeg = imageio_ffmpeg.get_ffmpeg_exe()
        out.append(("ok", "ffmpeg (video)", ffmpeg, ""))
    except Exception as exc:  # noqa: BLE001 - any failure means no video
        out.append(("MISSING", "ffmpeg (video)", str(exc), "pip install imageio-ffmpeg"))
    real = slugs or os.environ.get("SLUGS")
    if real:
        path = Path(shutil.which(real) or real)
        if path.is_file() and os.access(path, os.X_OK):
            ok, detail = _decides(path)
            out.append(("ok" if ok else "MISSING", "real SLUGS", f"{path}: {detail}",
                        "" if ok else "check the SLUGS build (SLUGS=/path/to/slugs)"))
        else:
            out.append(("MISSING", "real SLUGS", f"{path} is not an executable file", "fix SLUGS=/path/to/slugs"))
    else:
        out.append(("skip", "real SLUGS", "not configured (--slugs PATH or $SLUGS)", ""))
    return out


def doctor_main(argv: list[str], prog: str = "gaitkeeper doctor") -> int:
    """``gaitkeeper doctor [--slugs PATH]``: print the checks; exit 0 healthy, 1 otherwise."""
    p = argparse.ArgumentParser(prog=prog, description="Check this gaitkeeper installation.")
    p.add_argument("--slugs", metavar="PATH", help="also check this real SLUGS binary")
    try:
        args = p.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    results = checks(args.slugs)
    width = max(len(what) for _, what, _, _ in results)
    for status, what, detail, fix in results:
        print(f"{status:<7} {what.ljust(width)}  {detail}")
        if fix:
            print(f"{'':<7} {'':<{width}}  fix: {fix}")
    bad = [what for status, what, _, _ in results if status == "MISSING"]
    print(f"{prog}: " + ("healthy" if not bad else f"{len(bad)} problem(s): {', '.join(bad)}"))
    return 1 if bad else 0
