// The PDControllerCpp variable table: value references are positions in it.
#include "pd_controller.hpp"

namespace wriggle {

const ModelInfo PDControllerCpp::info = {
    "PDControllerCpp", "PD attitude, position and altitude control commanding thrust and roll/pitch torques", "1.0",
    2.0, 1e-4};

const VariableTable<PDControllerCpp>& PDControllerCpp::variables() {
  using M = PDControllerCpp;
  constexpr double pi = 3.141592653589793;
  static const VariableTable<M> table = {
      real("mass", &M::mass).parameter().start(81e-6).range(1e-9, 10.0).unit("kg").describe("body mass [paper, Table I]"),
      real("g", &M::g).parameter().start(9.81).range(0.0, 100.0).unit("m/s2").describe("gravity [standard]"),
      real("kp_attitude", &M::kp_attitude).parameter().start(4e-6).range(0.0, 1.0).unit("N.m/rad")
          .describe("attitude proportional gain [Fuller 2014]"),
      real("kd_attitude", &M::kd_attitude).parameter().start(2e-7).range(0.0, 1.0).unit("N.m.s/rad")
          .describe("attitude rate gain [Fuller 2014]"),
      real("kp_position", &M::kp_position).parameter().start(8.0).range(0.0, 1e3).unit("rad/m")
          .describe("position proportional gain [estimate]"),
      real("kd_position", &M::kd_position).parameter().start(1.2).range(0.0, 1e3).unit("rad.s/m")
          .describe("position rate gain [estimate]"),
      real("attitude_limit", &M::attitude_limit).parameter().start(0.3).range(0.0, 1.5).unit("rad")
          .describe("attitude setpoints clipped to +- this [estimate]"),
      real("kp_altitude", &M::kp_altitude).parameter().start(81e-6 * (2 * pi * 2) * (2 * pi * 2)).range(0.0, 1e3)
          .unit("N/m").describe("altitude proportional gain: a 2 Hz loop [estimate]"),
      real("kd_altitude", &M::kd_altitude).parameter().start(2 * 81e-6 * (2 * pi * 2)).range(0.0, 1e3)
          .unit("N.s/m").describe("altitude rate gain [estimate]"),
      real("roll", &M::roll).input().start(0.0).range(-10.0, 10.0).unit("rad").describe("body roll"),
      real("pitch", &M::pitch).input().start(0.0).range(-10.0, 10.0).unit("rad").describe("body pitch"),
      real("yaw", &M::yaw).input().start(0.0).range(-1e6, 1e6).unit("rad").describe("body yaw"),
      real("omega_x", &M::omega_x).input().start(0.0).range(-1e4, 1e4).unit("rad/s").describe("body rate x"),
      real("omega_y", &M::omega_y).input().start(0.0).range(-1e4, 1e4).unit("rad/s").describe("body rate y"),
      real("omega_z", &M::omega_z).input().start(0.0).range(-1e4, 1e4).unit("rad/s").describe("body rate z"),
      real("pos_x", &M::pos_x).input().start(0.0).range(-1e4, 1e4).unit("m").describe("position, world x"),
      real("pos_y", &M::pos_y).input().start(0.0).range(-1e4, 1e4).unit("m").describe("position, world y"),
      real("pos_z", &M::pos_z).input().start(0.0).range(-1e4, 1e4).unit("m").describe("position, world z"),
      real("vel_x", &M::vel_x).input().start(0.0).range(-1e3, 1e3).unit("m/s").describe("velocity, body x"),
      real("vel_y", &M::vel_y).input().start(0.0).range(-1e3, 1e3).unit("m/s").describe("velocity, body y"),
      real("vel_z", &M::vel_z).input().start(0.0).range(-1e3, 1e3).unit("m/s").describe("velocity, body z"),
      real("thrust_cmd", &M::thrust_cmd).output().unit("N").describe("thrust command"),
      real("torque_cmd_x", &M::torque_cmd_x).output().unit("N.m").describe("roll torque command"),
      real("torque_cmd_y", &M::torque_cmd_y).output().unit("N.m").describe("pitch torque command"),
  };
  return table;
}

}  // namespace wriggle
