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
constexpr double kYawDampingFlapping = 6.458517354628474e-08;
}  // namespace wriggle
