// Written by `wriggle calibrate --write-source fmus/wing_aero` (python/wriggle/calibrate.py); do not edit by hand.
// The calibration of the wing aerodynamics: report in calibration.md next to this file.
#pragma once
namespace wriggle {
// flexure hinge stiffness: peak passive pitch at hover = 52.5 deg (N m/rad)
constexpr double kHingeStiffnessDefault = 4.369008372074496e-06;
// hover stroke amplitude at 120 Hz: cycle-averaged lift = m g (rad)
constexpr double kPhi0 = 0.6495590710040767;
// eq. (6) constants fitted to the quasi-steady model (N/rad, N, N m/rad^2, N m/rad)
constexpr double kAlphaL = 0.0029367821983583508;
constexpr double kBetaL = 0.0011130035165069605;
constexpr double kAlpha1 = 1.4400893545927641e-05;
constexpr double kBeta1 = -4.233110298929419e-06;
constexpr double kAlpha2 = -2.298534494720685e-05;
constexpr double kBeta2 = -8.055108861280018e-06;
// flapping counter-torque at hover: yaw damping of the quasi-steady wings (N m s/rad); an
// estimate for RigidBody.yaw_damping, which is 0 in the paper's model
constexpr double kYawDampingFlapping = 8.401111567079041e-08;
// body-motion derivatives of the cycle-mean wing loads at hover, the quasi-steady wings feeling
// the body (WingAeroStrokeAveraged's damping; load += derivative * motion)
constexpr double kD_dfx_dvx = -0.0005777576799098168;  // d force_x / d vel_x, N s/m
constexpr double kD_dfx_dwy = -2.731785154335253e-06;  // d force_x / d omega_y, N s/rad
constexpr double kD_dty_dvx = -2.6424262133227115e-06;  // d torque_y / d vel_x, N s
constexpr double kD_dty_dwy = -1.7854762117010647e-08;  // d torque_y / d omega_y, N m s/rad
constexpr double kD_dfy_dvy = -9.251931879272693e-05;  // d force_y / d vel_y, N s/m
constexpr double kD_dfy_dwx = -7.953376293541009e-08;  // d force_y / d omega_x, N s/rad
constexpr double kD_dtx_dvy = 5.973465529597801e-07;  // d torque_x / d vel_y, N s
constexpr double kD_dtx_dwx = -2.639259386479391e-08;  // d torque_x / d omega_x, N m s/rad
constexpr double kD_dfz_dvz = -0.00020693463356528344;  // d force_z / d vel_z, N s/m
constexpr double kD_dtz_dwz = -8.401111567079041e-08;  // d torque_z / d omega_z, N m s/rad
}  // namespace wriggle
