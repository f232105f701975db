// The co-simulation algorithms of the one step loop (schedule.hpp), behind one interface: how
// the links move their source's outputs to their destination's inputs at a communication point.
// Each algorithm is named; algorithm_named() and algorithms() read the one table, ALGORITHMS,
// so that a new algorithm is a class and a row here (and its tests).
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace wriggle {
namespace cosim {

// What an algorithm moves values with: link k's get (its source's outputs into its buffer) and
// set (its buffer into its destination's inputs); false when the FMI call failed (the mover
// keeps the failure). The links are numbered in transfer order: each source's own inputs come
// from links before it.
class LinkMover {
 public:
  virtual bool get(std::size_t k) = 0;
  virtual bool set(std::size_t k) = 0;

 protected:
  ~LinkMover() = default;
};

// Stateless, and trivially destructible (the destructor is protected and not virtual: nothing is
// deleted through this interface), so the table's instances register nothing to run at exit.
class Algorithm {
 public:
  // Moves the values of links 0 .. n - 1 at one communication point.
  virtual bool transfer(std::size_t n, LinkMover& links) const = 0;
  // Whether the values a point transfers are all read before any is set, so that a row recorded
  // before the exchange holds exactly the values transferred at that point.
  virtual bool reads_before_writing() const = 0;

 protected:
  ~Algorithm() = default;
};

// Each link read and written in transfer order: every input at t sees its source's output at t,
// the source's own inputs at t already set (the direct feedthrough followed through the system).
class GaussSeidel final : public Algorithm {
 public:
  bool transfer(std::size_t n, LinkMover& links) const override {
    for (std::size_t k = 0; k < n; ++k)
      if (!links.get(k) || !links.set(k)) return false;
    return true;
  }
  bool reads_before_writing() const override { return false; }
};

// Every connected output read first, then every input set (libcosim's fixed-step algorithm): an
// input at t sees its source's output as the step to t left it.
class Jacobi final : public Algorithm {
 public:
  bool transfer(std::size_t n, LinkMover& links) const override {
    for (std::size_t k = 0; k < n; ++k)
      if (!links.get(k)) return false;
    for (std::size_t k = 0; k < n; ++k)
      if (!links.set(k)) return false;
    return true;
  }
  bool reads_before_writing() const override { return true; }
};

struct AlgorithmEntry {
  const char* name;
  const char* description;
  const Algorithm* algorithm;  // stateless: one instance serves every schedule
};

inline const GaussSeidel kGaussSeidel{};
inline const Jacobi kJacobi{};

// The one table (plain data: nothing to destroy at exit).
inline constexpr std::size_t kAlgorithms = 2;
inline const AlgorithmEntry ALGORITHMS[kAlgorithms] = {
    {"gauss-seidel", "inputs set in the order of the direct-feedthrough graph: every input at t sees its source's "
                     "output at t", &kGaussSeidel},
    {"jacobi", "all connected outputs read first, then all inputs set (libcosim's fixed-step algorithm)", &kJacobi},
};

// (name, description) of every algorithm, in the table's order.
inline std::vector<std::pair<std::string, std::string>> algorithms() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& a : ALGORITHMS) out.emplace_back(a.name, a.description);
  return out;
}

// The algorithm of a name; std::invalid_argument naming the known ones otherwise.
inline const Algorithm& algorithm_named(const std::string& name) {
  std::string known;
  for (const auto& a : ALGORITHMS) {
    if (name == a.name) return *a.algorithm;
    known += (known.empty() ? "" : ", ") + std::string(a.name);
  }
  throw std::invalid_argument("unknown co-simulation algorithm '" + name + "'; the algorithms are: " + known);
}

}  // namespace cosim
}  // namespace wriggle
