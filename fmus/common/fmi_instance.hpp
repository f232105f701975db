// The FMI layer's version-neutral part, written once for FMI 2.0 and 3.0: an FMU instance
// around its slave (the thing that computes: Runner<M> through ModelSlave<M>, or the exported
// system), the registry of live instances, the guard every entry point goes through, logging,
// and the bodies of the calls both versions share (values, steps, FMU states). fmi2_glue.hpp and
// fmi3_glue.hpp are the thin adaptors: their C signatures, the legal calls of each state as
// one table per version, and the version's words.
//
// A slave S provides
//   static std::string identifier();                 the model identifier, for messages
//   static std::uint64_t fingerprint();              tells its instances from other FMUs'
//   std::string open(const char* token, const char* resources, const char* token_word);
//                                                    checks the GUID / instantiation token and
//                                                    loads what it needs; "" or why not
//   std::string describe(const char* token_word) const;   "Model version, GUID ..." for the log
//   void set_log(LogTarget);                         where its own messages go (may ignore it)
//   std::string set_start_time(double), set_stop_time(double), enter_initialization(),
//               initialize(), terminate(), reset(), do_step(double t, double h)
//   double time() const;
//   bool variable(std::uint32_t vr, VariableInfo&) const;   name and type of a value reference
//   std::string get_real(vr, double&), set_real(vr, double), get_int(vr, int&), set_int(vr, int)
//   static constexpr bool kCanSaveState; struct Snapshot; and, if it can:
//     Snapshot snapshot() const; void restore(const Snapshot&); static std::size_t serialized_size();
//     static void serialize(const Snapshot&, unsigned char*); static bool initialized(const Snapshot&);
//     static std::string deserialize(const unsigned char*, std::size_t, Snapshot&);
// Every error is returned as text, never thrown; the layer turns it into an error status with
// the message logged through the importer's callback.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <climits>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <utility>
#include <unordered_set>
#include <vector>

#include "variables.hpp"

namespace wriggle {
namespace fmi {

// Statuses, numbered alike in FMI 2.0 and 3.0.
enum Status : int { kStatusOK = 0, kStatusWarning = 1, kStatusDiscard = 2, kStatusError = 3, kStatusFatal = 4 };

// The co-simulation states (FMI 2.0: StepComplete; FMI 3.0 without event mode: StepMode).
enum State : unsigned {
  kInstantiated = 1u << 0,
  kInitialization = 1u << 1,
  kStep = 1u << 2,
  kTerminated = 1u << 3,
  kError = 1u << 4,
};
constexpr unsigned kAnyState = kInstantiated | kInitialization | kStep | kTerminated | kError;

// A version's words: its names of the states, the tag of its instances and the name of a state.
struct Version {
  const char* names[5];
  std::uint64_t tag;
  const char* fmu_state;  // "FMUstate" or "FMUState"
};

inline const char* state_name(const Version& v, unsigned s) {
  for (unsigned k = 0; k < 5; ++k)
    if (s == (1u << k)) return v.names[k];
  return "?";
}

inline std::string state_list(const Version& v, unsigned mask) {
  std::string out;
  for (unsigned k = 0; k < 5; ++k)
    if (mask & (1u << k)) out += (out.empty() ? "" : ", ") + std::string(v.names[k]);
  return out;
}

// The importer's logging callback, whichever version's: emit() calls it.
struct Logger {
  void (*emit)(const Logger&, const std::string& instance, int status, const char* category,
               const std::string& message) = nullptr;
  const void* callback = nullptr;
  void* environment = nullptr;
};

// Where a slave's own messages go (the exported system's components log through it).
struct LogTarget {
  void (*fn)(void* context, int status, const char* category, const std::string& message) = nullptr;
  void* context = nullptr;
};

struct VariableInfo {
  std::string name;
  Type type = Type::real;
};

template <class S>
struct Instance {
  struct Saved {
    typename S::Snapshot snapshot;
    unsigned state;
  };

  std::uint64_t magic = 0;
  const Version* version = nullptr;
  std::string name;
  Logger logger;
  bool debug_logging = false;
  bool log_calls = false;   // category logCalls: every FMI call (verbose; asked for by name)
  bool log_events = false;  // category logEvents: the life cycle (loggingOn at instantiation turns it on)
  unsigned state = kInstantiated;
  S slave;
  std::vector<std::unique_ptr<Saved>> states;

  void log(int status, const char* category, const std::string& message) const {
    if (logger.emit && logger.callback) logger.emit(logger, name, status, category, message);
  }

  // An informational message of the life cycle, when logEvents is on.
  void event(const std::string& message) const {
    if (log_events) log(kStatusOK, "logEvents", message);
  }

  int fail(const char* fn, const std::string& message) {
    log(kStatusError, "logStatusError", std::string(fn) + ": " + message);
    state = kError;
    return kStatusError;
  }

  Saved* find_state(const void* s) {
    for (auto& p : states)
      if (p.get() == s) return p.get();
    return nullptr;
  }
};

template <class S>
std::uint64_t instance_tag(const Version& v) {
  return v.tag ^ S::fingerprint();
}

// The live instances of one slave type in this binary. Lookups of the most recent handle take
// no lock (an importer calls one instance many times in a row); any other handle is looked up
// under the lock. Never destroyed, so a call during static destruction still finds it.
template <class S>
struct Registry {
  std::mutex mutex;
  std::unordered_set<const void*> live;
  std::atomic<const void*> recent{nullptr};
  const Instance<S>* newest = nullptr;  // whose logger reports a refused handle
};

template <class S>
Registry<S>& registry() {
  static auto* r = new Registry<S>();
  return *r;
}

// The instance behind a handle, or null (after reporting it through the newest live
// instance's logger) if the handle is not a live instance of this FMU.
template <class S>
Instance<S>* cast(const void* c, const Version& v, const char* fn) {
  if (!c) return nullptr;
  auto& r = registry<S>();
  if (r.recent.load(std::memory_order_acquire) != c) {
    std::lock_guard<std::mutex> lock(r.mutex);
    if (!r.live.count(c)) {
      if (r.newest) {
        char addr[32];
        std::snprintf(addr, sizeof addr, "%p", c);
        r.newest->log(kStatusError, "logStatusError",
                      std::string(fn) + ": handle " + addr + " is not a live " + S::identifier() +
                          " instance (freed, or from another FMU); the call is refused");
      }
      return nullptr;
    }
    r.recent.store(c, std::memory_order_release);
  }
  auto* inst = static_cast<Instance<S>*>(const_cast<void*>(c));
  return inst->magic == instance_tag<S>(v) ? inst : nullptr;
}

// Runs body(instance) if the instance is in one of the allowed states; turns a refusal or an
// exception into an error status with a log line. Body returns a status.
template <class S, class Body>
int guarded(const void* c, const Version& v, const char* fn, unsigned allowed, Body&& body) {
  Instance<S>* inst = cast<S>(c, v, fn);
  if (!inst) return kStatusError;  // not a live instance of this FMU: reported through another, if any
  if (!(inst->state & allowed))
    return inst->fail(fn, std::string("not allowed in state ") + state_name(v, inst->state) +
                              " (allowed in: " + state_list(v, allowed) + ")");
  if (inst->log_calls) inst->log(kStatusOK, "logCalls", fn);
  try {
    return body(*inst);
  } catch (const std::exception& e) {
    return inst->fail(fn, std::string("internal error: ") + e.what());
  } catch (...) {
    return inst->fail(fn, "internal error");
  }
}

template <class S>
void slave_log(void* context, int status, const char* category, const std::string& message) {
  static_cast<const Instance<S>*>(context)->log(status, category, message);
}

// A new live instance, or null after telling the importer why (through `complain`).
template <class S, class Complain>
Instance<S>* instantiate(const Version& v, const char* fn, const char* name, const char* token, const char* resources,
                         const char* token_word, Logger logger, bool logging_on, Complain&& complain) {
  if (!name || !*name) return complain("instance name must be a non-empty string");
  try {
    auto inst = std::make_unique<Instance<S>>();
    inst->magic = instance_tag<S>(v);
    inst->version = &v;
    inst->name = name;
    inst->logger = logger;
    inst->debug_logging = logging_on;
    inst->log_events = logging_on;  // loggingOn: errors, warnings and the life cycle
    inst->slave.set_log({&slave_log<S>, inst.get()});
    if (auto e = inst->slave.open(token, resources, token_word); !e.empty()) return complain(e);
    inst->event(std::string(fn) + ": " + inst->slave.describe(token_word) + ", instance '" + inst->name + "'");
    auto& r = registry<S>();
    std::lock_guard<std::mutex> lock(r.mutex);
    r.live.insert(inst.get());
    r.newest = inst.get();
    return inst.release();
  } catch (...) {
    return complain("out of memory");
  }
}

template <class S>
void free_instance(const void* c, const Version& v, const char* fn) {
  Instance<S>* inst = cast<S>(c, v, fn);
  if (!inst) return;  // not live: freeing it again or a foreign pointer is refused, not a double free
  {
    auto& r = registry<S>();
    std::lock_guard<std::mutex> lock(r.mutex);
    r.live.erase(inst);
    r.recent.store(nullptr, std::memory_order_release);
    if (r.newest == inst) r.newest = r.live.empty() ? nullptr : static_cast<const Instance<S>*>(*r.live.begin());
  }
  delete inst;
}

// ---- the bodies both versions share (called inside guarded())

template <class S>
int set_debug_logging(Instance<S>& i, const char* fn, bool on, std::size_t n, const char* const cats[]) {
  if (n > 0 && !cats) return i.fail(fn, "null category array with nCategories > 0");
  i.debug_logging = on;
  if (n == 0) {  // every category
    i.log_calls = i.log_events = on;
    return kStatusOK;
  }
  int st = kStatusOK;
  for (std::size_t k = 0; k < n; ++k) {
    const std::string cat = cats[k] ? cats[k] : "";
    if (cat == "logCalls") i.log_calls = on;
    else if (cat == "logEvents") i.log_events = on;
    else if (cat != "logStatusError" && cat != "logStatusWarning") {
      i.log(kStatusWarning, "logStatusWarning", std::string(fn) + ": unknown log category '" + cat +
                                              "' (known: logStatusError, logStatusWarning, logEvents, logCalls)");
      st = kStatusWarning;
    }
  }
  return st;
}

template <class S>
int setup(Instance<S>& i, const char* fn, double t0, bool stop_defined, double t_stop) {
  if (auto e = i.slave.set_start_time(t0); !e.empty()) return i.fail(fn, e);
  if (stop_defined)
    if (auto e = i.slave.set_stop_time(t_stop); !e.empty()) return i.fail(fn, e);
  return kStatusOK;
}

template <class S>
int enter_initialization(Instance<S>& i, const char* fn) {
  if (auto e = i.slave.enter_initialization(); !e.empty()) return i.fail(fn, e);
  i.state = kInitialization;
  return kStatusOK;
}

template <class S>
int exit_initialization(Instance<S>& i, const char* fn) {
  if (auto e = i.slave.initialize(); !e.empty()) return i.fail(fn, e);
  i.state = kStep;  // no event mode: straight to stepping
  i.event(std::string(fn) + ": initialized at t = " + std::to_string(i.slave.time()) + " s");
  return kStatusOK;
}

template <class S>
int terminate(Instance<S>& i, const char* fn) {
  if (auto e = i.slave.terminate(); !e.empty()) return i.fail(fn, e);
  i.state = kTerminated;
  i.event(std::string(fn) + ": terminated at t = " + std::to_string(i.slave.time()) + " s");
  return kStatusOK;
}

template <class S>
int reset(Instance<S>& i, const char* fn) {
  if (auto e = i.slave.reset(); !e.empty()) return i.fail(fn, e);
  i.state = kInstantiated;
  i.event(std::string(fn) + ": back to the instantiated state, start values restored");
  return kStatusOK;
}

// A slave that can end the simulation (an exported system whose component did) says so by
// ended(); the step that ends it returns Discard, and the status queries report it (FMI 2's
// fmi2Terminated and fmi2LastSuccessfulTime, FMI 3's terminateSimulation and lastSuccessfulTime).
template <class S, class = void>
struct can_end : std::false_type {};
template <class S>
struct can_end<S, std::void_t<decltype(std::declval<const S&>().ended())>> : std::true_type {};

template <class S>
bool ended(const Instance<S>& i) {
  if constexpr (can_end<S>::value) return i.slave.ended();
  return false;
}

template <class S>
int do_step(Instance<S>& i, const char* fn, double t, double h) {
  if (ended(i))
    return i.fail(fn, "the simulation ended at t = " + std::to_string(i.slave.time()) +
                          " s; no step follows it: call terminate");
  if (auto e = i.slave.do_step(t, h); !e.empty()) return i.fail(fn, e);
  if (ended(i)) {
    i.event(std::string(fn) + ": the simulation ended at t = " + std::to_string(i.slave.time()) + " s");
    return kStatusDiscard;
  }
  return kStatusOK;
}

constexpr std::uint32_t kNoTime = 0xffffffffu;

// Real values; `time_vr` is the value reference of the independent variable (FMI 3.0), which
// reads as the slave's time and is never set.
// A slave whose every-step calls have a quick path (ModelSlave: quick_get_real, quick_set_real,
// which do what get_real and set_real do for a value they accept, and nothing otherwise).
template <class S, class = void>
struct has_quick_reals : std::false_type {};
template <class S>
struct has_quick_reals<S, std::void_t<decltype(std::declval<S&>().quick_set_real(0u, 0.0))>> : std::true_type {};

template <class S>
int get_reals(Instance<S>& i, const char* fn, const std::uint32_t vr[], std::size_t n, double value[],
              std::uint32_t time_vr = kNoTime) {
  for (std::size_t k = 0; k < n; ++k) {
    if constexpr (has_quick_reals<S>::value)
      if (vr[k] != time_vr && i.slave.quick_get_real(vr[k], value[k])) continue;
    if (vr[k] == time_vr) { value[k] = i.slave.time(); continue; }
    if (auto e = i.slave.get_real(vr[k], value[k]); !e.empty()) return i.fail(fn, e);
  }
  return kStatusOK;
}

template <class S>
int set_reals(Instance<S>& i, const char* fn, const std::uint32_t vr[], std::size_t n, const double value[],
              std::uint32_t time_vr = kNoTime) {
  for (std::size_t k = 0; k < n; ++k) {
    if constexpr (has_quick_reals<S>::value)
      if (vr[k] != time_vr && i.slave.quick_set_real(vr[k], value[k])) continue;
    if (vr[k] == time_vr) return i.fail(fn, "time is the independent variable; it is not set");
    if (auto e = i.slave.set_real(vr[k], value[k]); !e.empty()) return i.fail(fn, e);
  }
  return kStatusOK;
}

// Integer, Boolean and Enumeration values (int storage): each accessor takes only the types
// `accepts` allows. With `check_range` (FMI 3.0's 64-bit accessors) a value outside 32 bits is
// refused before it could wrap.
template <class S, class T, class Accepts>
int get_ints(Instance<S>& i, const char* fn, Accepts&& accepts, const std::uint32_t vr[], std::size_t n, T value[]) {
  for (std::size_t k = 0; k < n; ++k) {
    VariableInfo info;
    if (i.slave.variable(vr[k], info) && !accepts(info.type))
      return i.fail(fn, info.name + " is of type " + to_string(info.type));
    int x = 0;
    if (auto e = i.slave.get_int(vr[k], x); !e.empty()) return i.fail(fn, e);
    value[k] = static_cast<T>(x);
  }
  return kStatusOK;
}

template <class S, class T, class Accepts>
int set_ints(Instance<S>& i, const char* fn, Accepts&& accepts, const std::uint32_t vr[], std::size_t n,
             const T value[], bool check_range = false) {
  for (std::size_t k = 0; k < n; ++k) {
    VariableInfo info;
    const bool known = i.slave.variable(vr[k], info);
    if (known && !accepts(info.type)) return i.fail(fn, info.name + " is of type " + to_string(info.type));
    if (check_range &&
        (static_cast<long long>(value[k]) < INT32_MIN || static_cast<long long>(value[k]) > INT32_MAX))
      return i.fail(fn, (known ? info.name : std::string("?")) + ": " +
                            std::to_string(static_cast<long long>(value[k])) + " is out of range");
    if (auto e = i.slave.set_int(vr[k], static_cast<int>(value[k])); !e.empty()) return i.fail(fn, e);
  }
  return kStatusOK;
}

// ---- FMU states: whole snapshots of the slave, so a restored instance continues bit for bit.
// States handed out are tracked, so a foreign or freed pointer is refused instead of dereferenced.
constexpr unsigned kSaveStates = kInstantiated | kInitialization | kStep | kTerminated;

template <class S>
int get_state(Instance<S>& i, const char* fn, void** state) {
  const std::string word = i.version->fmu_state;
  if (!state) return i.fail(fn, "null " + word + " pointer");
  typename Instance<S>::Saved* s = nullptr;
  if (*state) {
    s = i.find_state(*state);
    if (!s) return i.fail(fn, "*" + word + " is neither NULL nor a state of this instance");
  } else {
    i.states.push_back(std::make_unique<typename Instance<S>::Saved>());
    s = i.states.back().get();
  }
  s->snapshot = i.slave.snapshot();
  s->state = i.state;
  *state = s;
  return kStatusOK;
}

template <class S>
int set_state(Instance<S>& i, const char* fn, const void* state) {
  auto* s = i.find_state(state);
  if (!s) return i.fail(fn, "not a state of this instance (freed, foreign or null)");
  i.slave.restore(s->snapshot);
  i.state = s->state;
  i.event(std::string(fn) + ": state of t = " + std::to_string(i.slave.time()) + " s restored");
  return kStatusOK;
}

template <class S>
int free_state(Instance<S>& i, const char* fn, void** state) {
  if (!state) return i.fail(fn, std::string("null ") + i.version->fmu_state + " pointer");
  if (!*state) return kStatusOK;  // freeing NULL is a no-op, as with free()
  auto it = std::find_if(i.states.begin(), i.states.end(), [&](const auto& p) { return p.get() == *state; });
  if (it == i.states.end()) return i.fail(fn, "not a state of this instance");
  i.states.erase(it);
  *state = nullptr;
  return kStatusOK;
}

// A serialized state: the slave's serialization, then the instance's state word, then a
// checksum (FNV-1a, 64 bit) over both, so that an edited word is told like damaged contents.
template <class S>
constexpr std::size_t serialized_size() {
  return S::serialized_size() + sizeof(std::uint32_t) + sizeof(std::uint64_t);
}

inline std::uint64_t state_checksum(const unsigned char* bytes, std::size_t n) {
  std::uint64_t h = 14695981039346656037ULL;
  for (std::size_t k = 0; k < n; ++k) { h ^= bytes[k]; h *= 1099511628211ULL; }
  return h;
}

template <class S>
int serialized_state_size(Instance<S>& i, const char* fn, const void* state, std::size_t* size) {
  if (!size) return i.fail(fn, "null size pointer");
  if (!i.find_state(state)) return i.fail(fn, "not a state of this instance");
  *size = serialized_size<S>();
  return kStatusOK;
}

template <class S>
int serialize_state(Instance<S>& i, const char* fn, const void* state, unsigned char* bytes, std::size_t size) {
  auto* s = i.find_state(state);
  if (!s) return i.fail(fn, "not a state of this instance");
  if (!bytes || size != serialized_size<S>())
    return i.fail(fn, "buffer of " + std::to_string(size) + " bytes; the state needs " +
                          std::to_string(serialized_size<S>()));
  S::serialize(s->snapshot, bytes);
  const std::uint32_t word = s->state;
  std::memcpy(bytes + S::serialized_size(), &word, sizeof word);
  const std::size_t covered = S::serialized_size() + sizeof word;
  const std::uint64_t check = state_checksum(bytes, covered);
  std::memcpy(bytes + covered, &check, sizeof check);
  return kStatusOK;
}

template <class S>
int deserialize_state(Instance<S>& i, const char* fn, const unsigned char* bytes, std::size_t size, void** state) {
  if (!state) return i.fail(fn, std::string("null ") + i.version->fmu_state + " pointer");
  if (size != serialized_size<S>() || !bytes)
    return i.fail(fn, "serialized state has " + std::to_string(size) + " bytes; expected " +
                          std::to_string(serialized_size<S>()));
  auto saved = std::make_unique<typename Instance<S>::Saved>();
  if (auto e = S::deserialize(bytes, S::serialized_size(), saved->snapshot); !e.empty()) return i.fail(fn, e);
  std::uint32_t word = 0;
  std::memcpy(&word, bytes + S::serialized_size(), sizeof word);
  const std::size_t covered = S::serialized_size() + sizeof word;
  std::uint64_t check = 0;
  std::memcpy(&check, bytes + covered, sizeof check);
  if (check != state_checksum(bytes, covered))
    return i.fail(fn, "serialized state is damaged: the checksum over its contents and mode word does not match");
  if (!(word & kSaveStates) || (word & (word - 1)) != 0)
    return i.fail(fn, "serialized state has an invalid mode word " + std::to_string(word));
  // the mode must be the model's phase: stepping and terminated states are of an initialized model
  const bool stepping = (word & (kStep | kTerminated)) != 0;
  if (stepping != S::initialized(saved->snapshot))
    return i.fail(fn, std::string("serialized state's mode word (") + (stepping ? "stepping" : "not initialized") +
                          ") contradicts its model, which is " + (stepping ? "not initialized" : "initialized"));
  saved->state = word;
  if (*state) {
    auto* existing = i.find_state(*state);
    if (!existing) return i.fail(fn, "*" + std::string(i.version->fmu_state) + " is neither NULL nor a state of this instance");
    *existing = *saved;
    return kStatusOK;
  }
  i.states.push_back(std::move(saved));
  *state = i.states.back().get();
  return kStatusOK;
}

}  // namespace fmi
}  // namespace wriggle
