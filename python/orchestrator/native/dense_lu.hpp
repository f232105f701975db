// LU factorization with partial pivoting of a small dense matrix (row-major, n x n) and the
// solution of one system with it: the linear algebra of the stiff solver's stages.
#pragma once

#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

namespace wriggle {
namespace cosim {

// a = P L U in place (L's unit diagonal implied); false if a pivot is zero or not finite
inline bool lu_factor(std::vector<double>& a, std::vector<std::size_t>& pivot, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t p = k;
    for (std::size_t i = k + 1; i < n; ++i)
      if (std::fabs(a[i * n + k]) > std::fabs(a[p * n + k])) p = i;
    pivot[k] = p;
    if (!(std::fabs(a[p * n + k]) > 0.0) || !std::isfinite(a[p * n + k])) return false;
    if (p != k)
      for (std::size_t j = 0; j < n; ++j) std::swap(a[k * n + j], a[p * n + j]);
    for (std::size_t i = k + 1; i < n; ++i) {
      const double l = a[i * n + k] /= a[k * n + k];
      for (std::size_t j = k + 1; j < n; ++j) a[i * n + j] -= l * a[k * n + j];
    }
  }
  return true;
}

// b := A^-1 b with A's factors from lu_factor
inline void lu_solve(const std::vector<double>& a, const std::vector<std::size_t>& pivot, std::size_t n,
                     std::vector<double>& b) {
  for (std::size_t k = 0; k < n; ++k) {
    std::swap(b[k], b[pivot[k]]);
    for (std::size_t i = k + 1; i < n; ++i) b[i] -= a[i * n + k] * b[k];
  }
  for (std::size_t k = n; k-- > 0;) {
    for (std::size_t j = k + 1; j < n; ++j) b[k] -= a[k * n + j] * b[j];
    b[k] /= a[k * n + k];
  }
}

}  // namespace cosim
}  // namespace wriggle
