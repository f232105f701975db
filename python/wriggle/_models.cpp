// wriggle._models: the FMUs' model classes for Python, stepped by the same Runner as the FMUs.
// A new FMU adds its header and one bind_model line here.
#include "calibration.hpp"
#include "controller.hpp"
#include "pybind_model.hpp"
#include "quasi_steady.hpp"
#include "rigid_body.hpp"
#include "sensors.hpp"
#include "stroke_averaged.hpp"
#include "system_loop.hpp"

namespace py = pybind11;
using wriggle::PyModel;

namespace {

// Parameters from a Python dict {name: value} into a runner.
template <class M>
void set_parameters(wriggle::Runner<M>& r, const py::dict& params) {
  for (auto item : params) {
    const auto name = item.first.cast<std::string>();
    const auto vr = wriggle::vr_of<M>(name);
    if (vr == static_cast<std::uint32_t>(-1)) throw py::key_error(std::string(M::info.identifier) + " has no variable " + name);
    const auto& var = wriggle::Runner<M>::table()[vr];
    const std::string e = var.type == wriggle::Type::real ? r.set_real(vr, item.second.cast<double>())
                                                          : r.set_int(vr, item.second.cast<int>());
    if (!e.empty()) throw py::value_error(e);
  }
}

template <class Aero>
py::dict run_three(const py::dict& params, double h, long n, bool coupled) {
  using wriggle::FlightController;
  using wriggle::RigidBody;
  wriggle::SystemLoop<FlightController, Aero, RigidBody> loop;
  auto get = [&](const char* k) { return params.contains(k) ? py::dict(params[k]) : py::dict(); };
  set_parameters(loop.ctl, get("controller"));
  set_parameters(loop.aero, get("wing_aero"));
  set_parameters(loop.body, get("rigid_body"));
  std::string err = loop.initialize(coupled);
  if (err.empty()) {
    py::gil_scoped_release release;
    err = loop.run(h, n);
  }
  if (!err.empty()) throw py::value_error(err);
  py::dict out;
  for (const char* x : {"roll", "pitch", "yaw", "omega_x", "omega_y", "omega_z", "pos_x", "pos_y", "pos_z",
                        "vel_x", "vel_y", "vel_z"}) {
    double v = 0.0;
    loop.body.get_real(wriggle::vr_of<RigidBody>(x), v);
    out[x] = v;
  }
  return out;
}

}  // namespace

PYBIND11_MODULE(_models, m) {
  m.doc() = "wriggle model classes (the C++ physics inside the FMUs)";
  wriggle::bind_model<wriggle::RigidBody>(m);

  // fmus/wing_aero/calibration.hpp: the calibrated defaults (python -m wriggle.calibrate)
  py::dict cal;
  cal["Phi0"] = wriggle::kPhi0;
  cal["hinge_stiffness"] = wriggle::kHingeStiffnessDefault;
  cal["alpha_l"] = wriggle::kAlphaL;
  cal["beta_l"] = wriggle::kBetaL;
  cal["alpha_1"] = wriggle::kAlpha1;
  cal["beta_1"] = wriggle::kBeta1;
  cal["alpha_2"] = wriggle::kAlpha2;
  cal["beta_2"] = wriggle::kBeta2;
  cal["yaw_damping"] = wriggle::kYawDampingFlapping;
  m.attr("calibration") = cal;
  wriggle::bind_model<wriggle::WingAeroStrokeAveraged>(m);
  wriggle::bind_model<wriggle::FlightController>(m);
  wriggle::bind_model<wriggle::Sensors>(m);
  m.def(
      "run_three",
      [](const std::string& aero, const py::dict& params, double h, long n, bool coupled) {
        if (aero == "WingAeroQuasiSteady") return run_three<wriggle::WingAeroQuasiSteady>(params, h, n, coupled);
        if (aero == "WingAeroStrokeAveraged") return run_three<wriggle::WingAeroStrokeAveraged>(params, h, n, coupled);
        throw py::value_error("aero must be WingAeroQuasiSteady or WingAeroStrokeAveraged, got " + aero);
      },
      py::arg("aero"), py::arg("parameters"), py::arg("h"), py::arg("n"), py::arg("coupled") = false,
      "The controller / wing_aero / rigid_body system in one C++ loop, no FMI (the benchmark's floor); "
      "returns the final body state.");

  // The blade-element core of one (canonical, left) wing, for tests and studies: loads for
  // prescribed kinematics and pitch state, and the pitch acceleration of the hinge equation.
  using QS = wriggle::WingAeroQuasiSteady;
  wriggle::bind_model<QS>(m)
      .def(
          "wing_loads",
          [](const PyModel<QS>& p, std::array<double, 6> k, double psi, double dpsi, double ddpsi,
             std::array<double, 3> body_omega, std::array<double, 3> body_vel) {
            if (!p.initialized()) throw py::value_error("initialize() the model first");
            const wriggle::WingKinematics kin{k[0], k[1], k[2], k[3], k[4], k[5]};
            wriggle::BodyMotion b;
            b.omega = Eigen::Vector3d(body_omega[0], body_omega[1], body_omega[2]);
            b.vel = Eigen::Vector3d(body_vel[0], body_vel[1], body_vel[2]);
            const auto l = p.model().wing.loads(kin, psi, dpsi, ddpsi, nullptr, &b);
            py::dict d;
            d["force"] = std::array<double, 3>{l.force.x(), l.force.y(), l.force.z()};
            d["torque"] = std::array<double, 3>{l.torque.x(), l.torque.y(), l.torque.z()};
            d["hinge_moment"] = l.hinge_moment;
            d["translational_moment"] = l.translational_moment;
            d["damping_moment"] = l.damping_moment;
            d["added_mass_moment"] = l.added_mass_moment;
            d["roll_from_lift"] = l.roll_from_lift;
            return d;
          },
          py::arg("kinematics"), py::arg("psi"), py::arg("dpsi"), py::arg("ddpsi"),
          py::arg("body_omega") = std::array<double, 3>{0, 0, 0}, py::arg("body_vel") = std::array<double, 3>{0, 0, 0},
          "Loads on the canonical (left) wing: kinematics = (phi, dphi, ddphi, theta, dtheta, ddtheta); the "
          "body's angular velocity and CM velocity (body frame) as the wing sees them.")
      .def(
          "pitch_acceleration",
          [](const PyModel<QS>& p, std::array<double, 6> k, double psi, double dpsi) {
            if (!p.initialized()) throw py::value_error("initialize() the model first");
            const wriggle::WingKinematics kin{k[0], k[1], k[2], k[3], k[4], k[5]};
            return p.model().wing.pitch_acceleration(kin, psi, dpsi, p.model().hinge_stiffness);
          },
          py::arg("kinematics"), py::arg("psi"), py::arg("dpsi"))
      .def("wing_geometry", [](const PyModel<QS>& p) {
        if (!p.initialized()) throw py::value_error("initialize() the model first");
        const auto& w = p.model().wing;
        py::dict d;
        d["r"] = std::vector<double>(w.r.begin(), w.r.begin() + w.n_strips);
        d["c"] = std::vector<double>(w.c.begin(), w.c.begin() + w.n_strips);
        d["dr"] = w.dr;
        d["area"] = w.area;
        d["I_ss"] = w.I_ss;
        d["I_sc"] = w.I_sc;
        d["I_am"] = w.I_am;
        return d;
      });
}
