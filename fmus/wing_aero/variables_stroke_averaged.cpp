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
    const char* fit = " [fit to WingAeroQuasiSteady, calibration.md]";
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
    // the wings' damping of the body's motion: load += derivative x motion, at hover
    const char* dfit = " [fit: the quasi-steady wings feeling the body, calibration.md; 0 = still air]";
    auto damping = [&](const char* name, double M::*m, double v, const char* unit, const char* what) {
      t.push_back(real(name, m).parameter().start(v).range(-1.0, 1.0).unit(unit)
                      .describe(std::string(what) + dfit));
    };
    damping("dfx_dvx", &M::dfx_dvx, kD_dfx_dvx, "N.s/m", "d force_x / d vel_x: fore-aft drag of the flapping wings");
    damping("dfx_dwy", &M::dfx_dwy, kD_dfx_dwy, "N.s/rad", "d force_x / d omega_y");
    damping("dty_dvx", &M::dty_dvx, kD_dty_dvx, "N.s", "d torque_y / d vel_x: the drag's pitch moment");
    damping("dty_dwy", &M::dty_dwy, kD_dty_dwy, "N.m.s/rad", "d torque_y / d omega_y: pitch damping");
    damping("dfy_dvy", &M::dfy_dvy, kD_dfy_dvy, "N.s/m", "d force_y / d vel_y: side drag");
    damping("dfy_dwx", &M::dfy_dwx, kD_dfy_dwx, "N.s/rad", "d force_y / d omega_x");
    damping("dtx_dvy", &M::dtx_dvy, kD_dtx_dvy, "N.s", "d torque_x / d vel_y: the side drag's roll moment");
    damping("dtx_dwx", &M::dtx_dwx, kD_dtx_dwx, "N.m.s/rad", "d torque_x / d omega_x: roll damping");
    damping("dfz_dvz", &M::dfz_dvz, kD_dfz_dvz, "N.s/m", "d force_z / d vel_z: heave damping");
    damping("dtz_dwz", &M::dtz_dwz, kD_dtz_dwz, "N.m.s/rad", "d torque_z / d omega_z: the flapping counter-torque");
    append_kinematic_inputs(t);
    const std::vector<std::string> cyc = {"Phi", "Phi_delta", "Phi_m"};
    t.push_back(real("force_x", &M::force_x).output().unit("N").feedthrough({"vel_x", "omega_y"})
                    .describe("fore-aft damping force (eq. (6) has no lateral force)"));
    t.push_back(real("force_y", &M::force_y).output().unit("N").feedthrough({"vel_y", "omega_x"})
                    .describe("side damping force (eq. (6) has no lateral force)"));
    t.push_back(real("force_z", &M::force_z).output().unit("N").feedthrough({"Phi", "vel_z"})
                    .describe("stroke-averaged lift f_l plus heave damping, body z"));
    t.push_back(real("torque_x", &M::torque_x).output().unit("N.m").feedthrough({"Phi", "Phi_delta", "vel_y", "omega_x"})
                    .describe("stroke-averaged roll torque tau_c1 about the CM, plus roll damping"));
    t.push_back(real("torque_y", &M::torque_y).output().unit("N.m").feedthrough({"Phi", "Phi_m", "vel_x", "omega_y"})
                    .describe("stroke-averaged pitch torque tau_c2 about the CM, plus pitch damping"));
    t.push_back(real("torque_z", &M::torque_z).output().unit("N.m").feedthrough({"omega_z"})
                    .describe("the flapping counter-torque (no yaw torque in eq. (6))"));
    t.push_back(real("lift", &M::lift).output().unit("N").feedthrough({"Phi", "vel_z"}).describe("(= force_z)"));
    append_body_motion_inputs(t);
    append_body_acceleration_inputs(t, false);
    return t;
  }();
  return table;
}

}  // namespace wriggle
