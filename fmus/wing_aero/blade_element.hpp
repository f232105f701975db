// Quasi-steady blade-element aerodynamics of one flapping wing with a passively rotating
// pitch axis (Whitney & Wood, J. Fluid Mech. 660, 2010; shared/PHYSICS.md section 5).
// Plain C++ on Eigen; no FMI types.
//
// Canonical wing: the LEFT wing. Its root (the intersection of stroke and pitch axes) sits
// at root = (0, root_offset, root_z) in the body frame (x forward, y left, z up, origin at the
// CM). The wing orientation is
//     R_w = Rz(-phi) Rx(theta) Ry(psi)
// applied to the base frame span s0 = +y, chord c0 = -z (leading edge to trailing edge),
// normal n0 = s0 x c0 = -x. So phi > 0 sweeps the wing forward (+x), theta > 0 lifts the tip
// out of the stroke plane (+z), and psi > 0 swings the trailing edge backward (-x): psi = 0
// is the wing vertical, and the angle of attack in a horizontal stroke is 90 deg - |psi|.
// The pitch axis is the leading edge. The right wing is the mirror image (y -> -y) of the
// canonical wing for the same angles; its body loads are the mirrored canonical loads.
#pragma once

#include <Eigen/Core>
#include <array>

namespace wriggle {

struct WingKinematics {
  double phi, dphi, ddphi;        // stroke angle (rad) and its time derivatives
  double theta, dtheta, ddtheta;  // stroke deviation (rad) and its time derivatives
};

// The body's motion relative to still air, body frame: angular velocity omega, angular
// acceleration alpha, CM velocity vel and the specific force f_s (the CM's acceleration less
// gravity's, what an accelerometer at the CM reads). The canonical (left) wing sees it as given;
// the right wing, the mirror image, sees its mirror (omega, alpha -> (-x, y, -z); vel, f_s ->
// (x, -y, z)). The hinge and the wings' mass feel f_s; the added mass takes the CM's velocity
// as steady in the body frame (its acceleration relative to the air, w x v).
struct BodyMotion {
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel = Eigen::Vector3d::Zero();
  Eigen::Vector3d specific_force = Eigen::Vector3d::Zero();
  bool moving() const {
    return !omega.isZero(0.0) || !alpha.isZero(0.0) || !vel.isZero(0.0) || !specific_force.isZero(0.0);
  }
  BodyMotion mirrored() const {
    BodyMotion m;
    m.omega = Eigen::Vector3d(-omega.x(), omega.y(), -omega.z());
    m.alpha = Eigen::Vector3d(-alpha.x(), alpha.y(), -alpha.z());
    m.vel = Eigen::Vector3d(vel.x(), -vel.y(), vel.z());
    m.specific_force = Eigen::Vector3d(specific_force.x(), -specific_force.y(), specific_force.z());
    return m;
  }
};

struct WingLoads {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // body frame (canonical wing), N
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // about the CM, body frame, N m
  double hinge_moment = 0.0;  // aerodynamic moment about the pitch axis (translational,
                              // rotational damping, added mass), N m
  double translational_moment = 0.0, damping_moment = 0.0, added_mass_moment = 0.0;
  double roll_from_lift = 0.0;  // the part sum(y F_z) of torque.x(): roll of the vertical forces

  // The loads depend on ddpsi linearly (added mass only): loads(ddpsi) = loads(0) + ddpsi * d.
  void add_scaled(const WingLoads& d, double a) {
    force += a * d.force;
    torque += a * d.torque;
    hinge_moment += a * d.hinge_moment;
    added_mass_moment += a * d.added_mass_moment;
    roll_from_lift += a * d.roll_from_lift;
  }
};

// Geometry and aerodynamic constants of a wing, and its strips (trivially copyable).
struct BladeElementWing {
  static constexpr int kMaxStrips = 400;

  // parameters
  double length, mean_chord;    // m
  double root_offset, root_z;   // m: root at (0, root_offset, root_z) from the CM
  double mass;                  // kg
  double spar_fraction = 0.0;   // fraction of the mass on the leading-edge spar (the pitch
                                // axis); the rest is spread uniformly over the planform
  bool full_added_mass = true;  // added-mass force -d(m_a W n)/dt (potential-flow impulse);
                                // false: the normal-only -m_a dW/dt n
  bool still_air_aerodynamics = false;  // the aerodynamic loads as in a body at rest (the paper's
                                        // quasi-steady model); the wing's mass still feels the body
  double rho;                   // kg/m^3
  double CL_max, CD_0, CD_90;   // translational coefficients (Dickinson et al. 1999)
  double cop_slope, cop_offset; // centre of pressure: d_cp / c = cop_slope |alpha| / pi + cop_offset
  double C_rd;                  // rotational damping coefficient
  int n_strips;

  // derived by setup()
  std::array<double, kMaxStrips> r{}, c{};  // strip mid-radius (m) and chord (m)
  double dr = 0.0;
  double area = 0.0;        // m^2
  double I_ss = 0.0;        // pitch inertia about the leading edge, int y^2 dm, kg m^2
  double I_sc = 0.0;        // product of inertia -int(r y dm), kg m^2
  double I_am = 0.0;        // added-mass pitch inertia about the axis, kg m^2
  // the wing's mass about its root in wing axes (span s, chord c): first moments int r dm,
  // int y dm (kg m) and the second moment int r^2 dm (kg m^2); the spar's mass is spread evenly
  // along the span on the pitch axis [est]; int y^2 dm is I_ss, -int r y dm is I_sc
  double M_r = 0.0, M_y = 0.0, I_rr = 0.0;
  // Planform moments S_mk = sum over strips of r^m c^k dr. Every strip's velocity and
  // acceleration are proportional to its radius (they come from stroke and deviation about
  // the root), so the angle of attack, C_N, the CoP fraction and the flow side are the same
  // along the span and the strip sums factor into these moments exactly.
  double S21 = 0, S31 = 0, S22 = 0, S12 = 0, S03 = 0, S13 = 0, S04 = 0, S02 = 0;

  // Chord at radius r from the root: elliptical planform with the given length and mean
  // chord (area = length * mean_chord) [est: smooth distribution, PHYSICS.md sec. 5].
  double chord_at(double radius) const;
  void setup();

  // Loads for the given kinematics and pitch state. ddpsi enters the added-mass terms only;
  // if per_ddpsi is given it receives their derivative with respect to ddpsi.
  // body: the body's motion (null or at rest: the still-air model).
  WingLoads loads(const WingKinematics& k, double psi, double dpsi, double ddpsi,
                  WingLoads* per_ddpsi = nullptr, const BodyMotion* body = nullptr) const;

  // Pitch acceleration from the hinge equation
  //   (I_ss + I_am) ddpsi = M_aero(ddpsi = 0) - k_h psi - [inertial coupling to the stroke],
  // the inertial coupling being the span component of d(J Omega)/dt of the wing as a rigid
  // body (Euler's equation in wing axes) and, in a moving body, of the first moment times the
  // root's acceleration less gravity's, (M1 x (f_s + alpha x root + w x (w x root))) . s.
  double pitch_acceleration(const WingKinematics& k, double psi, double dpsi, double k_h,
                            const BodyMotion* body = nullptr) const;

  // The inertial reaction of the wing's mass on the body, about the CM, body frame (force and
  // torque only): minus the wing's mass times its acceleration relative to the rigid motion of
  // its nominal place (stroke, deviation and pitch zero), where the body's mass properties count
  // it. That is a_rel + 2 w_b x v_rel (the relative motion of stroke, deviation and pitch, pitch
  // acceleration ddpsi, and its Coriolis part in a body turning at w_b) plus the body's rotation
  // acting on the wing's displacement dq from the nominal place, alpha_b x dq + w_b x (w_b x dq),
  // and the moment of all of it, with the moment of the specific force on the displacement's
  // mass, -dq x f_s (the CM's acceleration and gravity acting off the CM); body null: at rest.
  WingLoads inertial_reaction(const WingKinematics& k, double psi, double dpsi, double ddpsi,
                              const BodyMotion* body = nullptr) const;

  // The loads with the pitch acceleration of the hinge equation, in one sweep of the strips.
  WingLoads loads_with_pitch_acceleration(const WingKinematics& k, double psi, double dpsi, double k_h,
                                          double* ddpsi = nullptr, const BodyMotion* body = nullptr) const;

 private:
  double solve_pitch(const WingKinematics& k, double psi, double dpsi, double k_h, const WingLoads& l0,
                     const BodyMotion* body) const;
};

}  // namespace wriggle
