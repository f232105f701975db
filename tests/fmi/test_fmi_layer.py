"""The shared FMI 2.0 layer (fmus/common), tested on every shipped FMU through fmpy's raw
FMI calls: validation, XML generated from the code's table, the call-sequence state machine,
error reporting through the logger, instance independence, and exact state save/restore.
"""
import math
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

import wriggle
from wriggle import _models
from wriggle.orchestrator.fmu import FmuError

from conftest import EXERCISE_INPUTS, EXERCISE_PARAMETERS, exercised

H = 1e-4


def model_class(name):
    return getattr(_models, name)


def test_fmpy_validate_reports_no_problems(fmu_name):
    assert validate_fmu(str(wriggle.fmu_path(fmu_name))) == []


def test_fmu_archive_layout(fmu_name):
    with zipfile.ZipFile(wriggle.fmu_path(fmu_name)) as z:
        names = set(z.namelist())
    assert {"modelDescription.xml", f"binaries/linux64/{fmu_name}.so", "documentation/index.html"} <= names


def test_model_description_is_the_code_table(fmu_name):
    """The XML is generated from the same table the binary and the Python class use."""
    md = read_model_description(str(wriggle.fmu_path(fmu_name)))
    cls = model_class(fmu_name)
    table = cls.variables()
    assert md.guid == cls.guid
    assert [v.name for v in md.modelVariables] == [t["name"] for t in table]
    for v, t in zip(md.modelVariables, table):
        assert v.valueReference == t["vr"]
        assert v.causality == t["causality"]
        assert v.variability == t["variability"]
        assert (v.unit or "") == t["unit"]
        if t["start"] is not None:
            assert float(v.start) == t["start"]
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert md.coSimulation.canHandleVariableCommunicationStepSize


_exercised = exercised  # conftest


def _exercised_model(name):
    m = model_class(name)()
    for k, v in EXERCISE_PARAMETERS.get(name, {}).items():
        m.set(k, v)
    for k, v in EXERCISE_INPUTS.get(name, {}).items():
        m.set(k, v)
    m.initialize()
    return m


def test_do_step_before_initialization_is_an_error(fmu_name, open_fmu):
    f = open_fmu(fmu_name)
    with pytest.raises(Exception):
        f.slave.doStep(0.0, H)
    assert "not allowed in state Instantiated" in f.last_error()


@pytest.mark.parametrize("h", [-1e-4, 0.0, math.nan, math.inf])
def test_bad_step_size_is_an_error(fmu_name, open_fmu, h):
    f = _exercised(open_fmu, fmu_name)
    with pytest.raises(FmuError, match="step size must be positive and finite"):
        f.step(h)


def test_wrong_communication_point_is_an_error(fmu_name, open_fmu):
    f = _exercised(open_fmu, fmu_name)
    f.step(H)
    with pytest.raises(Exception):
        f.slave.doStep(5 * H, H)  # the FMU is at t = H
    assert "does not match the model time" in f.last_error()


@pytest.mark.slow
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, 1e300])
def test_bad_input_values_are_refused(fmu_name, open_fmu, value):
    md_inputs = [v for v in open_fmu(fmu_name).md.modelVariables if v.causality == "input" and v.type == "Real"]
    assert md_inputs
    for var in md_inputs:
        f = _exercised(open_fmu, fmu_name)
        with pytest.raises(FmuError, match=var.name):
            f.set(**{var.name: value})
        # the refused value was not taken: outputs are still finite
        outs = [v.name for v in f.md.modelVariables if v.causality == "output" and v.type == "Real"]
        assert all(math.isfinite(x) for x in np.atleast_1d(f.get(*outs)))


def test_error_state_then_reset_makes_the_instance_usable(fmu_name, open_fmu):
    f = _exercised(open_fmu, fmu_name)
    with pytest.raises(FmuError):
        f.step(-1.0)
    # in the error state only getters, SetFMUstate, Reset and FreeInstance are allowed
    with pytest.raises(Exception):
        f.slave.doStep(0.0, H)
    assert "not allowed in state Error" in f.last_error()
    f.slave.reset()
    f.initialize()
    f.step(H)
    assert f.time == H


def test_illegal_call_sequences(fmu_name, open_fmu):
    f = open_fmu(fmu_name)
    with pytest.raises(Exception):
        f.slave.exitInitializationMode()  # never entered
    assert "not allowed in state Instantiated" in f.last_error()
    f.slave.reset()
    f.initialize()
    with pytest.raises(Exception):
        f.slave.setupExperiment(startTime=0.0)
    assert "fmi2SetupExperiment: not allowed in state StepComplete" in f.last_error()


def test_setting_outputs_fixed_parameters_and_unknown_references_is_refused(fmu_name, open_fmu):
    md = open_fmu(fmu_name).md
    out = next(v for v in md.modelVariables if v.causality == "output" and v.type == "Real")
    fixed = next((v for v in md.modelVariables if v.causality == "parameter" and v.variability == "fixed"), None)

    f = open_fmu(fmu_name)
    with pytest.raises(FmuError, match="cannot be set"):
        f.set(**{out.name: 1.0})
    if fixed is not None:
        f = _exercised(open_fmu, fmu_name)
        with pytest.raises(FmuError, match="can only be set before initialization"):
            f.set(**{fixed.name: float(fixed.start)})
    f = _exercised(open_fmu, fmu_name)
    with pytest.raises(Exception):
        f.slave.getReal([len(md.modelVariables) + 7])
    assert "unknown value reference" in f.last_error()


def test_wrong_guid_is_refused_at_instantiation(fmu_name, tmp_path):
    from fmpy import extract

    md = read_model_description(str(wriggle.fmu_path(fmu_name)))
    d = extract(str(wriggle.fmu_path(fmu_name)), unzipdir=str(tmp_path / "x"))
    s = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=d,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bad")
    with pytest.raises(Exception, match="instantiate"):
        s.instantiate()
    s.freeLibrary()


def _trajectory(f, n):
    outs = [v.valueReference for v in f.md.modelVariables if v.causality == "output" and v.type == "Real"]
    rows = []
    for _ in range(n):
        f.step(H)
        rows.append(f.slave.getReal(outs))
    return np.array(rows)


def test_instances_are_independent(fmu_name, open_fmu):
    """Instances in one process share nothing: stepping an exercised and an idle instance
    interleaved gives each the trajectory it has alone."""
    alone_busy = _trajectory(_exercised(open_fmu, fmu_name), 200)
    idle = open_fmu(fmu_name)
    idle.initialize()
    alone_idle = _trajectory(idle, 200)

    busy, idle = _exercised(open_fmu, fmu_name), open_fmu(fmu_name)
    idle.initialize()
    a, b = [], []
    for _ in range(200):
        a.append(_trajectory(busy, 1)[0])
        b.append(_trajectory(idle, 1)[0])
    assert np.array_equal(np.array(a), alone_busy)
    assert np.array_equal(np.array(b), alone_idle)


def test_fmu_state_restore_continues_bit_for_bit(fmu_name, open_fmu):
    f = _exercised(open_fmu, fmu_name)
    _trajectory(f, 137)
    state = f.slave.getFMUstate()
    t_saved = f.time
    first = _trajectory(f, 300)
    f.slave.setFMUstate(state)
    f.time = t_saved
    second = _trajectory(f, 300)
    assert np.array_equal(first, second)

    # serialized, and restored into a fresh instance
    blob = f.slave.serializeFMUstate(state)
    g = open_fmu(fmu_name)
    g.initialize(**EXERCISE_PARAMETERS.get(fmu_name, {}))
    restored = g.slave.deSerializeFMUstate(blob)
    g.slave.setFMUstate(restored)
    g.time = t_saved
    g.set(**EXERCISE_INPUTS.get(fmu_name, {}))
    third = _trajectory(g, 300)
    assert np.array_equal(first, third)
    f.slave.freeFMUstate(state)
    g.slave.freeFMUstate(restored)


def test_bad_states_are_refused(fmu_name, open_fmu):
    from ctypes import c_void_p

    f = _exercised(open_fmu, fmu_name)
    with pytest.raises(Exception):
        f.slave.setFMUstate(c_void_p(12345678))
    assert "not a state of this instance" in f.last_error()
    f.slave.reset()
    f.initialize()
    state = f.slave.getFMUstate()
    blob = bytearray(f.slave.serializeFMUstate(state))
    for broken in (bytes(blob[:-3]), bytes(16), bytes([blob[0] ^ 0xFF]) + bytes(blob[1:])):
        with pytest.raises(Exception):
            f.slave.deSerializeFMUstate(broken)
        assert "serialized state" in f.last_error()
        f.slave.setFMUstate(state)  # leaves the error state, as the standard allows
    f.slave.freeFMUstate(state)


def test_serialized_state_of_another_model_version_is_refused(fmu_name, open_fmu):
    f = _exercised(open_fmu, fmu_name)
    state = f.slave.getFMUstate()
    blob = bytearray(f.slave.serializeFMUstate(state))
    blob[8] ^= 0x01  # the model fingerprint
    with pytest.raises(Exception):
        f.slave.deSerializeFMUstate(bytes(blob))
    assert "another model or version" in f.last_error()
    f.slave.setFMUstate(state)
    f.slave.freeFMUstate(state)


def test_fmu_and_python_module_step_identically(fmu_name, open_fmu):
    f = _exercised(open_fmu, fmu_name)
    m = _exercised_model(fmu_name)
    outs = [v for v in f.md.modelVariables if v.causality == "output" and v.type == "Real"]
    vrs = np.array([v.valueReference for v in outs], dtype=np.uint32)
    a, b = [], []
    for i in range(500):  # the same communication points for both (time-dependent models)
        f.slave.doStep(i * H, H)
        m.do_step(i * H, H)
        a.append(f.slave.getReal(list(vrs)))
        b.append(m.get_real(vrs))
    assert np.array_equal(np.array(a), np.array(b))


def test_python_module_serialize_round_trip(fmu_name):
    cls = model_class(fmu_name)
    m = _exercised_model(fmu_name)
    for i in range(100):
        m.do_step(i * H, H)
    blob = m.serialize()
    outs = np.array([t["vr"] for t in cls.variables() if t["causality"] == "output" and t["type"] == "Real"],
                    dtype=np.uint32)
    ref = []
    for i in range(100, 300):
        m.do_step(i * H, H)
        ref.append(m.get_real(outs))
    n = cls()
    n.deserialize(blob)
    again = []
    for i in range(100, 300):
        n.do_step(i * H, H)
        again.append(n.get_real(outs))
    assert np.array_equal(np.array(ref), np.array(again))
    with pytest.raises(ValueError, match="serialized state"):
        n.deserialize(blob[:-1])


def test_errors_are_logged_even_without_debug_logging(fmu_name, open_fmu):
    f = open_fmu(fmu_name, log="off")
    with pytest.raises(Exception):
        f.slave.doStep(0.0, H)
    assert f.log and f.log[-1][0] == "ERROR" and f.log[-1][1] == "logStatusError"


def test_logging_on_shows_the_life_cycle_and_off_shows_only_errors(fmu_name, open_fmu):
    """loggingOn at instantiation (fmpy's debug_logging, fmusim --logging-on) turns on the error,
    warning and logEvents categories: instantiation, initialization, restore, reset and
    termination are reported; without it only errors are. logCalls stays off unless named."""
    quiet = open_fmu(fmu_name, log="off")
    quiet.initialize()
    quiet.step(H)
    assert quiet.log == []
    loud = open_fmu(fmu_name, log="error")
    loud.initialize()
    state = loud.slave.getFMUstate()
    loud.step(H)
    loud.slave.setFMUstate(state)
    loud.slave.freeFMUstate(state)
    loud.slave.terminate()
    events = [m for status, cat, m in loud.log if cat == "logEvents"]
    assert all(status == "OK" for status, cat, _ in loud.log if cat == "logEvents")
    assert [e.split(":")[0] for e in events] == ["fmi2Instantiate", "fmi2ExitInitializationMode",
                                                 "fmi2SetFMUstate", "fmi2Terminate"], events
    assert fmu_name in events[0] and "t = 0" in events[1]
    assert not any(cat == "logCalls" for _, cat, _ in loud.log)
    # fmi2SetDebugLogging by category: logEvents off again, logCalls on
    loud.slave.reset()
    n = len(loud.log)
    loud.slave.setDebugLogging(False, ["logEvents"])
    loud.slave.setDebugLogging(True, ["logCalls"])
    loud.initialize()
    assert not any(cat == "logEvents" for _, cat, _ in loud.log[n:])
    assert any(cat == "logCalls" for _, cat, _ in loud.log[n:])


def test_libcosim_loads_and_steps(fmu_name):
    pytest.importorskip("libcosimpy")
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimSlave import CosimLocalSlave

    ex = CosimExecution.from_step_size(step_size=int(H * 1e9))
    idx = ex.add_local_slave(CosimLocalSlave(fmu_path=str(wriggle.fmu_path(fmu_name)), instance_name="x"))
    assert idx == 0
    assert ex.simulate_until(target_time=int(0.01 * 1e9))
    assert ex.status().current_time == int(0.01 * 1e9)


def _final_outputs(fmu_name, step, t_end=0.01):
    cls = model_class(fmu_name)
    outs = np.array([t["vr"] for t in cls.variables() if t["causality"] == "output" and t["type"] == "Real"],
                    dtype=np.uint32)
    m = _exercised_model(fmu_name)
    n = int(round(t_end / step))
    for i in range(n):
        m.do_step(i * step, step)
    assert m.time == pytest.approx(t_end, abs=1e-15)
    return m.get_real(outs)


def test_long_step_is_split_into_internal_steps(fmu_name):
    """A 1 ms communication step is ten internal steps of 0.1 ms: after 0.01 s it agrees with
    0.1 ms communication steps to rounding (1e-9 relative)."""
    np.testing.assert_allclose(_final_outputs(fmu_name, 1e-3), _final_outputs(fmu_name, 1e-4),
                               rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize("h", [2.5e-4, 5e-5])
def test_any_communication_step_size_converges(fmu_name, h):
    """2.5e-4 (three internal steps of 0.083 ms) and 5e-5 (one of 0.05 ms) are both finer
    internally than the 0.1 ms default, so each is at least as close to a 0.01 ms reference
    as the default is, in the largest error relative to each output's size (the fixed-step
    integrators converge). Output by output the errors of two step sizes can differ in sign
    and partly cancel, so the comparison is of the worst output, with slack of 1e-12 for
    outputs the default already gets to rounding."""
    ref = _final_outputs(fmu_name, 1e-5)
    scale = np.maximum(np.abs(ref), 1e-3)
    err_default = np.max(np.abs(_final_outputs(fmu_name, 1e-4) - ref) / scale)
    err = np.max(np.abs(_final_outputs(fmu_name, h) - ref) / scale)
    assert err <= err_default * 1.0001 + 1e-12


def test_log_messages_reach_the_instance_that_sent_them(fmu_name, open_fmu):
    """fmpy's native logger proxy is process-wide; messages are routed by componentEnvironment,
    so with several instances alive each error lands in its own instance's log."""
    a, b, c = open_fmu(fmu_name), open_fmu(fmu_name), open_fmu(fmu_name)
    with pytest.raises(Exception):
        b.slave.doStep(0.0, H)
    assert not a.log and not c.log
    assert b.log and "not allowed in state Instantiated" in b.last_error()


@pytest.mark.slow
@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("t0", [1.5702131859796787e308, 1e300, -1e300])
def test_outputs_read_in_initialization_mode_are_finite_or_refused(fmu_name, version, t0, tmp_path):
    """A start time so large that the controller's w t overflows made every kinematic output
    NaN in Initialization Mode, read with fmi2OK/fmi3OK (found by the FMI 3 call-sequence
    fuzzer, tests/sanitize). Now each getter there gives a finite value or an error with a
    message, and so does leaving Initialization Mode; the FMU never hands out a NaN."""
    from fmpy import extract
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi3 import FMU3Slave

    path = wriggle.fmu_path(fmu_name, version)
    md = read_model_description(str(path))
    kw = dict(guid=md.guid, unzipDirectory=extract(str(path), unzipdir=str(tmp_path / "x")),
              modelIdentifier=md.coSimulation.modelIdentifier, instanceName="init")
    log = []
    if version == 2:
        s = FMU2Slave(**kw)
        s.instantiate(callbacks=None)
        s.setupExperiment(startTime=t0)
        s.enterInitializationMode()
        get = s.getReal
    else:
        s = FMU3Slave(**kw)
        s.instantiate(logMessage=lambda env, status, cat, msg: log.append(msg))
        s.enterInitializationMode(startTime=t0)
        get = s.getFloat64
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type in ("Real", "Float64")]
    refused = 0
    for vr in outs:
        try:
            assert math.isfinite(get([vr])[0]), vr
        except FMICallException:
            refused += 1
            s.reset()
            s.setupExperiment(startTime=t0) if version == 2 else None
            s.enterInitializationMode(**({} if version == 2 else {"startTime": t0}))
    try:
        s.exitInitializationMode()
        assert all(math.isfinite(x) for x in get(outs))
    except FMICallException:
        refused += 1
    if version == 3 and refused:
        assert any("became" in m.decode() and "the state diverged" in m.decode() for m in log if m), log
    s.freeInstance()


def test_a_value_outside_its_range_is_named_with_the_range_as_written_and_a_degrees_hint(open_fmu):
    """The FMU's own message (what any importer shows): the range in its shortest exact digits
    (-6.3, not -6.2999999999999998), and for an angle in rad whether the number fits as degrees."""
    f = open_fmu("FlightController")
    vr = next(v.valueReference for v in f.md.modelVariables if v.name == "wriggle_phase")
    with pytest.raises(Exception):
        f.slave.setReal([vr], [90.0])
    assert f.last_error().endswith("wriggle_phase = 90 is outside its valid range [-6.3, 6.3] rad; 90 looks like "
                                   "degrees: the value is in rad"), f.last_error()
    f = open_fmu("FlightController", instance_name="second")  # (the first is in Error now)
    with pytest.raises(Exception):
        f.slave.setReal([vr], [1000.0])  # not an angle in degrees either: no hint
    assert f.last_error().endswith("wriggle_phase = 1000 is outside its valid range [-6.3, 6.3] rad")
