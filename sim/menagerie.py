"""Locating the Cassie model of MuJoCo Menagerie, online or offline.

``mujoco-menagerie`` downloads models on first use; machines with no internet use an
offline root named by ``MENAGERIE_ROOT`` that holds ``agility_cassie/``.
"""

from __future__ import annotations

import os
from pathlib import Path

CASSIE_DIR = "agility_cassie"


def cassie_scene_path(environ: dict[str, str] | None = None) -> Path | None:
    """Return the path of Cassie's ``scene.xml`` under ``MENAGERIE_ROOT`` (read from
    ``environ``, default ``os.environ``), or None when the variable is unset or the
    folder holds no Cassie model."""
    env = os.environ if environ is None else environ
    root = env.get("MENAGERIE_ROOT")
    if not root:
        return None
    for name in ("scene.xml", "cassie.xml"):
        candidate = Path(root) / CASSIE_DIR / name
        if candidate.is_file():
            return candidate
    return None


def cassie_model_path(environ: dict[str, str] | None = None, *, download: bool = True) -> Path | None:
    """Return the path of Cassie's robot-only model ``cassie.xml`` (no floor, so the world can
    bring its own terrain), or None when no model can be had.

    Looks, in order: under ``MENAGERIE_ROOT`` (read from ``environ``, default ``os.environ``);
    then through the ``mujoco_menagerie`` package (its cache, and, when ``download`` is true, a
    download on first use — that needs the internet and fails in a few seconds without it)."""
    env = os.environ if environ is None else environ
    root = env.get("MENAGERIE_ROOT")
    if root:
        candidate = Path(root) / CASSIE_DIR / "cassie.xml"
        return candidate if candidate.is_file() else None
    try:
        import mujoco_menagerie
        from mujoco_menagerie import Cache

        robot = mujoco_menagerie.get(CASSIE_DIR)
        cache = Cache()
        if not (download or cache.is_cached(robot)):
            return None
        path = robot.xml("cassie", cache)
    except Exception:  # no package, no registry entry, no network: no model
        return None
    return Path(path) if Path(path).is_file() else None
