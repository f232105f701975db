"""The FMI 3.0 versions of the shipped FMUs: the same model classes and variable tables as the
FMI 2.0 ones (fmus/common/fmi3_glue.hpp beside fmi2_glue.hpp), so the same inputs give the same
outputs bit for bit; a model description that fmpy's FMI 3.0 schema accepts and that says what
the FMI 2 one says; the FMI 3.0 co-simulation state machine, checked call by call against a
table written here from the standard; fmusim runs them; and sources/ with its
buildDescription.xml builds a binary that gives the same numbers.
"""
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
import fmpy
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

import wriggle
from conftest import EXERCISE_INPUTS, EXERCISE_PARAMETERS

NAMES = wriggle.available_fmus(3)
STEPS, H = 400, 1e-4


def test_every_fmu_is_shipped_in_both_versions():
    assert NAMES == wriggle.available_fmus(2) and len(NAMES) == 5
    with pytest.raises(FileNotFoundError, match="no FMI 3 FMU named 'Nope'"):
        wriggle.fmu_path("Nope", 3)
    with pytest.raises(ValueError, match="FMI 2 and FMI 3"):
        wriggle.fmu_path("RigidBody", 4)


@pytest.mark.parametrize("name", NAMES)
def test_the_model_description_is_valid_fmi3_and_says_what_the_fmi2_one_says(name):
    md3 = read_model_description(str(wriggle.fmu_path(name, 3)), validate=True)
    md2 = read_model_description(str(wriggle.fmu_path(name, 2)))
    assert md3.fmiVersion == "3.0" and md3.instantiationToken == md2.guid
    assert md3.coSimulation.modelIdentifier == name and md3.coSimulation.canGetAndSetFMUstate
    assert md3.coSimulation.canSerializeFMUstate and md3.generationDateAndTime and not md3.coSimulation.hasEventMode
    de2, de3 = md2.defaultExperiment, md3.defaultExperiment
    assert (de3.startTime, de3.stopTime, de3.stepSize, de3.tolerance) == (de2.startTime, de2.stopTime, de2.stepSize,
                                                                          de2.tolerance)
    v2 = {v.name: v for v in md2.modelVariables}
    v3 = {v.name: v for v in md3.modelVariables}
    assert set(v3) == set(v2) | {"time"} and v3["time"].causality == "independent"
    assert v3["time"].valueReference not in {v.valueReference for v in md2.modelVariables}
    kinds = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "Enumeration": "Enumeration"}
    for n, a in v2.items():
        b = v3[n]
        assert (b.valueReference, b.causality, b.variability, b.type) == (a.valueReference, a.causality,
                                                                         a.variability, kinds[a.type]), n
        assert (b.start, b.unit, b.min, b.max) == (a.start, a.unit, a.min, a.max), n
    # outputs and their direct feedthrough, by value reference in FMI 3 (by index in FMI 2)
    deps2 = {u.variable.name: sorted(d.name for d in (u.dependencies or [])) for u in md2.outputs}
    deps3 = {u.variable.name: sorted(d.name for d in (u.dependencies or [])) for u in md3.outputs}
    assert deps3 == deps2 and deps3
    # the named values of the Integer choices travel in <Annotations> as in <VendorAnnotations>
    from wriggle.orchestrator.system import read_choices

    assert read_choices(wriggle.fmu_path(name, 3)) == read_choices(wriggle.fmu_path(name, 2))


def _slaves(name, tmp_path):
    out = []
    for version, cls in ((2, FMU2Slave), (3, FMU3Slave)):
        path = wriggle.fmu_path(name, version)
        md = read_model_description(str(path))
        d = extract(str(path), unzipdir=str(tmp_path / f"v{version}"))
        s = cls(guid=md.guid, unzipDirectory=d, modelIdentifier=name, instanceName="x")
        out.append((s, {v.name: v for v in md.modelVariables}, version))
    return out


@pytest.mark.parametrize("name", NAMES)
def test_fmi2_and_fmi3_step_bit_for_bit_alike(name, tmp_path):
    """The exercise parameters of the FMI-layer tests and their inputs, swinging (x (1 + 0.5 sin)),
    400 steps of 0.1 ms, every Real output each step: identical, and moving (so that the
    comparison can fail)."""
    rows = {}
    for s, var, version in _slaves(name, tmp_path):
        outs = sorted(n for n, v in var.items() if v.causality == "output" and v.type in ("Real", "Float64"))
        vr = [var[n].valueReference for n in outs]
        s.instantiate()
        if version == 2:
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
        else:
            s.enterInitializationMode(startTime=0.0)
        put = s.setReal if version == 2 else s.setFloat64
        for n, value in {**EXERCISE_PARAMETERS.get(name, {}), **EXERCISE_INPUTS.get(name, {})}.items():
            put([var[n].valueReference], [value])
        s.exitInitializationMode()
        get = s.getReal if version == 2 else s.getFloat64
        data = [get(vr)]
        inputs = EXERCISE_INPUTS.get(name, {})
        for k in range(STEPS):
            for n, value in inputs.items():
                put([var[n].valueReference], [value * (1 + 0.5 * np.sin(k / 20))])
            s.doStep(k * H, H)
            data.append(get(vr))
        if version == 3:
            assert s.getFloat64([var["time"].valueReference]) == [pytest.approx(STEPS * H, abs=1e-15)]
        s.terminate()
        s.freeInstance()
        rows[version] = (outs, np.array(data))
    assert rows[2][0] == rows[3][0]
    assert np.array_equal(rows[2][1], rows[3][1])
    assert np.count_nonzero(np.ptp(rows[3][1], axis=0)) >= 3  # several outputs move


# ---------------------------------------------------------------- the state machine

# FMI 3.0 (sec. 4.2, co-simulation without event mode): for each state, the calls that are
# allowed. Written here from the standard's state machine, not from the glue's tables.
STATES = ["Instantiated", "InitializationMode", "StepMode", "Terminated", "Error"]
ALLOWED = {
    "enterInitializationMode": {"Instantiated"},
    "exitInitializationMode": {"InitializationMode"},
    "doStep": {"StepMode"},
    "terminate": {"StepMode"},
    "getFloat64": {"InitializationMode", "StepMode", "Terminated", "Error"},
    "setFloat64": {"Instantiated", "InitializationMode", "StepMode"},
    "getFMUState": {"Instantiated", "InitializationMode", "StepMode", "Terminated"},
    "reset": set(STATES),
    "enterEventMode": set(),  # no event mode: refused everywhere
    "enterStepMode": set(),
}


def _reach(s, state, var):
    """A fresh instance brought to ``state`` by legal calls (Error: by an illegal one)."""
    s.instantiate(logMessage=lambda *a: None)
    if state == "Instantiated":
        return
    if state == "Error":
        with pytest.raises(FMICallException):
            s.doStep(0.0, H)  # DoStep before initialization
        return
    s.enterInitializationMode(startTime=0.0)
    if state == "InitializationMode":
        return
    s.exitInitializationMode()
    if state == "StepMode":
        return
    s.terminate()


def _call(s, what, var):
    x = var["torque_x"].valueReference
    return {
        "enterInitializationMode": lambda: s.enterInitializationMode(startTime=0.0),
        "exitInitializationMode": s.exitInitializationMode,
        "doStep": lambda: s.doStep(0.0, H),
        "terminate": s.terminate,
        "getFloat64": lambda: s.getFloat64([x]),
        "setFloat64": lambda: s.setFloat64([x], [1e-9]),
        "getFMUState": lambda: s.freeFMUState(s.getFMUState()),
        "reset": s.reset,
        "enterEventMode": s.enterEventMode,
        "enterStepMode": s.enterStepMode,
    }[what]


@pytest.mark.parametrize("state", STATES)
def test_every_call_in_every_state_is_allowed_or_refused_as_the_standard_says(state, tmp_path):
    path = wriggle.fmu_path("RigidBody", 3)
    md = read_model_description(str(path))
    d = extract(str(path), unzipdir=str(tmp_path / "x"))
    var = {v.name: v for v in md.modelVariables}
    seen = {}
    for what, allowed in ALLOWED.items():
        s = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="RigidBody", instanceName="sm")
        _reach(s, state, var)
        try:
            _call(s, what, var)()
            seen[what] = True
        except FMICallException:
            seen[what] = False
        s.freeInstance()
    assert seen == {w: state in a for w, a in ALLOWED.items()}


def test_refusals_name_the_call_the_state_and_the_states_that_allow_it(tmp_path):
    path = wriggle.fmu_path("RigidBody", 3)
    md = read_model_description(str(path))
    d = extract(str(path), unzipdir=str(tmp_path / "x"))
    log = []
    s = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="RigidBody", instanceName="sm")
    s.instantiate(logMessage=lambda env, status, cat, msg: log.append((status, cat.decode(), msg.decode())))
    with pytest.raises(FMICallException):
        s.doStep(0.0, H)
    assert log == [(3, "logStatusError", "fmi3DoStep: not allowed in state Instantiated (allowed in: StepMode)")]
    s.reset()
    with pytest.raises(FMICallException):
        s.setFloat64([var := md.modelVariables[-1].valueReference + 999], [0.0])
    assert log[-1][1] == "logStatusError" and str(var) in log[-1][2]
    s.freeInstance()
    # a wrong instantiation token and event mode are refused at instantiation, with a message
    bad = FMU3Slave(guid="{0}", unzipDirectory=d, modelIdentifier="RigidBody", instanceName="t")
    with pytest.raises(Exception, match="Failed to instantiate"):
        bad.instantiate(logMessage=lambda env, status, cat, msg: log.append(msg.decode()))
    assert "instantiationToken {0} does not match" in log[-1]
    ev = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="RigidBody", instanceName="e")
    with pytest.raises(Exception, match="Failed to instantiate"):
        ev.instantiate(eventModeUsed=True, logMessage=lambda env, status, cat, msg: log.append(msg.decode()))
    assert "no event mode" in log[-1]


def test_a_serialized_state_continues_bit_for_bit(tmp_path):
    path = wriggle.fmu_path("RigidBody", 3)
    md = read_model_description(str(path))
    d = extract(str(path), unzipdir=str(tmp_path / "x"))
    var = {v.name: v for v in md.modelVariables}
    vr = [var[n].valueReference for n in ("roll", "pitch", "yaw", "pos_z")]

    def started():
        s = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="RigidBody", instanceName="s")
        s.instantiate()
        s.enterInitializationMode(startTime=0.0)
        for n, value in EXERCISE_INPUTS["RigidBody"].items():
            s.setFloat64([var[n].valueReference], [value])
        s.exitInitializationMode()
        return s

    a = started()
    for k in range(100):
        a.doStep(k * H, H)
    blob = a.serializeFMUState(a.getFMUState())
    for k in range(100, 200):
        a.doStep(k * H, H)
    expected = a.getFloat64(vr)
    b = started()
    b.setFMUState(b.deserializeFMUState(blob))
    for k in range(100, 200):
        b.doStep(k * H, H)
    assert b.getFloat64(vr) == expected and expected != started().getFloat64(vr)


# ---------------------------------------------------------------- other importers, other builds

def _fmusim():
    from wriggle.orchestrator import crosscheck as cc

    fmusim = cc.find_fmusim()
    if fmusim is None:
        if os.environ.get("WRIGGLE_ALLOW_NO_FMUSIM"):
            pytest.skip("fmusim not built (../shared/tools/fmusim/build.sh)")
        pytest.fail("fmusim not found: make test builds it from ../shared/tools/fmusim")
    return fmusim


@pytest.mark.slow
@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("with_starts", [False, True], ids=["default", "start-values"])
def test_fmusim_and_fmpy_agree_on_every_fmu_of_both_versions(name, version, with_starts, tmp_path):
    """fmusim (the Modelica Association's reference simulator) and fmpy, each with the FMU's
    default experiment, as it is or with the exercise start values (parameters, and inputs
    held at a value): every output column agrees to 1e-12 of its range. fmusim writes 17
    significant digits, so its numbers are the FMU's to the last bit or two; a column that
    differs means the two importers drove the FMU differently."""
    fmusim = _fmusim()
    path = wriggle.fmu_path(name, version)
    md = read_model_description(str(path))
    starts = {**EXERCISE_PARAMETERS.get(name, {}), **EXERCISE_INPUTS.get(name, {})} if with_starts else {}
    out = tmp_path / "out.csv"
    cmd = [str(fmusim), "--interface-type", "cs", "--output-file", str(out)]
    for k, v in starts.items():
        cmd += ["--start-value", k, repr(float(v))]
    p = subprocess.run(cmd + [str(path)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    header = out.read_text().splitlines()[0].replace('"', "").split(",")
    data = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    de = md.defaultExperiment
    start, stop, step = float(de.startTime), float(de.stopTime), float(de.stepSize)
    assert data.shape[0] == round((stop - start) / step) + 1
    outs = [c for c in header[1:] if c in {v.name for v in md.modelVariables if v.causality == "output"}]
    assert outs, header
    ref = fmpy.simulate_fmu(str(path), start_time=start, stop_time=stop, step_size=step, output_interval=step,
                            start_values=starts, output=outs)
    assert len(ref) == data.shape[0]
    for c in outs:
        a, b = data[:, header.index(c)], ref[c].astype(float)
        span = max(np.ptp(b), np.max(np.abs(b)), 1e-300)
        assert np.max(np.abs(a - b)) <= 1e-12 * span, c
    if with_starts:  # the start values reached the FMU in both importers: the outputs are not the defaults'
        base = fmpy.simulate_fmu(str(path), start_time=start, stop_time=stop, step_size=step, output_interval=step,
                                 output=outs)
        assert any(not np.array_equal(base[c], ref[c]) for c in outs)


@pytest.mark.slow
def test_an_fmi3_fmu_built_from_its_sources_gives_the_shipped_numbers(tmp_path):
    """fmpy's build_platform_binary reads sources/buildDescription.xml (C++17, its SourceFiles)
    and compiles with CMake and this machine's compiler; the binaries removed first."""
    from fmpy.build import build_platform_binary
    from fmpy import simulate_fmu

    os.environ["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"  # the venv's cmake
    name = "RigidBody"
    d = tmp_path / "src"
    with zipfile.ZipFile(wriggle.fmu_path(name, 3)) as z:
        z.extractall(d)
    shutil.rmtree(d / "binaries")
    (tmp_path / "build").mkdir()
    build_platform_binary(d, build_dir=tmp_path / "build")
    assert (d / "binaries" / "x86_64-linux" / f"{name}.so").is_file()
    md = read_model_description(str(wriggle.fmu_path(name, 3)))
    outs = [v.name for v in md.modelVariables if v.causality == "output"]
    inputs = np.array([(0.0, 2e-7, 9e-4), (1.0, 2e-7, 9e-4)], dtype=[("time", float), ("torque_x", float),
                                                                    ("force_z", float)])
    kw = dict(stop_time=0.05, output_interval=1e-4, output=outs, input=inputs)
    shipped = simulate_fmu(str(wriggle.fmu_path(name, 3)), **kw)
    rebuilt = simulate_fmu(str(d), **kw)
    assert np.ptp(shipped["roll"]) > 0
    for o in outs:
        assert np.array_equal(shipped[o], rebuilt[o]), o


# ---------------------------------------------------------------- the orchestrator

@pytest.mark.slow
@pytest.mark.parametrize("name", ["flight", "heading-quasi-steady"])
def test_a_system_of_fmi3_fmus_or_of_both_versions_gives_the_fmi2_numbers_bit_for_bit(name):
    """Every component FMI 3, or only the body (a mixed system), through both step loops: the
    FMI 2 system's rows bit for bit, over a window where the body turns (asserted)."""
    from oracles import run
    from wriggle.systems import shipped
    from wriggle.systems import use_fmi_version

    def system(version, only=None):
        s = shipped(name) if version == 2 else shipped(name, 3) if only is None else use_fmi_version(
            shipped(name), 3, only)
        s.set("controller.wriggle_start_time", 0.05)
        return s

    ref = run(system(2), stop_time=0.3, progress=False)
    roll, yaw = ref["rigid_body.roll"], ref["rigid_body.yaw"]
    assert np.ptp(roll) > 1e-3 and np.ptp(yaw) > 1e-5  # the wriggle acts in the compared window
    for s in (system(3), system(3, ["rigid_body"]), system(3, ["controller", "wing_aero"])):
        versions = {c.md.fmiVersion for c in s.components.values()}
        for engine in ("kernel", "python"):
            r = run(s, stop_time=0.3, progress=False, engine=engine)
            assert r.completed and r.columns == ref.columns
            assert np.array_equal(r.data, ref.data), (sorted(versions), engine)


def test_fmi3_components_save_restore_set_and_get_through_the_master():
    from wriggle.orchestrator import Master
    from wriggle.systems import shipped

    s = shipped("flight", 3)
    s.set("controller.wriggle_start_time", 0.01)
    full = Master(s, stop_time=0.04)
    ref = full.run(progress=False)
    full.close()
    a = Master(s, stop_time=0.02)
    a.run(progress=False)
    blobs = a.save_state()
    a.close()
    b = Master(s, start_time=0.02, stop_time=0.04)
    b.initialize()
    b.restore_state(blobs)
    r = b.run(progress=False)
    b.close()
    assert np.array_equal(r.data, ref.data[200:])
    m = Master(s, stop_time=0.01)
    m.start()
    assert m.get("controller.mode") == s.value("controller.mode") and isinstance(m.get("controller.mode"), int)
    assert m.get("rigid_body.m") == pytest.approx(s.value("rigid_body.m"))
    m.set("controller.kp_attitude", 2 * m.get("controller.kp_attitude"))
    m.close()


def test_the_command_line_runs_fmi3_and_names_both_versions(tmp_path):
    from wriggle.cli import main

    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    assert main(["run", "flight", "--stop-time", "0.05", "--quiet", "--out", str(a)]) == 0
    assert main(["run", "flight", "--fmi", "3", "--stop-time", "0.05", "--quiet", "--out", str(b)]) == 0
    assert a.read_bytes() == b.read_bytes()
    c = tmp_path / "c.csv"
    assert main(["run", "flight", "--swap", "rigid_body=fmi3/RigidBody", "--stop-time", "0.05", "--quiet",
                 "--out", str(c)]) == 0
    assert c.read_bytes() == a.read_bytes()
    p = subprocess.run([sys.executable, "-m", "wriggle.cli", "fmus"], capture_output=True, text=True)
    assert p.returncode == 0 and "fmi3/RigidBody" in p.stdout and " 3.0 " in p.stdout and " 2.0 " in p.stdout
    p = subprocess.run([sys.executable, "-m", "wriggle.cli", "run", "flight", "--swap", "rigid_body=fmi3/Nope"],
                       capture_output=True, text=True)
    assert p.returncode != 0 and "fmi3/Nope" in p.stderr and "fmi3/RigidBody" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


# ---------------------------------------------------------------- hostile calls

def test_bad_values_handles_and_states_are_refused_through_the_logger(tmp_path):
    """NaN and out-of-range inputs, a wrong nValues, a handle of another instance freed, and a
    serialized state damaged or of another model: fmi3Error with a message, never a crash."""
    import ctypes

    made = []

    def start(name):
        path = wriggle.fmu_path(name, 3)
        md = read_model_description(str(path))
        made.append(name)  # an extracted copy each (overwriting a loaded library would break it)
        d = extract(str(path), unzipdir=str(tmp_path / f"{name}{len(made)}"))
        log = []
        s = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=name, instanceName=name)
        s.instantiate(logMessage=lambda env, status, cat, msg: log.append(msg.decode()))
        s.enterInitializationMode(startTime=0.0)
        s.exitInitializationMode()
        return s, {v.name: v.valueReference for v in md.modelVariables}, log

    s, vr, log = start("RigidBody")
    with pytest.raises(FMICallException):
        s.setFloat64([vr["torque_x"]], [float("nan")])
    assert "torque_x" in log[-1] and "nan" in log[-1].lower()
    s.reset()
    s.enterInitializationMode(startTime=0.0)
    with pytest.raises(FMICallException):
        s.setFloat64([vr["m"]], [-1.0])  # a mass below its minimum
    assert "m" in log[-1]
    s.reset()
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()
    vrs = (ctypes.c_uint32 * 1)(vr["roll"])
    out = (ctypes.c_double * 2)()
    with pytest.raises(FMICallException):
        s.fmi3GetFloat64(s.component, vrs, 1, out, 2)  # two values for one scalar
    assert "nValues 2" in log[-1]
    s.reset()
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()
    blob = bytearray(s.serializeFMUState(s.getFMUState()))
    blob[len(blob) // 2] ^= 0xFF
    with pytest.raises(FMICallException):
        s.deserializeFMUState(bytes(blob))
    assert "serialized state" in log[-1] or "checksum" in log[-1]
    s.reset()
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()
    w, _, wlog = start("WingAeroStrokeAveraged")
    other = w.serializeFMUState(w.getFMUState())
    with pytest.raises(FMICallException):
        s.deserializeFMUState(other)  # another model's state
    assert log[-1]
    # a freed instance's handle and a pointer that was never one, used through a live instance's
    # library, are refused and reported through the live instance's logger
    t, _, tlog = start("WingAeroStrokeAveraged")
    dead = w.component
    w.fmi3FreeInstance(dead)  # freed, its library still loaded
    w.component = None
    with pytest.raises(FMICallException):
        t.fmi3Terminate(dead)
    assert "is not a live WingAeroStrokeAveraged instance" in tlog[-1]
    bogus = ctypes.create_string_buffer(256)
    with pytest.raises(FMICallException):
        t.fmi3DoStep(ctypes.cast(bogus, ctypes.c_void_p), 0.0, 1e-4, True, None, None, None, None)
    assert "is not a live WingAeroStrokeAveraged instance" in tlog[-1]
    t.freeInstance()
    s.freeInstance()
