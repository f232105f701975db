// The shipped flight system (controller in flight mode with the piezo model, quasi-steady wings,
// rigid body) for 4.5 s at 0.1 ms in one C++ loop, built with AddressSanitizer and
// UndefinedBehaviorSanitizer, and run under valgrind (tests/sanitize/README.md).
//   usage: sanitize_flight [SECONDS]
#include <cstdio>
#include <cstdlib>

#include "controller.hpp"
#include "quasi_steady.hpp"
#include "rigid_body.hpp"
#include "system_loop.hpp"

int main(int argc, char** argv) {
  using namespace wriggle;
  const double seconds = argc > 1 ? std::atof(argv[1]) : 4.5;
  SystemLoop<FlightController, WingAeroQuasiSteady, RigidBody> loop;
  auto set = [&](auto& r, auto type_tag, const char* name, double v) {
    using M = typename decltype(type_tag)::type;
    const auto vr = vr_of<M>(name);
    const auto& var = Runner<M>::table()[vr];
    const std::string e = var.type == Type::real ? r.set_real(vr, v) : r.set_int(vr, static_cast<int>(v));
    if (!e.empty()) { std::fprintf(stderr, "%s\n", e.c_str()); std::exit(1); }
  };
  struct C { using type = FlightController; };
  set(loop.ctl, C{}, "mode", 3);
  set(loop.ctl, C{}, "actuator", 2);
  set(loop.ctl, C{}, "wriggle_start_time", 1.0);
  set(loop.ctl, C{}, "wriggle_stop_time", 4.0);
  if (auto e = loop.initialize(); !e.empty()) { std::fprintf(stderr, "%s\n", e.c_str()); return 1; }
  const long n = static_cast<long>(seconds / 1e-4 + 0.5);
  if (auto e = loop.run(1e-4, n); !e.empty()) { std::fprintf(stderr, "%s\n", e.c_str()); return 1; }
  double yaw = 0.0;
  loop.body.get_real(vr_of<RigidBody>("yaw"), yaw);
  std::printf("flight: %ld steps, final yaw %.6g rad\n", n, yaw);
  return 0;
}
