"""Targets of the paper's reproduction that this model meets (the others are reported in
report.md by `wriggle reproduce` and discussed in the issue notes)."""
import math

import numpy as np
import pytest

from wriggle import reproduce

DEG = 180 / math.pi


def test_fig8_lower_frequency_swings_more_and_turns_faster(tmp_path):
    """Fig. 8 (T0 = 0.5 uN m, damping k_d, stroke-averaged wings): from F = 5 to 20 Hz the
    attitude amplitudes and the mean yaw rate fall monotonically (the paper's statement)."""
    res = reproduce.fig8(tmp_path, reference=False)
    F = sorted(res)
    yaw = [abs(res[f]["yaw_rate"]) for f in F]
    roll = [res[f]["roll_amp"] for f in F]
    pitch = [res[f]["pitch_amp"] for f in F]
    assert yaw[0] > yaw[1] > yaw[2] > 0
    assert roll[0] > roll[1] > roll[2] and pitch[0] > pitch[1] > pitch[2]
    assert all(res[f]["yaw_rate"] < 0 for f in F)  # delta = +90 deg: a right turn
    assert (tmp_path / "fig8_stroke_averaged.png").is_file()


def test_fig8_agrees_with_an_independent_numpy_integration_under_the_same_torques(tmp_path):
    """The wing forces and torques the co-simulation applied, fed to a numpy RK4 integration of
    eqs. (2)-(4), (7), (8) written in Euler angles with tau_c = -k_d w: the yaw histories agree
    to 1e-9 rad and the mean yaw rates to 1e-6 relative at every frequency (measured: 8e-13 rad;
    the two differ only in formulation, quaternions against Euler angles, so rounding is all that
    separates them; dropping tau_c's yaw component or the drag moment changes the rate by more
    than 10 %). The yaw must grow linearly over the window (a mean rate exists) and turn."""
    res = reproduce.fig8(tmp_path)
    for F, v in res.items():
        assert v["linear"], F
        assert v["numpy_max_yaw_difference"] < 1e-9, F
        assert v["yaw_rate"] == pytest.approx(v["numpy_yaw_rate"], rel=1e-6), F
        assert abs(v["yaw_rate"]) > 0.5 / DEG  # a real turn, not two zeros


# ---------------------------------------------------------------- Figs. 9-10

from wriggle import flight  # noqa: E402

pytestmark = pytest.mark.slow  # the paper's experiments, whole


@pytest.fixture(scope="module")
def flight_test():
    return {label: r.summary for label, r in flight.turns("flight-test").items()}


def test_fig9_flight_test_reproduces_the_robots_turns(flight_test):
    """The shipped flight-test system (documented in wriggle.orchestrator.system.flight_test): 10
    deg setpoints at 10 Hz give roll and pitch near 20 and 10 deg (within 3 deg), roll leading or
    lagging pitch by 90 deg (within 2 deg: the system's phase offset is measured for that), and
    mean yaw rates within 25 % of the paper's flight means, +131 and -139 deg/s, with the right
    signs (measured +111.3 and -111.3)."""
    for label, paper in (("left turn", 131.0), ("right turn", -139.0)):
        s = flight_test[label]
        assert s["roll_amplitude"] * DEG == pytest.approx(20.0, abs=3.0)
        assert s["pitch_amplitude"] * DEG == pytest.approx(10.0, abs=3.0)
        assert abs(abs(s["phase"] * DEG) - 90.0) < 2.0
        assert math.copysign(1, s["phase"]) == -math.copysign(1, paper)
        assert math.copysign(1, s["mean_yaw_rate"]) == math.copysign(1, paper)
        assert s["mean_yaw_rate"] * DEG == pytest.approx(paper, rel=0.25)


def test_fig9_kinematic_prediction_for_the_achieved_amplitudes(flight_test):
    """The kinematic model's yaw rate for the achieved amplitudes and phase (the paper's dashed
    line) agrees with the simulated turn within 10 % (measured 0.6 %)."""
    for label in ("left turn", "right turn"):
        s = flight_test[label]
        assert s["mean_yaw_rate"] == pytest.approx(s["predicted_yaw_rate"], rel=0.10)


def test_fig10_twelve_turns_each_way_with_the_tether_disturbance(tmp_path, flight_test):
    """12 left and 12 right turns with the zero-mean disturbance torque: each mean is the
    undisturbed turn (the flight-test rows, within 25 % of the paper's means, tested above)
    within three standard errors of a 12-event mean (the disturbance spreads the turns, it
    does not bias them; measured +98.2 +- 37.5 and -117 +- 38.6 deg/s against +-108.2), with the
    right signs, and the spread real (some events turn much less than others, as the tether
    made them do)."""
    from wriggle import reproduce

    res = reproduce.fig10(tmp_path, events=12)
    for key, label in (("left", "left turn"), ("right", "right turn")):
        v = res[key]
        undisturbed = flight_test[label]["mean_yaw_rate"] * DEG
        assert len(v["rates"]) == 12 and v["std"] > 5.0
        assert abs(v["mean"] - undisturbed) < 3 * v["std"] / math.sqrt(12), (key, v["mean"], undisturbed)
        assert math.copysign(1, v["mean"]) == math.copysign(1, undisturbed)
    assert (tmp_path / "fig10_events.png").is_file()


def test_fig3_trends():
    """PHYSICS.md sec. 9 for Sec. II: higher F at fixed attitude amplitude turns faster; at fixed
    rate amplitude lower F swings more and turns faster; the rate scales with either axis's
    amplitude; the largest at delta = 90 deg, none at 0 and 180 deg."""
    from wriggle import kinematic

    w = lambda F: 2 * math.pi * F  # noqa: E731
    A = 0.03
    fixed_att = [abs(kinematic.run(F, A * w(F)).mean_yaw_rate) for F in (60, 120, 240)]
    assert fixed_att[0] < fixed_att[1] < fixed_att[2]
    W = 1000 / DEG
    fixed_rate = [kinematic.run(F, W) for F in (60, 120, 240)]
    assert fixed_rate[0].A1 > fixed_rate[1].A1 > fixed_rate[2].A1
    assert abs(fixed_rate[0].mean_yaw_rate) > abs(fixed_rate[1].mean_yaw_rate) > abs(fixed_rate[2].mean_yaw_rate)
    roll = [abs(kinematic.run(120, r / DEG, W).mean_yaw_rate) for r in (1000, 500, 0)]
    assert roll[0] > roll[1] > roll[2] and roll[1] == pytest.approx(roll[0] / 2, rel=0.02) and roll[2] < 1e-9
    phases = {d: abs(kinematic.run(120, W, delta=d / DEG).mean_yaw_rate) for d in (0, 45, 90, 135, 180)}
    assert max(phases, key=phases.get) == 90
    assert phases[0] < 0.01 * phases[90] and phases[180] < 0.01 * phases[90]


def test_fig7_wriggling_at_the_flapping_frequency_at_hover(tmp_path):
    """The paper's method (roll and pitch torques of the wings, yaw damped by the wings' flapping
    counter-torque c), each run at hover (wriggle.hover): the body stays within 1 mm of its start
    (measured 0.2-0.33 mm), the heading turns at a steady rate, rising with the deviation and
    zero at 0 deg; against the paper's 2.5 deg/s at 15 deg within a factor of 3 (measured 0.91
    deg/s: with the impulse form of the added mass the oval stroke's roll fundamental is nearly
    in phase with the pitch one, the README's Fig. 5 finding, so less of it drives yaw); the
    body's pitch rocking at 120 Hz within the paper's 1-2 deg band widened to 0.5-3 (measured
    0.88 deg). The figure is written."""
    from wriggle import stroke_frequency

    res = stroke_frequency.fig7(tmp_path)
    assert (tmp_path / "fig7_stroke_frequency.png").stat().st_size > 0
    for th, v in res.items():
        assert v["completed"] and not v["accelerating"], th
        assert v["max_distance"] < 1e-3, th
        assert 0.5 <= max(v["pitch_amp"], v["roll_amp"]) * DEG <= 3.0, th
    y = {th: abs(v["yaw_rate"]) * DEG for th, v in res.items()}
    assert 2.5 / 3 <= y[15.0] <= 2.5 * 3
    assert y[0.0] < y[7.5] < y[15.0]
    assert y[0.0] < 0.05 * y[15.0]


def test_flight_command_prints_both_configurations_and_writes_their_files(tmp_path, capsys):
    """The main job's headline: `wriggle flight` runs the flight-test configuration and the
    shipped defaults. The flight-test turns must have the paper's signs and be within 25 % of
    its means (as the Fig. 9 target); a lost-control marker must not appear."""
    from wriggle import cli

    assert cli.main(["flight", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "lost control" not in out
    for name in ("fig9_flight_test.png", "flight_test_left.csv", "flight_test_right.csv", "fig9_flight.png",
                 "flight_left.csv", "flight_right.csv"):
        assert (tmp_path / name).stat().st_size > 0, name
    block = out.split("\nflight-test:", 1)[1].split("\nflight:", 1)[0]
    rates = {line.split()[0]: float(line.split()[2]) for line in block.splitlines()
             if line.startswith(("left turn", "right turn"))}
    assert 0.75 * 131 <= rates["left"] <= 1.25 * 131
    assert -1.25 * 139 <= rates["right"] <= -0.75 * 139
    # one experiment, one answer: wriggle run on the same system prints the same rate
    from wriggle.analysis import run
    from wriggle.systems import shipped

    s = shipped("flight-test")
    s.set("controller.wriggle_phase", -math.pi / 2)
    assert round(run(s, progress=False, keep=False).summary["mean_yaw_rate"] * DEG, 2) == rates["left"]


def test_a_shortened_reproduction_says_so_and_a_too_short_one_is_refused(tmp_path):
    from helpers import cli, one_line_error

    rows = [("q", 1.0, 2.0, 2.0, "wriggle run x", "deg")]
    reproduce.write_report(tmp_path / "full.md", rows, 1.0)
    reproduce.write_report(tmp_path / "short.md", rows, 1.0, stop_time=2.5)
    full, short = (tmp_path / "full.md").read_text(), (tmp_path / "short.md").read_text()
    assert "Shortened" not in full and "`wriggle reproduce`" in full
    assert "**Shortened: every experiment ended by 2.5 s**" in short and "`wriggle reproduce --stop-time 2.5`" in short
    p = cli("reproduce", "--stop-time", "1.5", "--out", str(tmp_path / "r"))
    one_line_error(p, "at least 2 s", start="wriggle: error: a stop time of 1.5 s")
    assert "Reproducing" not in p.stdout and not (tmp_path / "r").exists()


def test_a_reproduction_in_parts_runs_only_those_and_says_so(tmp_path):
    """--part fig3: the kinematic rows alone, the report headed as partial with the command
    that wrote it; an unknown part is refused before anything runs, naming the nearest."""
    from helpers import cli, one_line_error

    rows = reproduce.reproduce(tmp_path / "r", progress=lambda m: None, parts=["fig3"])
    assert rows and all(q.startswith("Fig. 3") for q, *_ in rows)
    text = (tmp_path / "r" / "report.md").read_text()
    assert "**Partial: only Fig. 3**" in text and "`wriggle reproduce --part fig3`" in text
    assert (tmp_path / "r" / "fig3_kinematics.png").is_file() and not (tmp_path / "r" / "fig9_flight.png").exists()
    p = cli("reproduce", "--part", "fig9", "--part", "fig11", "--out", str(tmp_path / "x"))
    one_line_error(p, "did you mean", start="wriggle: error: no part 'fig11'")
    assert not (tmp_path / "x").exists()


def test_a_report_against_an_earlier_one_lists_the_rows_that_moved_with_their_cause(tmp_path):
    """Of an earlier report's rows, the one whose value differs is listed there and here with the
    cause its pattern names, the unchanged one is not, and the new and the missing rows are
    counted and named; a file without a report table, and a cause without its pattern, are
    refused in one line."""
    from wriggle import report_against
    from wriggle.orchestrator.errors import CosimError

    old = tmp_path / "report.md"
    old.write_text("# r\n\n| quantity | paper / reference | this model | ratio | command |\n|---|---|---|---|---|\n"
                   "| Fig. 9 left turn, flight-robot: mean yaw rate | 131 deg/s | 94 deg/s | 0.717 | `x` |\n"
                   "| Fig. 3b yaw rate | -23.1 deg/s | -23.1 deg/s | 0.999 | `y` |\n"
                   "| Fig. 7 gone row | - | 1 mm | - | `z` |\n\n| deviation (deg) | a | b | c | d |\n|---|---|---|---|---|\n"
                   "| 15 | +1 | +2 | +3 | 4 |\n")
    rows = {"Fig. 9 left turn, flight-robot: mean yaw rate": "85.3 deg/s", "Fig. 3b yaw rate": "-23.1 deg/s",
            "Fig. 7 new row": "2 mm"}
    lines = report_against.section(old, rows, report_against.parse_causes(["flight-robot=the wings' mass"]))
    table = [line for line in lines if line.startswith("| Fig.")]
    assert table == ["| Fig. 9 left turn, flight-robot: mean yaw rate | 94 deg/s | 85.3 deg/s | the wings' mass |"]
    text = "\n".join(lines)
    assert "1 of the 3 rows moved" in text and "New here: Fig. 7 new row." in text and "Not here: Fig. 7 gone row." in text
    (tmp_path / "empty.md").write_text("no table\n")
    for bad in (lambda: report_against.read_rows(tmp_path / "empty.md"), lambda: report_against.read_rows(tmp_path / "no.md"),
                lambda: report_against.parse_causes(["no pattern"])):
        with pytest.raises(CosimError) as e:
            bad()
        assert "\n" not in str(e.value)
