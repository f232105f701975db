// Fixed-step integrators shared by the models (plain C++, no FMI).
#pragma once

#include <cmath>
#include <cstddef>

namespace wriggle {

// Whether n doubles are all finite (a restored state's internal members, on_restore()).
inline bool all_finite(const double* x, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) return false;
  return true;
}

// Relative tolerance on step sizes and times: two that differ by less are the same step or
// the same instant. Far above the rounding of a communication grid (1e-16 per operation,
// ~1e-12 after 1e4 accumulated additions), far below any step a user would choose on purpose.
inline constexpr double kStepTolerance = 1e-9;

// One classical Runge-Kutta step of x' = f(t, x) for N states, in place:
//   rhs(t, const double* x, double* dxdt)
template <int N, class Rhs>
void rk4_step(double* x, double t, double h, Rhs&& rhs) {
  double k1[N], k2[N], k3[N], k4[N], tmp[N];
  rhs(t, x, k1);
  for (int i = 0; i < N; ++i) tmp[i] = x[i] + 0.5 * h * k1[i];
  rhs(t + 0.5 * h, tmp, k2);
  for (int i = 0; i < N; ++i) tmp[i] = x[i] + 0.5 * h * k2[i];
  rhs(t + 0.5 * h, tmp, k3);
  for (int i = 0; i < N; ++i) tmp[i] = x[i] + h * k3[i];
  rhs(t + h, tmp, k4);
  for (int i = 0; i < N; ++i) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

}  // namespace wriggle
