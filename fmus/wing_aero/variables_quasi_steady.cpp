// The WingAeroQuasiSteady variable table: every parameter's one home, with unit and source.
// Value references are positions in this table: append new variables at the end only.
#include "calibration.hpp"
#include "kinematic_inputs.hpp"
#include "quasi_steady.hpp"

namespace wriggle {

const ModelInfo WingAeroQuasiSteady::info = {
    "WingAeroQuasiSteady",
    "Quasi-steady blade-element aerodynamics of both flapping wings with passive pitch rotation on "
    "flexure hinges (Whitney & Wood 2010); forces and torques about the body CM",
    "0.1.0",
    0.1,   // default stop time (s): 12 wingbeats
    1e-4,  // default communication step (s)
};

const VariableTable<WingAeroQuasiSteady>& WingAeroQuasiSteady::variables() {
  using M = WingAeroQuasiSteady;
  static const VariableTable<M> table = [] {
    VariableTable<M> t = {
        real("wing_length", &M::wing_length).parameter().start(15e-3).range(1e-4, 1.0).unit("m")
            .describe("wing length R, root to tip [src: Fuller's simulator 15.24 mm, other codes 15.0 mm]"),
        real("mean_chord", &M::mean_chord).parameter().start(3.5e-3).range(1e-5, 1.0).unit("m")
            .describe("mean chord; elliptical planform of area R * mean_chord [src: 3.46 mm, area 55 mm^2; "
                      "planform est]"),
        real("root_offset", &M::root_offset).parameter().start(1.5e-3).range(0.0, 1.0).unit("m")
            .describe("lateral distance of each wing root from the body axis [est: 1-2 mm]"),
        real("root_z", &M::root_z).parameter().start(7e-3).range(-1.0, 1.0).unit("m")
            .describe("height of the wing roots above the CM; bind to RigidBody.r_w_z [paper, Table I]"),
        real("wing_mass", &M::wing_mass).parameter().start(0.75e-6).range(1e-9, 1e-2).unit("kg")
            .describe("mass of one wing: wing_spar_fraction of it on the leading-edge spar, the rest "
                      "uniform over the planform; sets the pitch inertia [src/est: 0.5-1.0 mg]"),
        real("rho", &M::rho).parameter().start(1.225).range(0.0, 100.0).unit("kg/m3")
            .describe("air density [sea-level standard atmosphere]"),
        real("CL_max", &M::CL_max).parameter().start(1.8).range(0.0, 10.0)
            .describe("C_L = CL_max sin(2 alpha) [src: Dickinson et al. 1999]"),
        real("CD_0", &M::CD_0).parameter().start(0.4).range(0.0, 10.0)
            .describe("drag coefficient at alpha = 0 [src: Dickinson et al. 1999]"),
        real("CD_90", &M::CD_90).parameter().start(3.4).range(0.0, 10.0)
            .describe("drag coefficient at alpha = 90 deg [src: Dickinson et al. 1999]"),
        real("cop_slope", &M::cop_slope).parameter().start(0.82).range(0.0, 2.0)
            .describe("centre of pressure d_cp / c = cop_slope |alpha| / pi + cop_offset [src: Whitney & Wood 2010]"),
        real("cop_offset", &M::cop_offset).parameter().start(0.05).range(0.0, 1.0)
            .describe("centre of pressure offset from the leading edge, fraction of chord [src: Whitney & Wood 2010]"),
        real("C_rd", &M::C_rd).parameter().start(5.0).range(0.0, 20.0)
            .describe("rotational damping coefficient [src: 2-5, disputed; est: 5, the upper end, see README]"),
        real("hinge_stiffness", &M::hinge_stiffness).parameter().start(kHingeStiffnessDefault).range(1e-9, 1e-2)
            .unit("N.m/rad")
            .describe("flexure hinge stiffness k_h [est: 2e-6 to 1.5e-5; tuned so peak passive pitch at "
                      "hover is in 45-60 deg, see README]"),
        real("psi0_left", &M::psi0_left).parameter().start(0.0).range(-1.6, 1.6).unit("rad")
            .describe("initial pitch angle of the left wing (0: vertical)"),
        real("psi0_right", &M::psi0_right).parameter().start(0.0).range(-1.6, 1.6).unit("rad")
            .describe("initial pitch angle of the right wing (0: vertical)"),
        real("dpsi0_left", &M::dpsi0_left).parameter().start(0.0).range(-1e4, 1e4).unit("rad/s")
            .describe("initial pitch rate of the left wing (0: at rest; a periodic start takes the settled wingbeat's)"),
        real("dpsi0_right", &M::dpsi0_right).parameter().start(0.0).range(-1e4, 1e4).unit("rad/s")
            .describe("initial pitch rate of the right wing (0: at rest; a periodic start takes the settled wingbeat's)"),
        real("max_step", &M::max_step).parameter().start(1e-4).range(1e-7, 1e-3).unit("s")
            .describe("internal RK4 step limit for the passive pitch dynamics [convergence study, README]"),
        integer("n_strips", &M::n_strips).parameter().start(20).range(1, 400)
            .describe("number of spanwise blade elements [convergence study, README]"),
    };
    append_kinematic_inputs(t);
    // A wing's own outputs depend on its own kinematics and the body's motion; the sums on both.
    auto kin = kinematic_input_names();
    std::vector<std::string> own[2];
    for (const auto& n : kin) own[n.size() > 5 && n.compare(n.size() - 5, 5, "_left") == 0 ? 0 : 1].push_back(n);
    for (const auto& n : body_motion_input_names()) {
      kin.push_back(n);
      own[0].push_back(n);
      own[1].push_back(n);
    }
    enum Deps { kNone, kBoth, kLeft, kRight };
    auto out = [&](const char* name, double M::*m, const char* unit, const char* what, int deps) {
      auto v = real(name, m).output().describe(what);
      if (*unit) v = v.unit(unit);
      if (deps == kBoth) v = v.feedthrough(kin);
      if (deps == kLeft) v = v.feedthrough(own[0]);
      if (deps == kRight) v = v.feedthrough(own[1]);
      t.push_back(v);
    };
    out("force_x", &M::force_x, "N", "force of both wings on the body, body x (aerodynamic; with wing_inertia "
        "included, plus the inertial reaction)", kBoth);
    out("force_y", &M::force_y, "N", "force of both wings on the body, body y (as force_x)", kBoth);
    out("force_z", &M::force_z, "N", "force of both wings on the body, body z (as force_x)", kBoth);
    out("torque_x", &M::torque_x, "N.m", "torque of both wings about the CM, body x (roll; as force_x)", kBoth);
    out("torque_y", &M::torque_y, "N.m", "torque of both wings about the CM, body y (pitch; as force_x)", kBoth);
    out("torque_z", &M::torque_z, "N.m", "torque of both wings about the CM, body z (yaw; as force_x)", kBoth);
    out("lift", &M::lift, "N", "aerodynamic lift: body-z aerodynamic force of both wings", kBoth);
    out("lift_left", &M::lift_left, "N", "body-z force of the left wing", kLeft);
    out("lift_right", &M::lift_right, "N", "body-z force of the right wing", kRight);
    out("psi_left", &M::psi_left, "rad", "passive pitch angle of the left wing (0: vertical)", kNone);
    out("psi_right", &M::psi_right, "rad", "passive pitch angle of the right wing (0: vertical)", kNone);
    out("dpsi_left", &M::dpsi_left, "rad/s", "pitch rate of the left wing", kNone);
    out("dpsi_right", &M::dpsi_right, "rad/s", "pitch rate of the right wing", kNone);
    out("ddpsi_left", &M::ddpsi_left, "rad/s2", "pitch acceleration of the left wing (the hinge equation)", kLeft);
    out("ddpsi_right", &M::ddpsi_right, "rad/s2", "pitch acceleration of the right wing (the hinge equation)", kRight);
    out("hinge_moment_left", &M::hinge_moment_left, "N.m",
        "aerodynamic moment about the left pitch axis (translational + damping + added mass)", kLeft);
    out("hinge_moment_right", &M::hinge_moment_right, "N.m",
        "aerodynamic moment about the right pitch axis (translational + damping + added mass)", kRight);
    out("torque_x_lift", &M::torque_x_lift, "N.m",
        "part of torque_x from the wings' vertical forces (sum of y F_z); the rest, torque_x - torque_x_lift, "
        "comes mainly from lift tilted sideways by the stroke deviation, acting root_z above the CM", kBoth);
    const char* axes[] = {"x", "y", "z"};
    double M::*fi[] = {&M::inertial_force_x, &M::inertial_force_y, &M::inertial_force_z};
    double M::*ti[] = {&M::inertial_torque_x, &M::inertial_torque_y, &M::inertial_torque_z};
    for (int a = 0; a < 3; ++a) {
      const std::string force = std::string("inertial_force_") + axes[a], torque = std::string("inertial_torque_") + axes[a];
      out(force.c_str(), fi[a], "N",
          "the wings' inertial reaction on the body (minus the rate of change of their momentum relative to it), "
          "body frame; in force_* when wing_inertia is included", kBoth);
      out(torque.c_str(), ti[a], "N.m",
          "the torque of the wings' inertial reaction about the CM (minus the rate of change of their angular "
          "momentum relative to the body), body frame; in torque_* when wing_inertia is included", kBoth);
    }
    append_body_motion_inputs(t);
    t.push_back(real("wing_spar_fraction", &M::wing_spar_fraction).parameter().start(0.5)
                    .range(0.0, 1.0)
                    .describe("fraction of wing_mass carried by the leading-edge spar, on the pitch axis; the "
                              "rest (membrane, veins) is spread uniformly over the planform. Sets the pitch "
                              "inertia and the chordwise first moment [est, README: Wing inertia]"));
    t.push_back(choice("wing_inertia", &M::wing_inertia,
                       {{"left_out", "force_* and torque_* are the aerodynamic loads alone"},
                        {"included", "force_* and torque_* add the wings' inertial reaction (inertial_*)"}})
                    .parameter().start(M::kInertiaLeftOut)
                    .describe("the wings' inertial reaction on the body: 1 left out, 2 included in force_* and "
                              "torque_* (its cycle mean is zero; at 120 Hz it rocks the body) [README: Wing inertia]"));
    t.push_back(choice("added_mass_form", &M::added_mass_form,
                       {{"impulse", "potential-flow impulse: force -d(m_a W n)/dt, zero cycle mean"},
                        {"normal", "normal-only: -m_a (dW/dt) n (Sane & Dickinson 2002 style)"}})
                    .parameter().start(M::kImpulse)
                    .describe("added-mass force: 1 impulse, -d(m_a W n)/dt (potential flow; averages to zero "
                              "over a cycle), 2 normal-only, -m_a dW/dt n [README: Added mass]"));
    append_body_acceleration_inputs(t, true);
    t.push_back(choice("body_motion_aerodynamics", &M::body_motion_aerodynamics,
                       {{"included", "the blade elements move through the air with the body (v + w x r)"},
                        {"left_out", "the aerodynamic loads of a body at rest in still air, the paper's quasi-steady "
                                     "model; the wings' mass (hinge, inertial reaction) still feels the body"}})
                    .parameter().start(M::kAerodynamicsMoving)
                    .describe("whether the aerodynamic loads feel the body's motion (the body-motion inputs): "
                              "1 included, 2 left out, the paper's still-air wings with their mass moved by the body "
                              "[README: Wing inertia]"));
    return t;
  }();
  return table;
}

}  // namespace wriggle
