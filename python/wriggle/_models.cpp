// wriggle._models: the FMUs' model classes for Python, stepped by the same Runner as the FMUs:
// every model of fmus/registry.json (wriggle_models.hpp, written by the build from it), the
// wing calibration's constants, the blade-element core of the quasi-steady wing and its angle
// function for their tests,
// and the benchmark's monolithic loop (monolithic_loop.hpp).
#include <array>
#include <memory>
#include <tuple>
#include <vector>

#include "calibration.hpp"
#include "monolithic_loop.hpp"
#include "pybind_model.hpp"
#include "quadrant_angle.hpp"
#include "wriggle_models.hpp"

namespace py = pybind11;
using wriggle::PyModel;

namespace {

constexpr std::array<double, 3> kZero{0.0, 0.0, 0.0};

wriggle::BodyMotion body_motion(const std::array<double, 3>& omega, const std::array<double, 3>& vel,
                                const std::array<double, 3>& alpha, const std::array<double, 3>& specific_force) {
  wriggle::BodyMotion b;
  b.specific_force = Eigen::Vector3d(specific_force[0], specific_force[1], specific_force[2]);
  b.omega = Eigen::Vector3d(omega[0], omega[1], omega[2]);
  b.vel = Eigen::Vector3d(vel[0], vel[1], vel[2]);
  b.alpha = Eigen::Vector3d(alpha[0], alpha[1], alpha[2]);
  return b;
}

// What a model's Python class has beyond bind_model's: nothing, but for the quasi-steady wing.
template <class M>
void extend(py::class_<PyModel<M>>) {}

// The blade-element core of one (canonical, left) wing, for tests and studies: loads for
// prescribed kinematics and pitch state, and the pitch acceleration of the hinge equation.
template <>
void extend<wriggle::WingAeroQuasiSteady>(py::class_<PyModel<wriggle::WingAeroQuasiSteady>> cls) {
  using QS = wriggle::WingAeroQuasiSteady;
  cls
      .def(
          "wing_loads",
          [](const PyModel<QS>& p, std::array<double, 6> k, double psi, double dpsi, double ddpsi,
             std::array<double, 3> body_omega, std::array<double, 3> body_vel, std::array<double, 3> body_alpha,
             std::array<double, 3> body_specific_force) {
            if (!p.initialized()) throw py::value_error("initialize() the model first");
            const wriggle::WingKinematics kin{k[0], k[1], k[2], k[3], k[4], k[5]};
            const wriggle::BodyMotion b = body_motion(body_omega, body_vel, body_alpha, body_specific_force);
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
          py::arg("body_omega") = kZero, py::arg("body_vel") = kZero, py::arg("body_alpha") = kZero,
          py::arg("body_specific_force") = kZero,
          "Loads on the canonical (left) wing: kinematics = (phi, dphi, ddphi, theta, dtheta, ddtheta); the "
          "body's angular velocity, CM velocity, angular acceleration and specific force (body frame) as the wing "
          "sees them.")
      .def(
          "wing_inertial_reaction",
          [](const PyModel<QS>& p, std::array<double, 6> k, double psi, double dpsi, double ddpsi,
             std::array<double, 3> body_omega, std::array<double, 3> body_alpha,
             std::array<double, 3> body_specific_force) {
            if (!p.initialized()) throw py::value_error("initialize() the model first");
            const wriggle::WingKinematics kin{k[0], k[1], k[2], k[3], k[4], k[5]};
            const wriggle::BodyMotion b = body_motion(body_omega, kZero, body_alpha, body_specific_force);
            const auto l = p.model().wing.inertial_reaction(kin, psi, dpsi, ddpsi, b.moving() ? &b : nullptr);
            return std::make_tuple(std::array<double, 3>{l.force.x(), l.force.y(), l.force.z()},
                                   std::array<double, 3>{l.torque.x(), l.torque.y(), l.torque.z()});
          },
          py::arg("kinematics"), py::arg("psi"), py::arg("dpsi"), py::arg("ddpsi"), py::arg("body_omega") = kZero,
          py::arg("body_alpha") = kZero, py::arg("body_specific_force") = kZero,
          "(force, torque about the CM) of the canonical (left) wing's inertial reaction on the body, body frame, "
          "for prescribed kinematics, pitch angle, rate and acceleration in a body turning at body_omega, "
          "speeding up at body_alpha, its CM accelerating at body_specific_force plus gravity.")
      .def(
          "pitch_acceleration",
          [](const PyModel<QS>& p, std::array<double, 6> k, double psi, double dpsi, std::array<double, 3> body_omega,
             std::array<double, 3> body_vel, std::array<double, 3> body_alpha, std::array<double, 3> body_specific_force) {
            if (!p.initialized()) throw py::value_error("initialize() the model first");
            const wriggle::WingKinematics kin{k[0], k[1], k[2], k[3], k[4], k[5]};
            const wriggle::BodyMotion b = body_motion(body_omega, body_vel, body_alpha, body_specific_force);
            return p.model().wing.pitch_acceleration(kin, psi, dpsi, p.model().hinge_stiffness, &b);
          },
          py::arg("kinematics"), py::arg("psi"), py::arg("dpsi"), py::arg("body_omega") = kZero,
          py::arg("body_vel") = kZero, py::arg("body_alpha") = kZero, py::arg("body_specific_force") = kZero)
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

// A model's Runner for the monolithic loop, by model identifier.
std::unique_ptr<wriggle::Part> part(const std::string& model) {
#define WRIGGLE_PART(CLASS) \
  if (model == CLASS::info.identifier) return std::make_unique<wriggle::PartOf<CLASS>>();
  WRIGGLE_MODELS(WRIGGLE_PART)
#undef WRIGGLE_PART
  throw py::value_error("no model " + model + " in this build");
}

// components: (model identifier, {parameter: value}) in execution order; links: (source index,
// source value reference, destination index, destination value reference) in transfer order;
// outputs: (component index, value reference) read at the end.
std::vector<double> run_monolithic(const std::vector<std::tuple<std::string, py::dict>>& components,
                                   const std::vector<std::tuple<int, std::uint32_t, int, std::uint32_t>>& links,
                                   double h, long n, const std::vector<std::tuple<int, std::uint32_t>>& outputs) {
  wriggle::MonolithicLoop loop;
  for (const auto& [model, params] : components) {
    auto p = part(model);
    for (auto item : params) {
      const auto name = item.first.cast<std::string>();
      const auto vr = p->vr(name);
      if (vr == static_cast<std::uint32_t>(-1)) throw py::key_error(model + " has no variable " + name);
      const std::string e = p->is_real(vr) ? p->set_real(vr, item.second.cast<double>())
                                           : p->set_int(vr, item.second.cast<int>());
      if (!e.empty()) throw py::value_error(e);
    }
    loop.parts.push_back(std::move(p));
  }
  const int count = static_cast<int>(loop.parts.size());
  for (const auto& [src, a, dst, b] : links) {
    if (src < 0 || src >= count || dst < 0 || dst >= count) throw py::value_error("link component out of range");
    loop.links.push_back({src, dst, a, b});
  }
  std::string err = loop.initialize();
  if (err.empty()) {
    py::gil_scoped_release release;
    err = loop.run(h, n);
  }
  if (!err.empty()) throw py::value_error(err);
  std::vector<double> out;
  for (const auto& [k, vr] : outputs) {
    double v = 0.0;
    if (k < 0 || k >= count) throw py::value_error("output component out of range");
    if (auto e = loop.parts[k]->get_real(vr, v); !e.empty()) throw py::value_error(e);
    out.push_back(v);
  }
  return out;
}

}  // namespace

PYBIND11_MODULE(_models, m) {
  m.doc() = "wriggle model classes (the C++ physics inside the FMUs)";
#define WRIGGLE_BIND(CLASS) extend<CLASS>(wriggle::bind_model<CLASS>(m));
  WRIGGLE_MODELS(WRIGGLE_BIND)
#undef WRIGGLE_BIND

  // fmus/wing_aero/calibration.hpp: the calibrated defaults (wriggle calibrate)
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
  m.def(
      "quadrant_angle",
      [](const std::vector<double>& y, const std::vector<double>& x) {
        if (y.size() != x.size()) throw py::value_error("y and x differ in length");
        std::vector<double> out(y.size());
        for (std::size_t i = 0; i < y.size(); ++i) out[i] = wriggle::quadrant_angle(y[i], x[i]);
        return out;
      },
      py::arg("y"), py::arg("x"), "The blade-element strips' atan2(y, x) for y, x >= 0 (fmus/wing_aero/quadrant_angle.hpp).");
  m.def("run_monolithic", &run_monolithic, py::arg("components"), py::arg("links"), py::arg("h"), py::arg("n"),
        py::arg("outputs"),
        "A system's models in one C++ loop, no FMI (the benchmark's floor): components (model, parameters) in "
        "execution order, links (src, src vr, dst, dst vr) in transfer order; n steps of h; the outputs' final "
        "values.");
}
