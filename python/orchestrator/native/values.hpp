// Values of every FMI type in the step loop (schedule.hpp): the kinds the loop moves, and the
// typed FMI 2.0 / 3.0 getters and setters of one component.
//
// A numeric value travels as an 8-byte Slot (a double for Float64 and Float32, an int64 for the
// signed integers, Boolean and FMI 2 Integer and Enumeration, a uint64 for the unsigned ones),
// so that a recorded row stays an array of 8-byte cells and every value is exact; String and
// Binary values travel as bytes (std::string). An array variable of FMI 3 is `n` values of its
// one value reference, in row-major order.
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <type_traits>
#include <string>
#include <vector>

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"

namespace wriggle {
namespace cosim {

enum class Kind : int {
  float64 = 0, float32, int8, uint8, int16, uint16, int32, uint32, int64, uint64, boolean, string, binary, count
};
constexpr int kKinds = static_cast<int>(Kind::count);

inline bool is_text(Kind k) { return k == Kind::string || k == Kind::binary; }

union Slot {
  double f;
  std::int64_t i;
  std::uint64_t u;
};

// The typed functions of one component, by kind (null where the FMI version has no such type:
// FMI 2.0 has Real = float64, Integer = int32, Boolean and String).
struct Accessors {
  void* get[kKinds] = {};
  void* set[kKinds] = {};
};

namespace detail {

template <class T>
void widen(T v, Slot& s) {
  if constexpr (std::is_floating_point_v<T>) s.f = static_cast<double>(v);
  else if constexpr (std::is_same_v<T, bool>) s.i = v ? 1 : 0;
  else if constexpr (std::is_signed_v<T>) s.i = static_cast<std::int64_t>(v);
  else s.u = static_cast<std::uint64_t>(v);
}

template <class T>
T narrow(const Slot& s) {
  if constexpr (std::is_floating_point_v<T>) return static_cast<T>(s.f);
  else if constexpr (std::is_same_v<T, bool>) return s.i != 0;
  else if constexpr (std::is_signed_v<T>) return static_cast<T>(s.i);
  else return static_cast<T>(s.u);
}

// n values of T for one call: on the stack for a few (no allocation per step), else on the heap
template <class T>
class Scratch {
 public:
  explicit Scratch(std::size_t n) : heap_(n > kFew ? new T[n]() : nullptr) {}
  T* get() { return heap_ ? heap_.get() : few_; }
  T& operator[](std::size_t j) { return get()[j]; }

 private:
  static constexpr std::size_t kFew = 32;
  T few_[kFew] = {};
  std::unique_ptr<T[]> heap_;
};

// FMI 3.0 getters and setters of numeric types: f(instance, vr, nvr, values, nValues)
template <class T>
int get3(void* fn, void* inst, const std::uint32_t* vr, std::size_t nvr, std::size_t n, Slot* out) {
  using F = fmi3Status(fmi3Instance, const fmi3ValueReference*, size_t, T*, size_t);
  Scratch<T> tmp(n);
  const int status = reinterpret_cast<F*>(fn)(inst, vr, nvr, tmp.get(), n);
  for (std::size_t j = 0; j < n; ++j) widen<T>(tmp[j], out[j]);
  return status;
}
template <class T>
int set3(void* fn, void* inst, const std::uint32_t* vr, std::size_t nvr, std::size_t n, const Slot* in) {
  using F = fmi3Status(fmi3Instance, const fmi3ValueReference*, size_t, const T*, size_t);
  Scratch<T> tmp(n);
  for (std::size_t j = 0; j < n; ++j) tmp[j] = narrow<T>(in[j]);
  return reinterpret_cast<F*>(fn)(inst, vr, nvr, tmp.get(), n);
}
// FMI 2.0: f(component, vr, nvr, values), one value per reference
template <class T>
int get2(void* fn, void* inst, const std::uint32_t* vr, std::size_t nvr, Slot* out) {
  using F = fmi2Status(fmi2Component, const fmi2ValueReference*, size_t, T*);
  Scratch<T> tmp(nvr);
  const int status = reinterpret_cast<F*>(fn)(inst, vr, nvr, tmp.get());
  for (std::size_t j = 0; j < nvr; ++j) widen<T>(tmp[j], out[j]);
  return status;
}
template <class T>
int set2(void* fn, void* inst, const std::uint32_t* vr, std::size_t nvr, const Slot* in) {
  using F = fmi2Status(fmi2Component, const fmi2ValueReference*, size_t, const T*);
  Scratch<T> tmp(nvr);
  for (std::size_t j = 0; j < nvr; ++j) tmp[j] = narrow<T>(in[j]);
  return reinterpret_cast<F*>(fn)(inst, vr, nvr, tmp.get());
}

template <class T>
struct Type {
  using type = T;
};

// f(Type<T>{}) with T the C type of a numeric `kind` in the FMI version; Error where it has none.
template <class F>
int by_type(int version, Kind kind, F&& f) {
  if (version == 2) {
    switch (kind) {
      case Kind::float64: return f(Type<fmi2Real>{});
      case Kind::int32: return f(Type<fmi2Integer>{});
      case Kind::boolean: return f(Type<fmi2Boolean>{});
      default: return fmi2Error;
    }
  }
  switch (kind) {
    case Kind::float64: return f(Type<fmi3Float64>{});
    case Kind::float32: return f(Type<fmi3Float32>{});
    case Kind::int8: return f(Type<fmi3Int8>{});
    case Kind::uint8: return f(Type<fmi3UInt8>{});
    case Kind::int16: return f(Type<fmi3Int16>{});
    case Kind::uint16: return f(Type<fmi3UInt16>{});
    case Kind::int32: return f(Type<fmi3Int32>{});
    case Kind::uint32: return f(Type<fmi3UInt32>{});
    case Kind::int64: return f(Type<fmi3Int64>{});
    case Kind::uint64: return f(Type<fmi3UInt64>{});
    case Kind::boolean: return f(Type<fmi3Boolean>{});
    default: return fmi3Error;
  }
}

}  // namespace detail

// Numeric values of `kind` (not text): n values of the nvr references into `out`.
inline int get_numeric(int version, const Accessors& a, void* inst, Kind kind, const std::uint32_t* vr,
                       std::size_t nvr, std::size_t n, Slot* out) {
  void* fn = a.get[static_cast<int>(kind)];
  if (!fn) return fmi2Error;
  return detail::by_type(version, kind, [&](auto t) {
    using T = typename decltype(t)::type;
    return version == 2 ? detail::get2<T>(fn, inst, vr, nvr, out) : detail::get3<T>(fn, inst, vr, nvr, n, out);
  });
}

inline int set_numeric(int version, const Accessors& a, void* inst, Kind kind, const std::uint32_t* vr,
                       std::size_t nvr, std::size_t n, const Slot* in) {
  void* fn = a.set[static_cast<int>(kind)];
  if (!fn) return fmi2Error;
  return detail::by_type(version, kind, [&](auto t) {
    using T = typename decltype(t)::type;
    return version == 2 ? detail::set2<T>(fn, inst, vr, nvr, in) : detail::set3<T>(fn, inst, vr, nvr, n, in);
  });
}

// String (a C string) or Binary (bytes of a size) values, copied out: the FMU's buffers last
// only until its next call.
inline int get_text(int version, const Accessors& a, void* inst, Kind kind, const std::uint32_t* vr, std::size_t nvr,
                    std::size_t n, std::string* out) {
  void* fn = a.get[static_cast<int>(kind)];
  if (!fn) return fmi2Error;
  int status;
  if (kind == Kind::string) {
    std::vector<const char*> p(version == 2 ? nvr : n, nullptr);
    if (version == 2)
      status = reinterpret_cast<fmi2GetStringTYPE*>(fn)(inst, vr, nvr, p.data());
    else
      status = reinterpret_cast<fmi3GetStringTYPE*>(fn)(inst, vr, nvr, p.data(), n);
    if (status <= fmi2Warning)
      for (std::size_t j = 0; j < p.size(); ++j) out[j] = p[j] ? p[j] : "";
    return status;
  }
  if (version == 2) return fmi2Error;
  std::vector<const fmi3Byte*> p(n, nullptr);
  std::vector<size_t> sizes(n, 0);
  status = reinterpret_cast<fmi3GetBinaryTYPE*>(fn)(inst, vr, nvr, sizes.data(), p.data(), n);
  if (status <= fmi3Warning)
    for (std::size_t j = 0; j < n; ++j) out[j].assign(reinterpret_cast<const char*>(p[j] ? p[j] : nullptr), p[j] ? sizes[j] : 0);
  return status;
}

inline int set_text(int version, const Accessors& a, void* inst, Kind kind, const std::uint32_t* vr, std::size_t nvr,
                    std::size_t n, const std::string* in) {
  void* fn = a.set[static_cast<int>(kind)];
  if (!fn) return fmi2Error;
  if (kind == Kind::string) {
    std::vector<const char*> p;
    for (std::size_t j = 0; j < (version == 2 ? nvr : n); ++j) p.push_back(in[j].c_str());
    if (version == 2) return reinterpret_cast<fmi2SetStringTYPE*>(fn)(inst, vr, nvr, p.data());
    return reinterpret_cast<fmi3SetStringTYPE*>(fn)(inst, vr, nvr, p.data(), n);
  }
  if (version == 2) return fmi2Error;
  std::vector<const fmi3Byte*> p;
  std::vector<size_t> sizes;
  for (std::size_t j = 0; j < n; ++j) {
    p.push_back(reinterpret_cast<const fmi3Byte*>(in[j].data()));
    sizes.push_back(in[j].size());
  }
  return reinterpret_cast<fmi3SetBinaryTYPE*>(fn)(inst, vr, nvr, sizes.data(), p.data(), n);
}

}  // namespace cosim
}  // namespace wriggle
