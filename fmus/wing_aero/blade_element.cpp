#include "blade_element.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "quadrant_angle.hpp"

namespace wriggle {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }
Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); }
Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }

// Wing axes and angular velocity / acceleration in the body frame.
struct WingFrame {
  Vector3d s, c, n;         // span (pitch axis), chord (LE to TE), normal
  Vector3d omega_sd;        // angular velocity of the span axis (stroke + deviation)
  Vector3d domega_sd;       // its time derivative
  Vector3d omega;           // wing angular velocity (with pitch)
  Vector3d domega;          // its time derivative
};

WingFrame frame(const WingKinematics& k, double psi, double dpsi, double ddpsi, const BodyMotion* body = nullptr) {
  WingFrame f;
  const Matrix3d Rs = Rz(-k.phi);
  const Matrix3d Rsd = Rs * Rx(k.theta);
  const Matrix3d Rw = Rsd * Ry(psi);
  f.s = Rsd * Vector3d::UnitY();
  f.c = Rw * -Vector3d::UnitZ();
  f.n = Rw * -Vector3d::UnitX();
  const Vector3d w_stroke = -k.dphi * Vector3d::UnitZ();
  const Vector3d e_theta = Rs * Vector3d::UnitX();
  f.omega_sd = w_stroke + k.dtheta * e_theta;
  f.domega_sd = -k.ddphi * Vector3d::UnitZ() + k.ddtheta * e_theta + k.dtheta * w_stroke.cross(e_theta);
  if (body) {
    // absolute angular velocity of the span axis: the body's plus the stroke's; its inertial
    // rate of change is the body's angular acceleration, the relative one and the transport
    // term w_b x w_rel
    f.domega_sd += body->alpha + body->omega.cross(f.omega_sd);
    f.omega_sd += body->omega;
  }
  f.omega = f.omega_sd + dpsi * f.s;
  f.domega = f.domega_sd + ddpsi * f.s + dpsi * f.omega_sd.cross(f.s);
  return f;
}

}  // namespace

double BladeElementWing::chord_at(double radius) const {
  const double x = 2.0 * radius / length - 1.0;
  return x * x >= 1.0 ? 0.0 : (4.0 * mean_chord / kPi) * std::sqrt(1.0 - x * x);
}

void BladeElementWing::setup() {
  dr = length / n_strips;
  area = 0.0;
  double int_c3 = 0.0, int_rc2 = 0.0, int_rc = 0.0, am = 0.0;
  for (int i = 0; i < n_strips; ++i) {
    r[i] = (i + 0.5) * dr;
    c[i] = chord_at(r[i]);
    area += c[i] * dr;
    int_rc += r[i] * c[i] * dr;
    int_c3 += c[i] * c[i] * c[i] * dr;
    int_rc2 += r[i] * c[i] * c[i] * dr;
    const double a = 0.5 * c[i], y_h = 0.5 * c[i];  // semi-chord; mid-chord behind the axis
    am += (kPi * rho * a * a * y_h * y_h + kPi * rho * a * a * a * a / 8.0) * dr;
  }
  S21 = S31 = S22 = S12 = S03 = S13 = S04 = S02 = 0.0;
  for (int i = 0; i < n_strips; ++i) {
    const double ri = r[i], ci = c[i];
    S21 += ri * ri * ci * dr;
    S31 += ri * ri * ri * ci * dr;
    S22 += ri * ri * ci * ci * dr;
    S12 += ri * ci * ci * dr;
    S03 += ci * ci * ci * dr;
    S13 += ri * ci * ci * ci * dr;
    S04 += ci * ci * ci * ci * dr;
    S02 += ci * ci * dr;
  }
  // the spar's mass lies on the pitch axis (y = 0) and adds nothing to these moments
  const double sigma = (1.0 - spar_fraction) * mass / area;  // areal density of the membrane
  I_ss = sigma * int_c3 / 3.0;       // int y^2 dm, y in [0, c]
  I_sc = -sigma * int_rc2 / 2.0;     // -int r y dm
  I_am = am;
  const double spar = spar_fraction * mass;  // evenly along the span, on the pitch axis
  M_r = sigma * int_rc + spar * length / 2.0;
  M_y = sigma * S02 / 2.0;
  I_rr = sigma * S21 + spar * length * length / 3.0;
}

WingLoads BladeElementWing::inertial_reaction(const WingKinematics& k, double psi, double dpsi, double ddpsi,
                                              const BodyMotion* body) const {
  const WingFrame f = frame(k, psi, dpsi, ddpsi);  // relative to the body
  const Vector3d root(0.0, root_offset, root_z);
  // first moment, second moment S = int q q^T dm and inertia I = int (|q|^2 1 - q q^T) dm
  // about the root in body axes, from the wing axes (s, c, n), for q = r s + y c
  const Vector3d M1 = M_r * f.s + M_y * f.c;
  Matrix3d Q;
  Q.col(0) = f.s;
  Q.col(1) = f.c;
  Q.col(2) = f.n;
  Matrix3d Sw = Matrix3d::Zero();
  Sw(0, 0) = I_rr;              // int r^2 dm
  Sw(1, 1) = I_ss;              // int y^2 dm
  Sw(0, 1) = Sw(1, 0) = -I_sc;  // int r y dm
  const Matrix3d S = Q * Sw * Q.transpose();
  const Matrix3d I = (I_rr + I_ss) * Matrix3d::Identity() - S;
  const Vector3d& w = f.omega;
  const Vector3d& a = f.domega;
  // relative linear momentum L = w x M1, and the rates of change in the body frame of L and
  // of the relative angular momentum about the CM, h = root x L + I w
  const Vector3d L = w.cross(M1);
  const Vector3d dL = a.cross(M1) + w.cross(w.cross(M1));
  const Vector3d dh = root.cross(dL) + I * a + w.cross(I * w);
  WingLoads out;
  out.force = -dL;
  out.torque = -dh;
  if (body) {
    // the Coriolis force of the relative motion in the turning body, -2 int w_b x v dm, and its
    // moment -2 int p x (w_b x v) dm = -2 [w_b (root . L) - L (root . w_b) - w x (S w_b)], with
    // S = int q q^T dm
    const Vector3d& wb = body->omega;
    const Vector3d& ab = body->alpha;
    out.force -= 2.0 * wb.cross(L);
    out.torque -= 2.0 * (wb * root.dot(L) - L * root.dot(wb) - w.cross(S * wb));
    // the Euler and centripetal forces of the body's rotation on the wing's displacement from
    // its nominal place (s = +y, c = -z), where the body's mass and inertia count it: the first
    // moment moves by dP, the second moment about the CM, int p p^T dm with p = root + q, by
    // root dP^T + dP root^T + dS, and the inertia about the CM by dI = tr(dS_cm) 1 - dS_cm; the
    // force -(a_b x dP + w_b x (w_b x dP)) and its moment -(dI a_b + w_b x (dI w_b)); at the
    // nominal place q = r e_y - y e_z, so M1 = (0, M_r, -M_y) and S has int r^2 dm, int y^2 dm
    // and int q_y q_z dm = -int r y dm = I_sc in its y-z block
    Matrix3d S_nominal = Matrix3d::Zero();
    S_nominal(1, 1) = I_rr;
    S_nominal(2, 2) = I_ss;
    S_nominal(1, 2) = S_nominal(2, 1) = I_sc;
    const Vector3d dP = M1 - Vector3d(0.0, M_r, -M_y);
    const Matrix3d dS = root * dP.transpose() + dP * root.transpose() + S - S_nominal;
    const Matrix3d dI = dS.trace() * Matrix3d::Identity() - dS;
    out.force -= ab.cross(dP) + wb.cross(wb.cross(dP));
    out.torque -= dI * ab + wb.cross(dI * wb);
    // the CM's acceleration and gravity on the displaced mass: the moment -dP x f_s (the force
    // is the whole mass's, in the body's own equation)
    out.torque -= dP.cross(body->specific_force);
  }
  return out;
}

WingLoads BladeElementWing::loads(const WingKinematics& k, double psi, double dpsi, double ddpsi,
                                  WingLoads* per_ddpsi, const BodyMotion* body) const {
  if (still_air_aerodynamics || (body && !body->moving())) body = nullptr;  // the still-air model
  const WingFrame f = frame(k, psi, dpsi, ddpsi, body);
  const Vector3d root(0.0, root_offset, root_z);
  const double w_s = f.omega.dot(f.s);
  const double dw_s = f.domega.dot(f.s);
  // velocity and acceleration of the pitch-axis point at unit radius (a strip at r: r times)
  const Vector3d v = f.omega_sd.cross(f.s);
  const Vector3d a = f.domega_sd.cross(f.s) + f.omega_sd.cross(v);
  const double v_c = v.dot(f.c), v_n = v.dot(f.n);

  // Translational (quasi-steady) normal force of a strip moving at (u_c, u_n) in the chord-
  // normal plane: with U = |u|, sin = |u_n| / U, cos = |u_c| / U the coefficient is
  // C_N = 2 CL_max sin cos^2 + (CD_0 cos^2 + CD_90 sin^2) sin, and the strip's force per unit
  // chord and width, -sign(u_n) 1/2 rho U^2 C_N, is
  //   K = -1/2 rho (u_n / U) ((2 CL_max + CD_0) u_c^2 + CD_90 u_n^2)
  // (one square root, one division); its centre of pressure lies kappa c behind the pitch axis,
  // cop_slope alpha / pi + cop_offset of the chord from the leading edge of the flow (the
  // leading edge leads unless u_c > 0). Straight-line code: the strip loop below vectorises.
  const double kc = -0.5 * rho * (2.0 * CL_max + CD_0), kn = -0.5 * rho * CD_90;
  const double ks = cop_slope / kPi;
  const auto normal_factor = [kc, kn](double uc, double un) {
    const double uc2 = uc * uc, un2 = un * un;
    const double U = std::sqrt(uc2 + un2);
    return un / (U > 0.0 ? U : 1.0) * (kc * uc2 + kn * un2);  // u = 0: K = 0
  };
  const auto behind_axis = [this, ks](double uc, double un) {
    const double cop = ks * quadrant_angle(std::fabs(un), std::fabs(uc)) + cop_offset;
    return uc <= 0.0 ? cop : 1.0 - cop;
  };
  // Without the body's motion every strip moves at r (v_c, v_n): K = K_tr r^2 and kappa is the
  // same along the span, so the force F = sum f_i, its first moments along the span and the
  // chord, T_s = sum r_i f_i and T_c = sum kappa c_i f_i, factor into the planform moments.
  // T_c is also the force's moment about the pitch axis.
  const double K_tr = normal_factor(v_c, v_n), kappa = behind_axis(v_c, v_n);
  double F_tr = K_tr * S21, T_s = K_tr * S31, T_c = K_tr * kappa * S22;
  // the body's velocity at the wing root (zero at rest)
  const Vector3d u0 = body ? Vector3d(body->vel + body->omega.cross(root)) : Vector3d::Zero();
  if (body) {
    // A moving body adds the root's velocity u0 = v + w_b x root to every strip, so the strip
    // velocity u0 + r v is no longer proportional to r: angle of attack, C_N and the centre of
    // pressure vary along the span, and the strips are summed one by one, their forces and
    // centres of pressure first (the loop vectorises), then the sums in strip order.
    const double u0c = u0.dot(f.c), u0n = u0.dot(f.n);
    const int n = n_strips;
    double fs[kMaxStrips], ys[kMaxStrips];  // strip force and its centre of pressure behind the axis
    for (int i = 0; i < n; ++i) {
      const double uc = u0c + r[i] * v_c, un = u0n + r[i] * v_n;
      fs[i] = normal_factor(uc, un) * c[i] * dr;
      ys[i] = behind_axis(uc, un) * c[i];
    }
    F_tr = T_s = T_c = 0.0;
    for (int i = 0; i < n; ++i) {
      F_tr += fs[i];
      T_s += r[i] * fs[i];
      T_c += ys[i] * fs[i];
    }
  }

  // rotational damping: pressure 1/2 rho C_rd (w_s y)|w_s y| over the chord y in [0, c];
  // strip force q c^3/3 dr at y = 3c/4, moment q c^4/4 dr
  const double q_rd = -0.5 * rho * C_rd * w_s * std::fabs(w_s);
  const double F_rd = q_rd * S03 / 3.0;

  // Added mass (flat plate, semi-chord c/2, mid-chord c/2 behind the axis). A strip's added
  // mass m_a = pi rho (c/2)^2 dr moves with the normal velocity W = w0 + r v_n + (c/2) w_s of
  // its mid-chord point (w0 = u0 . n from the body's motion); the potential-flow impulse is
  // m_a W n, and its force -d(m_a W n)/dt = -m_a (dW/dt n + W dn/dt) with dn/dt = w x n. Over
  // a periodic wingbeat it averages to zero. The normal-only form (full_added_mass false)
  // keeps -m_a dW/dt n. Both act at mid-chord; the in-plane part W dn/dt has no moment about
  // the pitch axis. Couple of the pitch rotation: -pi rho (c/2)^4/8 (dw_s s + w_s ds/dt) dr.
  // The Munk moment of the impulse is left out: the steady pitching moment is in the
  // measured centre of pressure.
  const Vector3d dn = f.omega.cross(f.n);
  const double W1 = dn.dot(v) + f.n.dot(a);  // d/dt of the unit-radius normal velocity
  double w0 = 0.0, dw0 = 0.0;
  if (body) {  // u0 turns with the body and changes with its angular acceleration
    w0 = u0.dot(f.n);
    dw0 = (body->omega.cross(u0) + body->alpha.cross(root)).dot(f.n) + u0.dot(dn);
  }
  const double pr = kPi * rho;
  const double kf = full_added_mass ? 1.0 : 0.0;
  // along n: sums of m_a dW/dt, and their moments r and c/2 along span and chord
  const double An = -pr / 4.0 * (dw0 * S02 + W1 * S12 + 0.5 * dw_s * S03);
  const double An_s = -pr / 4.0 * (dw0 * S12 + W1 * S22 + 0.5 * dw_s * S13);
  const double An_c = -pr / 8.0 * (dw0 * S03 + W1 * S13 + 0.5 * dw_s * S04);
  // along dn/dt: sums of m_a W (zero in the normal-only form)
  const double Ae = -kf * pr / 4.0 * (w0 * S02 + v_n * S12 + 0.5 * w_s * S03);
  const double Ae_s = -kf * pr / 4.0 * (w0 * S12 + v_n * S22 + 0.5 * w_s * S13);
  const double Ae_c = -kf * pr / 8.0 * (w0 * S03 + v_n * S13 + 0.5 * w_s * S04);
  const double I_a = pr / 128.0 * S04;
  const double C_am = -I_a * dw_s;
  const Vector3d couple = C_am * f.s - kf * I_a * w_s * f.omega.cross(f.s);

  // normal force and its moments along span and chord (translational, damping, added mass)
  const double Fn = F_tr + F_rd + An;
  const double Fn_s = T_s + q_rd * S13 / 3.0 + An_s;
  const double Fn_c = T_c + 0.75 * q_rd * S04 / 3.0 + An_c;

  // a force F along a direction e spread over the wing acts about the CM as arm x e, with
  // arm = root F + s (its span moment) + c (its chord moment)
  const Vector3d arm_n = root * Fn + f.s * Fn_s + f.c * Fn_c;
  const Vector3d arm_e = root * Ae + f.s * Ae_s + f.c * Ae_c;

  WingLoads out;
  out.force = Fn * f.n + Ae * dn;
  out.torque = arm_n.cross(f.n) + arm_e.cross(dn) + couple;
  out.translational_moment = T_c;
  out.damping_moment = q_rd * S04 / 4.0;
  out.added_mass_moment = An_c + C_am;
  out.hinge_moment = out.translational_moment + out.damping_moment + out.added_mass_moment;
  out.roll_from_lift = f.n.z() * arm_n.y() + dn.z() * arm_e.y();
  if (per_ddpsi) {  // d/d(ddpsi): dw_s/dt grows by ddpsi (and dW/dt by (c/2) ddpsi)
    WingLoads d;
    const double F1 = -pr / 8.0 * S03, C1 = -pr / 128.0 * S04;
    d.force = F1 * f.n;
    const Vector3d arm = root * F1 + f.s * (-pr / 8.0 * S13) + f.c * (-pr / 16.0 * S04);
    d.torque = arm.cross(f.n) + C1 * f.s;
    d.added_mass_moment = -pr / 16.0 * S04 + C1;
    d.hinge_moment = d.added_mass_moment;
    d.roll_from_lift = f.n.z() * arm.y();
    *per_ddpsi = d;
  }
  return out;
}

double BladeElementWing::pitch_acceleration(const WingKinematics& k, double psi, double dpsi,
                                            double k_h, const BodyMotion* body) const {
  if (body && !body->moving()) body = nullptr;
  return solve_pitch(k, psi, dpsi, k_h, loads(k, psi, dpsi, 0.0, nullptr, body), body);
}

WingLoads BladeElementWing::loads_with_pitch_acceleration(const WingKinematics& k, double psi, double dpsi,
                                                          double k_h, double* ddpsi, const BodyMotion* body) const {
  if (body && !body->moving()) body = nullptr;
  WingLoads d;
  WingLoads l = loads(k, psi, dpsi, 0.0, &d, body);
  const double dd = solve_pitch(k, psi, dpsi, k_h, l, body);
  l.add_scaled(d, dd);
  if (ddpsi) *ddpsi = dd;
  return l;
}

double BladeElementWing::solve_pitch(const WingKinematics& k, double psi, double dpsi, double k_h,
                                     const WingLoads& l, const BodyMotion* body) const {
  const WingFrame f = frame(k, psi, dpsi, 0.0, body);
  // Euler's equation for the wing about its root, span component, in wing axes (s, c, n):
  //   M_s = I_ss dw_s + I_sc dw_c + (I_nn - I_cc) w_c w_n - I_sc w_s w_n,  I_nn - I_cc = I_ss
  // (flat plate). dw_s = ddpsi + domega_sd . s; dw_c has no ddpsi.
  const double w_s = f.omega.dot(f.s), w_c = f.omega.dot(f.c), w_n = f.omega.dot(f.n);
  const double dw_s0 = f.domega.dot(f.s), dw_c = f.domega.dot(f.c);
  double inertial = I_ss * dw_s0 + I_sc * dw_c + I_ss * w_c * w_n - I_sc * w_s * w_n;
  if (body) {
    // about a root accelerating at a_root, in gravity g, Euler's equation gains
    // (M1 x (a_root - g)) . s = M_y (a_root - g) . n
    const Vector3d root(0.0, root_offset, root_z);
    const Vector3d a_root = body->specific_force + body->alpha.cross(root) + body->omega.cross(body->omega.cross(root));
    inertial += M_y * a_root.dot(f.n);
  }
  return (l.hinge_moment - k_h * psi - inertial) / (I_ss + I_am);
}

}  // namespace wriggle
