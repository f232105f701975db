"""The catalogue of systems (wriggle.catalogue) is the one list: the README's table, the
command line's choices, the baseline recorder and wriggle info read it; a new configuration
is one entry and its parameter set; every tuned value has a source and every enumeration is
written by name."""
import json
import re
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from wriggle import catalogue

ROOT = Path(__file__).resolve().parents[2]
SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"


@pytest.fixture
def catalogue_copy(tmp_path):
    """A copy of the catalogue's folder, loaded in its place for the test; the shipped one after."""
    folder = tmp_path / "catalogue"
    shutil.copytree(catalogue.HOME, folder, ignore=shutil.ignore_patterns("*.py", "__pycache__"))
    yield folder
    catalogue.load()


def test_the_readme_table_is_the_catalogues():
    text = (ROOT / "README.md").read_text()
    assert catalogue.with_table(text) == text, "the README's systems table is stale: make docs rewrites it"
    block = text.partition(catalogue.TABLE_BEGIN)[2].partition(catalogue.TABLE_END)[0]
    names = re.findall(r"^\| `([^`]+)`", block, re.M)
    assert names == list(catalogue.NAMES) and len(names) > len(catalogue.SHIPPED) > 0


def test_every_system_builds_with_its_own_fmus_and_stop_time():
    from wriggle.systems import shipped

    for e in catalogue.ENTRIES.values():
        s = shipped(e.name)
        assert {k: c.fmu.stem for k, c in s.components.items()} == e.fmus and s.stop_time == e.stop_time
        assert s.description == e.description


def test_every_tuned_value_has_a_source_and_every_file_is_used():
    used = {f for e in catalogue.ENTRIES.values() for f in e.parameters}
    used |= {f for group in catalogue.PRESETS.values() for files in group.values() for f in files}
    carried = {e.carries_hover["parameters"] for e in catalogue.ENTRIES.values() if e.carries_hover}
    files = {p.name for p in catalogue.HOME.glob("*.ssv")}
    assert files == used | carried and carried <= used
    for f in sorted(files - carried):  # a carried hover is written by its command, which its file names
        missing = [k for k, about in catalogue.sources(f).items() if not about.strip()]
        assert not missing, f"{f}: no source for {missing}"
    for f in carried:
        assert "written by python -m wriggle.hover" in (catalogue.HOME / f).read_text()


def test_enumerations_are_written_by_name():
    from wriggle.systems import shipped

    components = {**shipped("flight-commands").components, **shipped("heading-robot").components}
    for f in sorted(catalogue.HOME.glob("*.ssv")):
        for p in ET.parse(f).getroot().iter(f"{SSV}Parameter"):
            inst, _, var = p.get("name").partition(".")
            value = next(iter(p))
            choices = components[inst].choices.get(var)
            if choices or value.tag == f"{SSV}Enumeration":
                assert value.tag == f"{SSV}Enumeration" and value.get("value") in (choices or {}), (f.name, p.get("name"))


def test_a_new_configuration_is_one_entry_and_its_parameter_set(catalogue_copy, capsys):
    """An entry added to the catalogue (and its one file) is a system to run by name, a
    configuration of wriggle flight, a row of the README's table, a run of the baseline
    recorder and a system wriggle info describes; nothing else is touched."""
    import importlib.util

    from wriggle import flight
    from wriggle.cli import build_parser, main
    from wriggle.systems import shipped

    data = json.loads((catalogue_copy / "systems.json").read_text())
    data["systems"].append({**next(e for e in data["systems"] if e["name"] == "flight-test"),
                            "name": "flight-slow", "title": "flight-test wriggling at 5 Hz",
                            "configuration": "slow", "description": "The flight-test system wriggling at 5 Hz.",
                            "parameters": ["coupled-wings.ssv", "flight.ssv", "flight-test.ssv", "slow.ssv"]})
    (catalogue_copy / "systems.json").write_text(json.dumps(data))
    (catalogue_copy / "slow.ssv").write_text(
        '<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" '
        'name="slow"><ssv:Parameters><ssv:Parameter name="controller.wriggle_frequency" description="estimate">'
        '<ssv:Real value="5.0"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet>')
    catalogue.load(catalogue_copy / "systems.json")
    assert "flight-slow" in catalogue.SHIPPED
    assert shipped("flight-slow").value("controller.wriggle_frequency") == 5.0
    s = flight.system("slow")
    assert s.name == "flight-slow" and s.value("controller.kd_attitude") == shipped("flight-test").value("controller.kd_attitude")
    assert build_parser().parse_args(["flight", "--configuration", "slow"]).configuration == "slow"
    assert "| `flight-slow` |" in catalogue.table()
    spec = importlib.util.spec_from_file_location("record_baseline", ROOT / "tools" / "record_baseline.py")
    recorder = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(recorder)
    assert "flight-slow" in recorder.runs()
    assert main(["info", "flight-slow"]) == 0
    out = capsys.readouterr().out
    assert "system flight-slow" in out and "slow.ssv" in out and "controller.wriggle_frequency" not in out.split("catalogue")[0]


@pytest.mark.parametrize("edit, message", [
    (lambda e: e.update(colour="red"), "unknown field 'colour'"),
    (lambda e: e.pop("title"), "no 'title'"),
    (lambda e: e["parameters"].append("nowhere.ssv"), "parameter set nowhere.ssv not found"),
])
def test_a_wrong_catalogue_is_refused_naming_the_field(catalogue_copy, edit, message):
    from wriggle.orchestrator.errors import CosimError

    data = json.loads((catalogue_copy / "systems.json").read_text())
    edit(data["systems"][0])
    (catalogue_copy / "systems.json").write_text(json.dumps(data))
    with pytest.raises(CosimError, match=re.escape(message)):
        catalogue.read(catalogue_copy / "systems.json")


def test_a_variant_is_chosen_by_configuration_and_wings():
    assert catalogue.select("flight", "flight-test").name == "flight-test"
    assert catalogue.select("flight", "flight-test", "quasi-steady").name == "flight-test-quasi-steady"
    assert catalogue.select("heading", "robot").name == "heading-robot"
    with pytest.raises(ValueError, match="choose quasi-steady"):
        catalogue.select("heading", "robot", "stroke-averaged")
    with pytest.raises(ValueError, match="unknown configuration 'nope'; choose defaults, flight-test, robot"):
        catalogue.select("flight", "nope")
    from wriggle.orchestrator.errors import CosimError

    with pytest.raises(CosimError, match="did you mean flight-test"):
        catalogue.entry("flight-tset")
