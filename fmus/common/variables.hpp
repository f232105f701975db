// The variable table of a model: the single source of truth for the C++ class, the
// modelDescription.xml that the build writes, the FMU documentation and the Python binding.
//
// Nothing here knows FMI. A model is a plain C++ struct; its table maps each variable name to
// a member of that struct, with causality, variability, unit, description, start value and
// the range of values a user may set. Value references are the positions in the table, so a
// table may only grow at its end (documented in fmus/common/README.md).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace wriggle {

enum class Type { real, integer, boolean, enumeration };
enum class Causality { parameter, input, output, local };
enum class Variability { fixed, tunable, continuous, discrete };

inline const char* to_string(Type t) {
  switch (t) {
    case Type::real: return "Real";
    case Type::integer: return "Integer";
    case Type::boolean: return "Boolean";
    case Type::enumeration: return "Enumeration";
  }
  return "?";
}
inline const char* to_string(Causality c) {
  switch (c) {
    case Causality::parameter: return "parameter";
    case Causality::input: return "input";
    case Causality::output: return "output";
    case Causality::local: return "local";
  }
  return "?";
}
inline const char* to_string(Variability v) {
  switch (v) {
    case Variability::fixed: return "fixed";
    case Variability::tunable: return "tunable";
    case Variability::continuous: return "continuous";
    case Variability::discrete: return "discrete";
  }
  return "?";
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// One scalar variable of model M. Built with the fluent helpers below, e.g.
//   real("m", &RigidBody::m).parameter().start(81e-6).range(1e-9, 1.0).unit("kg")
//       .describe("body mass [paper, Table I]")
template <class M>
struct Variable {
  std::string name;
  Type type = Type::real;
  Causality causality = Causality::local;
  Variability variability = Variability::continuous;
  double start_value = 0.0;
  double min = -kInf;
  double max = kInf;
  std::string unit_name;  // empty: dimensionless, no unit attribute
  std::string description;
  double M::*real_member = nullptr;
  int M::*int_member = nullptr;  // integer, boolean (0/1) and enumeration (1..n)
  std::vector<std::pair<std::string, std::string>> items;  // enumeration: name, description
  std::string enum_type_name;
  // Outputs only: the inputs (by name) that this output depends on directly within one
  // communication step (direct feedthrough). Empty: the output depends on the state only.
  std::vector<std::string> depends_on;

  // Fluent setters.
  Variable parameter(Variability v = Variability::fixed) const {
    Variable c = *this; c.causality = Causality::parameter; c.variability = v; return c;
  }
  Variable input() const {
    Variable c = *this; c.causality = Causality::input;
    c.variability = type == Type::real ? Variability::continuous : Variability::discrete;
    return c;
  }
  Variable output() const {
    Variable c = *this; c.causality = Causality::output;
    c.variability = type == Type::real ? Variability::continuous : Variability::discrete;
    return c;
  }
  Variable start(double s) const { Variable c = *this; c.start_value = s; return c; }
  Variable range(double lo, double hi) const { Variable c = *this; c.min = lo; c.max = hi; return c; }
  Variable unit(std::string u) const { Variable c = *this; c.unit_name = std::move(u); return c; }
  Variable describe(std::string d) const { Variable c = *this; c.description = std::move(d); return c; }
  Variable feedthrough(std::vector<std::string> inputs) const {
    Variable c = *this; c.depends_on = std::move(inputs); return c;
  }

  bool has_start() const {
    return causality == Causality::parameter || causality == Causality::input;
  }
};

template <class M>
Variable<M> real(std::string name, double M::*member) {
  Variable<M> v; v.name = std::move(name); v.type = Type::real; v.real_member = member; return v;
}
template <class M>
Variable<M> integer(std::string name, int M::*member) {
  Variable<M> v; v.name = std::move(name); v.type = Type::integer; v.int_member = member;
  v.variability = Variability::discrete; return v;
}
template <class M>
Variable<M> boolean(std::string name, int M::*member) {
  Variable<M> v; v.name = std::move(name); v.type = Type::boolean; v.int_member = member;
  v.variability = Variability::discrete; v.min = 0; v.max = 1; return v;
}
// Enumeration items take the values 1, 2, ... in the order given.
template <class M>
Variable<M> enumeration(std::string name, int M::*member, std::string type_name,
                        std::vector<std::pair<std::string, std::string>> items) {
  Variable<M> v; v.name = std::move(name); v.type = Type::enumeration; v.int_member = member;
  v.variability = Variability::discrete; v.enum_type_name = std::move(type_name);
  v.min = 1; v.max = static_cast<double>(items.size()); v.items = std::move(items); return v;
}

// An Integer variable with named values 1, 2, ... : the portable form of an enumeration
// (libcosim, among others, does not read FMI Enumeration variables). The names appear in the
// description, the documentation and the error message for an invalid value.
template <class M>
Variable<M> choice(std::string name, int M::*member, std::vector<std::pair<std::string, std::string>> items) {
  Variable<M> v = integer(std::move(name), member);
  v.min = 1; v.max = static_cast<double>(items.size()); v.items = std::move(items); return v;
}

template <class M>
using VariableTable = std::vector<Variable<M>>;

// What the build and the documentation say about a model as a whole.
struct ModelInfo {
  const char* identifier;   // modelIdentifier: the name of the shared library and the .fmu
  const char* description;  // one sentence
  const char* version;      // model version, bumped with any change of behaviour
  double default_stop_time; // DefaultExperiment
  double default_step;      // DefaultExperiment stepSize (communication step)
};

}  // namespace wriggle
