// The WingAeroStrokeAveraged variable table. Defaults of the eq. (6) constants are the fit
// in calibration.hpp (python -m wriggle.calibrate writes it).
#include "calibration.hpp"
#include "kinematic_inputs.hpp"
#include "stroke_averaged.hpp"

namespace wriggle {

const ModelInfo WingAeroStrokeAveraged::info = {
    "WingAeroStrokeAveraged",
    "Stroke-averaged linearised wing forces and torques, eq. (6) of Fuller, Whitney & Wood 2015, "
    "fitted to the quasi-steady blade-element model",
    "0.1.0",
    1.0,
    1e-4,
};

const VariableTable<WingAeroStrokeAveraged>& WingAeroStrokeAveraged::variables() {
  using M = WingAeroStrokeAveraged;
  static const VariableTable<M> table = [] {
    const char* fit = " [fit to WingAeroQuasiSteady, calibration.hpp]";
    VariableTable<M> t = {
        real("alpha_l", &M::alpha_l).parameter().start(kAlphaL).range(-1.0, 1.0).unit("N/rad")
            .describe(std::string("lift slope: f_l = alpha_l Phi - beta_l") + fit),
        real("beta_l", &M::beta_l).parameter().start(kBetaL).range(-1.0, 1.0).unit("N")
            .describe(std::string("lift offset") + fit),
        real("alpha_1", &M::alpha_1).parameter().start(kAlpha1).range(-1.0, 1.0).unit("N.m/rad2")
            .describe(std::string("roll: tau_c1 = (alpha_1 Phi - beta_1) Phi_delta") + fit),
        real("beta_1", &M::beta_1).parameter().start(kBeta1).range(-1.0, 1.0).unit("N.m/rad")
            .describe(std::string("roll offset") + fit),
        real("alpha_2", &M::alpha_2).parameter().start(kAlpha2).range(-1.0, 1.0).unit("N.m/rad2")
            .describe(std::string("pitch: tau_c2 = (alpha_2 Phi - beta_2) Phi_m") + fit),
        real("beta_2", &M::beta_2).parameter().start(kBeta2).range(-1.0, 1.0).unit("N.m/rad")
            .describe(std::string("pitch offset") + fit),
        real("max_step", &M::max_step).parameter().start(1e-4).range(1e-7, 1.0).unit("s")
            .describe("internal step limit (the model is algebraic; kept for the common interface)"),
    };
    append_kinematic_inputs(t);
    const std::vector<std::string> cyc = {"Phi", "Phi_delta", "Phi_m"};
    t.push_back(real("force_x", &M::force_x).output().unit("N").describe("0: eq. (6) has no lateral force"));
    t.push_back(real("force_y", &M::force_y).output().unit("N").describe("0: eq. (6) has no lateral force"));
    t.push_back(real("force_z", &M::force_z).output().unit("N").feedthrough({"Phi"})
                    .describe("stroke-averaged lift f_l, body z"));
    t.push_back(real("torque_x", &M::torque_x).output().unit("N.m").feedthrough({"Phi", "Phi_delta"})
                    .describe("stroke-averaged roll torque tau_c1 about the CM"));
    t.push_back(real("torque_y", &M::torque_y).output().unit("N.m").feedthrough({"Phi", "Phi_m"})
                    .describe("stroke-averaged pitch torque tau_c2 about the CM"));
    t.push_back(real("torque_z", &M::torque_z).output().unit("N.m").describe("0: no yaw torque in eq. (6)"));
    t.push_back(real("lift", &M::lift).output().unit("N").feedthrough({"Phi"}).describe("f_l (= force_z)"));
    return t;
  }();
  return table;
}

}  // namespace wriggle
