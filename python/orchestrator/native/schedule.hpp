// The co-simulation step loop, written once: the Python master runs it through its compiled
// kernel (kernel.cpp) and the exported system FMU (system_fmu.cpp) runs it inside its
// fmi2DoStep. A Schedule is a plan made elsewhere (the master's: the execution order, the links
// in transfer order, what to record, the input signals); this file only executes it.
//
// At each communication point i (t = t0 + i h, from the integer i, never accumulated):
//   1. the input signals whose point is i are set;
//   2. every link moves its source's outputs to its destination's inputs: in transfer order
//      (Gauss-Seidel: each source's inputs are set before its outputs are read), or all reads
//      first, then all writes (Jacobi);
//   3. on a recording point, the recorded outputs are read into a row (after the exchange;
//      for Jacobi with record_before_exchange, before it: the values transferred at t);
//   4. unless i is the run's last point, every component steps [t, t + h] in execution order,
//      with the same h every step.
// A call that fails ends the run at that point; the Failure says which component, which call
// and its status, so that the caller can name it with the component's own message.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"

namespace wriggle {
namespace cosim {

// One component, FMI 2.0 or 3.0: its instance and the three functions the loop calls. Both
// versions number the statuses alike (OK 0, Warning 1, Discard 2, Error 3, Fatal 4).
struct Component {
  int version = 2;
  void* instance = nullptr;
  fmi2DoStepTYPE* do_step2 = nullptr;
  fmi2GetRealTYPE* get_real2 = nullptr;
  fmi2SetRealTYPE* set_real2 = nullptr;
  fmi3DoStepTYPE* do_step3 = nullptr;
  fmi3GetFloat64TYPE* get_real3 = nullptr;
  fmi3SetFloat64TYPE* set_real3 = nullptr;

  int do_step(double t, double h) const {
    if (version == 2) return do_step2(instance, t, h, fmi2True);
    fmi3Boolean event = false, terminate = false, early = false;
    fmi3Float64 last = 0.0;
    return do_step3(instance, t, h, true, &event, &terminate, &early, &last);
  }
  int get_real(const std::uint32_t* vr, std::size_t n, double* out) const {
    return version == 2 ? static_cast<int>(get_real2(instance, vr, n, out))
                        : static_cast<int>(get_real3(instance, vr, n, out, n));
  }
  int set_real(const std::uint32_t* vr, std::size_t n, const double* in) const {
    return version == 2 ? static_cast<int>(set_real2(instance, vr, n, in))
                        : static_cast<int>(set_real3(instance, vr, n, in, n));
  }
};

// A source's outputs to a destination's inputs, moved in one get and one set.
struct Link {
  int src = 0, dst = 0;
  std::vector<std::uint32_t> src_vr, dst_vr;
  std::vector<double> buf;
};

// Outputs of one component into columns of the recorded row (column 0 is the time).
struct Record {
  int comp = 0;
  std::vector<std::uint32_t> vr;
  std::vector<long> column;
  std::vector<double> buf;
};

// A value of an input signal, set at communication point `point` (zero-order hold: it stays
// until the signal's next value). `signal` numbers the signal for the caller's messages.
struct Input {
  long point = 0;
  int comp = 0;
  std::uint32_t vr = 0;
  double value = 0.0;
  int signal = 0;
};

enum class Call : int { none = 0, do_step = 1, get = 2, set = 3, input = 4 };

struct Failure {
  int component = -1;  // index in execution order; -1: no failure
  Call call = Call::none;
  int status = 0;
  double time = 0.0;
  int signal = -1;     // the input signal, for Call::input
};

struct Outcome {
  long next = 0;       // the next point to process
  long rows = 0;       // rows written
  Failure failure;
};

// Where recorded rows go: `capacity` rows of `width` doubles, row-major.
struct Rows {
  double* data = nullptr;
  long capacity = 0;
  long width = 0;
};

class Schedule {
 public:
  Schedule(std::vector<Component> components, std::vector<Link> links, std::vector<Record> records,
           std::vector<Input> inputs, bool jacobi, bool record_before_exchange)
      : comps_(std::move(components)), links_(std::move(links)), records_(std::move(records)),
        inputs_(std::move(inputs)), jacobi_(jacobi), record_before_(jacobi && record_before_exchange) {
    auto check_index = [&](int k) {
      if (k < 0 || k >= static_cast<int>(comps_.size())) throw std::invalid_argument("component index out of range");
    };
    for (auto& L : links_) {
      if (L.src_vr.size() != L.dst_vr.size()) throw std::invalid_argument("link value references differ in length");
      check_index(L.src);
      check_index(L.dst);
      L.buf.assign(L.src_vr.size(), 0.0);
    }
    for (auto& r : records_) {
      if (r.vr.size() != r.column.size())
        throw std::invalid_argument("record value references and columns differ in length");
      check_index(r.comp);
      for (long j : r.column) {
        if (j < 1) throw std::invalid_argument("record column " + std::to_string(j) + " out of range (column 0 is the time)");
        last_column_ = std::max(last_column_, j);
      }
      r.buf.assign(r.vr.size(), 0.0);
    }
    for (std::size_t k = 0; k < inputs_.size(); ++k) {
      check_index(inputs_[k].comp);
      if (k && inputs_[k].point < inputs_[k - 1].point) throw std::invalid_argument("input values out of point order");
    }
  }

  long last_column() const { return last_column_; }

  // One Gauss-Seidel sweep of every link, in transfer order (the consistent initial values
  // after initialization, whatever the algorithm).
  Failure sweep() {
    Failure f;
    for (auto& L : links_)
      if (!get(L, f) || !set(L, f)) return f;
    return f;
  }

  // Processes points i = i_begin .. at most n (t = t0 + i h); point n is the run's last:
  // exchanged and recorded, not stepped. Records every `every`-th point (grid-absolute) into
  // `rows` until it is full; `every` = 0 records nothing. Ends before i_begin + max_steps
  // points when max_steps > 0, and, when `deadline` is set, once it has passed (so that a
  // caller can honour a stop request within it, whatever the steps cost).
  Outcome run(double t0, double h, long i_begin, long n, long every, Rows rows, long max_steps,
              const std::chrono::steady_clock::time_point* deadline = nullptr) {
    if (every < 0) throw std::invalid_argument("every must not be negative, got " + std::to_string(every));
    if (every > 0 && rows.capacity < 1)  // no row could be written: the loop would return having done nothing
      throw std::invalid_argument("a buffer of no rows; recording needs room for at least one");
    if (every > 0 && last_column_ >= rows.width)  // rows are written by index: a column past the end would write outside
      throw std::invalid_argument("a row has " + std::to_string(rows.width) + " columns; a record writes column " +
                                  std::to_string(last_column_));
    Outcome out;
    long i = i_begin;
    const long i_stop = max_steps > 0 ? i_begin + max_steps : n + 1;
    // the next input value at or after i_begin (earlier ones were played by earlier calls)
    auto next_input = std::lower_bound(inputs_.begin(), inputs_.end(), i_begin,
                                       [](const Input& a, long p) { return a.point < p; });
    // the clock is read every `stride` points, the stride doubling while points are fast
    auto last = std::chrono::steady_clock::now();
    long stride = 1, next_check = i_begin + 1;
    for (; i <= n && i < i_stop; ++i) {
      if (deadline && i >= next_check) {
        const auto now = std::chrono::steady_clock::now();
        if (now > *deadline) break;
        if (now - last < std::chrono::milliseconds(1) && stride < 1024) stride *= 2;
        last = now;
        next_check = i + stride;
      }
      const double t = t0 + static_cast<double>(i) * h;
      const bool rec = every > 0 && i % every == 0;
      if (rec && out.rows == rows.capacity) break;  // the caller takes the rows and calls again from i
      Failure& f = out.failure;
      for (; next_input != inputs_.end() && next_input->point == i; ++next_input) {
        const Input& u = *next_input;
        const int status = comps_[u.comp].set_real(&u.vr, 1, &u.value);
        if (status > fmi2Warning) return fail(out, i, u.comp, Call::input, status, t, u.signal);
      }
      if (!record_before_ && !transfer(f)) return at(out, i, t);
      if (rec) {
        double* row = rows.data + out.rows * rows.width;
        row[0] = t;
        for (auto& r : records_) {
          const int status = comps_[r.comp].get_real(r.vr.data(), r.vr.size(), r.buf.data());
          if (status > fmi2Warning) return fail(out, i, r.comp, Call::get, status, t);
          for (std::size_t j = 0; j < r.vr.size(); ++j) row[r.column[j]] = r.buf[j];
        }
        ++out.rows;
      }
      if (record_before_ && !transfer(f)) return at(out, i, t);
      if (i == n) { ++i; break; }
      for (std::size_t c = 0; c < comps_.size(); ++c) {
        const int status = comps_[c].do_step(t, h);
        if (status > fmi2Warning) return fail(out, i, static_cast<int>(c), Call::do_step, status, t);
      }
    }
    out.next = i;
    return out;
  }

 private:
  static Outcome& fail(Outcome& out, long i, int comp, Call call, int status, double t, int signal = -1) {
    out.next = i;
    out.failure = {comp, call, status, t, signal};
    return out;
  }
  static Outcome& at(Outcome& out, long i, double t) {
    out.next = i;
    out.failure.time = t;
    return out;
  }

  bool transfer(Failure& f) {
    if (!jacobi_) {
      for (auto& L : links_) {
        if (!get(L, f) || !set(L, f)) return false;
      }
      return true;
    }
    for (auto& L : links_)
      if (!get(L, f)) return false;
    for (auto& L : links_)
      if (!set(L, f)) return false;
    return true;
  }
  bool get(Link& L, Failure& f) {
    const int status = comps_[L.src].get_real(L.src_vr.data(), L.src_vr.size(), L.buf.data());
    if (status > fmi2Warning) { f.component = L.src; f.call = Call::get; f.status = status; return false; }
    return true;
  }
  bool set(Link& L, Failure& f) {
    const int status = comps_[L.dst].set_real(L.dst_vr.data(), L.dst_vr.size(), L.buf.data());
    if (status > fmi2Warning) { f.component = L.dst; f.call = Call::set; f.status = status; return false; }
    return true;
  }

  std::vector<Component> comps_;
  std::vector<Link> links_;
  std::vector<Record> records_;
  std::vector<Input> inputs_;
  long last_column_ = 0;
  bool jacobi_, record_before_;
};

}  // namespace cosim
}  // namespace wriggle
