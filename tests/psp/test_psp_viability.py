"""Fig. 5 and Theorem 3.1: the paper's finding, asserted on the sampled viability maps."""

from __future__ import annotations

import math

import numpy as np

from psp.constants import DY1_MAX, DY2_MAX
from psp.keyframe import Foot
from psp.viability import fig5_maps, viability_map


def test_shorter_step_allows_the_wider_viable_range():
    short, long_ = fig5_maps()["a"]
    assert short.count > long_.count > 0
    (lo_s, hi_s), (lo_l, hi_l) = short.v_range(), long_.v_range()
    assert lo_s <= lo_l and hi_s >= hi_l
    # the advantage is where steering happens (Def. 3.2: small v_apex, <= 0.3 m/s)
    slow = short.v_apex <= 0.3 + 1e-9
    assert short.viable[slow].sum() > long_.viable[slow].sum()
    assert short.dy2_range(0.4) is not None  # the red dotted line of Fig. 5


def test_smaller_turn_allows_the_wider_viable_range():
    small, large = fig5_maps()["b"]
    assert small.count > large.count
    assert (small.v_range()[1] - small.v_range()[0]) > (large.v_range()[1] - large.v_range()[0])
    # a 90-degree turn in two steps (45 degrees each) has no viable transition at all
    assert viability_map(0.3, -math.radians(45)).count == 0


def test_viable_samples_satisfy_theorem_3_1_ranges_and_signs():
    for vm in fig5_maps()["a"]:
        m = vm.viable
        assert np.all(np.abs(vm.dy1_n[m]) <= DY1_MAX) and np.all(np.abs(vm.dy2_n[m]) <= DY2_MAX)
        # right stance now: the next (left) stance has negative indicators, both alike
        assert np.all(vm.dy1_n[m] < 0) and np.all(vm.dy2_n[m] < 0)


def test_def_3_2_step_length_rule_emerges():
    """Steering towards the stance foot wants a small step, away from it a large one."""
    r = math.radians(22.5)
    toward = {d: viability_map(d, -r, Foot.RIGHT).count for d in (0.2, 0.3, 0.5)}
    away = {d: viability_map(d, +r, Foot.RIGHT).count for d in (0.2, 0.3, 0.5)}
    assert toward[0.3] > toward[0.5] and toward[0.2] > toward[0.5]
    assert away[0.5] > away[0.3] and away[0.5] > away[0.2]
    # and the mirror image on the left foot
    assert viability_map(0.3, +r, Foot.LEFT).count == toward[0.3]
