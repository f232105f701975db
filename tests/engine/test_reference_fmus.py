"""The Modelica Association's Reference FMUs through the master: FMUs no one here wrote, with
variables of every FMI type, resources, arrays, events inside a step and a model that ends the
simulation itself, each against its reference result (made by fmusim), for FMI 2.0 and 3.0.

They are built from the sources vendored in ../shared by tools/reference-fmus/build.sh into
build/reference-fmus (``make test`` does; this module builds them if they are missing).
Without ../shared these tests fail, unless WRIGGLE_ALLOW_NO_FMUSIM=1 is set (the flag of the
other tools built from there), where they skip."""
import csv
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from wriggle.orchestrator import Master, CosimError, run
from wriggle.orchestrator.input_file import read_input_file
from wriggle.orchestrator.results import RunResult
from wriggle.orchestrator.system import System

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT.parent / "shared" / "tools" / "reference-fmus" / "build.sh"
OUT = Path(os.environ.get("WRIGGLE_REFERENCE_FMUS", ROOT / "build" / "reference-fmus"))
# the co-simulation models of each version (Clocks is Model Exchange and Scheduled Execution only)
MODELS = {"2.0": ["BouncingBall", "Dahlquist", "Feedthrough", "Resource", "Stair", "VanDerPol"],
          "3.0": ["BouncingBall", "Dahlquist", "Feedthrough", "Resource", "Stair", "StateSpace", "VanDerPol"]}


@pytest.fixture(scope="session")
def reference():
    """The folder of the built Reference FMUs (<version>/<Model>.fmu, results/<Model>_out.csv)."""
    if not (OUT / "results").is_dir():
        if not SCRIPT.is_file():
            if os.environ.get("WRIGGLE_ALLOW_NO_FMUSIM") == "1":
                pytest.skip(f"the Reference FMUs are not built and {SCRIPT} is not there")
            pytest.fail(f"the Reference FMUs are not built: run {SCRIPT} (make test does)")
        subprocess.run(["bash", str(SCRIPT), str(OUT)], check=True, capture_output=True, cwd=ROOT)
    return OUT


def one(path, name=None):
    """A system of one FMU, with its default experiment."""
    s = System(name=path.stem)
    s.add(name or path.stem.lower(), path)
    de = s.components[name or path.stem.lower()].md.defaultExperiment
    if de is not None and de.startTime is not None:
        s.start_time = float(de.startTime)
    if de is not None and de.stopTime is not None:
        s.stop_time = float(de.stopTime)
    return s


def read_reference(path):
    """{column: [text]} of a reference result (fmusim writes an array's values in one field,
    separated by spaces)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: [r[j] for r in rows[1:]] for j, name in enumerate(rows[0])}


def cells(texts):
    """A reference column as numbers (true / false as 1 / 0) or as its text."""
    try:
        return np.array([1.0 if x == "true" else 0.0 if x == "false" else float(x) for x in texts])
    except ValueError:
        return list(texts)


@pytest.mark.parametrize("version,model", [(v, m) for v in MODELS for m in MODELS[v]])
def test_every_co_simulation_reference_fmu_matches_its_reference_result(reference, version, model):
    """Run on the reference's own time grid (its step is the reference's row spacing), every
    column the reference has and the model has too matches it at every row, bit for bit
    (numbers, integers, Boolean, String and Binary; fmusim's times are accumulated sums, ours
    integer multiples of the step, which the models do not feel). The compared signals move
    where they should (a flat comparison would show nothing)."""
    ref = read_reference(reference / "results" / f"{model}_out.csv")
    t_ref = np.array([float(x) for x in ref["time"]])
    s = one(reference / version / f"{model}.fmu")
    inst = next(iter(s.components))
    step = t_ref[1] - t_ref[0]
    r = run(s, step=step, stop_time=s.start_time + round((t_ref[-1] - s.start_time) / step) * step)
    assert r.completed, r.error
    assert len(r.time) == len(t_ref) and np.allclose(r.time, t_ref, rtol=0, atol=1e-9 * step)
    compared = 0
    for name, texts in ref.items():
        if name == "time":
            continue
        if f"{inst}.{name}" in r.columns:
            got = [r[f"{inst}.{name}"]]
            want = [cells(texts)]
        elif f"{inst}.{name}[1]" in r.columns:  # an array: fmusim's one field of values, ours a column each
            values = np.array([[float(x) for x in row.split()] for row in texts])
            got = [r[f"{inst}.{name}[{j + 1}]"] for j in range(values.shape[1])]
            want = list(values.T)
        else:
            assert version == "2.0", f"{name} is in the reference but not recorded"  # (3.0-only variables)
            continue
        for g, w in zip(got, want):
            if isinstance(w, list):  # String; Binary as hex
                g = [x.hex() if isinstance(x, bytes) else x for x in g]
                assert g == w, name
            else:
                g = np.asarray(g, dtype=float)
                assert np.array_equal(g, w), (name, np.max(np.abs(g - w)))  # the same bits
            compared += 1
    assert compared >= 1
    moving = {"BouncingBall": "h", "Dahlquist": "x", "VanDerPol": "x0", "Stair": "counter", "StateSpace": "y[1]"}
    if model in moving:
        assert np.ptp(r[f"{inst}.{moving[model]}"]) > 0  # the compared signal varies over the run


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_an_fmu_that_ends_the_simulation_ends_the_run_complete_up_to_there(reference, version, tmp_path):
    """Stair ends the simulation when its counter reaches 10, at t = 9 s of 10 (FMI 3:
    terminateSimulation from fmi3DoStep; FMI 2: fmi2Discard, then fmi2GetBooleanStatus
    (fmi2Terminated) true): the run ends there, not as a failure, with the row of t = 9 s, the
    CSV in place (not partial) and the result saying who ended it and when."""
    s = one(reference / version / "Stair.fmu")
    out = tmp_path / "stair.csv"
    r = run(s, step=0.2, csv=out)
    assert r.completed and r.error is None
    assert r.ended == "stair ended the simulation at t = 9 s"
    assert r.end_time == pytest.approx(9.0) and r.stop_time == 10.0
    assert r.time[-1] == pytest.approx(9.0) and list(r["stair.counter"][-2:]) == [9, 10]
    assert out.is_file() and not (tmp_path / "stair.partial.csv").exists()
    assert RunResult.from_csv(out)["stair.counter"][-1] == 10
    m = Master(s, step=0.2)
    m.step_until(8.8)
    with pytest.raises(Exception, match="the run has ended: stair ended the simulation at t = 9 s"):
        m.step_until(10.0)
    m.close()


def test_every_fmi3_type_is_set_played_connected_recorded_and_read_back(reference, tmp_path):
    """Two Feedthrough FMUs (FMI 3.0), the first's outputs of every type connected to the
    second's inputs; the first's inputs played from a multi-column input file with each type's
    extremes. The second's outputs are the file's values at every row (continuous Float
    inputs interpolated linearly, every other input held), in memory and read back from the
    CSV, exactly, 64-bit integers included."""
    fmu = reference / "3.0" / "Feedthrough.fmu"
    s = System(name="twice")
    s.add("a", fmu)
    s.add("b", fmu)
    types = ["Float32_continuous", "Float32_discrete", "Float64_continuous", "Float64_discrete", "Int8", "UInt8",
             "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64", "Boolean", "String", "Binary", "Enumeration"]
    for t in types:
        s.connect("a", f"{t}_output", "b", f"{t}_input")
    s.stop_time = 2.0
    rows = [["time"] + [f"{t}_input" for t in types],
            ["0", "0", "0", "-1.5", "-1.5", "-128", "0", "-32768", "0", "-2147483648", "0", "-9223372036854775808",
             "0", "false", "first", "00ff", "1"],
            ["1", "2", "2", "2.5", "2.5", "127", "255", "32767", "65535", "2147483647", "4294967295",
             "9223372036854775807", "18446744073709551615", "true", "second, with a comma", "c0ffee", "2"]]
    path = tmp_path / "in.csv"
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows(rows)
    signals = read_input_file(path, s)  # short names: the one unconnected input of that name, a's
    assert set(signals) == {f"a.{t}_input" for t in types}
    out = tmp_path / "out.csv"
    r = run(s, step=0.25, csv=out, inputs=signals, variables=[f"b.{t}_output" for t in types])
    assert r.completed, r.error
    back = RunResult.from_csv(out)
    t = r.time
    for j, name in enumerate(types):
        col = f"b.{name}_output"
        first, last = rows[1][j + 1], rows[2][j + 1]
        if name.endswith("_continuous"):  # interpolated from -1.5 / 0 at t = 0 to 2.5 / 2 at t = 1, then held
            x0, x1 = float(first), float(last)
            want = np.where(t < 1, x0 + (x1 - x0) * t, x1)
            assert np.array_equal(r[col], want.astype(np.float32 if "32" in name else np.float64)), col
            assert np.array_equal(back[col], r[col]), col
            continue
        held = np.where(t < 1)[0]
        for i in range(len(t)):
            value = r[col][i]
            text = first if i in held else last
            if name == "Binary":
                assert value == bytes.fromhex(text) and back[col][i] == text, (col, i)
            elif name == "String":
                assert value == text and back[col][i] == text, (col, i)
            elif name == "Boolean":
                assert value == (text == "true") and back[col][i] == (text == "true"), (col, i)
            elif name.startswith("Float"):
                assert value == float(text) and back[col][i] == float(text), (col, i)
            else:
                assert value == int(text) and int(back[col][i]) == int(text), (col, i)
    assert r.types["b.UInt64_output"] == "uint64" and r["b.UInt64_output"].dtype == np.uint64
    assert r["b.UInt64_output"][-1] == 2 ** 64 - 1 and r["b.Int64_output"][0] == -2 ** 63


def test_a_connection_between_types_or_shapes_that_differ_is_refused_in_one_line(reference):
    fmu = reference / "3.0" / "Feedthrough.fmu"
    s = System(name="mixed")
    s.add("a", fmu)
    s.add("b", fmu)
    with pytest.raises(CosimError, match="type mismatch, Int8 to Int16"):
        s.connect("a", "Int8_output", "b", "Int16_input")


def test_an_fmi3_array_is_set_as_a_whole_and_recorded_a_column_per_value(reference, tmp_path):
    """StateSpace (y = C x + D u, x' = A x + B u, 3 x 3, x = 0 at the start): the 3 x 3
    parameter D and the input u set as arrays (a list, or text), y recorded as y[1], y[2], y[3];
    at t = 0, y = D u; a wrong size is refused."""
    s = one(reference / "3.0" / "StateSpace.fmu")
    s.set("statespace.D", "2 0 0  0 2 0  0 0 2")
    s.set("statespace.u", [1.0, -1.0, 0.5])
    out = tmp_path / "y.csv"
    r = run(s, step=1.0, stop_time=2.0, csv=out)
    assert r.columns == ["statespace.y[1]", "statespace.y[2]", "statespace.y[3]"]
    assert [r[c][0] for c in r.columns] == [2.0, -2.0, 1.0]  # D u
    assert np.ptp(r["statespace.y[2]"]) > 0
    assert open(out).readline().strip() == "time,statespace.y[1],statespace.y[2],statespace.y[3]"
    with pytest.raises(CosimError, match=r"an array of shape \(3, 3\) takes 9 values, got 2"):
        s.set("statespace.D", "1 2")


def test_resources_and_an_integer_output_are_read(reference):
    """Resource reads its y from a file in resources/ (the FMU's own unzipped folder)."""
    for version in MODELS:
        r = run(one(reference / version / "Resource.fmu"), step=0.5)
        assert r.completed and list(r["resource.y"]) == [97, 97, 97] and r["resource.y"].dtype == np.int64


def test_roberts_dae_keeps_its_algebraic_constraint(reference):
    """Roberts (FMI 3.0, a DAE solved inside the FMU; its vendored reference file holds another
    model's columns, so the check is its own): y1 + y2 + y3 = 1 at every row while y3 grows."""
    s = one(reference / "3.0" / "Roberts.fmu")
    r = run(s, step=0.01, stop_time=s.start_time + 0.1)
    total = r["roberts.y1"] + r["roberts.y2"] + r["roberts.y3"]
    assert np.max(np.abs(total - 1)) < 1e-9 and r["roberts.y3"][-1] > 1e-3


def test_what_the_master_does_not_implement_is_refused_in_one_line(reference):
    """Clocks (FMI 3.0) is a Scheduled Execution FMU, whose clocks the master does not tick:
    refused by name, never run as if its clocks did not tick."""
    with pytest.raises(CosimError, match=r"Clocks.fmu is not a co-simulation or Model Exchange FMU \(Scheduled "
                                           r"Execution only\); the master runs co-simulation and Model Exchange FMUs"):
        run(one(reference / "3.0" / "Clocks.fmu"))


def test_the_command_line_runs_them_and_refuses_in_one_line(reference, tmp_path):
    """wriggle run on a Reference FMU says where an FMU ended the run; a Scheduled Execution FMU
    and an input file naming no input are refused in one line, with the nearest names."""
    from helpers import cli, one_line_error

    p = cli("run", str(reference / "2.0" / "Stair.fmu"), "--step", "0.2", "--out", str(tmp_path / "s.csv"))
    assert p.returncode == 0, p.stderr
    assert "stair ended the simulation at t = 9 s: the run is complete up to there (t = 9 of 10 s)" in p.stdout
    one_line_error(cli("run", str(reference / "3.0" / "Clocks.fmu")), "not a co-simulation or Model Exchange FMU",
                   "the master runs co-simulation and Model Exchange FMUs")
    bad = tmp_path / "in.csv"
    bad.write_text("time,Int8_inptu\n0,1\n")
    one_line_error(cli("run", str(reference / "3.0" / "Feedthrough.fmu"), "--input-file", str(bad), "--out",
                       str(tmp_path / "f.csv")), "column 'Int8_inptu' is not an input", "did you mean Int8_input")


def test_rows_read_before_the_inputs_of_their_time_lag_a_feedthrough_by_one_step(reference, tmp_path):
    """Feedthrough's output is its input. Rows read after the inputs of their time (the default)
    show the input of that time; read before them (record="before-inputs", what FMPy and fmusim
    record) they show the previous point's; the first row of an input file is also a start
    value, so the first row shows it either way."""
    s = one(reference / "2.0" / "Feedthrough.fmu")
    path = tmp_path / "in.csv"
    path.write_text("time,Float64_discrete_input\n0,1\n0.5,2\n1,3\n")
    key = "feedthrough.Float64_discrete_output"
    after = run(s, step=0.25, stop_time=1.5, inputs=read_input_file(path, s), variables=[key])
    before = run(s, step=0.25, stop_time=1.5, inputs=read_input_file(path, s), variables=[key],
                 record="before-inputs")
    assert list(after[key]) == [1, 1, 2, 2, 3, 3, 3]
    assert list(before[key]) == [1, 1, 1, 2, 2, 3, 3]


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_loops_are_found_between_variables_not_between_components(reference, version):
    """Two Feedthrough FMUs, each feeding the other through an output that depends on another
    input than the one fed back: the components feed each other both ways, the variables close
    no loop. Gauss-Seidel orders the transfers variable by variable, so each played input
    reaches the far output at its own point; one more connection, from the output that the
    fed-back input drives, closes a real loop, refused naming its variables."""
    fmu = reference / version / "Feedthrough.fmu"
    s = System("both-ways", stop_time=0.5, step=0.1)
    s.add("a", fmu).add("b", fmu)
    s.connect("a", "Float64_continuous_output", "b", "Float64_continuous_input")
    s.connect("b", "Int32_output", "a", "Int32_input")
    played = {"a.Float64_continuous_input": [(0.1 * k, 1.5 * k) for k in range(6)],
              "b.Int32_input": [(0.1 * k, 10 + k) for k in range(6)]}
    r = run(s, inputs=played, variables=["b.Float64_continuous_output", "a.Int32_output"], progress=False)
    assert r.completed, r.error
    assert list(r["b.Float64_continuous_output"]) == [1.5 * k for k in range(6)]
    assert list(r["a.Int32_output"]) == [10 + k for k in range(6)]
    s.connect("a", "Int32_output", "b", "Int32_input")
    with pytest.raises(CosimError) as e:
        run(s, variables=["a.Int32_output"], progress=False)
    msg = str(e.value)
    assert msg.startswith("algebraic loop: ") and "\n" not in msg
    assert "a.Int32_output -> b.Int32_input" in msg and "b.Int32_output -> a.Int32_input" in msg
    assert "Float64" not in msg
