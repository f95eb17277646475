"""The generated worlds of bench/bench_worlds.py (issue 14 item 2): the paper's layout scaled,
one belief per obstacle, each confined to its room; compile only (synthesis is the bench's)."""

from __future__ import annotations

import pytest

from bench.bench_worlds import world_spec
from compiler import compile_spec


@pytest.mark.parametrize("obstacles", [1, 2])
def test_the_11x5_world_is_the_paper_layout_with_one_belief_per_obstacle(tmp_path, obstacles):
    src = tmp_path / "w.ltl"
    src.write_text(world_spec(11, 5, obstacles))
    spec = compile_spec(str(src))
    grid = next(iter(spec.maps.values()))
    # the paper's world (specs/common/navigation.ltl) without the cabinet: wall column 4 with the
    # stair cell r2c4, the wall r0c8-r1c8 hiding the drop-off
    assert (grid.rows, grid.cols) == (5, 11) and len(grid.free_cells) == 55 - 4 - 2
    beliefs = {v.name: v.hi - v.lo + 1 for v in spec.structured.inputs if v.name in ("obstacle", "forklift")}
    assert set(beliefs) == ({"obstacle"} if obstacles == 1 else {"obstacle", "forklift"})
    # L_o of the obstacle: the lower room (6 columns x 5 rows - the 2 nook-wall cells = 28 cells),
    # plus one value per non-empty set of its 3 regions (7) = 35 at most; fewer sets occur
    assert 28 < beliefs["obstacle"] <= 35
    if obstacles == 2:  # the forklift's: the upper room and the stairs (4 x 5 + 1 = 21 cells) + 1 region set
        assert beliefs["forklift"] == 22


def test_world_text_is_deterministic_and_scales():
    assert world_spec(22, 10, 2) == world_spec(22, 10, 2)
    big = world_spec(44, 20, 1)
    assert 'cell stair = r10c16' in big and big.count('"') >= 3 * 20 * 2
    with pytest.raises(ValueError):
        world_spec(10, 5, 1)
