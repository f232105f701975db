"""A sweep's rows of this project's systems: the run's own summary numbers, the net turn, the
heading error; the phase sweep's sin law and the frequency study."""
import math
import subprocess
import sys

import numpy as np
import pytest

from wriggle.systems import shipped
from helpers import ssp_bytes
from wriggle import sweep_rows
from wriggle.orchestrator import sweep as sw


def test_a_sweep_row_is_the_runs_own_numbers():
    """A row of a serial sweep against the same run made directly, its numbers converted here:
    the summary in deg, deg/s and mm, the net turn from the wriggle's start, status ok and no
    error; and a heading-mode point's heading error from the recorded heading_error."""
    from oracles import run

    s = shipped("stroke-averaged")
    # no disturbance: a steady turn (the seed is set, and has nothing to disturb)
    sweep = sweep_rows.sweep(s, grids=[("controller.wriggle_frequency", [7.0])], seeds=1, stop_time=3.0)
    (row,) = sw.execute(sweep, engine="serial", progress=False)
    s.set("controller.wriggle_frequency", 7.0)
    s.set(sweep_rows.SEED_PARAMETER, 1)
    r = run(s, stop_time=3.0, progress=False)
    d = 180 / math.pi
    assert row["status"] == "ok" and row["error"] == ""
    sm = r.summary
    expected = {"mean_yaw_rate_deg_s": sm["mean_yaw_rate"] * d, "roll_amplitude_deg": sm["roll_amplitude"] * d,
                "pitch_amplitude_deg": sm["pitch_amplitude"] * d, "phase_deg": sm["phase"] * d,
                "predicted_yaw_rate_deg_s": sm["predicted_yaw_rate"] * d,
                "max_position_error_mm": sm["max_position_error"] * 1e3}
    for k, v in expected.items():
        assert row[k] == pytest.approx(v, rel=1e-12, abs=1e-12), k
    assert math.isnan(row["yaw_rate_start_deg_s"]) and math.isnan(row["yaw_rate_end_deg_s"])  # a steady turn
    start = s.value("controller.wriggle_start_time")
    yaw = r["rigid_body.yaw"]
    assert row["net_yaw_change_deg"] == pytest.approx((yaw[-1] - yaw[np.searchsorted(r.time, start)]) * d, rel=1e-9)
    assert abs(row["net_yaw_change_deg"]) > 0.01  # it turned

    h = shipped("heading")
    hs = sweep_rows.sweep(h, grids=[("controller.yaw_setpoint", [0.5])], stop_time=2.0, hold_after=0.5)
    (hrow,) = sw.execute(hs, engine="serial", progress=False)
    h.set("controller.yaw_setpoint", 0.5)
    hr = run(h, stop_time=2.0, progress=False, output_interval=1e-3)
    e = hr["controller.heading_error"][hr.time >= h.value("controller.wriggle_start_time") + 0.5 - 1e-12]
    assert hrow["status"] == "ok"
    assert hrow["max_heading_error_deg"] == pytest.approx(np.max(np.abs(e)) * d, rel=1e-9)
    assert hrow["rms_heading_error_deg"] == pytest.approx(np.sqrt(np.mean(e * e)) * d, rel=1e-9)


def test_phase_sweep_follows_sin_delta():
    """Kinematics system, 1000 deg/s at 120 Hz (1.33 deg attitude amplitude), a grid of the
    phase alone, delta = 0..180 deg: the system derives the zero-mean initial state from the
    phase on every worker, so the mean yaw rate is C sin(delta) within 0.1 % of C (measured
    0.06 %; before the derivation a phase sweep drifted 65 deg in roll and gave -721 deg/s at
    30 deg), and C within 1 % of the second-order -(1/2) A^2 (2 pi F)."""
    d = np.linspace(0, math.pi, 7)
    rows = sw.execute(sweep_rows.sweep(shipped("kinematics"), grids=[("controller.wriggle_phase", list(d))]),
                      engine="pool", progress=False)
    y = np.array([r["mean_yaw_rate_deg_s"] for r in rows])
    C = np.sum(y * np.sin(d)) / np.sum(np.sin(d) ** 2)
    assert np.max(np.abs(y - C * np.sin(d))) < 0.001 * abs(C)
    W, F = 1000 * math.pi / 180, 120.0
    A = W / (2 * math.pi * F)
    assert C == pytest.approx(-0.5 * A * A * 2 * math.pi * F * 180 / math.pi, rel=0.01)


@pytest.mark.slow
def test_sweep_command_writes_csv_and_plot(tmp_path):
    out = tmp_path / "s.csv"
    p = subprocess.run([sys.executable, "-m", "wriggle.cli", "sweep", "stroke-averaged", "--grid",
                        "controller.wriggle_frequency=5,10,20", "--stop-time", "0.2", "--out", str(out), "--quiet"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    lines = out.read_text().splitlines()
    assert lines[0].startswith("run,controller.wriggle_frequency,mean_yaw_rate_deg_s")
    assert len(lines) == 4 and out.with_suffix(".png").is_file()


def test_frequency_study_recommends_a_setting_within_the_tolerance(tmp_path):
    from wriggle import studies

    res = studies.frequency(tmp_path, max_position_error=5.0, progress=False)
    rec = res["recommended"]
    assert rec is not None and rec["position_error_mm"] <= 5.0
    allowed = [abs(y) for y, e in zip(res["yaw_rates_deg_s"], res["position_errors_mm"]) if e <= 5.0]
    assert rec["yaw_rate_deg_s"] == max(allowed)
    # the paper's trade-off: the lowest frequency swings the body most
    assert res["position_errors_mm"][0] == max(res["position_errors_mm"])
    assert (tmp_path / "frequency.csv").is_file() and (tmp_path / "frequency.png").is_file()


def test_run_point_runs_what_the_sweep_asks_and_reports_an_accelerating_turn(monkeypatch):
    """run_point hands the master the sweep's step and stop time, records only the summary's
    columns every 1 ms, without a bar; a run whose yaw spins up has the summary's rates at the
    window's ends in deg/s, and no mean rate."""
    from wriggle.orchestrator import master
    from oracles import run

    s = shipped("kinematics")  # in its first 0.3 s of wriggle the body's yaw rate swings
    s.set("controller.wriggle_start_time", 0.1)
    data = ssp_bytes(s)
    seen = []
    real = master.run
    monkeypatch.setattr(master, "run", lambda system, **kw: (seen.append(kw), real(system, **kw))[1])
    row = sw.run_point(data, {}, {}, 0.4, 2e-4, sweep_rows.SummaryRow())
    (kw,) = seen
    assert kw["step"] == 2e-4 and kw["stop_time"] == 0.4 and kw["output_interval"] == 1e-3
    assert kw["progress"] is False and kw["keep"] is True
    assert kw["variables"] == ["rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw", "rigid_body.pos_x",
                               "rigid_body.pos_y", "rigid_body.pos_z"]
    monkeypatch.undo()
    r = run(s, stop_time=0.4, step=2e-4, progress=False)
    sm = r.summary
    assert sm["yaw_accelerating"] and row["status"] == "ok"
    d = 180 / math.pi
    assert row["yaw_rate_start_deg_s"] == pytest.approx(sm["yaw_rate_start"] * d, rel=1e-12)
    assert row["yaw_rate_end_deg_s"] == pytest.approx(sm["yaw_rate_end"] * d, rel=1e-12)
    assert row["yaw_rate_start_deg_s"] != row["yaw_rate_end_deg_s"] and math.isnan(row["mean_yaw_rate_deg_s"])
    # at the default step the numbers differ: the step asked for is the one run
    assert sw.run_point(data, {}, {}, 0.4, None, sweep_rows.SummaryRow())["yaw_rate_end_deg_s"] != row["yaw_rate_end_deg_s"]


def test_the_net_turn_is_counted_from_the_wriggles_start():
    """A disturbance turns the body before the wriggle starts: the net yaw change is from the
    point at the wriggle's start, not from t = 0; a run that ends before the wriggle starts
    turned by 0 from then."""
    from oracles import run

    s = shipped("stroke-averaged")
    s.set("rigid_body.disturbance_torque_std", 5e-8)
    s.set("controller.wriggle_start_time", 0.1)
    data = ssp_bytes(s)
    row = sw.run_point(data, {}, {}, 0.2, None, sweep_rows.SummaryRow())
    r = run(s, stop_time=0.2, progress=False, output_interval=1e-3)
    yaw = r["rigid_body.yaw"]
    k = int(np.argmin(abs(r.time - 0.1)))
    assert r.time[k] == pytest.approx(0.1, abs=1e-12) and abs(yaw[k] - yaw[0]) > 1e-6  # it turned before
    assert row["net_yaw_change_deg"] == pytest.approx((yaw[-1] - yaw[k]) * 180 / math.pi, rel=1e-9)
    early = sw.run_point(data, {}, {}, 0.05, None, sweep_rows.SummaryRow())
    assert early["status"] == "ok" and early["net_yaw_change_deg"] == 0.0


def test_systems_without_a_controller_or_a_body():
    """A body alone: no wriggle, so the net turn is from t = 0. A wing alone: no yaw, so no turn
    and no summary numbers, but the run is ok."""
    import wriggle
    from wriggle.orchestrator import System
    from oracles import run

    body = System("body", stop_time=0.05)
    body.add("rigid_body", wriggle.fmu_path("RigidBody"))
    body.set("rigid_body.disturbance_torque_std", 5e-8)
    row = sw.run_point(ssp_bytes(body), {}, {}, 0.05, None, sweep_rows.SummaryRow())
    r = run(body, stop_time=0.05, progress=False, output_interval=1e-3)
    yaw = r["rigid_body.yaw"]
    assert row["status"] == "ok" and yaw[-1] != yaw[0]
    assert row["net_yaw_change_deg"] == pytest.approx((yaw[-1] - yaw[0]) * 180 / math.pi, rel=1e-9)
    wing = sw.run_point(ssp_bytes(shipped("wingbeat")), {}, {}, 0.01, None, sweep_rows.SummaryRow())
    assert wing["status"] == "ok" and wing["error"] == "" and all(math.isnan(wing[k]) for k in sweep_rows.SUMMARY)



def test_a_heat_map_of_an_uneven_grid_has_one_cell_per_point_run_labelled_with_its_values():
    """x = 1, 2, 10 and y = 0, 5: three by two cells, each centred on its tick, the ticks the
    values run (not a range that spans 2 .. 10 in cells wider than what ran); a failed run's
    cell and one with no steady rate are blank and say which."""
    import math

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from wriggle.figures import _heat_map

    rows = []
    for x in (1.0, 2.0, 10.0):
        for y in (0.0, 5.0):
            status = "failed" if (x, y) == (2.0, 5.0) else "ok"
            q = math.nan if (x, y) == (10.0, 0.0) or status == "failed" else x - y
            rows.append({"a.x": x, "a.y": y, "q": q, "status": status})
    fig, ax = plt.subplots()
    _heat_map(fig, ax, rows, ["a.x", "a.y"], "q", (1.0, "x"), (1.0, "y"))
    fig.canvas.draw()
    mesh = ax.collections[0]
    assert mesh.get_array().shape == (2, 3)
    assert [t.get_text() for t in ax.get_xticklabels()] == ["1", "2", "10"]
    assert list(ax.get_xticks()) == [0, 1, 2] and [t.get_text() for t in ax.get_yticklabels()] == ["0", "5"]
    texts = {(round(t.get_position()[0]), round(t.get_position()[1])): t.get_text() for t in ax.texts}
    assert texts[(1, 1)] == "failed" and texts[(2, 0)] == "no rate" and texts[(0, 0)] == "1"
    plt.close(fig)


@pytest.mark.parametrize("keys", [["rigid_body.roll0"], ["rigid_body.roll0", "rigid_body.pitch0"]])
def test_a_sweep_figure_of_no_finite_values_draws_without_a_warning(tmp_path, keys):
    """A hover of one's own controller has no yaw rate: its rows are nan, and the figure (curve
    or heat map) is drawn with no numpy RuntimeWarning reaching the terminal."""
    import warnings

    from wriggle import figures

    rows = [{"rigid_body.roll0": r, "rigid_body.pitch0": p, "status": "ok", "mean_yaw_rate_deg_s": float("nan"),
             "max_position_error_mm": float("nan")} for r in (0.0, 0.1) for p in (0.0, 0.2)]
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        figures.sweep_figure(rows, keys, tmp_path / "s.png")
    assert (tmp_path / "s.png").stat().st_size > 0
