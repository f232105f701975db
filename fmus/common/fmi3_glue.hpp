// FMI 3.0 co-simulation: the adaptor of the FMI layer (fmi_instance.hpp) to the FMI 3.0 C API,
// beside fmi2_glue.hpp and around the same slaves, so one model class and its variable table give
// both versions. fmi3_exports.hpp defines every fmi3* entry point of a binary from these.
//
// What it guarantees (tested for every FMU in tests/fmi/), as the FMI 2 adaptor does:
// - the legal call sequence of the FMI 3.0 co-simulation state machine without event mode
//   (Instantiated -> InitializationMode -> StepMode -> Terminated; Reset from any state), as the
//   table `allowed` below states it; after an fmi3Error the instance is in the error state, from
//   which only getters, fmi3SetFMUState, fmi3Reset and fmi3FreeInstance lead on;
// - every error reported through the importer's logMessage (category logStatusError); no
//   exception crosses the C boundary; foreign, freed or other FMUs' handles and states refused.
// The variables keep their FMI 2 value references; FMI 3's independent variable `time` takes
// the next one (independent_vr<M>()). Real variables are Float64, Integer ones Int32,
// Enumerations Int64 (as FMI 3 accesses them), Booleans Boolean.
#pragma once

#include <string>

#include "fmi3Functions.h"
#include "fmi_instance.hpp"
#include "model_slave.hpp"

namespace wriggle {
namespace fmi3 {

using fmi::kError;
using fmi::kInitialization;
using fmi::kInstantiated;
using fmi::kStep;
using fmi::kTerminated;

inline const fmi::Version kVersion{{"Instantiated", "InitializationMode", "StepMode", "Terminated", "Error"},
                                   0x5752474c464d4933ULL,  // "WRGLFMI3"
                                   "FMUState"};

// The states in which each call is allowed (FMI 3.0, co-simulation without event mode).
namespace allowed {
constexpr unsigned kAny = fmi::kAnyState;
constexpr unsigned get = kInitialization | kStep | kTerminated | kError;
constexpr unsigned set = kInstantiated | kInitialization | kStep;
constexpr unsigned fmi3SetDebugLogging = kAny;
constexpr unsigned fmi3EnterInitializationMode = kInstantiated;
constexpr unsigned fmi3ExitInitializationMode = kInitialization;
constexpr unsigned fmi3Terminate = kStep;
constexpr unsigned fmi3Reset = kAny;
constexpr unsigned fmi3DoStep = kStep;
constexpr unsigned fmi3GetFMUState = fmi::kSaveStates;
constexpr unsigned fmi3SetFMUState = kAny;
constexpr unsigned fmi3FreeFMUState = kAny;
constexpr unsigned fmi3SerializedFMUStateSize = kAny;
constexpr unsigned fmi3SerializeFMUState = kAny;
constexpr unsigned fmi3DeserializeFMUState = kAny;
constexpr unsigned unsupported = kAny;
}  // namespace allowed

// The value reference of the independent variable `time`: after every variable of the table.
template <class M>
fmi3ValueReference independent_vr() {
  return static_cast<fmi3ValueReference>(M::variables().size());
}

inline void emit(const fmi::Logger& l, const std::string&, int status, const char* category, const std::string& message) {
  auto* fn = reinterpret_cast<fmi3LogMessageCallback>(const_cast<void*>(l.callback));
  fn(l.environment, static_cast<fmi3Status>(status), category, message.c_str());
}

template <class S>
using Inst = fmi::Instance<S>;

template <class S, class Body>
fmi3Status guarded(fmi3Instance c, const char* fn, unsigned states, Body&& body) {
  return static_cast<fmi3Status>(fmi::guarded<S>(c, kVersion, fn, states, std::forward<Body>(body)));
}

inline std::string check_arrays(const void* vr, size_t nvr, const void* value, size_t nvalues) {
  if (nvr > 0 && (!vr || !value)) return "null value-reference or value array with nValueReferences > 0";
  if (nvalues != nvr) return "nValues " + std::to_string(nvalues) + " for " + std::to_string(nvr) +
                             " scalar variables (every variable of this FMU is a scalar)";
  return {};
}

template <class S>
fmi3Instance instantiate(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean logging_on,
                         fmi3Boolean event_mode_used, fmi3InstanceEnvironment env, fmi3LogMessageCallback logger) {
  auto complain = [&](const std::string& msg) -> Inst<S>* {
    if (logger) logger(env, fmi3Error, "logStatusError", ("fmi3InstantiateCoSimulation: " + msg).c_str());
    return nullptr;
  };
  if (!name || !*name) return complain("instance name must be a non-empty string");
  if (event_mode_used) return complain("eventModeUsed: this FMU has no event mode (hasEventMode=false)");
  fmi::Logger log{&emit, reinterpret_cast<const void*>(logger), env};
  return fmi::instantiate<S>(kVersion, "fmi3InstantiateCoSimulation", name, token, resources, "instantiationToken", log,
                             logging_on, complain);
}

template <class S>
fmi3Status enter_initialization(fmi3Instance c, fmi3Float64 t0, fmi3Boolean stop_defined, fmi3Float64 t_stop) {
  const char* fn = "fmi3EnterInitializationMode";
  return guarded<S>(c, fn, allowed::fmi3EnterInitializationMode, [&](Inst<S>& i) {
    if (int st = fmi::setup(i, fn, t0, stop_defined, t_stop); st != fmi::kStatusOK) return st;
    return fmi::enter_initialization(i, fn);
  });
}

template <class S>
fmi3Status get_float64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 value[], size_t nv,
                       fmi3ValueReference time_vr) {
  return guarded<S>(c, "fmi3GetFloat64", allowed::get, [&](Inst<S>& i) {
    if (auto e = check_arrays(vr, n, value, nv); !e.empty()) return i.fail("fmi3GetFloat64", e);
    return fmi::get_reals(i, "fmi3GetFloat64", vr, n, value, time_vr);
  });
}

template <class S>
fmi3Status set_float64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 value[], size_t nv,
                       fmi3ValueReference time_vr) {
  return guarded<S>(c, "fmi3SetFloat64", allowed::set, [&](Inst<S>& i) {
    if (auto e = check_arrays(vr, n, value, nv); !e.empty()) return i.fail("fmi3SetFloat64", e);
    return fmi::set_reals(i, "fmi3SetFloat64", vr, n, value, time_vr);
  });
}

// Int32 (Integer variables), Int64 (Enumerations) and Boolean share the slave's int storage;
// each accessor takes only its own type.
template <class S, class T>
fmi3Status get_int(fmi3Instance c, const char* fn, Type type, const fmi3ValueReference vr[], size_t n, T value[],
                   size_t nv) {
  return guarded<S>(c, fn, allowed::get, [&](Inst<S>& i) {
    if (auto e = check_arrays(vr, n, value, nv); !e.empty()) return i.fail(fn, e);
    return fmi::get_ints(i, fn, [type](Type t) { return t == type; }, vr, n, value);
  });
}

template <class S, class T>
fmi3Status set_int(fmi3Instance c, const char* fn, Type type, const fmi3ValueReference vr[], size_t n,
                   const T value[], size_t nv) {
  return guarded<S>(c, fn, allowed::set, [&](Inst<S>& i) {
    if (auto e = check_arrays(vr, n, value, nv); !e.empty()) return i.fail(fn, e);
    return fmi::set_ints(i, fn, [type](Type t) { return t == type; }, vr, n, value, type != Type::boolean);
  });
}

// Getters and setters of types this FMU has no variables of: nValueReferences must be 0.
template <class S>
fmi3Status no_such_type(fmi3Instance c, const char* fn, unsigned states, const void* vr, size_t n) {
  return guarded<S>(c, fn, states, [&](Inst<S>& i) {
    if (n > 0 && !vr) return i.fail(fn, "null value-reference array with nValueReferences > 0");
    if (n > 0)
      return i.fail(fn, S::identifier() + " has no variables of this type (value reference " +
                            std::to_string(static_cast<const fmi3ValueReference*>(vr)[0]) + ")");
    return static_cast<int>(fmi3OK);
  });
}

template <class S>
fmi3Status do_step(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean* event_needed, fmi3Boolean* terminate_sim,
                   fmi3Boolean* early_return, fmi3Float64* last_time) {
  return guarded<S>(c, "fmi3DoStep", allowed::fmi3DoStep, [&](Inst<S>& i) {
    if (!event_needed || !terminate_sim || !early_return || !last_time)
      return i.fail("fmi3DoStep", "null output argument (eventHandlingNeeded, terminateSimulation, earlyReturn, "
                                  "lastSuccessfulTime)");
    *event_needed = false;
    *terminate_sim = false;
    *early_return = false;
    const int st = fmi::do_step(i, "fmi3DoStep", t, h);
    *terminate_sim = fmi::ended(i);
    *last_time = i.slave.time();
    return st;
  });
}

template <class S>
fmi3Status unsupported(fmi3Instance c, const char* fn, const char* why) {
  return guarded<S>(c, fn, allowed::unsupported, [&](Inst<S>& i) { return i.fail(fn, why); });
}

}  // namespace fmi3
}  // namespace wriggle
