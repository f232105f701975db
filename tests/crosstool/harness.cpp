// A co-simulation master in plain C++ on the FMI 2.0 C API alone, for loading the FMUs' binaries
// where Python and fmpy are not: the win64 DLLs under wine, the linux64 libraries built from the
// FMUs' sources. tests/crosstool/test_portable.py writes its script from the orchestrator's master (the
// execution order, the links in the master's transfer order, the start values), so that it
// steps with the master's semantics: at each communication point every link in order (get the
// source's outputs, set the destination's inputs: Gauss-Seidel), the point recorded, then every
// FMU steps [t, t + h] in the execution order.
//
//   harness SCRIPT     (prints the recorded points, one line each: t and the outputs, %.17g)
//
// Script lines (whitespace separated; paths without spaces):
//   fmu NAME LIBRARY GUID RESOURCE_URI         an FMI 2.0 component
//   fmu3 NAME LIBRARY TOKEN RESOURCE_PATH      an FMI 3.0 component (a path, not a URI, in FMI 3)
//   real|integer|int64|boolean NAME VR VALUE  a start value, set before initialization (int64:
//                                          an FMI 3 Enumeration; an FMI 2 one is an integer)
//   link SRC_NAME SRC_VR DST_NAME DST_VR   one Real link, in the transfer order
//   output NAME VR                         a recorded Real output
//   run H N EVERY                          N steps of H s, a row every EVERY points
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

#include "fmi2Functions.h"
#include "fmi3FunctionTypes.h"

#ifdef _WIN32
#include <windows.h>
using Library = HMODULE;
static Library open_library(const std::string& path) { return LoadLibraryA(path.c_str()); }
static void* symbol(Library lib, const char* name) { return reinterpret_cast<void*>(GetProcAddress(lib, name)); }
static void close_library(Library lib) { FreeLibrary(lib); }
#else
#include <dlfcn.h>
using Library = void*;
static Library open_library(const std::string& path) { return dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL); }
static void* symbol(Library lib, const char* name) { return dlsym(lib, name); }
static void close_library(Library lib) { dlclose(lib); }
#endif

namespace {

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "harness: %s\n", what.c_str());
  std::exit(1);
}

void logger(fmi2ComponentEnvironment, fmi2String instance, fmi2Status status, fmi2String category,
            fmi2String message, ...) {
  char text[2048];
  va_list args;
  va_start(args, message);
  std::vsnprintf(text, sizeof text, message, args);
  va_end(args);
  std::fprintf(stderr, "[%s] %s (%d): %s\n", instance, category, static_cast<int>(status), text);
}

const fmi2CallbackFunctions callbacks = {logger, std::calloc, std::free, nullptr, nullptr};

void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
  std::fprintf(stderr, "[%s] %s (%d): %s\n", static_cast<const char*>(env), category, static_cast<int>(status), message);
}

struct Fmu3 {
  fmi3InstantiateCoSimulationTYPE* instantiate = nullptr;
  fmi3EnterInitializationModeTYPE* enter = nullptr;
  fmi3ExitInitializationModeTYPE* exit = nullptr;
  fmi3SetFloat64TYPE* set_real = nullptr;
  fmi3SetInt32TYPE* set_int32 = nullptr;
  fmi3SetInt64TYPE* set_int64 = nullptr;
  fmi3SetBooleanTYPE* set_boolean = nullptr;
  fmi3GetFloat64TYPE* get_real = nullptr;
  fmi3DoStepTYPE* do_step = nullptr;
  fmi3TerminateTYPE* terminate = nullptr;
  fmi3FreeInstanceTYPE* free_instance = nullptr;
};

struct Fmu {
  std::string name;
  int version = 2;
  Fmu3 v3;
  Library lib = nullptr;
  fmi2Component c = nullptr;
  fmi2InstantiateTYPE* instantiate = nullptr;
  fmi2SetupExperimentTYPE* setup = nullptr;
  fmi2EnterInitializationModeTYPE* enter = nullptr;
  fmi2ExitInitializationModeTYPE* exit = nullptr;
  fmi2SetRealTYPE* set_real = nullptr;
  fmi2SetIntegerTYPE* set_integer = nullptr;
  fmi2SetBooleanTYPE* set_boolean = nullptr;
  fmi2GetRealTYPE* get_real = nullptr;
  fmi2DoStepTYPE* do_step = nullptr;
  fmi2TerminateTYPE* terminate = nullptr;
  fmi2FreeInstanceTYPE* free_instance = nullptr;
};

// The calls the loop makes, either version (the statuses are numbered alike).
int get_real(Fmu& f, const fmi2ValueReference* vr, fmi2Real* v) {
  return f.version == 2 ? static_cast<int>(f.get_real(f.c, vr, 1, v)) : static_cast<int>(f.v3.get_real(f.c, vr, 1, v, 1));
}
int set_real(Fmu& f, const fmi2ValueReference* vr, const fmi2Real* v) {
  return f.version == 2 ? static_cast<int>(f.set_real(f.c, vr, 1, v)) : static_cast<int>(f.v3.set_real(f.c, vr, 1, v, 1));
}
int do_step(Fmu& f, double t, double h) {
  if (f.version == 2) return f.do_step(f.c, t, h, fmi2True);
  fmi3Boolean event = false, term = false, early = false;
  fmi3Float64 last = 0;
  return f.v3.do_step(f.c, t, h, true, &event, &term, &early, &last);
}

template <class F>
void bind(Fmu& f, F*& fn, const char* name) {
  fn = reinterpret_cast<F*>(symbol(f.lib, name));
  if (!fn) fail(f.name + ": no " + name + " in its library");
}

void check(int s, const Fmu& f, const char* what) {
  if (s > fmi2Warning) fail(f.name + ": " + what + " returned " + std::to_string(s));
}

struct Link {
  int src, dst;
  fmi2ValueReference src_vr, dst_vr;
};

template <class FmuOf>
bool f3_set(const std::string& word, std::istringstream& ls, std::vector<Fmu>& fmus, FmuOf&& fmu_of) {
  if (word != "real" && word != "integer" && word != "int64" && word != "boolean") return false;
  const auto pos = ls.tellg();
  std::string name;
  ls >> name;
  Fmu& f = fmus[fmu_of(name)];
  if (f.version != 3) {  // an FMI 2 component's: the caller reads the line again
    ls.clear();
    ls.seekg(pos);
    return false;
  }
  fmi3ValueReference vr;
  double value;
  ls >> vr >> value;
  if (word == "real") check(f.v3.set_real(f.c, &vr, 1, &value, 1), f, "fmi3SetFloat64");
  else if (word == "integer") {
    const fmi3Int32 v = static_cast<fmi3Int32>(value);
    check(f.v3.set_int32(f.c, &vr, 1, &v, 1), f, "fmi3SetInt32");
  } else if (word == "int64") {
    const fmi3Int64 v = static_cast<fmi3Int64>(value);
    check(f.v3.set_int64(f.c, &vr, 1, &v, 1), f, "fmi3SetInt64");
  } else {
    const fmi3Boolean v = value != 0;
    check(f.v3.set_boolean(f.c, &vr, 1, &v, 1), f, "fmi3SetBoolean");
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) fail("usage: harness SCRIPT");
  std::ifstream in(argv[1]);
  if (!in) fail(std::string("cannot read ") + argv[1]);
  std::vector<Fmu> fmus;
  std::vector<std::unique_ptr<std::string>> names;  // the FMI 3 instance environments (the names)
  std::map<std::string, int> index;
  std::vector<Link> links;
  std::vector<std::pair<int, fmi2ValueReference>> outputs;
  double h = 0;
  long n = 0, every = 1;
  auto fmu_of = [&](const std::string& name) {
    auto it = index.find(name);
    if (it == index.end()) fail("no fmu " + name + " declared before its use");
    return it->second;
  };
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string word;
    if (!(ls >> word) || word[0] == '#') continue;
    if (word == "fmu") {
      Fmu f;
      std::string lib, guid, resources;
      ls >> f.name >> lib >> guid >> resources;
      f.lib = open_library(lib);
      if (!f.lib) fail("cannot load " + lib);
      bind(f, f.instantiate, "fmi2Instantiate");
      bind(f, f.setup, "fmi2SetupExperiment");
      bind(f, f.enter, "fmi2EnterInitializationMode");
      bind(f, f.exit, "fmi2ExitInitializationMode");
      bind(f, f.set_real, "fmi2SetReal");
      bind(f, f.set_integer, "fmi2SetInteger");
      bind(f, f.set_boolean, "fmi2SetBoolean");
      bind(f, f.get_real, "fmi2GetReal");
      bind(f, f.do_step, "fmi2DoStep");
      bind(f, f.terminate, "fmi2Terminate");
      bind(f, f.free_instance, "fmi2FreeInstance");
      f.c = f.instantiate(f.name.c_str(), fmi2CoSimulation, guid.c_str(), resources.c_str(), &callbacks,
                          fmi2False, fmi2False);
      if (!f.c) fail(f.name + ": fmi2Instantiate failed");
      check(f.setup(f.c, fmi2False, 0.0, 0.0, fmi2False, 0.0), f, "fmi2SetupExperiment");
      index[f.name] = static_cast<int>(fmus.size());
      fmus.push_back(f);
    } else if (word == "fmu3") {
      Fmu f;
      f.version = 3;
      std::string lib, token, resources;
      ls >> f.name >> lib >> token >> resources;
      f.lib = open_library(lib);
      if (!f.lib) fail("cannot load " + lib);
      bind(f, f.v3.instantiate, "fmi3InstantiateCoSimulation");
      bind(f, f.v3.enter, "fmi3EnterInitializationMode");
      bind(f, f.v3.exit, "fmi3ExitInitializationMode");
      bind(f, f.v3.set_real, "fmi3SetFloat64");
      bind(f, f.v3.set_int32, "fmi3SetInt32");
      bind(f, f.v3.set_int64, "fmi3SetInt64");
      bind(f, f.v3.set_boolean, "fmi3SetBoolean");
      bind(f, f.v3.get_real, "fmi3GetFloat64");
      bind(f, f.v3.do_step, "fmi3DoStep");
      bind(f, f.v3.terminate, "fmi3Terminate");
      bind(f, f.v3.free_instance, "fmi3FreeInstance");
      names.push_back(std::make_unique<std::string>(f.name));
      f.c = f.v3.instantiate(f.name.c_str(), token.c_str(), resources.c_str(), false, false, false, false, nullptr, 0,
                             const_cast<char*>(names.back()->c_str()), logger3, nullptr);
      if (!f.c) fail(f.name + ": fmi3InstantiateCoSimulation failed");
      index[f.name] = static_cast<int>(fmus.size());
      fmus.push_back(f);
    } else if (f3_set(word, ls, fmus, fmu_of)) {
      // an FMI 3 component's start value
    } else if (word == "real" || word == "integer" || word == "int64" || word == "boolean") {
      std::string name;
      fmi2ValueReference vr;
      double value;
      ls >> name >> vr >> value;
      Fmu& f = fmus[fmu_of(name)];
      if (word == "real") {
        check(f.set_real(f.c, &vr, 1, &value), f, "fmi2SetReal");
      } else if (word == "integer" || word == "int64") {
        const fmi2Integer v = static_cast<fmi2Integer>(value);
        check(f.set_integer(f.c, &vr, 1, &v), f, "fmi2SetInteger");
      } else {
        const fmi2Boolean v = value != 0 ? fmi2True : fmi2False;
        check(f.set_boolean(f.c, &vr, 1, &v), f, "fmi2SetBoolean");
      }
    } else if (word == "link") {
      std::string src, dst;
      Link L{};
      ls >> src >> L.src_vr >> dst >> L.dst_vr;
      L.src = fmu_of(src);
      L.dst = fmu_of(dst);
      links.push_back(L);
    } else if (word == "output") {
      std::string name;
      fmi2ValueReference vr;
      ls >> name >> vr;
      outputs.emplace_back(fmu_of(name), vr);
    } else if (word == "run") {
      ls >> h >> n >> every;
    } else {
      fail("unknown script line: " + line);
    }
    if (ls.fail()) fail("cannot read script line: " + line);
  }
  if (h <= 0 || n <= 0 || every <= 0) fail("no run line with H > 0, N > 0, EVERY > 0");

  for (auto& f : fmus) {
    if (f.version == 2) {
      check(f.enter(f.c), f, "fmi2EnterInitializationMode");
      check(f.exit(f.c), f, "fmi2ExitInitializationMode");
    } else {
      check(f.v3.enter(f.c, false, 0.0, 0.0, false, 0.0), f, "fmi3EnterInitializationMode");
      check(f.v3.exit(f.c), f, "fmi3ExitInitializationMode");
    }
  }
  for (long i = 0; i <= n; ++i) {
    const double t = i * h;  // from the integer, never accumulated (the master's grid)
    for (const auto& L : links) {
      fmi2Real v;
      check(get_real(fmus[L.src], &L.src_vr, &v), fmus[L.src], "get real");
      check(set_real(fmus[L.dst], &L.dst_vr, &v), fmus[L.dst], "set real");
    }
    if (i % every == 0) {
      std::printf("%.17g", t);
      for (const auto& [k, vr] : outputs) {
        fmi2Real v;
        check(get_real(fmus[k], &vr, &v), fmus[k], "get real");
        std::printf(" %.17g", v);
      }
      std::printf("\n");
    }
    if (i == n) break;
    for (auto& f : fmus) check(do_step(f, t, h), f, "do step");
  }
  for (auto& f : fmus) {
    if (f.version == 2) {
      f.terminate(f.c);
      f.free_instance(f.c);
    } else {
      f.v3.terminate(f.c);
      f.v3.free_instance(f.c);
    }
    close_library(f.lib);
  }
  return 0;
}
