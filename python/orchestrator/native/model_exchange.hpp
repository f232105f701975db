// A Model Exchange FMU (FMI 2.0 or 3.0) as a component of the step loop: its states integrated
// between communication points by the importer's solver, with the events FMI describes.
//
// do_step(t, h) integrates [t, t + h] with the FMU in Continuous-Time Mode and the inputs the
// loop set at t held. An event is handled where it happens, inside the step:
//   - a time event at the nextEventTime the FMU announced (the step lands on it exactly);
//   - a state event, an event indicator changing its domain (z > 0 against z <= 0; FMI 2.0
//     3.1, FMI 3.0 3.1): the solver "dopri5" locates it on its step's interpolant by bisection
//     to `event_tolerance` and stops on the far side, where the FMU sees the new domain; "euler"
//     handles it at the end of the fixed step in which it happened;
//   - a step event (fmi2CompletedIntegratorStep's enterEventMode);
//   - an input event: the inputs set at t move an indicator across zero.
// An event is Event Mode, event iteration (fmi2NewDiscreteStates / fmi3UpdateDiscreteStates
// until no new discrete states are needed), the states read back if their values changed and
// the nominals if theirs did, and Continuous-Time Mode again; terminateSimulation ends the run
// where it was asked for (`ended`, `last`), as a co-simulation FMU's Discard with fmi2Terminated.
//
// The solvers (`Settings::solver`):
//   - "dopri5": Dormand and Prince's explicit Runge-Kutta 5(4) pair (J. Comput. Appl. Math. 6,
//     1980) with first-same-as-last stages and step size control on the weighted RMS norm of the
//     embedded error, each state's weight atol * nominal + rtol * |x| (Hairer, Norsett and
//     Wanner, Solving ODEs I, II.4); the cubic Hermite interpolant of the accepted step (its
//     end values and derivatives) places state events. For nonstiff models.
//   - "euler": forward Euler at the fixed step `step` on the grid start + k step, events checked
//     at the end of each step: the Reference FMUs' own co-simulation algorithm and fmusim's
//     "euler", so a run matches their results to the bit where the communication step is a
//     whole number of solver steps.
// Every FMI call's status is returned; a solver failure (a step size below 1e-14 |t|, a
// derivative that is not finite, an event iteration that does not converge) is fmi2Error with
// error() saying what and when.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"
#include "dense_lu.hpp"

namespace wriggle {
namespace cosim {

// The FMU's functions the driver calls, in this order (the FMI 2 name; FMI 3's in the comment).
enum MeCall {
  kSetTime,                 // fmi3SetTime
  kSetContinuousStates,     // fmi3SetContinuousStates
  kGetContinuousStates,     // fmi3GetContinuousStates
  kGetDerivatives,          // fmi3GetContinuousStateDerivatives
  kGetEventIndicators,      // fmi3GetEventIndicators
  kGetNominals,             // fmi3GetNominalsOfContinuousStates
  kEnterEventMode,          // fmi3EnterEventMode
  kNewDiscreteStates,       // fmi3UpdateDiscreteStates
  kEnterContinuousTimeMode, // fmi3EnterContinuousTimeMode
  kCompletedIntegratorStep, // fmi3CompletedIntegratorStep
  kMeCalls
};

struct MeSettings {
  std::string solver = "dopri5";
  double rtol = 1e-6, atol = 1e-8;  // dopri5's error weights (atol is scaled by each state's nominal)
  double step = 0.0;                // euler: its fixed step (s); dopri5: the largest step (0: none)
  double event_tolerance = 1e-10;   // dopri5: the width (s) to which a state event is located
};

// What a run cost, for the tests and the benchmark.
struct MeCounts {
  long steps = 0, rejected = 0, derivatives = 0, indicators = 0, events = 0;
  std::vector<double> event_times;  // the first kKeptEvents events' times (s)
  static constexpr std::size_t kKeptEvents = 100000;
};

class ModelExchange {
 public:
  static constexpr int kStatusError = 3;
  // the adaptive solvers' steps (accepted and rejected) toward one target at most: a step of the
  // loop ends with an error rather than running on unbounded, beyond the reach of an interrupt
  static constexpr long kMaxStepsPerCall = 1000000;

  ModelExchange(int version, void* instance, std::vector<void*> calls, std::size_t nx, std::size_t nz,
                MeSettings settings)
      : version_(version), c_(instance), f_(std::move(calls)), nx_(nx), nz_(nz), s_(std::move(settings)),
        x_(nx), dx_(nx), nominal_(nx, 1.0), z_(nz), zr_(nz), k_(7, std::vector<double>(nx)), y_(nx), yr_(nx) {
    if (s_.solver != "dopri5" && s_.solver != "euler" && s_.solver != "rosenbrock")
      throw std::invalid_argument("unknown solver '" + s_.solver + "': dopri5, rosenbrock or euler");
    if (s_.solver == "euler" && !(s_.step > 0.0 && std::isfinite(s_.step)))
      throw std::invalid_argument("the euler solver needs a positive, finite step");
    if (!(s_.rtol > 0.0 && s_.atol > 0.0 && s_.event_tolerance > 0.0))
      throw std::invalid_argument("rtol, atol and the event tolerance must be positive");
    if (f_.size() != kMeCalls) throw std::invalid_argument("a Model Exchange FMU needs its 10 functions");
    for (void* p : f_)
      if (!p) throw std::invalid_argument("a Model Exchange function of the FMU is missing");
    euler_ = s_.solver == "euler", stiff_ = s_.solver == "rosenbrock";
  }

  const std::string& error() const { return error_; }
  const MeCounts& counts() const { return counts_; }
  bool ended() const { return ended_; }

  // After fmi2ExitInitializationMode (the FMU is in Event Mode): the initial event iteration,
  // then Continuous-Time Mode at t.
  int start(double t) {
    time_ = origin_ = t;
    euler_n_ = 0;
    int st = iterate(true);
    return st;
  }

  // [t, t + h]; `ended`: the FMU asked to end the simulation, at `last`.
  int do_step(double t, double h, bool& ended, double& last) {
    ended = false;
    last = t + h;
    if (ended_) return fail("the FMU has ended the simulation");
    if (t != time_) {  // (t0 + i h of the loop against the step's own t + h: a rounding apart)
      if (std::fabs(t - time_) > 1e-9 * std::max(1.0, std::fabs(t)))
        return fail("a step from t = " + num(t) + " s, but the FMU is at " + num(time_) + " s");
      time_ = t;
      if (int st = call_set_time(t)) return st;
    }
    derivative_valid_ = false;  // (the inputs set at t change the derivatives)
    if (nz_ > 0) {  // an input event
      if (int st = indicators(zr_)) return st;
      if (crossed(z_, zr_)) {
        if (int st = event()) return st;
      } else {
        z_ = zr_;
      }
    }
    const double end = t + h;
    for (long events = 0; !ended_ && before(time_, end); ++events) {
      if (events == 100000)
        return fail("more than 100000 events in the step from t = " + num(t) + " s (chattering at t = " +
                    num(time_) + " s)");
      double target = end;
      bool at_time_event = false;
      if (next_defined_ && next_time_ <= end) target = std::max(time_, next_time_), at_time_event = true;
      bool state_event = false, step_event = false;
      int st = euler_ ? euler(target, state_event, step_event)
               : stiff_ ? rosenbrock(target, state_event, step_event) : dopri5(target, state_event, step_event);
      if (st > 1) return st;
      if (ended_) break;
      if (state_event || step_event || (at_time_event && !before(time_, target))) {
        if (int e = event()) return e;
      }
    }
    if (ended_) {
      ended = true;
      last = time_;
      return 0;
    }
    time_ = end;
    return 0;
  }

 private:
  // ---- the FMU's functions
  template <class F>
  F* fn(MeCall k) const { return reinterpret_cast<F*>(f_[k]); }
  int call_set_time(double t) {
    const int st = version_ == 2 ? fn<fmi2SetTimeTYPE>(kSetTime)(c_, t) : fn<fmi3SetTimeTYPE>(kSetTime)(c_, t);
    return st > 1 ? st : 0;
  }
  int set_states(const std::vector<double>& x) {
    if (nx_ == 0) return 0;
    return version_ == 2 ? fn<fmi2SetContinuousStatesTYPE>(kSetContinuousStates)(c_, x.data(), nx_)
                         : fn<fmi3SetContinuousStatesTYPE>(kSetContinuousStates)(c_, x.data(), nx_);
  }
  int get_states(std::vector<double>& x) {
    if (nx_ == 0) return 0;
    return version_ == 2 ? fn<fmi2GetContinuousStatesTYPE>(kGetContinuousStates)(c_, x.data(), nx_)
                         : fn<fmi3GetContinuousStatesTYPE>(kGetContinuousStates)(c_, x.data(), nx_);
  }
  int get_nominals() {
    if (nx_ == 0) return 0;
    int st = version_ == 2 ? fn<fmi2GetNominalsOfContinuousStatesTYPE>(kGetNominals)(c_, nominal_.data(), nx_)
                           : fn<fmi3GetNominalsOfContinuousStatesTYPE>(kGetNominals)(c_, nominal_.data(), nx_);
    for (double& v : nominal_)
      if (!(std::fabs(v) > 0.0) || !std::isfinite(v)) v = 1.0;  // (a nominal of 0 or NaN weighs as 1)
      else v = std::fabs(v);
    return st > 1 ? st : 0;
  }
  int derivatives(std::vector<double>& dx) {
    ++counts_.derivatives;
    if (nx_ == 0) return 0;
    int st = version_ == 2 ? fn<fmi2GetDerivativesTYPE>(kGetDerivatives)(c_, dx.data(), nx_)
                           : fn<fmi3GetContinuousStateDerivativesTYPE>(kGetDerivatives)(c_, dx.data(), nx_);
    return st > 1 ? st : 0;
  }
  int indicators(std::vector<double>& z) {
    ++counts_.indicators;
    int st = version_ == 2 ? fn<fmi2GetEventIndicatorsTYPE>(kGetEventIndicators)(c_, z.data(), nz_)
                           : fn<fmi3GetEventIndicatorsTYPE>(kGetEventIndicators)(c_, z.data(), nz_);
    return st > 1 ? st : 0;
  }
  // (the state at (t, x): time, then states)
  int at(double t, const std::vector<double>& x) {
    if (int st = call_set_time(t)) return st;
    int st = set_states(x);
    return st > 1 ? st : 0;
  }
  int completed(bool& enter) {
    enter = false;
    int st;
    bool terminate = false;
    if (version_ == 2) {
      fmi2Boolean e = fmi2False, term = fmi2False;
      st = fn<fmi2CompletedIntegratorStepTYPE>(kCompletedIntegratorStep)(c_, fmi2True, &e, &term);
      enter = e, terminate = term;
    } else {
      fmi3Boolean e = false, term = false;
      st = fn<fmi3CompletedIntegratorStepTYPE>(kCompletedIntegratorStep)(c_, true, &e, &term);
      enter = e, terminate = term;
    }
    if (st > 1) return st;
    if (terminate) ended_ = true;
    return 0;
  }

  // a before b by more than rounding (the loop's t + h and a grid's origin + k step differ by that)
  static bool before(double a, double b) { return b - a > 1e-12 * std::max(1.0, std::fabs(b)); }
  static bool crossed(const std::vector<double>& a, const std::vector<double>& b) {
    for (std::size_t i = 0; i < a.size(); ++i)
      if ((a[i] > 0.0) != (b[i] > 0.0)) return true;
    return false;
  }
  int fail(const std::string& why) {
    error_ = why;
    return kStatusError;
  }
  static std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
  }

  // ---- events: Event Mode, the iteration, Continuous-Time Mode again
  int event() {
    ++counts_.events;
    if (counts_.event_times.size() < MeCounts::kKeptEvents) counts_.event_times.push_back(time_);
    int st = version_ == 2 ? fn<fmi2EnterEventModeTYPE>(kEnterEventMode)(c_)
                           : fn<fmi3EnterEventModeTYPE>(kEnterEventMode)(c_);
    if (st > 1) return st;
    return iterate(false);
  }
  int iterate(bool initial) {
    bool values_changed = initial, nominals_changed = initial;
    next_defined_ = false;
    for (int n = 0;; ++n) {
      if (n == 1000) return fail("the event iteration at t = " + num(time_) + " s did not converge in 1000 iterations");
      bool need = false, terminate = false, nominals = false, values = false, defined = false;
      double next = 0.0;
      int st;
      if (version_ == 2) {
        fmi2EventInfo ei{};
        st = fn<fmi2NewDiscreteStatesTYPE>(kNewDiscreteStates)(c_, &ei);
        need = ei.newDiscreteStatesNeeded, terminate = ei.terminateSimulation,
        nominals = ei.nominalsOfContinuousStatesChanged, values = ei.valuesOfContinuousStatesChanged,
        defined = ei.nextEventTimeDefined, next = ei.nextEventTime;
      } else {
        fmi3Boolean a = false, b = false, c = false, d = false, e = false;
        st = fn<fmi3UpdateDiscreteStatesTYPE>(kNewDiscreteStates)(c_, &a, &b, &c, &d, &e, &next);
        need = a, terminate = b, nominals = c, values = d, defined = e;
      }
      if (st > 1) return st;
      values_changed |= values, nominals_changed |= nominals;
      next_defined_ = defined, next_time_ = next;
      if (terminate) {
        ended_ = true;
        return 0;
      }
      if (!need) break;
    }
    int st = version_ == 2 ? fn<fmi2EnterContinuousTimeModeTYPE>(kEnterContinuousTimeMode)(c_)
                           : fn<fmi3EnterContinuousTimeModeTYPE>(kEnterContinuousTimeMode)(c_);
    if (st > 1) return st;
    if (values_changed && (st = get_states(x_)) > 1) return st;
    if (nominals_changed && (st = get_nominals())) return st;
    for (double v : x_)
      if (!std::isfinite(v)) return fail("a continuous state is not finite at t = " + num(time_) + " s");
    derivative_valid_ = false;
    if (nz_ > 0) return indicators(z_);
    return 0;
  }

  // ---- the solvers (me_solvers.hpp)
  // forward Euler on the fixed grid origin + k step
  int euler(double target, bool& state_event, bool& step_event);
  // Dormand-Prince 5(4), and what the adaptive solvers share
  int finite_or_fail(const std::vector<double>& v, const char* what);
  double weight(std::size_t i, double a, double b) const;
  // the cubic Hermite interpolant of the step [t0, t0 + h] at theta, into y_
  void hermite(double theta, double h, const std::vector<double>& y1, const std::vector<double>& f1);
  // An adaptive solver's next step toward target: h_, cut to the largest step and to land on
  // the target (`last`), ending at t1; an error where the step collapses or the steps run past
  // the limit.
  int next_step(double target, double& h, double& t1, bool& last, long& tries);
  // the derivative at (time_, x_), if the last one no longer holds
  int start_derivative();
  // the first step: 1 % of the states' scale over their rate's (Hairer, Norsett and Wanner II.4)
  void initial_step();
  int dopri5(double target, bool& state_event, bool& step_event);
  // An accepted step to (t1, y1) with derivative f1 there, the FMU at that point: a state event
  // looked for (and located on the step's interpolant), then fmi2CompletedIntegratorStep.
  int accept(double t1, double h, const std::vector<double>& y1, const std::vector<double>& f1, bool& state_event,
             bool& step_event);
  // Rosenbrock ROS2 (Verwer, Spee, Blom and Hundsdorfer, SIAM J. Sci. Comput. 20, 1999):
  // L-stable, second order, gamma = 1 + 1/sqrt(2), the Jacobian by forward differences at every
  // step; its embedded first-order solution y + h k1 gives the error. For stiff models. The
  // time derivative of the equations is left out of the stages (exact for autonomous ones).
  int rosenbrock(double target, bool& state_event, bool& step_event);
  // Bisection of [t0, t1] (the FMU's indicators changed domain between them) on the step's
  // interpolant, to the event tolerance; leaves the FMU, x_ and time_ at the right end.
  int locate(double t0, double t1, double h, const std::vector<double>& y1, const std::vector<double>& f1);

  int version_;
  void* c_;
  std::vector<void*> f_;
  std::size_t nx_, nz_;
  MeSettings s_;
  std::vector<double> x_, dx_, nominal_, z_, zr_;
  std::vector<std::vector<double>> k_;
  std::vector<double> y_, yr_;
  double time_ = 0, origin_ = 0, h_ = 0, next_time_ = 0;
  long euler_n_ = 0;
  bool next_defined_ = false, ended_ = false, derivative_valid_ = false, euler_ = false, stiff_ = false;
  std::string error_;
  MeCounts counts_;
};

// The loop's entry (Component::me_step): `me` is a ModelExchange.
inline int me_do_step(void* me, double t, double h, bool* ended, double* last) {
  return static_cast<ModelExchange*>(me)->do_step(t, h, *ended, *last);
}

}  // namespace cosim
}  // namespace wriggle

#include "me_solvers.hpp"  // (the solvers: the class's methods that integrate)
