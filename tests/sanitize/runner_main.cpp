// The Runner's guard against non-finite outputs, on a test-only model whose output goes NaN
// while its state stays finite (no shipped model can produce that case, so without this a
// removed check would go unnoticed). Built with the harnesses (make sanitize, run by CI):
//   runner_check       exits 0 if every expectation holds, 1 with a message otherwise
#include <cmath>
#include <cstdio>
#include <string>

#include "runner.hpp"

namespace wriggle {

// x' = -1 (state finite for ever); y = sqrt(x): finite until x < 0, then NaN.
struct SqrtProbe {
  static const ModelInfo info;
  static const VariableTable<SqrtProbe>& variables();
  double x0, x, y;
  std::string initialize() { x = x0; update_outputs(); return {}; }
  std::string step(double, double h) { x -= h; update_outputs(); return {}; }
  void update_outputs() { y = std::sqrt(x); }
  void begin_step(double, double) {}
  double max_internal_step() const { return 1e-3; }
};

const ModelInfo SqrtProbe::info = {"SqrtProbe", "test-only: an output that goes NaN", "0", 1.0, 1e-3};

const VariableTable<SqrtProbe>& SqrtProbe::variables() {
  using M = SqrtProbe;
  static const VariableTable<M> table = {
      real("x0", &M::x0).parameter().start(0.0105).range(-1.0, 1.0).describe("initial x"),
      real("x", &M::x).describe("state (local)"),
      real("y", &M::y).output().describe("sqrt(x)"),
  };
  return table;
}

}  // namespace wriggle

int main() {
  using wriggle::Runner;
  using wriggle::SqrtProbe;
  int failures = 0;
  auto expect = [&](bool ok, const std::string& what) {
    if (!ok) { std::fprintf(stderr, "FAIL: %s\n", what.c_str()); ++failures; }
  };
  Runner<SqrtProbe> r;
  expect(r.initialize().empty(), "initializes");
  double t = 0.0;
  std::string err;
  int k = 0;
  for (; k < 20 && err.empty(); ++k, t += 1e-3) err = r.do_step(t, 1e-3);
  // x reaches -0.0005 on the 11th step: that step must fail, naming the output and the time
  expect(k == 11, "the step on which sqrt(x) turns NaN fails (failed on step " + std::to_string(k) + ")");
  expect(err.find("output y became") != std::string::npos && err.find("nan") != std::string::npos &&
             err.find("diverged") != std::string::npos,
         "the error names the output: '" + err + "'");
  expect(std::isfinite(r.model().x), "the state itself is still finite");
  std::printf("runner_check: %s%s\n", failures ? "FAILED" : "ok", failures ? "" : " (non-finite output refused)");
  return failures ? 1 : 0;
}
