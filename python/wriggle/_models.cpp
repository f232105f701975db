// wriggle._models: the FMUs' model classes for Python, stepped by the same Runner as the FMUs.
// A new FMU adds its header and one bind_model line here.
#include "calibration.hpp"
#include "controller.hpp"
#include "pybind_model.hpp"
#include "quasi_steady.hpp"
#include "rigid_body.hpp"
#include "stroke_averaged.hpp"

namespace py = pybind11;
using wriggle::PyModel;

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
  m.attr("calibration") = cal;
  wriggle::bind_model<wriggle::WingAeroStrokeAveraged>(m);
  wriggle::bind_model<wriggle::FlightController>(m);

  // The blade-element core of one (canonical, left) wing, for tests and studies: loads for
  // prescribed kinematics and pitch state, and the pitch acceleration of the hinge equation.
  using QS = wriggle::WingAeroQuasiSteady;
  wriggle::bind_model<QS>(m)
      .def(
          "wing_loads",
          [](const PyModel<QS>& p, std::array<double, 6> k, double psi, double dpsi, double ddpsi) {
            if (!p.initialized()) throw py::value_error("initialize() the model first");
            const wriggle::WingKinematics kin{k[0], k[1], k[2], k[3], k[4], k[5]};
            const auto l = p.model().wing.loads(kin, psi, dpsi, ddpsi);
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
          "Loads on the canonical (left) wing: kinematics = (phi, dphi, ddphi, theta, dtheta, ddtheta).")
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
