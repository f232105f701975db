"""The one step loop against its oracles (tests/oracles.py): the Python loop bit for bit in
both algorithms, the monolithic C++ loop, instance names that change nothing, a failure
mid-run, and a schedule that would write outside its rows."""

import numpy as np
import pytest

from wriggle.orchestrator import System
from wriggle.systems import shipped
from oracles import run
from wriggle.orchestrator import algorithms
from helpers import cli, one_line_error


def test_gauss_seidel_and_jacobi_both_run_and_differ_only_slightly():
    a = run(shipped("stroke-averaged"), stop_time=0.2, progress=False, variables=["rigid_body.roll"])
    b = run(shipped("stroke-averaged"), stop_time=0.2, progress=False, variables=["rigid_body.roll"],
            algorithm="jacobi")
    assert not np.array_equal(a.data, b.data)
    np.testing.assert_allclose(a.data, b.data, atol=0.02 * np.max(np.abs(a.data)))


@pytest.mark.parametrize("algorithm", list(algorithms()))  # every algorithm of the loop's table
@pytest.mark.parametrize("name", ["flight", "stroke-averaged"])
def test_compiled_kernel_and_python_loop_are_identical(name, algorithm):
    """The C++ step loop makes the Python loop's calls in the Python loop's order: bit for bit."""
    a = run(shipped(name), stop_time=0.2, progress=False, engine="python", algorithm=algorithm, output_interval=3e-4)
    b = run(shipped(name), stop_time=0.2, progress=False, engine="kernel", algorithm=algorithm, output_interval=3e-4)
    assert a.data.shape == b.data.shape == (668, len(a.columns))  # every 3rd of 2000 points, and the last
    assert np.array_equal(a.time, b.time) and np.array_equal(a.data, b.data)
    assert a.summary == b.summary


@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_failure_mid_run_keeps_the_rows_and_says_where(tmp_path, engine):
    s = shipped("kinematics")
    s.set("rigid_body.J1", 1e-15)
    s.set("rigid_body.J2", 1e-15)
    s.set("rigid_body.J3", 1e-15)
    s.set("controller.wriggle_torque_amplitude", 1e-3)
    s.set("controller.wriggle_start_time", 0.2)  # the body spins up beyond any range from 0.2 s
    out = tmp_path / "r.csv"
    r = run(s, stop_time=0.5, csv=out, progress=False, engine=engine)
    assert not r.completed
    # the component that refused is named first: the controller, handed an absurd body rate
    assert r.error.startswith("controller failed at t = 0.200") and "omega_x" in r.error
    assert "outside its valid range" in r.error
    assert r.csv == tmp_path / "r.partial.csv" and not out.exists()  # only a complete run writes r.csv
    lines = r.csv.read_text().splitlines()
    assert len(lines) == r.rows + 1 and 2000 <= r.rows < 2010
    assert all(len(line.split(",")) == len(lines[0].split(",")) for line in lines)
    p = cli("run", "kinematics", "--set", "rigid_body.J1=1e-15", "--set", "rigid_body.J2=1e-15",
            "--set", "rigid_body.J3=1e-15", "--set", "controller.wriggle_torque_amplitude=1e-3",
            "--set", "controller.wriggle_start_time=0.2", "--out", str(tmp_path / "c.csv"), "--quiet")
    one_line_error(p, "run stopped:", "failed at t = 0.200", "rows up to there are in", start="wriggle: error:")
    assert all(len(line.split(",")) == len(lines[0].split(",")) for line in lines)


@pytest.mark.parametrize("name", ["flight", "stroke-averaged"])
def test_monolithic_loop_equals_the_fmu_master(name):
    """The benchmark's floor, the C++ model classes in one loop with no FMI, wired by the same
    Plan, gives the master's results bit for bit: the FMI layer changes nothing numerically."""
    from oracles import run_monolithic

    s = shipped(name)
    s.set("controller.wriggle_start_time", 0.05)  # compare where the body moves (and, coupled, the wings feel it)
    outputs = [f"rigid_body.{v}" for v in ("roll", "pitch", "yaw", "omega_x", "omega_y", "omega_z", "pos_x", "pos_y",
                                             "pos_z", "vel_x", "vel_y", "vel_z")]
    out = run_monolithic(s, 0.3, outputs)
    r = run(s, stop_time=0.3, progress=False, variables=outputs)
    assert abs(out["rigid_body.roll"]) > 1e-3 and abs(out["rigid_body.omega_x"]) > 1e-2  # the body moves
    for v, x in out.items():
        assert r[v][-1] == x, v


def test_the_compiled_loop_refuses_a_schedule_that_would_write_outside_its_rows():
    """The loop writes each recorded value into its row by column index: a column that is the
    time's (0) or below is refused when the schedule is made, one past the row's end when it
    runs, as is a recording interval below 1 (a modulo by zero), instead of writing outside
    the array or crashing."""
    from wriggle.orchestrator._kernel import Schedule
    from wriggle.orchestrator.master import Master

    m = Master(shipped("flight"), stop_time=0.01)
    m.initialize()
    try:
        comps, links, records, inputs, algorithm, before, _ = m._schedule_arguments()
        bad = [(records[0][0], records[0][1], [0] * len(records[0][2]), records[0][3])] + records[1:]  # every column 0
        with pytest.raises(ValueError, match="record column 0 out of range"):
            Schedule(comps, links, bad, inputs, algorithm, before)
        sched = Schedule(comps, links, records, inputs, algorithm, before)
        width = 1 + len(m.columns)
        with pytest.raises(ValueError, match=f"out has {width - 1} columns; a record writes column {width - 1}"):
            sched.run(0.0, m.step, 0, 0, 1, np.empty((4, width - 1)), 1)
        with pytest.raises(ValueError, match="every must be at least 1, got 0"):
            sched.run(0.0, m.step, 0, 0, 0, np.empty((4, width)), 1)
        with pytest.raises(ValueError, match="a buffer of no rows; recording needs room for at least one"):
            sched.run(0.0, m.step, 0, 10, 1, np.empty((0, width)), 0)  # (would return at once, forever)
        out = np.full((4, width), np.nan)
        assert sched.run(0.0, m.step, 0, 0, 1, out, 1) == (1, 1, None, False)  # point 0 recorded, no step, no failure
        assert out[0, 0] == 0.0 and np.isfinite(out[0]).all() and np.isnan(out[1:]).all()
    finally:
        m.close()


@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_instance_names_do_not_change_the_results(engine):
    """The same system with its instances renamed so that their names sort against the
    execution order (aero, body, ctl): the master orders the exchange by the execution order,
    never by name, so every recorded column is the same bit for bit. (Ordered by name, the
    body would take the wings' forces before the wings had the new kinematics.)"""
    from wriggle.orchestrator.system import Component, Connection

    s = shipped("flight")
    s.set("controller.wriggle_start_time", 0.0)  # so that the body rolls and pitches at once
    new = {"controller": "ctl", "wing_aero": "aero", "rigid_body": "body"}
    r = System(s.name, {new[n]: Component(new[n], c.fmu) for n, c in s.components.items()},
               [Connection(new[k.src], k.src_var, new[k.dst], k.dst_var) for k in s.connections],
               {new[n]: dict(p) for n, p in s.parameters.items()}, s.start_time, s.stop_time, s.step)
    variables = ["rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw", "rigid_body.pos_z", "wing_aero.force_z",
                 "controller.thrust_cmd"]
    a = run(s, stop_time=0.05, progress=False, variables=variables, engine=engine)
    b = run(r, stop_time=0.05, progress=False, engine=engine,
            variables=[new[v.split(".")[0]] + "." + v.split(".")[1] for v in variables])
    assert np.array_equal(a.time, b.time) and np.array_equal(a.data, b.data)
    assert np.ptp(a.data[:, 0]) > 0 and np.ptp(a.data[:, 4]) > 0  # the body rolls, the wings' lift swings

