// The shipped flight system (controller in flight mode with the piezo model, quasi-steady wings,
// rigid body) for 4.5 s at 0.1 ms in the monolithic loop, wired by the registry's port groups,
// built with AddressSanitizer and UndefinedBehaviorSanitizer, and run under valgrind
// (tests/sanitize/README.md).
//   usage: sanitize_flight [SECONDS]
#include <cstdio>
#include <cstdlib>

#include "monolithic_loop.hpp"
#include "wriggle_models.hpp"

int main(int argc, char** argv) {
  using namespace wriggle;
  const double seconds = argc > 1 ? std::atof(argv[1]) : 4.5;
  MonolithicLoop loop;
  loop.parts.push_back(std::make_unique<PartOf<FlightController>>());
  loop.parts.push_back(std::make_unique<PartOf<WingAeroQuasiSteady>>());
  loop.parts.push_back(std::make_unique<PartOf<RigidBody>>());
  enum { controller, wing_aero, rigid_body };
  auto check = [](const std::string& e) {
    if (!e.empty()) { std::fprintf(stderr, "%s\n", e.c_str()); std::exit(1); }
  };
  auto& ctl = *loop.parts[controller];
  check(ctl.set_int(ctl.vr("mode"), 3));
  check(ctl.set_int(ctl.vr("actuator"), 2));
  check(ctl.set_real(ctl.vr("wriggle_start_time"), 1.0));
  check(ctl.set_real(ctl.vr("wriggle_stop_time"), 4.0));
  check(loop.connect(rigid_body, controller, registry::ports("body_state")));
  check(loop.connect(controller, wing_aero, registry::ports("kinematics")));
  check(loop.connect(wing_aero, rigid_body, registry::ports("loads")));
  check(loop.initialize());
  const long n = static_cast<long>(seconds / 1e-4 + 0.5);
  check(loop.run(1e-4, n));
  double yaw = 0.0;
  check(loop.parts[rigid_body]->get_real(loop.parts[rigid_body]->vr("yaw"), yaw));
  std::printf("flight: %ld steps, final yaw %.6g rad\n", n, yaw);
  return 0;
}
