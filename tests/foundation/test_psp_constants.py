"""The asymptote slope omega = sqrt(g/h) of Eq. (1)."""

import math

import pytest

from psp.constants import GRAVITY, asymptote_slope


def test_asymptote_slope_matches_hand_value():
    # h_apex = 0.981 m gives omega^2 = 9.81 / 0.981 = 10 exactly.
    assert asymptote_slope(0.981) == pytest.approx(math.sqrt(10.0), rel=1e-12)
    assert asymptote_slope(1.0) ** 2 == pytest.approx(GRAVITY)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan")])
def test_asymptote_slope_rejects_non_positive_height(bad):
    with pytest.raises(ValueError):
        asymptote_slope(bad)
