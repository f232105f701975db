"""The loaders as a property (hypothesis, derandomized so CI sees the same cases): generated
system files, input CSVs and Python components end in a one-line refusal (CosimError or
MasterError), or in a run that does what they say; never another exception, never code run
from a system file.

- SSDs: the shipped kinematics system's, mutated element by element (removed, duplicated,
  an element of SSP 1.0, SSP 2.0, no or a foreign namespace inserted, attributes set to
  generated text, a component's source among them); what loads must run, and a parameter it
  sets must reach its FMU.
- Input CSVs: headers of real and unknown inputs, rows of generated fields; what is read must
  play: the recorded input equals the file's value where the file holds it.
- Python components: generated variable tables and steps that write any kind of value, raise
  or yield; a run that completes recorded exactly what the step wrote.
"""
import math
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from wriggle.orchestrator import load, write_ssd  # noqa: E402
from wriggle.orchestrator.errors import MasterError, CosimError  # noqa: E402
from wriggle.orchestrator.input_file import read_input_file  # noqa: E402
from wriggle.orchestrator.master import run  # noqa: E402
from wriggle.orchestrator.system import System  # noqa: E402
from wriggle.systems import shipped  # noqa: E402

CLEAN = (CosimError, MasterError)
SETTINGS = dict(derandomize=True, deadline=None, suppress_health_check=list(HealthCheck), database=None)
NAMESPACES = ["http://ssp-standard.org/SSP1/SystemStructureDescription",
              "http://ssp-standard.org/SSP1/SystemStructureCommon",
              "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
              "http://ssp-standard.org/SSP2/SystemStructure/ParameterValues", "urn:other", ""]
NAMES = ["Component", "Connector", "Connection", "ParameterBinding", "ParameterSet", "Parameter", "Real",
         "Boolean", "Annotations", "Foo", "System", "Elements", "ParameterValues", "Connectors"]
ATTRS = ["name", "source", "value", "kind", "unit", "factor", "implementation", "prefix", "type", "startTime",
         "stopTime", "startElement", "endConnector"]
TEXT = st.one_of(st.sampled_from(["", "0", "-1", "1e400", "nan", "x", "evil.py:Evil", "../../x.fmu", "input",
                                  "ModelExchange", "resources/RigidBody.fmu", "controller", "torque_x", "Real",
                                  "application/x-ssp-parameter-set", "120", "true"]),
                 st.text(alphabet="abc01.:/_-", max_size=12))


@pytest.fixture(scope="module")
def ssd_folder(tmp_path_factory):
    """The kinematics system as an .ssd beside its FMUs, and the ssd's text."""
    folder = tmp_path_factory.mktemp("ssd")
    path = write_ssd(shipped("kinematics"), folder / "base.ssd")
    return folder, path.read_text()


SOURCES = st.sampled_from(["evil.py:Evil", "evil:Evil", "os:getcwd", "resources/RigidBody.fmu", "evil.py",
                           "resources/FlightController.fmu", "x.fmu"])
mutation = st.tuples(st.sampled_from(["remove", "duplicate", "insert", "attribute", "source"]), st.integers(0, 10 ** 6),
                     st.sampled_from(NAMESPACES), st.sampled_from(NAMES), st.sampled_from(ATTRS), TEXT, SOURCES)


def mutate(text, mutations):
    root = ET.fromstring(text)
    for kind, pick, ns, name, attr, value, source in mutations:
        if kind == "source":  # a component's source, the door to code
            elements = [el for el in root.iter() if el.tag.endswith("}Component")]
            if elements:  # an earlier mutation may have removed them all
                elements[pick % len(elements)].set("source", source)
            continue
        elements = list(root.iter())
        el = elements[pick % len(elements)]
        parents = {c: p for p in root.iter() for c in p}
        if kind == "remove" and el in parents:
            parents[el].remove(el)
        elif kind == "duplicate" and el in parents:
            parents[el].append(ET.fromstring(ET.tostring(el)))
        elif kind == "insert":
            ET.SubElement(el, f"{{{ns}}}{name}" if ns else name, {attr: value} if attr else {})
        else:
            el.set(attr, value)
    return ET.tostring(root, encoding="unicode")


@pytest.mark.slow
@settings(max_examples=60, **SETTINGS)
@given(mutations=st.lists(mutation, min_size=1, max_size=3))
def test_generated_ssds_are_refused_in_one_line_or_run(ssd_folder, mutations, tmp_path_factory):
    folder, text = ssd_folder
    marker = folder / "ran"
    (folder / "evil.py").write_text(f"open({str(marker)!r}, 'w').write('x')\nclass Evil:\n    outputs = {{}}\n"
                                    f"    def step(self, t, h): pass\n")
    path = folder / "mutated.ssd"
    path.write_text(mutate(text, mutations))
    try:
        s = load(path)
    except CLEAN as exc:
        assert "\n" not in str(exc).strip() and str(exc).strip()
        assert not marker.exists()
        return
    assert not marker.exists() and not any(c.python for c in s.components.values())
    try:
        r = run(s, stop_time=s.start_time + 3 * s.step, progress=False)
    except CLEAN as exc:
        assert str(exc).strip() and "\n" not in str(exc).strip()
        return
    assert r.completed or (r.error and "\n" not in r.error)
    if r.completed:  # what it sets is what its FMUs start from
        for inst, params in s.parameters.items():
            for var, value in params.items():
                col = f"{inst}.{var}"
                if col in r.columns and isinstance(value, float):
                    assert r[col][0] == value


@pytest.fixture(scope="module")
def plant():
    s = shipped("kinematics")
    alone = System("body", stop_time=0.001, step=1e-4)
    alone.add("rigid_body", s.components["rigid_body"].fmu)
    return alone


NUMBER = st.floats(-1e3, 1e3, allow_nan=False).map(repr)
ODD = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64).map(repr),
                st.sampled_from(["", " ", "abc", "1,5", "true", "1e400", "-0", "0x10", "  2  ", "#x"]))
GOOD = ["torque_x", "rigid_body.torque_y", "force_z", "torque_z"]
BAD = ["roll", "nope", "time", "", "rigid_body.nope"]


@settings(max_examples=80, **SETTINGS)
@given(data=st.data(), sort=st.booleans())
def test_generated_input_files_are_refused_in_one_line_or_played(plant, tmp_path_factory, data, sort):
    columns = data.draw(st.lists(st.sampled_from(GOOD), min_size=1, max_size=3, unique=True))
    if data.draw(st.integers(0, 3)) == 0:  # one in four: a column that is no unconnected input, or one twice
        columns.append(data.draw(st.sampled_from(BAD + columns)))
    n = data.draw(st.integers(0, 4))
    rows = []
    for _ in range(n):
        t = data.draw(st.sampled_from(["0", "5e-4", "0.001", "-1e-3", "3e-4"]) | NUMBER)
        width = len(columns) if data.draw(st.integers(0, 5)) else data.draw(st.integers(0, 5))
        rows.append((t, [data.draw(NUMBER if data.draw(st.integers(0, 7)) else ODD) for _ in range(width)]))
    if sort:
        rows = sorted(rows, key=lambda r: float(r[0]))
    path = tmp_path_factory.mktemp("in") / "in.csv"
    path.write_text("\n".join([",".join(["time"] + columns)] + [",".join([t] + fields) for t, fields in rows]) + "\n")
    try:
        signals = read_input_file(path, plant)
    except CLEAN as exc:
        assert str(exc).strip() and "\n" not in str(exc).strip()
        return
    keys = list(signals)
    try:
        r = run(plant, inputs=signals, progress=False, variables=keys)
    except CLEAN as exc:
        assert str(exc).strip() and "\n" not in str(exc).strip()
        return
    assert r.completed or (r.error and "\n" not in r.error)
    if not r.completed:
        return
    for key in keys:  # what was played is the file's value, interpolated and held outside its rows
        sig = signals[key]
        times, values = np.asarray(sig.times, float), np.asarray(sig.values, float)
        for t, x in zip(r.time, r[key]):
            if np.sum(np.abs(times - t) < 1e-12) > 1 or np.sum(times == times[np.argmin(np.abs(times - t))]) > 1:
                continue  # (at or near a jump: either side)
            assert x == pytest.approx(float(np.interp(t, times, values)), rel=1e-12, abs=1e-300), (key, t)


START = st.floats(-1e3, 1e3) | st.integers(-10, 10)
VALUE = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10), st.booleans(),
                  st.sampled_from(["1e-7", "", None, [1.0], (1.0,), np.float64(2.5), np.array(3.0), np.int32(4)]))
def table(names):
    """A variable table of these names: mostly finite numbers, now and then anything."""
    return st.dictionaries(st.sampled_from(names * 4 + ["1bad", "", "a b", 3]), st.one_of(START, START, START, VALUE),
                           max_size=2)


@settings(max_examples=80, **SETTINGS)
@given(inputs=table(["u", "v"]), outputs=table(["y", "z"]), parameters=table(["k", "y"]),
       written=st.one_of(st.floats(-1e6, 1e6), st.floats(-1e6, 1e6), VALUE),
       behaviour=st.sampled_from(["write", "write", "write", "raise", "yield", "return-generator", "nothing"]))
def test_generated_python_components_are_refused_in_one_line_or_run_as_written(inputs, outputs, parameters, written,
                                                                                behaviour):
    out_names = [n for n in outputs if isinstance(n, str)]

    def step(self, t, h):
        if behaviour == "raise":
            raise RuntimeError("the model's own error")
        if behaviour == "return-generator":
            return (x for x in ())
        for n in out_names:
            setattr(self, n, written)

    def yielding(self, t, h):
        yield

    body = {"inputs": inputs, "outputs": outputs, "parameters": parameters,
            "step": yielding if behaviour == "yield" else step}
    cls = type("Generated", (), body)
    s = System("one", stop_time=3e-3, step=1e-3)
    try:
        s.add("m", cls)
        r = run(s, progress=False)
    except CLEAN as exc:
        assert str(exc).strip() and "\n" not in str(exc).strip()
        return
    number = isinstance(written, (int, float, np.integer, np.floating)) and not isinstance(written, bool) \
        or (isinstance(written, np.ndarray) and written.shape == ())
    if behaviour in ("raise", "return-generator") or (behaviour == "write" and out_names and
                                                         not (number and math.isfinite(float(written)))):
        assert not r.completed and r.error and "\n" not in r.error, (behaviour, written, r.error)
        return
    assert r.completed, r.error
    if behaviour == "write":
        for n in out_names:
            assert list(r[f"m.{n}"][1:]) == [float(written)] * 3
