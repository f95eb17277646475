"""Fixtures of the MuJoCo tests: the synthetic scenario of sim/plan.py, its world and animation
(the Cassie model, ``cassie_xml``, comes from tests/conftest.py)."""

from __future__ import annotations

import pytest

from sim.plan import synthetic_scenario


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
