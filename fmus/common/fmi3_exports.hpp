// Every fmi3* entry point of a binary FMU (the 75 functions of FMI 3.0's fmi3FunctionTypes.h, in
// its order), around the adaptor fmi3_glue.hpp. What an FMU does not offer (event mode, clocks,
// derivatives, model exchange, scheduled execution, types it has no variables of) is refused
// with the reason. Included once per FMU, by its fmi3 entry file, after
// `using WriggleFmi3Model = <model class>;`.
#pragma once

#include "fmi3_glue.hpp"

namespace {
using M = WriggleFmi3Model;
using S = ::wriggle::ModelSlave<M>;
namespace g = ::wriggle::fmi3;
namespace core = ::wriggle::fmi;
}  // namespace

extern "C" {

const char* fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories, const fmi3String categories[]) {
  return g::guarded<S>(instance, "fmi3SetDebugLogging", g::allowed::fmi3SetDebugLogging, [&](auto& i) {
    return core::set_debug_logging(i, "fmi3SetDebugLogging", loggingOn, nCategories, categories);
  });
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage) {
  (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn; (void)instanceEnvironment;
  if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError", "fmi3InstantiateModelExchange: this FMU is co-simulation only");
  return nullptr;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[], size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate) {
  (void)intermediateUpdate; (void)visible; (void)earlyReturnAllowed; (void)requiredIntermediateVariables; (void)nRequiredIntermediateVariables;
  return g::instantiate<S>(instanceName, instantiationToken, resourcePath, loggingOn, eventModeUsed, instanceEnvironment, logMessage);
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate, fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption) {
  (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption; (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn; (void)instanceEnvironment;
  if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError", "fmi3InstantiateScheduledExecution: this FMU is co-simulation only");
  return nullptr;
}

void fmi3FreeInstance(fmi3Instance instance) {
  core::free_instance<S>(instance, g::kVersion, "fmi3FreeInstance");
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance, fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
  (void)toleranceDefined; (void)tolerance;
  return g::enter_initialization<S>(instance, startTime, stopTimeDefined, stopTime);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
  return g::guarded<S>(instance, "fmi3ExitInitializationMode", g::allowed::fmi3ExitInitializationMode, [&](auto& i) { return core::exit_initialization(i, "fmi3ExitInitializationMode"); });
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
  return g::unsupported<S>(instance, "fmi3EnterEventMode", "no event mode (hasEventMode=false)");
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
  return g::guarded<S>(instance, "fmi3Terminate", g::allowed::fmi3Terminate, [&](auto& i) { return core::terminate(i, "fmi3Terminate"); });
}

fmi3Status fmi3Reset(fmi3Instance instance) {
  return g::guarded<S>(instance, "fmi3Reset", g::allowed::fmi3Reset, [&](auto& i) { return core::reset(i, "fmi3Reset"); });
}

fmi3Status fmi3GetFloat32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Float32 values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3GetFloat32", g::allowed::get, valueReferences, nValueReferences);
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Float64 values[], size_t nValues) {
  return g::get_float64<S>(instance, valueReferences, nValueReferences, values, nValues, g::independent_vr<M>());
}

fmi3Status fmi3GetInt8(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Int8 values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3GetInt8", g::allowed::get, valueReferences, nValueReferences);
}

fmi3Status fmi3GetUInt8(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt8 values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3GetUInt8", g::allowed::get, valueReferences, nValueReferences);
}

fmi3Status fmi3GetInt16(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Int16 values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3GetInt16", g::allowed::get, valueReferences, nValueReferences);
}

fmi3Status fmi3GetUInt16(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt16 values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3GetUInt16", g::allowed::get, valueReferences, nValueReferences);
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Int32 values[], size_t nValues) {
  return g::get_int<S>(instance, "fmi3GetInt32", wriggle::Type::integer, valueReferences, nValueReferences, values, nValues);
}

fmi3Status fmi3GetUInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt32 values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3GetUInt32", g::allowed::get, valueReferences, nValueReferences);
}

fmi3Status fmi3GetInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Int64 values[], size_t nValues) {
  return g::get_int<S>(instance, "fmi3GetInt64", wriggle::Type::enumeration, valueReferences, nValueReferences, values, nValues);
}

fmi3Status fmi3GetUInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt64 values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3GetUInt64", g::allowed::get, valueReferences, nValueReferences);
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Boolean values[], size_t nValues) {
  return g::get_int<S>(instance, "fmi3GetBoolean", wriggle::Type::boolean, valueReferences, nValueReferences, values, nValues);
}

fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3String values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3GetString", g::allowed::get, valueReferences, nValueReferences);
}

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, size_t valueSizes[], fmi3Binary values[], size_t nValues) {
  (void)valueSizes; (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3GetBinary", g::allowed::get, valueReferences, nValueReferences);
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Clock values[]) {
  (void)values; return g::no_such_type<S>(instance, "fmi3GetClock", g::allowed::get, valueReferences, nValueReferences);
}

fmi3Status fmi3SetFloat32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Float32 values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3SetFloat32", g::allowed::set, valueReferences, nValueReferences);
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Float64 values[], size_t nValues) {
  return g::set_float64<S>(instance, valueReferences, nValueReferences, values, nValues, g::independent_vr<M>());
}

fmi3Status fmi3SetInt8(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int8 values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3SetInt8", g::allowed::set, valueReferences, nValueReferences);
}

fmi3Status fmi3SetUInt8(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt8 values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3SetUInt8", g::allowed::set, valueReferences, nValueReferences);
}

fmi3Status fmi3SetInt16(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int16 values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3SetInt16", g::allowed::set, valueReferences, nValueReferences);
}

fmi3Status fmi3SetUInt16(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt16 values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3SetUInt16", g::allowed::set, valueReferences, nValueReferences);
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int32 values[], size_t nValues) {
  return g::set_int<S>(instance, "fmi3SetInt32", wriggle::Type::integer, valueReferences, nValueReferences, values, nValues);
}

fmi3Status fmi3SetUInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt32 values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3SetUInt32", g::allowed::set, valueReferences, nValueReferences);
}

fmi3Status fmi3SetInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int64 values[], size_t nValues) {
  return g::set_int<S>(instance, "fmi3SetInt64", wriggle::Type::enumeration, valueReferences, nValueReferences, values, nValues);
}

fmi3Status fmi3SetUInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt64 values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3SetUInt64", g::allowed::set, valueReferences, nValueReferences);
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Boolean values[], size_t nValues) {
  return g::set_int<S>(instance, "fmi3SetBoolean", wriggle::Type::boolean, valueReferences, nValueReferences, values, nValues);
}

fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3String values[], size_t nValues) {
  (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3SetString", g::allowed::set, valueReferences, nValueReferences);
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
  (void)valueSizes; (void)values; (void)nValues; return g::no_such_type<S>(instance, "fmi3SetBinary", g::allowed::set, valueReferences, nValueReferences);
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Clock values[]) {
  (void)values; return g::no_such_type<S>(instance, "fmi3SetClock", g::allowed::set, valueReferences, nValueReferences);
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference, size_t* nDependencies) {
  (void)valueReference; (void)nDependencies; return g::unsupported<S>(instance, "fmi3GetNumberOfVariableDependencies", "not provided (providesPerElementDependencies=false)");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent, size_t elementIndicesOfDependent[], fmi3ValueReference independents[], size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[], size_t nDependencies) {
  (void)dependent; (void)elementIndicesOfDependent; (void)independents; (void)elementIndicesOfIndependents; (void)dependencyKinds; (void)nDependencies; return g::unsupported<S>(instance, "fmi3GetVariableDependencies", "not provided (providesPerElementDependencies=false)");
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState* FMUState) {
  return g::guarded<S>(instance, "fmi3GetFMUState", g::allowed::fmi3GetFMUState, [&](auto& i) { return core::get_state(i, "fmi3GetFMUState", FMUState); });
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
  return g::guarded<S>(instance, "fmi3SetFMUState", g::allowed::fmi3SetFMUState, [&](auto& i) { return core::set_state(i, "fmi3SetFMUState", FMUState); });
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState* FMUState) {
  return g::guarded<S>(instance, "fmi3FreeFMUState", g::allowed::fmi3FreeFMUState, [&](auto& i) { return core::free_state(i, "fmi3FreeFMUState", FMUState); });
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t* size) {
  return g::guarded<S>(instance, "fmi3SerializedFMUStateSize", g::allowed::fmi3SerializedFMUStateSize, [&](auto& i) { return core::serialized_state_size(i, "fmi3SerializedFMUStateSize", FMUState, size); });
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[], size_t size) {
  return g::guarded<S>(instance, "fmi3SerializeFMUState", g::allowed::fmi3SerializeFMUState, [&](auto& i) { return core::serialize_state(i, "fmi3SerializeFMUState", FMUState, serializedState, size); });
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size, fmi3FMUState* FMUState) {
  return g::guarded<S>(instance, "fmi3DeserializeFMUState", g::allowed::fmi3DeserializeFMUState, [&](auto& i) { return core::deserialize_state(i, "fmi3DeserializeFMUState", serializedState, size, FMUState); });
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
  (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity; (void)nSensitivity; return g::unsupported<S>(instance, "fmi3GetDirectionalDerivative", "not provided (providesDirectionalDerivatives=false)");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
  (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity; (void)nSensitivity; return g::unsupported<S>(instance, "fmi3GetAdjointDerivative", "not provided (providesAdjointDerivatives=false)");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
  return g::unsupported<S>(instance, "fmi3EnterConfigurationMode", "no structural parameters");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
  return g::unsupported<S>(instance, "fmi3ExitConfigurationMode", "no structural parameters");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]) {
  (void)valueReferences; (void)nValueReferences; (void)intervals; (void)qualifiers; return g::unsupported<S>(instance, "fmi3GetIntervalDecimal", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[]) {
  (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions; (void)qualifiers; return g::unsupported<S>(instance, "fmi3GetIntervalFraction", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Float64 shifts[]) {
  (void)valueReferences; (void)nValueReferences; (void)shifts; return g::unsupported<S>(instance, "fmi3GetShiftDecimal", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
  (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions; return g::unsupported<S>(instance, "fmi3GetShiftFraction", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Float64 intervals[]) {
  (void)valueReferences; (void)nValueReferences; (void)intervals; return g::unsupported<S>(instance, "fmi3SetIntervalDecimal", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
  (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions; return g::unsupported<S>(instance, "fmi3SetIntervalFraction", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Float64 shifts[]) {
  (void)valueReferences; (void)nValueReferences; (void)shifts; return g::unsupported<S>(instance, "fmi3SetShiftDecimal", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
  (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions; return g::unsupported<S>(instance, "fmi3SetShiftFraction", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
  return g::unsupported<S>(instance, "fmi3EvaluateDiscreteStates", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean* discreteStatesNeedUpdate, fmi3Boolean* terminateSimulation, fmi3Boolean* nominalsOfContinuousStatesChanged, fmi3Boolean* valuesOfContinuousStatesChanged, fmi3Boolean* nextEventTimeDefined, fmi3Float64* nextEventTime) {
  (void)discreteStatesNeedUpdate; (void)terminateSimulation; (void)nominalsOfContinuousStatesChanged; (void)valuesOfContinuousStatesChanged; (void)nextEventTimeDefined; (void)nextEventTime; return g::unsupported<S>(instance, "fmi3UpdateDiscreteStates", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
  return g::unsupported<S>(instance, "fmi3EnterContinuousTimeMode", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean* enterEventMode, fmi3Boolean* terminateSimulation) {
  (void)noSetFMUStatePriorToCurrentPoint; (void)enterEventMode; (void)terminateSimulation; return g::unsupported<S>(instance, "fmi3CompletedIntegratorStep", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
  (void)time; return g::unsupported<S>(instance, "fmi3SetTime", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[], size_t nContinuousStates) {
  (void)continuousStates; (void)nContinuousStates; return g::unsupported<S>(instance, "fmi3SetContinuousStates", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[], size_t nContinuousStates) {
  (void)derivatives; (void)nContinuousStates; return g::unsupported<S>(instance, "fmi3GetContinuousStateDerivatives", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators) {
  (void)eventIndicators; (void)nEventIndicators; return g::unsupported<S>(instance, "fmi3GetEventIndicators", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates) {
  (void)continuousStates; (void)nContinuousStates; return g::unsupported<S>(instance, "fmi3GetContinuousStates", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates) {
  (void)nominals; (void)nContinuousStates; return g::unsupported<S>(instance, "fmi3GetNominalsOfContinuousStates", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t* nEventIndicators) {
  (void)nEventIndicators; return g::unsupported<S>(instance, "fmi3GetNumberOfEventIndicators", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t* nContinuousStates) {
  (void)nContinuousStates; return g::unsupported<S>(instance, "fmi3GetNumberOfContinuousStates", "not supported by a co-simulation FMU without clocks or model exchange");
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
  return g::unsupported<S>(instance, "fmi3EnterStepMode", "no event mode: the FMU is in Step Mode after fmi3ExitInitializationMode");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues) {
  (void)valueReferences; (void)nValueReferences; (void)orders; (void)values; (void)nValues; return g::unsupported<S>(instance, "fmi3GetOutputDerivatives", "not provided (maxOutputDerivativeOrder=0)");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean* eventHandlingNeeded, fmi3Boolean* terminateSimulation, fmi3Boolean* earlyReturn, fmi3Float64* lastSuccessfulTime) {
  (void)noSetFMUStatePriorToCurrentPoint;
  return g::do_step<S>(instance, currentCommunicationPoint, communicationStepSize, eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime);
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference, fmi3Float64 activationTime) {
  (void)clockReference; (void)activationTime; return g::unsupported<S>(instance, "fmi3ActivateModelPartition", "not supported by a co-simulation FMU without clocks or model exchange");
}

}  // extern "C"
