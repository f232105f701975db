"""Prints the coefficients of fmus/wing_aero/quadrant_angle.hpp: the degree-11 Chebyshev
interpolant of atan(sqrt z) / sqrt z on [0, tan^2(pi/8)], highest power first, in 40-digit
arithmetic, and the interpolant's own error there.

    python3 tools/fit_quadrant_angle.py      (needs mpmath: pip install mpmath)
"""
import mpmath as mp

mp.mp.dps = 40
Z_MAX = (mp.sqrt(2) - 1) ** 2


def g(z):
    return mp.mpf(1) if z == 0 else mp.atan(mp.sqrt(z)) / mp.sqrt(z)


if __name__ == "__main__":
    poly, err = mp.chebyfit(g, [0, Z_MAX], 12, error=True)
    print(", ".join(repr(float(c)) for c in poly))
    print(f"interpolation error {float(err):.2g}")
