// RigidBody: 6-DOF dynamics of the flapping-wing body, eqs. (2)-(4), (7), (8) of Fuller,
// Whitney & Wood (IROS 2015) with gravity and the stroke-averaged wing drag pair
// (shared/PHYSICS.md, section 2). Plain C++ on Eigen; no FMI types.
//
// State: attitude quaternion q (body to world), body rates w, body-frame velocity v of the
// centre of mass, world position p; integrated with classical RK4 at a fixed step and the
// quaternion renormalised after each step. Euler angles (ZYX: yaw, then pitch, then roll) are
// outputs only; yaw is unwrapped so that it is continuous.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "variables.hpp"

namespace wriggle {

struct RigidBody {
  static const ModelInfo info;
  static const VariableTable<RigidBody>& variables();  // variables.cpp: names, units, defaults

  // ---- parameters (values and sources in variables.cpp)
  double m, J1, J2, J3;           // mass (kg), principal inertia (kg m^2)
  double r_w_x, r_w_y, r_w_z;     // CM to wing-pair midpoint, body frame (m)
  double b_w;                     // stroke-averaged wing drag constant (N s/m)
  double g;                       // gravitational acceleration (m/s^2)
  double roll0, pitch0, yaw0;     // initial Euler angles (rad)
  double omega0_x, omega0_y, omega0_z;  // initial body rates (rad/s)
  double pos0_x, pos0_y, pos0_z;  // initial position, world frame (m)
  double vel0_x, vel0_y, vel0_z;  // initial CM velocity, body frame (m/s)
  double max_step;                // internal integration step limit (s)
  double disturbance_torque_std;  // stochastic disturbance torque, standard deviation per axis (N m)
  double disturbance_time_constant;  // its correlation time (s)
  double disturbance_bias_x, disturbance_bias_y, disturbance_bias_z;  // constant disturbance torque (N m)
  int disturbance_seed;           // its random seed
  double yaw_damping;             // stroke-averaged yaw damping of the flapping wings (N m s/rad)
  double k_d;                     // feedback torque -k_d w added to the body, all axes (N m s/rad)

  // ---- inputs: applied at the CM, body frame
  double force_x, force_y, force_z;     // N
  double torque_x, torque_y, torque_z;  // N m

  // ---- outputs
  double roll, pitch, yaw;              // rad; yaw unwrapped
  double yaw_rate;                      // d(yaw)/dt from eq. (4), rad/s
  double omega_x, omega_y, omega_z;     // rad/s, body
  double pos_x, pos_y, pos_z;           // m, world
  double vel_x, vel_y, vel_z;           // m/s, body
  double q_w, q_x, q_y, q_z;            // attitude quaternion, body to world
  double disturbance_x, disturbance_y, disturbance_z;  // the disturbance torque now, N m
  // at the end of the last step under that step's inputs (at the start: without loads): the
  // angular acceleration (rad/s^2) and the specific force, the CM's acceleration less gravity's
  // (m/s^2, what an accelerometer at the CM reads), body frame
  double domega_x, domega_y, domega_z;
  double specific_force_x, specific_force_y, specific_force_z;

  // ---- state: q (4), w (3), v (3), p (3); the disturbance's random generator
  using State = std::array<double, 13>;
  State x;
  std::uint64_t rng;

  std::string initialize();
  std::string step(double t, double h);
  double max_internal_step() const { return max_step; }
  void begin_step(double, double) {}  // inputs are held constant over the step
  std::string on_restore();           // a deserialized state: finite, a unit quaternion

  // Time derivative of the state for the current inputs and parameters (loads false: with the
  // force and torque inputs taken as zero).
  void derivative(const double* s, double* ds, bool loads = true) const;  // 13 states in, 13 out
  // Outputs from the state (they do not depend on the inputs directly).
  void update_outputs();
  // domega_* and specific_force_* from the state, with the inputs held over the step just taken
  // (loads true) or without loads (at the start): never with inputs set since, so no output
  // has feedthrough.
  void set_accelerations(bool loads);
};

}  // namespace wriggle
