// Written by `python -m wriggle.calibrate` (python/wriggle/calibrate.py); do not edit by hand.
// The calibration of the wing aerodynamics: report in calibration.md next to this file.
#pragma once
namespace wriggle {
// flexure hinge stiffness: peak passive pitch at hover = 52.5 deg (N m/rad)
constexpr double kHingeStiffnessDefault = 6.127647775205101e-06;
// hover stroke amplitude at 120 Hz: cycle-averaged lift = m g (rad)
constexpr double kPhi0 = 0.5255044629997911;
// eq. (6) constants fitted to the quasi-steady model (N/rad, N, N m/rad^2, N m/rad)
constexpr double kAlphaL = 0.0027583192635771085;
constexpr double kBetaL = 0.0006548990833880677;
constexpr double kAlpha1 = 7.834957671414556e-06;
constexpr double kBeta1 = -9.365954027588663e-06;
constexpr double kAlpha2 = -2.3065562610332986e-05;
constexpr double kBeta2 = -4.5901371068626455e-06;
// flapping counter-torque at hover: yaw damping of the quasi-steady wings (N m s/rad); an
// estimate for RigidBody.yaw_damping, which is 0 in the paper's model
constexpr double kYawDampingFlapping = 7.330200377028736e-08;
// body-motion derivatives of the cycle-mean wing loads at hover, the quasi-steady wings feeling
// the body (WingAeroStrokeAveraged's damping; load += derivative * motion)
constexpr double kD_dfx_dvx = -0.0004985594347053063;  // d force_x / d vel_x, N s/m
constexpr double kD_dfx_dwy = -2.513624200581016e-06;  // d force_x / d omega_y, N s/rad
constexpr double kD_dty_dvx = -1.957496465791807e-06;  // d torque_y / d vel_x, N s
constexpr double kD_dty_dwy = -1.4196617528432967e-08;  // d torque_y / d omega_y, N m s/rad
constexpr double kD_dfy_dvy = -4.656801149180255e-05;  // d force_y / d vel_y, N s/m
constexpr double kD_dfy_dwx = 2.634739413776015e-07;  // d force_y / d omega_x, N s/rad
constexpr double kD_dtx_dvy = 8.695750708108711e-07;  // d torque_x / d vel_y, N s
constexpr double kD_dtx_dwx = -2.547982602216837e-08;  // d torque_x / d omega_x, N m s/rad
constexpr double kD_dfz_dvz = -0.00015206611675142913;  // d force_z / d vel_z, N s/m
constexpr double kD_dtz_dwz = -7.330200377028736e-08;  // d torque_z / d omega_z, N m s/rad
}  // namespace wriggle
