// FMI 2.0 co-simulation: the adaptor of the FMI layer (fmi_instance.hpp) to the FMI 2.0 C API.
// WRIGGLE_FMI2_EXPORT(Model) defines every fmi2* entry point of a model's binary FMU around
// ModelSlave<Model>; WRIGGLE_FMI2_EXPORT_SLAVE(Slave) the same around any slave (the exported
// system's).
//
// What it guarantees (tested for every FMU in tests/fmi/):
// - the legal call sequence of the FMI 2.0 co-simulation state machine, as the table `allowed`
//   below states it: a call in a state where the standard does not allow it returns fmi2Error
//   and logs which states allow it;
// - after any fmi2Error the instance is in the error state, from which only getters,
//   fmi2SetFMUstate, fmi2Reset and fmi2FreeInstance lead on (FMI 2.0.4, sec. 2.1.3);
// - every error is reported through the importer's logger (category logStatusError), whether
//   or not debug logging is on; no exception crosses the C boundary;
// - a handle of another FMU type, a freed handle or any other pointer is refused (and reported
//   through a live instance's logger) instead of dereferenced; so are foreign FMU states;
// - fmi2Get/SetFMUstate and state serialization copy the whole slave, so a restored instance
//   continues bit for bit.
#pragma once

#include <cstdarg>
#include <string>

#include "fmi2Functions.h"
#include "fmi_instance.hpp"
#include "model_slave.hpp"

namespace wriggle {
namespace fmi2 {

using fmi::kError;
using fmi::kInitialization;
using fmi::kInstantiated;
using fmi::kStep;
using fmi::kTerminated;

inline const fmi::Version kVersion{{"Instantiated", "InitializationMode", "StepComplete", "Terminated", "Error"},
                                   0x5752474c464d4932ULL,  // "WRGLFMI2"
                                   "FMUstate"};

// The states in which each call is allowed (FMI 2.0.4, co-simulation, sec. 4.2.4 and 2.1.3).
namespace allowed {
constexpr unsigned kAny = fmi::kAnyState;
constexpr unsigned get = kInitialization | kStep | kTerminated | kError;
constexpr unsigned set = kInstantiated | kInitialization | kStep;
constexpr unsigned status = kStep | kTerminated | kError;
constexpr unsigned fmi2SetDebugLogging = kAny;
constexpr unsigned fmi2SetupExperiment = kInstantiated;
constexpr unsigned fmi2EnterInitializationMode = kInstantiated;
constexpr unsigned fmi2ExitInitializationMode = kInitialization;
constexpr unsigned fmi2Terminate = kStep;
constexpr unsigned fmi2Reset = kAny;
constexpr unsigned fmi2DoStep = kStep;
constexpr unsigned fmi2GetFMUstate = fmi::kSaveStates;
constexpr unsigned fmi2SetFMUstate = kAny;
constexpr unsigned fmi2FreeFMUstate = kAny;
constexpr unsigned fmi2SerializedFMUstateSize = kAny;
constexpr unsigned fmi2SerializeFMUstate = kAny;
constexpr unsigned fmi2DeSerializeFMUstate = kAny;
constexpr unsigned unsupported = kAny;
}  // namespace allowed

inline void emit(const fmi::Logger& l, const std::string& instance, int status, const char* category,
                 const std::string& message) {
  auto* fn = reinterpret_cast<fmi2CallbackLogger>(const_cast<void*>(l.callback));
  fn(l.environment, instance.c_str(), static_cast<fmi2Status>(status), category, "%s", message.c_str());
}

template <class S>
using Inst = fmi::Instance<S>;

template <class S, class Body>
fmi2Status guarded(fmi2Component c, const char* fn, unsigned states, Body&& body) {
  return static_cast<fmi2Status>(fmi::guarded<S>(c, kVersion, fn, states, std::forward<Body>(body)));
}

inline std::string check_arrays(const void* vr, const void* value, size_t nvr) {
  if (nvr > 0 && (!vr || !value)) return "null value-reference or value array with nvr > 0";
  return {};
}

template <class S>
fmi2Component instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                          const fmi2CallbackFunctions* functions, fmi2Boolean, fmi2Boolean logging_on) {
  auto complain = [&](const std::string& msg) -> Inst<S>* {
    if (functions && functions->logger)
      functions->logger(functions->componentEnvironment, name ? name : "?", fmi2Error, "logStatusError", "%s",
                        ("fmi2Instantiate: " + msg).c_str());
    return nullptr;
  };
  if (!functions) return nullptr;
  if (!name || !*name) return complain("instance name must be a non-empty string");
  if (type != fmi2CoSimulation)
    return complain(S::identifier() + " is a co-simulation FMU; fmi2ModelExchange is not supported");
  fmi::Logger logger{&emit, reinterpret_cast<const void*>(functions->logger), functions->componentEnvironment};
  return fmi::instantiate<S>(kVersion, "fmi2Instantiate", name, guid, resources, "GUID", logger, logging_on != fmi2False,
                             complain);
}

// Integer and Enumeration values through fmi2Get/SetInteger, Booleans through fmi2Get/SetBoolean.
inline bool integer_typed(Type t) { return t != Type::boolean; }
inline bool boolean_typed(Type t) { return t == Type::boolean; }

template <class S, class T>
fmi2Status get_ints(fmi2Component c, const char* fn, const fmi2ValueReference vr[], size_t n, T value[], bool boolean) {
  return guarded<S>(c, fn, allowed::get, [&](Inst<S>& i) {
    if (auto e = check_arrays(vr, value, n); !e.empty()) return i.fail(fn, e);
    return fmi::get_ints(i, fn, boolean ? boolean_typed : integer_typed, vr, n, value);
  });
}

template <class S, class T>
fmi2Status set_ints(fmi2Component c, const char* fn, const fmi2ValueReference vr[], size_t n, const T value[],
                    bool boolean) {
  return guarded<S>(c, fn, allowed::set, [&](Inst<S>& i) {
    if (auto e = check_arrays(vr, value, n); !e.empty()) return i.fail(fn, e);
    return fmi::set_ints(i, fn, boolean ? boolean_typed : integer_typed, vr, n, value);
  });
}

template <class S>
fmi2Status no_strings(fmi2Component c, const char* fn, unsigned states, const void* vr, size_t n, const void* value) {
  return guarded<S>(c, fn, states, [&](Inst<S>& i) {
    if (auto e = check_arrays(vr, value, n); !e.empty()) return i.fail(fn, e);
    if (n > 0) return i.fail(fn, S::identifier() + " has no String variables");
    return static_cast<int>(fmi2OK);
  });
}

template <class S>
fmi2Status unsupported(fmi2Component c, const char* fn, const char* why) {
  return guarded<S>(c, fn, allowed::unsupported, [&](Inst<S>& i) { return i.fail(fn, why); });
}

// FMU states, where the slave can save them; else refused, saying so.
template <class S, class Body>
fmi2Status with_state(fmi2Component c, const char* fn, unsigned states, Body&& body) {
  if constexpr (S::kCanSaveState) {
    return guarded<S>(c, fn, states, std::forward<Body>(body));
  } else {
    return unsupported<S>(c, fn, "not supported (canGetAndSetFMUstate=false)");
  }
}

// ---- status queries (no asynchronous stepping, so most kinds are fmi2Discard)
template <class S>
fmi2Status get_real_status(fmi2Component c, fmi2StatusKind s, fmi2Real* value) {
  return guarded<S>(c, "fmi2GetRealStatus", allowed::status, [&](Inst<S>& i) {
    if (!value) return i.fail("fmi2GetRealStatus", "null value pointer");
    if (s != fmi2LastSuccessfulTime) return static_cast<int>(fmi2Discard);
    *value = i.slave.time();
    return static_cast<int>(fmi2OK);
  });
}

template <class S>
fmi2Status get_boolean_status(fmi2Component c, fmi2StatusKind s, fmi2Boolean* value) {
  return guarded<S>(c, "fmi2GetBooleanStatus", allowed::status, [&](Inst<S>& i) {
    if (!value) return i.fail("fmi2GetBooleanStatus", "null value pointer");
    if (s != fmi2Terminated) return static_cast<int>(fmi2Discard);
    *value = fmi::ended(i) ? fmi2True : fmi2False;
    return static_cast<int>(fmi2OK);
  });
}

template <class S>
fmi2Status discard_status(fmi2Component c, const char* fn, const void* value) {
  return guarded<S>(c, fn, allowed::status, [&](Inst<S>& i) {
    if (!value) return i.fail(fn, "null value pointer");
    return static_cast<int>(fmi2Discard);
  });
}

}  // namespace fmi2
}  // namespace wriggle

// Defines every FMI 2.0 co-simulation entry point around the slave class SLAVE. Use once per FMU.
#define WRIGGLE_FMI2_EXPORT_SLAVE(SLAVE)                                                                  \
  namespace g = ::wriggle::fmi2;                                                                         \
  namespace core = ::wriggle::fmi;                                                                       \
  extern "C" {                                                                                           \
  const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }                                   \
  const char* fmi2GetVersion(void) { return fmi2Version; }                                               \
  fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {   \
    return g::guarded<SLAVE>(c, "fmi2SetDebugLogging", g::allowed::fmi2SetDebugLogging, [&](auto& i) {   \
      return core::set_debug_logging(i, "fmi2SetDebugLogging", on != fmi2False, n, cats);                \
    });                                                                                                  \
  }                                                                                                      \
  fmi2Component fmi2Instantiate(fmi2String n, fmi2Type t, fmi2String guid, fmi2String res,               \
                                const fmi2CallbackFunctions* f, fmi2Boolean vis, fmi2Boolean log) {      \
    return g::instantiate<SLAVE>(n, t, guid, res, f, vis, log);                                          \
  }                                                                                                      \
  void fmi2FreeInstance(fmi2Component c) { core::free_instance<SLAVE>(c, g::kVersion, "fmi2FreeInstance"); } \
  fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean, fmi2Real, fmi2Real t0, fmi2Boolean sd,    \
                                 fmi2Real ts) {                                                          \
    return g::guarded<SLAVE>(c, "fmi2SetupExperiment", g::allowed::fmi2SetupExperiment, [&](auto& i) {   \
      return core::setup(i, "fmi2SetupExperiment", t0, sd != fmi2False, ts);                             \
    });                                                                                                  \
  }                                                                                                      \
  fmi2Status fmi2EnterInitializationMode(fmi2Component c) {                                              \
    return g::guarded<SLAVE>(c, "fmi2EnterInitializationMode", g::allowed::fmi2EnterInitializationMode,  \
                             [&](auto& i) { return core::enter_initialization(i, "fmi2EnterInitializationMode"); }); \
  }                                                                                                      \
  fmi2Status fmi2ExitInitializationMode(fmi2Component c) {                                               \
    return g::guarded<SLAVE>(c, "fmi2ExitInitializationMode", g::allowed::fmi2ExitInitializationMode,    \
                             [&](auto& i) { return core::exit_initialization(i, "fmi2ExitInitializationMode"); }); \
  }                                                                                                      \
  fmi2Status fmi2Terminate(fmi2Component c) {                                                            \
    return g::guarded<SLAVE>(c, "fmi2Terminate", g::allowed::fmi2Terminate,                              \
                             [&](auto& i) { return core::terminate(i, "fmi2Terminate"); });               \
  }                                                                                                      \
  fmi2Status fmi2Reset(fmi2Component c) {                                                                \
    return g::guarded<SLAVE>(c, "fmi2Reset", g::allowed::fmi2Reset,                                      \
                             [&](auto& i) { return core::reset(i, "fmi2Reset"); });                       \
  }                                                                                                      \
  fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {       \
    return g::guarded<SLAVE>(c, "fmi2GetReal", g::allowed::get, [&](auto& i) {                           \
      if (auto e = g::check_arrays(vr, v, n); !e.empty()) return i.fail("fmi2GetReal", e);               \
      return core::get_reals(i, "fmi2GetReal", vr, n, v);                                                \
    });                                                                                                  \
  }                                                                                                      \
  fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) { \
    return g::get_ints<SLAVE>(c, "fmi2GetInteger", vr, n, v, false);                                     \
  }                                                                                                      \
  fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { \
    return g::get_ints<SLAVE>(c, "fmi2GetBoolean", vr, n, v, true);                                      \
  }                                                                                                      \
  fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {   \
    return g::no_strings<SLAVE>(c, "fmi2GetString", g::allowed::get, vr, n, v);                          \
  }                                                                                                      \
  fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) { \
    return g::guarded<SLAVE>(c, "fmi2SetReal", g::allowed::set, [&](auto& i) {                           \
      if (auto e = g::check_arrays(vr, v, n); !e.empty()) return i.fail("fmi2SetReal", e);               \
      return core::set_reals(i, "fmi2SetReal", vr, n, v);                                                \
    });                                                                                                  \
  }                                                                                                      \
  fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,                    \
                            const fmi2Integer v[]) {                                                     \
    return g::set_ints<SLAVE>(c, "fmi2SetInteger", vr, n, v, false);                                     \
  }                                                                                                      \
  fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,                    \
                            const fmi2Boolean v[]) {                                                     \
    return g::set_ints<SLAVE>(c, "fmi2SetBoolean", vr, n, v, true);                                      \
  }                                                                                                      \
  fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,                     \
                           const fmi2String v[]) {                                                       \
    return g::no_strings<SLAVE>(c, "fmi2SetString", g::allowed::set, vr, n, v);                          \
  }                                                                                                      \
  fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* s) {                                         \
    return g::with_state<SLAVE>(c, "fmi2GetFMUstate", g::allowed::fmi2GetFMUstate, [&](auto& i) {       \
      return core::get_state(i, "fmi2GetFMUstate", s);                                                   \
    });                                                                                                  \
  }                                                                                                      \
  fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {                                          \
    return g::with_state<SLAVE>(c, "fmi2SetFMUstate", g::allowed::fmi2SetFMUstate, [&](auto& i) {       \
      return core::set_state(i, "fmi2SetFMUstate", s);                                                   \
    });                                                                                                  \
  }                                                                                                      \
  fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* s) {                                        \
    return g::with_state<SLAVE>(c, "fmi2FreeFMUstate", g::allowed::fmi2FreeFMUstate, [&](auto& i) {     \
      return core::free_state(i, "fmi2FreeFMUstate", s);                                                 \
    });                                                                                                  \
  }                                                                                                      \
  fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t* n) {                    \
    return g::with_state<SLAVE>(c, "fmi2SerializedFMUstateSize", g::allowed::fmi2SerializedFMUstateSize, \
                                [&](auto& i) { return core::serialized_state_size(i, "fmi2SerializedFMUstateSize", s, n); }); \
  }                                                                                                      \
  fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {            \
    return g::with_state<SLAVE>(c, "fmi2SerializeFMUstate", g::allowed::fmi2SerializeFMUstate, [&](auto& i) { \
      return core::serialize_state(i, "fmi2SerializeFMUstate", s, reinterpret_cast<unsigned char*>(b), n); \
    });                                                                                                  \
  }                                                                                                      \
  fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate* s) {   \
    return g::with_state<SLAVE>(c, "fmi2DeSerializeFMUstate", g::allowed::fmi2DeSerializeFMUstate, [&](auto& i) { \
      return core::deserialize_state(i, "fmi2DeSerializeFMUstate", reinterpret_cast<const unsigned char*>(b), n, s); \
    });                                                                                                  \
  }                                                                                                      \
  fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference[], size_t,           \
                                          const fmi2ValueReference[], size_t, const fmi2Real[],          \
                                          fmi2Real[]) {                                                  \
    return g::unsupported<SLAVE>(c, "fmi2GetDirectionalDerivative",                                      \
                                 "not provided (providesDirectionalDerivative=false)");                  \
  }                                                                                                      \
  fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t,            \
                                         const fmi2Integer[], const fmi2Real[]) {                        \
    return g::unsupported<SLAVE>(c, "fmi2SetRealInputDerivatives",                                       \
                                 "not supported (canInterpolateInputs=false)");                          \
  }                                                                                                      \
  fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t,           \
                                          const fmi2Integer[], fmi2Real[]) {                             \
    return g::unsupported<SLAVE>(c, "fmi2GetRealOutputDerivatives",                                      \
                                 "not supported (maxOutputDerivativeOrder=0)");                          \
  }                                                                                                      \
  fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean) {                          \
    return g::guarded<SLAVE>(c, "fmi2DoStep", g::allowed::fmi2DoStep,                                    \
                             [&](auto& i) { return core::do_step(i, "fmi2DoStep", t, h); });             \
  }                                                                                                      \
  fmi2Status fmi2CancelStep(fmi2Component c) {                                                           \
    return g::unsupported<SLAVE>(c, "fmi2CancelStep", "not supported (steps are synchronous)");          \
  }                                                                                                      \
  fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind, fmi2Status* v) {                       \
    return g::discard_status<SLAVE>(c, "fmi2GetStatus", v);                                              \
  }                                                                                                      \
  fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real* v) {                   \
    return g::get_real_status<SLAVE>(c, s, v);                                                           \
  }                                                                                                      \
  fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind, fmi2Integer* v) {               \
    return g::discard_status<SLAVE>(c, "fmi2GetIntegerStatus", v);                                       \
  }                                                                                                      \
  fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean* v) {             \
    return g::get_boolean_status<SLAVE>(c, s, v);                                                        \
  }                                                                                                      \
  fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind, fmi2String* v) {                 \
    return g::discard_status<SLAVE>(c, "fmi2GetStringStatus", v);                                        \
  }                                                                                                      \
  }

// Every FMI 2.0 co-simulation entry point of a model class's FMU.
#define WRIGGLE_FMI2_EXPORT(MODEL) WRIGGLE_FMI2_EXPORT_SLAVE(::wriggle::ModelSlave<MODEL>)
