// Placeholder until the first calibration run (python -m wriggle.calibrate) writes this file.
#pragma once
namespace wriggle {
constexpr double kRotationalDampingDefault = 5.0;
constexpr double kHingeStiffnessDefault = 8e-6;
constexpr double kQuasiSteadyMaxStepDefault = 1e-4;
constexpr int kStripsDefault = 20;
constexpr double kPhi0 = 0.65;
constexpr double kAlphaL = 1e-3, kBetaL = 0.0, kAlpha1 = 0.0, kBeta1 = 0.0, kAlpha2 = 0.0, kBeta2 = 0.0;
}  // namespace wriggle
