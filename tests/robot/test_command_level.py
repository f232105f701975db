"""The command level: the FlightController's drive mode turns thrust and torque commands into
wing kinematics (eq. (6) inverted, the stroke, the drive), so a controller of one's own need
only command forces; the flight-commands system (controller -> drive -> wing_aero ->
rigid_body) flies the flight experiment as the one-component controller does."""
import math

import numpy as np
import pytest

from wriggle import _models
from wriggle.analysis import run
from wriggle.systems import shipped, use_fmi_version

DEG = 180 / math.pi
H = 1e-4
MG = 81e-6 * 9.81


def drive(**params):
    m = _models.FlightController()
    m.set("mode", 5)
    for k, v in params.items():
        m.set(k, v)
    m.initialize()
    return m


def test_the_drive_inverts_eq6_for_the_commands_it_samples():
    """The first command is the hover's (the weight's thrust, no torque); from the first sample
    on, the inputs: after the step that samples them, Phi, Phi_delta and Phi_m are eq. (6)
    inverted for them, and the stroke-averaged wings given those return the commanded thrust
    and torques (the same constants)."""
    m = drive()
    a = {k: m.get(k) for k in ("alpha_l", "beta_l", "alpha_1", "beta_1", "alpha_2", "beta_2")}
    assert m.get("Phi") == pytest.approx((MG + a["beta_l"]) / a["alpha_l"], rel=1e-12)
    assert m.get("Phi_delta") == 0.0 and m.get("Phi_m") == 0.0
    T, tx, ty = 1.1 * MG, 0.4e-6, -0.3e-6
    m.set("thrust_command", T)
    m.set("torque_command_x", tx)
    m.set("torque_command_y", ty)
    m.do_step(0.0, H)
    P = (T + a["beta_l"]) / a["alpha_l"]
    assert m.get("Phi") == pytest.approx(P, rel=1e-12)
    assert m.get("Phi_delta") == pytest.approx(tx / (a["alpha_1"] * P - a["beta_1"]), rel=1e-12)
    assert m.get("Phi_m") == pytest.approx(ty / (a["alpha_2"] * P - a["beta_2"]), rel=1e-12)
    assert m.get("thrust_cmd") == T and m.get("saturated") == 0
    w = _models.WingAeroStrokeAveraged()
    w.initialize()
    for k in ("Phi", "Phi_delta", "Phi_m"):
        w.set(k, m.get(k))
    assert w.get("force_z") == pytest.approx(T, rel=1e-9)
    assert w.get("torque_x") == pytest.approx(tx, rel=1e-9) and w.get("torque_y") == pytest.approx(ty, rel=1e-9)


def test_the_drive_clips_what_it_cannot_give_and_says_so():
    m = drive()
    m.set("thrust_command", 10 * MG)
    m.set("torque_command_x", 1e-3)
    m.do_step(0.0, H)
    assert m.get("thrust_cmd") == pytest.approx(m.get("thrust_limit") * MG, rel=1e-12)
    assert m.get("torque_cmd_x") == m.get("torque_limit") and m.get("saturated") == 1


def turn(name, phase, fmi3=False):
    s = shipped(name)
    if fmi3:
        use_fmi_version(s, 3, ["controller"])
    s.set("controller.wriggle_phase", phase)
    r = run(s, variables=["rigid_body.yaw"], output_interval=1e-2, progress=False)
    assert r.completed, r.error
    return r.summary


@pytest.mark.parametrize("phase", [-math.pi / 2, math.pi / 2])
def test_the_command_level_flies_the_flight_experiment(phase):
    """Measured: +-5.697 deg/s and 3.112 / 3.333 deg against the flight system's +-5.665 and
    3.104 / 3.323 (the drive samples the commands one control period later)."""
    a, b = turn("flight-commands", phase), turn("flight", phase)
    assert np.sign(a["mean_yaw_rate"]) == np.sign(b["mean_yaw_rate"]) == -np.sign(phase)
    assert a["mean_yaw_rate"] == pytest.approx(b["mean_yaw_rate"], rel=0.015)
    for k in ("roll_amplitude", "pitch_amplitude"):
        assert a[k] == pytest.approx(b[k], rel=0.01)
    assert abs(a["phase"] - b["phase"]) * DEG < 1.0


def test_another_controller_fmu_takes_the_controller_place():
    """The controller place takes any FMU with the body's state in and the three commands out:
    here the FMI 3.0 build of the same control law, which gives the same numbers."""
    assert turn("flight-commands", -math.pi / 2, fmi3=True) == turn("flight-commands", -math.pi / 2)


def _recover(controller):
    from wriggle.orchestrator.units import RAD_PER_DEG

    s = shipped("flight-commands")
    s.swap("controller", controller)
    s.set("rigid_body.roll0", 10 * RAD_PER_DEG)
    r = run(s, stop_time=2.0, variables=["rigid_body.roll", "rigid_body.pitch", "rigid_body.pos_x", "rigid_body.pos_y",
                                         "rigid_body.pos_z", "drive.Phi_delta"], output_interval=1e-3, progress=False)
    assert r.completed, r.error
    return r


def test_a_python_controller_holds_hover_at_the_command_level_as_a_component_and_as_a_pythonfmu_fmu(tmp_path):
    """examples/pd_controller.py's PDController, run by the master as a Python component and
    built by pythonfmu into an FMU (examples/pd_controller_fmu.py), each swapped into the
    controller place of flight-commands, brings the robot back from 10 deg of roll: upright
    within 1 deg from 1 s, within 1 cm of its point (measured 6.2 mm at most, 0.04 deg at 1 s),
    and the two give the same bits. The drive turns the commands into the stroke; a drive that
    ignored them, or a swap that left the shipped law in place (it would start its wriggle at
    1 s), would not."""
    from pathlib import Path

    from pythonfmu.builder import FmuBuilder

    from wriggle.orchestrator.units import RAD_PER_DEG

    examples = Path(__file__).resolve().parents[2] / "examples"
    fmu = FmuBuilder.build_FMU(examples / "pd_controller_fmu.py", project_files=[examples / "pd_controller.py"],
                               dest=tmp_path)
    a, b = _recover(f"{examples / 'pd_controller.py'}:PDController"), _recover(fmu)
    assert a.data.tobytes() == b.data.tobytes()
    late = a.time >= 1.0
    assert np.max(np.abs(a["rigid_body.roll"][late])) < 1 * RAD_PER_DEG
    assert np.max(np.abs(a["rigid_body.pitch"][late])) < 1 * RAD_PER_DEG
    assert np.max(np.hypot(a["rigid_body.pos_x"], a["rigid_body.pos_y"])) < 0.01
    assert np.max(np.abs(a["rigid_body.pos_z"])) < 0.01
    assert np.ptp(a["drive.Phi_delta"]) > 1e-3  # the drive moved the stroke to right the robot


def test_a_sweep_of_ones_own_controller_fmu_runs_every_point(tmp_path):
    """`wriggle sweep flight-commands --swap controller=<a pythonfmu FMU>`: the shipped law's
    wriggle parameters are dropped once (the note says which), and every run of the grid runs
    (none fails for a wriggle the controller does not have); the row's largest position error is
    the run's own (0 at rest, a few mm from 5 deg of roll)."""
    import csv
    from pathlib import Path

    from pythonfmu.builder import FmuBuilder

    from helpers import cli

    examples = Path(__file__).resolve().parents[2] / "examples"
    fmu = FmuBuilder.build_FMU(examples / "pd_controller_fmu.py", project_files=[examples / "pd_controller.py"],
                               dest=tmp_path)
    out = tmp_path / "sweep.csv"
    drift = "drift=excursion:rigid_body.pos_x+rigid_body.pos_y+rigid_body.pos_z"
    p = cli("sweep", "flight-commands", "--swap", f"controller={fmu}", "--grid", "rigid_body.roll0=0,5deg",
            "--stop-time", "0.5", "--workers", "1", "--out", str(out), "--quiet", "--metric", drift,
            "--metric", "settling:rigid_body.roll,band=1deg,target=0")
    assert p.returncode == 0, p.stderr
    assert "lacks the parameters mode, wriggle_start_time, wriggle_stop_time; they were dropped" in p.stderr
    rows = list(csv.DictReader(out.open()))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    # its columns are its metrics: nothing wriggle-shaped for a controller without a wriggle
    assert list(rows[0])[:4] == ["run", "rigid_body.roll0", "drift", "settling_rigid_body.roll"]
    assert not any("yaw" in k or "amplitude" in k for k in rows[0])
    assert float(rows[0]["drift"]) == 0.0 < float(rows[1]["drift"]) < 0.01
    assert float(rows[0]["settling_rigid_body.roll"]) == 0.0 < float(rows[1]["settling_rigid_body.roll"]) < 0.5
    # without a metric, a sweep of it has nothing to report, and says so before any run
    p = cli("sweep", "flight-commands", "--swap", f"controller={fmu}", "--grid", "rigid_body.roll0=0,5deg",
            "--stop-time", "0.2", "--out", str(tmp_path / "none.csv"))
    assert p.returncode != 0 and "does not wriggle, and no --metric" in p.stderr.strip().splitlines()[-1]
    assert not (tmp_path / "none.csv").exists()


def test_a_negative_thrust_command_is_clipped_to_none():
    m = drive()
    m.set("thrust_command", -1e-3)
    m.do_step(0.0, H)
    assert m.get("thrust_cmd") == 0.0 and m.get("saturated") == 1
    assert m.get("Phi") == m.get("Phi_min")


def test_the_command_line_swaps_a_python_class_in_and_names_a_wrong_one(tmp_path):
    """--swap controller=<file.py>:<Class> runs the class as the controller (its parameters
    settable with --set); a misspelt class is one line naming the right one."""
    from pathlib import Path

    from helpers import cli, one_line_error

    example = Path(__file__).resolve().parents[2] / "examples" / "pd_controller.py"
    p = cli("run", "flight-commands", "--swap", f"controller={example}:PDController", "--set",
            "controller.kd_attitude=1e-7", "--stop-time", "0.01", "--out", str(tmp_path / "r.csv"))
    assert p.returncode == 0, p.stderr
    head = (tmp_path / "r.csv").read_text().splitlines()[0]
    assert "controller.thrust_cmd" in head and "controller.torque_cmd_x" in head
    one_line_error(cli("run", "flight-commands", "--swap", f"controller={example}:PDControler"),
                   "no class 'PDControler'", "did you mean PDController")



def test_a_sweep_of_a_python_controller_runs_on_the_pool_as_in_this_process(tmp_path):
    """A sweep of a Python component: its source travels to the pool's workers, and each row
    holds the bits of the same run in this process (a function metric from a file beside it
    included)."""
    import csv
    from pathlib import Path

    from helpers import cli

    from wriggle import analysis, systems

    example = Path(__file__).resolve().parents[2] / "examples" / "pd_controller.py"
    judge = tmp_path / "judge.py"
    judge.write_text("import numpy as np\n\ndef worst_tilt(r):\n"
                     "    return float(np.max(np.hypot(r['rigid_body.roll'], r['rigid_body.pitch'])))\n")
    metrics = ["settling:rigid_body.roll,band=1deg,target=0", "roll_rms=rms:rigid_body.roll@0.1:0.3",
               f"{judge}:worst_tilt"]
    out = tmp_path / "sweep.csv"
    args = ["sweep", "flight-commands", "--swap", f"controller={example}:PDController", "--set",
            "rigid_body.roll0=10deg", "--grid", "controller.kd_attitude=1e-7,2e-7", "--stop-time", "0.3",
            "--workers", "2", "--out", str(out), "--quiet"]
    p = cli(*args, *[x for m in metrics for x in ("--metric", m)])
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader(out.open()))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    for row, kd in zip(rows, (1e-7, 2e-7)):
        s = systems.shipped("flight-commands")
        s.swap("controller", f"{example}:PDController")
        s.set("rigid_body.roll0", 10 / 57.29577951308232)
        s.set("controller.kd_attitude", kd)
        r = analysis.run(s, stop_time=0.3, keep=False, progress=False, metrics=metrics)
        assert {k: float(row[k]) for k in r.metrics} == r.metrics
    assert float(rows[0]["worst_tilt"]) == float(rows[1]["worst_tilt"]) > 0.17  # the start's 10 deg
    assert float(rows[0]["settling_rigid_body.roll"]) != float(rows[1]["settling_rigid_body.roll"])


@pytest.mark.slow  # (a cmake build)
def test_a_cpp_controller_on_the_model_template_flies_as_the_python_one(tmp_path):
    """examples/cpp_controller: the same PD law as a C++ FMU built with the project's template
    (cmake, as the tutorial says), swapped into flight-commands: bit for bit the Python
    component's run, FMI 2 and FMI 3 (the same arithmetic in the same order)."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]

    def tool(name):
        here = Path(sys.executable).parent / name
        return str(here) if here.exists() else shutil.which(name)

    if not tool("cmake"):
        pytest.fail("cmake is needed to build examples/cpp_controller (pip install cmake)")
    build = tmp_path / "build"
    generator = ["-G", "Ninja", f"-DCMAKE_MAKE_PROGRAM={tool('ninja')}"] if tool("ninja") else []
    for cmd in ([tool("cmake"), "-S", str(root / "examples" / "cpp_controller"), "-B", str(build), *generator,
                 f"-DPython_EXECUTABLE={sys.executable}"], [tool("cmake"), "--build", str(build)]):
        p = subprocess.run(cmd, capture_output=True, text=True)
        assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    python = _recover(f"{root / 'examples' / 'pd_controller.py'}:PDController")
    for fmu in (build / "fmus" / "PDControllerCpp.fmu", build / "fmus" / "fmi3" / "PDControllerCpp.fmu"):
        assert _recover(fmu).data.tobytes() == python.data.tobytes(), fmu


def test_a_run_of_a_controller_without_a_wriggle_reports_its_metrics_and_nothing_wriggle_shaped(tmp_path):
    """A hover of one's own controller: no yaw rate, amplitude or distance from the start (the
    wriggle summary's), a hint of --metric; with --metric, each by name, value and SI unit."""
    from pathlib import Path

    from helpers import cli

    example = Path(__file__).resolve().parents[2] / "examples" / "pd_controller.py"
    base = ["run", "flight-commands", "--swap", f"controller={example}:PDController", "--set", "rigid_body.roll0=10deg",
            "--stop-time", "0.5", "--quiet", "--out", str(tmp_path / "r.csv")]
    p = cli(*base)
    assert p.returncode == 0, p.stderr
    assert "yaw" not in p.stdout and "distance" not in p.stdout and "amplitude" not in p.stdout, p.stdout
    assert "--metric says what to measure" in p.stdout
    p = cli(*base, "--metric", "settling:rigid_body.roll,band=1deg,target=0", "--metric", "tilt=peak:rigid_body.pitch",
            "--metric", "overshoot:rigid_body.roll,target=0")
    assert p.returncode == 0, p.stderr
    lines = {line.split(" = ")[0].strip(): line.split(" = ")[1] for line in p.stdout.splitlines() if " = " in line}
    assert lines["settling_rigid_body.roll"].endswith(" s") and lines["tilt"].endswith(" rad")
    assert lines["overshoot_rigid_body.roll"].endswith(" %")
    assert 0 < float(lines["settling_rigid_body.roll"].split()[0]) < 0.5
    assert "--metric says" not in p.stdout


def test_the_exported_command_level_plant_has_the_command_inputs_and_says_so(tmp_path):
    """`wriggle export flight-commands plant.fmu --omit controller`: its inputs are the drive's
    three command inputs, which the controller fed, and its yaw setpoint (the heading loop's,
    which drive mode does not read); the drive's body-state inputs are fed by the body inside
    the plant, not left open. The command prints them."""
    from fmpy import read_model_description

    from helpers import cli
    from wriggle.systems import COMMANDS

    p = cli("export", "flight-commands", str(tmp_path / "plant.fmu"), "--omit", "controller")
    assert p.returncode == 0, p.stderr
    md = read_model_description(str(tmp_path / "plant.fmu"))
    inputs = sorted(v.name for v in md.modelVariables if v.causality == "input")
    assert inputs == sorted([f"drive.{dst}" for dst in COMMANDS.values()] + ["drive.yaw_setpoint"])
    assert f"4 inputs ({', '.join(v.name for v in md.modelVariables if v.causality == 'input')})" in p.stdout


def test_the_command_level_loop_of_ones_own_controller_has_a_measured_loop_gain(tmp_path):
    """`wriggle response flight-commands --swap controller=<a Python class> --input
    drive.torque_command_x --output controller.torque_cmd_x`: the sine is added to the connected
    command, and the loop gain broken there is printed and written with its crossover: for the
    PD law on the body's roll, |L| = |kp + j w kd| / (J1 w^2) far above the attitude loop's
    bandwidth (the wings' damping and the drive's sample aside), within 15 %."""
    import csv
    from pathlib import Path

    from helpers import cli

    example = Path(__file__).resolve().parents[2] / "examples" / "pd_controller.py"
    out = tmp_path / "resp"
    p = cli("response", "flight-commands", "--swap", f"controller={example}:PDController", "--input",
            "drive.torque_command_x", "--amplitude", "1e-8", "--output", "controller.torque_cmd_x",
            "--frequencies", "10,20,40", "--out", str(out))
    assert p.returncode == 0, p.stderr
    assert "the loop broken at drive.torque_command_x (fed by controller.torque_cmd_x)" in p.stdout
    assert "crossover (|L| = 1) at" in p.stdout and "phase margin" in p.stdout
    rows = list(csv.DictReader((out / "response.csv").open()))
    J1 = shipped("flight-commands").value("rigid_body.J1")  # kg m^2
    for row in rows:
        w = 2 * math.pi * float(row["frequency_Hz"])
        expected = abs(4e-6 + 1j * w * 2e-7) / (J1 * w * w)  # the example's kp_attitude, kd_attitude
        assert float(row["loop gain broken at drive.torque_command_x gain"]) == pytest.approx(expected, rel=0.15)
    assert (out / "bode.png").is_file()
