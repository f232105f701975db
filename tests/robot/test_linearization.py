"""The robot's linear model about hover and its closed loop's frequency response
(wriggle.control_design): the model against a finite difference in time written here, against
the equations' own entries (gravity's tilt, the kinematics), with the body's unstable modes; the
sine dwell against a discrete Fourier coefficient computed here; the robot's resonance near
10 Hz, where the paper puts it."""
import copy
import math

import numpy as np
import pytest

from helpers import cli, one_line_error
from wriggle import control_design
from wriggle.orchestrator.master import run
from wriggle.orchestrator.units import RAD_PER_DEG
from wriggle.systems import shipped

G = 9.81


@pytest.fixture(scope="module")
def hover():
    model, idle = control_design.linearize(shipped("flight")).without_idle_inputs()
    return model, idle


def step_difference(plant, inputs, h):
    """A and B from runs of one step written here: Phi(h) by central differences in each state's
    initial value and each input, then A = (Phi(h) - Phi(h)^-1) / 2h (error of order h^2) and
    B = (I + A h / 2)^-1 Gamma(h) / h."""
    states = list(control_design.BODY_STATES)
    d = 1e-6

    def end(params, held):
        s = copy.deepcopy(plant)
        for k, v in params.items():
            s.set(k, v)
        r = run(s, stop_time=h, inputs={k: [(0.0, v)] for k, v in held.items()}, variables=states, progress=False)
        assert r.completed, r.error
        return np.array([r[k][-1] for k in states])

    phi = np.column_stack([(end({p: d}, inputs) - end({p: -d}, inputs)) / (2 * d)
                           for p in control_design.BODY_STATES.values()])
    gamma = np.column_stack([(end({}, {**inputs, k: inputs[k] + d}) - end({}, {**inputs, k: inputs[k] - d})) / (2 * d)
                             for k in inputs])
    A = (phi - np.linalg.inv(phi)) / (2 * h)
    return A, np.linalg.solve(np.eye(len(A)) + A * h / 2, gamma / h)


@pytest.mark.slow
def test_the_hover_model_agrees_with_a_step_difference_written_here(hover):
    model, _ = hover
    plant, inputs = control_design.plant_at_hover(shipped("flight"))
    inputs = {k: inputs[k] for k in model.inputs}
    A, B = step_difference(plant, inputs, plant.step)
    assert np.max(np.abs(model.A - A)) < 1e-4 * np.max(np.abs(A)), np.max(np.abs(model.A - A))
    assert np.max(np.abs(model.B - B)) < 1e-4 * np.max(np.abs(B)), np.max(np.abs(model.B - B))


def test_the_hover_model_holds_the_equations_own_entries(hover):
    """Body-frame velocity: tilting by pitch tips the weight's thrust forward (+g), by roll to the
    side (-g); the angles integrate the rates, the position the velocity (at hover, in the same
    axes); no state moves yaw but its rate. The stroke's mean offset (Phi_m) pitches the body, its
    left-right difference (Phi_delta) rolls it, its amplitude (Phi) lifts it."""
    model, idle = hover
    i = {k.split(".")[1]: j for j, k in enumerate(model.states)}
    A, B = model.A, model.B
    assert A[i["vel_x"], i["pitch"]] == pytest.approx(G, rel=1e-3)
    assert A[i["vel_y"], i["roll"]] == pytest.approx(-G, rel=1e-3)
    for a, b in (("roll", "omega_x"), ("pitch", "omega_y"), ("yaw", "omega_z"), ("pos_x", "vel_x"), ("pos_y", "vel_y"),
                 ("pos_z", "vel_z")):
        assert A[i[a], i[b]] == pytest.approx(1.0, abs=1e-4), (a, b)  # (yaw: 1 + 3e-5, the wings' lagged damping)
    assert np.all(A[:, i["yaw"]] == 0) and np.all(A[:, i["pos_x"]] == 0)
    u = {k.split(".")[1]: j for j, k in enumerate(model.inputs)}
    assert model.inputs == ["wing_aero.Phi", "wing_aero.Phi_delta", "wing_aero.Phi_m"] and len(idle) == 12
    assert B[i["vel_z"], u["Phi"]] > 0 and abs(B[i["omega_x"], u["Phi_delta"]]) > 0 and abs(B[i["omega_y"], u["Phi_m"]]) > 0
    assert B[i["omega_x"], u["Phi_m"]] == 0 and B[i["omega_y"], u["Phi_delta"]] == 0


def test_hover_is_unstable_in_two_oscillatory_modes_of_a_few_hertz(hover):
    """The paper's body has an unstable natural mode of about 3 Hz: the wings' drag above the
    centre of mass swings it. Measured: pitch oscillating at 3.54 Hz (natural frequency 3.73 Hz),
    roll at 1.98 Hz (2.03; the wings' fore-aft drag is the larger), both growing; each mode is its
    axis's angle, rate and velocity."""
    model, _ = hover
    unstable = model.unstable()
    assert len(unstable) == 4
    assert all(1.0 < f < 5.0 and mode.imag != 0 and -1 < zeta < 0 for mode, f, zeta in unstable)
    assert len({round(f, 6) for _, f, _ in unstable}) == 2
    lines = [line for line in control_design.describe_modes(model) if line.endswith("unstable")]
    fast, slow = max(unstable, key=lambda m: m[1])[1], min(unstable, key=lambda m: m[1])[1]
    assert all(f"{fast:.4g}" not in line or "omega_y, pitch, vel_x" in line for line in lines)
    assert all(f"{slow:.4g}" not in line or "omega_x, roll, vel_y" in line for line in lines)
    assert len(lines) == 4


def test_quasi_steady_wings_and_systems_without_a_body_are_refused(tmp_path):
    from wriggle.orchestrator.errors import CosimError

    with pytest.raises(CosimError, match="linearize takes the stroke-averaged wings"):
        control_design.linearize(shipped("flight-robot"))
    with pytest.raises(CosimError, match="needs a controller and a rigid_body"):
        control_design.linearize(shipped("wingbeat"))


def dft_gain(s, f, amplitude, periods=5):
    """The closed loop's roll gain at f from a run made here: the wriggle from the system's
    start time, the roll's DFT coefficient over the last whole periods (the grid holds a whole
    number of samples a period) over the commanded sine's (no fit of offset or drift)."""
    start = s.value("controller.wriggle_start_time")
    s.set("controller.wriggle_frequency", f)
    s.set("controller.wriggle_roll_amplitude", amplitude)
    s.set("controller.wriggle_pitch_amplitude", amplitude)
    stop = start + max(control_design.SETTLE_PERIODS / f, control_design.SETTLE_S) + periods / f
    r = run(s, stop_time=round(stop / s.step) * s.step, variables=["rigid_body.roll"], progress=False)
    n = int(round(periods / f / s.step))
    t, y = r.time[-n - 1:-1], r["rigid_body.roll"][-n - 1:-1]
    e = np.exp(-2j * math.pi * f * t)
    return (2 / n * np.sum(y * e)) / (2 / n * np.sum(amplitude * np.sin(2 * math.pi * f * (t - start)) * e))


def test_the_sine_dwell_is_the_fourier_coefficient_of_a_run_made_here():
    """At 12.5 Hz (800 steps a period; the wriggle starts half a period off the grid's whole
    periods, so a reference sine of the wrong origin would flip the sign)."""
    f = 12.5
    (_, gains), = control_design.response(shipped("flight-test"), [f], 2 * RAD_PER_DEG)
    g = gains[("wriggle:roll", "rigid_body.roll")]
    here = dft_gain(shipped("flight-test"), f, 2 * RAD_PER_DEG)
    assert abs(g - here) < 1e-2 * abs(here), (g, here)  # (the roll's drift and harmonics: the methods differ there)
    assert 0.5 < abs(g) < 1.5 and np.angle(g) < -math.pi / 2  # (past the resonance: lagging by over 90 deg)


@pytest.mark.slow
def test_the_robot_configuration_resonates_in_roll_near_10_hz():
    """flight-robot, 10 deg setpoints (the paper's): the roll gain peaks between 9 and 13 Hz
    (measured 2.04 at 11.3 Hz) and at 10 Hz gives about the paper's 20 deg (measured 1.97);
    pitch stays near 1 (10 deg)."""
    freqs = [6.0, 8.0, 10.0, 11.3, 13.0, 16.0]
    rows = control_design.response(shipped("flight-robot"), freqs, 10 * RAD_PER_DEG)
    f, g = control_design.peak(rows, ("wriggle:roll", "rigid_body.roll"))
    assert 9.0 <= f <= 13.0 and abs(g) > 1.6
    at10 = dict(rows)[10.0]
    assert 1.8 < abs(at10[("wriggle:roll", "rigid_body.roll")]) < 2.2
    assert 0.8 < abs(at10[("wriggle:pitch", "rigid_body.pitch")]) < 1.3
    assert abs(dict(rows)[16.0][("wriggle:roll", "rigid_body.roll")]) < 1.0


@pytest.mark.slow
def test_the_commands_write_their_files_and_refuse_in_one_line(tmp_path):
    from wriggle.orchestrator.linear import LinearModel

    p = cli("linearize", "flight", "--out", str(tmp_path / "m.npz"))
    assert p.returncode == 0, p.stderr
    assert "4 unstable eigenvalue(s), oscillating at 1.983, 3.539 Hz" in p.stdout and "about hover" in p.stdout and "wing_aero.Phi = 0.649" in p.stdout
    assert LinearModel.load(tmp_path / "m.npz").inputs == ["wing_aero.Phi", "wing_aero.Phi_delta", "wing_aero.Phi_m"]
    # a tilted, spinning start is no hover, and the command says how fast it moves there
    p = cli("linearize", "flight", "--set", "rigid_body.roll0=60deg", "--set", "rigid_body.omega0_z=20", "--out",
            str(tmp_path / "m2.npz"))
    assert p.returncode == 0, p.stderr
    assert "about hover" not in p.stdout and "not an equilibrium: there rigid_body.omega_z changes" in p.stdout
    p = cli("response", "flight-test", "--frequencies", "5,10", "--out", str(tmp_path / "r"))
    assert p.returncode == 0, p.stderr
    lines = (tmp_path / "r" / "response.csv").read_text().splitlines()
    assert len(lines) == 3 and lines[0].startswith("frequency_Hz,wriggle:roll -> rigid_body.roll gain")
    assert (tmp_path / "r" / "bode.png").stat().st_size > 10_000
    one_line_error(cli("response", "flight-test", "--frequencies", "10:1:5"), "--frequencies", "LOW:HIGH:N")
    one_line_error(cli("linearize", "flight-robot"), "stroke-averaged wings")
    one_line_error(cli("response", "heading"), "flight mode")
    one_line_error(cli("response", "flight-test", "--pair", "wriggle:yaw=rigid_body.yaw"), "--pair")


@pytest.mark.parametrize("interval", [5e-4, 1e-3, 2e-3])
def test_the_command_level_plant_is_the_bodys_inertia_behind_the_drives_sample(interval):
    """flight-commands without its controller: the drive samples the thrust and torque commands
    one control period (0.1 ms) after they are given; the model says so, and its B is the
    body's 1/J1, 1/J2 and 1/m within 1 % at every interval (a map that ignored the delay gives
    0.80, 0.90, 0.95 of them)."""
    s = shipped("flight-commands")
    model = control_design.linearize(s, interval=interval)
    i = {k.split(".")[-1]: j for j, k in enumerate(model.states)}
    u = {k.split(".")[-1]: j for j, k in enumerate(model.inputs)}
    assert sorted(u) == ["thrust_command", "torque_command_x", "torque_command_y"]
    assert model.dead_time.tolist() == pytest.approx([1e-4] * 3, abs=1e-12)
    assert model.B[i["omega_x"], u["torque_command_x"]] * s.value("rigid_body.J1") == pytest.approx(1.0, rel=0.01)
    assert model.B[i["omega_y"], u["torque_command_y"]] * s.value("rigid_body.J2") == pytest.approx(1.0, rel=0.01)
    assert model.B[i["vel_z"], u["thrust_command"]] * s.value("rigid_body.m") == pytest.approx(1.0, rel=0.01)
