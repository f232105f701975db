"""Small signal helpers shared by the experiments: whole-cycle windows and harmonics."""
from __future__ import annotations

import math

import numpy as np


def whole_cycles(F, duration, step):
    """(cycles, steps): the fewest whole cycles of frequency F, at least ``duration`` long,
    that span an integer number of steps, so averages and differences over the window are
    taken between instants of equal phase."""
    n0 = max(1, math.ceil(duration * F - 1e-9))
    for n in range(n0, n0 + 10000):
        steps = n / (F * step)
        if abs(steps - round(steps)) < 1e-6:
            return n, int(round(steps))
    return n0, int(round(n0 / (F * step)))


def harmonic(t, x, F, k=1):
    """Complex amplitude of the k-th harmonic of x(t) over whole cycles of frequency F:
    x ~ Re(A exp(i 2 pi k F t)), |A| the amplitude, angle(A) the phase (rad)."""
    t = np.asarray(t)
    x = np.asarray(x)
    return 2.0 * np.mean(x * np.exp(-2j * math.pi * k * F * t))
