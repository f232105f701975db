// The solvers of a Model Exchange component's driver (model_exchange.hpp): forward Euler on a
// fixed grid, Dormand-Prince 5(4) and Rosenbrock ROS2, the accepted step's event search and the
// bisection that locates a state event. Included by model_exchange.hpp, after the class.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace wriggle {
namespace cosim {

// ---- forward Euler on the fixed grid origin + k step
inline int ModelExchange::euler(double target, bool& state_event, bool& step_event) {
  const double hs = s_.step;
  while (before(time_, target)) {
    double next = origin_ + static_cast<double>(euler_n_ + 1) * hs;
    bool partial = false;
    if (next > target && !(next - target <= 1e-9 * hs)) next = target, partial = true;  // (an event or the step's end off the grid)
    if (int st = derivatives(dx_)) return st;
    const double dt = partial ? next - time_ : hs;
    for (std::size_t i = 0; i < nx_; ++i) x_[i] += dt * dx_[i];
    if (partial) origin_ = next, euler_n_ = 0;
    else ++euler_n_;
    time_ = partial ? next : origin_ + static_cast<double>(euler_n_) * hs;
    if (time_ > target) time_ = target;
    if (int st = finite_or_fail(x_, "state")) return st;
    if (int st = at(time_, x_)) return st;
    ++counts_.steps;
    if (int st = completed(step_event)) return st;
    if (ended_) return 0;
    if (nz_ > 0) {
      if (int st = indicators(zr_)) return st;
      state_event = crossed(z_, zr_);
      z_ = zr_;
    }
    if (state_event || step_event) return 0;
    if (next_defined_ && time_ >= next_time_) return 0;
  }
  return 0;
}

// ---- Dormand-Prince 5(4)
inline int ModelExchange::finite_or_fail(const std::vector<double>& v, const char* what) {
  for (double a : v)
    if (!std::isfinite(a)) return fail(std::string("a ") + what + " is not finite at t = " + num(time_) + " s");
  return 0;
}

inline double ModelExchange::weight(std::size_t i, double a, double b) const {
  return s_.atol * nominal_[i] + s_.rtol * std::max(std::fabs(a), std::fabs(b));
}

// the cubic Hermite interpolant of the step [t0, t0 + h] at theta, into y_
inline void ModelExchange::hermite(double theta, double h, const std::vector<double>& y1, const std::vector<double>& f1) {
  const double t2 = theta * theta, t3 = t2 * theta;
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + theta, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  for (std::size_t i = 0; i < nx_; ++i)
    y_[i] = h00 * x_[i] + h10 * h * dx_[i] + h01 * y1[i] + h11 * h * f1[i];
}

// An adaptive solver's next step toward target: h_, cut to the largest step and to land on
// the target (`last`); an error where the step collapses or the steps run past the limit.
inline int ModelExchange::next_step(double target, double& h, double& t1, bool& last, long& tries) {
  h = std::min(h_, target - time_);
  if (s_.step > 0) h = std::min(h, s_.step);
  last = h >= target - time_ || target - time_ - h <= 1e-12 * std::max(1.0, std::fabs(target));
  if (last) h = target - time_;
  t1 = last ? target : time_ + h;
  if (h < 1e-14 * std::max(1.0, std::fabs(time_)))
    return fail("the step size fell to " + num(h) + " s at t = " + num(time_) + " s (" + s_.solver +
                (stiff_ ? ")" : ": the model is stiff or not smooth there)"));
  if (++tries > kMaxStepsPerCall)
    return fail("more than " + std::to_string(kMaxStepsPerCall) + " solver steps between t = " + num(time_) +
                " s and " + num(target) + " s (" + s_.solver + ", rtol " + num(s_.rtol) + "): the model is stiff"
                " there, or the tolerance too tight");
  return 0;
}

// the derivative at (time_, x_), if the last one no longer holds
inline int ModelExchange::start_derivative() {
  if (derivative_valid_) return 0;
  if (int st = at(time_, x_)) return st;
  if (int st = derivatives(dx_)) return st;
  if (int st = finite_or_fail(dx_, "derivative")) return st;
  derivative_valid_ = true;
  return 0;
}

// the first step: 1 % of the states' scale over their rate's (Hairer, Norsett and Wanner II.4)
inline void ModelExchange::initial_step() {
  if (h_ > 0.0) return;
  double d0 = 0, d1 = 0;
  for (std::size_t i = 0; i < nx_; ++i) {
    const double w = weight(i, x_[i], x_[i]);
    d0 += (x_[i] / w) * (x_[i] / w), d1 += (dx_[i] / w) * (dx_[i] / w);
  }
  d0 = std::sqrt(d0 / std::max<std::size_t>(nx_, 1)), d1 = std::sqrt(d1 / std::max<std::size_t>(nx_, 1));
  h_ = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
}

inline int ModelExchange::dopri5(double target, bool& state_event, bool& step_event) {
  static constexpr double c[7] = {0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1, 1};
  static constexpr double a[7][6] = {
      {},
      {1.0 / 5},
      {3.0 / 40, 9.0 / 40},
      {44.0 / 45, -56.0 / 15, 32.0 / 9},
      {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
      {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
      {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
  static constexpr double e[7] = {71.0 / 57600, 0, -71.0 / 16695, 71.0 / 1920, -17253.0 / 339200, 22.0 / 525,
                                  -1.0 / 40};
  if (int st = start_derivative()) return st;
  initial_step();
  bool rejected_last = false;
  long tries = 0;
  while (before(time_, target)) {
    double h = 0, t1 = 0;
    bool last = false;
    if (int st = next_step(target, h, t1, last, tries)) return st;
    k_[0] = dx_;
    for (int s = 1; s < 7; ++s) {
      for (std::size_t i = 0; i < nx_; ++i) {
        double acc = 0;
        for (int j = 0; j < s; ++j) acc += a[s][j] * k_[j][i];
        y_[i] = x_[i] + h * acc;
      }
      if (s == 6) yr_ = y_;  // (the fifth-order solution: the last stage is evaluated there)
      if (int st = at(c[s] == 1.0 ? t1 : time_ + c[s] * h, y_)) return st;
      if (int st = derivatives(k_[s])) return st;
    }
    double err = 0;
    for (std::size_t i = 0; i < nx_; ++i) {
      double d = 0;
      for (int j = 0; j < 7; ++j) d += e[j] * k_[j][i];
      const double r = h * d / weight(i, x_[i], yr_[i]);
      err += r * r;
    }
    err = nx_ ? std::sqrt(err / nx_) : 0.0;
    if (!std::isfinite(err)) err = 1e10;
    if (err > 1.0) {  // rejected: a smaller step (at most 5 times)
      ++counts_.rejected;
      h_ = h * std::max(0.2, 0.9 * std::pow(err, -0.2));
      rejected_last = true;
      continue;
    }
    double fac = err > 0 ? 0.9 * std::pow(err, -0.2) : 5.0;
    fac = std::min(rejected_last ? 1.0 : 5.0, std::max(0.2, fac));
    if (!last || h >= h_) h_ = h * fac;  // (a step cut short by the target keeps its size)
    rejected_last = false;
    ++counts_.steps;
    if (int st = accept(t1, h, yr_, k_[6], state_event, step_event)) return st;
    if (state_event || step_event || ended_) return 0;
  }
  return 0;
}

// An accepted step to (t1, y1) with derivative f1 there, the FMU at that point: a state event
// looked for (and located on the step's interpolant), then fmi2CompletedIntegratorStep.
inline int ModelExchange::accept(double t1, double h, const std::vector<double>& y1, const std::vector<double>& f1, bool& state_event,
           bool& step_event) {
  if (nz_ > 0) {
    if (int st = indicators(zr_)) return st;
    if (crossed(z_, zr_)) {
      if (int st = locate(time_, t1, h, y1, f1)) return st;
      state_event = true;
      derivative_valid_ = false;
      return completed(step_event);
    }
    z_ = zr_;
  }
  x_ = y1;
  dx_ = f1;
  time_ = t1;
  if (int st = completed(step_event)) return st;
  if (ended_ || step_event) derivative_valid_ = false;
  return 0;
}

// ---- Rosenbrock ROS2 (Verwer, Spee, Blom and Hundsdorfer, SIAM J. Sci. Comput. 20, 1999):
// L-stable, second order, gamma = 1 + 1/sqrt(2), the Jacobian by forward differences at every
// step; its embedded first-order solution y + h k1 gives the error. For stiff models. The
// time derivative of the equations is left out of the stages (exact for autonomous ones).
inline int ModelExchange::rosenbrock(double target, bool& state_event, bool& step_event) {
  const double gamma = 1.0 + 1.0 / std::sqrt(2.0);
  if (int st = start_derivative()) return st;
  initial_step();
  std::vector<double>& k1 = k_[0];
  std::vector<double>& k2 = k_[1];
  std::vector<double>& fx = k_[2];
  std::vector<double>& y1 = k_[3];
  std::vector<double>& f1 = k_[4];
  std::vector<double> jac(nx_ * nx_), m(nx_ * nx_);
  std::vector<std::size_t> pivot(nx_);
  bool rejected_last = false, jacobian_valid = false;
  long tries = 0;
  while (before(time_, target)) {
    double h = 0, t1 = 0;
    bool last = false;
    if (int st = next_step(target, h, t1, last, tries)) return st;
    if (!jacobian_valid) {  // J = df/dx at (time_, x_), a column per perturbed state
      for (std::size_t j = 0; j < nx_; ++j) {
        y_ = x_;
        const double d = 1.4901161193847656e-08 * std::max(std::fabs(x_[j]), nominal_[j]);
        y_[j] += d;
        if (int st = at(time_, y_)) return st;
        if (int st = derivatives(fx)) return st;
        for (std::size_t i = 0; i < nx_; ++i) jac[i * nx_ + j] = (fx[i] - dx_[i]) / (y_[j] - x_[j]);
      }
      jacobian_valid = true;
    }
    for (std::size_t i = 0; i < nx_ * nx_; ++i) m[i] = -gamma * h * jac[i];
    for (std::size_t i = 0; i < nx_; ++i) m[i * nx_ + i] += 1.0;
    if (!lu_factor(m, pivot, nx_)) {
      h_ = 0.5 * h;
      ++counts_.rejected;
      continue;
    }
    k1 = dx_;
    lu_solve(m, pivot, nx_, k1);
    for (std::size_t i = 0; i < nx_; ++i) y_[i] = x_[i] + h * k1[i];
    if (int st = at(t1, y_)) return st;
    if (int st = derivatives(k2)) return st;
    for (std::size_t i = 0; i < nx_; ++i) k2[i] -= 2.0 * k1[i];
    lu_solve(m, pivot, nx_, k2);
    double err = 0;
    for (std::size_t i = 0; i < nx_; ++i) {
      y1[i] = x_[i] + h * (1.5 * k1[i] + 0.5 * k2[i]);
      const double r = 0.5 * h * (k1[i] + k2[i]) / weight(i, x_[i], y1[i]);
      err += r * r;
    }
    err = nx_ ? std::sqrt(err / nx_) : 0.0;
    if (!std::isfinite(err)) err = 1e10;
    if (err > 1.0) {
      ++counts_.rejected;
      h_ = h * std::max(0.2, 0.9 / std::sqrt(err));
      rejected_last = true;
      continue;
    }
    double fac = err > 0 ? 0.9 / std::sqrt(err) : 5.0;
    fac = std::min(rejected_last ? 1.0 : 5.0, std::max(0.2, fac));
    if (!last || h >= h_) h_ = h * fac;
    rejected_last = false;
    if (int st = at(t1, y1)) return st;  // (the derivative at the new point: the interpolant's, the next step's)
    if (int st = derivatives(f1)) return st;
    if (int st = finite_or_fail(f1, "derivative")) return st;
    ++counts_.steps;
    jacobian_valid = false;
    if (int st = accept(t1, h, y1, f1, state_event, step_event)) return st;
    if (state_event || step_event || ended_) return 0;
  }
  return 0;
}

// Bisection of [t0, t1] (the FMU's indicators changed domain between them) on the step's
// interpolant, to the event tolerance; leaves the FMU, x_ and time_ at the right end.
inline int ModelExchange::locate(double t0, double t1, double h, const std::vector<double>& y1, const std::vector<double>& f1) {
  double lo = t0, hi = t1;
  std::vector<double> y_hi = y1, z_hi = zr_;
  while (hi - lo > s_.event_tolerance && hi - lo > 4e-16 * std::max(1.0, std::fabs(hi))) {
    const double mid = 0.5 * (lo + hi);
    hermite((mid - t0) / h, h, y1, f1);
    if (int st = at(mid, y_)) return st;
    if (int st = indicators(zr_)) return st;
    if (crossed(z_, zr_)) hi = mid, y_hi = y_, z_hi = zr_;
    else lo = mid;
  }
  if (int st = at(hi, y_hi)) return st;
  x_ = y_hi, z_ = z_hi, time_ = hi;
  return 0;
}

}  // namespace cosim
}  // namespace wriggle
