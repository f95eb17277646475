"""Fixtures of the physics tests: the Cassie model (skip with a message when none can be had)."""

from __future__ import annotations

import pytest

from sim.menagerie import cassie_model_path


@pytest.fixture(scope="session")
def cassie_xml():
    path = cassie_model_path(download=False)
    if path is None:
        pytest.skip("no Cassie model: set MENAGERIE_ROOT (e.g. ../shared/menagerie) or fetch it with mujoco-menagerie")
    return path
