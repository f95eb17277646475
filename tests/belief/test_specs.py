"""The bundled specs (docs/belief.md): they compile, their belief variables stay small, and (when
slugs/build/slugs is built) pickup.ltl is realizable, pickup_nobelief.ltl is not, and pickup's
win is not vacuous (with an impossible goal added it becomes unrealizable, so the robot cannot
win by making assumption (c) fail).  action.ltl's synthesis (~20 s) is measured by
``make bench`` (bench/bench_specs.py) instead.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from compiler.api import compile_spec
from compiler.lowering import lower
from compiler.structured import Clause

REPO = Path(__file__).resolve().parents[2]
SLUGS = REPO / "slugs" / "build" / "slugs"


@pytest.fixture(scope="module")
def pickup():
    return compile_spec(str(REPO / "specs" / "pickup.ltl"))


@pytest.fixture(scope="module")
def nobelief():
    return compile_spec(str(REPO / "specs" / "pickup_nobelief.ltl"))


def verdict(slugsin_text: str, tmp_path: Path, name: str) -> str:
    if not SLUGS.exists():
        pytest.skip("slugs/build/slugs is not built")
    path = tmp_path / f"{name}.slugsin"
    path.write_text(slugsin_text)
    proc = subprocess.run([str(SLUGS), str(path)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return "unrealizable" if "unrealizable" in proc.stderr else "realizable"


def belief_var(spec):
    return next(v for v in spec.structured.inputs if v.name == "obstacle")


def test_map_is_the_documented_world(pickup):
    grid = pickup.maps["floor"]
    assert (grid.rows, grid.cols, grid.cell_size) == (5, 11, 2.7)
    assert grid.stairs == {(2, 4)}
    # the upper floor is one flight up: two 0.1 m risers, 0.2 m (docs/sim.md, "Stairs and floors")
    assert {grid.height(c) for c in grid.free_cells if c[1] < 4} == {0.2}
    assert {grid.height(c) for c in grid.free_cells if c[1] > 4} == {0.0}
    assert grid.names["pickup"] == (1, 1) and grid.names["dropoff"] == (1, 9)
    # the drop-off nook is hidden from the foot of the stairs by the wall r0c8-r1c8
    assert not grid.visible((2, 5), (0, 9), 4)


def test_belief_variables_stay_small(pickup, nobelief):
    tracked, untracked = belief_var(pickup), belief_var(nobelief)
    free = len(pickup.maps["floor"].free_cells)
    # concrete cells plus a handful of region sets, far below |L_o| + 2^4 - 1
    assert tracked.hi + 1 < free + 15
    names = set(untracked.value_names.values())
    assert untracked.hi + 1 == free + 1 and "hidden" in names


def test_pickup_is_realizable_and_nobelief_is_not(pickup, nobelief, tmp_path):
    assert verdict(pickup.slugsin_text, tmp_path, "pickup") == "realizable"
    assert verdict(nobelief.slugsin_text, tmp_path, "nobelief") == "unrealizable"


def test_pickup_win_is_not_vacuous(pickup, tmp_path):
    spec = pickup.structured
    pick = next(k for k, v in next(x for x in spec.inputs if x.name == "robot").value_names.items() if v == "pickup")
    drop = next(k for k, v in next(x for x in spec.inputs if x.name == "robot").value_names.items() if v == "dropoff")
    spec.sys_liveness.append(Clause(f"robot = {pick} & robot = {drop}"))
    try:
        text, _ = lower(spec)
    finally:
        spec.sys_liveness.pop()
    assert verdict(text, tmp_path, "vacuity") == "unrealizable"


def test_action_spec_compiles_with_the_c7_vocabulary():
    spec = compile_spec(str(REPO / "specs" / "action.ltl")).structured
    outs = {v.name: v for v in spec.outputs}
    assert (outs["heading"].lo, outs["heading"].hi) == (0, 15)
    assert list(outs["stance"].value_names.values()) == ["left", "right"]
    assert list(outs["heading_change"].value_names.values()) == ["left", "none", "right"]
    assert list(outs["step_length"].value_names.values()) == ["small", "medium", "large"]
    assert list(outs["step_height"].value_names.values()) == ["down2", "down1", "flat", "up1", "up2"]
    assert outs["stop"].kind == "bool"
