"""Sweeps: the Cartesian product of grids and seeds, the same rows serial, on a pool and on
Dask, a failing run reported without stopping the sweep, the streaming CSV and its resume,
and stopping a pool."""
import math

import numpy as np
import pytest

from wriggle.systems import shipped
from wriggle import sweep_rows
from wriggle.orchestrator import sweep as sw
from helpers import ssp_bytes


@pytest.fixture(scope="module")
def small():
    s = shipped("stroke-averaged")
    s.set("rigid_body.disturbance_torque_std", 5e-8)
    return sweep_rows.sweep(s, grids=[("controller.wriggle_frequency", [5.0, 10.0]),
                                         ("controller.wriggle_phase", [1.5708, -1.5708])],
                    seeds=2, stop_time=0.2)


def test_grid_points_are_the_cartesian_product(small):
    pts = small.points()
    assert len(pts) == 8
    assert {(p["controller.wriggle_frequency"], p["controller.wriggle_phase"], p[sweep_rows.SEED_PARAMETER]) for p in pts} \
        == {(f, d, k) for f in (5.0, 10.0) for d in (1.5708, -1.5708) for k in (1, 2)}
    assert sw.parse_grid("controller.wriggle_phase=0:3.1416:13")[1][12] == pytest.approx(3.1416)
    with pytest.raises(sw.CosimError, match="start:stop:count"):
        sw.parse_grid("controller.x=1:2")


def test_a_grid_is_refused_unless_it_is_one_dotted_key_one_equals_and_numbers():
    """The key is everything before the first '=', and needs an instance and a variable; a
    value with a unit and no system to check it against is converted to SI by the unit alone;
    a bad value is named with its --grid key."""
    for text in ["wriggle_phase=1,2", "controller.wriggle_phase", "controller.wriggle_phase=",
                 "controller.wriggle_phase=1=2"]:
        with pytest.raises(sw.CosimError, match=r"^--grid "):
            sw.parse_grid(text)
    assert sw.parse_grid("controller.wriggle_phase=90deg,-45deg") == (
        "controller.wriggle_phase", [pytest.approx(math.pi / 2, rel=1e-15), pytest.approx(-math.pi / 4, rel=1e-15)])
    with pytest.raises(sw.CosimError, match=r"^--grid controller.wriggle_phase: 'x1' is not a valid Real"):
        sw.parse_grid("controller.wriggle_phase=0,x1")
    # start:stop:count, both ends included; one point is the start; the end is checked even then
    assert sw.parse_grid("controller.wriggle_phase=5:9:2")[1] == [5.0, 9.0]
    assert sw.parse_grid("controller.wriggle_phase=5:9:1")[1] == [5.0]
    for bad in ("5:9:0", "5:x:1", "5:9:1.5"):
        with pytest.raises(sw.CosimError, match=r"^--grid "):
            sw.parse_grid(f"controller.wriggle_phase={bad}")


@pytest.mark.slow
def test_serial_pool_and_dask_give_the_same_numbers(small):
    pytest.importorskip("distributed")
    serial = sw.execute(small, engine="serial", progress=False)
    pool = sw.execute(small, engine="pool", workers=2, progress=False)
    dask = sw.execute(small, engine="dask", dask="local", workers=2, progress=False)
    assert all(r["status"] == "ok" for r in serial)
    for a, b, c in zip(serial, pool, dask):
        for k in sweep_rows.SUMMARY:
            assert a[k] == b[k] == c[k] or all(math.isnan(x[k]) for x in (a, b, c)), k
    # the seeds matter: the disturbance differs between seeds
    assert serial[0]["mean_yaw_rate_deg_s"] != serial[1]["mean_yaw_rate_deg_s"]


@pytest.mark.slow
def test_serial_and_pool_give_the_same_rows(small):
    serial = sw.execute(small, engine="serial", progress=False)
    pool = sw.execute(small, engine="pool", workers=2, progress=False)
    assert [r["status"] for r in serial] == ["ok"] * 8
    for a, b in zip(serial, pool):
        for k in sweep_rows.SUMMARY:
            assert a[k] == b[k] or (math.isnan(a[k]) and math.isnan(b[k])), k


def test_a_failing_run_is_reported_and_the_sweep_goes_on():
    """The second point's body (inertia 1e-15 kg m^2) spins beyond any range once the torque
    starts at 0.05 s: it fails mid-run, after initializing and stepping, and is recorded with
    its error and no numbers; the points on either side still run and have their numbers."""
    s = shipped("kinematics")
    s.set("controller.wriggle_start_time", 0.05)
    rows = sw.execute(sweep_rows.sweep(s, grids=[("rigid_body.J1", [1.42e-9, 1e-15, 1.42e-9])], stop_time=0.1),
                      engine="pool", progress=False)
    assert [r["status"] for r in rows] == ["ok", "failed", "ok"]
    assert "failed at t = 0.05" in rows[1]["error"], rows[1]["error"]  # mid-run, not at initialization
    assert all(math.isnan(rows[1][k]) for k in sweep_rows.SUMMARY)
    for r in (rows[0], rows[2]):
        assert math.isfinite(r["roll_amplitude_deg"]) and r["roll_amplitude_deg"] > 0


@pytest.mark.slow
def test_pool_rows_are_in_submission_order_when_runs_take_unequal_times():
    """Points whose runs take very different times (internal steps of 2 us against 0.1 ms, 50x
    the work) finish out of order on the pool; each row must still be its own point's, as the
    serial loop gives them. The frequencies make every point's numbers different, so a row
    stored in completion order would not match."""
    s = shipped("stroke-averaged")
    grid = [("controller.wriggle_frequency", [5.0, 10.0, 20.0]), ("rigid_body.max_step", [2e-6, 1e-4])]
    sweep = sweep_rows.sweep(s, grids=grid, stop_time=0.3)
    serial = sw.execute(sweep, engine="serial", progress=False)
    pool = sw.execute(sweep, engine="pool", workers=2, progress=False)
    assert len({round(r["roll_amplitude_deg"], 9) for r in serial}) == 3
    for a, b in zip(serial, pool):
        assert a["controller.wriggle_frequency"] == b["controller.wriggle_frequency"]
        assert a["rigid_body.max_step"] == b["rigid_body.max_step"]
        for k in sweep_rows.SUMMARY:
            assert a[k] == b[k] or (math.isnan(a[k]) and math.isnan(b[k])), k


@pytest.fixture
def tiny():
    s = shipped("kinematics")
    s.set("controller.wriggle_start_time", 0.02)
    return sweep_rows.sweep(s, grids=[("controller.wriggle_phase", [0.0, 1.0, 2.0])], stop_time=0.06)


def test_a_failing_point_is_a_failed_row_in_process():
    """run_point itself (what each worker runs): a run that fails mid-run and a point that
    cannot even be set are rows of status 'failed' with the error's first line and NaN numbers."""
    s = shipped("kinematics")
    s.set("controller.wriggle_start_time", 0.05)
    data = ssp_bytes(s)
    mid = sw.run_point(data, {"rigid_body.J1": 1e-15}, {}, 0.1, None, sweep_rows.SummaryRow())
    assert mid["status"] == "failed" and "failed at t = 0.05" in mid["error"], mid["error"]
    assert all(math.isnan(mid[k]) for k in sweep_rows.SUMMARY)
    bad = sw.run_point(data, {"rigid_body.no_such": 1.0}, {}, 0.1, None, sweep_rows.SummaryRow())
    assert bad["status"] == "failed" and bad["error"].startswith("CosimError: ") and "no_such" in bad["error"]
    assert "\n" not in bad["error"] and all(math.isnan(bad[k]) for k in sweep_rows.SUMMARY)
    ok = sw.run_point(data, {"rigid_body.J1": 1.42e-9}, {}, 0.1, None, sweep_rows.SummaryRow())
    assert ok["status"] == "ok" and ok["error"] == "" and set(sweep_rows.SUMMARY) <= set(ok)
    assert math.isfinite(ok["roll_amplitude_deg"]) and ok["roll_amplitude_deg"] > 0
    assert ok["net_yaw_change_deg"] != 0.0


def test_a_stop_request_makes_interrupted_rows_and_stops_a_serial_sweep(tiny):
    from wriggle.orchestrator.master import StopRequest

    StopRequest.request("interrupted by SIGTERM")
    try:
        row = sw.run_point(tiny.system_bytes, tiny.points()[0], {}, 0.06, None, sweep_rows.SummaryRow())
        assert row["status"] == "interrupted" and row["error"] == ""
        assert all(math.isnan(row[k]) for k in sweep_rows.SUMMARY)
        with pytest.raises(sw.Interrupted) as exc:
            sw.execute(tiny, engine="serial", progress=False)
        assert (exc.value.reason, exc.value.finished, exc.value.total) == ("interrupted by SIGTERM", 0, 3)
    finally:
        StopRequest.clear()


def test_the_summary_csv_streams_resumes_and_refuses_another_sweep(tiny, tmp_path, monkeypatch):
    """Interrupted after its first run, a sweep leaves that row in the partial file; resumed, it
    runs only the other points and writes the CSV a sweep run in one go writes, byte for byte."""
    from wriggle.orchestrator.master import StopRequest

    keys = ["controller.wriggle_phase"]
    whole = tmp_path / "whole.csv"
    rows = sw.run_to_csv(tiny, whole, keys, engine="serial", progress=False)
    assert [r["status"] for r in rows] == ["ok"] * 3
    text = whole.read_text().splitlines()
    assert text[0].split(",") == sw.columns_of(keys, sweep_rows.SUMMARY) == ["run", *keys, *sweep_rows.SUMMARY, "status", "error",
                                                                             "experiment"]
    assert [line.split(",")[:2] for line in text[1:]] == [["0", "0.0"], ["1", "1.0"], ["2", "2.0"]]
    assert all(line.endswith(f",ok,,{tiny.identity()}") for line in text[1:])
    back = sw._parse_row(dict(zip(sw.columns_of(keys, sweep_rows.SUMMARY), text[2].split(","))))
    assert math.isfinite(rows[1]["roll_amplitude_deg"]) and rows[1]["roll_amplitude_deg"] > 0
    assert back["roll_amplitude_deg"] == rows[1]["roll_amplitude_deg"] and back["status"] == "ok"  # repr: exact

    real, calls, stop = sw.run_point, [], [True]

    def first_then_stop(*a, **kw):
        calls.append(a[1]["controller.wriggle_phase"])
        r = real(*a, **kw)
        if stop[0]:
            StopRequest.request("interrupted")
        return r

    out = tmp_path / "deep" / "er" / "sweep.csv"  # folders made
    monkeypatch.setattr(sw, "run_point", first_then_stop)
    try:
        with pytest.raises(sw.Interrupted) as exc:
            sw.run_to_csv(tiny, out, keys, engine="serial", progress=False)
    finally:
        StopRequest.clear()
        stop[0] = False
    assert (exc.value.finished, exc.value.total, exc.value.resumed) == (1, 3, 0)
    partial = exc.value.partial
    assert partial.read_text().splitlines() == text[:2] and not out.exists()
    # a second sweep to the same file while the first holds it: refused
    holder = sw.SweepCsv(out, keys, sweep_rows.SUMMARY, tiny.points(), resume=True, identity=tiny.identity())
    with pytest.raises(sw.CosimError, match="another sweep is writing"):
        sw.SweepCsv(out, keys, sweep_rows.SUMMARY, tiny.points(), resume=True, identity=tiny.identity())
    holder.close()
    # a kill mid-line: the cut line is dropped, its point runs again
    partial.write_text(partial.read_text() + "1,1.0,12.5")
    calls.clear()
    again = sw.run_to_csv(tiny, out, keys, resume=True, engine="serial", progress=False)
    assert calls == [1.0, 2.0]  # only the points not finished
    assert out.read_text() == whole.read_text() and not partial.exists()
    assert again[0]["roll_amplitude_deg"] == rows[0]["roll_amplitude_deg"]
    # resuming from a finished CSV runs nothing; another grid is refused
    calls.clear()
    sw.run_to_csv(tiny, out, keys, resume=True, engine="serial", progress=False)
    assert calls == [] and out.read_text() == whole.read_text()
    other = sw.Sweep(tiny.system_bytes, sweep_rows.SummaryRow(), grids=[("controller.wriggle_phase", [0.0, 5.0, 2.0])], stop_time=0.06)
    with pytest.raises(sw.CosimError, match="run 1 has other parameter values"):
        sw.run_to_csv(other, out, keys, resume=True, engine="serial", progress=False)
    with pytest.raises(sw.CosimError, match="not the same sweep"):
        sw.run_to_csv(tiny, out, ["controller.wriggle_frequency"], resume=True, engine="serial", progress=False)


def test_pool_workers_leave_sigint_to_the_sweep_and_stop_on_sigterm():
    """_worker_init in this process (then undone): SIGINT ignored, SIGTERM a stop request."""
    import os
    import signal

    from wriggle.orchestrator.master import StopRequest

    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    StopRequest.request("stale")
    try:
        sw._worker_init()
        assert StopRequest.reason is None  # a worker starts with no request
        assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN
        os.kill(os.getpid(), signal.SIGTERM)
        assert StopRequest.reason == "interrupted by SIGTERM"
    finally:
        signal.signal(signal.SIGINT, before[0])
        signal.signal(signal.SIGTERM, before[1])
        StopRequest.clear()


def test_stopping_a_pool_ends_every_worker_and_cancels_the_rest():
    import time
    from concurrent.futures import ProcessPoolExecutor

    ex = ProcessPoolExecutor(max_workers=2)
    busy = [ex.submit(time.sleep, 60) for _ in range(2)]
    queued = [ex.submit(time.sleep, 60) for _ in range(4)]
    while not all(f.running() for f in busy):
        time.sleep(0.05)
    procs = list(ex._processes.values())
    sw._stop_pool(ex, {f: k for k, f in enumerate([*busy, *queued])}, grace=5.0)
    # gone or a zombie, by the kernel's account: is_alive() can report a worker that the pool's
    # own thread has just reaped as alive (both wait on it; the loser sees ECHILD)
    def dead(pid):
        try:
            with open(f"/proc/{pid}/stat") as f:
                return f.read().rsplit(")", 1)[1].split()[0] in ("Z", "X")
        except FileNotFoundError:
            return True

    assert len(procs) == 2 and all(dead(p.pid) for p in procs)  # SIGTERM, or SIGKILL after the grace
    # the pool hands up to max_workers + 1 calls on to its queue before a worker takes them
    # (concurrent.futures' EXTRA_QUEUED_CALLS), so only the rest can still be cancelled; none ran
    assert sum(f.cancelled() for f in queued) >= len(queued) - 3
    assert not any(f.done() and not f.cancelled() and f.exception() is None for f in queued)


def test_pool_stop_cancels_signals_waits_out_the_grace_then_kills(monkeypatch):
    """_stop_pool's contract on stand-ins for the pool, its futures and its processes (the real
    pool's test above is left out of mutation runs): every pending run is cancelled, every worker
    is sent SIGTERM (one already gone is skipped), the pool is shut down without waiting and with
    its queue cancelled, each worker is given what is left of one shared grace, and one still
    alive after it is killed and then reaped."""
    import signal

    now = [100.0]
    monkeypatch.setattr(sw.time, "monotonic", lambda: now[0])
    calls = []

    class Proc:
        def __init__(self, pid, stubborn, takes):
            self.pid, self.stubborn, self.takes, self.alive = pid, stubborn, takes, True

        def join(self, timeout=None):
            calls.append(("join", self.pid, timeout))
            now[0] += self.takes if timeout is not None else 0.0
            if timeout is None or not self.stubborn:
                self.alive = False

        def is_alive(self):
            return self.alive

        def kill(self):
            calls.append(("kill", self.pid))

    class Future:
        def __init__(self):
            self.cancelled = 0

        def cancel(self):
            self.cancelled += 1

    procs = {1: Proc(11, False, 3.0), 2: Proc(12, True, 7.0), 3: Proc(13, False, 0.0)}

    class Pool:
        _processes = procs

        def shutdown(self, wait=True, cancel_futures=False):
            calls.append(("shutdown", wait, cancel_futures))

    def kill(pid, sig):
        calls.append(("signal", pid, sig))
        if pid == 13:
            raise ProcessLookupError(pid)

    monkeypatch.setattr(sw.os, "kill", kill)
    futures = [Future() for _ in range(3)]
    sw._stop_pool(Pool(), {f: k for k, f in enumerate(futures)}, grace=8.0)
    assert [f.cancelled for f in futures] == [1, 1, 1]
    assert calls == [("signal", 11, signal.SIGTERM), ("signal", 12, signal.SIGTERM), ("signal", 13, signal.SIGTERM),
                     ("shutdown", False, True),
                     ("join", 11, 8.0),  # the whole grace for the first
                     ("join", 12, 5.0),  # what the first left of it
                     ("kill", 12), ("join", 12, None),  # stubborn: killed, then reaped
                     ("join", 13, 0.0)]  # the grace is spent: no wait, never negative
    calls.clear()
    sw._stop_pool(type("NoProcesses", (), {"_processes": None, "shutdown": Pool.shutdown})(), {})
    sw._stop_pool(type("NoAttribute", (), {"shutdown": Pool.shutdown})(), {})
    assert calls == [("shutdown", False, True)] * 2  # a pool that never started a worker, or has no such attribute
    calls.clear()
    procs.clear()
    procs[1] = Proc(21, True, 0.0)
    sw._stop_pool(Pool(), {})
    assert calls == [("signal", 21, signal.SIGTERM), ("shutdown", False, True), ("join", 21, 10.0), ("kill", 21),
                     ("join", 21, None)]  # the default grace: 10 s


def test_the_partial_csv_is_read_as_written_and_damage_is_handled(tiny, tmp_path):
    """_parse_row gives back what _line wrote (exactly, and without the run index); resuming
    prefers the partial file to an older complete CSV; a line cut inside its error text (all
    its fields there) is dropped; a short line mid-file is skipped and the rows after it kept;
    a run index past the sweep's points is refused naming the file; the file is rw-r--r--;
    a sweep not asked to resume starts over."""
    import os

    keys = ["controller.wriggle_phase"]
    cols = sw.columns_of(keys, sweep_rows.SUMMARY)
    row = {"controller.wriggle_phase": 1.0, **{k: 0.1 * i for i, k in enumerate(sweep_rows.SUMMARY)}, "status": "failed",
           "error": "ValueError: x"}
    row["roll_amplitude_deg"] = math.nan
    line = sw._line(7, row, cols, "0123456789abcdef")
    assert line[0] == 7 and line[-3:] == ["failed", "ValueError: x", "0123456789abcdef"] and "nan" in line
    back = sw._parse_row(dict(zip(cols, [str(x) for x in line])))
    assert "run" not in back and back.keys() == row.keys() and back["status"] == "failed"
    assert all(back[k] == row[k] or (math.isnan(back[k]) and math.isnan(row[k])) for k in row)

    out = tmp_path / "s.csv"
    whole = sw.run_to_csv(tiny, out, keys, engine="serial", progress=False)
    lines = out.read_text().splitlines()
    partial = sw.partial_path(out)
    ran = []
    real = sw.run_point

    def counting(*a, **kw):
        ran.append(a[1]["controller.wriggle_phase"])
        return real(*a, **kw)

    sw.run_point = counting
    try:
        # the partial file's one row wins over the older complete CSV beside it
        partial.write_text("\r\n".join(lines[:2]) + "\r\n")
        sw.run_to_csv(tiny, out, keys, resume=True, engine="serial", progress=False)
        assert ran == [1.0, 2.0]
        # a failed row cut inside its error: all fields there, but the line has no end
        failed = lines[2].replace(",ok,", ",failed,RuntimeError: something went wrong")
        ran.clear()
        partial.write_text("\r\n".join([lines[0], lines[1], failed[:-5]]))
        sw.run_to_csv(tiny, out, keys, resume=True, engine="serial", progress=False)
        assert ran == [1.0, 2.0]
        # a short line mid-file is skipped; the rows after it count
        ran.clear()
        partial.write_text("\r\n".join([lines[0], lines[1], "2,2.0", lines[3]]) + "\r\n")
        sw.run_to_csv(tiny, out, keys, resume=True, engine="serial", progress=False)
        assert ran == [1.0] and out.read_text().splitlines() == lines
        # not resuming: everything runs again, the old rows are dropped
        ran.clear()
        partial.write_text("\r\n".join(lines[:2]) + "\r\n")
        sw.run_to_csv(tiny, out, keys, engine="serial", progress=False)
        assert ran == [0.0, 1.0, 2.0]
        ran.clear()
        sink = sw.SweepCsv(out, keys, sweep_rows.SUMMARY, tiny.points())
        assert sink.done == {}
        sink.close()
    finally:
        sw.run_point = real
    assert [r["status"] for r in whole] == ["ok"] * 3
    partial.write_text("\r\n".join([lines[0], "3" + lines[1][1:]]) + "\r\n")  # run 3 of 3 points
    with pytest.raises(sw.CosimError, match=rf"{partial.name}: run 3 has other parameter values"):
        sw.SweepCsv(out, keys, sweep_rows.SUMMARY, tiny.points(), resume=True)
    partial.write_text("run,x\r\n")
    with pytest.raises(sw.CosimError, match=rf"{partial.name} has the columns run,x"):
        sw.SweepCsv(out, keys, sweep_rows.SUMMARY, tiny.points(), resume=True)
    partial.unlink()
    old = os.umask(0o022)
    try:
        sink = sw.SweepCsv(tmp_path / "m.csv", keys, sweep_rows.SUMMARY, tiny.points())
        assert os.stat(sink.partial).st_mode & 0o777 == 0o644
        sink.close()
    finally:
        os.umask(old)


def test_an_interrupted_sweep_says_why():
    exc = sw.Interrupted("interrupted by SIGTERM", 2, 5)
    assert str(exc) == "interrupted by SIGTERM" and (exc.finished, exc.total) == (2, 5)


def test_the_sweep_bar_shows_runs_done_time_and_what_is_left(monkeypatch, capsys):
    """The bar counts the finished runs against the total, fills 30 columns in proportion, and
    estimates the time left from the mean time per run so far; disabled, it writes nothing."""
    clock = [100.0]
    monkeypatch.setattr(sw.time, "perf_counter", lambda: clock[0])
    bar = sw._Bar(4, True)
    for dt in (3.0, 1.0, 2.0, 2.0):
        clock[0] += dt
        bar.tick()
    bar.done()
    out = capsys.readouterr().err
    assert out == ("\r  [#######                       ] 1/4 runs,    3.0 s, about    9.0 s left "
                   "\r  [###############               ] 2/4 runs,    4.0 s, about    4.0 s left "
                   "\r  [######################        ] 3/4 runs,    6.0 s, about    2.0 s left "
                   "\r  [##############################] 4/4 runs,    8.0 s, about    0.0 s left \n")
    quiet = sw._Bar(4, False)
    quiet.tick()
    quiet.done()
    assert quiet.done_n == 1 and capsys.readouterr().err == ""



def _tiny(setting=None, stop_time=0.06, name="kinematics"):
    s = shipped(name)
    s.set("controller.wriggle_start_time", 0.02)
    if setting:
        s.set(*setting)
    return sweep_rows.sweep(s, grids=[("controller.wriggle_phase", [0.0, 1.0, 2.0])], stop_time=stop_time)


@pytest.mark.slow
def test_a_sweeps_identity_is_its_whole_experiment_and_the_same_for_the_same_one():
    """The same sweep built twice has one identity (so that a resume can match it); a setting
    of the system, the stop time, the step, the task's settings, another FMU or another system
    each give another."""
    base = _tiny().identity()
    assert _tiny().identity() == base and len(base) == 16
    others = [_tiny(("controller.wriggle_frequency", 12.0)).identity(), _tiny(stop_time=0.07).identity(),
              sweep_rows.sweep(shipped("kinematics"), grids=[("controller.wriggle_phase", [0.0, 1.0, 2.0])],
                           stop_time=0.06).identity()]
    t = _tiny()
    t.step = 2e-4
    others.append(t.identity())
    t = _tiny()
    t.task = sweep_rows.SummaryRow(hold_after=1.0)
    others.append(t.identity())
    t = _tiny()
    t.fixed = {"controller.wriggle_frequency": 12.0}
    others.append(t.identity())
    assert len({base, *others}) == len(others) + 1


@pytest.mark.parametrize("change", ["setting", "stop time"])
def test_resume_refuses_rows_of_another_experiment_on_the_same_grid(tmp_path, change):
    """Rows of the same grid made with another --set or --stop-time: the points match, the
    experiment does not; resuming on them is refused and nothing is run or kept."""
    out = tmp_path / "s.csv"
    sw.run_to_csv(_tiny(), out, ["controller.wriggle_phase"], engine="serial", progress=False)
    before = out.read_text()
    other = _tiny(("controller.wriggle_frequency", 12.0)) if change == "setting" else _tiny(stop_time=0.07)
    with pytest.raises(sw.CosimError, match="holds rows of another experiment") as e:
        sw.run_to_csv(other, out, ["controller.wriggle_phase"], resume=True, engine="serial", progress=False)
    assert "\n" not in str(e.value)
    assert out.read_text() == before and not sw.partial_path(out).exists()


def test_a_grid_is_counted_before_its_values_are_made_and_every_value_must_be_finite(monkeypatch):
    calls = []
    real = np.linspace
    monkeypatch.setattr(np, "linspace", lambda *a, **k: calls.append(a) or real(*a, **k))
    with pytest.raises(sw.CosimError, match=r"--grid a.b: 20000000 values, more than the 100 runs"):
        sw.parse_grid("a.b=0:1:20000000", max_values=100)
    assert calls == []
    for text, message in [("a.b=1,nan,2", "the value nan is not a finite number"),
                          ("a.b=1,2,inf", "the value inf is not a finite number"),
                          ("a.b=0:inf:3", "must have finite ends")]:
        with pytest.raises(sw.CosimError, match=message):
            sw.parse_grid(text)


@pytest.mark.parametrize("workers", [0, -3, 2.5, True])
def test_workers_must_be_a_whole_positive_number(tiny, workers, tmp_path):
    with pytest.raises(sw.CosimError, match=rf"--workers {workers}: give a whole number of processes, at least 1"):
        sw.execute(tiny, engine="pool", workers=workers, progress=False)
    with pytest.raises(sw.CosimError, match=rf"--workers {workers}: "):  # refused before any file is made
        sw.run_to_csv(tiny, tmp_path / "s.csv", ["controller.wriggle_phase"], engine="pool", workers=workers,
                      progress=False)
    assert list(tmp_path.iterdir()) == []


def test_a_pool_never_starts_more_processes_than_there_are_runs(tiny, monkeypatch):
    import concurrent.futures as cf

    seen = []
    real = cf.ProcessPoolExecutor

    class Counting(real):
        def __init__(self, max_workers=None, **kw):
            seen.append(max_workers)
            super().__init__(max_workers=max_workers, **kw)
    monkeypatch.setattr(cf, "ProcessPoolExecutor", Counting)
    rows = sw.execute(tiny, engine="pool", workers=60, progress=False, skip={0})
    assert seen == [2] and [r is None for r in rows] == [True, False, False]


def _worker_settings():
    import os

    from wriggle.orchestrator.master import Master

    return os.environ.get("MALLOC_TRIM_THRESHOLD_"), Master.__module__


@pytest.mark.slow  # (a LocalCluster)
def test_the_local_cluster_leaves_malloc_its_own_trimming():
    """Dask's nanny gives its workers MALLOC_TRIM_THRESHOLD_=65536, which returns every run's
    buffers to the system and costs a heading run a fifth more CPU (measured); the sweep's
    LocalCluster leaves glibc's default, and keeps the nanny's other settings."""
    from distributed import Client

    cluster = sw.local_cluster(2)
    try:
        with Client(cluster) as client:
            found = client.run(_worker_settings)
            env = client.run(lambda: __import__("os").environ.get("OMP_NUM_THREADS"))
    finally:
        cluster.close()
    assert len(found) == 2 and all(v == (None, "wriggle.orchestrator.master") for v in found.values()), found
    assert set(env.values()) == {"1"}
