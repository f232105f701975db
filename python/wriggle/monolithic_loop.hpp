// The benchmark's floor: a system's models stepped in one C++ loop over their Runners, with no
// FMI in between, and the sanitizer harness's flight (tests/sanitize). It follows the master's
// Gauss-Seidel semantics for the wiring it is given (the links in the master's transfer order,
// the models in its execution order), so the test that holds it to the master bit for bit shows
// that the FMI layer changes nothing numerically. Not a production path: the engine's one loop
// is python/orchestrator/native/schedule.hpp.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "runner.hpp"

namespace wriggle {

template <class M>
std::uint32_t vr_of(const std::string& name) {
  const auto& t = Runner<M>::table();
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k].name == name) return static_cast<std::uint32_t>(k);
  return static_cast<std::uint32_t>(-1);
}

// One model's Runner behind a uniform face.
struct Part {
  virtual ~Part() = default;
  virtual std::uint32_t vr(const std::string& name) const = 0;
  virtual bool is_real(std::uint32_t vr) const = 0;
  virtual std::string set_real(std::uint32_t vr, double v) = 0;
  virtual std::string set_int(std::uint32_t vr, int v) = 0;
  virtual std::string get_real(std::uint32_t vr, double& v) = 0;
  virtual std::string initialize() = 0;
  virtual std::string do_step(double t, double h) = 0;
};

template <class M>
struct PartOf final : Part {
  Runner<M> runner;
  std::uint32_t vr(const std::string& name) const override { return vr_of<M>(name); }
  bool is_real(std::uint32_t vr) const override { return Runner<M>::table()[vr].type == Type::real; }
  std::string set_real(std::uint32_t vr, double v) override { return runner.set_real(vr, v); }
  std::string set_int(std::uint32_t vr, int v) override { return runner.set_int(vr, v); }
  std::string get_real(std::uint32_t vr, double& v) override { return runner.get_real(vr, v); }
  std::string initialize() override { return runner.initialize(); }
  std::string do_step(double t, double h) override { return runner.do_step(t, h); }
};

class MonolithicLoop {
 public:
  struct Link {
    int src, dst;
    std::uint32_t src_vr, dst_vr;
  };
  std::vector<std::unique_ptr<Part>> parts;  // in execution order
  std::vector<Link> links;                   // one per connected scalar, in transfer order

  // Links src's outputs `names` to dst's inputs of the same names; "" or the name it lacks.
  std::string connect(int src, int dst, const std::vector<std::string>& names) {
    for (const auto& n : names) {
      const auto a = parts[src]->vr(n), b = parts[dst]->vr(n);
      if (a == static_cast<std::uint32_t>(-1) || b == static_cast<std::uint32_t>(-1))
        return "a connected variable is missing from a model: " + n;
      links.push_back({src, dst, a, b});
    }
    return {};
  }

  std::string initialize() {
    for (auto& p : parts)
      if (auto e = p->initialize(); !e.empty()) return e;
    return {};
  }

  // n communication steps of h from t = 0; "" or the first error.
  std::string run(double h, long n) {
    double v = 0.0;
    for (long i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) * h;
      for (const auto& L : links) {
        if (auto e = parts[L.src]->get_real(L.src_vr, v); !e.empty()) return e;
        if (auto e = parts[L.dst]->set_real(L.dst_vr, v); !e.empty()) return e;
      }
      for (auto& p : parts)  // the same h every step, as the master passes it
        if (auto e = p->do_step(t, h); !e.empty()) return e;
    }
    return {};
  }
};

}  // namespace wriggle
