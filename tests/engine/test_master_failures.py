"""A run that cannot go on: stop requests, interrupts, failing FMI calls, refused inputs and
settings. Each ends the run where it happened, keeps the rows and names the cause."""
import math
import re

import numpy as np
import pytest

from wriggle.orchestrator import Master, CosimError
from oracles import master, run
from wriggle.systems import shipped
from wriggle.orchestrator.master import MasterError


def _flight():
    s = shipped("flight")
    s.stop_time = 1.3
    return s


@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_a_stop_request_ends_the_run_at_a_point_with_its_rows(engine):
    """StopRequest (what the CLI's signal handler sets) between two pieces: the next piece
    records the point it is at and stops there, saying why and when; the rows so far stay."""
    from wriggle.orchestrator.master import StopRequest

    m = master(engine, shipped("flight"), stop_time=0.05, summary=True)
    m.start()
    m.step_until(0.01)
    StopRequest.request("stopped by the test")
    try:
        with pytest.raises(MasterError, match=r"stopped by the test at t = 0\.01 s"):
            m.step_until(0.03)
    finally:
        StopRequest.clear()
    r = m.result()
    m.close()
    assert not r.completed and "stopped by the test at t = 0.01 s" in r.error
    assert r.time[-1] == pytest.approx(0.01, abs=1e-12) and len(r.time) == 101


@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_an_input_an_fmu_refuses_midway_ends_the_run_naming_it(engine):
    """A played signal whose value the controller refuses (outside its declared range) at
    t = 5 ms ends the run there on both loops alike, with the rows before it, naming the
    input, the value and the FMU's reason."""
    m = master(engine, shipped("heading"), stop_time=0.01,
               inputs={"controller.yaw_setpoint": [(0.0, 0.0), (0.005, 1e300)]})
    r = m.run(progress=False)
    m.close()
    assert not r.completed and r.rows == 50 and r.time[-1] == pytest.approx(0.0049, abs=1e-12)
    assert r.error.startswith("at t = 0.005 s, controller: setting controller.yaw_setpoint = 1e+300 failed: "
                              "fmi2SetReal: yaw_setpoint"), r.error
    assert "outside its valid range" in r.error


class _Raising:
    """A progress bar whose n-th update raises exc (what a Ctrl-C or a bug there would do)."""

    def __init__(self, n, exc):
        self.n, self.exc, self.calls = n, exc, 0

    def __bool__(self):
        return True

    def update(self, i, t):
        self.calls += 1
        if self.calls == self.n:
            raise self.exc

    def done(self):
        pass


@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_an_interrupt_or_an_error_of_the_master_ends_the_run_at_the_point_reached(engine, tmp_path):
    """A KeyboardInterrupt inside the loop ends the run as interrupted at the point reached; an
    exception that no component logged is the master's. Both keep their rows; the CSV stays
    partial; the point named is the last one recorded plus one step (the one not yet taken)."""
    for exc, start in [(KeyboardInterrupt(), "interrupted at t = "), (RuntimeError("boom"), "master failed at t = ")]:
        m = master(engine, _flight(), stop_time=0.02, summary=True)
        m.start(csv=tmp_path / "r.csv", block=16)
        m._session.bar = _Raising(3, exc)
        with pytest.raises(MasterError):
            m.step_until(0.02)
        r = m.result()
        m.close()
        assert not r.completed and r.error.startswith(start), r.error
        t_stop = float(r.error.split("t = ")[1].split(" s")[0])
        assert 0 < t_stop < 0.02 and t_stop == pytest.approx(r.time[-1] + 1e-4, abs=1e-12)
        if isinstance(exc, RuntimeError):
            assert r.error.endswith(": boom")
        assert not (tmp_path / "r.csv").exists() and r.csv.name.endswith(".partial.csv")


def test_an_exception_out_of_run_leaves_the_run_incomplete_and_its_csv_partial(tmp_path, monkeypatch):
    """run() re-raises what it cannot handle (SystemExit here), after ending the run as not
    completed: the CSV is not renamed into place as if the run had finished."""
    m = Master(_flight(), stop_time=0.02)
    monkeypatch.setattr(m, "_advance", lambda k, final: (_ for _ in ()).throw(SystemExit(3)))
    with pytest.raises(SystemExit):
        m.run(csv=tmp_path / "r.csv", progress=False)
    m.close()
    assert not (tmp_path / "r.csv").exists() and list(tmp_path.glob("*.partial.csv"))


@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_the_rows_have_the_requested_columns_whatever_the_summary_records(engine, tmp_path):
    """The summary records more columns than asked for (attitude, position): the rows in memory
    and in the CSV have exactly time and the requested ones; without keep, nothing is kept;
    without a CSV, result().csv is None; rows counts what was written."""
    out = tmp_path / "r.csv"
    r = run(_flight(), stop_time=0.01, variables=["controller.thrust_cmd"], csv=out, progress=False, engine=engine)
    assert r.data.shape == (101, 1) and r.columns == ["controller.thrust_cmd"] and r.rows == 101
    lines = out.read_text().splitlines()
    assert lines[0] == "time,controller.thrust_cmd" and all(line.count(",") == 1 for line in lines)
    r = run(_flight(), stop_time=0.01, keep=False, progress=False, engine=engine)
    assert r.data is None and r.time is None and r.csv is None and r.rows == 101
    # decimated rows in small blocks, without a summary: blocks that record no row count none
    m = master(engine, _flight(), stop_time=0.02, output_interval=1e-3, summary=True)
    r = m.run(block=4, progress=False)
    m.close()
    assert r.rows == len(r.time) == 21


@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_run_streams_in_blocks_of_the_size_asked(engine, monkeypatch):
    sizes = []
    real = Master._deliver
    monkeypatch.setattr(Master, "_deliver",
                        lambda self, nb, i_first, last=None: (sizes.append(nb), real(self, nb, i_first, last))[1])
    m = master(engine, _flight(), stop_time=0.01, summary=True)
    m.run(progress=False, block=7)
    m.close()
    assert max(sizes) == 7 and sum(sizes) == 101


@pytest.mark.parametrize("call,where", [
    ("getFMUstate", "save"), ("serializeFMUstate", "save"), ("deSerializeFMUstate", "restore"),
    ("setFMUstate", "restore"), ("setupExperiment", "init"), ("enterInitializationMode", "init"),
    ("exitInitializationMode", "init"), ("getReal", "get")])
def test_a_failing_fmi_call_is_named_with_its_component(call, where, monkeypatch):
    """Whichever FMI call fails, the error names the component and the call (fmi2<Call>), and
    carries the reason; the calls are the master's state saving and restoring, the set-up and
    get()."""
    from fmpy.fmi2 import FMU2Slave

    def fail(self, *a):
        raise RuntimeError(f"{call} refused")

    if where == "init":
        monkeypatch.setattr(FMU2Slave, call, fail)
        name = "fmi2" + call[0].upper() + call[1:]
        with pytest.raises(MasterError, match=rf"^\w+: {name} failed: {call} refused$"):
            Master(_flight(), stop_time=0.01).initialize()
        return
    m = Master(_flight(), stop_time=0.01)
    m.start()
    try:
        blobs = m.save_state()
        monkeypatch.setattr(FMU2Slave, call, fail)
        name = {"getReal": "reading yaw"}.get(call, "fmi2" + call[0].upper() + call[1:])
        with pytest.raises(MasterError, match=rf"^\w+: {name} failed: {call} refused$"):
            {"save": m.save_state, "restore": lambda: m.restore_state(blobs),
             "get": lambda: m.get("rigid_body.yaw")}[where]()
    finally:
        monkeypatch.undo()
        m.close()


def test_a_damaged_saved_state_is_refused_by_the_fmu_naming_the_call():
    m = Master(_flight(), stop_time=0.01)
    m.start()
    try:
        blobs = m.save_state()
        blobs["rigid_body"] = blobs["rigid_body"][:-8]
        with pytest.raises(MasterError, match=r"^rigid_body: fmi2DeSerializeFMUstate failed: "):
            m.restore_state(blobs)
    finally:
        m.close()


def test_the_masters_settings_are_checked_with_the_rule_and_the_fix_named():
    """Start on the grid, output interval a positive whole multiple of the step (the nearest
    ones named), the step count under max_steps, the record option."""
    s = _flight()
    with pytest.raises(CosimError, match="start time 0.00015 is not on the step grid from 0.0"):
        Master(s, start_time=1.5e-4)
    assert Master(s, start_time=2e-4 + 1e-13).i0 == 2  # rounding of a decimal start: on the grid
    for bad in (0.0, -1e-3, math.nan, math.inf):
        with pytest.raises(CosimError, match="output interval must be positive"):
            Master(s, output_interval=bad)
    with pytest.raises(CosimError, match=r"not a whole multiple of the step 0.0001 s \(2.5 steps\); use 0.0002 s "
                                           r"or 0.0003 s"):
        Master(s, output_interval=2.5e-4)
    with pytest.raises(CosimError, match=r"\(0.5 steps\); use 0.0001 s or 0.0001 s"):
        Master(s, output_interval=0.5e-4)
    assert Master(s, output_interval=3e-4 * (1 + 5e-10)).record_every == 3  # within 1e-9 of a multiple
    with pytest.raises(CosimError, match="not a whole multiple"):
        Master(s, output_interval=3e-4 * (1 + 5e-9))
    assert Master(s, output_interval=1e-4).record_every == 1
    m = Master(s, start_time=0.5, stop_time=0.5 + 1e-4 * 1000, max_steps=1000)  # exactly the limit: allowed
    assert m.i0 == 5000
    assert Master(s, step=2.0**-13, stop_time=1000 * 2.0**-13, max_steps=1000).step == 2.0**-13  # exactly, in binary
    with pytest.raises(CosimError, match="the limit is 999"):
        Master(s, step=2.0**-13, stop_time=1000 * 2.0**-13, max_steps=999)
    with pytest.raises(CosimError, match=r"is 1e\+03 steps; the limit is 999"):
        Master(s, start_time=0.5, stop_time=0.6, max_steps=999)
    with pytest.raises(CosimError, match="record must be one of transferred, after-exchange, before-inputs, got 'x'"):
        Master(s, record="x")
    assert Master(s, record="after-exchange").record_after is True and Master(s).record_after is False


def test_the_run_reports_its_wall_time():
    t0 = __import__("time").perf_counter()
    r = run(_flight(), stop_time=0.01, progress=False)
    elapsed = __import__("time").perf_counter() - t0
    assert r.completed and 0 < r.wall_time <= elapsed


def test_both_loops_stop_alike_on_a_stop_request():
    """The rows, their count and the summary of a run stopped between pieces: the same from both
    loops (the point where it stops is recorded and summarised)."""
    from wriggle.orchestrator.master import StopRequest

    out = {}
    s = _flight()
    s.set("controller.wriggle_start_time", 0.005)  # the summary's window holds every point from then on
    for engine in ("kernel", "python"):
        m = master(engine, s, stop_time=0.05, summary=True)
        m.step_until(0.02)
        StopRequest.request("stop")
        try:
            with pytest.raises(MasterError):
                m.step_until(0.04)
        finally:
            StopRequest.clear()
        out[engine] = m.result()
        m.close()
    a, b = out["kernel"], out["python"]
    assert a.rows == b.rows == len(a.time) == 201 and np.array_equal(a.data, b.data) and a.summary == b.summary
    # and the summary is of all 201 points, the stop's included (the drift is the largest distance
    # from the first point, and the body is sinking: the last point decides it)
    p = np.column_stack([a.data[:, a.columns.index(f"rigid_body.pos_{x}")] for x in "xyz"])
    assert a.summary["max_position_error"] == np.max(np.linalg.norm(p - p[0], axis=1)) > np.max(
        np.linalg.norm(p[:-1] - p[0], axis=1))


def test_a_component_failing_in_the_python_loop_is_named():
    s = shipped("kinematics")
    s.set("controller.wriggle_start_time", 0.05)
    s.set("rigid_body.J1", 1e-15)
    # the body spins up at once; the controller refuses its rate at the next exchange, 0.0501 s
    for engine in ("python", "kernel"):
        r = run(s, stop_time=0.1, progress=False, engine=engine)
        assert not r.completed and r.rows == 501, engine
        assert r.error.startswith("controller failed at t = 0.0501 s: fmi2SetReal: omega_x = "), r.error


def test_the_temporary_folders_are_named_for_what_made_them_and_removed(tmp_path, monkeypatch):
    """A loaded .ssp is extracted into wriggle-ssp-*, a running master's FMUs into
    wriggle-master-* (names that tell a user whose folder it is), and both are gone once the
    master is closed and the System released."""
    import gc
    import tempfile

    from wriggle.orchestrator import load, write_ssp

    ssp = write_ssp(shipped("flight"), tmp_path / "flight.ssp")
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    s = load(ssp)
    assert [p.name[:12] for p in scratch.iterdir()] == ["wriggle-ssp-"]
    m = Master(s, stop_time=0.001)
    m.initialize()
    assert sorted(p.name.rsplit("-", 1)[0] for p in scratch.iterdir()) == ["wriggle-master", "wriggle-ssp"]
    # one copy of each FMU for all its instances, without what running does not need (the
    # FMUs carry 400 files of sources/ and documentation/)
    (copy,) = scratch.glob("wriggle-master-*")
    fmus = sorted(copy.iterdir())
    assert sorted(p.name.split("_", 1)[1] for p in fmus) == sorted(c.fmu.stem for c in s.components.values())
    assert all(sorted(q.name for q in p.iterdir()) == ["binaries", "modelDescription.xml"] for p in fmus)
    m.close()
    assert [p.name[:12] for p in scratch.iterdir()] == ["wriggle-ssp-"]
    del s, m
    gc.collect()
    assert list(scratch.iterdir()) == []


def test_an_fmu_that_cannot_be_extracted_is_named_with_its_component(tmp_path):
    """A damaged binary inside an FMU (its modelDescription still reads) fails the master's
    extraction with the component's name and the file's path in the message."""
    import zipfile

    s = _flight()
    comp = s.components["rigid_body"]
    bad = tmp_path / "RigidBody.fmu"
    with zipfile.ZipFile(comp.fmu) as src, zipfile.ZipFile(bad, "w", zipfile.ZIP_STORED) as dst:
        for info in src.infolist():
            dst.writestr(info.filename, src.read(info))
    with zipfile.ZipFile(bad) as z:
        lib = next(i for i in z.infolist() if i.filename.startswith("binaries/") and i.file_size > 1000)
        offset = lib.header_offset + 30 + len(lib.filename.encode()) + len(lib.extra) + 500
    data = bytearray(bad.read_bytes())
    data[offset] ^= 0xFF
    bad.write_bytes(bytes(data))
    comp.fmu, comp._md = bad, None
    with pytest.raises(CosimError, match=rf"^rigid_body \({re.escape(str(bad))}\): cannot be extracted"):
        Master(s, stop_time=0.01).initialize()


@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_an_exit_raised_mid_run_leaves_a_partial_csv_not_a_complete_one(engine, tmp_path, monkeypatch):
    """A BaseException that neither loop handles (SystemExit from a signal handler, say) goes
    on up through run(), but the run is ended as not completed first: its rows so far stay in
    the .partial.csv and nothing appears under the name of a complete result."""
    from wriggle.orchestrator import results

    real, calls = results.CsvWriter.write, []

    def write(self, block):
        calls.append(len(block))
        if len(calls) == 3:
            raise SystemExit("stop")
        real(self, block)

    monkeypatch.setattr(results.CsvWriter, "write", write)
    m = master(engine, _flight(), stop_time=0.02, summary=True)
    m.initialize()
    try:
        with pytest.raises(SystemExit):
            m.run(csv=tmp_path / "r.csv", block=16, progress=False)
    finally:
        m.close()
    assert not (tmp_path / "r.csv").exists()
    rows = (tmp_path / "r.partial.csv").read_text().splitlines()
    assert len(rows) == 1 + sum(calls[:2]) + sum(calls[3:]) and calls[0] > 0


def test_the_compiled_loop_names_a_component_that_fails_without_logging(monkeypatch):
    """Another tool's FMU may return fmi2Error and log nothing: the compiled loop knows which
    call failed and names the component with the status."""
    from wriggle.orchestrator.instances import Instance as _Instance

    s = shipped("kinematics")
    s.set("controller.wriggle_start_time", 0.05)
    s.set("rigid_body.J1", 1e-15)  # the body spins up at once; the controller refuses its rate at 0.0501 s
    monkeypatch.setattr(_Instance, "last_error", lambda self: "")
    r = run(s, stop_time=0.1, progress=False, engine="kernel")
    assert not r.completed and r.error == "controller failed at t = 0.0501 s: fmi2 status 3"

