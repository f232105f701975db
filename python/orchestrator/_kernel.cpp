// wriggle.orchestrator._kernel: the master's step loop in C++. Python (fmpy) loads and instantiates
// the FMUs and plans the schedule (order, value references, links, recording); this kernel
// runs that schedule for many steps per call through the FMUs' own fmi2DoStep / fmi2GetReal /
// fmi2SetReal function pointers (fmi3DoStep / fmi3GetFloat64 / fmi3SetFloat64 for an FMI 3.0
// component; a system may mix both), so the hot loop pays no Python per call. It makes exactly the
// calls, in exactly the order, of the Python loop in orchestrator/master.py, so both give
// identical results (tested bit for bit).
#include <chrono>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"

namespace py = pybind11;

namespace {

// One component, FMI 2.0 or 3.0; its calls return the status as an int (the two versions
// number OK, Warning, Discard, Error, Fatal alike).
struct Component {
  int version;
  fmi2DoStepTYPE* do_step2;
  fmi2GetRealTYPE* get_real2;
  fmi2SetRealTYPE* set_real2;
  fmi3DoStepTYPE* do_step3;
  fmi3GetFloat64TYPE* get_real3;
  fmi3SetFloat64TYPE* set_real3;
  void* c;

  int do_step(double t, double h) const {
    if (version == 2) return do_step2(c, t, h, fmi2True);
    fmi3Boolean event = false, terminate = false, early = false;
    fmi3Float64 last = 0.0;
    return do_step3(c, t, h, true, &event, &terminate, &early, &last);
  }
  int get_real(const unsigned* vr, std::size_t n, double* out) const {
    return version == 2 ? static_cast<int>(get_real2(c, vr, n, out)) : static_cast<int>(get_real3(c, vr, n, out, n));
  }
  int set_real(const unsigned* vr, std::size_t n, const double* in) const {
    return version == 2 ? static_cast<int>(set_real2(c, vr, n, in)) : static_cast<int>(set_real3(c, vr, n, in, n));
  }
};

struct Link {
  int src, dst;
  std::vector<fmi2ValueReference> src_vr, dst_vr;
  std::vector<fmi2Real> buf;
};

struct Record {
  int comp;
  std::vector<fmi2ValueReference> vr;
  std::vector<long> column;  // columns in the output row (0 is time)
  std::vector<fmi2Real> buf;
};

template <class T>
T* as_ptr(std::uintptr_t address) {
  return reinterpret_cast<T*>(address);
}

class Schedule {
 public:
  // components: (DoStep, GetReal / GetFloat64, SetReal / SetFloat64, instance) addresses and the
  // FMI version (2 or 3), in step order
  // links: (src index, dst index, src value references, dst value references), in sweep order
  // record: (component index, value references, output columns)
  Schedule(const std::vector<std::tuple<std::uintptr_t, std::uintptr_t, std::uintptr_t, std::uintptr_t, int>>& components,
           const std::vector<std::tuple<int, int, std::vector<unsigned>, std::vector<unsigned>>>& links,
           const std::vector<std::tuple<int, std::vector<unsigned>, std::vector<long>>>& record, bool jacobi,
           bool record_before_exchange)
      : jacobi_(jacobi), record_before_(record_before_exchange) {
    for (const auto& [d, g, s, c, version] : components) {
      if (version != 2 && version != 3) throw py::value_error("FMI version must be 2 or 3");
      Component k{version, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, reinterpret_cast<void*>(c)};
      if (version == 2) {
        k.do_step2 = as_ptr<fmi2DoStepTYPE>(d), k.get_real2 = as_ptr<fmi2GetRealTYPE>(g), k.set_real2 = as_ptr<fmi2SetRealTYPE>(s);
      } else {
        k.do_step3 = as_ptr<fmi3DoStepTYPE>(d), k.get_real3 = as_ptr<fmi3GetFloat64TYPE>(g), k.set_real3 = as_ptr<fmi3SetFloat64TYPE>(s);
      }
      comps_.push_back(k);
    }
    for (const auto& [src, dst, a, b] : links) {
      if (a.size() != b.size()) throw py::value_error("link value references differ in length");
      check_index(src);
      check_index(dst);
      links_.push_back({src, dst, {a.begin(), a.end()}, {b.begin(), b.end()}, std::vector<fmi2Real>(a.size())});
    }
    for (const auto& [comp, vr, col] : record) {
      if (vr.size() != col.size()) throw py::value_error("record value references and columns differ in length");
      check_index(comp);
      for (long j : col) {
        if (j < 1) throw py::value_error("record column " + std::to_string(j) + " out of range (column 0 is the time)");
        last_column_ = std::max(last_column_, j);
      }
      records_.push_back({comp, {vr.begin(), vr.end()}, col, std::vector<fmi2Real>(vr.size())});
    }
  }

  // Runs communication points i = i_begin .. n (t = t0 + i h), recording every `every` points
  // into `out` from row 0 until it is full. Returns (next i, rows written, failed component or
  // -1, fmi2 status of the failure, time of the failure).
  static constexpr std::chrono::milliseconds kReturnAfter{100};

  std::tuple<long, long, int, int, double> run(double t0, double h, long i_begin, long n, long every,
                                               py::array_t<double, py::array::c_style> out, long max_steps) {
    auto o = out.mutable_unchecked<2>();
    if (every < 1) throw py::value_error("every must be at least 1, got " + std::to_string(every));
    if (last_column_ >= o.shape(1))  // (a row is written by index: a column past its end would write outside `out`)
      throw py::value_error("out has " + std::to_string(o.shape(1)) + " columns; a record writes column " +
                            std::to_string(last_column_));
    const long rows_cap = o.shape(0);
    long rows = 0;
    long i = i_begin;
    const long i_stop = max_steps > 0 ? i_begin + max_steps : n + 1;
    // back to Python at least every kReturnAfter of wall time, whatever the steps cost, so that
    // a signal handler (SIGINT, SIGTERM: the master's stop request) runs within it
    // (the clock is read every `stride` steps, the stride doubling while steps are fast)
    auto last = std::chrono::steady_clock::now();
    const auto deadline = last + kReturnAfter;
    long stride = 1, next_check = i_begin + 1;
    py::gil_scoped_release release;
    for (; i <= n && i < i_stop; ++i) {
      if (i >= next_check) {
        const auto now = std::chrono::steady_clock::now();
        if (now > deadline) break;
        if (now - last < std::chrono::milliseconds(1) && stride < 1024) stride *= 2;
        last = now;
        next_check = i + stride;
      }
      const double t = t0 + static_cast<double>(i) * h;
      const bool rec = i % every == 0;
      if (rec && rows == rows_cap) break;  // the caller flushes and calls again from i
      int status = 0, who = -1;
      if (!(jacobi_ && record_before_)) {
        if (!transfer(status, who)) return {i, rows, who, status, t};
      }
      if (rec) {
        double* row = o.mutable_data(rows, 0);
        row[0] = t;
        for (auto& r : records_) {
          const Component& k = comps_[r.comp];
          status = k.get_real(r.vr.data(), r.vr.size(), r.buf.data());
          if (status > fmi2Warning) return {i, rows, r.comp, status, t};
          for (std::size_t j = 0; j < r.vr.size(); ++j) row[r.column[j]] = r.buf[j];
        }
        ++rows;
      }
      if (jacobi_ && record_before_) {
        if (!transfer(status, who)) return {i, rows, who, status, t};
      }
      if (i == n) { ++i; break; }
      // the same h every step; the points t0 + i h come from the integer i, never accumulated
      for (std::size_t c = 0; c < comps_.size(); ++c) {
        status = comps_[c].do_step(t, h);
        if (status > fmi2Warning) return {i, rows, static_cast<int>(c), status, t};
      }
    }
    return {i, rows, -1, 0, 0.0};
  }

 private:
  void check_index(int k) const {
    if (k < 0 || k >= static_cast<int>(comps_.size())) throw py::value_error("component index out of range");
  }

  bool transfer(int& status, int& who) {
    if (!jacobi_) {
      for (auto& L : links_) {
        const Component& a = comps_[L.src];
        const Component& b = comps_[L.dst];
        if ((status = a.get_real(L.src_vr.data(), L.src_vr.size(), L.buf.data())) > fmi2Warning) { who = L.src; return false; }
        if ((status = b.set_real(L.dst_vr.data(), L.dst_vr.size(), L.buf.data())) > fmi2Warning) { who = L.dst; return false; }
      }
      return true;
    }
    for (auto& L : links_) {
      const Component& a = comps_[L.src];
      if ((status = a.get_real(L.src_vr.data(), L.src_vr.size(), L.buf.data())) > fmi2Warning) { who = L.src; return false; }
    }
    for (auto& L : links_) {
      const Component& b = comps_[L.dst];
      if ((status = b.set_real(L.dst_vr.data(), L.dst_vr.size(), L.buf.data())) > fmi2Warning) { who = L.dst; return false; }
    }
    return true;
  }

  std::vector<Component> comps_;
  std::vector<Link> links_;
  std::vector<Record> records_;
  long last_column_ = 0;  // the largest column a record writes (checked against each run's row width)
  bool jacobi_, record_before_;
};

}  // namespace

PYBIND11_MODULE(_kernel, m) {
  m.doc() = "the orchestrator's compiled step loop over FMI 2.0 and 3.0 function pointers";
  py::class_<Schedule>(m, "Schedule")
      .def(py::init<const std::vector<std::tuple<std::uintptr_t, std::uintptr_t, std::uintptr_t, std::uintptr_t, int>>&,
                    const std::vector<std::tuple<int, int, std::vector<unsigned>, std::vector<unsigned>>>&,
                    const std::vector<std::tuple<int, std::vector<unsigned>, std::vector<long>>>&, bool, bool>(),
           py::arg("components"), py::arg("links"), py::arg("record"), py::arg("jacobi"),
           py::arg("record_before_exchange"))
      .def("run", &Schedule::run, py::arg("t0"), py::arg("h"), py::arg("i_begin"), py::arg("n"), py::arg("every"),
           py::arg("out"), py::arg("max_steps") = 0);
}
