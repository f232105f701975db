#include "blade_element.hpp"

#include <Eigen/Geometry>
#include <cmath>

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

WingFrame frame(const WingKinematics& k, double psi, double dpsi, double ddpsi) {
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
  double int_c3 = 0.0, int_rc2 = 0.0, am = 0.0;
  for (int i = 0; i < n_strips; ++i) {
    r[i] = (i + 0.5) * dr;
    c[i] = chord_at(r[i]);
    area += c[i] * dr;
    int_c3 += c[i] * c[i] * c[i] * dr;
    int_rc2 += r[i] * c[i] * c[i] * dr;
    const double a = 0.5 * c[i], y_h = 0.5 * c[i];  // semi-chord; mid-chord behind the axis
    am += (kPi * rho * a * a * y_h * y_h + kPi * rho * a * a * a * a / 8.0) * dr;
  }
  const double sigma = mass / area;  // areal density
  I_ss = sigma * int_c3 / 3.0;       // int y^2 dm, y in [0, c]
  I_sc = -sigma * int_rc2 / 2.0;     // -int r y dm
  I_am = am;
}

WingLoads BladeElementWing::loads(const WingKinematics& k, double psi, double dpsi, double ddpsi) const {
  const WingFrame f = frame(k, psi, dpsi, ddpsi);
  const Vector3d root(0.0, root_offset, root_z);
  const double w_s = f.omega.dot(f.s);
  const double dw_s = f.domega.dot(f.s);
  const Vector3d dn = f.omega.cross(f.n);
  WingLoads out;
  for (int i = 0; i < n_strips; ++i) {
    const double ci = c[i];
    const Vector3d rel = r[i] * f.s;
    const Vector3d axis_point = root + rel;
    const Vector3d v = f.omega_sd.cross(rel);
    const Vector3d a = f.domega_sd.cross(rel) + f.omega_sd.cross(v);
    const double v_c = v.dot(f.c), v_n = v.dot(f.n);

    // translational (quasi-steady) normal force at the centre of pressure
    const double V2 = v_c * v_c + v_n * v_n;
    const double alpha = std::atan2(std::fabs(v_n), std::fabs(v_c));  // 0 .. pi/2
    const double CL = CL_max * std::sin(2.0 * alpha);
    const double CD = 0.5 * (CD_90 + CD_0) - 0.5 * (CD_90 - CD_0) * std::cos(2.0 * alpha);
    const double CN = CL * std::cos(alpha) + CD * std::sin(alpha);
    const double F_tr = -std::copysign(1.0, v_n) * 0.5 * rho * V2 * CN * ci * dr;
    const double d_cp = (cop_slope * alpha / kPi + cop_offset) * ci;  // from the leading edge of the flow
    const double y_cp = v_c <= 0.0 ? d_cp : ci - d_cp;                // leading edge leads unless v_c > 0

    // rotational damping: pressure 1/2 rho C_rd (w_s y)|w_s y| over the chord y in [0, c]
    const double q_rd = -0.5 * rho * C_rd * w_s * std::fabs(w_s);
    const double F_rd = q_rd * ci * ci * ci / 3.0 * dr;     // int y|y| dy
    const double M_rd = q_rd * ci * ci * ci * ci / 4.0 * dr; // int y^2|y| dy; acts at y = 3c/4

    // added mass of the strip (flat plate, semi-chord a, mid-chord y_h behind the axis):
    // normal force -pi rho a^2 dW/dt at mid-chord, and couple -pi rho a^4 / 8 dw_s/dt
    const double ah = 0.5 * ci, y_h = 0.5 * ci;
    const double dW = dn.dot(v) + f.n.dot(a) + y_h * dw_s;
    const double F_am = -kPi * rho * ah * ah * dW * dr;
    const double C_am = -kPi * rho * ah * ah * ah * ah / 8.0 * dw_s * dr;

    out.force += (F_tr + F_rd + F_am) * f.n;
    out.roll_from_lift += ((axis_point + y_cp * f.c).y() * F_tr + (axis_point + 0.75 * ci * f.c).y() * F_rd +
                           (axis_point + y_h * f.c).y() * F_am) * f.n.z();
    out.torque += (axis_point + y_cp * f.c).cross(F_tr * f.n) +
                  (axis_point + 0.75 * ci * f.c).cross(F_rd * f.n) +
                  (axis_point + y_h * f.c).cross(F_am * f.n) + C_am * f.s;
    out.translational_moment += y_cp * F_tr;
    out.damping_moment += M_rd;
    out.added_mass_moment += y_h * F_am + C_am;
  }
  out.hinge_moment = out.translational_moment + out.damping_moment + out.added_mass_moment;
  return out;
}

double BladeElementWing::pitch_acceleration(const WingKinematics& k, double psi, double dpsi,
                                            double k_h) const {
  const WingFrame f = frame(k, psi, dpsi, 0.0);
  const WingLoads l = loads(k, psi, dpsi, 0.0);
  // Euler's equation for the wing about its root, span component, in wing axes (s, c, n):
  //   M_s = I_ss dw_s + I_sc dw_c + (I_nn - I_cc) w_c w_n - I_sc w_s w_n,  I_nn - I_cc = I_ss
  // (flat plate). dw_s = ddpsi + domega_sd . s; dw_c has no ddpsi.
  const double w_s = f.omega.dot(f.s), w_c = f.omega.dot(f.c), w_n = f.omega.dot(f.n);
  const double dw_s0 = f.domega.dot(f.s), dw_c = f.domega.dot(f.c);
  const double inertial = I_ss * dw_s0 + I_sc * dw_c + I_ss * w_c * w_n - I_sc * w_s * w_n;
  return (l.hinge_moment - k_h * psi - inertial) / (I_ss + I_am);
}

}  // namespace wriggle
