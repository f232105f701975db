// The angle atan2(y, x) of a point in the first quadrant (y, x >= 0), in straight-line code that
// compilers vectorise: the blade-element strips evaluate one per strip, and a call to the C
// library's atan2 there would keep the strip loop scalar.
//
// Reduction: with a = min(y, x) <= b = max(y, x), the angle is atan(a / b) in [0, pi/4], or
// pi/2 minus it when y > x; above tan(pi/8), atan(a / b) = pi/4 + atan((a - b) / (a + b)), so
// one division gives t with |t| <= tan(pi/8) and atan(t) = t P(t^2). P is the degree-11
// Chebyshev interpolant of atan(sqrt z) / sqrt z on [0, tan^2(pi/8)] (tools/fit_quadrant_angle.py,
// 40-digit arithmetic); its own error is 1.3e-18. In double precision the angle is within 2 ulp
// of pi/2 of the C library's atan2, and within 4 eps relative (1 ulp and 2 eps measured;
// fmus/wing_aero/tests/test_quadrant_angle.py).
#pragma once

namespace wriggle {

inline double quadrant_angle(double y, double x) {
  constexpr double kPi4 = 0.78539816339744831, kPi2 = 1.5707963267948966;
  constexpr double kTanPi8 = 0.41421356237309503;
  constexpr double P[12] = {-0.017805397205419446, 0.03796525745386593,  -0.05035102456601552,
                            0.05846878297330872,   -0.06662951813629191, 0.07692045330902225,
                            -0.09090896809064027,  0.11111110744919658,  -0.14285714279250245,
                            0.19999999999940893,   -0.3333333333333312,  1.0};
  const bool steep = y > x;
  const double a = steep ? x : y, b = steep ? y : x;  // 0 <= a <= b
  const bool upper = a > kTanPi8 * b;
  const double num = upper ? a - b : a, den = upper ? a + b : b;
  const double t = num / (den > 0.0 ? den : 1.0);  // y = x = 0: angle 0
  const double z = t * t;
  // Estrin's scheme (a short dependency chain): p = sum a_k z^k, a_k = P[11 - k]
  const double z2 = z * z, z4 = z2 * z2;
  const double b0 = P[11] + P[10] * z, b1 = P[9] + P[8] * z, b2 = P[7] + P[6] * z;
  const double b3 = P[5] + P[4] * z, b4 = P[3] + P[2] * z, b5 = P[1] + P[0] * z;
  const double c0 = b0 + b1 * z2, c1 = b2 + b3 * z2, c2 = b4 + b5 * z2;
  const double p = c0 + (c1 + c2 * z4) * z4;
  const double angle = (upper ? kPi4 : 0.0) + t * p;
  return steep ? kPi2 - angle : angle;
}

}  // namespace wriggle
