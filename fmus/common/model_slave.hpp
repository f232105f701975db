// ModelSlave<M>: a model's Runner as the FMI layer's slave (fmi_instance.hpp), so that one model
// class and its variable table give the FMI 2.0 and the FMI 3.0 FMU. The GUID (FMI 3.0: the
// instantiation token) is derived from the table (model_guid), so a model description and a
// binary from different tables cannot be paired.
#pragma once

#include <cstdint>
#include <string>

#include "fmi_instance.hpp"
#include "runner.hpp"

namespace wriggle {

template <class M>
struct ModelSlave {
  using Snapshot = typename Runner<M>::Snapshot;
  static constexpr bool kCanSaveState = true;

  Runner<M> runner;

  static std::string identifier() { return M::info.identifier; }
  static std::uint64_t fingerprint() {
    static const std::uint64_t f = model_fingerprint<M>();  // (every call checks its handle's tag)
    return f;
  }

  std::string open(const char* token, const char*, const char* token_word) const {
    const std::string expected = model_guid<M>();
    if (!token || expected != token)
      return std::string(token_word) + " " + (token ? token : "(null)") + " does not match this binary's " + expected +
             "; modelDescription.xml and binary are from different builds";
    return {};
  }
  std::string describe(const char* token_word) const {
    return std::string(M::info.identifier) + " " + M::info.version + ", " + token_word + " " + model_guid<M>();
  }
  void set_log(fmi::LogTarget) {}

  std::string set_start_time(double t0) { return runner.set_start_time(t0); }
  std::string set_stop_time(double t) { return runner.set_stop_time(t); }
  std::string enter_initialization() { return {}; }
  std::string initialize() { return runner.initialize(); }
  std::string terminate() { return {}; }
  std::string reset() {
    runner.reset();
    return {};
  }
  std::string do_step(double t, double h) { return runner.do_step(t, h); }
  double time() const { return runner.time(); }

  bool variable(std::uint32_t vr, fmi::VariableInfo& info) const {
    const auto* v = runner.lookup(vr);
    if (!v) return false;
    info.name = v->name;
    info.type = v->type;
    return true;
  }
  std::string get_real(std::uint32_t vr, double& out) { return runner.get_real(vr, out); }
  std::string set_real(std::uint32_t vr, double value) { return runner.set_real(vr, value); }
  bool quick_get_real(std::uint32_t vr, double& out) { return runner.quick_get_real(vr, out); }
  bool quick_set_real(std::uint32_t vr, double value) { return runner.quick_set_real(vr, value); }
  std::string get_int(std::uint32_t vr, int& out) { return runner.get_int(vr, out); }
  std::string set_int(std::uint32_t vr, int value) { return runner.set_int(vr, value); }

  Snapshot snapshot() const { return runner.snapshot(); }
  void restore(const Snapshot& s) { runner.restore(s); }
  static std::size_t serialized_size() { return Runner<M>::serialized_size(); }
  static void serialize(const Snapshot& s, unsigned char* out) {
    Runner<M> r;
    r.restore(s);
    r.serialize(out);
  }
  static std::string deserialize(const unsigned char* data, std::size_t n, Snapshot& out) {
    return Runner<M>::deserialize(data, n, out);
  }
  static bool initialized(const Snapshot& s) { return s.phase == Phase::running; }
};

}  // namespace wriggle
