// The RigidBody variable table: every parameter's one home, with unit and source.
// Value references are positions in this table: append new variables at the end only.
#include "rigid_body.hpp"

namespace wriggle {

const ModelInfo RigidBody::info = {
    "RigidBody",
    "6-DOF rigid-body dynamics of an insect-scale flapping-wing robot (Fuller, Whitney & Wood 2015, "
    "eqs. 2-4, 7, 8): gravity, stroke-averaged wing drag, body-frame force and torque inputs",
    "0.1.0",
    1.0,   // default stop time (s)
    1e-4,  // default communication step (s), the paper's 0.1 ms
};

const VariableTable<RigidBody>& RigidBody::variables() {
  using M = RigidBody;
  constexpr double pi = 3.14159265358979323846;
  static const VariableTable<M> table = {
      // ---- Table I of the paper
      real("m", &M::m).parameter().start(81e-6).range(1e-9, 10.0).unit("kg")
          .describe("body mass [paper, Table I]"),
      real("J1", &M::J1).parameter().start(1.42e-9).range(1e-15, 1e3).unit("kg.m2")
          .describe("principal moment of inertia about body x (roll) [paper, Table I]"),
      real("J2", &M::J2).parameter().start(1.34e-9).range(1e-15, 1e3).unit("kg.m2")
          .describe("principal moment of inertia about body y (pitch) [paper, Table I]"),
      real("J3", &M::J3).parameter().start(0.45e-9).range(1e-15, 1e3).unit("kg.m2")
          .describe("principal moment of inertia about body z (yaw) [paper, Table I]"),
      real("r_w_x", &M::r_w_x).parameter().start(0.0).range(-1.0, 1.0).unit("m")
          .describe("CM to wing-pair midpoint, body x [paper, Table I]"),
      real("r_w_y", &M::r_w_y).parameter().start(0.0).range(-1.0, 1.0).unit("m")
          .describe("CM to wing-pair midpoint, body y [paper, Table I]"),
      real("r_w_z", &M::r_w_z).parameter().start(7e-3).range(-1.0, 1.0).unit("m")
          .describe("CM to wing-pair midpoint, body z [paper, Table I]"),
      real("b_w", &M::b_w).parameter().start(2e-4).range(0.0, 1.0).unit("N.s/m")
          .describe("stroke-averaged wing drag constant, eq. (8) [paper, Table I]"),
      real("g", &M::g).parameter().start(9.81).range(0.0, 100.0).unit("m/s2")
          .describe("gravitational acceleration along world -z [standard gravity]"),
      // ---- initial conditions
      real("roll0", &M::roll0).parameter().start(0.0).range(-pi, pi).unit("rad")
          .describe("initial roll (theta_e1), applied last of Z-Y-X"),
      real("pitch0", &M::pitch0).parameter().start(0.0).range(-1.5, 1.5).unit("rad")
          .describe("initial pitch (theta_e2); |pitch0| < 1.5 rad keeps clear of the Euler singularity"),
      real("yaw0", &M::yaw0).parameter().start(0.0).range(-1e4, 1e4).unit("rad")
          .describe("initial yaw (theta_e3); yaw output continues (unwrapped) from this value"),
      real("omega0_x", &M::omega0_x).parameter().start(0.0).range(-1e4, 1e4).unit("rad/s")
          .describe("initial body rate about x"),
      real("omega0_y", &M::omega0_y).parameter().start(0.0).range(-1e4, 1e4).unit("rad/s")
          .describe("initial body rate about y"),
      real("omega0_z", &M::omega0_z).parameter().start(0.0).range(-1e4, 1e4).unit("rad/s")
          .describe("initial body rate about z"),
      real("pos0_x", &M::pos0_x).parameter().start(0.0).range(-1e4, 1e4).unit("m")
          .describe("initial CM position, world x"),
      real("pos0_y", &M::pos0_y).parameter().start(0.0).range(-1e4, 1e4).unit("m")
          .describe("initial CM position, world y"),
      real("pos0_z", &M::pos0_z).parameter().start(0.0).range(-1e4, 1e4).unit("m")
          .describe("initial CM position, world z (up)"),
      real("vel0_x", &M::vel0_x).parameter().start(0.0).range(-1e3, 1e3).unit("m/s")
          .describe("initial CM velocity, body x"),
      real("vel0_y", &M::vel0_y).parameter().start(0.0).range(-1e3, 1e3).unit("m/s")
          .describe("initial CM velocity, body y"),
      real("vel0_z", &M::vel0_z).parameter().start(0.0).range(-1e3, 1e3).unit("m/s")
          .describe("initial CM velocity, body z"),
      real("max_step", &M::max_step).parameter().start(1e-4).range(1e-7, 1e-2).unit("s")
          .describe("internal RK4 step limit: each communication step is split into equal steps no "
                    "longer than this [paper: 0.1 ms fixed steps]"),
      // ---- inputs (body frame, about / at the CM); ranges only reject absurd values
      real("force_x", &M::force_x).input().start(0.0).range(-1e6, 1e6).unit("N")
          .describe("external force on the body, body x, at the CM (wings; excludes gravity and drag)"),
      real("force_y", &M::force_y).input().start(0.0).range(-1e6, 1e6).unit("N")
          .describe("external force on the body, body y, at the CM"),
      real("force_z", &M::force_z).input().start(0.0).range(-1e6, 1e6).unit("N")
          .describe("external force on the body, body z, at the CM (thrust)"),
      real("torque_x", &M::torque_x).input().start(0.0).range(-1e9, 1e9).unit("N.m")
          .describe("external torque about the CM, body x (roll)"),
      real("torque_y", &M::torque_y).input().start(0.0).range(-1e9, 1e9).unit("N.m")
          .describe("external torque about the CM, body y (pitch)"),
      real("torque_z", &M::torque_z).input().start(0.0).range(-1e9, 1e9).unit("N.m")
          .describe("external torque about the CM, body z (yaw)"),
      // ---- outputs: functions of the state only (no direct feedthrough)
      real("roll", &M::roll).output().unit("rad").describe("roll theta_e1 (Z-Y-X Euler angles)"),
      real("pitch", &M::pitch).output().unit("rad").describe("pitch theta_e2 (Z-Y-X Euler angles)"),
      real("yaw", &M::yaw).output().unit("rad").describe("yaw theta_e3, unwrapped (continuous)"),
      real("yaw_rate", &M::yaw_rate).output().unit("rad/s")
          .describe("d(yaw)/dt from the body rates, eq. (4)"),
      real("omega_x", &M::omega_x).output().unit("rad/s").describe("body rate about x"),
      real("omega_y", &M::omega_y).output().unit("rad/s").describe("body rate about y"),
      real("omega_z", &M::omega_z).output().unit("rad/s").describe("body rate about z"),
      real("pos_x", &M::pos_x).output().unit("m").describe("CM position, world x"),
      real("pos_y", &M::pos_y).output().unit("m").describe("CM position, world y"),
      real("pos_z", &M::pos_z).output().unit("m").describe("CM position, world z (up)"),
      real("vel_x", &M::vel_x).output().unit("m/s").describe("CM velocity, body x"),
      real("vel_y", &M::vel_y).output().unit("m/s").describe("CM velocity, body y"),
      real("vel_z", &M::vel_z).output().unit("m/s").describe("CM velocity, body z"),
      real("q_w", &M::q_w).output().describe("attitude quaternion (body to world), scalar part"),
      real("q_x", &M::q_x).output().describe("attitude quaternion (body to world), x"),
      real("q_y", &M::q_y).output().describe("attitude quaternion (body to world), y"),
      real("q_z", &M::q_z).output().describe("attitude quaternion (body to world), z"),
      // ---- stochastic disturbance torque (appended: value references above are unchanged)
      real("disturbance_torque_std", &M::disturbance_torque_std).parameter().start(0.0).range(0.0, 1e-3).unit("N.m")
          .describe("standard deviation of a random disturbance torque on each axis, an Ornstein-Uhlenbeck "
                    "process standing in for the tether's pull [est; 0: none, the paper's model]"),
      real("disturbance_time_constant", &M::disturbance_time_constant).parameter().start(0.1).range(1e-4, 1e3)
          .unit("s").describe("correlation time of the disturbance torque [est]"),
      integer("disturbance_seed", &M::disturbance_seed).parameter().start(1).range(0, 2147483647)
          .describe("random seed of the disturbance torque (the same seed gives the same disturbance)"),
      real("disturbance_x", &M::disturbance_x).output().unit("N.m").describe("disturbance torque now, body x"),
      real("disturbance_y", &M::disturbance_y).output().unit("N.m").describe("disturbance torque now, body y"),
      real("disturbance_z", &M::disturbance_z).output().unit("N.m").describe("disturbance torque now, body z"),
      real("yaw_damping", &M::yaw_damping).parameter().start(0.0).range(0.0, 1.0).unit("N.m.s/rad")
          .describe("stroke-averaged yaw damping of the flapping wings (flapping counter-torque), torque -c w_z; "
                    "0 in the paper's model [est: the quasi-steady wings' counter-torque, measured by the wing "
                    "calibration (wriggle calibrate): 8.4e-8 N m s/rad; Hedrick, Cheng & Deng 2009]"),
      real("k_d", &M::k_d).parameter().start(0.0).range(0.0, 1.0).unit("N.m.s/rad")
          .describe("the paper's simulation feedback torque tau_c = -k_d w on all three axes, applied to the body "
                    "(\"an additional feedback torque was added to the simulation\", Sec. V-B) [paper: 1.5e-7 in "
                    "Fig. 8; 0 otherwise]"),
      // appended: value references above are unchanged
      real("disturbance_bias_x", &M::disturbance_bias_x).parameter(Variability::tunable).start(0.0).range(-1e-3, 1e-3)
          .unit("N.m").describe("constant disturbance torque, body x, added to the random one (a tether's steady pull) [est: 0]"),
      real("disturbance_bias_y", &M::disturbance_bias_y).parameter(Variability::tunable).start(0.0).range(-1e-3, 1e-3)
          .unit("N.m").describe("constant disturbance torque, body y [est: 0]"),
      real("disturbance_bias_z", &M::disturbance_bias_z).parameter(Variability::tunable).start(0.0).range(-1e-3, 1e-3)
          .unit("N.m").describe("constant disturbance torque, body z: a steady yaw bias such as a tether's twist "
                                "(the paper's Fig. 10 turns fight one) [est: 0]"),
      // appended: value references above are unchanged
      real("domega_x", &M::domega_x).output().unit("rad/s2")
          .describe("angular acceleration about x at the end of the last step, under that step's inputs (at the "
                    "start: under no loads); the wings' mass and hinge need it"),
      real("domega_y", &M::domega_y).output().unit("rad/s2").describe("angular acceleration about y (as domega_x)"),
      real("domega_z", &M::domega_z).output().unit("rad/s2").describe("angular acceleration about z (as domega_x)"),
      real("specific_force_x", &M::specific_force_x).output().unit("m/s2")
          .describe("specific force, body x: the CM's acceleration less gravity's (what an accelerometer at the CM "
                    "reads), at the end of the last step under that step's inputs (at the start: under no loads)"),
      real("specific_force_y", &M::specific_force_y).output().unit("m/s2").describe("specific force, body y (as specific_force_x)"),
      real("specific_force_z", &M::specific_force_z).output().unit("m/s2").describe("specific force, body z (as specific_force_x)"),
  };
  return table;
}

}  // namespace wriggle
