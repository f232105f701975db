// A whole co-simulation system as one FMI 2.0 co-simulation FMU: the binary of every FMU that
// `wriggle export` writes. It loads the system's component FMUs from its resources/ and steps
// them with the orchestrator's master semantics (orchestrator/master.py, Gauss-Seidel): at each
// point of the system's step h every link in the master's order (source outputs to destination
// inputs), then every component steps [t, t + h] in the execution order; t = t0 + i h from the
// integer i. One fmi2DoStep of H = n h runs n such steps and a last exchange, so the outputs are
// the values the master records at t + H. The system's unconnected inputs, its components'
// outputs and parameters are this FMU's variables.
//
// resources/system.txt (written by wriggle export; whitespace separated, one directive a line):
//   step H                                           the system's step (s)
//   component NAME GUID MODEL_IDENTIFIER             in execution order; its files in components/NAME/
//   start NAME r|i|b VR VALUE                        a start value, set after instantiation
//   link SRC SRC_VR DST DST_VR                       a Real link, in the transfer order
//   var VR input|output|parameter NAME COMP_VR r|i|b this FMU's variable VR is NAME's COMP_VR
//
// The call sequence of FMI 2.0 is enforced (a call in the wrong state is refused with fmi2Error
// and a message); every component's failure is reported through the importer's logger with the
// component's name; states are not saved (canGetAndSetFMUstate=false).
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <type_traits>
#include <unordered_set>
#include <vector>

#include "fmi2Functions.h"

#ifdef _WIN32
#include <windows.h>
namespace {
using Library = HMODULE;
Library open_library(const std::string& path) { return LoadLibraryA(path.c_str()); }
void* symbol(Library lib, const char* name) { return reinterpret_cast<void*>(GetProcAddress(lib, name)); }
void close_library(Library lib) { FreeLibrary(lib); }
const char* kPlatform = "win64";
const char* kSuffix = ".dll";
}  // namespace
#else
#include <dlfcn.h>
namespace {
using Library = void*;
Library open_library(const std::string& path) { return dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL); }
void* symbol(Library lib, const char* name) { return dlsym(lib, name); }
void close_library(Library lib) { dlclose(lib); }
const char* kPlatform = "linux64";
const char* kSuffix = ".so";
}  // namespace
#endif

namespace {

enum Mode : unsigned { kInstantiated = 1, kInitialization = 2, kStepComplete = 4, kTerminated = 8, kError = 16 };

const char* mode_name(unsigned m) {
  switch (m) {
    case kInstantiated: return "Instantiated";
    case kInitialization: return "InitializationMode";
    case kStepComplete: return "StepComplete";
    case kTerminated: return "Terminated";
    default: return "Error";
  }
}

struct System;

struct Component {
  std::string name, guid, model;
  Library lib = nullptr;
  fmi2Component c = nullptr;
  System* owner = nullptr;
  fmi2CallbackFunctions callbacks{};
  fmi2InstantiateTYPE* instantiate = nullptr;
  fmi2FreeInstanceTYPE* free_instance = nullptr;
  fmi2SetupExperimentTYPE* setup = nullptr;
  fmi2EnterInitializationModeTYPE* enter = nullptr;
  fmi2ExitInitializationModeTYPE* exit = nullptr;
  fmi2TerminateTYPE* terminate = nullptr;
  fmi2ResetTYPE* reset = nullptr;
  fmi2GetRealTYPE* get_real = nullptr;
  fmi2SetRealTYPE* set_real = nullptr;
  fmi2GetIntegerTYPE* get_integer = nullptr;
  fmi2SetIntegerTYPE* set_integer = nullptr;
  fmi2GetBooleanTYPE* get_boolean = nullptr;
  fmi2SetBooleanTYPE* set_boolean = nullptr;
  fmi2DoStepTYPE* do_step = nullptr;
};

struct Start {
  int comp;
  char type;
  fmi2ValueReference vr;
  double value;
};

struct Link {
  int src, dst;
  fmi2ValueReference src_vr, dst_vr;
};

struct Var {
  std::string kind;  // input, output, parameter
  int comp;
  fmi2ValueReference vr;
  char type;  // r, i, b
};

struct System {
  std::uint64_t magic = 0x5752474c53595332ULL;  // "WRGLSYS2"
  std::string name;
  fmi2CallbackFunctions callbacks{};
  unsigned mode = kInstantiated;
  double h = 0, t0 = 0;
  long i = 0;  // the current point: t = t0 + i h
  std::vector<std::unique_ptr<Component>> comps;
  std::vector<Start> starts;
  std::vector<Link> links;
  std::map<fmi2ValueReference, Var> vars;

  void log(fmi2Status status, const char* category, const std::string& message) const {
    if (callbacks.logger) callbacks.logger(callbacks.componentEnvironment, name.c_str(), status, category, "%s",
                                           message.c_str());
  }
  fmi2Status fail(const char* fn, const std::string& message) {
    log(fmi2Error, "logStatusError", std::string(fn) + ": " + message);
    mode = kError;
    return fmi2Error;
  }
  double time() const { return t0 + static_cast<double>(i) * h; }
};

// Component log messages go to the importer's logger under the system's instance name,
// prefixed with the component's.
void component_logger(fmi2ComponentEnvironment env, fmi2String, fmi2Status status, fmi2String category,
                      fmi2String message, ...) {
  auto* comp = static_cast<Component*>(env);
  if (!comp || !comp->owner || !comp->owner->callbacks.logger) return;
  char text[4096];
  va_list args;
  va_start(args, message);
  std::vsnprintf(text, sizeof text, message ? message : "", args);
  va_end(args);
  comp->owner->log(status, category ? category : "", comp->name + ": " + text);
}

std::string path_of_uri(const std::string& uri) {
  std::string p = uri;
  if (p.rfind("file://", 0) == 0) p = p.substr(7);
  else if (p.rfind("file:", 0) == 0) p = p.substr(5);
#ifdef _WIN32
  if (p.size() > 2 && p[0] == '/' && p[2] == ':') p = p.substr(1);  // file:///C:/...
#endif
  std::string out;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p[k] == '%' && k + 2 < p.size()) {
      out += static_cast<char>(std::strtol(p.substr(k + 1, 2).c_str(), nullptr, 16));
      k += 2;
    } else {
      out += p[k];
    }
  }
  while (!out.empty() && (out.back() == '/' || out.back() == '\\')) out.pop_back();
  return out;
}

template <class F>
bool bind(Component& c, F*& fn, const char* name, std::string& error) {
  fn = reinterpret_cast<F*>(symbol(c.lib, name));
  if (!fn) error = c.name + ": its binary has no " + name;
  return fn != nullptr;
}

// Reads the script and loads every component; "" or the reason it failed.
std::string load(System& s, const std::string& resources) {
  std::ifstream in(resources + "/system.txt");
  if (!in) return "cannot read " + resources + "/system.txt";
  std::map<std::string, int> index;
  std::string line;
  int number = 0;
  auto comp_of = [&](const std::string& n, int& k) {
    auto it = index.find(n);
    if (it == index.end()) return false;
    k = it->second;
    return true;
  };
  while (std::getline(in, line)) {
    ++number;
    std::istringstream ls(line);
    std::string word;
    if (!(ls >> word) || word[0] == '#') continue;
    const std::string where = "system.txt line " + std::to_string(number) + ": ";
    if (word == "step") {
      ls >> s.h;
      if (ls.fail() || !(s.h > 0) || !std::isfinite(s.h)) return where + "the step must be a positive number";
    } else if (word == "component") {
      auto c = std::make_unique<Component>();
      ls >> c->name >> c->guid >> c->model;
      if (ls.fail()) return where + "expected: component NAME GUID MODEL_IDENTIFIER";
      c->owner = &s;
      const std::string dir = resources + "/components/" + c->name;
      const std::string lib = dir + "/binaries/" + kPlatform + "/" + c->model + kSuffix;
      c->lib = open_library(lib);
      if (!c->lib) return c->name + ": cannot load " + lib + " (no binary for " + kPlatform + "?)";
      std::string e;
      if (!bind(*c, c->instantiate, "fmi2Instantiate", e) || !bind(*c, c->free_instance, "fmi2FreeInstance", e) ||
          !bind(*c, c->setup, "fmi2SetupExperiment", e) || !bind(*c, c->enter, "fmi2EnterInitializationMode", e) ||
          !bind(*c, c->exit, "fmi2ExitInitializationMode", e) || !bind(*c, c->terminate, "fmi2Terminate", e) ||
          !bind(*c, c->reset, "fmi2Reset", e) || !bind(*c, c->get_real, "fmi2GetReal", e) ||
          !bind(*c, c->set_real, "fmi2SetReal", e) || !bind(*c, c->get_integer, "fmi2GetInteger", e) ||
          !bind(*c, c->set_integer, "fmi2SetInteger", e) || !bind(*c, c->get_boolean, "fmi2GetBoolean", e) ||
          !bind(*c, c->set_boolean, "fmi2SetBoolean", e) || !bind(*c, c->do_step, "fmi2DoStep", e)) {
        close_library(c->lib);
        c->lib = nullptr;
        return e;
      }
      c->callbacks = {component_logger, std::calloc, std::free, nullptr, c.get()};
      const std::string uri = "file://" + std::string(dir[0] == '/' ? "" : "/") + dir + "/resources";
      c->c = c->instantiate(c->name.c_str(), fmi2CoSimulation, c->guid.c_str(), uri.c_str(), &c->callbacks, fmi2False,
                            fmi2False);
      if (!c->c) {
        close_library(c->lib);
        c->lib = nullptr;
        return c->name + ": fmi2Instantiate failed";
      }
      index[c->name] = static_cast<int>(s.comps.size());
      s.comps.push_back(std::move(c));
    } else if (word == "start") {
      std::string n, t;
      Start st{};
      ls >> n >> t >> st.vr >> st.value;
      if (ls.fail() || !comp_of(n, st.comp) || t.size() != 1 || std::string("rib").find(t[0]) == std::string::npos)
        return where + "expected: start COMPONENT r|i|b VR VALUE, of a component declared before";
      st.type = t[0];
      s.starts.push_back(st);
    } else if (word == "link") {
      std::string a, b;
      Link L{};
      ls >> a >> L.src_vr >> b >> L.dst_vr;
      if (ls.fail() || !comp_of(a, L.src) || !comp_of(b, L.dst))
        return where + "expected: link SRC SRC_VR DST DST_VR, of components declared before";
      s.links.push_back(L);
    } else if (word == "var") {
      fmi2ValueReference vr;
      std::string n, t;
      Var v{};
      ls >> vr >> v.kind >> n >> v.vr >> t;
      if (ls.fail() || !comp_of(n, v.comp) || t.size() != 1 || std::string("rib").find(t[0]) == std::string::npos ||
          (v.kind != "input" && v.kind != "output" && v.kind != "parameter"))
        return where + "expected: var VR input|output|parameter COMPONENT COMP_VR r|i|b";
      v.type = t[0];
      s.vars[vr] = v;
    } else {
      return where + "unknown directive '" + word + "'";
    }
  }
  if (!(s.h > 0)) return "system.txt has no step";
  if (s.comps.empty()) return "system.txt names no component";
  return {};
}

fmi2Status set_one(const Component& c, char type, fmi2ValueReference vr, double value) {
  if (type == 'r') return c.set_real(c.c, &vr, 1, &value);
  if (type == 'i') {
    const fmi2Integer v = static_cast<fmi2Integer>(value);
    return c.set_integer(c.c, &vr, 1, &v);
  }
  const fmi2Boolean v = value != 0 ? fmi2True : fmi2False;
  return c.set_boolean(c.c, &vr, 1, &v);
}

fmi2Status apply_starts(System& s, const char* fn) {
  for (const auto& st : s.starts) {
    const Component& c = *s.comps[st.comp];
    if (set_one(c, st.type, st.vr, st.value) > fmi2Warning)
      return s.fail(fn, c.name + ": setting a start value (value reference " + std::to_string(st.vr) + ") failed");
  }
  return fmi2OK;
}

// Every link, in order: the source's output to the destination's input.
fmi2Status transfer(System& s, const char* fn) {
  for (const auto& L : s.links) {
    const Component& a = *s.comps[L.src];
    const Component& b = *s.comps[L.dst];
    fmi2Real v;
    if (a.get_real(a.c, &L.src_vr, 1, &v) > fmi2Warning)
      return s.fail(fn, a.name + ": fmi2GetReal failed at t = " + std::to_string(s.time()) + " s");
    if (b.set_real(b.c, &L.dst_vr, 1, &v) > fmi2Warning)
      return s.fail(fn, b.name + ": fmi2SetReal failed at t = " + std::to_string(s.time()) + " s");
  }
  return fmi2OK;
}

std::mutex* registry_mutex() {
  static auto* m = new std::mutex();
  return m;
}

std::unordered_set<const void*>& live() {
  static auto* s = new std::unordered_set<const void*>();
  return *s;
}

System* cast(fmi2Component c) {
  std::lock_guard<std::mutex> lock(*registry_mutex());
  if (!c || !live().count(c)) return nullptr;
  return static_cast<System*>(c);
}

template <class Body>
fmi2Status guarded(fmi2Component c, const char* fn, unsigned allowed, Body&& body) {
  System* s = cast(c);
  if (!s) return fmi2Error;
  if (!(s->mode & allowed))
    return s->fail(fn, std::string("not allowed in state ") + mode_name(s->mode));
  try {
    return body(*s);
  } catch (const std::exception& e) {
    return s->fail(fn, std::string("internal error: ") + e.what());
  } catch (...) {
    return s->fail(fn, "internal error");
  }
}

void release(System* s) {
  for (auto& c : s->comps) {
    if (c->c) c->free_instance(c->c);
    if (c->lib) close_library(c->lib);
  }
  delete s;
}

const Var* variable(System& s, fmi2ValueReference vr) {
  auto it = s.vars.find(vr);
  return it == s.vars.end() ? nullptr : &it->second;
}

template <class T>
fmi2Status get_values(fmi2Component c, const char* fn, char type, const fmi2ValueReference vr[], size_t n, T out[]) {
  return guarded(c, fn, kInitialization | kStepComplete | kTerminated | kError, [&](System& s) {
    if (n > 0 && (!vr || !out)) return s.fail(fn, "null array with nvr > 0");
    for (size_t k = 0; k < n; ++k) {
      const Var* v = variable(s, vr[k]);
      if (!v || v->type != type) return s.fail(fn, "no variable of this type has value reference " + std::to_string(vr[k]));
      const Component& comp = *s.comps[v->comp];
      fmi2Status st;
      if constexpr (std::is_same_v<T, fmi2Real>) st = comp.get_real(comp.c, &v->vr, 1, &out[k]);
      else if (type == 'i') st = comp.get_integer(comp.c, &v->vr, 1, &out[k]);
      else st = comp.get_boolean(comp.c, &v->vr, 1, &out[k]);
      if (st > fmi2Warning) return s.fail(fn, comp.name + ": reading value reference " + std::to_string(v->vr) + " failed");
    }
    return fmi2OK;
  });
}

template <class T>
fmi2Status set_values(fmi2Component c, const char* fn, char type, const fmi2ValueReference vr[], size_t n, const T in[]) {
  return guarded(c, fn, kInstantiated | kInitialization | kStepComplete, [&](System& s) {
    if (n > 0 && (!vr || !in)) return s.fail(fn, "null array with nvr > 0");
    for (size_t k = 0; k < n; ++k) {
      const Var* v = variable(s, vr[k]);
      if (!v || v->type != type) return s.fail(fn, "no variable of this type has value reference " + std::to_string(vr[k]));
      if (v->kind == "output") return s.fail(fn, "value reference " + std::to_string(vr[k]) + " is an output");
      if (v->kind == "parameter" && s.mode == kStepComplete)
        return s.fail(fn, "value reference " + std::to_string(vr[k]) + " is a parameter; it is set before initialization");
      const Component& comp = *s.comps[v->comp];
      fmi2Status st;
      if constexpr (std::is_same_v<T, fmi2Real>) st = comp.set_real(comp.c, &v->vr, 1, &in[k]);
      else if (type == 'i') st = comp.set_integer(comp.c, &v->vr, 1, &in[k]);
      else st = comp.set_boolean(comp.c, &v->vr, 1, &in[k]);
      if (st > fmi2Warning) return s.fail(fn, comp.name + ": setting value reference " + std::to_string(v->vr) + " failed");
    }
    return fmi2OK;
  });
}

fmi2Status unsupported(fmi2Component c, const char* fn, const char* why) {
  return guarded(c, fn, kInstantiated | kInitialization | kStepComplete | kTerminated | kError,
                 [&](System& s) { return s.fail(fn, why); });
}

}  // namespace

extern "C" {

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean, size_t, const fmi2String[]) {
  return guarded(c, "fmi2SetDebugLogging", kInstantiated | kInitialization | kStepComplete | kTerminated | kError,
                 [](System&) { return fmi2OK; });
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions* functions, fmi2Boolean, fmi2Boolean) {
  auto complain = [&](const std::string& msg) -> fmi2Component {
    if (functions && functions->logger)
      functions->logger(functions->componentEnvironment, name ? name : "?", fmi2Error, "logStatusError", "%s",
                        ("fmi2Instantiate: " + msg).c_str());
    return nullptr;
  };
  if (!functions) return nullptr;
  if (!name || !*name) return complain("instance name must be a non-empty string");
  if (type != fmi2CoSimulation) return complain("a co-simulation FMU; fmi2ModelExchange is not supported");
  if (!resources) return complain("no resource location");
  auto* s = new System();
  s->name = name;
  s->callbacks = *functions;
  const std::string dir = path_of_uri(resources);
  std::ifstream token(dir + "/guid.txt");
  std::string expected;
  token >> expected;
  if (!guid || expected != guid) {
    release(s);
    return complain(std::string("GUID ") + (guid ? guid : "(null)") + " does not match the exported system's " +
                    (expected.empty() ? "(no resources/guid.txt in " + dir + ")" : expected));
  }
  if (auto e = load(*s, dir); !e.empty()) {
    release(s);
    return complain(e);
  }
  if (apply_starts(*s, "fmi2Instantiate") != fmi2OK) {
    release(s);
    return nullptr;
  }
  std::lock_guard<std::mutex> lock(*registry_mutex());
  live().insert(s);
  return s;
}

void fmi2FreeInstance(fmi2Component c) {
  System* s = cast(c);
  if (!s) return;
  {
    std::lock_guard<std::mutex> lock(*registry_mutex());
    live().erase(s);
  }
  release(s);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean, fmi2Real, fmi2Real t0, fmi2Boolean, fmi2Real) {
  return guarded(c, "fmi2SetupExperiment", kInstantiated, [&](System& s) {
    if (!std::isfinite(t0)) return s.fail("fmi2SetupExperiment", "start time must be finite");
    s.t0 = t0;
    s.i = 0;
    for (auto& k : s.comps)  // no stop time: the components step to wherever the importer goes
      if (k->setup(k->c, fmi2False, 0.0, t0, fmi2False, 0.0) > fmi2Warning)
        return s.fail("fmi2SetupExperiment", k->name + ": fmi2SetupExperiment failed");
    return fmi2OK;
  });
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2EnterInitializationMode", kInstantiated, [&](System& s) {
    for (auto& k : s.comps)
      if (k->enter(k->c) > fmi2Warning) return s.fail("fmi2EnterInitializationMode", k->name + ": failed");
    s.mode = kInitialization;
    return fmi2OK;
  });
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2ExitInitializationMode", kInitialization, [&](System& s) {
    for (auto& k : s.comps)
      if (k->exit(k->c) > fmi2Warning) return s.fail("fmi2ExitInitializationMode", k->name + ": failed");
    if (transfer(s, "fmi2ExitInitializationMode") != fmi2OK) return fmi2Error;  // consistent initial inputs
    s.mode = kStepComplete;
    return fmi2OK;
  });
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real H, fmi2Boolean) {
  return guarded(c, "fmi2DoStep", kStepComplete, [&](System& s) {
    if (!std::isfinite(t) || std::fabs(t - s.time()) > 1e-9 * std::fmax(1.0, std::fabs(t)))
      return s.fail("fmi2DoStep", "t = " + std::to_string(t) + " s is not the system's time " + std::to_string(s.time()) + " s");
    const double ratio = H / s.h;
    const long n = std::lround(ratio);
    if (!std::isfinite(ratio) || n < 1 || std::fabs(ratio - static_cast<double>(n)) > 1e-6 * std::fmax(1.0, ratio))
      return s.fail("fmi2DoStep", "a step of " + std::to_string(H) + " s is not a whole number of the system's steps of " +
                                      std::to_string(s.h) + " s");
    for (long k = 0; k < n; ++k) {
      if (transfer(s, "fmi2DoStep") != fmi2OK) return fmi2Error;
      const double tk = s.time();
      for (auto& comp : s.comps)
        if (comp->do_step(comp->c, tk, s.h, fmi2True) > fmi2Warning)
          return s.fail("fmi2DoStep", comp->name + " failed at t = " + std::to_string(tk) + " s");
      ++s.i;
    }
    return transfer(s, "fmi2DoStep");  // the outputs at t + H are the master's recorded values there
  });
}

fmi2Status fmi2Terminate(fmi2Component c) {
  return guarded(c, "fmi2Terminate", kStepComplete, [&](System& s) {
    for (auto& k : s.comps) k->terminate(k->c);
    s.mode = kTerminated;
    return fmi2OK;
  });
}

fmi2Status fmi2Reset(fmi2Component c) {
  return guarded(c, "fmi2Reset", kInstantiated | kInitialization | kStepComplete | kTerminated | kError, [&](System& s) {
    for (auto& k : s.comps)
      if (k->reset(k->c) > fmi2Warning) return s.fail("fmi2Reset", k->name + ": fmi2Reset failed");
    s.mode = kInstantiated;
    s.i = 0;
    return apply_starts(s, "fmi2Reset");
  });
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
  return get_values(c, "fmi2GetReal", 'r', vr, n, v);
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
  return get_values(c, "fmi2GetInteger", 'i', vr, n, v);
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
  return get_values(c, "fmi2GetBoolean", 'b', vr, n, v);
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference[], size_t n, fmi2String[]) {
  return n ? unsupported(c, "fmi2GetString", "the system has no String variables") : fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
  return set_values(c, "fmi2SetReal", 'r', vr, n, v);
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
  return set_values(c, "fmi2SetInteger", 'i', vr, n, v);
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
  return set_values(c, "fmi2SetBoolean", 'b', vr, n, v);
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference[], size_t n, const fmi2String[]) {
  return n ? unsupported(c, "fmi2SetString", "the system has no String variables") : fmi2OK;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate*) {
  return unsupported(c, "fmi2GetFMUstate", "not supported by an exported system (canGetAndSetFMUstate=false)");
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate) {
  return unsupported(c, "fmi2SetFMUstate", "not supported by an exported system (canGetAndSetFMUstate=false)");
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate*) {
  return unsupported(c, "fmi2FreeFMUstate", "not supported by an exported system (canGetAndSetFMUstate=false)");
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate, size_t*) {
  return unsupported(c, "fmi2SerializedFMUstateSize", "not supported (canSerializeFMUstate=false)");
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate, fmi2Byte[], size_t) {
  return unsupported(c, "fmi2SerializeFMUstate", "not supported (canSerializeFMUstate=false)");
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte[], size_t, fmi2FMUstate*) {
  return unsupported(c, "fmi2DeSerializeFMUstate", "not supported (canSerializeFMUstate=false)");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2ValueReference[],
                                        size_t, const fmi2Real[], fmi2Real[]) {
  return unsupported(c, "fmi2GetDirectionalDerivative", "not provided (providesDirectionalDerivative=false)");
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2Integer[],
                                       const fmi2Real[]) {
  return unsupported(c, "fmi2SetRealInputDerivatives", "not supported (canInterpolateInputs=false)");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2Integer[],
                                        fmi2Real[]) {
  return unsupported(c, "fmi2GetRealOutputDerivatives", "not supported (maxOutputDerivativeOrder=0)");
}
fmi2Status fmi2CancelStep(fmi2Component c) {
  return unsupported(c, "fmi2CancelStep", "not supported (steps are synchronous)");
}
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind, fmi2Status*) {
  return guarded(c, "fmi2GetStatus", kStepComplete | kTerminated | kError, [](System&) { return fmi2Discard; });
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real* v) {
  return guarded(c, "fmi2GetRealStatus", kStepComplete | kTerminated | kError, [&](System& s) {
    if (!v) return s.fail("fmi2GetRealStatus", "null value pointer");
    if (kind != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = s.time();
    return fmi2OK;
  });
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind, fmi2Integer*) {
  return guarded(c, "fmi2GetIntegerStatus", kStepComplete | kTerminated | kError, [](System&) { return fmi2Discard; });
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Boolean* v) {
  return guarded(c, "fmi2GetBooleanStatus", kStepComplete | kTerminated | kError, [&](System& s) {
    if (!v) return s.fail("fmi2GetBooleanStatus", "null value pointer");
    if (kind != fmi2Terminated) return fmi2Discard;
    *v = fmi2False;
    return fmi2OK;
  });
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind, fmi2String*) {
  return guarded(c, "fmi2GetStringStatus", kStepComplete | kTerminated | kError, [](System&) { return fmi2Discard; });
}

}  // extern "C"

#include "unload.hpp"
