"""SSP 1.0 parameter set files applied to a system as a binding on the system would
(``<component>.<variable>`` names, units converted) and written so that they read back to
the same bits."""
import math

import pytest

from wriggle.orchestrator.errors import CosimError
from wriggle.orchestrator.ssp import apply_parameter_set, parameter_set_entries, write_parameter_set
from wriggle.systems import shipped

HEAD = ('<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
        'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="t">')


def test_written_values_read_back_bit_for_bit(tmp_path):
    values = {"controller.kd_attitude": 1 / 3, "rigid_body.pos0_z": -math.pi * 1e-7, "controller.mode": 4}
    path = write_parameter_set(tmp_path / "p.ssv", values, "p", about="a test")
    s = apply_parameter_set(shipped("flight"), path)
    assert {k: s.value(k) for k in values} == values
    assert [e[0] for e in parameter_set_entries(path)] == list(values)


def test_a_value_with_a_unit_is_converted_and_a_name_is_a_choice(tmp_path):
    (tmp_path / "p.ssv").write_text(
        HEAD + '<ssv:Parameters><ssv:Parameter name="controller.wriggle_phase_offset"><ssv:Real value="-38.77" '
        'unit="deg"/></ssv:Parameter><ssv:Parameter name="controller.actuator"><ssv:Enumeration value="piezo"/>'
        '</ssv:Parameter></ssv:Parameters><ssv:Units><ssc:Unit name="deg"><ssc:BaseUnit rad="1" '
        'factor="0.017453292519943295"/></ssc:Unit></ssv:Units></ssv:ParameterSet>')
    s = apply_parameter_set(shipped("flight"), tmp_path / "p.ssv")
    assert s.value("controller.wriggle_phase_offset") == -38.77 * (math.pi / 180)
    assert s.value("controller.actuator") == s.components["controller"].choices["actuator"]["piezo"]


@pytest.mark.parametrize("body, message", [
    ('<ssv:Parameters><ssv:Parameter name="kd_attitude"><ssv:Real value="1"/></ssv:Parameter></ssv:Parameters>',
     "does not name a component's variable"),
    ('<ssv:Parameters><ssv:Parameter name="controller.kd_atitude"><ssv:Real value="1"/></ssv:Parameter></ssv:Parameters>',
     "did you mean kd_attitude"),
    ('<ssv:Parameters><ssv:Parameter name="controller.kd_attitude"><ssv:Real value="1" unit="furlong"/>'
     '</ssv:Parameter></ssv:Parameters>', "the unit 'furlong' is not defined"),
])
def test_a_wrong_parameter_set_is_refused_in_one_line(tmp_path, body, message):
    (tmp_path / "p.ssv").write_text(HEAD + body + "</ssv:ParameterSet>")
    with pytest.raises(CosimError, match=message):
        apply_parameter_set(shipped("flight"), tmp_path / "p.ssv")


def test_a_missing_or_foreign_file_is_refused(tmp_path):
    with pytest.raises(CosimError, match="not found"):
        apply_parameter_set(shipped("flight"), tmp_path / "nowhere.ssv")
    (tmp_path / "x.ssv").write_text("<a/>")
    with pytest.raises(CosimError, match="not an SSP 1.0 ssv:ParameterSet"):
        apply_parameter_set(shipped("flight"), tmp_path / "x.ssv")
