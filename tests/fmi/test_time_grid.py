"""An FMU's result must not depend on how an importer rounds the step size or the time.

Importers compute communication points and step sizes in floating point: some pass the
nominal h every step, others the difference of two grid points, h_k = (k+1) h - k h, which
differs from h by a few ulp (and on a large share of steps exceeds h by more than 1e-12
relative), others accumulate the time, t += h. Each shipped FMU is driven here for 10 s at
h = 0.1 ms each way, with the same inputs, through its FMI 2.0 binary (fmpy's ctypes functions, nothing of ours in between), and
every Real output must agree to 1e-12 of its range.

Why 1e-12: the two step sizes differ by at most ~1e-20 s (a few ulp of 1e-4), i.e. ~1e-16
relative; a model that takes the same number of internal steps and samples its control law at
the same instants turns that into differences of the order of 1e-16 per step, which over the
1e5 steps of 10 s of these damped, non-chaotic open-loop runs stay far below 1e-12 of a
signal's range. A model that splits some steps in two, or samples its controller at 5e-5 s
instead of 1e-4 s on those steps, differs at 1e-6 or more.

Before the fix (ceil(h / max_step * (1 - 1e-12)) internal steps, the control law once per
internal step, the drive phase at the importer's t) FlightController, RigidBody and
WingAeroQuasiSteady failed this test by orders of magnitude.
"""
import ctypes
import math

import numpy as np
import pytest
from fmpy.fmi2 import fmi2True

import wriggle

H = 1e-4
STEPS = 100_000  # 10 s
EVERY = 10       # outputs compared every 1 ms

# Per FMU: (parameters, inputs as functions of t). Inputs move the way the system moves them.
W = 2 * math.pi * 120.0
CASES = {
    # a wriggling body, about 3 deg of roll and pitch at 10 Hz, 90 deg apart, that turns slowly,
    # without gravity: open loop, the hovering robot is unstable (the drag above the CM tips
    # it over), and an unstable run amplifies any difference, rounding or not
    "RigidBody": ({"g": 0.0}, {
        "torque_x": lambda t: 2e-8 * np.sin(2 * math.pi * 10 * t),
        "torque_y": lambda t: 2e-8 * np.cos(2 * math.pi * 10 * t),
        "torque_z": lambda t: -1e-10 * np.sin(2 * math.pi * 3 * t),
        "force_z": lambda t: 1e-5 * np.sin(W * t),
        "force_x": lambda t: 2e-5 * np.sin(2 * math.pi * 10 * t),
    }),
    "WingAeroQuasiSteady": ({}, {
        **{f"{q}_{s}": f for s in ("left", "right") for q, f in (
            ("phi", lambda t: 0.55 * np.cos(W * t)),
            ("dphi", lambda t: -0.55 * W * np.sin(W * t)),
            ("ddphi", lambda t: -0.55 * W * W * np.cos(W * t)))},
        "Phi": lambda t: 0.55 + 0 * t,
    }),
    "WingAeroStrokeAveraged": ({}, {
        "Phi": lambda t: 0.55 + 0.01 * np.sin(2 * math.pi * 10 * t),
        "Phi_delta": lambda t: 0.05 * np.sin(2 * math.pi * 10 * t),
        "Phi_m": lambda t: 0.05 * np.cos(2 * math.pi * 10 * t),
    }),
    # flight mode with the piezo drive and a wriggle: every filter, integrator and the
    # actuator ODE act; the body's motion is a slow tilted wobble
    "FlightController": ({"mode": 3, "actuator": 2, "wriggle_start_time": 1.0}, {
        "roll": lambda t: 0.1 * np.sin(2 * math.pi * 10 * t),
        "pitch": lambda t: 0.1 * np.cos(2 * math.pi * 10 * t),
        "omega_x": lambda t: 0.2 * math.pi * 10 * np.cos(2 * math.pi * 10 * t),
        "omega_y": lambda t: -0.2 * math.pi * 10 * np.sin(2 * math.pi * 10 * t),
        "yaw": lambda t: 0.3 * t,
        "pos_x": lambda t: 0.002 * np.sin(t),
        "pos_z": lambda t: 0.001 * np.cos(0.5 * t),
        "vel_x": lambda t: 0.002 * np.cos(t),
    }),
}


def drive(name, rounding):
    """Outputs every EVERY steps over STEPS steps of H. rounding: None (t = k h and the same h
    every step), "difference" (t = k h, h_k = (k+1) h - k h: fmusim, the Compliance Checker) or
    "accumulated" (t summed step by step, off by ~1e-13 s after 1e5 steps)."""
    from wriggle.orchestrator.fmu import Fmu

    params, inputs = CASES[name]
    with Fmu(wriggle.fmu_path(name), instance_name=name) as f:
        f.initialize(start_time=0.0, **params)
        s = f.slave
        outs = [v for v in f.md.modelVariables if v.causality == "output" and v.type == "Real"]
        names = list(inputs)
        t_all = np.arange(STEPS + 1) * H  # t_k = k h: the grid every importer means
        u = np.ascontiguousarray(np.column_stack([inputs[n](t_all) for n in names]))
        in_vr = (ctypes.c_uint * len(names))(*[f.vr(n) for n in names])
        out_vr = (ctypes.c_uint * len(outs))(*[v.valueReference for v in outs])
        obuf = (ctypes.c_double * len(outs))()
        dp = ctypes.POINTER(ctypes.c_double)
        base = u.ctypes.data
        rows = []
        t_acc = 0.0
        for k in range(STEPS):
            t, h = k * H, H
            if rounding == "difference":
                h = (k + 1) * H - k * H
            elif rounding == "accumulated":
                t = t_acc
            t_acc += h
            s.fmi2SetReal(s.component, in_vr, len(names), ctypes.cast(base + 8 * k * len(names), dp))
            assert s.fmi2DoStep(s.component, t, h, fmi2True) == 0
            if (k + 1) % EVERY == 0:
                s.fmi2GetReal(s.component, out_vr, len(outs), obuf)
                rows.append(np.frombuffer(obuf, dtype=np.float64).copy())
        return [v.name for v in outs], np.array(rows)


def test_the_rounded_steps_are_what_importers_pass():
    """The premise: (k+1) h - k h is not h on many steps, and often exceeds it by > 1e-12 relative."""
    k = np.arange(STEPS)
    d = ((k + 1) * H - k * H) / H - 1.0
    assert np.count_nonzero(d != 0) > STEPS // 10
    assert np.count_nonzero(d > 1e-12) > 100


@pytest.mark.slow
@pytest.mark.parametrize("rounding", ["difference", "accumulated"])
@pytest.mark.parametrize("name", sorted(CASES))
def test_outputs_do_not_depend_on_how_the_importer_rounds_h_or_t(name, rounding):
    cols, exact = drive(name, None)
    _, rounded = drive(name, rounding)
    span = exact.max(axis=0) - exact.min(axis=0)
    moving = span > 0
    # the comparison means something only where outputs move over the 10 s
    assert np.count_nonzero(moving) >= 3, f"{name}: too few outputs vary: {cols}"
    diff = np.abs(exact - rounded).max(axis=0)
    rel = np.where(moving, diff / np.where(moving, span, 1.0), diff)
    worst = int(np.argmax(rel))
    assert rel[worst] <= 1e-12, f"{name}.{cols[worst]} differs by {rel[worst]:.3e} of its range ({rounding})"


@pytest.mark.slow
@pytest.mark.parametrize("rounding", ["accumulated", "difference"])
def test_in_closed_loop_a_rounded_time_changes_no_output(rounding):
    """The bound above is per FMU in open loop. In the closed-loop `flight-test` (4.5 s, every
    FMU, the wriggle from 1 s), a loop that passes the FMUs an accumulated t, or steps of
    (k + 1) h - k h, gives the same outputs bit for bit as t_0 + k h and h (measured: no output
    differs): the FMUs' own grids absorb the rounding before it can feed back. The outputs
    compared vary over the run."""
    from oracles import run

    from wriggle.systems import shipped

    exact = run(shipped("flight-test"), engine="python", summary=False, progress=None)
    rounded = run(shipped("flight-test"), engine=f"python-{rounding}", summary=False, progress=None)
    assert exact.completed and rounded.completed
    span = exact.data.max(axis=0) - exact.data.min(axis=0)
    assert np.count_nonzero(span > 0) >= 20
    assert np.array_equal(exact.data, rounded.data)
