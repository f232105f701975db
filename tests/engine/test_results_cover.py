"""A result says what it covers: a run ended before its stop time is not complete, whichever
way it ended, its CSV stays partial, and its summary describes no window it did not reach."""
import math

import numpy as np
import pytest

from oracles import ENGINES, master
from wriggle.analysis import describe
from wriggle.systems import shipped

STOP = 1.3  # s: the flight's wriggle window ends at the stop time


def _flight():
    s = shipped("flight")
    s.stop_time = STOP
    return s


@pytest.mark.parametrize("engine", ENGINES)
def test_a_run_ended_by_result_before_its_stop_time_is_incomplete(engine, tmp_path):
    m = master(engine, _flight(), summary=True)
    m.start(csv=tmp_path / "flight.csv")
    m.step_until(0.6)
    r = m.result()
    m.close()
    assert not r.completed
    assert r.error == "ended by result() at t = 0.6 s, before the stop time 1.3 s"
    assert r.end_time == pytest.approx(0.6, abs=1e-12) and r.stop_time == STOP
    assert r.time[-1] == pytest.approx(0.6, abs=1e-12)
    assert r.csv.name == "flight.partial.csv" and not (tmp_path / "flight.csv").exists()
    s = r.summary
    assert "incomplete" in s and s["covered"] == (0.0, pytest.approx(0.6, abs=1e-12))
    assert not {"mean_yaw_rate", "yaw_accelerating", "roll_amplitude", "phase"} & set(s)
    lines = describe(s)
    assert lines[0].startswith("no summary of t = ") and "ended early: ended by result() at t = 0.6 s" in lines[0]
    assert not any("yaw rate" in line for line in lines)


@pytest.mark.slow
@pytest.mark.parametrize("engine", ENGINES)
def test_the_same_run_taken_to_its_stop_time_is_complete_and_summarised(engine, tmp_path):
    m = master(engine, _flight(), summary=True)
    m.start(csv=tmp_path / "flight.csv")
    m.step_until(0.6)
    m.step_until(STOP)
    r = m.result()
    m.close()
    assert r.completed and r.error is None
    assert r.end_time == pytest.approx(STOP, abs=1e-12)
    assert r.csv.name == "flight.csv"
    assert "incomplete" not in r.summary and r.summary["roll_amplitude"] > 0


def test_a_run_that_fails_midway_reports_no_rate_over_the_window_it_missed():
    """The heading system's setpoint refused at 0.2 s: the summary covers 0 .. 0.1999 s and
    says so; no mean yaw rate, heading error or amplitude over a window the run never reached."""
    s = shipped("heading")
    s.stop_time = 1.0
    m = master("kernel", s, summary=True, inputs={"controller.yaw_setpoint": [(0.0, 0.0), (0.2, 1e300)]})
    r = m.run(progress=False)
    m.close()
    assert not r.completed
    sm = r.summary
    assert sm["incomplete"].startswith("ended early: at t = 0.2 s, controller: setting")
    assert sm["covered"][1] == pytest.approx(0.1999, abs=1e-12)
    assert not {"mean_yaw_rate", "heading_error_mean", "roll_amplitude"} & set(sm)
    assert math.isfinite(sm["max_position_error"])
    text = "\n".join(describe(sm))
    assert "over t = 0 .. 0.1999 s, what the run covered" in text and "inf" not in text


def test_a_distance_that_is_not_finite_is_not_reported():
    from wriggle.analysis import Summary

    s = _flight()
    cols = ["rigid_body.pos_x", "rigid_body.pos_y", "rigid_body.pos_z"]
    stats = Summary(s, cols, STOP, s.step)
    stats.add(np.array([[0.0, 0.0, 0.0, 0.0], [1e-4, np.inf, 0.0, 0.0]]))
    out = stats.result("ended early: a test")
    assert "max_position_error" not in out and out["covered"] == (0.0, 1e-4)


def test_a_csv_header_keeps_fmi_names_with_commas_and_quotes_in_their_columns(tmp_path):
    import csv

    from wriggle.orchestrator.results import CsvWriter, RunResult

    names = ["a.roll[1,2]", 'b.say "hi"', "c.plain"]
    w = CsvWriter(tmp_path / "r.csv", names)
    w.write(np.array([[0.0, 1.0, 2.0, 3.0], [1e-4, 4.0, 5.0, 6.0]]))
    path = w.close()
    with open(path, newline="") as f:
        assert next(csv.reader(f)) == ["time"] + names
    r = RunResult.from_csv(path)
    assert r.columns == names and r["a.roll[1,2]"].tolist() == [1.0, 4.0]


def test_a_crosscheck_that_compared_nothing_does_not_claim_agreement(monkeypatch, capsys):
    from wriggle.cli import main
    from wriggle.orchestrator import crosscheck as cc

    monkeypatch.setattr(cc, "ecos_available", lambda: False)
    assert main(["crosscheck", "kinematics", "--engines", "ecos", "--stop-time", "0.01"]) == 1
    out = capsys.readouterr().out
    assert "agreement: NOT SHOWN (nothing was compared: none of ecos could run here)" in out
    assert "agreement: yes" not in out


def test_what_is_printed_of_a_system_describes_what_runs():
    """The flight system with the quasi-steady wings and the piezo drive swapped in by hand: its
    description still speaks of stroke-averaged wings and an ideal drive, so describe() names
    every change from it; an unchanged system is its description alone, and turning a system
    leaves it as it was."""
    from wriggle import fmu_path
    from wriggle.flight import system, turn
    from wriggle.systems import shipped

    plain = shipped("flight")
    assert plain.describe() == plain.description and plain.changes() == []
    variant = system("defaults", "quasi-steady")  # the catalogue's variant: its own description
    assert variant.describe() == variant.description and "quasi-steady" in variant.description
    s = shipped("flight")
    s.swap("wing_aero", fmu_path("WingAeroQuasiSteady"))
    s.set("controller.actuator", "piezo")
    text = s.describe()
    assert text.startswith(plain.description)
    assert "wing_aero is WingAeroQuasiSteady (was WingAeroStrokeAveraged)" in text
    assert "controller.actuator = piezo (2)" in text
    before = dict(s.parameters["controller"])
    turn(s, -math.pi / 2)
    assert s.parameters["controller"] == before


def test_a_changed_system_written_as_ssp_carries_its_changes_in_its_description(tmp_path):
    from wriggle.orchestrator import load, write_ssd
    from wriggle.systems import shipped

    s = shipped("flight")
    s.set("controller.wriggle_frequency", 12.5)
    back = load(write_ssd(s, tmp_path / "f.ssd"))
    assert back.description.endswith("Changed from that: controller.wriggle_frequency = 12.5.")
    assert back.describe() == back.description
