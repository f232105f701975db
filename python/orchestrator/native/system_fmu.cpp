// A whole co-simulation system as one FMI 2.0 co-simulation FMU: the binary of every FMU that
// `wriggle export` writes (export.py). It loads the system's component FMUs from its resources/
// and steps them with the master's own loop (schedule.hpp, Gauss-Seidel): one fmi2DoStep of
// H = n h (h: the system's step) processes the points t .. t + H of the grid t0 + i h, each
// exchanged and stepped, the last exchanged only, so the outputs are the values the master
// records at t + H. Its variables are the system's unconnected inputs and its components'
// outputs and parameters. The FMI layer around it is the one of every FMU (fmi2_glue.hpp).
//
// resources/system.txt (written by export.py; whitespace separated, one directive a line):
//   step H                                           the system's step (s)
//   component NAME GUID MODEL_IDENTIFIER             in execution order; its files in components/NAME/
//   start NAME r|i|b VR VALUE                        a start value, set after instantiation
//   link SRC SRC_VR DST DST_VR                       a Real link, in the transfer order
//   var VR input|output|parameter NAME COMP_VR r|i|b VARIABLE
//                                                    this FMU's variable VR is NAME's COMP_VR
#include <cfloat>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "fmi2_glue.hpp"
#include "schedule.hpp"

namespace {
// The exported system steps its components as the master does by default (algorithm.hpp).
const char* const SYSTEM_ALGORITHM = "gauss-seidel";
}  // namespace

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

using wriggle::Type;
using wriggle::fmi::LogTarget;
using wriggle::fmi::VariableInfo;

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

std::string at(double t) { return " at t = " + std::to_string(t) + " s"; }

class SystemSlave;

// One component FMU: its library, instance and the FMI functions the system calls.
struct Component {
  std::string name, guid, model;
  Library lib = nullptr;
  fmi2Component c = nullptr;
  const SystemSlave* owner = nullptr;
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
  fmi2GetBooleanStatusTYPE* get_boolean_status = nullptr;  // (optional: how a component says it ended the simulation)
  fmi2GetRealStatusTYPE* get_real_status = nullptr;

  ~Component() {
    if (c) free_instance(c);
    if (lib) close_library(lib);
  }
};

struct Start {
  int comp;
  char type;
  fmi2ValueReference vr;
  double value;
};

struct Var {
  std::string kind;  // input, output, parameter (set before initialization), tunable (a parameter set any time)
  int comp;
  fmi2ValueReference vr;
  char type;  // r, i, b
  std::string name;
};

void component_logger(fmi2ComponentEnvironment env, fmi2String, fmi2Status status, fmi2String category,
                      fmi2String message, ...);

// The most internal steps one fmi2DoStep takes (100 s at 0.1 ms): a longer step is refused, not
// run for minutes with no way to cancel it.
constexpr long kMaxStepsPerCall = 1000000;

inline std::string fmt_num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

class SystemSlave {
 public:
  struct Snapshot {};
  static constexpr bool kCanSaveState = false;

  static std::string identifier() { return "exported system"; }
  static std::uint64_t fingerprint() { return 0x5752474c53595332ULL; }  // "WRGLSYS2"

  // Checks the GUID against resources/guid.txt, reads resources/system.txt and loads every component.
  std::string open(const char* guid, const char* resources, const char* word) {
    if (!resources) return "no resource location";
    const std::string dir = path_of_uri(resources);
    std::ifstream token(dir + "/guid.txt");
    token >> guid_;
    if (!guid || guid_ != guid)
      return std::string(word) + " " + (guid ? guid : "(null)") + " does not match the exported system's " +
             (guid_.empty() ? "(no resources/guid.txt in " + dir + ")" : guid_);
    if (auto e = load(dir); !e.empty()) return e;
    return apply_starts();
  }
  std::string describe(const char* word) const {
    return "exported system of " + std::to_string(comps_.size()) + " components, " + word + " " + guid_;
  }
  void set_log(LogTarget target) { log_ = target; }
  void log(int status, const char* category, const std::string& message) const {
    if (log_.fn) log_.fn(log_.context, status, category, message);
  }

  std::string set_start_time(double t0) {
    if (!std::isfinite(t0)) return "start time must be finite";
    t0_ = t0;
    i_ = 0;
    for (auto& k : comps_)  // no stop time: the components step to wherever the importer goes
      if (k->setup(k->c, fmi2False, 0.0, t0, fmi2False, 0.0) > fmi2Warning)
        return k->name + ": fmi2SetupExperiment failed";
    return {};
  }
  std::string set_stop_time(double) { return {}; }
  std::string enter_initialization() {
    for (auto& k : comps_)
      if (k->enter(k->c) > fmi2Warning) return k->name + ": failed";
    return {};
  }
  std::string initialize() {
    for (auto& k : comps_)
      if (k->exit(k->c) > fmi2Warning) return k->name + ": failed";
    initialized_ = true;
    const auto f = schedule_->sweep();  // consistent initial inputs
    if (f.component >= 0) return failure(f);
    return {};
  }
  std::string terminate() {
    for (auto& k : comps_) k->terminate(k->c);
    return {};
  }
  std::string reset() {
    for (auto& k : comps_)
      if (k->reset(k->c) > fmi2Warning) return k->name + ": fmi2Reset failed";
    i_ = 0;
    initialized_ = false;
    ended_ = false;
    schedule_->restart();
    return apply_starts();
  }
  double time() const { return ended_ ? ended_at_ : t0_ + static_cast<double>(i_) * h_; }
  // A component ended the simulation (fmi2Discard with fmi2Terminated): the system ends there too.
  bool ended() const { return ended_; }

  std::string do_step(double t, double H) {
    if (!std::isfinite(t) || std::fabs(t - time()) > 1e-9 * std::fmax(1.0, std::fabs(t)))
      return "t = " + std::to_string(t) + " s is not the system's time " + std::to_string(time()) + " s";
    const double ratio = H / h_;
    if (!std::isfinite(ratio) || ratio < 0.5 || ratio > static_cast<double>(kMaxStepsPerCall) + 0.5)
      return "a step of " + fmt_num(H) + " s is " + (std::isfinite(ratio) && ratio > 1 ? fmt_num(ratio) : "not") +
             " internal steps of " + fmt_num(h_) + " s; one fmi2DoStep takes 1 to " +
             std::to_string(kMaxStepsPerCall) + " of them: step in pieces";
    const long n = std::lround(ratio);
    // whole to within a millionth of one internal step (and the rounding of H itself), however long H is
    if (std::fabs(H - static_cast<double>(n) * h_) > 1e-6 * h_ + 4 * DBL_EPSILON * std::fabs(H))
      return "a step of " + fmt_num(H) + " s is not a whole number of the system's steps of " + fmt_num(h_) + " s";
    // points i .. i + n: each exchanged and stepped, the last (t + H) exchanged only
    const auto out = schedule_->run(t0_, h_, i_, i_ + n, 0, {}, 0);
    if (out.failure.component >= 0) {
      i_ = out.next;
      return failure(out.failure);
    }
    if (out.ended) {  // point out.next - 1 was the last; the component reached its own time
      i_ = out.next - 1;
      ended_ = true;
      ended_at_ = schedule_->ending().time;
      log(fmi2OK, "logEvents", comps_[schedule_->ending().component]->name + " ended the simulation at t = " +
                                   fmt_num(ended_at_) + " s");
      return {};
    }
    i_ += n;
    return {};
  }

  bool variable(std::uint32_t vr, VariableInfo& info) const {
    const Var* v = find(vr);
    if (!v) return false;
    info.name = v->name;
    info.type = v->type == 'r' ? Type::real : v->type == 'i' ? Type::integer : Type::boolean;
    return true;
  }
  std::string get_real(std::uint32_t vr, double& out) { return get(vr, 'r', out); }
  std::string get_int(std::uint32_t vr, int& out) {
    const Var* v = find(vr);
    return get(vr, v && v->type == 'b' ? 'b' : 'i', out);
  }
  std::string set_real(std::uint32_t vr, double value) { return set(vr, 'r', value); }
  std::string set_int(std::uint32_t vr, int value) {
    const Var* v = find(vr);
    return set(vr, v && v->type == 'b' ? 'b' : 'i', value);
  }

 private:
  std::string load(const std::string& resources);
  std::string apply_starts();

  const Var* find(std::uint32_t vr) const {
    auto it = vars_.find(vr);
    return it == vars_.end() ? nullptr : &it->second;
  }

  std::string failure(const wriggle::cosim::Failure& f) const {
    const std::string who = comps_[f.component]->name;
    if (f.call == wriggle::cosim::Call::get) return who + ": fmi2GetReal failed" + at(f.time);
    if (f.call == wriggle::cosim::Call::set) return who + ": fmi2SetReal failed" + at(f.time);
    return who + " failed" + at(f.time);
  }

  template <class T>
  std::string get(std::uint32_t vr, char type, T& out) {
    const Var* v = find(vr);
    if (!v || v->type != type) return "no variable of this type has value reference " + std::to_string(vr);
    const Component& comp = *comps_[v->comp];
    fmi2Status st;
    if (type == 'r') {
      fmi2Real x = 0;
      st = comp.get_real(comp.c, &v->vr, 1, &x);
      out = static_cast<T>(x);
    } else {
      fmi2Integer x = 0;
      st = type == 'i' ? comp.get_integer(comp.c, &v->vr, 1, &x) : comp.get_boolean(comp.c, &v->vr, 1, &x);
      out = static_cast<T>(x);
    }
    if (st > fmi2Warning) return comp.name + ": reading value reference " + std::to_string(v->vr) + " failed";
    return {};
  }

  template <class T>
  std::string set(std::uint32_t vr, char type, T value) {
    const Var* v = find(vr);
    if (!v || v->type != type) return "no variable of this type has value reference " + std::to_string(vr);
    if (v->kind == "output") return "value reference " + std::to_string(vr) + " is an output";
    if (v->kind == "parameter" && initialized_)
      return v->name + " is a fixed parameter; it is set before initialization";
    const Component& comp = *comps_[v->comp];
    fmi2Status st;
    if (type == 'r') {
      const fmi2Real x = static_cast<fmi2Real>(value);
      st = comp.set_real(comp.c, &v->vr, 1, &x);
    } else {
      const fmi2Integer x = static_cast<fmi2Integer>(value);
      st = type == 'i' ? comp.set_integer(comp.c, &v->vr, 1, &x) : comp.set_boolean(comp.c, &v->vr, 1, &x);
    }
    if (st > fmi2Warning) return comp.name + ": setting value reference " + std::to_string(v->vr) + " failed";
    return {};
  }

  std::string guid_;
  LogTarget log_;
  double h_ = 0, t0_ = 0;
  long i_ = 0;  // the current point: t = t0 + i h
  bool initialized_ = false;
  bool ended_ = false;    // a component ended the simulation,
  double ended_at_ = 0;   // at this time (s)
  std::vector<std::unique_ptr<Component>> comps_;
  std::vector<Start> starts_;
  std::map<fmi2ValueReference, Var> vars_;
  std::unique_ptr<wriggle::cosim::Schedule> schedule_;
};

// Component log messages go to the importer's logger under the system's instance name,
// prefixed with the component's.
void component_logger(fmi2ComponentEnvironment env, fmi2String, fmi2Status status, fmi2String category,
                      fmi2String message, ...) {
  auto* comp = static_cast<Component*>(env);
  if (!comp || !comp->owner) return;
  char text[4096];
  va_list args;
  va_start(args, message);
  std::vsnprintf(text, sizeof text, message ? message : "", args);
  va_end(args);
  comp->owner->log(status, category ? category : "", comp->name + ": " + text);
}

template <class F>
bool bind(Component& c, F*& fn, const char* name, std::string& error) {
  fn = reinterpret_cast<F*>(symbol(c.lib, name));
  if (!fn) error = c.name + ": its binary has no " + name;
  return fn != nullptr;
}

std::string SystemSlave::load(const std::string& resources) {
  std::ifstream in(resources + "/system.txt");
  if (!in) return "cannot read " + resources + "/system.txt";
  std::map<std::string, int> index;
  std::vector<wriggle::cosim::Link> links;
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
      ls >> h_;
      if (ls.fail() || !(h_ > 0) || !std::isfinite(h_)) return where + "the step must be a positive number";
    } else if (word == "component") {
      auto c = std::make_unique<Component>();
      ls >> c->name >> c->guid >> c->model;
      if (ls.fail()) return where + "expected: component NAME GUID MODEL_IDENTIFIER";
      c->owner = this;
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
          !bind(*c, c->set_boolean, "fmi2SetBoolean", e) || !bind(*c, c->do_step, "fmi2DoStep", e))
        return e;
      c->get_boolean_status = reinterpret_cast<fmi2GetBooleanStatusTYPE*>(symbol(c->lib, "fmi2GetBooleanStatus"));
      c->get_real_status = reinterpret_cast<fmi2GetRealStatusTYPE*>(symbol(c->lib, "fmi2GetRealStatus"));
      c->callbacks = {component_logger, std::calloc, std::free, nullptr, c.get()};
      const std::string uri = "file://" + std::string(dir[0] == '/' ? "" : "/") + dir + "/resources";
      c->c = c->instantiate(c->name.c_str(), fmi2CoSimulation, c->guid.c_str(), uri.c_str(), &c->callbacks, fmi2False,
                            fmi2False);
      if (!c->c) return c->name + ": fmi2Instantiate failed";
      index[c->name] = static_cast<int>(comps_.size());
      comps_.push_back(std::move(c));
    } else if (word == "start") {
      std::string n, t;
      Start st{};
      ls >> n >> t >> st.vr >> st.value;
      if (ls.fail() || !comp_of(n, st.comp) || t.size() != 1 || std::string("rib").find(t[0]) == std::string::npos)
        return where + "expected: start COMPONENT r|i|b VR VALUE, of a component declared before";
      st.type = t[0];
      starts_.push_back(st);
    } else if (word == "link") {
      std::string a, b;
      int src = 0, dst = 0;
      fmi2ValueReference va = 0, vb = 0;
      ls >> a >> va >> b >> vb;
      if (ls.fail() || !comp_of(a, src) || !comp_of(b, dst))
        return where + "expected: link SRC SRC_VR DST DST_VR, of components declared before";
      // consecutive links of one source and destination move in one get and one set, as the master's
      if (links.empty() || links.back().src != src || links.back().dst != dst) links.push_back({src, dst, {}, {}, {}});
      links.back().src_vr.push_back(va);
      links.back().dst_vr.push_back(vb);
    } else if (word == "var") {
      fmi2ValueReference vr;
      std::string n, t;
      Var v{};
      ls >> vr >> v.kind >> n >> v.vr >> t >> v.name;
      if (ls.fail() || !comp_of(n, v.comp) || t.size() != 1 || std::string("rib").find(t[0]) == std::string::npos ||
          (v.kind != "input" && v.kind != "output" && v.kind != "parameter" && v.kind != "tunable"))
        return where + "expected: var VR input|output|parameter|tunable COMPONENT COMP_VR r|i|b VARIABLE";
      v.type = t[0];
      vars_[vr] = v;
    } else {
      return where + "unknown directive '" + word + "'";
    }
  }
  if (!(h_ > 0)) return "system.txt has no step";
  if (comps_.empty()) return "system.txt names no component";
  std::vector<wriggle::cosim::Component> steppers;
  for (const auto& c : comps_) {
    wriggle::cosim::Component k;
    k.instance = c->c;
    k.do_step2 = c->do_step, k.get_real2 = c->get_real, k.set_real2 = c->set_real;
    k.get_boolean_status2 = c->get_boolean_status, k.get_real_status2 = c->get_real_status;
    steppers.push_back(k);
  }
  schedule_ = std::make_unique<wriggle::cosim::Schedule>(std::move(steppers), std::move(links),
                                                        std::vector<wriggle::cosim::Record>{},
                                                        std::vector<wriggle::cosim::Input>{}, SYSTEM_ALGORITHM,
                                                        /*record_before_exchange=*/false);
  return {};
}

std::string SystemSlave::apply_starts() {
  for (const auto& st : starts_) {
    const Component& c = *comps_[st.comp];
    fmi2Status status;
    if (st.type == 'r') {
      status = c.set_real(c.c, &st.vr, 1, &st.value);
    } else if (st.type == 'i') {
      const fmi2Integer v = static_cast<fmi2Integer>(st.value);
      status = c.set_integer(c.c, &st.vr, 1, &v);
    } else {
      const fmi2Boolean v = st.value != 0 ? fmi2True : fmi2False;
      status = c.set_boolean(c.c, &st.vr, 1, &v);
    }
    if (status > fmi2Warning)
      return c.name + ": setting a start value (value reference " + std::to_string(st.vr) + ") failed";
  }
  return {};
}

}  // namespace

WRIGGLE_FMI2_EXPORT_SLAVE(SystemSlave)

#include "unload.hpp"
