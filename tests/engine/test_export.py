"""A whole system as one FMU (``wriggle export SYSTEM robot.fmu``): fmpy validates it; stepped by
fmpy at the system's step it gives the SSP run's rows bit for bit, and at ten steps per call
every tenth row; the plant exported without its controller, fed the controller's recorded
commands, gives the closed loop's body bit for bit; fmusim runs it; a wrong step, a call out of
order and an FMI 3 component are refused by name. Every comparison covers the wriggle (started
at 0.05 s) and asserts that the compared signals move there.
"""
import os
import subprocess
import sys

import fmpy
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from wriggle.orchestrator import CosimError
from wriggle.analysis import run
from wriggle.systems import shipped
from wriggle.orchestrator.export import export_fmu

STOP = 0.3
OUTS = ["rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw", "rigid_body.pos_z", "wing_aero.force_z",
        "wing_aero.torque_x", "controller.Phi", "controller.Phi_delta"]


def flight():
    s = shipped("flight")
    s.set("controller.wriggle_start_time", 0.05)
    return s


@pytest.fixture(scope="module")
def robot(tmp_path_factory):
    return export_fmu(flight(), tmp_path_factory.mktemp("export") / "robot.fmu")


@pytest.fixture(scope="module")
def reference():
    r = run(flight(), stop_time=STOP, progress=False)
    for k in ("rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw", "wing_aero.force_z"):
        assert np.ptp(r[k]) > 1e-6, k  # the wriggle moves them in the window
    return r


def test_fmpy_validates_the_exported_fmu_and_it_names_the_systems_variables(robot):
    assert fmpy.validation.validate_fmu(str(robot)) == []
    md = fmpy.read_model_description(str(robot))
    names = {v.name: v for v in md.modelVariables}
    assert md.coSimulation.modelIdentifier == "robot" and float(md.defaultExperiment.stepSize) == 1e-4
    assert names["rigid_body.roll"].causality == "output" and names["rigid_body.roll"].unit == "rad"
    assert names["controller.wriggle_start_time"].causality == "parameter"
    assert float(names["controller.wriggle_start_time"].start) == 0.05  # the system's value
    s = flight()
    connected = {f"{k.dst}.{k.dst_var}" for k in s.connections}
    unconnected = sorted(f"{n}.{v}" for n, c in s.components.items() for v in c.ports("input")
                         if f"{n}.{v}" not in connected)
    assert sorted(v.name for v in md.modelVariables if v.causality == "input") == unconnected  # yaw_setpoint
    assert names["rigid_body.disturbance_seed"].type == "Integer"


def test_stepped_at_the_systems_step_it_gives_the_ssp_runs_rows_bit_for_bit(robot, reference):
    f = fmpy.simulate_fmu(str(robot), stop_time=STOP, step_size=1e-4, output_interval=1e-4, output=OUTS)
    assert np.array_equal(f["time"], reference.time)
    for k in OUTS:
        assert np.array_equal(f[k], reference[k]), k


def test_ten_system_steps_per_call_give_every_tenth_row(robot, reference):
    f = fmpy.simulate_fmu(str(robot), stop_time=STOP, step_size=1e-3, output_interval=1e-3, output=OUTS)
    assert len(f) == 301
    for k in OUTS:
        assert np.array_equal(f[k], reference[k][::10]), k


def _slave(path, tmp_path, name="x"):
    """The exported FMU through the orchestrator's FMU handle (fmpy, its log kept): (slave, md, handle)."""
    from wriggle.orchestrator.fmu import Fmu

    f = Fmu(path, instance_name=name)
    return f.slave, f.md, f


def test_wrong_steps_and_calls_out_of_order_are_refused_with_a_message(robot, tmp_path):
    s, md, f = _slave(robot, tmp_path)
    with pytest.raises(FMICallException):
        s.doStep(0.0, 1e-4)
    assert "fmi2DoStep: not allowed in state Instantiated" in f.last_error()
    s.reset()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    with pytest.raises(FMICallException):
        s.doStep(0.0, 1.5e-4)
    assert "not a whole number of the system's steps" in f.last_error()
    s.reset()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.doStep(0.0, 1e-4)
    with pytest.raises(FMICallException):
        s.doStep(0.0, 1e-4)  # not the system's time any more
    assert "is not the system's time" in f.last_error()
    f.close()


def _initialized(path, tmp_path):
    s, md, f = _slave(path, tmp_path)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    return s, md, f


@pytest.mark.parametrize("H, message", [
    (1e4, "a step of 10000 s is 100000000 internal steps of 0.0001 s; one fmi2DoStep takes 1 to 1000000"),
    (100.00005, "a step of 100.00005 s is not a whole number of the system's steps of 0.0001 s"),
    (0.30005, "a step of 0.30005 s is not a whole number"),
    (0.5e-4, "a step of 5e-05 s is not a whole number"),
    (0.0, "a step of 0 s is not internal steps"),
])
def test_a_step_too_long_or_not_whole_is_refused_at_once(robot, tmp_path, H, message):
    """A 1e4 s step would run 1e8 steps with no way to cancel; half a step over a long call
    would slip through a check relative to the call's length. Both refused before any step."""
    s, md, f = _initialized(robot, tmp_path)
    with pytest.raises(FMICallException):
        s.doStep(0.0, H)
    assert message in f.last_error(), f.last_error()
    f.close()


def test_tunable_parameters_are_tunable_while_stepping_and_fixed_ones_say_so(robot, tmp_path):
    """What the exported model description declares is what the FMU does: a tunable parameter
    set between steps reaches its component (the wriggle's phase changes the roll it makes), a
    fixed one is refused by name."""
    import math

    md = fmpy.read_model_description(str(robot))
    var = {v.name: v for v in md.modelVariables}
    tunable = [v for v in md.modelVariables if v.causality == "parameter" and v.variability == "tunable"]
    assert var["controller.wriggle_phase"].variability == "tunable" and len(tunable) > 10
    fixed = next(v for v in md.modelVariables if v.causality == "parameter" and v.variability == "fixed")

    def roll_after(phase):
        s, _, f = _initialized(robot, tmp_path)
        s.doStep(0.0, 0.05)
        s.setReal([var["controller.wriggle_phase"].valueReference], [phase])
        s.doStep(0.05, 0.1)
        roll = s.getReal([var["rigid_body.roll"].valueReference])[0]
        f.close()
        return roll
    assert roll_after(math.pi / 2) != roll_after(-math.pi / 2)
    s, _, f = _initialized(robot, tmp_path)
    with pytest.raises(FMICallException):
        s.setReal([fixed.valueReference], [float(fixed.start)]) if fixed.type == "Real" else \
            s.setInteger([fixed.valueReference], [int(fixed.start)])
    assert f"{fixed.name} is a fixed parameter; it is set before initialization" in f.last_error()
    f.close()


def test_the_plant_without_its_controller_fed_the_recorded_commands_gives_the_closed_loops_body(tmp_path, reference):
    """--omit controller: the wing model's command inputs are the FMU's; fed at every step the
    commands the controller gave in the closed loop, the body's outputs are the closed loop's."""
    s = flight()
    plant = export_fmu(s, tmp_path / "plant.fmu", omit=["controller"])
    md = fmpy.read_model_description(str(plant))
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    fed = sorted({f"controller.{k.src_var}" for k in s.connections if k.src == "controller"})
    wires = {f"{k.dst}.{k.dst_var}": f"{k.src}.{k.src_var}" for k in s.connections if k.src == "controller"}
    assert sorted(inputs) == sorted(wires) and fed
    full = run(flight(), stop_time=STOP, progress=False, variables=sorted(set(wires.values())) + OUTS[:4])
    vr = {v.name: v.valueReference for v in md.modelVariables}
    x, _, handle = _slave(plant, tmp_path, "plant")
    x.setupExperiment(startTime=0.0)
    x.enterInitializationMode()
    x.exitInitializationMode()
    rows = []
    for i in range(round(STOP / 1e-4) + 1):
        x.setReal([vr[n] for n in wires], [float(full[wires[n]][i]) for n in wires])
        rows.append(x.getReal([vr[k] for k in OUTS[:4]]))
        if i < round(STOP / 1e-4):
            x.doStep(i * 1e-4, 1e-4)
    handle.close(terminate=True)
    rows = np.array(rows)
    for j, k in enumerate(OUTS[:4]):
        assert np.array_equal(rows[1:, j], full[k][1:]), k
    with pytest.raises(CosimError, match="no such component; the system has controller, wing_aero, rigid_body"):
        export_fmu(s, tmp_path / "x.fmu", omit=["autopilot"])


def test_an_fmi3_component_is_refused_by_name(tmp_path):
    from wriggle.systems import use_fmi_version

    with pytest.raises(CosimError, match="component rigid_body: RigidBody.fmu is an FMI 3.0 FMU"):
        export_fmu(use_fmi_version(shipped("flight"), 3, ["rigid_body"]), tmp_path / "x.fmu")


def test_fmusim_runs_the_exported_system(robot, tmp_path, reference):
    from wriggle.orchestrator import crosscheck as cc

    fmusim = cc.find_fmusim()
    if fmusim is None:
        if os.environ.get("WRIGGLE_ALLOW_NO_FMUSIM"):
            pytest.skip("fmusim not built (../shared/tools/fmusim/build.sh)")
        pytest.fail("fmusim not found: make test builds it from ../shared/tools/fmusim")
    out = tmp_path / "out.csv"
    p = subprocess.run([str(fmusim), "--interface-type", "cs", "--stop-time", str(STOP), "--output-file", str(out),
                        str(robot)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    header = out.read_text().splitlines()[0].replace('"', "").split(",")
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    col = header.index("rigid_body.roll")
    assert data.shape[0] == len(reference.time)
    # fmusim's CSV prints 17 significant digits at most: to that
    np.testing.assert_allclose(data[:, col], reference["rigid_body.roll"], rtol=1e-15, atol=1e-300)


@pytest.mark.slow
def test_the_command_line_exports_a_system_and_the_plant(tmp_path):
    out = tmp_path / "r.fmu"
    p = subprocess.run([sys.executable, "-m", "wriggle.cli", "export", "flight", str(out)], capture_output=True,
                       text=True)
    assert p.returncode == 0 and out.is_file(), p.stderr
    p = subprocess.run([sys.executable, "-m", "wriggle.cli", "export", "flight", str(tmp_path / "p.ssp"), "--omit",
                        "controller"], capture_output=True, text=True)
    assert p.returncode != 0 and "--omit: only an exported .fmu" in p.stderr
    p = subprocess.run([sys.executable, "-m", "wriggle.cli", "export", "flight", str(tmp_path / "p.fmu"), "--omit",
                        "controller"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    md = fmpy.read_model_description(str(tmp_path / "p.fmu"))
    assert any(v.causality == "input" for v in md.modelVariables)


def test_the_exported_plant_declares_its_dependencies_and_flies_with_a_controller_fmu(tmp_path, reference):
    """The plant's outputs declare the inputs they reach through its components' feedthrough
    and connections: the wing loads depend on the wing commands, the body's states on none. So
    plant plus the shipped controller FMU is no algebraic loop for the master, and the loop
    flies as the shipped system does, the body's outputs bit for bit."""
    from helpers import closed_by
    from wriggle.registry import fmu_path

    s = flight()
    plant = export_fmu(s, tmp_path / "plant.fmu", omit=["controller"])
    md = fmpy.read_model_description(str(plant))
    deps = {u.variable.name: {d.name for d in u.dependencies} for u in md.outputs}
    commands = {f"{k.dst}.{k.dst_var}" for k in s.connections if k.src == "controller"}
    assert deps["rigid_body.roll"] == set() and deps["rigid_body.vel_z"] == set()
    assert deps["wing_aero.force_z"] and deps["wing_aero.force_z"] <= commands
    init = {u.variable.name: {d.name for d in u.dependencies if d.causality == "input"} for u in md.initialUnknowns}
    assert init == deps
    loop = closed_by(s, fmu_path("FlightController"), plant, "plant-and-controller")
    r = run(loop, stop_time=STOP, progress=False, variables=[f"plant.{k}" for k in OUTS[:4]])
    assert r.completed, r.error
    for k in OUTS[:4]:
        assert np.array_equal(r[f"plant.{k}"], reference[k]), k
