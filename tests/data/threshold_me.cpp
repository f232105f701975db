// Threshold: a small FMI 2.0 Model Exchange FMU for the master's Model Exchange tests, with the
// events no Reference FMU has: an input event, a step event, an end of the simulation asked
// for by fmi2CompletedIntegratorStep, and a state whose nominal is far from 1.
//
//   u  (input)            an event indicator z = u - 0.5: an input event where u crosses 0.5
//   y  (output, discrete) 1 while u > 0.5, else 0, updated at initialization and events
//   x  (state, output)    x' = y
//   w  (state, output)    w' = -w / tau, w(0) = 1e-6, nominal 1e-6
//   x_step (parameter)    the first completed integrator step with x >= x_step asks for an
//                         event (a step event), in which `marks` counts one
//   x_end (parameter)     a completed integrator step with x >= x_end ends the simulation
//   tau (parameter)       w's time constant (s)
// Build: c++ -shared -fPIC -I<fmpy's c-code> threshold_me.cpp -o Threshold.so
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "fmi2Functions.h"

namespace {

enum { U, Y, X, W, X_STEP, X_END, TAU, MARKS, DER_X, DER_W, N_VARS };

struct Model {
  double v[N_VARS];
  double time;
  bool stepped;  // the step event has happened
};

double der_x(const Model& m) { return m.v[Y]; }
double der_w(const Model& m) { return -m.v[W] / m.v[TAU]; }

void update(Model& m) {
  m.v[DER_X] = der_x(m);
  m.v[DER_W] = der_w(m);
}

Model* as(fmi2Component c) { return static_cast<Model*>(c); }

}  // namespace

extern "C" {

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component, fmi2Boolean, size_t, const fmi2String[]) { return fmi2OK; }

fmi2Component fmi2Instantiate(fmi2String, fmi2Type type, fmi2String, fmi2String, const fmi2CallbackFunctions*,
                              fmi2Boolean, fmi2Boolean) {
  if (type != fmi2ModelExchange) return nullptr;
  Model* m = static_cast<Model*>(std::calloc(1, sizeof(Model)));
  m->v[W] = 1e-6, m->v[X_STEP] = 1e9, m->v[X_END] = 1e9, m->v[TAU] = 0.5;
  update(*m);
  return m;
}
void fmi2FreeInstance(fmi2Component c) { std::free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean, fmi2Real, fmi2Real t0, fmi2Boolean, fmi2Real) {
  as(c)->time = t0;
  return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  Model& m = *as(c);
  m.v[Y] = m.v[U] > 0.5 ? 1.0 : 0.0;
  update(m);
  return fmi2OK;
}
fmi2Status fmi2Terminate(fmi2Component) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) {
  Model& m = *as(c);
  std::memset(&m, 0, sizeof m);
  m.v[W] = 1e-6, m.v[X_STEP] = 1e9, m.v[X_END] = 1e9, m.v[TAU] = 0.5;
  update(m);
  return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] >= N_VARS) return fmi2Error;
    value[i] = as(c)->v[vr[i]];
  }
  return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] != U && vr[i] != X_STEP && vr[i] != X_END && vr[i] != TAU) return fmi2Error;
    as(c)->v[vr[i]] = value[i];
  }
  update(*as(c));
  return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component, const fmi2ValueReference[], size_t, fmi2Integer[]) { return fmi2Error; }
fmi2Status fmi2SetInteger(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Integer[]) { return fmi2Error; }
fmi2Status fmi2GetBoolean(fmi2Component, const fmi2ValueReference[], size_t, fmi2Boolean[]) { return fmi2Error; }
fmi2Status fmi2SetBoolean(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Boolean[]) { return fmi2Error; }
fmi2Status fmi2GetString(fmi2Component, const fmi2ValueReference[], size_t, fmi2String[]) { return fmi2Error; }
fmi2Status fmi2SetString(fmi2Component, const fmi2ValueReference[], size_t, const fmi2String[]) { return fmi2Error; }

// (no FMU state, no directional derivatives)
fmi2Status fmi2GetFMUstate(fmi2Component, fmi2FMUstate*) { return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component, fmi2FMUstate) { return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component, fmi2FMUstate*) { return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component, fmi2FMUstate, size_t*) { return fmi2Error; }
fmi2Status fmi2SerializeFMUstate(fmi2Component, fmi2FMUstate, fmi2Byte[], size_t) { return fmi2Error; }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component, const fmi2Byte[], size_t, fmi2FMUstate*) { return fmi2Error; }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component, const fmi2ValueReference[], size_t, const fmi2ValueReference[],
                                        size_t, const fmi2Real[], fmi2Real[]) {
  return fmi2Error;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) {
  as(c)->time = t;
  return fmi2OK;
}
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
  if (nx != 2) return fmi2Error;
  as(c)->v[X] = x[0], as(c)->v[W] = x[1];
  update(*as(c));
  return fmi2OK;
}
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
  if (nx != 2) return fmi2Error;
  x[0] = as(c)->v[X], x[1] = as(c)->v[W];
  return fmi2OK;
}
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t nx) {
  if (nx != 2) return fmi2Error;
  dx[0] = der_x(*as(c)), dx[1] = der_w(*as(c));
  return fmi2OK;
}
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t nz) {
  if (nz != 1) return fmi2Error;
  z[0] = as(c)->v[U] - 0.5;
  return fmi2OK;
}
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component, fmi2Real nominal[], size_t nx) {
  if (nx != 2) return fmi2Error;
  nominal[0] = 1.0, nominal[1] = 1e-6;
  return fmi2OK;
}
fmi2Status fmi2EnterEventMode(fmi2Component) { return fmi2OK; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* info) {
  Model& m = *as(c);
  m.v[Y] = m.v[U] > 0.5 ? 1.0 : 0.0;
  if (!m.stepped && m.v[X] >= m.v[X_STEP]) m.stepped = true, m.v[MARKS] += 1.0;
  update(m);
  info->newDiscreteStatesNeeded = fmi2False;
  info->terminateSimulation = fmi2False;
  info->nominalsOfContinuousStatesChanged = fmi2False;
  info->valuesOfContinuousStatesChanged = fmi2False;
  info->nextEventTimeDefined = fmi2False;
  info->nextEventTime = 0.0;
  return fmi2OK;
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component) { return fmi2OK; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean, fmi2Boolean* enter, fmi2Boolean* terminate) {
  const Model& m = *as(c);
  *enter = !m.stepped && m.v[X] >= m.v[X_STEP];
  *terminate = m.v[X] >= m.v[X_END];
  return fmi2OK;
}

}  // extern "C"
