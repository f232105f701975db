"""Model Exchange FMUs through the master (model_exchange.py, native/model_exchange.hpp): the
Reference FMUs' Model Exchange builds against their reference results and against closed forms
and an independent integrator, their events where the equations put them, a mixed system of
Model Exchange and our co-simulation FMUs against fmusim, and the refusals.

The references: each Reference FMU's result was made by its co-simulation interface, which
is forward Euler at the model's FIXED_SOLVER_STEP (its config.h) with events at the ends of
the steps; run with that solver here, the Model Exchange build must give the same bits. The
adaptive solvers are held to what they promise: a closed form (Dahlquist's exp(-k t),
BouncingBall's bounce times) or SciPy's DOP853 and Radau at tolerances a thousand times
tighter, within a small multiple of their own tolerance."""
import csv
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest

from wriggle.orchestrator import CosimError, Master, MasterError, run
from wriggle.orchestrator.model_exchange import Solver
from wriggle.orchestrator.system import System
from test_reference_fmus import SCRIPT, cells, read_reference, reference  # noqa: F401 - the fixture

SOURCES = SCRIPT.parent / "src"
MODELS = {"2.0": ["BouncingBall", "Dahlquist", "Feedthrough", "Resource", "Stair", "VanDerPol"],
          "3.0": ["BouncingBall", "Dahlquist", "Feedthrough", "Resource", "Stair", "StateSpace", "VanDerPol"]}
MOVING = {"BouncingBall": "h", "Dahlquist": "x", "VanDerPol": "x0", "Stair": "counter", "StateSpace": "y[1]"}


def fixed_step(model):
    """The model's own solver step, from its vendored config.h."""
    return float(re.search(r"FIXED_SOLVER_STEP\s+(\S+)", (SOURCES / model / "config.h").read_text()).group(1))


def me(path, solver=None, name="m"):
    s = System(name=path.stem)
    s.add(name, path, implementation="ModelExchange", solver=solver)
    de = s.components[name].md.defaultExperiment
    s.start_time = float(de.startTime or 0.0) if de is not None else 0.0
    if de is not None and de.stopTime is not None:
        s.stop_time = float(de.stopTime)
    return s


def counted(system, step, stop_time, name="m"):
    """(result, the solver's counts) of one run."""
    m = Master(system, step=step, stop_time=stop_time)
    try:
        m.step_until(stop_time)
    except MasterError as exc:  # (an FMU that ends the simulation ends the run there)
        if "the run has ended" not in str(exc):
            raise
    counts = m.instances[name].counts
    return m.result(), counts


@pytest.mark.parametrize("version,model", [(v, m) for v in MODELS for m in MODELS[v]])
def test_every_model_exchange_reference_fmu_matches_its_reference_with_the_solver_that_made_it(reference, version,
                                                                                               model):
    """On the reference's grid with forward Euler at the model's own step, every column of the
    reference is matched bit for bit (BouncingBall's bounces, Stair's time events and its end
    of the simulation at 9 s, Feedthrough's and StateSpace's inputs held, Resource's file); the
    compared signals move."""
    ref = read_reference(reference / "results" / f"{model}_out.csv")
    t_ref = np.array([float(x) for x in ref["time"]])
    s = me(reference / version / f"{model}.fmu", Solver("euler", step=fixed_step(model)))
    step = t_ref[1] - t_ref[0]
    r = run(s, step=step, stop_time=s.start_time + round((t_ref[-1] - s.start_time) / step) * step)
    assert r.completed, r.error
    assert len(r.time) == len(t_ref)
    compared = 0
    for name, texts in ref.items():
        if name == "time":
            continue
        if f"m.{name}" in r.columns:
            got, want = [r[f"m.{name}"]], [cells(texts)]
        elif f"m.{name}[1]" in r.columns:
            values = np.array([[float(x) for x in row.split()] for row in texts])
            got, want = [r[f"m.{name}[{j + 1}]"] for j in range(values.shape[1])], list(values.T)
        else:
            continue
        for g, w in zip(got, want):
            if isinstance(w, list):
                assert [x.hex() if isinstance(x, bytes) else x for x in g] == w, name
            else:
                assert np.array_equal(np.asarray(g, dtype=float), w), (name, np.max(np.abs(np.asarray(g, float) - w)))
            compared += 1
    assert compared >= 1
    if model in MOVING:
        assert np.ptp(r[f"m.{MOVING[model]}"]) > 0
    if model == "Stair":
        assert r.ended == "m ended the simulation at t = 9 s"


def bounces(h0=1.0, g=9.81, e=0.7, v_min=0.1, until=3.0):
    """BouncingBall's event times in closed form: free fall from h0, each bounce returning e
    times the speed, the last one the bounce whose return speed is below v_min (the ball stops)."""
    t = math.sqrt(2 * h0 / g)
    out, v = [t], g * t
    while e * v >= v_min:
        v *= e
        t += 2 * v / g
        if t > until:
            break
        out.append(t)
    return np.array(out)


def ball_height(t, h0=1.0, g=9.81, e=0.7, v_min=0.1):
    times = bounces(h0, g, e, v_min, until=np.inf)
    h = np.empty_like(t)
    for i, ti in enumerate(t):
        k = np.searchsorted(times, ti)
        if k == 0:
            h[i] = h0 - 0.5 * g * ti ** 2
        elif k >= len(times) and e * g * math.sqrt(2 * h0 / g) * e ** (len(times) - 1) < v_min:
            h[i] = 0.0
        else:
            v = e ** k * g * times[0]
            dt = ti - times[k - 1]
            h[i] = v * dt - 0.5 * g * dt ** 2
    return h


@pytest.mark.parametrize("version", ["2.0", "3.0"])
@pytest.mark.parametrize("name", ["dopri5", "rosenbrock"])
def test_the_ball_bounces_where_the_closed_form_says(reference, version, name):
    """Each bounce is a state event located on the step's interpolant: its time matches the
    closed form within 1e-8 s (a located event, not the next communication point 10 ms later),
    the last bounce stops the ball, and the height at every row matches the closed form."""
    solver = Solver(name, rtol=1e-10, atol=1e-12, event_tolerance=1e-12)
    s = me(reference / version / "BouncingBall.fmu", solver)
    r, counts = counted(s, 0.01, 3.0)
    assert r.completed, r.error
    want = bounces()
    got = np.array(counts["event_times"])
    assert len(want) == 11 and len(got) == len(want), (got, want)
    assert np.max(np.abs(got - want)) < 1e-8, got - want
    assert np.max(np.abs(r["m.h"] - ball_height(r.time))) < 1e-7
    assert r["m.v"][-1] == 0.0 and r["m.h"][-1] < 1e-300  # (at rest, just above the floor)
    # the Euler solver places each bounce at the end of one of its 1 ms steps (off the
    # communication grid), the first after the closed form's time
    r, counts = counted(me(reference / version / "BouncingBall.fmu", Solver("euler", step=1e-3)), 0.01, 3.0)
    steps = np.array(counts["event_times"]) / 1e-3
    assert np.max(np.abs(steps - np.round(steps))) < 1e-6 and np.any(np.round(steps) % 10 != 0)
    assert 0 < counts["event_times"][0] - want[0] < 5e-3


def scipy_solution(f, y0, t, **kw):
    from scipy.integrate import solve_ivp

    sol = solve_ivp(f, (t[0], t[-1]), y0, t_eval=t, **kw)
    assert sol.success
    return sol.y


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_the_adaptive_solvers_hold_their_tolerance(reference, version):
    """VanDerPol (mu = 1) against SciPy's DOP853 at rtol 1e-13, Dahlquist against exp(-k t):
    dopri5 and rosenbrock within a small multiple of the tolerance asked for, and closer when
    asked for more (on a grid of 0.5 s, so that the tolerance, not the grid, sets the steps),
    at the cost in steps that the order of each method predicts."""
    t_end = 20.0
    exact = None
    errors, steps = {}, {}
    for name in ("dopri5", "rosenbrock"):
        for rtol in (1e-5, 1e-8):
            r, counts = counted(me(reference / version / "VanDerPol.fmu", Solver(name, rtol=rtol, atol=rtol)), 0.5,
                                t_end)
            assert r.completed, r.error
            steps[name, rtol] = counts["steps"]
            if exact is None:
                exact = scipy_solution(lambda t, x: [x[1], (1 - x[0] ** 2) * x[1] - x[0]], [2.0, 0.0], r.time,
                                       method="DOP853", rtol=1e-13, atol=1e-13)
            err = max(np.max(np.abs(r["m.x0"] - exact[0])), np.max(np.abs(r["m.x1"] - exact[1])))
            errors[name, rtol] = err
            assert err < 200 * rtol, (name, rtol, err)
        assert errors[name, 1e-8] < errors[name, 1e-5] / 30, errors
    # a thousand times the accuracy costs 1000^(1/5) ~ 4 times the steps of a fifth-order pair,
    # 1000^(1/2) ~ 32 those of a second-order method: each error estimate has its order
    assert 3 < steps["dopri5", 1e-8] / steps["dopri5", 1e-5] < 6, steps
    assert 20 < steps["rosenbrock", 1e-8] / steps["rosenbrock", 1e-5] < 45, steps
    r = run(me(reference / version / "Dahlquist.fmu", Solver("dopri5", rtol=1e-9, atol=1e-12)), step=0.1,
            stop_time=10.0)
    assert np.max(np.abs(r["m.x"] - np.exp(-r.time))) < 1e-8 and r["m.x"][-1] < 1e-4


def test_a_stiff_model_takes_the_stiff_solver(reference):
    """Roberts' reaction kinetics (FMI 3.0; rates 0.04, 1e4, 3e7 1/s): rosenbrock follows SciPy's
    Radau within 10 times its tolerance in a few hundred steps, where dopri5, held down by
    stability rather than accuracy, takes over 20 times as many; y1 + y2 + y3 = 1 throughout."""
    def roberts(t, y):
        y3 = 1 - y[0] - y[1]
        return [-0.04 * y[0] + 1e4 * y[1] * y3, 0.04 * y[0] - 1e4 * y[1] * y3 - 3e7 * y[1] ** 2]

    fmu = reference / "3.0" / "Roberts.fmu"

    def me0(solver):
        s = me(fmu, solver)
        s.start_time = 0.0
        return s

    r, stiff = counted(me0(Solver("rosenbrock", rtol=1e-5, atol=1e-9)), 0.1, 40.0)
    assert r.completed, r.error
    y = scipy_solution(roberts, [1.0, 0.0], r.time, method="Radau", rtol=1e-11, atol=1e-15)
    assert np.max(np.abs(r["m.y1"] - y[0]) / y[0]) < 1e-4
    assert np.max(np.abs(r["m.y2"] - y[1])) < 1e-4 * np.max(y[1])
    assert np.max(np.abs(r["m.y1"] + r["m.y2"] + r["m.y3"] - 1)) < 1e-12 and r["m.y3"][-1] > 0.2
    _, explicit = counted(me0(Solver("dopri5", rtol=1e-5, atol=1e-9)), 0.1, 40.0)
    assert explicit["steps"] > 20 * stiff["steps"] and stiff["steps"] < 2000, (explicit, stiff)


@pytest.mark.parametrize("name", ["dopri5", "rosenbrock"])
def test_time_events_are_stepped_to_exactly(reference, name):
    """Stair's counter counts its time events (one a second): on a grid of 0.4 s, where most of
    them fall inside a step, the adaptive solvers land on each exactly, the counts equal the
    reference's at the rows both have, and the FMU ends the run at 9 s."""
    ref = read_reference(reference / "results" / "Stair_out.csv")
    want = dict(zip(np.round([float(t) for t in ref["time"]], 9), cells(ref["counter"])))
    r, counts = counted(me(reference / "2.0" / "Stair.fmu", Solver(name)), 0.4, 10.0)
    assert r.ended == "m ended the simulation at t = 9 s"
    assert counts["event_times"] == pytest.approx([float(k) for k in range(1, 10)], abs=1e-12)
    rows = [(t, c) for t, c in zip(np.round(r.time, 9), r["m.counter"]) if t < 9]
    assert len(rows) == 23 and all(c == want[t] for t, c in rows), rows


def mixed_system(reference):
    """The kinematics robot (controller and rigid body, co-simulation FMUs) with two Model
    Exchange FMUs: VanDerPol's x0 as the yaw setpoint (rad), and Feedthrough relaying the roll
    torque command to the body."""
    from wriggle.systems import shipped

    s = shipped("kinematics")
    euler = Solver("euler", step=s.step)
    s.add("oscillator", reference / "2.0" / "VanDerPol.fmu", implementation="ModelExchange", solver=euler)
    s.set("oscillator.mu", 3.0)
    s.connect("oscillator", "x0", "controller", "yaw_setpoint")
    plain = s.variant()
    s.connections = [c for c in s.connections if c.dst_var != "torque_x"]
    s.add("relay", reference / "3.0" / "Feedthrough.fmu", implementation="ModelExchange", solver=euler)
    s.connect("controller", "torque_cmd_x", "relay", "Float64_continuous_input")
    s.connect("relay", "Float64_continuous_output", "rigid_body", "torque_x")
    return s, plain


def test_a_mixed_system_runs_exports_to_ssp_and_agrees_with_fmusim(reference, tmp_path):
    """Model Exchange and co-simulation FMUs in one loop: the relay is transparent (the same
    bits as the system without it), the SSP written keeps each component's implementation and
    solver and runs to the same bits, and every component alone under fmusim (the Model Exchange
    ones through its Model Exchange interface and Euler solver) reproduces its outputs."""
    from wriggle.orchestrator.crosscheck import find_fmusim, replay_fmusim
    from wriggle.orchestrator.ssp import load, write_ssp

    s, plain = mixed_system(reference)
    r = run(s)
    assert r.completed, r.error
    assert np.array_equal(r["rigid_body.roll"], run(plain)["rigid_body.roll"])
    assert np.ptp(r["oscillator.x0"]) > 0.05 and np.ptp(r["rigid_body.roll"]) > 0
    back = load(write_ssp(s, tmp_path / "mixed.ssp"))
    assert back.components["relay"].implementation == "ModelExchange"
    assert back.components["oscillator"].solver == s.components["oscillator"].solver
    r2 = run(back)
    for col in ("rigid_body.roll", "rigid_body.yaw", "oscillator.x0", "relay.Float64_continuous_output"):
        assert np.array_equal(r2[col], r[col]), col
    if find_fmusim() is None:
        if os.environ.get("WRIGGLE_ALLOW_NO_FMUSIM") == "1":
            pytest.skip("fmusim is not built")
        pytest.fail("fmusim is not built: run ../shared/tools/fmusim/build.sh (make test does)")
    comparisons = replay_fmusim(s, stop_time=0.2)
    assert len(comparisons) == 4
    for c in comparisons:
        assert c.agrees, (c.engine, c.columns, c.worst, c.refusal)


def test_what_a_model_exchange_component_cannot_do_is_refused_in_one_line(reference, tmp_path):
    from wriggle.orchestrator.crosscheck import CrosscheckError, replay_fmusim
    from wriggle.systems import shipped

    with pytest.raises(CosimError, match="unknown solver 'dopri'; did you mean dopri5"):
        Solver("dopri")
    with pytest.raises(CosimError, match=r"solver euler needs its fixed step"):
        Solver("euler")
    with pytest.raises(CosimError, match="solver rosenbrock adapts its step; give max_step"):
        Solver("rosenbrock", step=1e-3)
    with pytest.raises(CosimError, match="rtol must be a positive number"):
        Solver(rtol=0)
    body = shipped("kinematics").components["rigid_body"].fmu
    s = System(name="x")
    with pytest.raises(CosimError, match=r"RigidBody.fmu is not a Model Exchange FMU \(co-simulation only\)"):
        s.add("b", body, implementation="ModelExchange").check()
    s = System(name="x")
    with pytest.raises(CosimError, match="a solver is a Model Exchange component's, and RigidBody.fmu runs as "
                                         "co-simulation"):
        s.add("b", body, solver=Solver()).check()
    with pytest.raises(CosimError, match="unknown implementation 'Modelexchange'; did you mean ModelExchange"):
        System(name="x").add("b", body, implementation="Modelexchange")
    m = Master(me(reference / "2.0" / "Dahlquist.fmu"), step=0.1, stop_time=1.0)
    m.step_until(0.5)
    with pytest.raises(MasterError, match="m is a Model Exchange component: its solver's state is not part of an FMU "
                                          "state"):
        m.save_state()
    m.close()
    wild = me(reference / "2.0" / "VanDerPol.fmu")
    wild.set("m.mu", 1e300)
    r = run(wild, step=0.01, stop_time=1.0)
    assert not r.completed and re.search(r"m failed at t = 0 s: the step size fell to .* \(dopri5", r.error)
    with pytest.raises(CrosscheckError, match="oscillator is a Model Exchange component: fmusim replays it with its "
                                              "euler solver"):
        s, _ = mixed_system(reference)
        s.components["oscillator"].solver = Solver()
        replay_fmusim(s, stop_time=0.01)
    ssd = tmp_path / "se.ssd"
    ssd.write_text(f'<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
                   f'name="s" version="1.0"><ssd:System name="s"><ssd:Elements><ssd:Component name="c" '
                   f'source="{(reference / "3.0" / "Dahlquist.fmu").as_posix()}" implementation="ScheduledExecution"/>'
                   f'</ssd:Elements></ssd:System></ssd:SystemStructureDescription>')
    from wriggle.orchestrator.ssp import load

    with pytest.raises(CosimError, match="component c asks for implementation='ScheduledExecution'; this engine runs"):
        load(ssd)


THRESHOLD_MD = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Threshold" guid="{5f0c2d1e-threshold}" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="Threshold"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="discrete"><Real/></ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="output" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="w" valueReference="3" causality="output" initial="exact"><Real start="1e-6" nominal="1e-6"/></ScalarVariable>
    <ScalarVariable name="x_step" valueReference="4" causality="parameter" variability="fixed"><Real start="1e9"/></ScalarVariable>
    <ScalarVariable name="x_end" valueReference="5" causality="parameter" variability="fixed"><Real start="1e9"/></ScalarVariable>
    <ScalarVariable name="tau" valueReference="6" causality="parameter" variability="fixed"><Real start="0.5" unit="s"/></ScalarVariable>
    <ScalarVariable name="marks" valueReference="7" causality="output" variability="discrete"><Real/></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="8" causality="local"><Real derivative="3"/></ScalarVariable>
    <ScalarVariable name="der(w)" valueReference="9" causality="local"><Real derivative="4"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2" dependencies="1"/><Unknown index="3"/><Unknown index="4"/><Unknown index="8"/></Outputs>
    <Derivatives><Unknown index="9"/><Unknown index="10"/></Derivatives>
  </ModelStructure>
</fmiModelDescription>
"""


@pytest.fixture(scope="session")
def threshold(tmp_path_factory):
    """tests/data/threshold_me.cpp built into an FMI 2.0 Model Exchange FMU (Threshold.fmu)."""
    import shutil
    import subprocess
    import zipfile

    import fmpy

    compiler = shutil.which("c++") or shutil.which("g++")
    if compiler is None:
        pytest.fail("no C++ compiler on the PATH (c++ or g++)")
    out = tmp_path_factory.mktemp("threshold")
    lib = out / "Threshold.so"
    src = Path(__file__).resolve().parents[1] / "data" / "threshold_me.cpp"
    subprocess.run([compiler, "-shared", "-fPIC", "-O2", "-I", str(Path(fmpy.__file__).parent / "c-code"), str(src),
                    "-o", str(lib)], check=True, capture_output=True)
    fmu = out / "Threshold.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("modelDescription.xml", THRESHOLD_MD)
        z.write(lib, "binaries/linux64/Threshold.so")
    return fmu


def threshold_run(fmu, solver=None, step=0.1, stop=1.0, **values):
    s = me(fmu, solver or Solver())
    for k, v in values.items():
        s.set(f"m.{k}", v)
    m = Master(s, step=step, stop_time=stop, inputs={"m.u": [(k / 10, k / 10) for k in range(11)]})
    try:
        m.step_until(stop)
    except MasterError as exc:
        if "the run has ended" not in str(exc):
            raise
    counts = m.instances["m"].counts
    return m.result(), counts


@pytest.mark.parametrize("name", ["dopri5", "rosenbrock", "euler"])
def test_an_input_that_crosses_an_indicator_is_an_event_at_its_communication_point(threshold, name):
    """u steps from 0 to 1 by 0.1 at each tenth of a second (held between): the first point where
    it exceeds 0.5 (t = 0.6 s) is an input event there, exactly, and x, the integral of the
    indicator's output, grows from that time on."""
    solver = Solver("euler", step=0.01) if name == "euler" else Solver(name)
    r, counts = threshold_run(threshold, solver)
    assert r.completed, r.error
    assert counts["event_times"] == [pytest.approx(0.6, abs=1e-13)], counts["event_times"]
    # (the row of 0.6 s is read before that step, whose start is the event: y's value before it)
    assert np.array_equal(r["m.y"], (r.time > 0.6 + 1e-9).astype(float))
    assert np.allclose(r["m.x"], np.maximum(r.time - 0.6, 0.0), rtol=0, atol=1e-9)


def test_a_step_event_and_an_end_asked_for_by_a_completed_step(threshold):
    """fmi2CompletedIntegratorStep asks for an event once x reaches x_step (handled at the end of
    that integrator step: `marks` counts it once) and ends the simulation once x reaches x_end;
    the run ends there, complete up to that point."""
    r, counts = threshold_run(threshold, Solver("euler", step=0.01), x_step=0.105, x_end=0.295)
    assert r.ended == "m ended the simulation at t = 0.9 s", r.ended
    assert counts["event_times"][0] == pytest.approx(0.6, abs=1e-13)
    assert counts["event_times"][1] == pytest.approx(0.71, abs=1e-9) and len(counts["event_times"]) == 2
    marks = dict(zip(np.round(r.time, 6), r["m.marks"]))
    assert marks[0.6] == 0 and marks[0.8] == 1 and r["m.marks"][-1] == 1


def test_the_error_weights_are_scaled_by_each_states_nominal(threshold):
    """w decays from 1e-6 with a time constant of 10 ms; its nominal is 1e-6. atol = 1e-6 times
    that nominal holds w to 1e-4 of its scale, where an absolute 1e-6 would hold it to nothing."""
    r, _ = threshold_run(threshold, Solver("dopri5", rtol=1e-6, atol=1e-6), step=0.01, stop=0.2, tau=0.01)
    assert r.completed, r.error
    assert np.max(np.abs(r["m.w"] - 1e-6 * np.exp(-r.time / 0.01))) < 1e-4 * 1e-6
    assert r["m.w"][-1] < 1e-14


def test_the_command_line_runs_a_component_as_model_exchange_with_the_solver_named(reference, tmp_path):
    """wriggle run --solver INSTANCE=SOLVER[,SETTING=VALUE...]: BouncingBall through its Model
    Exchange interface bounces where the closed form says (its co-simulation interface, with
    its Euler of 1 ms, does not); a wrong solver, setting or instance is one line naming the
    nearest right one."""
    from helpers import cli, one_line_error
    from wriggle.orchestrator.results import RunResult

    fmu = str(reference / "2.0" / "BouncingBall.fmu")
    out = tmp_path / "ball.csv"
    p = cli("run", fmu, "--solver", "bouncingball=dopri5,rtol=1e-10,atol=1e-12", "--out", str(out))
    assert p.returncode == 0, p.stderr
    r = RunResult.from_csv(out)
    assert np.max(np.abs(r["bouncingball.h"] - ball_height(r.time))) < 1e-7
    p = cli("run", fmu, "--out", str(tmp_path / "cs.csv"))
    assert np.max(np.abs(RunResult.from_csv(tmp_path / "cs.csv")["bouncingball.h"] - ball_height(r.time))) > 1e-3
    one_line_error(cli("run", fmu, "--solver", "bouncingball=dopri"), "unknown solver 'dopri'; did you mean dopri5")
    one_line_error(cli("run", fmu, "--solver", "bouncingball=dopri5,rtl=1e-3"), "unknown solver setting 'rtl'")
    one_line_error(cli("run", fmu, "--solver", "ball=dopri5"), "unknown instance 'ball'", "bouncingball")
    one_line_error(cli("run", fmu, "--solver", "bouncingball"), "expected <instance>=<solver>")
