// WingAeroStrokeAveraged: the stroke-averaged linearised wing model, eq. (6) of the paper:
//   f_l    = alpha_l Phi - beta_l                (lift, body z)
//   tau_c1 = (alpha_1 Phi - beta_1) Phi_delta    (roll, body x)
//   tau_c2 = (alpha_2 Phi - beta_2) Phi_m        (pitch, body y)
// Its constants are fitted to cycle averages of WingAeroQuasiSteady (python -m
// wriggle.calibrate); the defaults are that fit (calibration.hpp). Same inputs and force /
// torque outputs as WingAeroQuasiSteady, so either stands in the same place.
#pragma once

#include <string>

#include "variables.hpp"

namespace wriggle {

struct WingAeroStrokeAveraged {
  static const ModelInfo info;
  static const VariableTable<WingAeroStrokeAveraged>& variables();

  double alpha_l, beta_l, alpha_1, beta_1, alpha_2, beta_2;  // eq. (6) constants
  double max_step;

  // inputs: the shared wing-kinematics interface; this model reads Phi, Phi_delta, Phi_m
  double phi_left, dphi_left, ddphi_left, theta_left, dtheta_left, ddtheta_left;
  double phi_right, dphi_right, ddphi_right, theta_right, dtheta_right, ddtheta_right;
  double Phi, Phi_delta, Phi_m;

  double force_x, force_y, force_z, torque_x, torque_y, torque_z, lift;

  std::string initialize() { update_outputs(); return {}; }
  void begin_step(double, double) {}
  std::string step(double, double) { update_outputs(); return {}; }
  double max_internal_step() const { return max_step; }
  void update_outputs() {
    force_x = force_y = torque_z = 0.0;
    force_z = lift = alpha_l * Phi - beta_l;
    torque_x = (alpha_1 * Phi - beta_1) * Phi_delta;
    torque_y = (alpha_2 * Phi - beta_2) * Phi_m;
  }
};

}  // namespace wriggle
