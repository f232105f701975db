// The wing-kinematics inputs shared by every wing aerodynamics FMU, so that one model can
// replace another with the same connections (from the controller's outputs of the same names).
#pragma once

#include <vector>

#include "variables.hpp"

namespace wriggle {

template <class M>
void append_kinematic_inputs(VariableTable<M>& t) {
  constexpr double big = 1e4;  // refuses only absurd values (rad, rad/s, rad/s^2 scaled below)
  const char* side[2] = {"left", "right"};
  double M::*phi[2] = {&M::phi_left, &M::phi_right};
  double M::*dphi[2] = {&M::dphi_left, &M::dphi_right};
  double M::*ddphi[2] = {&M::ddphi_left, &M::ddphi_right};
  double M::*theta[2] = {&M::theta_left, &M::theta_right};
  double M::*dtheta[2] = {&M::dtheta_left, &M::dtheta_right};
  double M::*ddtheta[2] = {&M::ddtheta_left, &M::ddtheta_right};
  for (int w = 0; w < 2; ++w) {
    const std::string s = side[w];
    t.push_back(real("phi_" + s, phi[w]).input().start(0.0).range(-3.2, 3.2).unit("rad")
                    .describe("stroke angle of the " + s + " wing about body z through its root, + forward"));
    t.push_back(real("dphi_" + s, dphi[w]).input().start(0.0).range(-big, big).unit("rad/s")
                    .describe("d(phi)/dt, " + s + " wing"));
    t.push_back(real("ddphi_" + s, ddphi[w]).input().start(0.0).range(-big * big, big * big).unit("rad/s2")
                    .describe("d2(phi)/dt2, " + s + " wing"));
    t.push_back(real("theta_" + s, theta[w]).input().start(0.0).range(-1.6, 1.6).unit("rad")
                    .describe("stroke deviation of the " + s + " wing out of the stroke plane, + tip up"));
    t.push_back(real("dtheta_" + s, dtheta[w]).input().start(0.0).range(-big, big).unit("rad/s")
                    .describe("d(theta)/dt, " + s + " wing"));
    t.push_back(real("ddtheta_" + s, ddtheta[w]).input().start(0.0).range(-big * big, big * big).unit("rad/s2")
                    .describe("d2(theta)/dt2, " + s + " wing"));
  }
  t.push_back(real("Phi", &M::Phi).input().start(0.0).range(0.0, 3.2).unit("rad")
                  .describe("cycle parameter: mean stroke amplitude of the two wings, eq. (6)"));
  t.push_back(real("Phi_delta", &M::Phi_delta).input().start(0.0).range(-3.2, 3.2).unit("rad")
                  .describe("cycle parameter: left minus right stroke amplitude, eq. (6)"));
  t.push_back(real("Phi_m", &M::Phi_m).input().start(0.0).range(-3.2, 3.2).unit("rad")
                  .describe("cycle parameter: mean stroke angle offset, + forward, eq. (6)"));
}

// The body's motion, as RigidBody outputs it (same names): angular velocity and CM velocity,
// body frame. Appended after a model's outputs (value references only grow at the end).
template <class M>
void append_body_motion_inputs(VariableTable<M>& t) {
  const char* axis[3] = {"x", "y", "z"};
  double M::*w[3] = {&M::omega_x, &M::omega_y, &M::omega_z};
  double M::*v[3] = {&M::vel_x, &M::vel_y, &M::vel_z};
  for (int k = 0; k < 3; ++k)
    t.push_back(real(std::string("omega_") + axis[k], w[k]).input().start(0.0).range(-1e4, 1e4).unit("rad/s")
                    .describe(std::string("body angular velocity, body ") + axis[k] +
                              " (RigidBody.omega_" + axis[k] + "): the wings feel the body's rotation"));
  for (int k = 0; k < 3; ++k)
    t.push_back(real(std::string("vel_") + axis[k], v[k]).input().start(0.0).range(-1e3, 1e3).unit("m/s")
                    .describe(std::string("body CM velocity, body ") + axis[k] + " (RigidBody.vel_" + axis[k] +
                              "): the wings feel the body's translation"));
}

// The body's angular acceleration and specific force, as RigidBody outputs them: appended after
// everything else. used: whether the model's loads depend on them (the stroke-averaged model
// has no wing mass).
template <class M>
void append_body_acceleration_inputs(VariableTable<M>& t, bool used) {
  const char* axis[3] = {"x", "y", "z"};
  double M::*a[3] = {&M::domega_x, &M::domega_y, &M::domega_z};
  double M::*f[3] = {&M::specific_force_x, &M::specific_force_y, &M::specific_force_z};
  const std::string unused = "): not used by this model (no wing mass)";
  for (int k = 0; k < 3; ++k)
    t.push_back(real(std::string("domega_") + axis[k], a[k]).input().start(0.0).range(-1e8, 1e8).unit("rad/s2")
                    .describe(std::string("body angular acceleration, body ") + axis[k] + " (RigidBody.domega_" +
                              axis[k] + (used ? "): the wings' mass and hinge feel the body's rotation speeding up"
                                              : unused)));
  for (int k = 0; k < 3; ++k)
    t.push_back(real(std::string("specific_force_") + axis[k], f[k]).input().start(0.0).range(-1e6, 1e6)
                    .unit("m/s2")
                    .describe(std::string("the CM's acceleration less gravity's, body ") + axis[k] +
                              " (RigidBody.specific_force_" + axis[k] +
                              (used ? "): the wings' mass and hinge feel the body's acceleration and gravity" : unused)));
}

inline std::vector<std::string> body_motion_input_names() {
  return {"omega_x", "omega_y", "omega_z", "vel_x", "vel_y", "vel_z", "domega_x", "domega_y", "domega_z",
          "specific_force_x", "specific_force_y", "specific_force_z"};
}

inline std::vector<std::string> kinematic_input_names() {
  std::vector<std::string> n;
  for (const char* s : {"left", "right"})
    for (const char* q : {"phi_", "dphi_", "ddphi_", "theta_", "dtheta_", "ddtheta_"}) n.push_back(std::string(q) + s);
  return n;
}

}  // namespace wriggle
