// Random numbers for the models' stochastic parts (plain C++, no FMI): a generator whose whole
// state is one integer, so it is saved and restored with the model's state.
#pragma once

#include <cmath>
#include <cstdint>

namespace wriggle {

// splitmix64: small and fast; the state is one 64-bit integer.
inline std::uint64_t splitmix64(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// A standard normal deviate (Box-Muller, one of the pair).
inline double standard_normal(std::uint64_t& s) {
  constexpr double kTwoPi = 6.28318530717958647692;
  const double u1 = (static_cast<double>(splitmix64(s) >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(splitmix64(s) >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

}  // namespace wriggle
