"""The master as a user's own loop sees it: Master.start / step_until / get / set / result,
saved states, RunResult's short names and pandas frame, and a docstring on every public name."""
import inspect
import math

import numpy as np
import pytest

import wriggle
from wriggle.orchestrator import Master, RunResult, CosimError
from oracles import master, run
from wriggle.systems import shipped
from wriggle.orchestrator.master import MasterError


STOP = 1.3  # past the wriggle's start at 1 s in the flight system: roll, pitch and yaw all move


def _flight():
    s = shipped("flight")
    s.stop_time = STOP
    return s


@pytest.fixture(scope="module")
def whole_run():
    return run(_flight(), progress=False)


@pytest.mark.slow
@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_step_until_in_pieces_is_one_run_bit_for_bit(whole_run, engine):
    ref = whole_run if engine == "kernel" else run(_flight(), progress=False, engine="python")
    m = master(engine, _flight(), summary=True)
    try:
        # uneven pieces, one of a single step, some not multiples of the kernel's 2048-row blocks
        for t in (0.0123, 0.0124, 0.5, 1.0, 1.2345, STOP):
            m.step_until(t)
            assert m.time == pytest.approx(t, abs=1e-12)
        r = m.result()
    finally:
        m.close()
    # the comparison must see the wriggle: yaw and roll move in the window compared
    assert np.ptp(ref["rigid_body.roll"][ref.time > 1.0]) > 1e-3
    assert np.ptp(ref["rigid_body.yaw"][ref.time > 1.0]) > 1e-5
    assert r.completed and r.steps == ref.steps == round(STOP / 1e-4)
    assert r.rows == ref.rows == len(ref.time) == round(STOP / 1e-4) + 1
    np.testing.assert_array_equal(r.time, ref.time)
    np.testing.assert_array_equal(r.data, ref.data)
    assert r.summary == ref.summary


@pytest.mark.slow
@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_set_between_steps_acts_as_a_signal_from_that_point(engine):
    """m.set(input, v) after step_until(t) is the zero-order-hold signal (t, v) played by the
    master: both apply from the point t on, before its transfer, so the runs are identical;
    and the heading actually turns differently from the run without the change."""
    def system():
        s = shipped("heading")
        s.stop_time = 1.6
        return s

    t_set, target = 1.2, -0.5
    m = master(engine, system(), summary=True)
    try:
        m.step_until(t_set)
        m.set("controller.yaw_setpoint", target)
        assert m.get("controller.yaw_setpoint") == target
        m.step_until(1.6)
        stepped = m.result()
    finally:
        m.close()
    played = run(system(), progress=False, engine=engine,
                 inputs={"controller.yaw_setpoint": [(0.0, system().value("controller.yaw_setpoint")),
                                                     (t_set, target)]})
    unchanged = run(system(), progress=False, engine=engine)
    np.testing.assert_array_equal(stepped.data, played.data)
    after = stepped.time > t_set + 0.2
    assert np.max(np.abs(stepped["rigid_body.yaw"][after] - unchanged["rigid_body.yaw"][after])) > 1e-3


def test_both_engines_write_the_same_csv_and_stop_where_asked(tmp_path):
    """The Python loop (the reference) and the compiled one: the same CSV byte for byte over
    more rows than one block (2048), the same row count; a stop request ends either at the
    point where it is seen, keeping the rows, and saying why and when."""
    from wriggle.orchestrator.master import StopRequest

    files = {}
    for engine in ("kernel", "python"):
        s = _flight()
        s.stop_time = 0.3
        r = run(s, csv=tmp_path / f"{engine}.csv", progress=False, engine=engine)
        assert r.completed and r.rows == 3001 and r.steps == 3000
        files[engine] = (tmp_path / f"{engine}.csv").read_bytes()
    assert files["kernel"] == files["python"] and files["kernel"].count(b"\n") == 3002
    for engine in ("kernel", "python"):
        StopRequest.request("stopped by the test")
        try:
            r = run(_flight(), csv=tmp_path / f"stop_{engine}.csv", progress=False, engine=engine)
        finally:
            StopRequest.clear()
        # a request made before the run: either loop records the first point and stops there
        # (the compiled loop looks before each block as well as after it)
        t_stop, rows, steps = 0.0, 1, 0
        assert not r.completed and r.error == f"stopped by the test at t = {t_stop:g} s", (engine, r.error)
        assert r.rows == rows and r.steps == steps and r.csv.name == f"stop_{engine}.partial.csv"
        assert (tmp_path / f"stop_{engine}.partial.csv").read_text().count("\n") == rows + 1


@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_pieces_at_odd_points_keep_the_decimated_rows_without_a_summary(engine):
    """Without a summary the compiled loop records only every output_interval; a piece that
    ends off that grid makes the next call start off it, and the rows must still be the
    grid-absolute ones of one run."""
    kw = dict(output_interval=1e-3)
    ref = master(engine, _flight(), stop_time=0.3, **kw)
    try:
        ref.start()
        whole = ref.step_until(0.3).result()
    finally:
        ref.close()
    m = master(engine, _flight(), stop_time=0.3, **kw)
    try:
        m.start()
        for t in (0.0123, 0.0999, 0.2047, 0.3):
            m.step_until(t)
        r = m.result()
    finally:
        m.close()
    assert r.rows == whole.rows == 301 and r.data.shape == (301, len(r.columns))
    # with some variables asked for, the summary's columns are recorded too, but not returned
    m = master(engine, _flight(), stop_time=0.01, variables=["controller.thrust_cmd"], **kw)
    try:
        m.start()
        few = m.step_until(0.01).result()
    finally:
        m.close()
    assert few.columns == ["controller.thrust_cmd"] and few.data.shape == (11, 1)
    np.testing.assert_array_equal(r.time, whole.time)
    np.testing.assert_array_equal(r.data, whole.data)
    np.testing.assert_allclose(r.time, np.arange(301) * 1e-3, atol=1e-12)


@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_result_midway_ends_at_the_current_point(engine):
    m = master(engine, _flight(), stop_time=0.01, summary=True)
    try:
        m.step_until(0.004)
        r = m.result()
        # the FMUs stay at the point recorded last: the drive voltage (a 120 Hz sine) is its row's
        v = r.data[:, r.columns.index("controller.voltage_left")]
        assert m.get("controller.voltage_left") == v[-1] != v[-2]
    finally:
        m.close()
    # ... and the result says it ends there, before the stop time
    assert not r.completed and r.steps == 40 and r.rows == 41 and r.time[-1] == pytest.approx(0.004)
    assert r.end_time == pytest.approx(0.004) and "before the stop time 0.01 s" in r.error


def test_the_stepping_api_refuses_what_it_cannot_do():
    m = Master(_flight(), stop_time=0.01)
    try:
        with pytest.raises(MasterError, match="not initialized"):
            m.get("rigid_body.yaw")
        m.step_until(0.005)
        with pytest.raises(CosimError, match="not a communication point"):
            m.step_until(0.00555)
        with pytest.raises(CosimError, match="outside"):
            m.step_until(0.001)
        with pytest.raises(CosimError, match="outside"):
            m.step_until(0.02)
        with pytest.raises(CosimError, match="is connected"):
            m.set("rigid_body.torque_x", 0.0)
        with pytest.raises(CosimError, match="tunable parameters"):
            m.set("rigid_body.m", 1.0)
        with pytest.raises(CosimError, match="has no variable 'yawn'"):
            m.get("rigid_body.yawn")
        r = m.result()  # ends at the current point, 0.005 s, before the stop time: not complete
        assert r.time[-1] == pytest.approx(0.005) and not r.completed
        with pytest.raises(MasterError, match="runs once"):
            m.step_until(0.01)
    finally:
        m.close()


def test_a_run_closed_midway_keeps_its_rows_as_partial(tmp_path):
    m = Master(_flight(), stop_time=0.01)
    m.start(csv=tmp_path / "r.csv")
    m.step_until(0.004)
    m.close()
    assert not (tmp_path / "r.csv").exists()
    assert len((tmp_path / "r.partial.csv").read_text().splitlines()) == 1 + 40  # header, t = 0 .. 0.0039


def test_short_names_pandas_and_units(whole_run, tmp_path):
    r = whole_run
    np.testing.assert_array_equal(r["yaw"], r["rigid_body.yaw"])
    assert "yaw" in r and "nothing" not in r
    with pytest.raises(KeyError, match="no column 'yawn'"):
        r["yawn"]
    # units from the FMUs' modelDescriptions
    assert r.units["rigid_body.yaw"] == "rad" and r.units["wing_aero.torque_x"] == "N.m"
    pd = pytest.importorskip("pandas")
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame) and df.index.name == "time"
    assert list(df.columns) == r.columns and len(df) == r.rows
    np.testing.assert_array_equal(df["rigid_body.yaw"].to_numpy(), r["yaw"])
    assert df.attrs["units"]["rigid_body.omega_z"] == "rad/s"
    # a CSV read back is the same table
    s = _flight()
    s.stop_time = 0.01
    r2 = run(s, csv=tmp_path / "f.csv", progress=False)
    back = RunResult.from_csv(tmp_path / "f.csv")
    assert back.columns == r2.columns
    np.testing.assert_array_equal(back.data, r2.data)


def test_an_ambiguous_short_name_names_the_candidates():
    r = RunResult(columns=["a.x", "b.x", "b.y"], time=np.zeros(2), data=np.zeros((2, 3)))
    with pytest.raises(KeyError, match="ambiguous: a.x, b.x"):
        r["x"]
    assert r.column_name("y") == "b.y"


def _public_names():
    import wriggle.orchestrator as orch
    from wriggle.orchestrator import files, fmu, master, results, ssp, sweep, system
    from wriggle import analysis, studies
    from wriggle import calibrate, cli, figures, flight, heading, kinematic, reproduce, signals, wingbeat

    modules = [wriggle, orch, analysis, files, fmu, master, results, ssp, studies, sweep, system, cli, flight,
               heading, kinematic, signals, wingbeat, reproduce, calibrate, figures]
    for mod in modules:
        yield mod.__name__, mod
        for name, obj in vars(mod).items():
            if name.startswith("_") or "mutmut" in name or getattr(obj, "__module__", None) != mod.__name__:
                continue
            if inspect.isfunction(obj) or inspect.isclass(obj):
                yield f"{mod.__name__}.{name}", obj
                if inspect.isclass(obj):
                    for mname, m in vars(obj).items():  # (mutmut's trampoline copies are not public names)
                        if not mname.startswith("_") and "mutmut" not in mname and (
                                inspect.isfunction(m) or isinstance(m, property)):
                            yield f"{mod.__name__}.{name}.{mname}", m


def test_every_public_name_has_a_docstring():
    missing = [name for name, obj in _public_names() if not (inspect.getdoc(obj) or "").strip()]
    assert not missing, f"public names without a docstring: {', '.join(missing)}"


def test_no_public_name_shadows_a_builtin():
    import builtins

    clashes = [name for name, _ in _public_names() if name.rsplit(".", 1)[-1] in vars(builtins)
               and name.count(".") <= 2 and not name.startswith("wriggle.cli.main")]
    assert not clashes, clashes


def test_a_saved_state_continues_in_a_new_master_bit_for_bit_in_process():
    """save_state() midway, restore_state() into a new Master that starts there: the
    uninterrupted run's rows bit for bit (in this process; tests/hostile/test_signals_and_processes.py does it across
    processes). Without the restore the rows differ, and a state lacking a component is
    refused naming it."""
    import numpy as np

    from wriggle.orchestrator import Master, CosimError
    from wriggle.systems import shipped

    s = shipped("flight")
    s.set("controller.wriggle_start_time", 0.02)
    full = Master(s, stop_time=0.08)
    full.initialize()
    ref = full.run(progress=False)
    full.close()
    first = Master(s, stop_time=0.05)
    first.initialize()
    first.run(progress=False)
    blobs = first.save_state()
    first.close()
    assert set(blobs) == set(s.components) and all(isinstance(b, bytes) and len(b) > 100 for b in blobs.values())
    k = 500  # 0.05 s of 0.1 ms steps
    for engine in ("kernel", "python"):
        m = master(engine, s, start_time=0.05, stop_time=0.08, summary=True)
        m.initialize()
        m.restore_state(blobs)
        r = m.run(progress=False)
        m.close()
        np.testing.assert_array_equal(r.time, ref.time[k:])
        assert np.array_equal(r.data, ref.data[k:]), engine
    fresh = Master(s, start_time=0.05, stop_time=0.08)
    fresh.initialize()
    r = fresh.run(progress=False)
    fresh.close()
    assert not np.array_equal(r.data, ref.data[k:])  # the state is what made them equal
    m = Master(s, start_time=0.05, stop_time=0.08)
    m.initialize()
    with pytest.raises(CosimError, match="lacks the component.*wing_aero"):
        m.restore_state({n: b for n, b in blobs.items() if n != "wing_aero"})
    m.close()


@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_the_progress_bar_is_told_each_points_index_and_time(engine, monkeypatch):
    """The bar gets (points done since the start, t) with t = start + points * h, ending at the
    stop time, for a run that starts later than t = 0."""
    from wriggle.orchestrator import results

    calls = []
    monkeypatch.setattr(results.Progress, "update", lambda self, i, t: calls.append((i, t)))
    m = master(engine, shipped("flight"), start_time=0.02, stop_time=0.05, summary=True)
    r = m.run(progress=True)
    m.close()
    assert r.completed and calls
    assert all(t == pytest.approx(0.02 + i * 1e-4, abs=1e-12) for i, t in calls), calls[:3]
    assert calls[-1][0] == 300 and calls[-1][1] == pytest.approx(0.05, abs=1e-12)
    assert [i for i, _ in calls] == sorted({i for i, _ in calls})  # each point once, in order


def test_run_passes_keep_progress_and_summary_on(tmp_path, monkeypatch, capsys):
    """The engine's run() and wriggle.analysis.run() pass keep, csv and progress to the master;
    the latter adds the wriggle summary unless told not to; a Master summarises nothing itself."""
    from wriggle.analysis import run as summarised
    from wriggle.orchestrator import results
    from wriggle.orchestrator import run as engine_run

    out = tmp_path / "r.csv"
    r = summarised(shipped("flight"), stop_time=0.01, csv=out, keep=False, summary=False, progress=False)
    assert r.data is None and not r.summary and out.read_text().count("\n") == 102  # the header, 101 rows
    r = summarised(shipped("flight"), stop_time=0.01, progress=False)
    assert r.data is not None and r.summary  # the defaults: kept, summarised
    assert not engine_run(shipped("flight"), stop_time=0.01, progress=False).summary
    shown = []
    monkeypatch.setattr(results.Progress, "update", lambda self, i, t: shown.append(self.enabled))
    summarised(shipped("flight"), stop_time=0.01, progress=True)
    assert shown and all(e is True for e in shown)
    m = Master(shipped("flight"), stop_time=0.01)
    assert not m.run().summary  # a Master has no observer unless given one
    m.close()


def test_set_changes_a_tunable_parameter_between_steps_and_get_reads_each_type():
    """A tunable parameter set midway acts from that step: the run differs from then on and
    not before. get() reads Real, Integer and Boolean variables with their own getters."""
    s = shipped("flight")
    s.set("controller.wriggle_start_time", 0.01)  # the attitude loop has an error to act on
    a = Master(s, stop_time=0.06)
    a.start()
    a.step_until(0.03)
    a.set("controller.kp_attitude", 3 * a.get("controller.kp_attitude"))
    a.step_until(0.06)
    ra = a.result()
    assert isinstance(a.get("controller.mode"), int) and a.get("controller.mode") == shipped("flight").value(
        "controller.mode")
    a.close()
    b = Master(s, stop_time=0.06)
    rb = b.run(progress=False)
    b.close()
    k = 300
    assert np.array_equal(ra.data[:k + 1], rb.data[:k + 1]) and not np.array_equal(ra.data[k + 2:], rb.data[k + 2:])
    with pytest.raises(CosimError, match="fixed parameter"):
        m = Master(shipped("flight"), stop_time=0.06)
        m.start()
        try:
            m.set("rigid_body.J1", 1e-9)
        finally:
            m.close()


def test_a_stop_time_is_on_the_grid_to_a_billionth_of_itself():
    """Within 1e-9 x max(1 s, |stop|) of a whole number of steps is on the grid (rounding of
    a decimal stop time); beyond it is refused."""
    for stop, ok in [(0.3 + 1.2e-9, False), (3.0 + 2e-9, True), (3.0 + 4e-9, False), (0.5 + 0.9e-9, True),
                     (0.5 + 1.5e-9, False), (0.30005, False)]:
        m = Master(_flight(), stop_time=stop)
        try:
            if ok:
                m.start()
                assert m._session.n == round(stop / 1e-4)
            else:
                with pytest.raises(CosimError, match="not a whole number of steps"):
                    m.start()
        finally:
            m.close()


def test_step_until_on_a_grid_that_starts_later_and_at_the_current_point(capsys):
    """From a start time of 0.5 s the grid is 0.5 + i h: step_until(0.51) is 100 steps; the
    current point again is allowed (nothing to do); start() shows no bar unless asked."""
    m = Master(_flight(), start_time=0.5, stop_time=0.52)
    m.start()
    m.step_until(0.51)
    assert m.time == pytest.approx(0.51, abs=1e-12) and m._session.i - m.i0 == 100
    m.step_until(0.51)
    assert m._session.i - m.i0 == 100
    assert m._session.bar.total == 200
    r = m.result()
    m.close()
    assert r.time[-1] == pytest.approx(0.51, abs=1e-12) and capsys.readouterr().err == ""


def test_get_reads_a_boolean_as_a_bool_and_the_log_is_bounded():
    """controller.saturated is a Boolean output: get() returns a bool. Each component keeps its
    last 20 log messages, so a chatty FMU does not grow the master's memory."""
    m = Master(_flight(), stop_time=0.01)
    m.start()
    try:
        assert m.get("controller.saturated") is False
        with pytest.raises(CosimError, match=r"controller.yaw_setpoint = 1e\+300 rad is outside its range"):
            m.set("controller.yaw_setpoint", 1e300)  # (Master.set checks it; the FMU would refuse it too)
        for _ in range(30):
            with pytest.raises(MasterError, match=r"controller: setting yaw_setpoint failed: fmi2SetReal"):
                m.instances["controller"].set_start_values({"yaw_setpoint": 1e300})
        assert len(m.instances["controller"].log) == 20
        with pytest.raises(MasterError, match=r"controller: setting saturated failed: fmi2SetBoolean"):
            m.instances["controller"].set_start_values({"saturated": True})
        assert m.instances["rigid_body"].md is m.system.components["rigid_body"].md  # read once, by the System
    finally:
        m.close()


def test_get_reads_a_true_boolean_as_true():
    """With thrust clipped to half the weight, the controller's thrust limit clips from the first
    step on, and controller.saturated reads as True (not 1)."""
    s = _flight()
    s.set("controller.thrust_limit", 0.5)
    m = Master(s, stop_time=0.01)
    try:
        m.step_until(0.001)
        assert m.get("controller.saturated") is True
        assert m.get("controller.thrust_cmd") == pytest.approx(0.5 * m.get("controller.mass") * m.get("controller.g"), rel=0.01)
    finally:
        m.close()


def test_the_grid_tolerances_include_their_edges():
    """A time within the tolerance of a grid point is on it, the edge included: 1e-6 steps for
    a start time and for step_until, 1e-9 of the stop time (at least 1 s) for the stop time.
    With 1 s steps, 1e-6 s and 1e-9 s are exactly those edges in floating point, and a hair
    beyond them is refused."""
    s = _flight()
    assert Master(s, step=1.0, start_time=1e-6, stop_time=3.0).i0 == 0
    with pytest.raises(CosimError, match="not on the step grid"):
        Master(s, step=1.0, start_time=1.0000001e-6, stop_time=3.0)
    m = Master(s, step=1.0, stop_time=3.0)
    try:
        m.step_until(1e-6)
        assert m.time == 0.0
        with pytest.raises(CosimError, match="not a communication point"):
            m.step_until(1.0000001e-6)
    finally:
        m.close()
    for stop, ok in ((1e-9, True), (1.0000001e-9, False)):
        m = Master(s, step=1.0, stop_time=stop)
        try:
            if ok:
                assert m.start()._session.n == 0
            else:
                with pytest.raises(CosimError, match="not a whole number of steps"):
                    m.start()
        finally:
            m.close()


def test_a_unit_given_by_the_declared_type_is_the_variables_unit():
    """FMI lets a Real take its unit from its declaredType (a SimpleType), as other tools'
    FMUs often do; ours write it on the variable. Both are read, the variable's own first; a
    variable with neither has ''."""
    from fmpy.model_description import SimpleType

    from wriggle.orchestrator.units import variable_unit

    s = _flight()
    md = s.components["rigid_body"].md
    yaw = next(v for v in md.modelVariables if v.name == "yaw")
    yaw.unit, yaw.declaredType = None, SimpleType(name="Angle", type="Real", unit="rad")
    thrust = next(v for v in s.components["controller"].md.modelVariables if v.name == "thrust_cmd")
    thrust.declaredType = SimpleType(name="Force", type="Real", unit="kN")
    phase = next(v for v in s.components["controller"].md.modelVariables if v.name == "wriggle_phase")
    phase.unit = None  # a Real with neither
    assert Master(s, variables=["rigid_body.yaw", "controller.thrust_cmd"]).units == {
        "rigid_body.yaw": "rad", "controller.thrust_cmd": "N"}
    assert variable_unit(phase) == ""


def test_variables_by_short_name_units_and_inputs_are_resolved_or_refused_by_name():
    m = Master(_flight(), variables=["yaw", "controller.thrust_cmd"])
    assert m.variables == ["rigid_body.yaw", "controller.thrust_cmd"]
    assert m.units == {"rigid_body.yaw": "rad", "controller.thrust_cmd": "N"}
    with pytest.raises(CosimError, match="--variables nope: no component has an output of that name"):
        Master(_flight(), variables=["nope"])
    with pytest.raises(CosimError, match="--variables mode: no component has an output"):
        Master(_flight(), variables=["mode"])  # a parameter of that name is not an output
    h = shipped("heading")  # the body and the sensors both output yaw
    with pytest.raises(CosimError, match=r"--variables yaw: ambiguous, an output of rigid_body, sensors; write "
                                           r"rigid_body.yaw or sensors.yaw"):
        Master(h, variables=["yaw"])
    # a variable of any type is recorded as its type (an Integer parameter here)
    r = run(_flight(), stop_time=0.001, variables=["controller.mode", "rigid_body.yaw"])
    assert r["controller.mode"].dtype == np.int64 and r.types["controller.mode"] == "int32"
    assert list(r["controller.mode"]) == [_flight().value("controller.mode")] * 11
    # played inputs: Real and unconnected, finite increasing times, on the grid from the origin
    sp = "controller.yaw_setpoint"
    h.start_time = 0.5  # the grid's origin
    m = Master(h, stop_time=0.6, inputs={sp: [(0.0, 0.1), (0.52, 0.2), (0.55004, 0.3)]})
    assert sorted(m.inputs) == [0, 200, 501]  # before the start: from the start; up to the next point
    with pytest.raises(CosimError, match="has no input 'nope'"):
        Master(h, inputs={"controller.nope": [(0.0, 1.0)]})
    for bad, why in [({"controller.mode": [(0.0, 1)]}, "a signal drives an input; controller.mode is a parameter"),
                     ({"controller.kp_attitude": [(0.0, 1.0)]}, "controller.kp_attitude is a parameter"),
                     ({sp: []}, "the times must be finite and increasing"),
                     ({sp: [(0.2, 0.0), (0.1, 1.0)]}, "the times must be finite and increasing"),
                     ({sp: [(math.nan, 0.0)]}, "the times must be finite"),
                     ({"rigid_body.torque_x": [(0.0, 0.0)]}, "the input is connected")]:
        with pytest.raises(CosimError, match=why):
            Master(h, inputs=bad)


def test_the_compiled_loop_steps_fmi3_components_as_fmi2_ones():
    """The kernel's FMI 3 entry points (fmi3DoStep, fmi3GetFloat64, fmi3SetFloat64), mixed with
    FMI 2 components: the FMI 2 rows bit for bit while the body moves."""
    from wriggle.systems import use_fmi_version

    s = _flight()
    s.set("controller.wriggle_start_time", 0.01)
    a = run(s, stop_time=0.03, progress=False)
    use_fmi_version(s, 3, ["rigid_body", "wing_aero"])
    b = run(s, stop_time=0.03, progress=False)
    assert np.array_equal(a.data, b.data) and np.ptp(a["rigid_body.roll"]) > 0


@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_result_midway_leaves_the_fmus_at_the_point_reported(engine):
    """result() after step_until(0.01) records that point and steps no further: the FMUs'
    outputs then are those at 0.01 s."""
    m = master(engine, _flight(), stop_time=0.05, summary=True)
    m.step_until(0.01)
    before = m.get("rigid_body.pos_z"), m.get("controller.thrust_cmd")
    r = m.result()
    assert (m.get("rigid_body.pos_z"), m.get("controller.thrust_cmd")) == before and r.time[-1] == pytest.approx(0.01)
    m.close()


def test_dotted_variable_names_of_a_wrapped_system_resolve_at_the_first_dot(tmp_path):
    """An FMU whose variables have dots in their names (Modelica-style; here our exported
    system FMU, whose variables are <instance>.<variable>): `robot.rigid_body.yaw` is the
    variable rigid_body.yaw of the instance robot, for recording, units, played inputs, get(),
    set() and sweep grids; the run gives the unwrapped system's numbers bit for bit."""
    from wriggle.orchestrator import System
    from wriggle.orchestrator import sweep as sw
    from wriggle.orchestrator.export import export_fmu

    plain = shipped("kinematics")
    plain.set("controller.wriggle_start_time", 0.005)
    export_fmu(plain, tmp_path / "robot.fmu")
    wrapped = System("wrapped", stop_time=0.02)
    wrapped.add("robot", tmp_path / "robot.fmu")
    sp = [(0.0, 0.0), (0.01, 0.3)]
    m = Master(wrapped, variables=["robot.rigid_body.yaw", "robot.controller.thrust_cmd"],
               inputs={"robot.controller.yaw_setpoint": sp})
    assert m.units == {"robot.rigid_body.yaw": "rad", "robot.controller.thrust_cmd": "N"}
    m.step_until(0.01)
    assert m.get("robot.rigid_body.yaw") != 0.0
    m.set("robot.controller.yaw_setpoint", 0.3)
    r = m.result()
    m.close()
    ref = run(plain, stop_time=0.01, progress=False, variables=["rigid_body.yaw", "controller.thrust_cmd"])
    assert np.array_equal(r.data, ref.data) and np.ptp(r.data[:, 0]) > 0
    assert sw.parse_grid("robot.controller.wriggle_phase=0:90deg:3", wrapped) == (
        "robot.controller.wriggle_phase", [0.0, math.pi / 4, math.pi / 2])


def test_an_ssp_written_anywhere_is_a_standard_archive(tmp_path):
    """write_ssp makes the folders it needs; the archive has SystemStructure.ssd at its root
    (the name SSP 1.0 requires, case included), an XML declaration of its UTF-8 encoding, the
    FMUs under resources/, every member deflated, and it loads back to the same system."""
    import zipfile

    from wriggle.orchestrator import load, write_ssp

    s = shipped("flight")
    path = write_ssp(s, tmp_path / "a" / "b" / "flight.ssp")
    assert path == tmp_path / "a" / "b" / "flight.ssp" and path.is_file()
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
        assert names[0] == "SystemStructure.ssd"
        assert sorted(names[1:]) == sorted(f"resources/{c.fmu.name}" for c in s.components.values())
        assert all(i.compress_type == zipfile.ZIP_DEFLATED for i in z.infolist())
        assert z.read("SystemStructure.ssd").startswith(b"<?xml version='1.0' encoding='UTF-8'?>\n<ssd:SystemStructure")
    back = load(path)
    assert sorted(back.components) == sorted(s.components) and back.connections == s.connections


def test_start_values_reach_the_fmu_through_the_setter_of_their_type():
    """Each start value goes to the setter of its variable's type, as that type (fmpy passes
    them to C as they are), and a failing call names the variable; on stand-ins for the FMU,
    for FMI 2 and FMI 3 (whose Enumeration is an Int64 and whose sized types have setters of
    their own)."""
    from types import SimpleNamespace

    from wriggle.orchestrator.fmu import Fmu

    variables = {"x": ("Real", 3), "on": ("Boolean", 5), "off": ("Boolean", 6), "mode": ("Integer", 7),
                 "kind": ("Enumeration", 8), "name": ("String", 9)}
    calls = []

    def setter(name):
        def f(vr, values):
            calls.append((name, vr, values, [type(v) for v in values]))
        f.__name__ = name
        return f

    def stub(version, setters):
        return SimpleNamespace(version=version, name="c", slave=SimpleNamespace(**{n: setter(n) for n in setters}),
                               call=lambda what, fn, *args: (calls.append(what), fn(*args)))

    two = stub(2, ("setReal", "setBoolean", "setInteger", "setString"))
    for n, value in {"x": 2, "on": 1, "off": 0, "mode": 3.0, "kind": 2, "name": "a"}.items():
        Fmu.set_value(two, SimpleNamespace(name=n, type=variables[n][0], valueReference=variables[n][1]), value)
    assert calls == ["setting x", ("setReal", [3], [2.0], [float]),
                     "setting on", ("setBoolean", [5], [True], [bool]),
                     "setting off", ("setBoolean", [6], [False], [bool]),
                     "setting mode", ("setInteger", [7], [3], [int]),
                     "setting kind", ("setInteger", [8], [2], [int]),
                     "setting name", ("setString", [9], ["a"], [str])]
    calls.clear()
    three = stub(3, ("setFloat64", "setInt64", "setUInt8", "setFloat32"))
    for n, t, value in (("kind", "Enumeration", 2), ("u", "UInt8", 255.0), ("f", "Float32", 1), ("a", "Real", [1, 2])):
        Fmu.set_value(three, SimpleNamespace(name=n, type=t, valueReference=1), value)
    assert calls == ["setting kind", ("setInt64", [1], [2], [int]), "setting u", ("setUInt8", [1], [255], [int]),
                     "setting f", ("setFloat32", [1], [1.0], [float]),
                     "setting a", ("setFloat64", [1], [1.0, 2.0], [float, float])]


def test_a_component_without_parameters_starts_from_its_fmus_values():
    """The flight system sets the body's b_w to 0 (the wings' drag is the aero FMU's); a system
    that sets nothing on the body runs it with the FMU's own start values (b_w 2e-4)."""
    s = _flight()
    assert s.parameters.pop("rigid_body") == {"b_w": 0.0, "yaw_damping": 0.0}
    m = Master(s, stop_time=0.01)
    try:
        m.step_until(0.005)
        assert m.get("rigid_body.b_w") == 2e-4 and m.get("rigid_body.yaw_damping") == 0.0
    finally:
        m.close()


def test_step_until_counts_points_from_the_systems_start():
    """On a system that starts at 0.5 s the grid is 0.5 + i h: step_until(0.52) is 200 steps on."""
    s = _flight()
    s.start_time = 0.5
    m = Master(s, stop_time=0.6)
    try:
        m.step_until(0.52)
        assert m.time == pytest.approx(0.52, abs=1e-12)
        r = m.result()
        assert r.steps == 200 and r.rows == 201 and r.time[0] == 0.5
    finally:
        m.close()



def test_master_set_checks_a_value_as_the_system_does():
    """Between steps, a value outside the declared range, or a string with a unit of another
    quantity, is refused in one line before it reaches the FMU (the run goes on); a value with
    a unit is converted; the run continues and completes."""
    m = Master(_flight(), stop_time=0.002)
    try:
        m.step_until(0.001)
        with pytest.raises(CosimError, match=r"controller.wriggle_phase = 90 rad is outside its range .*"
                                               r"looks like degrees: write 90deg"):
            m.set("controller.wriggle_phase", 90)
        with pytest.raises(CosimError, match=r"'5mm' is in mm, but controller.wriggle_phase is in rad"):
            m.set("controller.wriggle_phase", "5mm")
        with pytest.raises(CosimError, match="is not a valid Real value"):
            m.set("controller.wriggle_phase", "fast")
        m.set("controller.wriggle_phase", "-90deg")
        assert m.get("controller.wriggle_phase") == pytest.approx(-math.pi / 2, rel=1e-15)
        m.step_until(0.002)
        assert m.result().completed
    finally:
        m.close()


def test_a_saved_state_is_refused_by_a_master_of_another_configuration():
    """A state saved with wriggle_frequency 10 Hz restored into a Master whose system says 12:
    the FMUs would keep 10 while the summary analysed 12, so it is refused naming the parameter,
    and the FMUs are left as they were (the run then is the fresh one's). A value the master
    itself set between steps before saving is its own: restoring that state into it is fine."""
    import numpy as np

    from wriggle.orchestrator import Master, CosimError
    from wriggle.systems import shipped

    s = shipped("flight")
    s.set("controller.wriggle_start_time", 0.01)
    first = Master(s, stop_time=0.02)
    first.step_until(0.01)
    first.set("controller.wriggle_phase", -1.0)
    first.step_until(0.02)
    blobs = first.save_state()
    first.close()
    other = shipped("flight")
    other.set("controller.wriggle_start_time", 0.01)
    other.set("controller.wriggle_frequency", 12.0)

    def fresh(system):
        m = Master(system, start_time=0.02, stop_time=0.03)
        m.initialize()
        return m
    m = fresh(other)
    with pytest.raises(CosimError, match=r"the saved state is of another configuration: controller.wriggle_frequency "
                                           r"is 10 in the state, 12 in this system"):
        m.restore_state(blobs)
    assert m.get("controller.wriggle_frequency") == 12.0
    r = m.run(progress=False)
    m.close()
    m = fresh(other)
    ref = m.run(progress=False)
    m.close()
    assert np.array_equal(r.data, ref.data)  # left as it was: the fresh run's rows
    # the same system, its phase set by the master that saved: refused by a fresh master (its
    # system says otherwise), restored by one that set the same value
    m = fresh(s)
    with pytest.raises(CosimError, match="controller.wriggle_phase is -1 in the state"):
        m.restore_state(blobs)
    m.set("controller.wriggle_phase", -1.0)
    m.restore_state(blobs)
    m.close()
