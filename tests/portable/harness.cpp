// A co-simulation master in plain C++ on the FMI 2.0 C API alone, for loading the FMUs' binaries
// where Python and fmpy are not: the win64 DLLs under wine, the linux64 libraries built from the
// FMUs' sources. tests/test_portable.py writes its script from the orchestrator's master (the
// execution order, the links in the master's transfer order, the start values), so that it
// steps with the master's semantics: at each communication point every link in order (get the
// source's outputs, set the destination's inputs: Gauss-Seidel), the point recorded, then every
// FMU steps [t, t + h] in the execution order.
//
//   harness SCRIPT     (prints the recorded points, one line each: t and the outputs, %.17g)
//
// Script lines (whitespace separated; paths without spaces):
//   fmu NAME LIBRARY GUID RESOURCE_URI
//   real|integer|boolean NAME VR VALUE     a start value, set before initialization
//   link SRC_NAME SRC_VR DST_NAME DST_VR   one Real link, in the transfer order
//   output NAME VR                         a recorded Real output
//   run H N EVERY                          N steps of H s, a row every EVERY points
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fmi2Functions.h"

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

struct Fmu {
  std::string name;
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

template <class F>
void bind(Fmu& f, F*& fn, const char* name) {
  fn = reinterpret_cast<F*>(symbol(f.lib, name));
  if (!fn) fail(f.name + ": no " + name + " in its library");
}

void check(fmi2Status s, const Fmu& f, const char* what) {
  if (s > fmi2Warning) fail(f.name + ": " + what + " returned " + std::to_string(static_cast<int>(s)));
}

struct Link {
  int src, dst;
  fmi2ValueReference src_vr, dst_vr;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) fail("usage: harness SCRIPT");
  std::ifstream in(argv[1]);
  if (!in) fail(std::string("cannot read ") + argv[1]);
  std::vector<Fmu> fmus;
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
    } else if (word == "real" || word == "integer" || word == "boolean") {
      std::string name;
      fmi2ValueReference vr;
      double value;
      ls >> name >> vr >> value;
      Fmu& f = fmus[fmu_of(name)];
      if (word == "real") {
        check(f.set_real(f.c, &vr, 1, &value), f, "fmi2SetReal");
      } else if (word == "integer") {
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
    check(f.enter(f.c), f, "fmi2EnterInitializationMode");
    check(f.exit(f.c), f, "fmi2ExitInitializationMode");
  }
  for (long i = 0; i <= n; ++i) {
    const double t = i * h;  // from the integer, never accumulated (the master's grid)
    for (const auto& L : links) {
      fmi2Real v;
      check(fmus[L.src].get_real(fmus[L.src].c, &L.src_vr, 1, &v), fmus[L.src], "fmi2GetReal");
      check(fmus[L.dst].set_real(fmus[L.dst].c, &L.dst_vr, 1, &v), fmus[L.dst], "fmi2SetReal");
    }
    if (i % every == 0) {
      std::printf("%.17g", t);
      for (const auto& [k, vr] : outputs) {
        fmi2Real v;
        check(fmus[k].get_real(fmus[k].c, &vr, 1, &v), fmus[k], "fmi2GetReal");
        std::printf(" %.17g", v);
      }
      std::printf("\n");
    }
    if (i == n) break;
    for (auto& f : fmus) check(f.do_step(f.c, t, h, fmi2True), f, "fmi2DoStep");
  }
  for (auto& f : fmus) {
    f.terminate(f.c);
    f.free_instance(f.c);
    close_library(f.lib);
  }
  return 0;
}
