"""The orchestrator (python/orchestrator): shipped systems from Python and the CLI, SSP round
trips, swapping, the algebraic-loop check, and a
corpus of bad input that must each give a one-line error and a non-zero exit."""
import math
import subprocess
import sys
import zipfile

import numpy as np
import pytest

import wriggle
from wriggle.orchestrator import SHIPPED, System, WriggleError, load, run, shipped, write_ssd, write_ssp
from wriggle.orchestrator.master import execution_order

DEG = math.pi / 180


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "wriggle.cli", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=600)


# ---------------------------------------------------------------- shipped systems

@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_system_runs_from_python_with_documented_columns(name, tmp_path):
    s = shipped(name)
    assert set(s.components) <= {"controller", "wing_aero", "rigid_body", "sensors"}  # the instance names
    out = tmp_path / f"{name}.csv"
    r = run(s, stop_time=0.05, csv=out, progress=False)
    assert r.completed and r.rows == 501
    header = out.read_text().splitlines()[0].split(",")
    assert header[0] == "time"
    assert all(h.partition(".")[0] in s.components and h.partition(".")[2] for h in header[1:])
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape == (501, len(header))
    assert np.all(np.isfinite(data))
    np.testing.assert_allclose(data[:, 0], np.arange(501) * 1e-4, atol=1e-15)


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_system_runs_from_the_cli(name, tmp_path):
    out = tmp_path / "r.csv"
    p = cli("run", name, "--stop-time", "0.02", "--out", str(out), "--quiet")
    assert p.returncode == 0, p.stderr
    assert out.is_file() and f"{name}: 200 steps" in p.stdout


def test_results_csv_reads_in_fmpy(tmp_path):
    from fmpy.util import read_csv

    out = tmp_path / "r.csv"
    run(shipped("stroke-averaged"), stop_time=0.01, csv=out, progress=False)
    table = read_csv(str(out))
    assert "rigid_body.roll" in table.dtype.names and len(table) == 101


def test_kinematics_system_turns_at_the_kinematic_rate():
    """Through controller (torque mode) and RigidBody at 0.1 ms: within 0.5 % of the
    second-order rate -(1/2) A^2 (2 pi F) for 1000 deg/s at 120 Hz (1.33 deg amplitude)."""
    r = run(shipped("kinematics"), progress=False)
    W, F = 1000 * DEG, 120.0
    A = W / (2 * math.pi * F)
    assert r.summary["mean_yaw_rate"] == pytest.approx(-0.5 * A * A * 2 * math.pi * F, rel=0.005)


def test_gauss_seidel_and_jacobi_both_run_and_differ_only_slightly():
    a = run(shipped("stroke-averaged"), stop_time=0.2, progress=False, variables=["rigid_body.roll"])
    b = run(shipped("stroke-averaged"), stop_time=0.2, progress=False, variables=["rigid_body.roll"],
            algorithm="jacobi")
    assert not np.array_equal(a.data, b.data)
    np.testing.assert_allclose(a.data, b.data, atol=0.02 * np.max(np.abs(a.data)))


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
@pytest.mark.parametrize("name", ["flight", "stroke-averaged"])
def test_compiled_kernel_and_python_loop_are_identical(name, algorithm):
    """The C++ step loop makes the Python loop's calls in the Python loop's order: bit for bit."""
    a = run(shipped(name), stop_time=0.2, progress=False, engine="python", algorithm=algorithm, output_interval=3e-4)
    b = run(shipped(name), stop_time=0.2, progress=False, engine="kernel", algorithm=algorithm, output_interval=3e-4)
    assert a.data.shape == b.data.shape == (667, len(a.columns))
    assert np.array_equal(a.time, b.time) and np.array_equal(a.data, b.data)
    assert a.summary == b.summary


@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_failure_mid_run_keeps_the_rows_and_says_where(tmp_path, engine):
    s = shipped("kinematics")
    s.set("rigid_body.J1", 1e-15)
    s.set("rigid_body.J2", 1e-15)
    s.set("rigid_body.J3", 1e-15)
    s.set("controller.wriggle_torque_amplitude", 1e-3)
    s.set("controller.wriggle_start_time", 0.2)  # the body spins up beyond any range from 0.2 s
    out = tmp_path / "r.csv"
    r = run(s, stop_time=0.5, csv=out, progress=False, engine=engine)
    assert not r.completed
    # the component that refused is named first: the controller, handed an absurd body rate
    assert r.error.startswith("controller failed at t = 0.200") and "omega_x" in r.error
    assert "outside its valid range" in r.error
    assert r.csv == tmp_path / "r.partial.csv" and not out.exists()  # only a complete run writes r.csv
    lines = r.csv.read_text().splitlines()
    assert len(lines) == r.rows + 1 and 2000 <= r.rows < 2010
    assert all(len(line.split(",")) == len(lines[0].split(",")) for line in lines)
    p = cli("run", "kinematics", "--set", "rigid_body.J1=1e-15", "--set", "rigid_body.J2=1e-15",
            "--set", "rigid_body.J3=1e-15", "--set", "controller.wriggle_torque_amplitude=1e-3",
            "--set", "controller.wriggle_start_time=0.2", "--out", str(tmp_path / "c.csv"), "--quiet")
    _one_line_error(p, "run stopped:", "failed at t = 0.200", "rows up to there are in")
    assert all(len(line.split(",")) == len(lines[0].split(",")) for line in lines)


# ---------------------------------------------------------------- SSP

def test_ssp_round_trip_keeps_the_system(tmp_path):
    s = shipped("flight")
    s.set("controller.wriggle_frequency", 12.5)
    ssp = write_ssp(s, tmp_path / "flight.ssp")
    with zipfile.ZipFile(ssp) as z:
        assert {"SystemStructure.ssd", "resources/FlightController.fmu"} <= set(z.namelist())
    back = load(ssp, workdir=tmp_path / "x")
    assert list(back.components) == list(s.components)
    assert back.connections == s.connections
    assert back.parameters["controller"]["wriggle_frequency"] == 12.5
    assert back.parameters == s.parameters
    assert (back.start_time, back.stop_time, back.step) == (s.start_time, s.stop_time, s.step)
    ssd = write_ssd(s, tmp_path / "d" / "system.ssd", fmu_dir=tmp_path / "d" / "resources")
    again = load(ssd)
    a = run(again, stop_time=0.01, progress=False)
    b = run(s, stop_time=0.01, progress=False)
    np.testing.assert_array_equal(a.data, b.data)


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_written_ssds_are_valid_ssp_and_read_back_whole(name, tmp_path):
    """Every shipped system as written is valid against the SSP 1.0 schema that fmpy ships
    (SystemStructureDescription.xsd: element and attribute names, required attributes, the
    connector kinds and types), and reads back with its name, description, components and
    their FMUs, connections in order, every parameter value bit for bit, the default
    experiment, and its derivation rules and pinned values."""
    from pathlib import Path

    import fmpy
    from lxml import etree

    s = shipped(name)
    if "rigid_body" in s.components:
        s.set("rigid_body.r_w_z", 6.5e-3)  # a derivation source, and a value pinned by --set
    schema = etree.XMLSchema(etree.parse(str(Path(fmpy.__file__).parent / "ssp" / "schema" /
                                             "SystemStructureDescription.xsd")))
    ssd = write_ssd(s, tmp_path / "s.ssd", fmu_dir=tmp_path / "resources")
    doc = etree.parse(str(ssd))
    assert schema.validate(doc), [str(e) for e in schema.error_log]
    root = doc.getroot()
    assert root.get("version") == "1.0" and root.get("name") == s.name
    # what the schema leaves open: each component an FMU, with every input and output (and
    # nothing else) as a connector of its kind and type; the inline parameter sets valid
    # against their own schema, SystemStructureParameterValues.xsd
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
    for el in root.iterfind(".//ssd:Component", ns):
        comp = s.components[el.get("name")]
        assert el.get("type") == "application/x-fmu-sharedlibrary"
        got = [(k.get("name"), k.get("kind"), etree.QName(k[0]).localname) for k in el.iterfind(".//ssd:Connector", ns)]
        assert got == [(v.name, v.causality, v.type) for v in comp.md.modelVariables
                       if v.causality in ("input", "output")], el.get("name")
    ssv_schema = etree.XMLSchema(etree.parse(str(Path(fmpy.__file__).parent / "ssp" / "schema" /
                                                 "SystemStructureParameterValues.xsd")))
    sets = list(root.iterfind(".//ssv:ParameterSet", ns))
    assert len(sets) == sum(1 for p in s.parameters.values() if p)
    for pset in sets:
        assert ssv_schema.validate(etree.ElementTree(pset)), [str(e) for e in ssv_schema.error_log]
    back = load(ssd)
    assert (back.name, back.description) == (s.name, s.description)
    assert list(back.components) == list(s.components)
    assert [c.fmu.name for c in back.components.values()] == [c.fmu.name for c in s.components.values()]
    assert back.connections == s.connections
    assert back.parameters == s.parameters
    assert all(type(back.parameters[i][k]) is type(v) for i, p in s.parameters.items() for k, v in p.items())
    assert (back.start_time, back.stop_time, back.step) == (s.start_time, s.stop_time, s.step)
    assert back.derived == s.derived and back.pinned == s.pinned


HAND_SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations" version="1.0" NAME_ATTR>
  <ssd:System name="from-another-tool" DESCRIPTION_ATTR>
    <ssd:Elements>
      <ssd:Component name="body" source="SOURCE" type="application/x-fmu-sharedlibrary">
        <ssd:ParameterBindings><ssd:ParameterBinding source="params/body.ssv"/></ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0.5" stopTime="0.9">
    <ssd:Annotations><ssc:Annotation type="com.opensimulationplatform">
      <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="0.0002"/></osp:Algorithm>
    </ssc:Annotation></ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""
HAND_SSV = """<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="p">
  <ssv:Parameters>
    <ssv:Parameter name="m"><ssv:Real value="9e-05"/></ssv:Parameter>
    <ssv:Parameter name="disturbance_seed"><ssv:Integer value="7"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>
"""


@pytest.mark.parametrize("source,named", [("resources/RigidBody.fmu", True), ("resources\\RigidBody.fmu", False)])
def test_an_ssd_written_by_another_tool_reads_as_written(tmp_path, source, named):
    """An SSD as another tool writes it, not by our writer: the name on the root or only on the
    System, a Windows-style source path, a parameter file beside it, and a default experiment
    that does not start at 0 with libcosim's step annotation. Every value arrives."""
    import shutil

    (tmp_path / "resources").mkdir()
    shutil.copy(wriggle.fmu_path("RigidBody"), tmp_path / "resources" / "RigidBody.fmu")
    (tmp_path / "params").mkdir()
    (tmp_path / "params" / "body.ssv").write_text(HAND_SSV)
    text = HAND_SSD.replace("SOURCE", source).replace("NAME_ATTR", 'name="hand"' if named else "")
    text = text.replace("DESCRIPTION_ATTR", 'description="a body alone"' if named else "")
    (tmp_path / "hand.ssd").write_text(text)
    s = load(tmp_path / "hand.ssd")
    assert s.name == ("hand" if named else "from-another-tool")
    assert s.description == ("a body alone" if named else "")
    assert (s.start_time, s.stop_time, s.step) == (0.5, 0.9, 2e-4)
    assert list(s.components) == ["body"] and s.components["body"].fmu == tmp_path / "resources" / "RigidBody.fmu"
    assert s.parameters["body"] == {"m": 9e-05, "disturbance_seed": 7}
    assert type(s.parameters["body"]["disturbance_seed"]) is int
    r = run(s, progress=False)  # its own experiment: 0.5 .. 0.9 s at 0.2 ms
    assert r.time[0] == 0.5 and r.time[-1] == pytest.approx(0.9) and r.steps == 2000  # 0.4 s of 0.2 ms


@pytest.mark.parametrize("bad", ["http://example.org/RigidBody.fmu", "file:///tmp/RigidBody.fmu", "",
                                 "../RigidBody.fmu", "/abs/RigidBody.fmu"])
def test_an_ssd_source_outside_its_folder_is_refused(tmp_path, bad):
    text = HAND_SSD.replace("SOURCE", bad).replace("NAME_ATTR", "").replace("DESCRIPTION_ATTR", "")
    text = text.replace('<ssd:ParameterBindings><ssd:ParameterBinding source="params/body.ssv"/></ssd:ParameterBindings>',
                        "")
    (tmp_path / "bad.ssd").write_text(text)
    with pytest.raises(WriggleError, match="component body|lacks its name or source"):
        load(tmp_path / "bad.ssd")


def test_zip_members_escaping_the_folder_are_refused(tmp_path):
    bad = tmp_path / "evil.ssp"
    with zipfile.ZipFile(bad, "w") as z:
        z.writestr("SystemStructure.ssd", "<x/>")
        z.writestr("../../escaped.txt", "no")
    with pytest.raises(WriggleError, match="outside the target folder"):
        load(bad, workdir=tmp_path / "w")
    assert not (tmp_path / "escaped.txt").exists()


# ---------------------------------------------------------------- swapping and loops

def test_swap_quasi_steady_for_stroke_averaged_in_flight():
    s = shipped("flight")
    s.swap("wing_aero", wriggle.fmu_path("WingAeroStrokeAveraged"))
    r = run(s, stop_time=0.3, progress=False, variables=["rigid_body.pos_z", "wing_aero.force_z"])
    assert r.completed
    assert abs(r["rigid_body.pos_z"][-1]) < 1e-3


def test_swap_to_an_fmu_lacking_ports_lists_missing_and_offered():
    s = shipped("flight")
    with pytest.raises(WriggleError) as e:
        s.swap("wing_aero", wriggle.fmu_path("RigidBody"))
    msg = str(e.value)
    assert "lacks the connected port(s)" in msg and "Phi_delta" in msg.split("it offers:")[0]
    assert "force_x" in msg.split("it offers:")[1]


def test_algebraic_loop_is_reported_by_name():
    sa = wriggle.fmu_path("WingAeroStrokeAveraged")
    s = System("loop").add("a", sa).add("b", sa)
    s.connect("a", "force_z", "b", "Phi")
    s.connect("b", "force_z", "a", "Phi")
    with pytest.raises(WriggleError, match=r"algebraic loop: (a|b)\.force_z => (b|a) -> (b|a)\.force_z => (a|b) \("):
        execution_order(s)


def test_execution_order_puts_feedthrough_after_its_source():
    order = execution_order(shipped("flight"))
    assert order.index("controller") < order.index("wing_aero")


# ---------------------------------------------------------------- cross-tool validation

# ---------------------------------------------------------------- bad input

def _one_line_error(p, *fragments):
    assert p.returncode != 0
    err = p.stderr.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("wriggle: error:"), p.stderr
    assert "Traceback" not in p.stderr
    for f in fragments:
        assert f in err[0], err[0]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    (d / "notzip.ssp").write_text("plain text")
    (d / "r.csv").write_text("time,rigid_body.yaw,rigid_body.roll,rigid_body.pitch\n0,0,0,0\n0.1,0.1,0,0\n")
    good = write_ssd(shipped("stroke-averaged"), d / "sys" / "good.ssd", fmu_dir=d / "sys" / "resources")
    text = good.read_text()
    variants = {
        "unknown_instance.ssd": text.replace('startElement="controller"', 'startElement="controler"', 1),
        "unknown_variable.ssd": text.replace('startConnector="phi_left"', 'startConnector="phi_lft"', 1),
        "output_to_output.ssd": text.replace('endElement="rigid_body" endConnector="force_x"',
                                             'endElement="rigid_body" endConnector="roll"', 1),
        "duplicate.ssd": text.replace('name="wing_aero"', 'name="rigid_body"', 1),
        "missing_fmu.ssd": text.replace("RigidBody.fmu", "NoSuch.fmu"),
    }
    variants["type_mismatch.ssd"] = text.replace('startElement="controller" startConnector="phi_left"',
                                                 'startElement="controller" startConnector="saturated"', 1)
    variants["corrupt_fmu.ssd"] = text.replace("resources/RigidBody.fmu", "resources/Corrupt.fmu")
    variants["wrong_guid.ssd"] = text.replace("resources/RigidBody.fmu", "resources/WrongGuid.fmu")
    for name, t in variants.items():
        assert t != text, name
        (d / "sys" / name).write_text(t)
    (d / "sys" / "resources" / "Corrupt.fmu").write_bytes(b"PK\x03\x04 this is not an FMU")
    # an FMU whose modelDescription.xml claims another GUID than its binary
    with zipfile.ZipFile(wriggle.fmu_path("RigidBody")) as src, \
            zipfile.ZipFile(d / "sys" / "resources" / "WrongGuid.fmu", "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                import re

                data = re.sub(rb'guid="\{[0-9a-f-]+\}"', b'guid="{00000000-1111-2222-3333-444444444444}"', data)
            dst.writestr(item, data)
    return d


@pytest.mark.parametrize("args,fragments", [
    (["run", "no/such/system.ssp"], ["system file not found"]),
    (["run", "NOTZIP"], ["neither an .ssd file nor a zip archive"]),
    (["run", "flight", "--set", "controler.x=1"], ["unknown instance 'controler'", "controller, wing_aero"]),
    (["run", "flight", "--set", "controller.wrigle_frequency=1"], ["has no variable 'wrigle_frequency'"]),
    (["run", "flight", "--set", "controller.wriggle_frequency=fast"], ["not a valid Real value"]),
    (["run", "flight", "--set", "rigid_body.roll=1"], ["a output cannot be set"]),
    (["run", "flight", "--swap", "wing=X.fmu"], ["FMU file not found"]),
    (["run", "flight", "--swap", "nobody=RB"], ["unknown instance 'nobody'"]),
    (["run", "flight", "--step", "0"], ["step size must be positive"]),
    (["run", "flight", "--step=-1e-4"], ["step size must be positive"]),
    (["run", "flight", "--stop-time=-1"], ["is before start time"]),
    (["run", "SYS/unknown_instance.ssd"], ["unknown instance 'controler'"]),
    (["run", "SYS/unknown_variable.ssd"], ["has no output 'phi_lft'"]),
    (["run", "SYS/output_to_output.ssd"], ["output-to-output"]),
    (["run", "SYS/duplicate.ssd"], ["duplicate instance name 'rigid_body'"]),
    (["run", "SYS/missing_fmu.ssd"], ["FMU file not found"]),
    (["run", "SYS/type_mismatch.ssd"], ["type mismatch, Boolean to Real"]),
    (["run", "SYS/corrupt_fmu.ssd"], ["is not a readable FMU"]),
    (["run", "SYS/wrong_guid.ssd"], ["rigid_body: fmi2Instantiate failed", "does not match this binary"]),
    (["run", "flight", "--start-time", "2", "--stop-time", "1"], ["is before start time"]),
    (["run", "flight", "--set", "controller.mode=fast"], ["not a valid Integer value"]),
    (["run", "flight", "--set", "controller.mode=7"], ["controller.mode: '7' is not a valid Integer value",
                                                       "1=torque, 2=flapping, 3=flight, 4=heading"]),
    (["run", "flight", "--set", "controller.wriggle_frequency=10deg"], ["is in deg, but controller.wriggle_frequency "
                                                                        "is in Hz"]),
    (["run", "flight", "--set", "controller.wriggle_phase=90furlong"], ["unknown unit 'furlong'"]),
    (["run", "flight", "--swap", "wing_aero=NoSuchModel"], ["FMU file not found: NoSuchModel",
                                                            "WingAeroQuasiSteady"]),
    (["run", "NoSuchModel.fmu"], ["FMU file not found: NoSuchModel.fmu"]),
    (["plot", "CSV", "--variables", "yawn"], ["no column 'yawn'"]),
    (["animate", "CSV", "--out", "x.avi"], ["an animation is .gif or .mp4"]),
    (["run", "flight", "--set", "controller.mode=4294967298"], ["outside the 32-bit range"]),
    (["run", "flight", "--set", "controller.mode=1e20"], ["not a valid Integer value"]),
    (["run", "flight", "--set", "controller.mode=2.0"], ["not a valid Integer value"]),
    (["run", "flight", "--set", "nodot=1"], ["expected <instance>.<variable>"]),
    (["run", "flight", "--output-interval", "0"], ["output interval must be positive"]),
    (["run", "flight", "--variables", "rigid_body.nothing"], ["has no variable 'nothing'"]),
    (["run", "flight", "--stop-time", "0.00015"], ["not a whole number of steps"]),
    (["plot", "no.csv"], ["results file not found"]),
    (["export", "flight", "out.txt"], ["must end in .ssp"]),
    (["info", "nosuchsystem"], ["neither a shipped system"]),
])
def test_bad_input_is_one_line_and_non_zero(files, tmp_path, args, fragments):
    rb = str(wriggle.fmu_path("RigidBody"))
    args = [a.replace("NOTZIP", str(files / "notzip.ssp")).replace("SYS/", str(files / "sys") + "/")
            .replace("=RB", "=" + rb).replace("CSV", str(files / "r.csv")) for a in args]
    p = cli(*args, cwd=tmp_path)
    _one_line_error(p, *fragments)
    # nothing written outside the output path: the working folder holds at most results/
    assert {x.name for x in tmp_path.iterdir()} <= {"results"}


def test_type_mismatched_connection_is_refused():
    s = shipped("flight")
    with pytest.raises(WriggleError, match="is a output, not an output|type mismatch|not an input"):
        s.connect("controller", "saturated", "rigid_body", "force_x")


@pytest.mark.parametrize("name", ["flight", "stroke-averaged"])
def test_monolithic_loop_equals_the_fmu_master(name):
    """The benchmark's floor, the C++ model classes in one loop with no FMI, gives the master's
    results bit for bit: the FMI layer changes nothing numerically."""
    from wriggle import _models

    s = shipped(name)
    s.set("controller.wriggle_start_time", 0.05)  # compare where the body moves (and, coupled, the wings feel it)
    aero = s.components["wing_aero"].md.coSimulation.modelIdentifier
    coupled = any(k.src == "rigid_body" and k.dst == "wing_aero" for k in s.connections)
    out = _models.run_three(aero, s.parameters, 1e-4, 3000, coupled)
    r = run(s, stop_time=0.3, progress=False, variables=[f"rigid_body.{v}" for v in out])
    assert abs(out["roll"]) > 1e-3 and abs(out["omega_x"]) > 1e-2  # the body moves
    for v, x in out.items():
        assert r[f"rigid_body.{v}"][-1] == x, v


HAND_SSD_2 = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:wr="https://wriggle.example/ssp" version="1.0" name="inline">
  <ssd:System name="inline">
    <ssd:Elements>
      <ssd:SignalDictionaryReference name="not-a-component"/>
      <ssd:Component name="body" source="resources/RigidBody.fmu">
        <ssd:ParameterBindings>
          <ssd:ParameterBinding/>
          <ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="p">
            <ssv:Parameters><ssv:Parameter name="m"><ssv:Real value="8e-05"/></ssv:Parameter></ssv:Parameters>
          </ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="body2" source="resources/RigidBody.fmu"/>
    </ssd:Elements>
    <ssd:Annotations>
      <ssc:Annotation type="org.example.other"><wr:Pinned key="body.J1"/></ssc:Annotation>
      ANNOTATION
    </ssd:Annotations>
  </ssd:System>
  <ssd:DefaultExperiment stopTime="0.3"/>
</ssd:SystemStructureDescription>
"""


def test_an_ssd_with_inline_values_and_foreign_elements_reads_as_written(tmp_path):
    """The other shapes an SSD may take: an element that is not a component (skipped, and the
    components after it still read), parameter values inline and a binding with none, a
    default experiment with only a stop time (the empty binding first: the one after it still
    counts) (start 0, our step), a second component, another
    tool's annotation (ignored) beside ours (its pinned keys read)."""
    import shutil

    from wriggle.orchestrator.ssp import WRIGGLE_TYPE

    (tmp_path / "resources").mkdir()
    shutil.copy(wriggle.fmu_path("RigidBody"), tmp_path / "resources" / "RigidBody.fmu")
    ours = (f'<ssc:Annotation type="{WRIGGLE_TYPE}"><wr:Pinned key="body.m"/><wr:Pinned/>'
            '<wr:Pinned key="body2.J2"/></ssc:Annotation>')
    ns = next(v for k, v in __import__("wriggle.orchestrator.ssp", fromlist=["NS"]).NS.items() if k == "wr")
    (tmp_path / "s.ssd").write_text(HAND_SSD_2.replace("ANNOTATION", ours).replace("https://wriggle.example/ssp", ns))
    s = load(tmp_path / "s.ssd")
    assert list(s.components) == ["body", "body2"]
    assert s.parameters["body"] == {"m": 8e-05} and s.parameters.get("body2", {}) == {}
    assert (s.start_time, s.stop_time, s.step) == (0.0, 0.3, System("x").step)
    assert s.pinned == {"body.m", "body2.J2"}
    # a component without a source, and a parameter without a value, are refused by name
    (tmp_path / "n.ssd").write_text((tmp_path / "s.ssd").read_text().replace(
        '<ssd:Component name="body2" source="resources/RigidBody.fmu"/>', '<ssd:Component name="body2"/>'))
    with pytest.raises(WriggleError, match="lacks its name or source"):
        load(tmp_path / "n.ssd")
    (tmp_path / "v.ssd").write_text((tmp_path / "s.ssd").read_text().replace('<ssv:Real value="8e-05"/>', ""))
    with pytest.raises(WriggleError, match="parameter body.m has no value"):
        load(tmp_path / "v.ssd")
    (tmp_path / "w.ssd").write_text((tmp_path / "s.ssd").read_text().replace('<ssv:Real value="8e-05"/>',
                                                                                '<ssv:Real/>'))
    with pytest.raises(WriggleError, match="parameter body.m has no value"):
        load(tmp_path / "w.ssd")


def test_write_ssd_makes_its_folders_and_writes_a_declared_utf8_file(tmp_path):
    s = shipped("flight")
    s.description = "vol en \u00e9quilibre"  # a non-ASCII character survives
    out = write_ssd(s, tmp_path / "a" / "b" / "s.ssd", fmu_dir=tmp_path / "a" / "b" / "x" / "y")
    raw = out.read_bytes()
    assert raw.startswith(b"<?xml version='1.0' encoding='UTF-8'?>") and "\u00e9".encode() in raw
    assert (tmp_path / "a" / "b" / "x" / "y" / "RigidBody.fmu").is_file() and load(out).description == s.description
    with pytest.raises(WriggleError, match="is not inside the .ssd's folder"):
        write_ssd(s, tmp_path / "e" / "s.ssd", fmu_dir=tmp_path / "elsewhere")
    out2 = write_ssd(s, tmp_path / "c" / "d" / "s.ssd")
    assert (tmp_path / "c" / "d" / "resources" / "RigidBody.fmu").is_file() and load(out2).description == s.description


def test_an_ssd_without_elements_and_the_refusals_name_the_file_the_part_and_the_place(tmp_path):
    """No Elements: a system of no components (not a crash). A parameter file outside the
    .ssd's folder, and a file: URI as a source, are refused naming the .ssd, the component,
    the reference and where it must lie: the folder of the .ssd, or the archive for a .ssp."""
    import shutil

    from wriggle.orchestrator.ssp import read_ssd

    text = HAND_SSD_2.replace("ANNOTATION", "")
    (tmp_path / "e.ssd").write_text(text.replace(text[text.index("<ssd:Elements>"):
                                                      text.index("</ssd:Elements>") + len("</ssd:Elements>")], ""))
    assert read_ssd(tmp_path / "e.ssd").components == {}
    (tmp_path / "resources").mkdir()
    shutil.copy(wriggle.fmu_path("RigidBody"), tmp_path / "resources" / "RigidBody.fmu")
    (tmp_path / "p.ssd").write_text(text.replace("<ssd:ParameterBinding/>",
                                                 '<ssd:ParameterBinding source="../p.ssv"/>'))
    with pytest.raises(WriggleError) as e:
        load(tmp_path / "p.ssd")
    assert str(e.value) == (f"{tmp_path / 'p.ssd'}: component body: parameter file '../p.ssv' lies outside the "
                            f"folder of the .ssd; a system may only refer to files inside it")
    (tmp_path / "f.ssd").write_text(text.replace('name="body" source="resources/RigidBody.fmu"',
                                                 'name="body" source="file:resources/RigidBody.fmu"'))
    with pytest.raises(WriggleError, match="'file:resources/RigidBody.fmu' is not a relative path inside the "
                                           "folder of the .ssd"):
        load(tmp_path / "f.ssd")
    with zipfile.ZipFile(tmp_path / "f.ssp", "w") as z:
        z.write(tmp_path / "f.ssd", "SystemStructure.ssd")
    with pytest.raises(WriggleError, match=r"f\.ssp: component body: source 'file:resources/RigidBody.fmu' is not a "
                                           r"relative path inside the archive$"):
        load(tmp_path / "f.ssp")


def test_a_loaded_archive_keeps_its_extracted_fmus_while_the_system_lives(tmp_path):
    import gc

    ssp = write_ssp(shipped("kinematics"), tmp_path / "k.ssp")
    s = load(ssp)
    folder = s.components["rigid_body"].fmu.parent
    gc.collect()
    assert folder.is_dir() and run(s, stop_time=0.01, progress=False).completed
    del s
    gc.collect()
    assert not folder.exists()  # and removed with it


def test_write_ssd_refers_to_fmus_in_its_folder_where_they_are_unless_told_where(tmp_path):
    import shutil

    s = shipped("kinematics")
    (tmp_path / "fmus").mkdir()
    for c in s.components.values():
        shutil.copy(c.fmu, tmp_path / "fmus" / c.fmu.name)
        c.fmu = tmp_path / "fmus" / c.fmu.name
    out = write_ssd(s, tmp_path / "s.ssd")
    assert 'source="fmus/RigidBody.fmu"' in out.read_text() and not (tmp_path / "resources").exists()
    out = write_ssd(s, tmp_path / "t.ssd", fmu_dir=tmp_path / "lib")
    assert 'source="lib/RigidBody.fmu"' in out.read_text() and (tmp_path / "lib" / "RigidBody.fmu").is_file()


@pytest.mark.parametrize("fmu", ["FlightController", "WingAeroQuasiSteady", "WingAeroStrokeAveraged", "RigidBody",
                                 "Sensors"])
def test_direct_feedthrough_is_read_from_the_model_structure(fmu):
    """output_depends_on_inputs against the modelDescription read here with ElementTree: an
    output depends directly on the inputs if its <Unknown> lists an input among its
    dependencies, or lists no dependencies attribute at all; every FMU has outputs both ways
    or all one way, and an unknown name has none."""
    import xml.etree.ElementTree as ET

    from wriggle.orchestrator.master import output_depends_on_inputs
    from wriggle.orchestrator.system import Component

    path = wriggle.fmu_path(fmu)
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    svs = root.find("ModelVariables").findall("ScalarVariable")
    comp = Component("x", path)
    expected = {}
    for u in root.find("ModelStructure/Outputs").findall("Unknown"):
        v = svs[int(u.get("index")) - 1]
        deps = u.get("dependencies")
        expected[v.get("name")] = deps is None or any(
            svs[int(d) - 1].get("causality") == "input" for d in deps.split())
    assert expected and all(output_depends_on_inputs(comp, n) == e for n, e in expected.items())
    assert not output_depends_on_inputs(comp, "no_such_output")
    if fmu in ("WingAeroQuasiSteady", "Sensors"):
        assert any(expected.values()) and not all(expected.values())  # both kinds are there


def test_execution_order_is_the_feedthrough_order_whatever_the_insertion_order():
    """Components added body, wings, controller: the wings' forces feed through from their
    kinematic inputs, so the wings must have their inputs set (and be read) before the body
    takes their forces: the order follows the dependencies, not the file."""
    src = shipped("flight")
    s = System("reversed")
    for name in ("rigid_body", "wing_aero", "controller"):
        s.add(name, src.components[name].fmu)
    for k in src.connections:
        s.connect(k.src, k.src_var, k.dst, k.dst_var)
    order = execution_order(s)
    assert order == ["wing_aero", "rigid_body", "controller"], order


def test_the_compiled_loop_refuses_a_schedule_that_would_write_outside_its_rows():
    """The kernel writes each recorded value into its row by column index: a column that is
    the time's (0) or below is refused when the schedule is made, one past the row's end when
    it runs, as is a recording interval below 1 (a modulo by zero), instead of writing outside
    the array or crashing."""
    from wriggle.orchestrator.master import Master

    m = Master(shipped("flight"), stop_time=0.01)
    m.initialize()
    try:
        good = m.rec
        inst, vr, n, buf, idx = good[0]
        m.rec = [(inst, vr, n, buf, idx - idx - 1)]  # every column 0
        with pytest.raises(ValueError, match="record column 0 out of range"):
            m._make_schedule()
        m.rec = good
        sched = m._make_schedule()
        width = 1 + len(m.columns)
        with pytest.raises(ValueError, match=f"out has {width - 1} columns; a record writes column {width - 1}"):
            sched.run(0.0, m.step, 0, 0, 1, np.empty((4, width - 1)), 1)
        with pytest.raises(ValueError, match="every must be at least 1, got 0"):
            sched.run(0.0, m.step, 0, 0, 0, np.empty((4, width)), 1)
        out = np.full((4, width), np.nan)
        assert sched.run(0.0, m.step, 0, 0, 1, out, 1) == (1, 1, -1, 0, 0.0)  # point 0 recorded, no step
        assert out[0, 0] == 0.0 and np.isfinite(out[0]).all() and np.isnan(out[1:]).all()
    finally:
        m.close()


@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_instance_names_do_not_change_the_results(engine):
    """The same system with its instances renamed so that their names sort against the
    execution order (aero, body, ctl): the master orders the exchange by the execution order,
    never by name, so every recorded column is the same bit for bit. (Ordered by name, the
    body would take the wings' forces before the wings had the new kinematics.)"""
    from wriggle.orchestrator import System
    from wriggle.orchestrator.system import Component, Connection

    s = shipped("flight")
    s.set("controller.wriggle_start_time", 0.0)  # so that the body rolls and pitches at once
    new = {"controller": "ctl", "wing_aero": "aero", "rigid_body": "body"}
    r = System(s.name, {new[n]: Component(new[n], c.fmu) for n, c in s.components.items()},
               [Connection(new[k.src], k.src_var, new[k.dst], k.dst_var) for k in s.connections],
               {new[n]: dict(p) for n, p in s.parameters.items()}, s.start_time, s.stop_time, s.step)
    variables = ["rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw", "rigid_body.pos_z", "wing_aero.force_z",
                 "controller.thrust_cmd"]
    a = run(s, stop_time=0.05, progress=False, variables=variables, engine=engine)
    b = run(r, stop_time=0.05, progress=False, engine=engine,
            variables=[new[v.split(".")[0]] + "." + v.split(".")[1] for v in variables])
    assert np.array_equal(a.time, b.time) and np.array_equal(a.data, b.data)
    assert np.ptp(a.data[:, 0]) > 0 and np.ptp(a.data[:, 4]) > 0  # the body rolls, the wings' lift swings


def test_the_ssd_writes_each_parameter_type_as_the_ssp_standard_spells_it():
    """Real values as repr (exact when read back), Integer (and Enumeration) as whole numbers,
    Boolean as true/false: shown on a component whose FMU declares one of each (no shipped FMU
    has a Boolean parameter), and valid against SystemStructureParameterValues.xsd."""
    import xml.etree.ElementTree as ET
    from pathlib import Path
    from types import SimpleNamespace

    import fmpy
    from lxml import etree

    from wriggle.orchestrator.ssp import _ssd_tree

    types = {"gain": "Real", "count": "Integer", "choice": "Enumeration", "on": "Boolean", "off": "Boolean"}
    md = SimpleNamespace(modelVariables=[SimpleNamespace(name=n, type=t, causality="parameter") for n, t in types.items()])
    comp = SimpleNamespace(name="c", md=md, variable=lambda n: next(v for v in md.modelVariables if v.name == n))
    system = SimpleNamespace(name="s", description="", components={"c": comp}, connections=[], derived=[], pinned=set(),
                             parameters={"c": {"gain": 0.1, "count": 3, "choice": 2, "on": True, "off": False}},
                             start_time=0.0, stop_time=1.0, step=1e-4)
    root = etree.fromstring(ET.tostring(_ssd_tree(system, lambda c: "c.fmu").getroot()))
    ns = {"ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
    got = {p.get("name"): (etree.QName(p[0]).localname, p[0].get("value")) for p in root.iterfind(".//ssv:Parameter", ns)}
    assert got == {"gain": ("Real", "0.1"), "count": ("Integer", "3"), "choice": ("Integer", "2"),
                   "on": ("Boolean", "true"), "off": ("Boolean", "false")}
    schema = etree.XMLSchema(etree.parse(str(Path(fmpy.__file__).parent / "ssp" / "schema" /
                                             "SystemStructureParameterValues.xsd")))
    (pset,) = root.iterfind(".//ssv:ParameterSet", ns)
    assert schema.validate(etree.ElementTree(pset)), [str(e) for e in schema.error_log]


def test_feedthrough_follows_the_declared_dependencies():
    """An output depends on the inputs when its ModelStructure entry lists one; an entry without
    a dependencies attribute means every variable (FMI 2.0.4, 2.2.8), so an input too; an empty
    list or states only mean none; an output not listed has none declared."""
    from types import SimpleNamespace as NS

    from wriggle.orchestrator.master import output_depends_on_inputs

    u, x = NS(name="u", causality="input"), NS(name="x", causality="local")

    def comp(deps):
        return NS(md=NS(outputs=[NS(variable=NS(name="other"), dependencies=[u]), NS(variable=NS(name="y"),
                                                                                    dependencies=deps)]))

    assert output_depends_on_inputs(comp(None), "y") is True
    assert output_depends_on_inputs(comp([x, u]), "y") is True
    assert output_depends_on_inputs(comp([x]), "y") is False
    assert output_depends_on_inputs(comp([]), "y") is False
    assert output_depends_on_inputs(comp(None), "z") is False
