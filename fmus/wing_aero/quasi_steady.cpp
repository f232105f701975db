#include "quasi_steady.hpp"

#include <cmath>

#include "integrators.hpp"

namespace wriggle {

std::string WingAeroQuasiSteady::derive_wing() {
  if (n_strips > BladeElementWing::kMaxStrips)
    return "n_strips = " + std::to_string(n_strips) + " exceeds " + std::to_string(BladeElementWing::kMaxStrips);
  wing = BladeElementWing{};
  wing.length = wing_length;
  wing.mean_chord = mean_chord;
  wing.root_offset = root_offset;
  wing.root_z = root_z;
  wing.mass = wing_mass;
  wing.spar_fraction = wing_spar_fraction;
  wing.full_added_mass = added_mass_form == kImpulse;
  wing.still_air_aerodynamics = body_motion_aerodynamics == kAerodynamicsStill;
  wing.rho = rho;
  wing.CL_max = CL_max;
  wing.CD_0 = CD_0;
  wing.CD_90 = CD_90;
  wing.cop_slope = cop_slope;
  wing.cop_offset = cop_offset;
  wing.C_rd = C_rd;
  wing.n_strips = n_strips;
  wing.setup();
  if (!(wing.I_ss >= 0.0) || !(wing.I_am > 0.0)) return "wing pitch inertia is not positive";
  if (cop_slope * 0.5 + cop_offset > 1.0)
    return "centre of pressure at alpha = 90 deg lies behind the trailing edge (cop_slope / 2 + cop_offset > 1)";
  return {};
}

std::string WingAeroQuasiSteady::initialize() {
  if (auto e = derive_wing(); !e.empty()) return e;
  x[0] = psi0_left; x[1] = dpsi0_left; x[2] = psi0_right; x[3] = dpsi0_right;
  kin0[0] = input_kinematics(0);
  kin0[1] = input_kinematics(1);
  t0 = 0.0;
  update_outputs();
  return {};
}

std::string WingAeroQuasiSteady::on_restore() {
  // the geometry is a function of the parameters (checked already): derived again rather than
  // trusted from the blob, so it is exactly what initialize() gave
  if (auto e = derive_wing(); !e.empty()) return e;
  const double k[] = {kin0[0].phi, kin0[0].dphi, kin0[0].ddphi, kin0[0].theta, kin0[0].dtheta, kin0[0].ddtheta,
                      kin0[1].phi, kin0[1].dphi, kin0[1].ddphi, kin0[1].theta, kin0[1].dtheta, kin0[1].ddtheta, t0};
  if (!all_finite(x, 4) || !all_finite(k, 13)) return "the wings' pitch state is not finite";
  return {};
}

WingKinematics WingAeroQuasiSteady::input_kinematics(int w) const {
  return w == 0 ? WingKinematics{phi_left, dphi_left, ddphi_left, theta_left, dtheta_left, ddtheta_left}
                : WingKinematics{phi_right, dphi_right, ddphi_right, theta_right, dtheta_right, ddtheta_right};
}

void WingAeroQuasiSteady::begin_step(double t, double) {
  t0 = t;
  kin0[0] = input_kinematics(0);
  kin0[1] = input_kinematics(1);
}

const BodyMotion* WingAeroQuasiSteady::body_motion(int w, BodyMotion& buf) const {
  BodyMotion b;
  b.omega = Eigen::Vector3d(omega_x, omega_y, omega_z);
  b.alpha = Eigen::Vector3d(domega_x, domega_y, domega_z);
  b.specific_force = Eigen::Vector3d(specific_force_x, specific_force_y, specific_force_z);
  b.vel = Eigen::Vector3d(vel_x, vel_y, vel_z);
  if (!b.moving()) return nullptr;
  buf = w == 0 ? b : b.mirrored();
  return &buf;
}

WingKinematics WingAeroQuasiSteady::kinematics_at(int w, double s) const {
  const WingKinematics& k = kin0[w];
  return {k.phi + s * (k.dphi + 0.5 * s * k.ddphi), k.dphi + s * k.ddphi, k.ddphi,
          k.theta + s * (k.dtheta + 0.5 * s * k.ddtheta), k.dtheta + s * k.ddtheta, k.ddtheta};
}

void WingAeroQuasiSteady::rhs(double tau, const double* s, double* ds) const {
  for (int w = 0; w < 2; ++w) {
    BodyMotion buf;
    ds[2 * w] = s[2 * w + 1];
    ds[2 * w + 1] = wing.pitch_acceleration(kinematics_at(w, tau), s[2 * w], s[2 * w + 1], hinge_stiffness,
                                            body_motion(w, buf));
  }
}

std::string WingAeroQuasiSteady::step(double t, double h) {
  // Time within the communication step; exactly 0 for its first internal step, so the
  // result does not depend on how the master accumulates time.
  const double tau = t - t0;
  rk4_step<4>(x, tau, h, [this](double s, const double* st, double* ds) { rhs(s, st, ds); });
  for (double xi : x)
    if (!std::isfinite(xi)) return "wing pitch state is no longer finite";
  if (std::fabs(x[0]) > 3.2 || std::fabs(x[2]) > 3.2)
    return "passive wing pitch exceeds 180 deg: the hinge is too soft for these kinematics";
  outputs_from(kinematics_at(0, tau + h), kinematics_at(1, tau + h));
  return {};
}

void WingAeroQuasiSteady::update_outputs() { outputs_from(input_kinematics(0), input_kinematics(1)); }

void WingAeroQuasiSteady::outputs_from(const WingKinematics& left, const WingKinematics& right) {
  BodyMotion bl, br;
  const BodyMotion* mb[2] = {body_motion(0, bl), body_motion(1, br)};
  double dd[2];
  const WingLoads L = wing.loads_with_pitch_acceleration(left, x[0], x[1], hinge_stiffness, &dd[0], mb[0]);
  const WingLoads R = wing.loads_with_pitch_acceleration(right, x[2], x[3], hinge_stiffness, &dd[1], mb[1]);
  const WingLoads IL = wing.inertial_reaction(left, x[0], x[1], dd[0], mb[0]);
  const WingLoads IR = wing.inertial_reaction(right, x[2], x[3], dd[1], mb[1]);
  // The right wing is the mirror image (y -> -y) of the canonical one: a force mirrors as
  // (fx, -fy, fz), a torque (a pseudovector) as (-tx, ty, -tz).
  const auto both = [](const WingLoads& l, const WingLoads& r, double* f, double* t) {
    f[0] = l.force.x() + r.force.x(); f[1] = l.force.y() - r.force.y(); f[2] = l.force.z() + r.force.z();
    t[0] = l.torque.x() - r.torque.x(); t[1] = l.torque.y() + r.torque.y(); t[2] = l.torque.z() - r.torque.z();
  };
  double f[3], t[3], fi[3], ti[3];
  both(L, R, f, t);
  both(IL, IR, fi, ti);
  if (wing_inertia == kInertiaIncluded) {
    for (int a = 0; a < 3; ++a) {
      f[a] += fi[a];
      t[a] += ti[a];
    }
  }
  force_x = f[0]; force_y = f[1]; force_z = f[2];
  torque_x = t[0]; torque_y = t[1]; torque_z = t[2];
  inertial_force_x = fi[0]; inertial_force_y = fi[1]; inertial_force_z = fi[2];
  inertial_torque_x = ti[0]; inertial_torque_y = ti[1]; inertial_torque_z = ti[2];
  torque_x_lift = L.roll_from_lift - R.roll_from_lift;
  lift_left = L.force.z();
  lift_right = R.force.z();
  lift = lift_left + lift_right;
  psi_left = x[0]; dpsi_left = x[1]; ddpsi_left = dd[0];
  psi_right = x[2]; dpsi_right = x[3]; ddpsi_right = dd[1];
  hinge_moment_left = L.hinge_moment;
  hinge_moment_right = R.hinge_moment;
}

}  // namespace wriggle
