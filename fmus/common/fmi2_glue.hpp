// FMI 2.0 co-simulation glue, written once for every model. WRIGGLE_FMI2_EXPORT(Model) at the
// end of this file defines every fmi2* entry point of a binary FMU around Runner<Model>.
//
// What it guarantees (tested for every FMU in tests/test_fmi_layer.py):
// - the legal call sequence of the FMI 2.0 co-simulation state machine: a call in a state
//   where the standard does not allow it returns fmi2Error and logs which states allow it;
// - after any fmi2Error the instance is in the error state, from which only getters,
//   fmi2SetFMUstate, fmi2Reset and fmi2FreeInstance lead on (FMI 2.0.4, sec. 2.1.3);
// - every error is reported through the importer's logger (category logStatusError),
//   whether or not debug logging is on; no exception crosses the C boundary;
// - each fmi2Instantiate owns all it uses; the one shared object per FMU binary is the
//   registry of its live instances, so that a handle of another FMU type, a freed handle or
//   any other pointer is refused (and reported through a live instance's logger) instead of
//   dereferenced;
// - fmi2Get/SetFMUstate and state serialization copy the whole state, so a restored
//   instance continues bit for bit. States handed out are tracked, so a foreign or freed
//   pointer is refused instead of dereferenced.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <mutex>
#include <unordered_set>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "fmi2Functions.h"
#include "runner.hpp"

namespace wriggle {
namespace fmi2 {

enum Mode : unsigned {
  kInstantiated = 1u << 0,
  kInitialization = 1u << 1,
  kStepComplete = 1u << 2,
  kTerminated = 1u << 3,
  kError = 1u << 4,
};
constexpr unsigned kAnyMode = kInstantiated | kInitialization | kStepComplete | kTerminated | kError;

inline const char* mode_name(unsigned m) {
  switch (m) {
    case kInstantiated: return "Instantiated";
    case kInitialization: return "InitializationMode";
    case kStepComplete: return "StepComplete";
    case kTerminated: return "Terminated";
    case kError: return "Error";
  }
  return "?";
}

inline std::string mode_list(unsigned mask) {
  std::string s;
  for (unsigned m = 1; m <= kError; m <<= 1)
    if (mask & m) s += (s.empty() ? "" : ", ") + std::string(mode_name(m));
  return s;
}

// The tag at the start of every instance: "WRGLFMI2" mixed with the model's fingerprint, so
// that each FMU type (and version) has its own.
template <class M>
std::uint64_t instance_tag() {
  static const std::uint64_t tag = 0x5752474c464d4932ULL ^ model_fingerprint<M>();
  return tag;
}

template <class M>
struct Instance {
  using Snapshot = typename Runner<M>::Snapshot;
  struct SavedState {
    Snapshot snapshot;
    unsigned mode;
  };

  std::uint64_t magic = instance_tag<M>();
  std::string name;
  fmi2CallbackFunctions callbacks{};
  bool debug_logging = false;
  bool log_calls = false;   // category logCalls: every FMI call (verbose; asked for by name)
  bool log_events = false;  // category logEvents: the life cycle (loggingOn at instantiation turns it on)
  unsigned mode = kInstantiated;
  Runner<M> runner;
  std::vector<std::unique_ptr<SavedState>> states;

  void log(fmi2Status status, const char* category, const std::string& message) const {
    if (callbacks.logger)
      callbacks.logger(callbacks.componentEnvironment, name.c_str(), status, category, "%s",
                       message.c_str());
  }

  // An informational message of the life cycle, when logEvents is on.
  void event(const std::string& message) const {
    if (log_events) log(fmi2OK, "logEvents", message);
  }

  fmi2Status fail(const char* fn, const std::string& message) {
    log(fmi2Error, "logStatusError", std::string(fn) + ": " + message);
    mode = kError;
    return fmi2Error;
  }

  SavedState* find_state(fmi2FMUstate s) {
    for (auto& p : states)
      if (p.get() == s) return p.get();
    return nullptr;
  }
};

// The live instances of this FMU binary. Lookups of the most recent handle take no lock (an
// importer calls one instance many times in a row); any other handle is looked up under the
// lock. Never destroyed, so a call during static destruction still finds it.
template <class M>
struct Registry {
  std::mutex mutex;
  std::unordered_set<const void*> live;
  std::atomic<const void*> recent{nullptr};
  const Instance<M>* newest = nullptr;  // whose logger reports a refused handle
};

template <class M>
Registry<M>& registry() {
  static auto* r = new Registry<M>();
  return *r;
}

template <class M>
void report_bad_handle(Registry<M>& r, const void* c, const char* fn) {
  if (!r.newest || !r.newest->callbacks.logger) return;  // no live instance to report through
  char addr[32];
  std::snprintf(addr, sizeof addr, "%p", c);
  r.newest->log(fmi2Error, "logStatusError",
                std::string(fn) + ": handle " + addr + " is not a live " + M::info.identifier +
                    " instance (freed, or from another FMU); the call is refused");
}

// The instance behind a handle, or null (after reporting it) if the handle is not a live
// instance of this FMU.
template <class M>
Instance<M>* cast(fmi2Component c, const char* fn = "fmi2 call") {
  if (!c) return nullptr;
  auto& r = registry<M>();
  if (r.recent.load(std::memory_order_acquire) != c) {
    std::lock_guard<std::mutex> lock(r.mutex);
    if (!r.live.count(c)) {
      report_bad_handle(r, c, fn);
      return nullptr;
    }
    r.recent.store(c, std::memory_order_release);
  }
  auto* inst = static_cast<Instance<M>*>(c);
  return inst->magic == instance_tag<M>() ? inst : nullptr;
}

// Runs body(instance) if the instance is in one of the allowed modes; turns a refusal, an
// error message or an exception into fmi2Error with a log line.
template <class M, class Body>
fmi2Status guarded(fmi2Component c, const char* fn, unsigned allowed, Body&& body) {
  Instance<M>* inst = cast<M>(c, fn);
  if (!inst) return fmi2Error;  // not a live instance of this FMU: reported through another, if any
  if (!(inst->mode & allowed))
    return inst->fail(fn, std::string("not allowed in state ") + mode_name(inst->mode) +
                              " (allowed in: " + mode_list(allowed) + ")");
  if (inst->log_calls) inst->log(fmi2OK, "logCalls", fn);
  try {
    return body(*inst);
  } catch (const std::exception& e) {
    return inst->fail(fn, std::string("internal error: ") + e.what());
  } catch (...) {
    return inst->fail(fn, "internal error");
  }
}

inline std::string check_arrays(const void* vr, const void* value, size_t nvr) {
  if (nvr > 0 && (!vr || !value)) return "null value-reference or value array with nvr > 0";
  return {};
}

template <class M>
fmi2Component instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String,
                          const fmi2CallbackFunctions* functions, fmi2Boolean, fmi2Boolean logging_on) {
  auto complain = [&](const std::string& msg) -> fmi2Component {
    if (functions && functions->logger)
      functions->logger(functions->componentEnvironment, name ? name : "?", fmi2Error,
                        "logStatusError", "%s", ("fmi2Instantiate: " + msg).c_str());
    return nullptr;
  };
  if (!functions) return nullptr;
  if (!name || !*name) return complain("instance name must be a non-empty string");
  if (type != fmi2CoSimulation)
    return complain(std::string(M::info.identifier) + " is a co-simulation FMU; fmi2ModelExchange is not supported");
  const std::string expected = model_guid<M>();
  if (!guid || expected != guid)
    return complain(std::string("GUID ") + (guid ? guid : "(null)") + " does not match this binary's " +
                    expected + "; modelDescription.xml and binary are from different builds");
  try {
    auto inst = std::make_unique<Instance<M>>();
    inst->name = name;
    inst->callbacks = *functions;
    inst->debug_logging = logging_on != fmi2False;
    inst->log_events = inst->debug_logging;  // loggingOn: errors, warnings and the life cycle
    inst->event(std::string("fmi2Instantiate: ") + M::info.identifier + " " + M::info.version + ", GUID " +
                expected + ", instance '" + inst->name + "'");
    auto& r = registry<M>();
    std::lock_guard<std::mutex> lock(r.mutex);
    r.live.insert(inst.get());
    r.newest = inst.get();
    return inst.release();
  } catch (...) {
    return complain("out of memory");
  }
}

template <class M>
void free_instance(fmi2Component c) {
  Instance<M>* inst = cast<M>(c, "fmi2FreeInstance");
  if (!inst) return;  // not live: freeing it again or a foreign pointer is refused, not a double free
  {
    auto& r = registry<M>();
    std::lock_guard<std::mutex> lock(r.mutex);
    r.live.erase(inst);
    r.recent.store(nullptr, std::memory_order_release);
    if (r.newest == inst)
      r.newest = r.live.empty() ? nullptr : static_cast<const Instance<M>*>(*r.live.begin());
  }
  delete inst;
}

template <class M>
fmi2Status set_debug_logging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
  return guarded<M>(c, "fmi2SetDebugLogging", kAnyMode, [&](Instance<M>& i) {
    if (n > 0 && !cats) return i.fail("fmi2SetDebugLogging", "null category array with nCategories > 0");
    i.debug_logging = on != fmi2False;
    if (n == 0) { i.log_calls = i.log_events = i.debug_logging; return fmi2OK; }  // every category
    fmi2Status st = fmi2OK;
    for (size_t k = 0; k < n; ++k) {
      const std::string cat = cats[k] ? cats[k] : "";
      if (cat == "logCalls") i.log_calls = i.debug_logging;
      else if (cat == "logEvents") i.log_events = i.debug_logging;
      else if (cat != "logStatusError" && cat != "logStatusWarning") {
        i.log(fmi2Warning, "logStatusWarning",
              "fmi2SetDebugLogging: unknown log category '" + cat +
                  "' (known: logStatusError, logStatusWarning, logEvents, logCalls)");
        st = fmi2Warning;
      }
    }
    return st;
  });
}

template <class M>
fmi2Status setup_experiment(fmi2Component c, fmi2Boolean, fmi2Real, fmi2Real t0, fmi2Boolean stop_defined,
                            fmi2Real t_stop) {
  return guarded<M>(c, "fmi2SetupExperiment", kInstantiated, [&](Instance<M>& i) {
    if (auto e = i.runner.set_start_time(t0); !e.empty()) return i.fail("fmi2SetupExperiment", e);
    if (stop_defined)
      if (auto e = i.runner.set_stop_time(t_stop); !e.empty()) return i.fail("fmi2SetupExperiment", e);
    return fmi2OK;
  });
}

template <class M>
fmi2Status enter_initialization(fmi2Component c) {
  return guarded<M>(c, "fmi2EnterInitializationMode", kInstantiated, [&](Instance<M>& i) {
    i.mode = kInitialization;
    return fmi2OK;
  });
}

template <class M>
fmi2Status exit_initialization(fmi2Component c) {
  return guarded<M>(c, "fmi2ExitInitializationMode", kInitialization, [&](Instance<M>& i) {
    if (auto e = i.runner.initialize(); !e.empty()) return i.fail("fmi2ExitInitializationMode", e);
    i.mode = kStepComplete;
    i.event("fmi2ExitInitializationMode: initialized at t = " + std::to_string(i.runner.time()) + " s");
    return fmi2OK;
  });
}

template <class M>
fmi2Status terminate(fmi2Component c) {
  return guarded<M>(c, "fmi2Terminate", kStepComplete, [&](Instance<M>& i) {
    i.mode = kTerminated;
    i.event("fmi2Terminate: terminated at t = " + std::to_string(i.runner.time()) + " s");
    return fmi2OK;
  });
}

template <class M>
fmi2Status reset(fmi2Component c) {
  return guarded<M>(c, "fmi2Reset", kAnyMode, [&](Instance<M>& i) {
    i.runner.reset();
    i.mode = kInstantiated;
    i.event("fmi2Reset: back to the instantiated state, start values restored");
    return fmi2OK;
  });
}

constexpr unsigned kGetModes = kInitialization | kStepComplete | kTerminated | kError;
constexpr unsigned kSetModes = kInstantiated | kInitialization | kStepComplete;

template <class M>
fmi2Status get_real(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
  return guarded<M>(c, "fmi2GetReal", kGetModes, [&](Instance<M>& i) {
    if (auto e = check_arrays(vr, value, n); !e.empty()) return i.fail("fmi2GetReal", e);
    for (size_t k = 0; k < n; ++k)
      if (auto e = i.runner.get_real(vr[k], value[k]); !e.empty()) return i.fail("fmi2GetReal", e);
    return fmi2OK;
  });
}

template <class M>
fmi2Status set_real(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
  return guarded<M>(c, "fmi2SetReal", kSetModes, [&](Instance<M>& i) {
    if (auto e = check_arrays(vr, value, n); !e.empty()) return i.fail("fmi2SetReal", e);
    for (size_t k = 0; k < n; ++k)
      if (auto e = i.runner.set_real(vr[k], value[k]); !e.empty()) return i.fail("fmi2SetReal", e);
    return fmi2OK;
  });
}

// Integer, Boolean and Enumeration variables share int storage; the type check is the
// runner's. Boolean and integer getters differ only in the C type, both int here.
template <class M>
fmi2Status get_int(fmi2Component c, const char* fn, const fmi2ValueReference vr[], size_t n, int value[],
                   bool boolean) {
  return guarded<M>(c, fn, kGetModes, [&](Instance<M>& i) {
    if (auto e = check_arrays(vr, value, n); !e.empty()) return i.fail(fn, e);
    for (size_t k = 0; k < n; ++k) {
      const auto* v = i.runner.lookup(vr[k]);
      if (v && (v->type == Type::boolean) != boolean)
        return i.fail(fn, v->name + " is of type " + to_string(v->type));
      if (auto e = i.runner.get_int(vr[k], value[k]); !e.empty()) return i.fail(fn, e);
    }
    return fmi2OK;
  });
}

template <class M>
fmi2Status set_int(fmi2Component c, const char* fn, const fmi2ValueReference vr[], size_t n, const int value[],
                   bool boolean) {
  return guarded<M>(c, fn, kSetModes, [&](Instance<M>& i) {
    if (auto e = check_arrays(vr, value, n); !e.empty()) return i.fail(fn, e);
    for (size_t k = 0; k < n; ++k) {
      const auto* v = i.runner.lookup(vr[k]);
      if (v && (v->type == Type::boolean) != boolean)
        return i.fail(fn, v->name + " is of type " + to_string(v->type));
      if (auto e = i.runner.set_int(vr[k], value[k]); !e.empty()) return i.fail(fn, e);
    }
    return fmi2OK;
  });
}

template <class M>
fmi2Status no_strings(fmi2Component c, const char* fn, unsigned modes, const void* vr, size_t n,
                      const void* value) {
  return guarded<M>(c, fn, modes, [&](Instance<M>& i) {
    if (auto e = check_arrays(vr, value, n); !e.empty()) return i.fail(fn, e);
    if (n > 0) return i.fail(fn, std::string(M::info.identifier) + " has no String variables");
    return fmi2OK;
  });
}

template <class M>
fmi2Status do_step(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean) {
  return guarded<M>(c, "fmi2DoStep", kStepComplete, [&](Instance<M>& i) {
    if (auto e = i.runner.do_step(t, h); !e.empty()) return i.fail("fmi2DoStep", e);
    return fmi2OK;
  });
}

template <class M>
fmi2Status unsupported(fmi2Component c, const char* fn, const char* why) {
  return guarded<M>(c, fn, kAnyMode, [&](Instance<M>& i) { return i.fail(fn, why); });
}

// ---- status queries (no asynchronous stepping, so most kinds are fmi2Discard)
constexpr unsigned kStatusModes = kStepComplete | kTerminated | kError;

template <class M>
fmi2Status get_real_status(fmi2Component c, fmi2StatusKind s, fmi2Real* value) {
  return guarded<M>(c, "fmi2GetRealStatus", kStatusModes, [&](Instance<M>& i) {
    if (!value) return i.fail("fmi2GetRealStatus", "null value pointer");
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *value = i.runner.time();
    return fmi2OK;
  });
}

template <class M>
fmi2Status get_boolean_status(fmi2Component c, fmi2StatusKind s, fmi2Boolean* value) {
  return guarded<M>(c, "fmi2GetBooleanStatus", kStatusModes, [&](Instance<M>& i) {
    if (!value) return i.fail("fmi2GetBooleanStatus", "null value pointer");
    if (s != fmi2Terminated) return fmi2Discard;
    *value = fmi2False;
    return fmi2OK;
  });
}

template <class M>
fmi2Status discard_status(fmi2Component c, const char* fn, const void* value) {
  return guarded<M>(c, fn, kStatusModes, [&](Instance<M>& i) {
    if (!value) return i.fail(fn, "null value pointer");
    return fmi2Discard;
  });
}

// ---- FMU state
constexpr unsigned kSaveModes = kInstantiated | kInitialization | kStepComplete | kTerminated;

template <class M>
fmi2Status get_state(fmi2Component c, fmi2FMUstate* state) {
  return guarded<M>(c, "fmi2GetFMUstate", kSaveModes, [&](Instance<M>& i) {
    if (!state) return i.fail("fmi2GetFMUstate", "null FMUstate pointer");
    typename Instance<M>::SavedState* s = nullptr;
    if (*state) {
      s = i.find_state(*state);
      if (!s) return i.fail("fmi2GetFMUstate", "*FMUstate is neither NULL nor a state of this instance");
    } else {
      i.states.push_back(std::make_unique<typename Instance<M>::SavedState>());
      s = i.states.back().get();
    }
    s->snapshot = i.runner.snapshot();
    s->mode = i.mode;
    *state = s;
    return fmi2OK;
  });
}

template <class M>
fmi2Status set_state(fmi2Component c, fmi2FMUstate state) {
  return guarded<M>(c, "fmi2SetFMUstate", kAnyMode, [&](Instance<M>& i) {
    auto* s = i.find_state(state);
    if (!s) return i.fail("fmi2SetFMUstate", "not a state of this instance (freed, foreign or null)");
    i.runner.restore(s->snapshot);
    i.mode = s->mode;
    i.event("fmi2SetFMUstate: state of t = " + std::to_string(i.runner.time()) + " s restored");
    return fmi2OK;
  });
}

template <class M>
fmi2Status free_state(fmi2Component c, fmi2FMUstate* state) {
  return guarded<M>(c, "fmi2FreeFMUstate", kAnyMode, [&](Instance<M>& i) {
    if (!state) return i.fail("fmi2FreeFMUstate", "null FMUstate pointer");
    if (!*state) return fmi2OK;  // freeing NULL is a no-op, as with free()
    auto it = std::find_if(i.states.begin(), i.states.end(),
                           [&](const auto& p) { return p.get() == *state; });
    if (it == i.states.end()) return i.fail("fmi2FreeFMUstate", "not a state of this instance");
    i.states.erase(it);
    *state = nullptr;
    return fmi2OK;
  });
}

template <class M>
constexpr size_t serialized_size() { return Runner<M>::serialized_size() + sizeof(std::uint32_t); }

template <class M>
fmi2Status serialized_state_size(fmi2Component c, fmi2FMUstate state, size_t* size) {
  return guarded<M>(c, "fmi2SerializedFMUstateSize", kAnyMode, [&](Instance<M>& i) {
    if (!size) return i.fail("fmi2SerializedFMUstateSize", "null size pointer");
    if (!i.find_state(state)) return i.fail("fmi2SerializedFMUstateSize", "not a state of this instance");
    *size = serialized_size<M>();
    return fmi2OK;
  });
}

template <class M>
fmi2Status serialize_state(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
  return guarded<M>(c, "fmi2SerializeFMUstate", kAnyMode, [&](Instance<M>& i) {
    auto* s = i.find_state(state);
    if (!s) return i.fail("fmi2SerializeFMUstate", "not a state of this instance");
    if (!bytes || size != serialized_size<M>())
      return i.fail("fmi2SerializeFMUstate", "buffer of " + std::to_string(size) + " bytes; the state needs " +
                                                 std::to_string(serialized_size<M>()));
    // Serialize from a runner holding the saved snapshot.
    Runner<M> r;
    r.restore(s->snapshot);
    auto* out = reinterpret_cast<unsigned char*>(bytes);
    r.serialize(out);
    const std::uint32_t mode = s->mode;
    std::memcpy(out + Runner<M>::serialized_size(), &mode, sizeof mode);
    return fmi2OK;
  });
}

template <class M>
fmi2Status deserialize_state(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate* state) {
  return guarded<M>(c, "fmi2DeSerializeFMUstate", kAnyMode, [&](Instance<M>& i) {
    if (!state) return i.fail("fmi2DeSerializeFMUstate", "null FMUstate pointer");
    if (size != serialized_size<M>() || !bytes)
      return i.fail("fmi2DeSerializeFMUstate", "serialized state has " + std::to_string(size) +
                                                   " bytes; expected " + std::to_string(serialized_size<M>()));
    auto saved = std::make_unique<typename Instance<M>::SavedState>();
    const auto* in = reinterpret_cast<const unsigned char*>(bytes);
    if (auto e = Runner<M>::deserialize(in, Runner<M>::serialized_size(), saved->snapshot); !e.empty())
      return i.fail("fmi2DeSerializeFMUstate", e);
    std::uint32_t mode = 0;
    std::memcpy(&mode, in + Runner<M>::serialized_size(), sizeof mode);
    if (!(mode & kSaveModes) || (mode & (mode - 1)) != 0)
      return i.fail("fmi2DeSerializeFMUstate", "serialized state has an invalid mode word " + std::to_string(mode));
    saved->mode = mode;
    if (*state) {
      auto* existing = i.find_state(*state);
      if (!existing) return i.fail("fmi2DeSerializeFMUstate", "*FMUstate is neither NULL nor a state of this instance");
      *existing = *saved;
      return fmi2OK;
    }
    i.states.push_back(std::move(saved));
    *state = i.states.back().get();
    return fmi2OK;
  });
}

}  // namespace fmi2
}  // namespace wriggle

// Defines every FMI 2.0 co-simulation entry point for model class MODEL. Use once per FMU.
#define WRIGGLE_FMI2_EXPORT(MODEL)                                                                        \
  namespace g = ::wriggle::fmi2;                                                                         \
  extern "C" {                                                                                           \
  const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }                                   \
  const char* fmi2GetVersion(void) { return fmi2Version; }                                               \
  fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {   \
    return g::set_debug_logging<MODEL>(c, on, n, cats);                                                  \
  }                                                                                                      \
  fmi2Component fmi2Instantiate(fmi2String n, fmi2Type t, fmi2String guid, fmi2String res,               \
                                const fmi2CallbackFunctions* f, fmi2Boolean vis, fmi2Boolean log) {      \
    return g::instantiate<MODEL>(n, t, guid, res, f, vis, log);                                          \
  }                                                                                                      \
  void fmi2FreeInstance(fmi2Component c) { g::free_instance<MODEL>(c); }                                 \
  fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0,             \
                                 fmi2Boolean sd, fmi2Real ts) {                                          \
    return g::setup_experiment<MODEL>(c, td, tol, t0, sd, ts);                                           \
  }                                                                                                      \
  fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return g::enter_initialization<MODEL>(c); }  \
  fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return g::exit_initialization<MODEL>(c); }    \
  fmi2Status fmi2Terminate(fmi2Component c) { return g::terminate<MODEL>(c); }                           \
  fmi2Status fmi2Reset(fmi2Component c) { return g::reset<MODEL>(c); }                                   \
  fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {       \
    return g::get_real<MODEL>(c, vr, n, v);                                                              \
  }                                                                                                      \
  fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) { \
    return g::get_int<MODEL>(c, "fmi2GetInteger", vr, n, v, false);                                      \
  }                                                                                                      \
  fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { \
    return g::get_int<MODEL>(c, "fmi2GetBoolean", vr, n, v, true);                                       \
  }                                                                                                      \
  fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {   \
    return g::no_strings<MODEL>(c, "fmi2GetString", g::kGetModes, vr, n, v);                             \
  }                                                                                                      \
  fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) { \
    return g::set_real<MODEL>(c, vr, n, v);                                                              \
  }                                                                                                      \
  fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,                    \
                            const fmi2Integer v[]) {                                                     \
    return g::set_int<MODEL>(c, "fmi2SetInteger", vr, n, v, false);                                      \
  }                                                                                                      \
  fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,                    \
                            const fmi2Boolean v[]) {                                                     \
    return g::set_int<MODEL>(c, "fmi2SetBoolean", vr, n, v, true);                                       \
  }                                                                                                      \
  fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,                     \
                           const fmi2String v[]) {                                                       \
    return g::no_strings<MODEL>(c, "fmi2SetString", g::kSetModes, vr, n, v);                             \
  }                                                                                                      \
  fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* s) { return g::get_state<MODEL>(c, s); }     \
  fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { return g::set_state<MODEL>(c, s); }      \
  fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* s) { return g::free_state<MODEL>(c, s); }   \
  fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t* n) {                    \
    return g::serialized_state_size<MODEL>(c, s, n);                                                     \
  }                                                                                                      \
  fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {            \
    return g::serialize_state<MODEL>(c, s, b, n);                                                        \
  }                                                                                                      \
  fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate* s) {   \
    return g::deserialize_state<MODEL>(c, b, n, s);                                                      \
  }                                                                                                      \
  fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference[], size_t,           \
                                          const fmi2ValueReference[], size_t, const fmi2Real[],          \
                                          fmi2Real[]) {                                                  \
    return g::unsupported<MODEL>(c, "fmi2GetDirectionalDerivative",                                      \
                                 "not provided (providesDirectionalDerivative=false)");                  \
  }                                                                                                      \
  fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t,            \
                                         const fmi2Integer[], const fmi2Real[]) {                        \
    return g::unsupported<MODEL>(c, "fmi2SetRealInputDerivatives",                                       \
                                 "not supported (canInterpolateInputs=false)");                          \
  }                                                                                                      \
  fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t,           \
                                          const fmi2Integer[], fmi2Real[]) {                             \
    return g::unsupported<MODEL>(c, "fmi2GetRealOutputDerivatives",                                      \
                                 "not supported (maxOutputDerivativeOrder=0)");                          \
  }                                                                                                      \
  fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_rollback) {              \
    return g::do_step<MODEL>(c, t, h, no_rollback);                                                      \
  }                                                                                                      \
  fmi2Status fmi2CancelStep(fmi2Component c) {                                                           \
    return g::unsupported<MODEL>(c, "fmi2CancelStep", "not supported (steps are synchronous)");          \
  }                                                                                                      \
  fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind, fmi2Status* v) {                       \
    return g::discard_status<MODEL>(c, "fmi2GetStatus", v);                                              \
  }                                                                                                      \
  fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real* v) {                   \
    return g::get_real_status<MODEL>(c, s, v);                                                           \
  }                                                                                                      \
  fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind, fmi2Integer* v) {               \
    return g::discard_status<MODEL>(c, "fmi2GetIntegerStatus", v);                                       \
  }                                                                                                      \
  fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean* v) {             \
    return g::get_boolean_status<MODEL>(c, s, v);                                                        \
  }                                                                                                      \
  fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind, fmi2String* v) {                 \
    return g::discard_status<MODEL>(c, "fmi2GetStringStatus", v);                                        \
  }                                                                                                      \
  }
