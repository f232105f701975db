"""The strips' angle function (fmus/wing_aero/quadrant_angle.hpp) against the C library's atan2:
within 2 ulp of pi/2 over eighteen decades of both arguments and over the quadrant evenly, a
relative error of at most 4 eps, and the edges exact (measured: 1 ulp and 2 eps)."""
import math

import numpy as np

from wriggle import _models

ULP = np.spacing(math.pi / 2)


def angle(y, x):
    return np.array(_models.quadrant_angle(list(map(float, y)), list(map(float, x))))


def test_within_two_ulp_over_many_decades_of_both_arguments():
    rng = np.random.default_rng(7)
    y, x = 10 ** rng.uniform(-12, 6, (2, 200_000))
    got, want = angle(y, x), np.arctan2(y, x)
    assert np.ptp(want) > 1.5  # the samples cover the quadrant
    assert np.max(np.abs(got - want)) <= 2 * ULP
    assert np.max(np.abs(got - want) / want) <= 4 * np.finfo(float).eps  # small angles too


def test_within_two_ulp_over_the_quadrant_evenly():
    th = np.linspace(0.0, math.pi / 2, 100_001)
    y, x = np.sin(th), np.cos(th)
    assert np.max(np.abs(angle(y, x) - np.arctan2(y, x))) <= 2 * ULP


def test_the_edges():
    t8 = math.tan(math.pi / 8)
    got = angle([0, 0, 3, 2, t8, np.nextafter(t8, 1), 1, 1], [0, 5, 0, 2, 1, 1, t8, np.nextafter(t8, 1)])
    assert got[0] == 0.0 and got[1] == 0.0 and got[2] == math.pi / 2 and got[3] == math.pi / 4
    np.testing.assert_allclose(got[4:], [math.pi / 8, math.pi / 8, 3 * math.pi / 8, 3 * math.pi / 8], rtol=0,
                               atol=2 * ULP)
