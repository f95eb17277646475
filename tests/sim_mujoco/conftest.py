"""Fixtures of the MuJoCo tests: the Cassie model (skip with a message when none can be had)
and the synthetic scenario of sim/plan.py."""

from __future__ import annotations

import pytest

from sim.menagerie import cassie_model_path
from sim.plan import synthetic_scenario


@pytest.fixture(scope="session")
def cassie_xml():
    path = cassie_model_path(download=False)
    if path is None:
        pytest.skip("no Cassie model: set MENAGERIE_ROOT (e.g. ../shared/menagerie) or fetch it with mujoco-menagerie")
    return path


@pytest.fixture(scope="session")
def scenario():
    return synthetic_scenario()


@pytest.fixture(scope="session")
def world(cassie_xml, scenario):
    from sim.world import build_world

    return build_world(scenario[0], cassie_xml)


@pytest.fixture(scope="session")
def animation(world, scenario):
    from sim.cassie import animate

    return animate(world, scenario[1])
