#include "rigid_body.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "integrators.hpp"
#include "random.hpp"

namespace wriggle {

namespace {

using Eigen::Map;
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

double wrap_pi(double a) { return std::remainder(a, 2.0 * kPi); }

// Eigen stores quaternions as (x, y, z, w); the state keeps (w, x, y, z) in x[0..3].
Quaterniond quat_of(const double* s) { return Quaterniond(s[0], s[1], s[2], s[3]); }

}  // namespace

std::string RigidBody::initialize() {
  // Principal moments of a real body obey the triangle inequality; J = I (the kinematic
  // model of the paper's Sec. II) does too.
  if (J1 > J2 + J3 || J2 > J1 + J3 || J3 > J1 + J2)
    return "inertia (J1, J2, J3) = (" + std::to_string(J1) + ", " + std::to_string(J2) + ", " +
           std::to_string(J3) + ") kg m^2 violates the triangle inequality of principal moments";
  const Quaterniond q = Eigen::AngleAxisd(yaw0, Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(pitch0, Vector3d::UnitY()) *
                        Eigen::AngleAxisd(roll0, Vector3d::UnitX());
  x = {q.w(), q.x(), q.y(), q.z(), omega0_x, omega0_y, omega0_z,
       vel0_x, vel0_y, vel0_z, pos0_x, pos0_y, pos0_z};
  yaw = yaw0;  // seeds the unwrapping: yaw continues from the initial value, whatever its turn
  // the disturbance starts in its stationary distribution
  rng = 0x6a09e667f3bcc909ULL ^ static_cast<std::uint64_t>(disturbance_seed);
  disturbance_x = disturbance_torque_std * standard_normal(rng);
  disturbance_y = disturbance_torque_std * standard_normal(rng);
  disturbance_z = disturbance_torque_std * standard_normal(rng);
  update_outputs();
  set_accelerations(false);  // a function of the state: the start's inputs are not loads yet
  return {};
}

std::string RigidBody::on_restore() {
  if (!all_finite(x.data(), x.size())) return "the body's state is not finite";
  const double n2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
  // every step renormalises q; a saved one is a unit quaternion to rounding
  if (std::fabs(n2 - 1.0) > 1e-9) return "the attitude quaternion is not of unit length";
  return {};
}

void RigidBody::derivative(const double* s, double* ds, bool loads) const {
  const Quaterniond q = quat_of(s);
  const Map<const Vector3d> w(&s[4]);
  const Map<const Vector3d> v(&s[7]);
  const Vector3d J(J1, J2, J3);
  const Vector3d r_w(r_w_x, r_w_y, r_w_z);
  const Matrix3d R = q.toRotationMatrix();  // v_world = R v_body (unnormalised q within RK4 is
                                            // tolerated: toRotationMatrix assumes unit q, and
                                            // the drift within one step is O(h^5))

  // eq. (8): stroke-averaged wing drag at the wing-pair midpoint, and its moment about the CM
  const Vector3d f_d = -b_w * (v + w.cross(r_w));
  const Vector3d tau_d = r_w.cross(f_d);
  const Vector3d gravity_body = R.transpose() * Vector3d(0.0, 0.0, -m * g);

  const Vector3d f_in = loads ? Vector3d(force_x, force_y, force_z) : Vector3d::Zero();
  const Vector3d t_in = loads ? Vector3d(torque_x, torque_y, torque_z) : Vector3d::Zero();
  const Vector3d f = f_in + f_d + gravity_body;
  // flapping counter-torque: the wings' stroke-averaged drag resists body yaw, -c w_z (0 in the paper)
  // and the paper's simulation feedback torque tau_c = -k_d w (Sec. V-B; 0 unless a system sets it)
  const Vector3d tau = Vector3d(t_in.x() + disturbance_x + disturbance_bias_x, t_in.y() + disturbance_y + disturbance_bias_y,
                                t_in.z() + disturbance_z + disturbance_bias_z - yaw_damping * w.z()) + tau_d - k_d * w;

  // eq. (3): J dw/dt = tau - w x (J w);  eq. (7): m dv/dt = f - w x (m v)
  const Vector3d dw = (tau - w.cross(J.cwiseProduct(w))).cwiseQuotient(J);
  const Vector3d dv = f / m - w.cross(v);
  const Vector3d dp = R * v;
  // attitude: dq/dt = 1/2 q (0, w)
  const Quaterniond qw(0.0, w.x(), w.y(), w.z());
  const Quaterniond dq = q * qw;

  const double out[13] = {0.5 * dq.w(), 0.5 * dq.x(), 0.5 * dq.y(), 0.5 * dq.z(), dw.x(), dw.y(), dw.z(),
                          dv.x(), dv.y(), dv.z(), dp.x(), dp.y(), dp.z()};
  std::copy(out, out + 13, ds);
}

std::string RigidBody::step(double, double h) {
  if (disturbance_torque_std > 0.0) {
    // Ornstein-Uhlenbeck torque per axis, exact over the step and held during it:
    // tau <- a tau + std sqrt(1 - a^2) N(0, 1), a = exp(-h / time constant)
    const double a = std::exp(-h / disturbance_time_constant), b = disturbance_torque_std * std::sqrt(1.0 - a * a);
    disturbance_x = a * disturbance_x + b * standard_normal(rng);
    disturbance_y = a * disturbance_y + b * standard_normal(rng);
    disturbance_z = a * disturbance_z + b * standard_normal(rng);
  }
  rk4_step<13>(x.data(), 0.0, h, [this](double, const double* s, double* ds) { derivative(s, ds); });

  const double n = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3]);
  if (!std::isfinite(n) || n == 0.0) return "rigid-body state is no longer finite";
  for (int i = 0; i < 4; ++i) x[i] /= n;
  for (double xi : x)
    if (!std::isfinite(xi)) return "rigid-body state is no longer finite";
  update_outputs();
  set_accelerations(true);
  return {};
}

void RigidBody::set_accelerations(bool loads) {
  double ds[13];
  derivative(x.data(), ds, loads);
  domega_x = ds[4]; domega_y = ds[5]; domega_z = ds[6];
  // dv/dt = f/m - w x v with f the loads, the drag and gravity: the loads and the drag per unit mass
  const Quaterniond q = quat_of(x.data());
  const Vector3d w(x[4], x[5], x[6]), v(x[7], x[8], x[9]);
  const Vector3d gravity_body = q.toRotationMatrix().transpose() * Vector3d(0.0, 0.0, -g);
  const Vector3d f_s = Vector3d(ds[7], ds[8], ds[9]) + w.cross(v) - gravity_body;
  specific_force_x = f_s.x(); specific_force_y = f_s.y(); specific_force_z = f_s.z();
}

void RigidBody::update_outputs() {
  const Matrix3d R = quat_of(x.data()).toRotationMatrix();
  roll = std::atan2(R(2, 1), R(2, 2));
  pitch = std::asin(std::fmax(-1.0, std::fmin(1.0, -R(2, 0))));
  // Unwrap: the new yaw is the previous one plus the wrapped change. Valid while yaw changes
  // by less than pi per internal step, i.e. |yaw rate| < pi / max_step (31 000 rad/s at 0.1 ms).
  const double yaw_wrapped = std::atan2(R(1, 0), R(0, 0));
  yaw += wrap_pi(yaw_wrapped - yaw);

  omega_x = x[4]; omega_y = x[5]; omega_z = x[6];
  vel_x = x[7]; vel_y = x[8]; vel_z = x[9];
  pos_x = x[10]; pos_y = x[11]; pos_z = x[12];
  q_w = x[0]; q_x = x[1]; q_y = x[2]; q_z = x[3];
  // eq. (4), third row
  yaw_rate = (std::sin(roll) * omega_y + std::cos(roll) * omega_z) / std::cos(pitch);
}

}  // namespace wriggle
