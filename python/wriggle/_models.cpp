// wriggle._models: the FMUs' model classes for Python, stepped by the same Runner as the FMUs.
// A new FMU adds its header and one bind_model line here.
#include "pybind_model.hpp"
#include "rigid_body.hpp"

PYBIND11_MODULE(_models, m) {
  m.doc() = "wriggle model classes (the C++ physics inside the FMUs)";
  wriggle::bind_model<wriggle::RigidBody>(m);
}
