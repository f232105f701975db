// Python binding of a model through the same Runner<M> the FMU uses, so a Python caller and
// an FMI importer step the very same code. Errors become ValueError with the runner's text.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>
#include <string>

#include "runner.hpp"

namespace wriggle {

namespace py = pybind11;

template <class M>
class PyModel {
 public:
  PyModel() = default;

  static std::uint32_t vr_of(const std::string& name) {
    const auto& t = Runner<M>::table();
    for (std::size_t k = 0; k < t.size(); ++k)
      if (t[k].name == name) return static_cast<std::uint32_t>(k);
    std::string known;
    for (const auto& v : t) known += (known.empty() ? "" : ", ") + v.name;
    throw py::key_error(std::string(M::info.identifier) + " has no variable '" + name + "'; it has: " + known);
  }

  void set(const std::string& name, double value) {
    const auto vr = vr_of(name);
    const auto& v = Runner<M>::table()[vr];
    check(v.type == Type::real ? r_.set_real(vr, value) : r_.set_int(vr, int_of(value, v.name)));
  }

  double get(const std::string& name) {
    const auto vr = vr_of(name);
    const auto& v = Runner<M>::table()[vr];
    if (v.type == Type::real) {
      double x = 0;
      check(r_.get_real(vr, x));
      return x;
    }
    int i = 0;
    check(r_.get_int(vr, i));
    return i;
  }

  void set_real(py::array_t<std::uint32_t> vrs, py::array_t<double> values) {
    auto a = vrs.unchecked<1>();
    auto b = values.unchecked<1>();
    if (a.shape(0) != b.shape(0)) throw py::value_error("vrs and values differ in length");
    for (py::ssize_t k = 0; k < a.shape(0); ++k) check(r_.set_real(a(k), b(k)));
  }

  py::array_t<double> get_real(py::array_t<std::uint32_t> vrs) {
    auto a = vrs.unchecked<1>();
    py::array_t<double> out(a.shape(0));
    auto o = out.mutable_unchecked<1>();
    for (py::ssize_t k = 0; k < a.shape(0); ++k) check(r_.get_real(a(k), o(k)));
    return out;
  }

  void initialize(double start_time) {
    check(r_.set_start_time(start_time));
    check(r_.initialize());
  }
  void do_step(double t, double h) { check(r_.do_step(t, h)); }
  void reset() { r_.reset(); }
  double time() const { return r_.time(); }
  bool initialized() const { return r_.phase() == Phase::running; }
  const M& model() const { return r_.model(); }

  py::bytes serialize() const {
    std::string buf(Runner<M>::serialized_size(), '\0');
    r_.serialize(reinterpret_cast<unsigned char*>(&buf[0]));
    return py::bytes(buf);
  }
  void deserialize(const py::bytes& data) {
    const std::string buf = data;
    typename Runner<M>::Snapshot s;
    check(Runner<M>::deserialize(reinterpret_cast<const unsigned char*>(buf.data()), buf.size(), s));
    r_.restore(s);
  }

  static py::list variables() {
    py::list out;
    const auto& t = Runner<M>::table();
    for (std::size_t k = 0; k < t.size(); ++k) {
      const auto& v = t[k];
      py::dict d;
      d["name"] = v.name;
      d["vr"] = k;
      d["type"] = to_string(v.type);
      d["causality"] = to_string(v.causality);
      d["variability"] = to_string(v.variability);
      d["unit"] = v.unit_name;
      d["description"] = v.description;
      d["start"] = v.has_start() ? py::object(py::float_(v.start_value)) : py::object(py::none());
      d["min"] = v.min;
      d["max"] = v.max;
      out.append(d);
    }
    return out;
  }

 private:
  static void check(const std::string& e) {
    if (!e.empty()) throw py::value_error(std::string(M::info.identifier) + ": " + e);
  }
  static int int_of(double x, const std::string& name) {
    if (!(x == static_cast<double>(static_cast<int>(x))))
      throw py::value_error(name + " takes an integer, got " + std::to_string(x));
    return static_cast<int>(x);
  }
  Runner<M> r_;
};

// Returns the class object, so a model can add methods of its own (see _models.cpp).
template <class M>
py::class_<PyModel<M>> bind_model(py::module_& m) {
  using P = PyModel<M>;
  return py::class_<P>(m, M::info.identifier, M::info.description)
      .def(py::init<>())
      .def("set", &P::set, py::arg("name"), py::arg("value"), "Set a parameter or input by name (SI units).")
      .def("get", &P::get, py::arg("name"), "Get any variable by name (SI units).")
      .def("set_real", &P::set_real, py::arg("vrs"), py::arg("values"), "Set Real variables by value reference.")
      .def("get_real", &P::get_real, py::arg("vrs"), "Get Real variables by value reference.")
      .def("initialize", &P::initialize, py::arg("start_time") = 0.0,
           "Check the parameters and set the initial state (fmi2ExitInitializationMode).")
      .def("do_step", &P::do_step, py::arg("t"), py::arg("h"), "One communication step (fmi2DoStep).")
      .def("reset", &P::reset, "Back to the start values (fmi2Reset).")
      .def("serialize", &P::serialize, "The complete state as bytes (same layout as the FMU's runner state).")
      .def("deserialize", &P::deserialize, py::arg("data"))
      .def_property_readonly("time", &P::time)
      .def_property_readonly("initialized", &P::initialized)
      .def_static("vr", &P::vr_of, py::arg("name"), "Value reference of a variable.")
      .def_static("variables", &P::variables, "The variable table.")
      .def_property_readonly_static("guid", [](py::object) { return model_guid<M>(); })
      .def_property_readonly_static("version", [](py::object) { return std::string(M::info.version); });
}

}  // namespace wriggle
