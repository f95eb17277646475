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
