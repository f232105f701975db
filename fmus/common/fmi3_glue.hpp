// FMI 3.0 co-simulation glue, beside the FMI 2.0 glue (fmi2_glue.hpp) and around the same
// Runner<Model>: one model class and its variable table give both versions. fmi3_exports.hpp
// defines every fmi3* entry point of a binary from these templates.
//
// What it guarantees (tested for every FMU in tests/test_fmi3.py), as the FMI 2 glue does:
// - the legal call sequence of the FMI 3.0 co-simulation state machine without event mode
//   (Instantiated -> InitializationMode -> StepMode -> Terminated; Reset from any state): a
//   call in a state where the standard does not allow it returns fmi3Error and logs which
//   states allow it; after an fmi3Error the instance is in the error state, from which only
//   getters, fmi3SetFMUState, fmi3Reset and fmi3FreeInstance lead on;
// - every error reported through the importer's logMessage (category logStatusError); no
//   exception crosses the C boundary;
// - a registry of live instances per binary, so a foreign, freed or other FMU's handle is
//   refused instead of dereferenced; FMU states tracked likewise;
// - state get/set/serialize copy the whole runner, so a restored instance continues bit for bit.
// The variables keep their FMI 2 value references; FMI 3's independent variable `time` takes
// the next one (independent_vr<M>()). Real variables are Float64, Integer ones Int32,
// Enumerations Int64 (as FMI 3 accesses them), Booleans Boolean.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_set>
#include <vector>

#include "fmi3Functions.h"
#include "runner.hpp"

namespace wriggle {
namespace fmi3 {

enum Mode : unsigned {
  kInstantiated = 1u << 0,
  kInitialization = 1u << 1,
  kStep = 1u << 2,
  kTerminated = 1u << 3,
  kError = 1u << 4,
};
constexpr unsigned kAnyMode = kInstantiated | kInitialization | kStep | kTerminated | kError;

inline const char* mode_name(unsigned m) {
  switch (m) {
    case kInstantiated: return "Instantiated";
    case kInitialization: return "InitializationMode";
    case kStep: return "StepMode";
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

// The value reference of the independent variable `time`: after every variable of the table.
template <class M>
fmi3ValueReference independent_vr() {
  return static_cast<fmi3ValueReference>(M::variables().size());
}

// "WRGLFMI3" mixed with the model's fingerprint: each FMU type and version has its own tag.
template <class M>
std::uint64_t instance_tag() {
  static const std::uint64_t tag = 0x5752474c464d4933ULL ^ model_fingerprint<M>();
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
  fmi3InstanceEnvironment environment = nullptr;
  fmi3LogMessageCallback logger = nullptr;
  bool debug_logging = false;
  bool log_calls = false;
  bool log_events = false;
  unsigned mode = kInstantiated;
  Runner<M> runner;
  std::vector<std::unique_ptr<SavedState>> states;

  void log(fmi3Status status, const char* category, const std::string& message) const {
    if (logger) logger(environment, status, category, message.c_str());
  }

  void event(const std::string& message) const {
    if (log_events) log(fmi3OK, "logEvents", message);
  }

  fmi3Status fail(const char* fn, const std::string& message) {
    log(fmi3Error, "logStatusError", std::string(fn) + ": " + message);
    mode = kError;
    return fmi3Error;
  }

  SavedState* find_state(fmi3FMUState s) {
    for (auto& p : states)
      if (p.get() == s) return p.get();
    return nullptr;
  }
};

template <class M>
struct Registry {
  std::mutex mutex;
  std::unordered_set<const void*> live;
  std::atomic<const void*> recent{nullptr};
  const Instance<M>* newest = nullptr;  // whose logger reports a refused handle
};

template <class M>
Registry<M>& registry() {
  static auto* r = new Registry<M>();  // never destroyed: a call during static destruction finds it
  return *r;
}

template <class M>
Instance<M>* cast(fmi3Instance c, const char* fn) {
  if (!c) return nullptr;
  auto& r = registry<M>();
  if (r.recent.load(std::memory_order_acquire) != c) {
    std::lock_guard<std::mutex> lock(r.mutex);
    if (!r.live.count(c)) {
      if (r.newest && r.newest->logger) {
        char addr[32];
        std::snprintf(addr, sizeof addr, "%p", c);
        r.newest->log(fmi3Error, "logStatusError",
                      std::string(fn) + ": handle " + addr + " is not a live " + M::info.identifier +
                          " instance (freed, or from another FMU); the call is refused");
      }
      return nullptr;
    }
    r.recent.store(c, std::memory_order_release);
  }
  auto* inst = static_cast<Instance<M>*>(c);
  return inst->magic == instance_tag<M>() ? inst : nullptr;
}

template <class M, class Body>
fmi3Status guarded(fmi3Instance c, const char* fn, unsigned allowed, Body&& body) {
  Instance<M>* inst = cast<M>(c, fn);
  if (!inst) return fmi3Error;
  if (!(inst->mode & allowed))
    return inst->fail(fn, std::string("not allowed in state ") + mode_name(inst->mode) +
                              " (allowed in: " + mode_list(allowed) + ")");
  if (inst->log_calls) inst->log(fmi3OK, "logCalls", fn);
  try {
    return body(*inst);
  } catch (const std::exception& e) {
    return inst->fail(fn, std::string("internal error: ") + e.what());
  } catch (...) {
    return inst->fail(fn, "internal error");
  }
}

inline std::string check_arrays(const void* vr, size_t nvr, const void* value, size_t nvalues) {
  if (nvr > 0 && (!vr || !value)) return "null value-reference or value array with nValueReferences > 0";
  if (nvalues != nvr) return "nValues " + std::to_string(nvalues) + " for " + std::to_string(nvr) +
                             " scalar variables (every variable of this FMU is a scalar)";
  return {};
}

template <class M>
fmi3Instance instantiate(fmi3String name, fmi3String token, fmi3String, fmi3Boolean, fmi3Boolean logging_on,
                         fmi3Boolean event_mode_used, fmi3Boolean, const fmi3ValueReference[], size_t,
                         fmi3InstanceEnvironment env, fmi3LogMessageCallback logger) {
  auto complain = [&](const std::string& msg) -> fmi3Instance {
    if (logger) logger(env, fmi3Error, "logStatusError", ("fmi3InstantiateCoSimulation: " + msg).c_str());
    return nullptr;
  };
  if (!name || !*name) return complain("instance name must be a non-empty string");
  if (event_mode_used) return complain("eventModeUsed: this FMU has no event mode (hasEventMode=false)");
  const std::string expected = model_guid<M>();
  if (!token || expected != token)
    return complain(std::string("instantiationToken ") + (token ? token : "(null)") + " does not match this binary's " +
                    expected + "; modelDescription.xml and binary are from different builds");
  try {
    auto inst = std::make_unique<Instance<M>>();
    inst->name = name;
    inst->environment = env;
    inst->logger = logger;
    inst->debug_logging = logging_on;
    inst->log_events = logging_on;  // loggingOn: errors, warnings and the life cycle
    inst->event(std::string("fmi3InstantiateCoSimulation: ") + M::info.identifier + " " + M::info.version +
                ", instantiationToken " + expected + ", instance '" + inst->name + "'");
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
void free_instance(fmi3Instance c) {
  Instance<M>* inst = cast<M>(c, "fmi3FreeInstance");
  if (!inst) return;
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
fmi3Status set_debug_logging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) {
  return guarded<M>(c, "fmi3SetDebugLogging", kAnyMode, [&](Instance<M>& i) {
    if (n > 0 && !cats) return i.fail("fmi3SetDebugLogging", "null category array with nCategories > 0");
    i.debug_logging = on;
    if (n == 0) { i.log_calls = i.log_events = on; return fmi3OK; }
    fmi3Status st = fmi3OK;
    for (size_t k = 0; k < n; ++k) {
      const std::string cat = cats[k] ? cats[k] : "";
      if (cat == "logCalls") i.log_calls = on;
      else if (cat == "logEvents") i.log_events = on;
      else if (cat != "logStatusError" && cat != "logStatusWarning") {
        i.log(fmi3Warning, "logStatusWarning",
              "fmi3SetDebugLogging: unknown log category '" + cat +
                  "' (known: logStatusError, logStatusWarning, logEvents, logCalls)");
        st = fmi3Warning;
      }
    }
    return st;
  });
}

template <class M>
fmi3Status enter_initialization(fmi3Instance c, fmi3Boolean, fmi3Float64, fmi3Float64 t0, fmi3Boolean stop_defined,
                                fmi3Float64 t_stop) {
  return guarded<M>(c, "fmi3EnterInitializationMode", kInstantiated, [&](Instance<M>& i) {
    if (auto e = i.runner.set_start_time(t0); !e.empty()) return i.fail("fmi3EnterInitializationMode", e);
    if (stop_defined)
      if (auto e = i.runner.set_stop_time(t_stop); !e.empty()) return i.fail("fmi3EnterInitializationMode", e);
    i.mode = kInitialization;
    return fmi3OK;
  });
}

template <class M>
fmi3Status exit_initialization(fmi3Instance c) {
  return guarded<M>(c, "fmi3ExitInitializationMode", kInitialization, [&](Instance<M>& i) {
    if (auto e = i.runner.initialize(); !e.empty()) return i.fail("fmi3ExitInitializationMode", e);
    i.mode = kStep;  // no event mode: straight to Step Mode
    i.event("fmi3ExitInitializationMode: initialized at t = " + std::to_string(i.runner.time()) + " s");
    return fmi3OK;
  });
}

template <class M>
fmi3Status terminate(fmi3Instance c) {
  return guarded<M>(c, "fmi3Terminate", kStep, [&](Instance<M>& i) {
    i.mode = kTerminated;
    i.event("fmi3Terminate: terminated at t = " + std::to_string(i.runner.time()) + " s");
    return fmi3OK;
  });
}

template <class M>
fmi3Status reset(fmi3Instance c) {
  return guarded<M>(c, "fmi3Reset", kAnyMode, [&](Instance<M>& i) {
    i.runner.reset();
    i.mode = kInstantiated;
    i.event("fmi3Reset: back to the instantiated state, start values restored");
    return fmi3OK;
  });
}

constexpr unsigned kGetModes = kInitialization | kStep | kTerminated | kError;
constexpr unsigned kSetModes = kInstantiated | kInitialization | kStep;

template <class M>
fmi3Status get_float64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 value[], size_t nv) {
  return guarded<M>(c, "fmi3GetFloat64", kGetModes, [&](Instance<M>& i) {
    if (auto e = check_arrays(vr, n, value, nv); !e.empty()) return i.fail("fmi3GetFloat64", e);
    for (size_t k = 0; k < n; ++k) {
      if (vr[k] == independent_vr<M>()) { value[k] = i.runner.time(); continue; }
      if (auto e = i.runner.get_real(vr[k], value[k]); !e.empty()) return i.fail("fmi3GetFloat64", e);
    }
    return fmi3OK;
  });
}

template <class M>
fmi3Status set_float64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 value[],
                       size_t nv) {
  return guarded<M>(c, "fmi3SetFloat64", kSetModes, [&](Instance<M>& i) {
    if (auto e = check_arrays(vr, n, value, nv); !e.empty()) return i.fail("fmi3SetFloat64", e);
    for (size_t k = 0; k < n; ++k) {
      if (vr[k] == independent_vr<M>()) return i.fail("fmi3SetFloat64", "time is the independent variable; it is not set");
      if (auto e = i.runner.set_real(vr[k], value[k]); !e.empty()) return i.fail("fmi3SetFloat64", e);
    }
    return fmi3OK;
  });
}

// Int32 (Integer variables), Int64 (Enumerations) and Boolean share the runner's int storage;
// each accessor takes only its own type.
template <class M, class T>
fmi3Status get_int(fmi3Instance c, const char* fn, Type type, const fmi3ValueReference vr[], size_t n, T value[],
                   size_t nv) {
  return guarded<M>(c, fn, kGetModes, [&](Instance<M>& i) {
    if (auto e = check_arrays(vr, n, value, nv); !e.empty()) return i.fail(fn, e);
    for (size_t k = 0; k < n; ++k) {
      const auto* v = i.runner.lookup(vr[k]);
      if (v && v->type != type) return i.fail(fn, v->name + " is of type " + to_string(v->type));
      int x = 0;
      if (auto e = i.runner.get_int(vr[k], x); !e.empty()) return i.fail(fn, e);
      value[k] = static_cast<T>(x);
    }
    return fmi3OK;
  });
}

template <class M, class T>
fmi3Status set_int(fmi3Instance c, const char* fn, Type type, const fmi3ValueReference vr[], size_t n,
                   const T value[], size_t nv) {
  return guarded<M>(c, fn, kSetModes, [&](Instance<M>& i) {
    if (auto e = check_arrays(vr, n, value, nv); !e.empty()) return i.fail(fn, e);
    for (size_t k = 0; k < n; ++k) {
      const auto* v = i.runner.lookup(vr[k]);
      if (v && v->type != type) return i.fail(fn, v->name + " is of type " + to_string(v->type));
      if (type != Type::boolean && (static_cast<long long>(value[k]) < INT32_MIN ||
                                    static_cast<long long>(value[k]) > INT32_MAX))
        return i.fail(fn, (v ? v->name : std::string("?")) + ": " + std::to_string(static_cast<long long>(value[k])) +
                              " is out of range");
      if (auto e = i.runner.set_int(vr[k], static_cast<int>(value[k])); !e.empty()) return i.fail(fn, e);
    }
    return fmi3OK;
  });
}

// Getters and setters of types this FMU has no variables of: nValueReferences must be 0.
template <class M>
fmi3Status no_such_type(fmi3Instance c, const char* fn, unsigned modes, const void* vr, size_t n) {
  return guarded<M>(c, fn, modes, [&](Instance<M>& i) {
    if (n > 0 && !vr) return i.fail(fn, "null value-reference array with nValueReferences > 0");
    if (n > 0)
      return i.fail(fn, std::string(M::info.identifier) + " has no variables of this type (value reference " +
                            std::to_string(static_cast<const fmi3ValueReference*>(vr)[0]) + ")");
    return fmi3OK;
  });
}

template <class M>
fmi3Status do_step(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean, fmi3Boolean* event_needed,
                   fmi3Boolean* terminate_sim, fmi3Boolean* early_return, fmi3Float64* last_time) {
  return guarded<M>(c, "fmi3DoStep", kStep, [&](Instance<M>& i) {
    if (!event_needed || !terminate_sim || !early_return || !last_time)
      return i.fail("fmi3DoStep", "null output argument (eventHandlingNeeded, terminateSimulation, earlyReturn, "
                                  "lastSuccessfulTime)");
    *event_needed = false;
    *terminate_sim = false;
    *early_return = false;
    if (auto e = i.runner.do_step(t, h); !e.empty()) {
      *last_time = i.runner.time();
      return i.fail("fmi3DoStep", e);
    }
    *last_time = i.runner.time();
    return fmi3OK;
  });
}

template <class M>
fmi3Status unsupported(fmi3Instance c, const char* fn, const char* why) {
  return guarded<M>(c, fn, kAnyMode, [&](Instance<M>& i) { return i.fail(fn, why); });
}

// ---- FMU state
constexpr unsigned kSaveModes = kInstantiated | kInitialization | kStep | kTerminated;

template <class M>
fmi3Status get_state(fmi3Instance c, fmi3FMUState* state) {
  return guarded<M>(c, "fmi3GetFMUState", kSaveModes, [&](Instance<M>& i) {
    if (!state) return i.fail("fmi3GetFMUState", "null FMUState pointer");
    typename Instance<M>::SavedState* s = nullptr;
    if (*state) {
      s = i.find_state(*state);
      if (!s) return i.fail("fmi3GetFMUState", "*FMUState is neither NULL nor a state of this instance");
    } else {
      i.states.push_back(std::make_unique<typename Instance<M>::SavedState>());
      s = i.states.back().get();
    }
    s->snapshot = i.runner.snapshot();
    s->mode = i.mode;
    *state = s;
    return fmi3OK;
  });
}

template <class M>
fmi3Status set_state(fmi3Instance c, fmi3FMUState state) {
  return guarded<M>(c, "fmi3SetFMUState", kAnyMode, [&](Instance<M>& i) {
    auto* s = i.find_state(state);
    if (!s) return i.fail("fmi3SetFMUState", "not a state of this instance (freed, foreign or null)");
    i.runner.restore(s->snapshot);
    i.mode = s->mode;
    i.event("fmi3SetFMUState: state of t = " + std::to_string(i.runner.time()) + " s restored");
    return fmi3OK;
  });
}

template <class M>
fmi3Status free_state(fmi3Instance c, fmi3FMUState* state) {
  return guarded<M>(c, "fmi3FreeFMUState", kAnyMode, [&](Instance<M>& i) {
    if (!state) return i.fail("fmi3FreeFMUState", "null FMUState pointer");
    if (!*state) return fmi3OK;
    auto it = std::find_if(i.states.begin(), i.states.end(), [&](const auto& p) { return p.get() == *state; });
    if (it == i.states.end()) return i.fail("fmi3FreeFMUState", "not a state of this instance");
    i.states.erase(it);
    *state = nullptr;
    return fmi3OK;
  });
}

template <class M>
constexpr size_t serialized_size() { return Runner<M>::serialized_size() + sizeof(std::uint32_t); }

template <class M>
fmi3Status serialized_state_size(fmi3Instance c, fmi3FMUState state, size_t* size) {
  return guarded<M>(c, "fmi3SerializedFMUStateSize", kAnyMode, [&](Instance<M>& i) {
    if (!size) return i.fail("fmi3SerializedFMUStateSize", "null size pointer");
    if (!i.find_state(state)) return i.fail("fmi3SerializedFMUStateSize", "not a state of this instance");
    *size = serialized_size<M>();
    return fmi3OK;
  });
}

template <class M>
fmi3Status serialize_state(fmi3Instance c, fmi3FMUState state, fmi3Byte bytes[], size_t size) {
  return guarded<M>(c, "fmi3SerializeFMUState", kAnyMode, [&](Instance<M>& i) {
    auto* s = i.find_state(state);
    if (!s) return i.fail("fmi3SerializeFMUState", "not a state of this instance");
    if (!bytes || size != serialized_size<M>())
      return i.fail("fmi3SerializeFMUState", "buffer of " + std::to_string(size) + " bytes; the state needs " +
                                                 std::to_string(serialized_size<M>()));
    Runner<M> r;
    r.restore(s->snapshot);
    r.serialize(bytes);
    const std::uint32_t mode = s->mode;
    std::memcpy(bytes + Runner<M>::serialized_size(), &mode, sizeof mode);
    return fmi3OK;
  });
}

template <class M>
fmi3Status deserialize_state(fmi3Instance c, const fmi3Byte bytes[], size_t size, fmi3FMUState* state) {
  return guarded<M>(c, "fmi3DeserializeFMUState", kAnyMode, [&](Instance<M>& i) {
    if (!state) return i.fail("fmi3DeserializeFMUState", "null FMUState pointer");
    if (size != serialized_size<M>() || !bytes)
      return i.fail("fmi3DeserializeFMUState", "serialized state has " + std::to_string(size) + " bytes; expected " +
                                                   std::to_string(serialized_size<M>()));
    auto saved = std::make_unique<typename Instance<M>::SavedState>();
    if (auto e = Runner<M>::deserialize(bytes, Runner<M>::serialized_size(), saved->snapshot); !e.empty())
      return i.fail("fmi3DeserializeFMUState", e);
    std::uint32_t mode = 0;
    std::memcpy(&mode, bytes + Runner<M>::serialized_size(), sizeof mode);
    if (!(mode & kSaveModes) || (mode & (mode - 1)) != 0)
      return i.fail("fmi3DeserializeFMUState", "serialized state has an invalid mode word " + std::to_string(mode));
    saved->mode = mode;
    if (*state) {
      auto* existing = i.find_state(*state);
      if (!existing) return i.fail("fmi3DeserializeFMUState", "*FMUState is neither NULL nor a state of this instance");
      *existing = *saved;
      return fmi3OK;
    }
    i.states.push_back(std::move(saved));
    *state = i.states.back().get();
    return fmi3OK;
  });
}

}  // namespace fmi3
}  // namespace wriggle
