"""SSP read and write: round trips, the standard's schemas, SSDs written by other tools, and
files that refer outside themselves."""
import math
import zipfile

import numpy as np
import pytest

import wriggle
from wriggle.orchestrator import System, CosimError, load, write_ssd, write_ssp
from wriggle.systems import SHIPPED, shipped
from wriggle.analysis import run


DEG = math.pi / 180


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
    assert (back.name, back.description) == (s.name, s.describe())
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
    with pytest.raises(CosimError, match="component body|lacks its name or source"):
        load(tmp_path / "bad.ssd")


def test_zip_members_escaping_the_folder_are_refused(tmp_path):
    bad = tmp_path / "evil.ssp"
    with zipfile.ZipFile(bad, "w") as z:
        z.writestr("SystemStructure.ssd", "<x/>")
        z.writestr("../../escaped.txt", "no")
    with pytest.raises(CosimError, match="outside the target folder"):
        load(bad, workdir=tmp_path / "w")
    assert not (tmp_path / "escaped.txt").exists()


HAND_SSD_2 = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:wr="https://wriggle.example/ssp" version="1.0" name="inline">
  <ssd:System name="inline">
    <ssd:Elements>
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
    """The other shapes an SSD may take: parameter values inline and a binding with none, a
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
    with pytest.raises(CosimError, match="lacks its name or source"):
        load(tmp_path / "n.ssd")
    (tmp_path / "v.ssd").write_text((tmp_path / "s.ssd").read_text().replace('<ssv:Real value="8e-05"/>', ""))
    with pytest.raises(CosimError, match="parameter body.m has no value"):
        load(tmp_path / "v.ssd")
    (tmp_path / "w.ssd").write_text((tmp_path / "s.ssd").read_text().replace('<ssv:Real value="8e-05"/>',
                                                                                '<ssv:Real/>'))
    with pytest.raises(CosimError, match="parameter body.m has no value"):
        load(tmp_path / "w.ssd")


def test_write_ssd_makes_its_folders_and_writes_a_declared_utf8_file(tmp_path):
    s = shipped("flight")
    s.description = "vol en \u00e9quilibre"  # a non-ASCII character survives
    out = write_ssd(s, tmp_path / "a" / "b" / "s.ssd", fmu_dir=tmp_path / "a" / "b" / "x" / "y")
    raw = out.read_bytes()
    assert raw.startswith(b"<?xml version='1.0' encoding='UTF-8'?>") and "\u00e9".encode() in raw
    assert (tmp_path / "a" / "b" / "x" / "y" / "RigidBody.fmu").is_file() and load(out).description == s.description
    with pytest.raises(CosimError, match="is not inside the .ssd's folder"):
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
    with pytest.raises(CosimError) as e:
        load(tmp_path / "p.ssd")
    assert str(e.value) == (f"{tmp_path / 'p.ssd'}: component body: parameter file '../p.ssv' lies outside the "
                            f"folder of the .ssd; a system may only refer to files inside it")
    (tmp_path / "f.ssd").write_text(text.replace('name="body" source="resources/RigidBody.fmu"',
                                                 'name="body" source="file:resources/RigidBody.fmu"'))
    with pytest.raises(CosimError, match="'file:resources/RigidBody.fmu' is not a relative path inside the "
                                           "folder of the .ssd"):
        load(tmp_path / "f.ssd")
    with zipfile.ZipFile(tmp_path / "f.ssp", "w") as z:
        z.write(tmp_path / "f.ssd", "SystemStructure.ssd")
    with pytest.raises(CosimError, match=r"f\.ssp: component body: source 'file:resources/RigidBody.fmu' is not a "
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
    system = SimpleNamespace(name="s", description="", components={"c": comp}, connections=[], derived=[], pinned=set(), metrics=[],
                             parameters={"c": {"gain": 0.1, "count": 3, "choice": 2, "on": True, "off": False}},
                             start_time=0.0, stop_time=1.0, step=1e-4, changes=lambda: [])
    root = etree.fromstring(ET.tostring(_ssd_tree(system, lambda c: "c.fmu").getroot()))
    ns = {"ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
    got = {p.get("name"): (etree.QName(p[0]).localname, p[0].get("value")) for p in root.iterfind(".//ssv:Parameter", ns)}
    assert got == {"gain": ("Real", "0.1"), "count": ("Integer", "3"), "choice": ("Integer", "2"),
                   "on": ("Boolean", "true"), "off": ("Boolean", "false")}
    schema = etree.XMLSchema(etree.parse(str(Path(fmpy.__file__).parent / "ssp" / "schema" /
                                             "SystemStructureParameterValues.xsd")))
    (pset,) = root.iterfind(".//ssv:ParameterSet", ns)
    assert schema.validate(etree.ElementTree(pset)), [str(e) for e in schema.error_log]

