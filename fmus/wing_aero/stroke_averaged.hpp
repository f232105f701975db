// WingAeroStrokeAveraged: the stroke-averaged linearised wing model, eq. (6) of the paper:
//   f_l    = alpha_l Phi - beta_l                (lift, body z)
//   tau_c1 = (alpha_1 Phi - beta_1) Phi_delta    (roll, body x)
//   tau_c2 = (alpha_2 Phi - beta_2) Phi_m        (pitch, body y)
// plus the wings' stroke-averaged damping of the body's motion (the flapping counter-forces
// and counter-torques), linear in the body rates w and CM velocity v (body frame):
//   F_x += dfx_dvx v_x + dfx_dwy w_y,  tau_y += dty_dvx v_x + dty_dwy w_y   (fore-aft, pitch)
//   F_y += dfy_dvy v_y + dfy_dwx w_x,  tau_x += dtx_dvy v_y + dtx_dwx w_x   (side, roll)
//   F_z += dfz_dvz v_z,                tau_z += dtz_dwz w_z                 (heave, yaw)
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
  double dfx_dvx, dfx_dwy, dty_dvx, dty_dwy, dfy_dvy, dfy_dwx, dtx_dvy, dtx_dwx, dfz_dvz, dtz_dwz;  // damping

  // inputs: the shared wing-kinematics interface; this model reads Phi, Phi_delta, Phi_m
  double phi_left, dphi_left, ddphi_left, theta_left, dtheta_left, ddtheta_left;
  double phi_right, dphi_right, ddphi_right, theta_right, dtheta_right, ddtheta_right;
  double Phi, Phi_delta, Phi_m;
  double omega_x, omega_y, omega_z, vel_x, vel_y, vel_z;  // the body's motion (RigidBody outputs)
  double domega_x, domega_y, domega_z;  // the body's angular acceleration (RigidBody outputs)
  double specific_force_x, specific_force_y, specific_force_z;  // its CM acceleration less gravity's

  double force_x, force_y, force_z, torque_x, torque_y, torque_z, lift;

  std::string initialize() { update_outputs(); return {}; }
  void begin_step(double, double) {}
  std::string step(double, double) { update_outputs(); return {}; }
  double max_internal_step() const { return max_step; }
  void update_outputs() {
    force_x = dfx_dvx * vel_x + dfx_dwy * omega_y;
    force_y = dfy_dvy * vel_y + dfy_dwx * omega_x;
    force_z = lift = alpha_l * Phi - beta_l + dfz_dvz * vel_z;
    torque_x = (alpha_1 * Phi - beta_1) * Phi_delta + dtx_dvy * vel_y + dtx_dwx * omega_x;
    torque_y = (alpha_2 * Phi - beta_2) * Phi_m + dty_dvx * vel_x + dty_dwy * omega_y;
    torque_z = dtz_dwz * omega_z;
  }
};

}  // namespace wriggle
