// WingAeroQuasiSteady: both wings of the robot as quasi-steady blade elements with passive
// pitch rotation on a flexure hinge (Whitney & Wood 2010; PHYSICS.md section 5). The pitch
// angle psi of each wing is the FMU's state; the stroke and deviation kinematics are inputs.
// Forces and torques of both wings are summed and given about the body's CM, body frame.
#pragma once

#include <string>

#include "blade_element.hpp"
#include "variables.hpp"

namespace wriggle {

struct WingAeroQuasiSteady {
  static const ModelInfo info;
  static const VariableTable<WingAeroQuasiSteady>& variables();

  // ---- parameters (values and sources in variables_quasi_steady.cpp)
  double wing_length, mean_chord, root_offset, root_z, wing_mass;
  double rho, CL_max, CD_0, CD_90, cop_slope, cop_offset, C_rd;
  double hinge_stiffness;       // k_h, N m/rad
  double psi0_left, psi0_right; // initial pitch angles, rad
  double dpsi0_left, dpsi0_right;  // initial pitch rates, rad/s
  double max_step;              // internal step limit, s
  int n_strips;
  double wing_spar_fraction;    // fraction of wing_mass on the leading-edge spar (pitch axis)
  enum AddedMassForm { kImpulse = 1, kNormalOnly = 2 };  // the values of added_mass_form
  int added_mass_form;          // kImpulse: potential-flow impulse -d(m_a W n)/dt; kNormalOnly
  enum WingInertia { kInertiaLeftOut = 1, kInertiaIncluded = 2 };  // the values of wing_inertia
  int wing_inertia;             // whether force_* and torque_* include the wings' inertial reaction
  enum BodyMotionAerodynamics { kAerodynamicsMoving = 1, kAerodynamicsStill = 2 };  // its values
  int body_motion_aerodynamics;  // whether the aerodynamic loads feel the body's motion

  // ---- inputs (shared interface with WingAeroStrokeAveraged)
  double phi_left, dphi_left, ddphi_left, theta_left, dtheta_left, ddtheta_left;
  double phi_right, dphi_right, ddphi_right, theta_right, dtheta_right, ddtheta_right;
  double Phi, Phi_delta, Phi_m;  // cycle parameters: not used by this model
  double omega_x, omega_y, omega_z, vel_x, vel_y, vel_z;  // the body's motion (RigidBody outputs)
  double domega_x, domega_y, domega_z;  // the body's angular acceleration (RigidBody outputs)
  double specific_force_x, specific_force_y, specific_force_z;  // its CM acceleration less gravity's

  // ---- outputs
  double force_x, force_y, force_z, torque_x, torque_y, torque_z;
  double lift, lift_left, lift_right;   // body-z force, N
  double psi_left, psi_right, dpsi_left, dpsi_right;
  double ddpsi_left, ddpsi_right;  // pitch accelerations of the hinge equation, rad/s^2
  double hinge_moment_left, hinge_moment_right;  // aerodynamic moment about each pitch axis
  double torque_x_lift;         // part of torque_x from the vertical forces, sum of y F_z
  double inertial_force_x, inertial_force_y, inertial_force_z;     // the wings' inertial reaction, N
  double inertial_torque_x, inertial_torque_y, inertial_torque_z;  // and its torque about the CM, N m

  // ---- state
  BladeElementWing wing;            // geometry, derived at initialize()
  double x[4];                      // psi_L, dpsi_L, psi_R, dpsi_R
  WingKinematics kin0[2];           // kinematics at the start of the communication step
  double t0;                        // its time

  std::string initialize();
  std::string on_restore();  // a deserialized state: geometry re-derived, pitch state finite
  void begin_step(double t, double h);
  std::string step(double t, double h);
  void update_outputs();
  double max_internal_step() const { return max_step; }

  // Kinematics of wing w (0 left, 1 right) at time s after the start of the communication
  // step: second-order Taylor expansion from the step-start inputs, phi(t0 + s) = phi +
  // dphi s + ddphi s^2 / 2 (likewise theta), so the stroke is not held piecewise constant.
  WingKinematics kinematics_at(int w, double s) const;
  WingKinematics input_kinematics(int w) const;
  // The body's motion as wing w sees it (the right wing is the mirror image); null at rest.
  const BodyMotion* body_motion(int w, BodyMotion& buf) const;

 private:
  std::string derive_wing();  // the wing's geometry from the parameters
  void rhs(double tau, const double* s, double* ds) const;
  void outputs_from(const WingKinematics& left, const WingKinematics& right);
};

}  // namespace wriggle
