"""An in-process loop over the three-component system (controller, wing_aero, rigid_body),
through the same C++ classes as the FMUs (wriggle._models) or through the FMUs themselves.
It is the fast path for studies and tests that need no FMI (about 6 us per step with
stroke-averaged wings, against 36 us through fmpy); the FMI master over SSP systems is
wriggle.orchestrator, with the same Gauss-Seidel semantics:

    at each communication point t:
      1. wing_aero inputs  <- controller outputs(t)   (kinematics; wing_aero has feedthrough)
      2. rigid_body inputs <- wing_aero outputs(t)    (forces and torques)
         controller inputs <- rigid_body outputs(t)   (attitude, rates, position, velocity)
      3. every component steps [t, t + h]

Connections are by name; value references are resolved once, values move as arrays.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .orchestrator.system import BODY_STATE, KINEMATICS, LOADS

# (from instance, to instance, variable names (same on both sides))
CONNECTIONS = (
    ("controller", "wing_aero", KINEMATICS),
    ("wing_aero", "rigid_body", LOADS),
    ("rigid_body", "controller", BODY_STATE),
)
STEP_ORDER = ("controller", "wing_aero", "rigid_body")
MODEL_OF = {"controller": "FlightController", "rigid_body": "RigidBody"}
# Parameters two components must agree on (the wing roots sit at the body's r_w).
BINDINGS = ((("wing_aero", "root_z"), ("rigid_body", "r_w_z")),)


class _ModelComponent:
    """A wriggle._models class behind the component interface."""

    def __init__(self, model_name):
        from . import _models

        self.cls = getattr(_models, model_name)
        self.m = self.cls()
        self.names = {v["name"]: v for v in self.cls.variables()}

    def vrs(self, names):
        return np.array([self.cls.vr(n) for n in names], dtype=np.uint32)

    def set_parameters(self, values):
        for k, v in values.items():
            self.m.set(k, v)

    def initialize(self, t0):
        self.m.initialize(t0)

    def get(self, vrs):
        return self.m.get_real(vrs)

    def reader(self, name):
        """A function returning the variable's current value as float (any type)."""
        if self.names[name]["type"] == "Real":
            vr = self.vrs([name])
            return lambda: self.m.get_real(vr)[0]
        return lambda: float(self.m.get(name))

    def set(self, vrs, values):
        self.m.set_real(vrs, values)

    def step(self, t, h):
        self.m.do_step(t, h)

    def close(self):
        pass


class _FmuComponent:
    """A shipped FMU through fmpy, behind the same interface."""

    def __init__(self, model_name, instance_name):
        from . import fmu_path
        from .fmi import Fmu

        self.f = Fmu(fmu_path(model_name), instance_name=instance_name)
        self.names = {n: v for n, v in self.f.variables.items()}

    def vrs(self, names):
        return [self.f.vr(n) for n in names]

    def set_parameters(self, values):
        self.f.set(**values)

    def initialize(self, t0):
        self.f.initialize(start_time=t0)

    def get(self, vrs):
        return np.array(self.f.slave.getReal(vrs))

    def reader(self, name):
        var = self.names[name]
        vr = [var.valueReference]
        if var.type == "Real":
            return lambda: self.f.slave.getReal(vr)[0]
        if var.type == "Boolean":
            return lambda: float(self.f.slave.getBoolean(vr)[0])
        return lambda: float(self.f.slave.getInteger(vr)[0])

    def set(self, vrs, values):
        self.f.slave.setReal(vrs, list(values))

    def step(self, t, h):
        self.f.slave.doStep(t, h)

    def close(self):
        self.f.close()


@dataclass
class Result:
    time: np.ndarray
    columns: list
    data: np.ndarray = field(repr=False)

    def __getitem__(self, name):
        return self.data[:, self.columns.index(name)]


def run(parameters=None, aero="WingAeroStrokeAveraged", stop_time=1.0, step=1e-4, record=None,
        record_every=1, engine="model", start_time=0.0):
    """Runs the controller / wing_aero / rigid_body system. parameters: {"instance.name": value};
    record: ["instance.variable", ...] (default: the body state). Returns a Result whose columns
    are the recorded names, sampled every ``record_every`` steps from t = start_time."""
    models = dict(MODEL_OF, wing_aero=aero)
    make = (lambda inst: _ModelComponent(models[inst])) if engine == "model" else \
        (lambda inst: _FmuComponent(models[inst], inst))
    comps = {inst: make(inst) for inst in STEP_ORDER}
    try:
        params = {inst: {} for inst in comps}
        for key, value in (parameters or {}).items():
            inst, _, name = key.partition(".")
            if inst not in comps or name not in comps[inst].names:
                raise KeyError(f"unknown parameter {key!r}")
            params[inst][name] = value
        for (a, an), (b, bn) in BINDINGS:  # a bound pair follows whichever side the user set
            if an not in comps[a].names or bn not in comps[b].names:
                continue
            if an in params[a] and bn not in params[b]:
                params[b][bn] = params[a][an]
            elif bn in params[b]:
                params[a].setdefault(an, params[b][bn])
        for inst, c in comps.items():
            c.set_parameters(params[inst])
            c.initialize(start_time)
        links = [(comps[a], comps[a].vrs(names), comps[b], comps[b].vrs(names)) for a, b, names in CONNECTIONS]
        record = list(record or [f"rigid_body.{n}" for n in BODY_STATE])
        rec = []
        for key in record:
            inst, _, name = key.partition(".")
            if inst not in comps or name not in comps[inst].names:
                raise KeyError(f"unknown variable {key!r}")
            rec.append(comps[inst].reader(name))
        n = int(round((stop_time - start_time) / step))
        rows = n // record_every + 1
        out = np.empty((rows, len(record)))
        time = np.empty(rows)
        t = start_time
        for i in range(n + 1):
            for src, svr, dst, dvr in links:  # in dependency order: feedthrough first
                dst.set(dvr, src.get(svr))
            if i % record_every == 0:
                k = i // record_every
                time[k] = t
                for j, read in enumerate(rec):
                    out[k, j] = read()
            if i == n:
                break
            for inst in STEP_ORDER:
                comps[inst].step(t, step)
            t = start_time + (i + 1) * step
        return Result(time, record, out)
    finally:
        for c in comps.values():
            c.close()


def mean_rate(time, angle, t0, t1):
    """Least-squares slope of an angle over [t0, t1] (rad/s)."""
    k = (time >= t0) & (time <= t1)
    return float(np.polyfit(time[k], angle[k], 1)[0])


def amplitude(time, x, F, t0, t1):
    """Amplitude of the frequency-F component of x over [t0, t1] (whole cycles advised)."""
    k = (time >= t0) & (time <= t1)
    return float(2.0 * abs(np.mean(x[k] * np.exp(-2j * math.pi * F * time[k]))))
