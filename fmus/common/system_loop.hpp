// The shipped controller / wing_aero / rigid_body system stepped in one C++ loop over the
// models' runners, with no FMI in between: the same Gauss-Seidel semantics as the orchestrator
// (body state -> controller, controller outputs and, coupled, the body's motion -> wing
// inputs, wing loads -> body, then every model steps). Used by the benchmark's monolithic floor (wriggle._models.run_three) and by the
// sanitizer harness (tests/sanitize).
#pragma once

#include <cstdint>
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

template <class Ctl, class Aero, class Body>
class SystemLoop {
 public:
  Runner<Ctl> ctl;
  Runner<Aero> aero;
  Runner<Body> body;

  // coupled: the wings also get the body's rates and velocity (the shipped flight systems)
  std::string initialize(bool coupled = false) {
    if (coupled)
      for (const char* x : {"omega_x", "omega_y", "omega_z", "vel_x", "vel_y", "vel_z"})
        add(motion_, vr_of<Body>(x), vr_of<Aero>(x));
    for (const char* x : {"phi_left", "dphi_left", "ddphi_left", "theta_left", "dtheta_left", "ddtheta_left",
                          "phi_right", "dphi_right", "ddphi_right", "theta_right", "dtheta_right", "ddtheta_right",
                          "Phi", "Phi_delta", "Phi_m"})
      add(kin_, vr_of<Ctl>(x), vr_of<Aero>(x));
    for (const char* x : {"force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z"})
      add(loads_, vr_of<Aero>(x), vr_of<Body>(x));
    for (const char* x : {"roll", "pitch", "yaw", "omega_x", "omega_y", "omega_z", "pos_x", "pos_y", "pos_z",
                          "vel_x", "vel_y", "vel_z"})
      add(state_, vr_of<Body>(x), vr_of<Ctl>(x));
    for (const auto* l : {&kin_, &motion_, &loads_, &state_})
      for (const auto& [a, b] : *l)
        if (a == static_cast<std::uint32_t>(-1) || b == static_cast<std::uint32_t>(-1))
          return "a connected variable is missing from a model";
    std::string e = ctl.initialize();
    if (e.empty()) e = aero.initialize();
    if (e.empty()) e = body.initialize();
    return e;
  }

  // n communication steps of h from t = 0; "" or the first error.
  std::string run(double h, long n) {
    double v = 0.0;
    for (long i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) * h;
      for (const auto& [a, b] : state_) { body.get_real(a, v); if (auto e = ctl.set_real(b, v); !e.empty()) return e; }
      for (const auto& [a, b] : kin_) { ctl.get_real(a, v); if (auto e = aero.set_real(b, v); !e.empty()) return e; }
      for (const auto& [a, b] : motion_) { body.get_real(a, v); if (auto e = aero.set_real(b, v); !e.empty()) return e; }
      for (const auto& [a, b] : loads_) { aero.get_real(a, v); if (auto e = body.set_real(b, v); !e.empty()) return e; }
      std::string e = ctl.do_step(t, h);  // the same h every step, as the master passes it
      if (e.empty()) e = aero.do_step(t, h);
      if (e.empty()) e = body.do_step(t, h);
      if (!e.empty()) return e;
    }
    return {};
  }

 private:
  using Pairs = std::vector<std::pair<std::uint32_t, std::uint32_t>>;
  static void add(Pairs& p, std::uint32_t a, std::uint32_t b) { p.emplace_back(a, b); }
  Pairs kin_, motion_, loads_, state_;
};

}  // namespace wriggle
