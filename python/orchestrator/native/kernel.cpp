// wriggle.orchestrator._kernel: the step loop (schedule.hpp) for the Python master. Python
// (fmpy) loads and instantiates the FMUs and makes the plan; a Schedule runs it for many
// points per call through the FMUs' own FMI functions, with the GIL released, and returns to
// Python at least every kReturnAfter of wall time, so that a signal handler (the master's
// stop request) runs within it whatever the steps cost.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <tuple>
#include <vector>

#include "model_exchange.hpp"
#include "schedule.hpp"

namespace py = pybind11;
using wriggle::cosim::Call;
using wriggle::cosim::Failure;

namespace {

constexpr std::chrono::milliseconds kReturnAfter{100};

template <class T>
T* as_ptr(std::uintptr_t address) {
  return reinterpret_cast<T*>(address);
}

using Failed = std::optional<std::tuple<int, int, int, double, int>>;  // (component, call, status, t, signal)

Failed failed(const Failure& f) {
  if (f.component < 0) return std::nullopt;
  return std::make_tuple(f.component, static_cast<int>(f.call), f.status, f.time, f.signal);
}

using ComponentArgs = std::tuple<std::uintptr_t, std::uintptr_t, std::uintptr_t, std::uintptr_t, int,
                                 std::vector<std::uintptr_t>, std::vector<std::uintptr_t>, std::uintptr_t,
                                 std::uintptr_t, std::uintptr_t>;
using LinkArgs = std::tuple<int, int, std::vector<std::uint32_t>, std::vector<std::uint32_t>, int, std::size_t>;
using RecordArgs = std::tuple<int, std::vector<std::uint32_t>, std::vector<long>, int>;
using InputArgs = std::tuple<long, int, std::uint32_t, int, py::object, std::vector<double>>;

wriggle::cosim::Kind kind_of(int k) {
  if (k < 0 || k >= wriggle::cosim::kKinds) throw py::value_error("unknown value kind " + std::to_string(k));
  return static_cast<wriggle::cosim::Kind>(k);
}

class Kernel {
 public:
  // components: (DoStep, GetReal / GetFloat64, SetReal / SetFloat64, instance) addresses, the
  //   FMI version (2 or 3), the typed getters and setters by kind (values.hpp; 0 where none),
  //   FMI 2's GetBooleanStatus and GetRealStatus (0 for FMI 3), and a Model Exchange FMU's
  //   driver (a ModelExchange's address; 0 for a co-simulation FMU), in execution order
  // links: (src index, dst index, src value references, dst value references, kind, values:
  //   0 for one per reference), in transfer order
  // records: (component index, value references, row columns (one per value), kind)
  // inputs: (point, component index, value reference, kind, value: float, int or bytes, ramp: empty,
  //   or (ta, va, tb, vb, until) for a float ramp), by point
  Kernel(const std::vector<ComponentArgs>& components, const std::vector<LinkArgs>& links,
         const std::vector<RecordArgs>& records, const std::vector<InputArgs>& inputs, const std::string& algorithm,
         bool record_before_exchange, bool record_before_inputs)
      : schedule_(make_components(components), make_links(links), make_records(records), make_inputs(inputs),
                  algorithm, record_before_exchange, record_before_inputs) {}

  // Points i_begin .. at most n (n: the run's last, not stepped), every `every`-th recorded into
  // `out` from row 0; at most max_steps points when positive. Returns (next point, rows written,
  // the failure or None, whether a component ended the simulation: next - 1 was the last point).
  std::tuple<long, long, Failed, bool> run(double t0, double h, long i_begin, long n, long every,
                                           py::array_t<double, py::array::c_style> out, long max_steps) {
    if (every < 1) throw py::value_error("every must be at least 1, got " + std::to_string(every));
    auto o = out.mutable_unchecked<2>();
    wriggle::cosim::Rows rows{o.mutable_data(0, 0), static_cast<long>(o.shape(0)), static_cast<long>(o.shape(1))};
    if (schedule_.last_column() >= rows.width)
      throw py::value_error("out has " + std::to_string(rows.width) + " columns; a record writes column " +
                            std::to_string(schedule_.last_column()));
    wriggle::cosim::Outcome r;
    {
      py::gil_scoped_release release;
      const auto deadline = std::chrono::steady_clock::now() + kReturnAfter;
      r = schedule_.run(t0, h, i_begin, n, every, rows, max_steps, &deadline);
    }
    return {r.next, r.rows, failed(r.failure), r.ended};
  }

  // Adds values (one per point from `first`) to link k's float64 value `element` as it is set.
  void add_to_link(std::size_t k, std::size_t element, long first, std::vector<double> values) {
    try {
      schedule_.add_to_link(k, element, first, std::move(values));
    } catch (const std::invalid_argument& e) {
      throw py::value_error(e.what());
    }
  }

  // One Gauss-Seidel sweep of the links: (-1, 0), or the component and call that failed.
  std::tuple<int, int> sweep() {
    const Failure f = schedule_.sweep();
    return {f.component, static_cast<int>(f.call)};
  }

  // (component index, the time it reached) of the component that ended the simulation, or None.
  std::optional<std::tuple<int, double>> ending() const {
    const auto& e = schedule_.ending();
    if (e.component < 0) return std::nullopt;
    return std::make_tuple(e.component, e.time);
  }

  // (first number, [bytes]): the text values recorded since the last call.
  std::tuple<std::int64_t, py::list> take_texts() {
    std::int64_t first = 0;
    py::list out;
    for (auto& s : schedule_.take_texts(first)) out.append(py::bytes(s));
    return {first, out};
  }

 private:
  static std::vector<wriggle::cosim::Component> make_components(const std::vector<ComponentArgs>& in) {
    std::vector<wriggle::cosim::Component> out;
    for (const auto& [d, g, s, c, version, getters, setters, bool_status, real_status, me] : in) {
      if (version != 2 && version != 3) throw py::value_error("FMI version must be 2 or 3");
      if (getters.size() != wriggle::cosim::kKinds || setters.size() != wriggle::cosim::kKinds)
        throw py::value_error("a component needs a getter and a setter address per kind (0 where none)");
      wriggle::cosim::Component k;
      k.version = version;
      k.instance = reinterpret_cast<void*>(c);
      if (version == 2) {
        k.do_step2 = as_ptr<fmi2DoStepTYPE>(d), k.get_real2 = as_ptr<fmi2GetRealTYPE>(g), k.set_real2 = as_ptr<fmi2SetRealTYPE>(s);
        k.get_boolean_status2 = as_ptr<fmi2GetBooleanStatusTYPE>(bool_status);
        k.get_real_status2 = as_ptr<fmi2GetRealStatusTYPE>(real_status);
      } else {
        k.do_step3 = as_ptr<fmi3DoStepTYPE>(d), k.get_real3 = as_ptr<fmi3GetFloat64TYPE>(g),
        k.set_real3 = as_ptr<fmi3SetFloat64TYPE>(s);
      }
      if (me) k.me = reinterpret_cast<void*>(me), k.me_step = &wriggle::cosim::me_do_step;
      for (int j = 0; j < wriggle::cosim::kKinds; ++j) {
        k.typed.get[j] = reinterpret_cast<void*>(getters[j]);
        k.typed.set[j] = reinterpret_cast<void*>(setters[j]);
      }
      out.push_back(k);
    }
    return out;
  }
  static std::vector<wriggle::cosim::Link> make_links(const std::vector<LinkArgs>& in) {
    std::vector<wriggle::cosim::Link> out;
    for (const auto& [src, dst, a, b, kind, n] : in) {
      wriggle::cosim::Link L{src, dst, a, b, {}};
      L.values.kind = kind_of(kind);
      L.values.n = n;
      out.push_back(std::move(L));
    }
    return out;
  }
  static std::vector<wriggle::cosim::Record> make_records(const std::vector<RecordArgs>& in) {
    std::vector<wriggle::cosim::Record> out;
    for (const auto& [comp, vr, col, kind] : in) {
      wriggle::cosim::Record r{comp, vr, col, {}};
      r.values.kind = kind_of(kind);
      out.push_back(std::move(r));
    }
    return out;
  }
  static std::vector<wriggle::cosim::Input> make_inputs(const std::vector<InputArgs>& in) {
    using wriggle::cosim::Kind;
    std::vector<wriggle::cosim::Input> out;
    int k = 0;
    for (const auto& [point, comp, vr, kind, value, ramp] : in) {
      wriggle::cosim::Input u;
      u.point = point, u.comp = comp, u.vr = vr, u.signal = k++, u.kind = kind_of(kind);
      if (!ramp.empty()) {
        if (ramp.size() != 5 || (u.kind != Kind::float64 && u.kind != Kind::float32) || !(ramp[2] > ramp[0]))
          throw py::value_error("a ramp is (ta, va, tb, vb, until) with tb > ta, of a float64 or float32 input");
        u.ramp = true;
        u.ta = ramp[0], u.va = ramp[1], u.tb = ramp[2], u.vb = ramp[3];
        u.until = static_cast<long>(ramp[4]);
      }
      if (u.kind == Kind::float64) u.value = value.cast<double>();
      else if (u.kind == Kind::float32) u.slot.f = value.cast<double>();
      else if (wriggle::cosim::is_text(u.kind)) u.text = value.cast<std::string>();
      else if (u.kind == Kind::uint8 || u.kind == Kind::uint16 || u.kind == Kind::uint32 || u.kind == Kind::uint64)
        u.slot.u = value.cast<std::uint64_t>();
      else u.slot.i = value.cast<std::int64_t>();
      out.push_back(std::move(u));
    }
    return out;
  }

  wriggle::cosim::Schedule schedule_;
};

}  // namespace

// A Model Exchange FMU's driver (model_exchange.hpp) for the loop: made over the addresses of
// the FMU's functions (MeCall's order) and its instance; start() after Initialization Mode.
class MeDriver {
 public:
  MeDriver(int version, std::uintptr_t instance, const std::vector<std::uintptr_t>& calls, std::size_t nx,
           std::size_t nz, const std::string& solver, double rtol, double atol, double step, double event_tolerance)
      : me_(make(version, instance, calls, nx, nz, {solver, rtol, atol, step, event_tolerance})) {}
  int start(double t) { return me_->start(t); }
  std::uintptr_t address() const { return reinterpret_cast<std::uintptr_t>(me_.get()); }
  std::string error() const { return me_->error(); }
  py::dict counts() const {
    const auto& c = me_->counts();
    py::dict d;
    d["steps"] = c.steps, d["rejected"] = c.rejected, d["derivatives"] = c.derivatives,
    d["indicators"] = c.indicators, d["events"] = c.events, d["event_times"] = c.event_times;
    return d;
  }

 private:
  static std::unique_ptr<wriggle::cosim::ModelExchange> make(int version, std::uintptr_t instance,
                                                             const std::vector<std::uintptr_t>& calls, std::size_t nx,
                                                             std::size_t nz, wriggle::cosim::MeSettings s) {
    if (version != 2 && version != 3) throw py::value_error("FMI version must be 2 or 3");
    std::vector<void*> f;
    for (auto a : calls) f.push_back(reinterpret_cast<void*>(a));
    try {
      return std::make_unique<wriggle::cosim::ModelExchange>(version, reinterpret_cast<void*>(instance), f, nx, nz,
                                                             std::move(s));
    } catch (const std::invalid_argument& e) {
      throw py::value_error(e.what());
    }
  }
  std::unique_ptr<wriggle::cosim::ModelExchange> me_;
};

PYBIND11_MODULE(_kernel, m) {
  m.doc() = "the master's compiled step loop (schedule.hpp) over FMI 2.0 and 3.0 function pointers";
  m.def("algorithms", &wriggle::cosim::algorithms,
        "(name, description) of every co-simulation algorithm of the loop (algorithm.hpp), in its order");
  py::class_<MeDriver>(m, "ModelExchange")
      .def(py::init<int, std::uintptr_t, const std::vector<std::uintptr_t>&, std::size_t, std::size_t,
                    const std::string&, double, double, double, double>(),
           py::arg("version"), py::arg("instance"), py::arg("calls"), py::arg("nx"), py::arg("nz"), py::arg("solver"),
           py::arg("rtol"), py::arg("atol"), py::arg("step"), py::arg("event_tolerance"))
      .def("start", &MeDriver::start, py::arg("t"))
      .def_property_readonly("address", &MeDriver::address)
      .def_property_readonly("error", &MeDriver::error)
      .def_property_readonly("counts", &MeDriver::counts);
  py::class_<Kernel>(m, "Schedule")
      .def(py::init<const std::vector<ComponentArgs>&, const std::vector<LinkArgs>&, const std::vector<RecordArgs>&,
                    const std::vector<InputArgs>&, const std::string&, bool, bool>(),
           py::arg("components"), py::arg("links"), py::arg("records"), py::arg("inputs"), py::arg("algorithm"),
           py::arg("record_before_exchange"), py::arg("record_before_inputs") = false)
      .def("run", &Kernel::run, py::arg("t0"), py::arg("h"), py::arg("i_begin"), py::arg("n"), py::arg("every"),
           py::arg("out"), py::arg("max_steps") = 0)
      .def("add_to_link", &Kernel::add_to_link, py::arg("link"), py::arg("element"), py::arg("first"),
           py::arg("values"))
      .def("sweep", &Kernel::sweep)
      .def("ending", &Kernel::ending)
      .def("take_texts", &Kernel::take_texts);
}
