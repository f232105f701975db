"""What an SSP file says of units and transformations is honoured or refused in one line,
never ignored: parameter values with a unit are converted into the FMU's unit; a connection
that SSP would transform, or that joins connectors of different units, is refused."""
import math
import shutil

import pytest

import wriggle
from wriggle.orchestrator import CosimError, load
from wriggle.orchestrator.ssp import NS

HEAD = (f'<?xml version="1.0" encoding="UTF-8"?>\n<ssd:SystemStructureDescription xmlns:ssd="{NS["ssd"]}" '
        f'xmlns:ssc="{NS["ssc"]}" xmlns:ssv="{NS["ssv"]}" version="1.0" name="u">\n')
UNITS = """  <ssd:Units>
    <ssc:Unit name="deg"><ssc:BaseUnit rad="1" factor="0.017453292519943295"/></ssc:Unit>
    <ssc:Unit name="mg"><ssc:BaseUnit kg="1" factor="1e-6"/></ssc:Unit>
    <ssc:Unit name="degC"><ssc:BaseUnit K="1" factor="1" offset="273.15"/></ssc:Unit>
    <ssc:Unit name="radian"><ssc:BaseUnit rad="1"/></ssc:Unit>
  </ssd:Units>
"""


def _ssd(tmp_path, params="", connection="", connectors="", units=UNITS, extra=""):
    (tmp_path / "resources").mkdir(exist_ok=True)
    for name in ("RigidBody", "FlightController"):
        shutil.copy(wriggle.fmu_path(name), tmp_path / "resources" / f"{name}.fmu")
    text = (HEAD + f"""  <ssd:System name="u">
    <ssd:Elements>
      <ssd:Component name="controller" source="resources/FlightController.fmu">
        <ssd:Connectors>{connectors}</ssd:Connectors>
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>{params}</ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="rigid_body" source="resources/RigidBody.fmu"/>{extra}
    </ssd:Elements>
    <ssd:Connections>{connection}</ssd:Connections>
  </ssd:System>
{units}</ssd:SystemStructureDescription>
""")
    (tmp_path / "s.ssd").write_text(text)
    return tmp_path / "s.ssd"


def _param(name, value, unit=None, typ="Real"):
    u = f' unit="{unit}"' if unit else ""
    return f'<ssv:Parameter name="{name}"><ssv:{typ} value="{value}"{u}/></ssv:Parameter>'


def test_a_parameter_value_in_degrees_is_converted_into_the_fmus_radians(tmp_path):
    s = load(_ssd(tmp_path, _param("wriggle_phase", "-90", "deg") + _param("wriggle_frequency", "10")))
    assert s.parameters["controller"]["wriggle_phase"] == pytest.approx(-math.pi / 2, rel=1e-15)
    assert s.parameters["controller"]["wriggle_frequency"] == 10.0
    # the same value in the FMU's own unit, or in a unit of the same definition, is kept as it is
    s = load(_ssd(tmp_path, _param("wriggle_phase", "-1.5", "rad")))
    assert s.parameters["controller"]["wriggle_phase"] == -1.5
    s = load(_ssd(tmp_path, _param("wriggle_phase", "-1.5", "radian")))
    assert s.parameters["controller"]["wriggle_phase"] == -1.5


def test_a_unit_defined_in_the_parameter_set_counts_too(tmp_path):
    local = '<ssv:Units><ssc:Unit name="grad"><ssc:BaseUnit rad="1" factor="0.015707963267948967"/></ssc:Unit></ssv:Units>'
    path = _ssd(tmp_path, _param("wriggle_phase", "100", "grad"))
    path.write_text(path.read_text().replace("</ssv:Parameters>", "</ssv:Parameters>" + local))
    assert load(path).parameters["controller"]["wriggle_phase"] == pytest.approx(math.pi / 2, rel=1e-15)


@pytest.mark.parametrize("param, units, message", [
    (_param("wriggle_phase", "5", "furlong"), UNITS, "the unit 'furlong' is not defined in the file"),
    (_param("wriggle_phase", "5", "mg"), UNITS, "is given in mg (kg), but its unit is rad (rad): not the same quantity"),
    (_param("wriggle_phase", "5", "deg"), "", "the unit 'deg' is not defined in the file"),
    (_param("mode", "2", "deg", typ="Integer"), UNITS, "is a Integer, which has no unit"),
])
def test_a_unit_that_cannot_be_converted_is_refused_naming_it(tmp_path, param, units, message):
    with pytest.raises(CosimError, match="controller.") as e:
        load(_ssd(tmp_path, param, units=units))
    assert message in str(e.value) and "\n" not in str(e.value)


CONN = ('<ssd:Connection startElement="rigid_body" startConnector="roll" endElement="controller" '
        'endConnector="roll">{}</ssd:Connection>')


@pytest.mark.parametrize("transformation", [
    '<ssc:LinearTransformation factor="0"/>',
    '<ssc:LinearTransformation factor="1" offset="0.1"/>',
    '<ssc:BooleanMappingTransformation/>',
    '<ssc:IntegerMappingTransformation/>',
    '<ssc:EnumerationMappingTransformation/>',
])
def test_a_connection_transformation_is_refused_not_ignored(tmp_path, transformation):
    with pytest.raises(CosimError, match=r"connection rigid_body.roll -> controller.roll has an ssc:\w+Transformation, "
                                           r"which this engine does not apply"):
        load(_ssd(tmp_path, connection=CONN.format(transformation)))


def test_the_identity_transformation_changes_nothing_and_is_accepted(tmp_path):
    s = load(_ssd(tmp_path, connection=CONN.format('<ssc:LinearTransformation factor="1" offset="0"/>')))
    assert [(k.src, k.src_var, k.dst, k.dst_var) for k in s.connections] == [("rigid_body", "roll", "controller", "roll")]


def test_connectors_of_different_units_are_refused(tmp_path):
    deg = '<ssd:Connector name="roll" kind="input"><ssc:Real unit="deg"/></ssd:Connector>'
    with pytest.raises(CosimError, match="the connector controller.roll is declared in deg, its FMU's variable is in "
                                           "rad; this engine does not convert units"):
        load(_ssd(tmp_path, connection=CONN.format(""), connectors=deg))
    same = '<ssd:Connector name="roll" kind="input"><ssc:Real unit="radian"/></ssd:Connector>'
    assert len(load(_ssd(tmp_path, connection=CONN.format(""), connectors=same)).connections) == 1


@pytest.mark.parametrize("element, message", [
    ('<ssd:SignalDictionaryReference name="d" dictionary="x"/>', "SignalDictionaryReference 'd'"),
    ('<ssd:System name="inner"/>', "System 'inner'"),
    ('<ssd:Component name="c" source="x.ssp" type="application/x-ssp-package"/>', "is of type"),
])
def test_elements_this_engine_does_not_run_are_refused(tmp_path, element, message):
    with pytest.raises(CosimError, match=message):
        load(_ssd(tmp_path, extra="\n      " + element))


def test_a_parameter_mapping_is_refused(tmp_path):
    path = _ssd(tmp_path)
    path.write_text(path.read_text().replace("</ssd:ParameterValues>",
                                             "</ssd:ParameterValues><ssd:ParameterMapping/>"))
    with pytest.raises(CosimError, match="ssd:ParameterMapping, which this engine does not apply"):
        load(path)


def test_two_different_fmus_of_one_file_name_stay_two_in_written_systems(tmp_path):
    """A FlightController and a RigidBody both saved as model.fmu: write_ssp and write_ssd keep
    both (named by their contents), and the system read back runs each where it was."""
    import zipfile

    from wriggle.orchestrator import System, write_ssd, write_ssp

    for name in ("RigidBody", "FlightController"):
        (tmp_path / name).mkdir()
        shutil.copy(wriggle.fmu_path(name), tmp_path / name / "model.fmu")
    s = System("twins")
    s.add("body", tmp_path / "RigidBody" / "model.fmu")
    s.add("ctrl", tmp_path / "FlightController" / "model.fmu")
    s.add("body2", tmp_path / "RigidBody" / "model.fmu")
    with zipfile.ZipFile(write_ssp(s, tmp_path / "t.ssp")) as z:
        fmus = sorted(n for n in z.namelist() if n.endswith(".fmu"))
    assert len(fmus) == 2 and all(n.startswith("resources/model-") for n in fmus)
    for back in (load(tmp_path / "t.ssp", workdir=tmp_path / "x"),
                 load(write_ssd(s, tmp_path / "d" / "t.ssd"))):
        assert back.components["body"].md.modelName != back.components["ctrl"].md.modelName
        assert back.components["body"].fmu == back.components["body2"].fmu
        assert back.components["body"].md.modelName == s.components["body"].md.modelName
