// examples/pd_controller.py's PD controller in C++ on the model template: a PD attitude loop
// under a PD position loop and a PD altitude loop, commanding thrust and roll and pitch
// torques for the drive of flight-commands. The same arithmetic in the same order, so the
// master gives the same results as for the Python component.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "variables.hpp"

namespace wriggle {

struct PDControllerCpp {
  static const ModelInfo info;
  static const VariableTable<PDControllerCpp>& variables();

  // parameters
  double mass, g;                     // kg, m/s^2
  double kp_attitude, kd_attitude;    // N m/rad, N m s/rad
  double kp_position, kd_position;    // rad/m, rad s/m
  double attitude_limit;              // rad
  double kp_altitude, kd_altitude;    // N/m, N s/m
  // inputs: the body's state (RigidBody's outputs)
  double roll, pitch, yaw, omega_x, omega_y, omega_z, pos_x, pos_y, pos_z, vel_x, vel_y, vel_z;
  // outputs: the drive's commands, computed in the step (no direct feedthrough)
  double thrust_cmd, torque_cmd_x, torque_cmd_y;  // N, N m, N m

  std::string initialize() {
    thrust_cmd = mass * g;
    torque_cmd_x = torque_cmd_y = 0.0;
    return {};
  }
  std::string step(double, double) {
    const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch);
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    // velocity to the heading frame and the vertical (R = Rz(yaw) Ry(pitch) Rx(roll) on body axes)
    const double vy1 = cr * vel_y - sr * vel_z, vz1 = sr * vel_y + cr * vel_z;
    const double vhx = cp * vel_x + sp * vz1, vhy = vy1, vz = -sp * vel_x + cp * vz1;
    const double ehx = -(cy * pos_x + sy * pos_y), ehy = -(-sy * pos_x + cy * pos_y);
    const double lim = attitude_limit;
    const double pitch_sp = std::max(-lim, std::min(lim, kp_position * ehx - kd_position * vhx));
    const double roll_sp = std::max(-lim, std::min(lim, -(kp_position * ehy - kd_position * vhy)));
    torque_cmd_x = -(kp_attitude * (roll - roll_sp) + kd_attitude * omega_x);
    torque_cmd_y = -(kp_attitude * (pitch - pitch_sp) + kd_attitude * omega_y);
    const double thrust = mass * g - kp_altitude * pos_z - kd_altitude * vz;
    thrust_cmd = std::max(0.0, thrust / std::max(0.2, cr * cp));
    return {};
  }
  double max_internal_step() const { return 1e9; }  // algebraic: one evaluation per communication step
  void update_outputs() {}
  void begin_step(double, double) {}
};

}  // namespace wriggle
