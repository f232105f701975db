// Runner<M>: everything an FMU does except speaking FMI. It owns one model instance, applies
// the table's start values, checks every value set against the table (causality, type, range,
// finiteness), advances time with a fixed internal step, and snapshots and serializes the
// complete state. The FMI 2.0 glue (fmi2_glue.hpp) and the pybind11 binding
// (pybind_model.hpp) both wrap this class, so the two cannot step differently.
//
// A model M is a trivially copyable struct with
//   static const ModelInfo info;
//   static const VariableTable<M>& variables();
//   std::string initialize();             // check parameters, set the state from them,
//                                         // compute the outputs; "" or an error message
//   std::string step(double t, double h); // advance the state by one internal step h from t
//                                         // and update the outputs; "" or an error message
//   double max_internal_step() const;     // the internal step limit (s)
//   void update_outputs();                // outputs from the current state and inputs
//   void begin_step(double t, double h);  // a communication step [t, t + h] starts; the
//                                         // inputs set for it are the model's inputs now
// and optionally
//   void set_start_time(double t0);       // called before initialize() with the start time
//   std::string on_restore();             // a deserialized state, before it is accepted:
//                                         // re-derive what follows from the (checked)
//                                         // parameters, check the internal state (finite,
//                                         // valid words); "" or why it is refused
// Errors are returned as text, never thrown, so the model stays free of FMI and exceptions.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "integrators.hpp"
#include "variables.hpp"

namespace wriggle {

// Internal steps one communication step may take: bounds how long a single fmi2DoStep can
// run (about a second for the slowest model), so that an importer's stop request is honoured.
inline constexpr long kMaxInternalSteps = 1000000L;

enum class Phase : int { configuring = 0, running = 1 };

namespace detail {
template <class M, class = void>
struct has_on_restore : std::false_type {};
template <class M>
struct has_on_restore<M, std::void_t<decltype(std::declval<M&>().on_restore())>> : std::true_type {};

template <class M, class = void>
struct has_set_start_time : std::false_type {};
template <class M>
struct has_set_start_time<M, std::void_t<decltype(std::declval<M&>().set_start_time(0.0))>> : std::true_type {};

inline void fnv1a(std::uint64_t& h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) { h ^= p[i]; h *= 1099511628211ULL; }
}
inline void fnv1a(std::uint64_t& h, const std::string& s) {
  fnv1a(h, s.data(), s.size());
  const char sep = '\x1f';
  fnv1a(h, &sep, 1);
}
// The shortest of 15 or 17 significant digits that reads back as v: -6.3, not -6.2999999999999998.
inline std::string format_value(double v) {
  for (int digits : {15, 17}) {
    std::ostringstream os;
    os.precision(digits);
    os << v;
    if (digits == 17 || std::strtod(os.str().c_str(), nullptr) == v) return os.str();
  }
  return {};
}

// For an angle out of its range in rad: whether the number would fit as degrees.
inline std::string degrees_hint(double value, double lo, double hi, const std::string& unit) {
  const double rad = value * 3.14159265358979323846 / 180.0;
  if (unit.rfind("rad", 0) != 0 || !(rad >= lo && rad <= hi)) return {};
  return "; " + format_value(value) + " looks like degrees: the value is in " + unit;
}
}  // namespace detail

// A fingerprint of the model's identity and interface. The modelDescription.xml GUID and the
// state serialization header are made from it, so an XML, a binary and a saved state that
// do not belong together are told apart.
template <class M>
std::uint64_t model_fingerprint(std::uint64_t seed = 14695981039346656037ULL) {
  std::uint64_t h = seed;
  detail::fnv1a(h, M::info.identifier);
  detail::fnv1a(h, M::info.version);
  for (const auto& v : M::variables()) {
    detail::fnv1a(h, v.name);
    detail::fnv1a(h, std::string(to_string(v.type)) + to_string(v.causality) +
                         to_string(v.variability) + v.unit_name);
    detail::fnv1a(h, &v.start_value, sizeof v.start_value);
    detail::fnv1a(h, &v.min, sizeof v.min);
    detail::fnv1a(h, &v.max, sizeof v.max);
    for (const auto& d : v.depends_on) detail::fnv1a(h, d);
  }
  const std::uint64_t size = sizeof(M);
  detail::fnv1a(h, &size, sizeof size);
  return h;
}

template <class M>
std::string model_guid() {
  const std::uint64_t a = model_fingerprint<M>();
  const std::uint64_t b = model_fingerprint<M>(a ^ 0x9e3779b97f4a7c15ULL);
  char buf[40];
  std::snprintf(buf, sizeof buf, "{%08x-%04x-%04x-%04x-%012llx}",
                static_cast<unsigned>(a >> 32), static_cast<unsigned>((a >> 16) & 0xffff),
                static_cast<unsigned>(a & 0xffff), static_cast<unsigned>(b >> 48),
                static_cast<unsigned long long>(b & 0xffffffffffffULL));
  return buf;
}

template <class M>
class Runner {
  static_assert(std::is_trivially_copyable<M>::value,
                "a model must be trivially copyable so that its state can be saved exactly");

 public:
  Runner() { reset(); }

  static const VariableTable<M>& table() { return M::variables(); }
  const M& model() const { return s_.model; }
  double time() const { return s_.time; }
  Phase phase() const { return s_.phase; }

  // Back to the state right after instantiation: every variable at its start value.
  void reset() {
    s_ = Snapshot{};
    for (const auto& v : table()) {
      if (v.real_member) s_.model.*v.real_member = v.start_value;
      if (v.int_member) s_.model.*v.int_member = static_cast<int>(v.start_value);
    }
    s_.phase = Phase::configuring;
    s_.dirty = 1;
  }

  std::string set_real(std::uint32_t vr, double value) {
    return quick_set_real(vr, value) ? std::string() : set_real_checked(vr, value);
  }

  // The calls of every step: a value every check accepts, set (true) without touching the
  // table; false: nothing was done, and set_real / get_real say why.
  bool quick_set_real(std::uint32_t vr, double value) {
    const Index& x = index();
    if (vr >= x.rows.size()) return false;
    const auto& r = x.rows[vr];
    if (!(r.real && (r.flags & (s_.phase == Phase::running ? kSetWhileRunning : kSetWhileConfiguring)) &&
          std::isfinite(value) && value >= r.lo && value <= r.hi))
      return false;
    s_.model.*r.real = value;
    s_.dirty = 1;
    if (r.flags & kInput) s_.inputs_changed = 1;
    return true;
  }

  bool quick_get_real(std::uint32_t vr, double& out) {
    const Index& x = index();
    if (!(vr < x.rows.size() && x.rows[vr].real && s_.phase == Phase::running)) return false;
    follow_inputs();
    out = s_.model.*x.rows[vr].real;
    return true;
  }

  // set_real of a value the quick checks did not accept: the table's checks, which say why.
  [[gnu::noinline]] std::string set_real_checked(std::uint32_t vr, double value) {
    const Variable<M>* v = nullptr;
    if (auto e = check_settable(vr, v); !e.empty()) return e;
    if (v->type != Type::real) return v->name + " is of type " + to_string(v->type) + ", not Real";
    if (!std::isfinite(value))
      return "value for " + v->name + " is " + detail::format_value(value) + "; it must be finite";
    if (value < v->min || value > v->max)
      return v->name + " = " + detail::format_value(value) + " is outside its valid range [" +
             detail::format_value(v->min) + ", " + detail::format_value(v->max) + "]" +
             (v->unit_name.empty() ? "" : " " + v->unit_name) +
             detail::degrees_hint(value, v->min, v->max, v->unit_name);
    s_.model.*v->real_member = value;
    s_.dirty = 1;
    if (v->causality == Causality::input) s_.inputs_changed = 1;
    return {};
  }

  // Integer, Boolean (0/1) and Enumeration variables.
  std::string set_int(std::uint32_t vr, int value) {
    const Variable<M>* v = nullptr;
    if (auto e = check_settable(vr, v); !e.empty()) return e;
    if (v->type == Type::real) return v->name + " is of type Real, not " + to_string(Type::integer);
    if (v->type == Type::boolean) value = value ? 1 : 0;
    if (value < v->min || value > v->max) {
      std::string msg = v->name + " = " + std::to_string(value) + " is outside its valid range [" +
                        detail::format_value(v->min) + ", " + detail::format_value(v->max) + "]";
      if (!v->items.empty()) {
        msg += "; valid values:";
        for (std::size_t i = 0; i < v->items.size(); ++i)
          msg += " " + std::to_string(i + 1) + "=" + v->items[i].first;
      }
      return msg;
    }
    s_.model.*v->int_member = value;
    s_.dirty = 1;
    if (v->causality == Causality::input) s_.inputs_changed = 1;
    return {};
  }

  std::string get_real(std::uint32_t vr, double& out) {
    return quick_get_real(vr, out) ? std::string() : get_real_checked(vr, out);
  }

  [[gnu::noinline]] std::string get_real_checked(std::uint32_t vr, double& out) {
    const Variable<M>* v = lookup(vr);
    if (!v) return unknown_vr(vr);
    if (v->type != Type::real) return v->name + " is of type " + to_string(v->type) + ", not Real";
    if (auto e = refresh(); !e.empty()) return e;
    out = s_.model.*v->real_member;
    return {};
  }

  std::string get_int(std::uint32_t vr, int& out) {
    const Variable<M>* v = lookup(vr);
    if (!v) return unknown_vr(vr);
    if (v->type == Type::real) return v->name + " is of type Real, not Integer/Boolean/Enumeration";
    if (auto e = refresh(); !e.empty()) return e;
    out = s_.model.*v->int_member;
    return {};
  }

  // While configuring, outputs follow the parameters: re-initialize when anything changed.
  // While running, outputs with direct feedthrough follow the inputs set since the last step.
  void follow_inputs() {
    if (s_.inputs_changed && has_feedthrough()) {
      s_.model.update_outputs();
      s_.inputs_changed = 0;
    }
  }

  std::string refresh() {
    if (s_.phase == Phase::running) {
      follow_inputs();
      return {};
    }
    if (!s_.dirty) return {};
    const M saved = s_.model;
    if constexpr (detail::has_set_start_time<M>::value) s_.model.set_start_time(s_.time);
    if (auto e = s_.model.initialize(); !e.empty()) { s_.model = saved; return e; }
    // the outputs a getter reads in Initialization Mode are checked as a step's are (a start
    // time so large that w t overflows made them NaN there, read with OK: found by the FMI 3 fuzzer)
    if (const auto* v = nonfinite_output()) {
      std::string e = diverged(*v, "on initializing at t = " + detail::format_value(s_.time) + " s");
      s_.model = saved;
      return e;
    }
    s_.dirty = 0;
    return {};
  }

  std::string set_start_time(double t0) {
    if (!std::isfinite(t0)) return "start time must be finite, got " + detail::format_value(t0);
    s_.time = t0;
    return {};
  }

  std::string set_stop_time(double t_stop) {
    if (!std::isfinite(t_stop) || t_stop < s_.time)
      return "stop time " + detail::format_value(t_stop) + " must be finite and not before the start time " +
             detail::format_value(s_.time);
    s_.stop_time = t_stop;
    s_.stop_defined = 1;
    return {};
  }

  // Leave configuration: the parameters are checked and the state set from them.
  std::string initialize() {
    s_.dirty = 1;
    if (auto e = refresh(); !e.empty()) return e;  // refresh() refuses non-finite outputs
    s_.phase = Phase::running;
    return {};
  }

  // One communication step [t, t + h]: inputs are held constant over it, and the model is
  // advanced in n equal internal steps, n the least with h / n <= max_internal_step() to within
  // a relative 1e-9. The tolerance makes n insensitive to how an importer rounds h: a step of
  // (k+1) h - k h exceeds h by a few ulp and must not be split in two.
  std::string do_step(double t, double h) {
    if (s_.phase != Phase::running) return "the model is not initialized";
    if (!std::isfinite(h) || h <= 0.0)
      return "communication step size must be positive and finite, got " + detail::format_value(h);
    if (!std::isfinite(t) || std::fabs(t - s_.time) > kStepTolerance * std::fmax(1.0, std::fabs(s_.time)))
      return "communication point " + detail::format_value(t) + " does not match the model time " +
             detail::format_value(s_.time);
    if (s_.stop_defined && t + h > s_.stop_time + kStepTolerance * std::fmax(1.0, std::fabs(s_.stop_time)))
      return "step to " + detail::format_value(t + h) + " would pass the stop time " +
             detail::format_value(s_.stop_time);
    const double hmax = s_.model.max_internal_step();
    const double ratio = h / hmax;
    long n = static_cast<long>(std::ceil(ratio * (1.0 - kStepTolerance)));
    if (n < 1) n = 1;
    if (n > kMaxInternalSteps)
      return "communication step " + detail::format_value(h) + " s would need " + std::to_string(n) +
             " internal steps of at most " + detail::format_value(hmax) + " s; the limit is " +
             std::to_string(kMaxInternalSteps) + " per step (so that a step ends within seconds): use a "
             "smaller communication step";
    // An internal step within rounding of the limit is the limit, exactly: a model then takes
    // bit-identical steps whether the importer passes h, (k+1) h - k h or an accumulated
    // difference, and a replay of an open-loop unstable component (the body without its
    // controller) does not amplify ulps of h into visible differences.
    double sub = h / static_cast<double>(n);
    if (std::fabs(sub - hmax) <= kStepTolerance * hmax) sub = hmax;
    s_.model.begin_step(t, h);
    for (long i = 0; i < n; ++i) {
      if (auto e = s_.model.step(t + static_cast<double>(i) * sub, sub); !e.empty())
        return e + " (at t = " + detail::format_value(t + static_cast<double>(i) * sub) + " s)";
    }
    s_.time = t + h;
    s_.inputs_changed = 0;
    if (const auto* v = nonfinite_output()) return diverged(*v, "at t = " + detail::format_value(s_.time) + " s");
    return {};
  }

  // ---- state: a snapshot is the whole runner, so a restored state continues bit for bit.
  struct Snapshot {
    M model{};
    double time = 0.0;
    double stop_time = 0.0;
    Phase phase = Phase::configuring;
    int stop_defined = 0;
    int dirty = 1;
    int inputs_changed = 0;
  };
  const Snapshot& snapshot() const { return s_; }
  void restore(const Snapshot& s) { s_ = s; }

  // A serialized state: this header, then the Snapshot's bytes. The checksum (FNV-1a, 64 bit,
  // over the Snapshot's bytes) tells a damaged or edited blob; a blob whose checksum was
  // recomputed is still checked value by value (validate) before it is accepted.
  static constexpr std::uint32_t kMagic = 0x4c475257;  // "WRGL"
  static constexpr std::uint32_t kFormat = 2;
  struct Header {
    std::uint32_t magic;
    std::uint32_t format;
    std::uint64_t fingerprint;
    std::uint64_t size;
    std::uint64_t checksum;
  };
  static std::size_t serialized_size() { return sizeof(Header) + sizeof(Snapshot); }

  static std::uint64_t checksum(const unsigned char* body, std::size_t n) {
    std::uint64_t h = 14695981039346656037ULL;
    detail::fnv1a(h, body, n);
    return h;
  }

  void serialize(unsigned char* out) const {
    std::memcpy(out + sizeof(Header), &s_, sizeof s_);
    const Header h{kMagic, kFormat, model_fingerprint<M>(), sizeof(Snapshot),
                   checksum(out + sizeof(Header), sizeof(Snapshot))};
    std::memcpy(out, &h, sizeof h);
  }

  // Parses a serialized state without changing this runner; "" or the reason it was refused.
  static std::string deserialize(const unsigned char* data, std::size_t n, Snapshot& out) {
    if (!data || n != serialized_size())
      return "serialized state has " + std::to_string(n) + " bytes; a " + M::info.identifier +
             " state has " + std::to_string(serialized_size());
    Header h;
    std::memcpy(&h, data, sizeof h);
    if (h.magic != kMagic || h.format != kFormat)
      return "serialized state is not a wriggle state of format " + std::to_string(kFormat);
    if (h.fingerprint != model_fingerprint<M>() || h.size != sizeof(Snapshot))
      return std::string("serialized state belongs to another model or version than ") +
             M::info.identifier + " " + M::info.version;
    if (h.checksum != checksum(data + sizeof h, sizeof(Snapshot)))
      return "serialized state is damaged: its checksum does not match its contents";
    Snapshot s;
    std::memcpy(&s, data + sizeof h, sizeof s);
    if (auto e = validate(s); !e.empty()) return "serialized state refused: " + e;
    out = s;
    return {};
  }

  // The values of a restored snapshot, as the setters and the step would have left them:
  // words valid, times finite, every Real of the table finite, parameters and inputs within
  // their ranges, integers and enumerations within theirs; then the model's own check.
  static std::string validate(Snapshot& s) {
    auto flag = [](int v) { return v == 0 || v == 1; };
    const int phase = static_cast<int>(s.phase);
    if (phase != static_cast<int>(Phase::configuring) && phase != static_cast<int>(Phase::running))
      return "its phase word is " + std::to_string(phase);
    if (!flag(s.stop_defined) || !flag(s.dirty) || !flag(s.inputs_changed)) return "its flags are not 0 or 1";
    if (!std::isfinite(s.time) || !std::isfinite(s.stop_time)) return "its time is not finite";
    for (const auto& v : table()) {
      if (v.real_member) {
        const double x = s.model.*v.real_member;
        if (!std::isfinite(x)) return v.name + " is " + detail::format_value(x);
        const bool ranged = v.causality == Causality::parameter || v.causality == Causality::input;
        if (ranged && (x < v.min || x > v.max))
          return v.name + " = " + detail::format_value(x) + " is outside its range [" +
                 detail::format_value(v.min) + ", " + detail::format_value(v.max) + "]";
      } else if (v.int_member) {
        const int x = s.model.*v.int_member;
        if (x < v.min || x > v.max)
          return v.name + " = " + std::to_string(x) + " is outside its range [" + detail::format_value(v.min) +
                 ", " + detail::format_value(v.max) + "]";
      }
    }
    // the internal state only means something once initialized (initialize() sets it anew)
    if constexpr (detail::has_on_restore<M>::value) {
      if (s.phase == Phase::running)
        if (auto e = s.model.on_restore(); !e.empty()) return e;
    }
    return {};
  }

  // Whether any output depends directly on an input (then outputs are recomputed when an
  // input changes between steps); from the table, once.
  // The table as the calls of every step read it: per value reference the Real member (null for
  // other types), its range and who may set it; and the Real outputs. Made once, from the table.
  static constexpr unsigned char kSetWhileConfiguring = 1, kSetWhileRunning = 2, kInput = 4;
  struct Index {
    struct Row {
      double M::*real = nullptr;
      double lo = 0.0, hi = 0.0;
      unsigned char flags = 0;
    };
    std::vector<Row> rows;
    std::vector<double M::*> real_outputs;
  };
  static const Index& index() {
    static const Index x = [] {
      Index i;
      for (const auto& v : table()) {
        typename Index::Row r;
        if (v.type == Type::real) r.real = v.real_member;
        r.lo = v.min;
        r.hi = v.max;
        if (v.has_start()) r.flags |= kSetWhileConfiguring;
        if (v.causality == Causality::input ||
            (v.causality == Causality::parameter && v.variability == Variability::tunable))
          r.flags |= kSetWhileRunning;
        if (v.causality == Causality::input) r.flags |= kInput;
        i.rows.push_back(r);
        if (v.causality == Causality::output && v.type == Type::real) i.real_outputs.push_back(v.real_member);
      }
      return i;
    }();
    return x;
  }

  static bool has_feedthrough() {
    static const bool any = [] {
      for (const auto& v : table())
        if (!v.depends_on.empty()) return true;
      return false;
    }();
    return any;
  }

  const Variable<M>* lookup(std::uint32_t vr) const {
    return vr < table().size() ? &table()[vr] : nullptr;
  }

  static std::string unknown_vr(std::uint32_t vr) {
    return "unknown value reference " + std::to_string(vr) + " (" + M::info.identifier + " has 0.." +
           std::to_string(table().size() - 1) + ")";
  }

 private:
  std::string check_settable(std::uint32_t vr, const Variable<M>*& v) const {
    v = lookup(vr);
    if (!v) return unknown_vr(vr);
    const bool ok = s_.phase == Phase::configuring
                        ? v->has_start()
                        : (v->causality == Causality::input ||
                           (v->causality == Causality::parameter && v->variability == Variability::tunable));
    if (ok) return {};
    if (v->causality == Causality::output || v->causality == Causality::local)
      return v->name + " is an " + to_string(v->causality) + " and cannot be set";
    return v->name + " is a fixed parameter and can only be set before initialization";
  }

  // The first Real output that is not finite, or null. The error message is only built when
  // there is one: this runs after every communication step.
  const Variable<M>* nonfinite_output() const {
    bool finite = true;
    for (const auto m : index().real_outputs) finite &= std::isfinite(s_.model.*m);
    if (finite) return nullptr;
    for (const auto& v : table())
      if (v.causality == Causality::output && v.type == Type::real && !std::isfinite(s_.model.*v.real_member))
        return &v;
    return nullptr;
  }

  std::string diverged(const Variable<M>& v, const std::string& when) const {
    return "output " + v.name + " became " + detail::format_value(s_.model.*v.real_member) + " " + when +
           "; the state diverged";
  }

  Snapshot s_;
};

}  // namespace wriggle
