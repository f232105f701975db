// The co-simulation step loop, written once: the Python master runs it through its compiled
// kernel (kernel.cpp) and the exported system FMU (system_fmu.cpp) runs it inside its
// fmi2DoStep. A Schedule is a plan made elsewhere (the master's: the execution order, the links
// in transfer order, what to record, the input signals); this file only executes it.
//
// At each communication point i (t = t0 + i h, from the integer i, never accumulated):
//   1. the input signals whose point is i are set;
//   2. every link moves its source's outputs to its destination's inputs, as the Schedule's
//      algorithm (algorithm.hpp, chosen by name) orders the reads and writes;
//   3. on a recording point, the recorded outputs are read into a row (after the exchange;
//      with record_before_exchange, for an algorithm that reads every link before writing
//      any, before it: the values transferred at t; with
//      record_before_inputs, before step 1: the outputs as the step to t left them, which is
//      what FMPy and fmusim record);
//   4. unless i is the run's last point, every component steps [t, t + h] in execution order,
//      with the same h every step.
// A component may end the simulation in its step (FMI 3's terminateSimulation, FMI 2's
// fmi2Discard with fmi2Terminated): if it reached t + h the others finish the step and point
// i + 1, recorded as it is (no exchange, no input), is the run's last; if it stopped short,
// point i was. The Outcome says so (ended); ending() names the component and its time.
// A call that fails ends the run at that point; the Failure says which component, which call
// and its status, so that the caller can name it with the component's own message.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <iterator>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "algorithm.hpp"
#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"
#include "values.hpp"

namespace wriggle {
namespace cosim {

// One component, FMI 2.0 or 3.0: its instance, the three functions of the Float64 path, the
// typed getters and setters of every other kind (values.hpp) and FMI 2's status queries (a
// step that returns Discard may be the FMU ending the simulation). Both versions number the
// statuses alike (OK 0, Warning 1, Discard 2, Error 3, Fatal 4).
struct Component {
  int version = 2;
  void* instance = nullptr;
  fmi2DoStepTYPE* do_step2 = nullptr;
  fmi2GetRealTYPE* get_real2 = nullptr;
  fmi2SetRealTYPE* set_real2 = nullptr;
  fmi2GetBooleanStatusTYPE* get_boolean_status2 = nullptr;
  fmi2GetRealStatusTYPE* get_real_status2 = nullptr;
  fmi3DoStepTYPE* do_step3 = nullptr;
  fmi3GetFloat64TYPE* get_real3 = nullptr;
  fmi3SetFloat64TYPE* set_real3 = nullptr;
  Accessors typed;
  // a Model Exchange FMU: its driver (model_exchange.hpp) and the driver's step, in place of DoStep
  void* me = nullptr;
  int (*me_step)(void*, double, double, bool*, double*) = nullptr;

  // One step; `ended` says whether the FMU ended the simulation in it (FMI 3's
  // terminateSimulation; FMI 2's Discard with fmi2Terminated), `last` where it got to.
  int do_step(double t, double h, bool& ended, double& last) const {
    ended = false;
    last = t + h;
    if (me_step) return me_step(me, t, h, &ended, &last);
    if (version == 2) {
      const int status = do_step2(instance, t, h, fmi2True);
      if (status != fmi2Discard || !get_boolean_status2) return status;
      fmi2Boolean terminated = fmi2False;
      if (get_boolean_status2(instance, fmi2Terminated, &terminated) > fmi2Warning || !terminated) return status;
      ended = true;
      fmi2Real reached = t;
      if (get_real_status2 && get_real_status2(instance, fmi2LastSuccessfulTime, &reached) <= fmi2Warning)
        last = reached;
      else
        last = t;
      return fmi2OK;
    }
    fmi3Boolean event = false, terminate = false, early = false;
    fmi3Float64 reached = t + h;
    const int status = do_step3(instance, t, h, true, &event, &terminate, &early, &reached);
    if (status <= fmi3Warning && terminate) {
      ended = true;
      last = reached;
    }
    return status;
  }
  // n values of the nvr references (FMI 3 arrays: n > nvr; FMI 2: n == nvr)
  int get_real(const std::uint32_t* vr, std::size_t nvr, std::size_t n, double* out) const {
    return version == 2 ? static_cast<int>(get_real2(instance, vr, nvr, out))
                        : static_cast<int>(get_real3(instance, vr, nvr, out, n));
  }
  int set_real(const std::uint32_t* vr, std::size_t nvr, std::size_t n, const double* in) const {
    return version == 2 ? static_cast<int>(set_real2(instance, vr, nvr, in))
                        : static_cast<int>(set_real3(instance, vr, nvr, in, n));
  }
};

// Values of one kind, `n` of them (n >= the references: FMI 3 arrays), in one typed call.
struct Values {
  Kind kind = Kind::float64;
  std::size_t n = 0;  // 0: one per value reference
  std::vector<double> buf;          // float64
  std::vector<Slot> slots;          // the other numeric kinds
  std::vector<std::string> text;    // string, binary
  void size(std::size_t nvr) {
    if (n == 0) n = nvr;
    if (kind == Kind::float64) buf.assign(n, 0.0);
    else if (is_text(kind)) text.assign(n, {});
    else slots.assign(n, Slot{0.0});
  }
  int get(const Component& c, const std::vector<std::uint32_t>& vr) {
    if (kind == Kind::float64) return c.get_real(vr.data(), vr.size(), n, buf.data());
    if (is_text(kind)) return get_text(c.version, c.typed, c.instance, kind, vr.data(), vr.size(), n, text.data());
    return get_numeric(c.version, c.typed, c.instance, kind, vr.data(), vr.size(), n, slots.data());
  }
  int set(const Component& c, const std::vector<std::uint32_t>& vr) const {
    if (kind == Kind::float64) return c.set_real(vr.data(), vr.size(), n, buf.data());
    if (is_text(kind)) return set_text(c.version, c.typed, c.instance, kind, vr.data(), vr.size(), n, text.data());
    return set_numeric(c.version, c.typed, c.instance, kind, vr.data(), vr.size(), n, slots.data());
  }
};

// A signal added to one float64 value of a link (an excitation of a connected input): at point
// i the destination gets its source's output plus values[i - first] (plus nothing outside the
// table, and nothing in the consistent-initialization sweep).
struct Addition {
  std::size_t element = 0;
  long first = 0;
  std::vector<double> values;
};

// A source's outputs of one kind to a destination's inputs, moved in one get and one set.
struct Link {
  int src = 0, dst = 0;
  std::vector<std::uint32_t> src_vr, dst_vr;
  Values values;
  std::vector<Addition> added;
};

// Outputs of one component and kind into columns of the recorded row (column 0 is the time),
// a column per value. A numeric value fills its 8-byte cell (values.hpp's Slot); a text value
// is kept by the Schedule (take_texts()) and its cell holds its number as an int64.
struct Record {
  int comp = 0;
  std::vector<std::uint32_t> vr;
  std::vector<long> column;
  Values values;
};

// A value of an input signal, set at communication point `point` (zero-order hold: it stays
// until the signal's next value). `signal` numbers the signal for the caller's messages.
struct Input {
  long point = 0;
  int comp = 0;
  std::uint32_t vr = 0;
  double value = 0.0;  // float64: the value at `point`
  int signal = 0;
  Kind kind = Kind::float64;
  Slot slot{0.0};      // the other numeric kinds
  std::string text;    // string, binary
  // A float ramp: from `point` to `until`, the points between the rows (ta, va) and (tb, vb)
  // (ta <= t < tb), the value at t is their linear interpolation, in input_file.interpolate's
  // order of operations, so the values are the same bits. A later input of the variable ends it.
  bool ramp = false;
  double ta = 0, va = 0, tb = 0, vb = 0;
  long until = 0;
  double at(double t) const {
    const double w = (t - ta) / (tb - ta);
    const double part = w * (vb - va);  // (two statements: never fused into one multiply-add)
    return va + part;
  }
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
  bool ended = false;  // a component ended the simulation: next - 1 was the run's last point
};

// The component that ended the simulation and the time it reached.
struct Ending {
  int component = -1;
  double time = 0.0;
};

// Where recorded rows go: `capacity` rows of `width` doubles, row-major.
struct Rows {
  double* data = nullptr;
  long capacity = 0;
  long width = 0;
};

class Schedule {
 public:
  // algorithm: a name of algorithm.hpp's table (std::invalid_argument naming them otherwise).
  Schedule(std::vector<Component> components, std::vector<Link> links, std::vector<Record> records,
           std::vector<Input> inputs, const std::string& algorithm, bool record_before_exchange,
           bool record_before_inputs = false)
      : comps_(std::move(components)), links_(std::move(links)), records_(std::move(records)),
        inputs_(std::move(inputs)), algorithm_(&algorithm_named(algorithm)),
        record_before_(algorithm_->reads_before_writing() && record_before_exchange),
        record_first_(record_before_inputs) {
    auto check_index = [&](int k) {
      if (k < 0 || k >= static_cast<int>(comps_.size())) throw std::invalid_argument("component index out of range");
    };
    for (auto& L : links_) {
      if (L.src_vr.size() != L.dst_vr.size()) throw std::invalid_argument("link value references differ in length");
      check_index(L.src);
      check_index(L.dst);
      if (L.values.n && L.values.n < L.src_vr.size()) throw std::invalid_argument("a link moves fewer values than references");
      L.values.size(L.src_vr.size());
    }
    for (auto& r : records_) {
      if (r.column.size() < r.vr.size() || (r.column.size() != r.vr.size() && comps_.at(r.comp).version == 2))
        throw std::invalid_argument("record value references and columns differ in length");
      check_index(r.comp);
      for (long j : r.column) {
        if (j < 1) throw std::invalid_argument("record column " + std::to_string(j) + " out of range (column 0 is the time)");
        last_column_ = std::max(last_column_, j);
      }
      r.values.n = r.column.size();
      r.values.size(r.vr.size());
    }
    for (std::size_t k = 0; k < inputs_.size(); ++k) {
      check_index(inputs_[k].comp);
      if (k && inputs_[k].point < inputs_[k - 1].point) throw std::invalid_argument("input values out of point order");
    }
  }

  long last_column() const { return last_column_; }

  // Forgets that a component ended the simulation (after the components were reset).
  void restart() {
    ending_ = {};
    ending_pending_ = false;
  }

  // The component that ended the simulation (component -1: none) and the time it reached.
  const Ending& ending() const { return ending_; }

  // The text values recorded since the last call, numbered from the returned first number.
  std::vector<std::string> take_texts(std::int64_t& first) {
    first = texts_base_;
    texts_base_ += static_cast<std::int64_t>(texts_.size());
    std::vector<std::string> out;
    out.swap(texts_);
    return out;
  }

  // Adds a signal to link k's float64 value `element` (Addition); std::invalid_argument if
  // there is no such value.
  void add_to_link(std::size_t k, std::size_t element, long first, std::vector<double> values) {
    if (k >= links_.size()) throw std::invalid_argument("no link " + std::to_string(k));
    Link& L = links_[k];
    if (L.values.kind != Kind::float64 || element >= L.values.buf.size())
      throw std::invalid_argument("link " + std::to_string(k) + " has no float64 value " + std::to_string(element));
    L.added.push_back({element, first, std::move(values)});
  }

  // One Gauss-Seidel sweep of every link, in transfer order (the consistent initial values
  // after initialization, whatever the algorithm).
  Failure sweep() {
    Failure f;
    point_ = -1;  // (no additions in the initialization sweep)
    for (auto& L : links_)
      if (!get(L, f) || !set(L, f)) return f;
    return f;
  }

  // Processes points i = i_begin .. at most n (t = t0 + i h); point n is the run's last:
  // exchanged and recorded, not stepped. Records every `every`-th point (grid-absolute) and the
  // run's last point (n, or the one at which a component ended the simulation) into `rows`
  // until it is full; `every` = 0 records nothing. Ends before i_begin + max_steps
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
    if (ending_.component >= 0 && !ending_pending_) return end(out, i_begin - 1);
    long i = i_begin;
    const long i_stop = max_steps > 0 ? i_begin + max_steps : n + 1;
    // the next input value at or after i_begin (earlier ones were played by earlier calls)
    auto next_input = std::lower_bound(inputs_.begin(), inputs_.end(), i_begin,
                                       [](const Input& a, long p) { return a.point < p; });
    if (i_begin != ramps_from_) find_ramps(next_input, i_begin);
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
      const bool rec = every > 0 && (i % every == 0 || i == n);  // (the run's last point is always a row)
      if (rec && out.rows == rows.capacity) break;  // the caller takes the rows and calls again from i
      if (ending_pending_) {  // the last step ended the simulation: point i, the run's last, is recorded as it is
        if (every > 0) {
          if (out.rows == rows.capacity) break;
          if (!record(rows.data + out.rows * rows.width, t, out.failure)) return at(out, i, t);
          ++out.rows;
        }
        ending_pending_ = false;
        return end(out, i);
      }
      Failure& f = out.failure;
      if (rec && record_first_) {  // the outputs as the step to t left them, before any value of t reaches an input
        if (!record(rows.data + out.rows * rows.width, t, f)) return at(out, i, t);
        ++out.rows;
      }
      for (auto& r : ramps_) {  // the ramps begun before this point: each value where it changes
        const double x = r.u->at(t);
        if (x == r.last) continue;
        const Component& c = comps_[r.u->comp];
        r.last = x;
        const Slot slot{x};
        const int status = r.u->kind == Kind::float64
                               ? c.set_real(&r.u->vr, 1, 1, &x)
                               : set_numeric(c.version, c.typed, c.instance, r.u->kind, &r.u->vr, 1, 1, &slot);
        if (status > fmi2Warning) return fail(out, i, r.u->comp, Call::input, status, t, r.u->signal);
      }
      for (; next_input != inputs_.end() && next_input->point == i; ++next_input) {
        const Input& u = *next_input;
        const Component& c = comps_[u.comp];
        end_ramp(u);
        const int status = u.kind == Kind::float64 ? c.set_real(&u.vr, 1, 1, &u.value)
                           : is_text(u.kind)      ? set_text(c.version, c.typed, c.instance, u.kind, &u.vr, 1, 1, &u.text)
                                                  : set_numeric(c.version, c.typed, c.instance, u.kind, &u.vr, 1, 1, &u.slot);
        if (status > fmi2Warning) return fail(out, i, u.comp, Call::input, status, t, u.signal);
        if (u.ramp && u.until > i) ramps_.push_back({&u, u.kind == Kind::float64 ? u.value : u.slot.f});
      }
      if (!ramps_.empty()) drop_ramps(i);
      ramps_from_ = i + 1;
      if (!record_before_ && !transfer(f, i)) return at(out, i, t);
      if (rec && !record_first_) {
        if (!record(rows.data + out.rows * rows.width, t, f)) return at(out, i, t);
        ++out.rows;
      }
      if (record_before_ && !transfer(f, i)) return at(out, i, t);
      if (i == n) { ++i; break; }
      for (std::size_t c = 0; c < comps_.size(); ++c) {
        bool ended = false;
        double reached = t + h;
        const int status = comps_[c].do_step(t, h, ended, reached);
        if (status > fmi2Warning) return fail(out, i, static_cast<int>(c), Call::do_step, status, t);
        if (ended && ending_.component < 0) {
          ending_ = {static_cast<int>(c), reached};
          // short of t + h, the FMU is not at the next point: point i was the run's last
          if (!(std::abs(reached - (t + h)) <= 1e-6 * h)) return end(out, i);
          ending_pending_ = true;  // the others finish the step; point i + 1 is the last
        }
      }
    }
    out.next = i;
    return out;
  }

 private:
  // A new input of a variable ends its ramp under way.
  void end_ramp(const Input& u) {
    ramps_.erase(std::remove_if(ramps_.begin(), ramps_.end(),
                                [&](const Ramp& r) { return r.u->comp == u.comp && r.u->vr == u.vr; }),
                 ramps_.end());
  }
  // After point i: the ramps that end there are done.
  void drop_ramps(long i) {
    ramps_.erase(std::remove_if(ramps_.begin(), ramps_.end(), [&](const Ramp& r) { return r.u->until <= i; }),
                 ramps_.end());
  }
  // The ramps under way at a point the last call did not end before (a new run, a restored
  // state): the latest input of each variable before it, if that is a ramp reaching it.
  void find_ramps(std::vector<Input>::const_iterator next, long i_begin) {
    ramps_.clear();
    std::vector<std::pair<int, std::uint32_t>> seen;
    for (auto it = std::make_reverse_iterator(next); it != inputs_.crend(); ++it) {
      const std::pair<int, std::uint32_t> var{it->comp, it->vr};
      if (std::find(seen.begin(), seen.end(), var) != seen.end()) continue;
      seen.push_back(var);
      if (it->ramp && it->until >= i_begin) ramps_.push_back({&*it, std::nan("")});
    }
    ramps_from_ = i_begin;
  }

  static Outcome& fail(Outcome& out, long i, int comp, Call call, int status, double t, int signal = -1) {
    out.next = i;
    out.failure = {comp, call, status, t, signal};
    return out;
  }
  static Outcome& end(Outcome& out, long last) {
    out.next = last + 1;
    out.ended = true;
    return out;
  }
  static Outcome& at(Outcome& out, long i, double t) {
    out.next = i;
    out.failure.time = t;
    return out;
  }

  // The links as the algorithm moves them, keeping the failure of a call.
  struct Mover final : LinkMover {
    Schedule& s;
    Failure& f;
    Mover(Schedule& schedule, Failure& failure) : s(schedule), f(failure) {}
    bool get(std::size_t k) override { return s.get(s.links_[k], f); }
    bool set(std::size_t k) override { return s.set(s.links_[k], f); }
  };
  bool transfer(Failure& f, long i) {
    point_ = i;
    Mover m(*this, f);
    return algorithm_->transfer(links_.size(), m);
  }
  bool record(double* row, double t, Failure& f) {
    row[0] = t;
    for (auto& r : records_) {
      Values& v = r.values;
      const int status = v.get(comps_[r.comp], r.vr);
      if (status > fmi2Warning) { f.component = r.comp; f.call = Call::get; f.status = status; return false; }
      if (v.kind == Kind::float64) {
        for (std::size_t j = 0; j < v.n; ++j) row[r.column[j]] = v.buf[j];
      } else if (is_text(v.kind)) {
        for (std::size_t j = 0; j < v.n; ++j) {
          const std::int64_t number = texts_base_ + static_cast<std::int64_t>(texts_.size());
          texts_.push_back(v.text[j]);
          std::memcpy(&row[r.column[j]], &number, sizeof number);
        }
      } else {
        for (std::size_t j = 0; j < v.n; ++j) std::memcpy(&row[r.column[j]], &v.slots[j], sizeof(Slot));
      }
    }
    return true;
  }
  bool get(Link& L, Failure& f) {
    const int status = L.values.get(comps_[L.src], L.src_vr);
    if (status > fmi2Warning) { f.component = L.src; f.call = Call::get; f.status = status; return false; }
    return true;
  }
  bool set(Link& L, Failure& f) {
    for (const Addition& a : L.added) {
      const long k = point_ - a.first;
      if (k >= 0 && k < static_cast<long>(a.values.size())) L.values.buf[a.element] += a.values[k];
    }
    const int status = L.values.set(comps_[L.dst], L.dst_vr);
    if (status > fmi2Warning) { f.component = L.dst; f.call = Call::set; f.status = status; return false; }
    return true;
  }

  std::vector<Component> comps_;
  std::vector<Link> links_;
  long point_ = -1;  // the point being transferred (for the links' additions)
  std::vector<Record> records_;
  std::vector<Input> inputs_;
  struct Ramp {
    const Input* u;
    double last;  // the value set last
  };
  std::vector<Ramp> ramps_;  // the ramps under way after point ramps_from_ - 1
  long ramps_from_ = -1;
  long last_column_ = 0;
  const Algorithm* algorithm_;
  bool record_before_, record_first_;
  Ending ending_;
  bool ending_pending_ = false;
  std::vector<std::string> texts_;
  std::int64_t texts_base_ = 0;
};

}  // namespace cosim
}  // namespace wriggle
