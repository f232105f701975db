"""A system's linear model about an operating point, found by simulation through the master,
and the frequency response of a linear model or of a running system.

linearize() perturbs each state (through the parameter that sets its initial value) and each
input (an unconnected input, held), one at a time, both ways, and runs the system for a short
interval each time: the central differences of the states at its end give the discrete map
[x; u] -> x over the interval, whose matrix logarithm over the interval gives the continuous
A and B; the differences of the outputs at the first point give C and D. Every FMU stays a
black box; only the states it is told of are states of the model (an FMU's hidden states
stay at their operating values). sine_response() measures a running system's complex gain
at one frequency from recorded signals, over whole periods."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import CosimError
from .units import variable_unit


@dataclass
class LinearModel:
    """dx/dt = A dx + B du, dy = C dx + D du about (x0, u0, y0), names in order; SI units, the
    variables' own. ``interval``: the simulated time each perturbation ran (s). ``xdot0``: the
    states' rate of change at the operating point itself over that interval (zero at an
    equilibrium), and ``dx`` the states' perturbations (None where not measured). B is the
    plant's after each input's ``dead_time``: the model is dx/dt = A dx + B du(t - dead_time)."""
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: list
    inputs: list
    outputs: list
    x0: np.ndarray
    u0: np.ndarray
    y0: np.ndarray
    interval: float = 0.0
    units: dict = field(default_factory=dict)
    xdot0: np.ndarray = None
    dx: np.ndarray = None
    dead_time: np.ndarray = None  # s per input: how long after it is set it first moves a state

    def at_rest(self):
        """Whether the operating point is an equilibrium to the resolution of the differences:
        over the interval no state moved by more than its perturbation (None: not measured)."""
        if self.xdot0 is None or self.dx is None:
            return None
        return bool(np.all(np.abs(self.xdot0) * self.interval <= self.dx))

    def fastest_moving(self):
        """(state, its rate of change at the operating point, the rate relative to its
        perturbation per interval): the state that moves the most, relative to its perturbation."""
        moved = np.abs(self.xdot0) * self.interval / self.dx
        j = int(np.argmax(moved))
        return self.states[j], float(self.xdot0[j]), float(moved[j])

    def modes(self):
        """[(eigenvalue, natural frequency Hz, damping ratio)] of A, the least stable first
        (damping -1 .. 1; an eigenvalue at 0 has frequency 0 and damping 1 by convention)."""
        out = []
        for lam in sorted(np.linalg.eigvals(self.A), key=lambda z: (-z.real, abs(z.imag))):
            wn = abs(lam)
            out.append((complex(lam), wn / (2 * math.pi), -lam.real / wn if wn > 0 else 1.0))
        return out

    def unstable(self, tolerance=1e-9):
        """The modes with a positive real part (beyond ``tolerance`` times the largest |eigenvalue|)."""
        modes = self.modes()
        scale = max((abs(m[0]) for m in modes), default=0.0)
        return [m for m in modes if m[0].real > tolerance * scale]

    def without_idle_inputs(self):
        """(the model without the inputs that move no state and no output, their names)."""
        keep = [j for j in range(len(self.inputs)) if np.any(self.B[:, j]) or np.any(self.D[:, j])]
        idle = [k for j, k in enumerate(self.inputs) if j not in keep]
        return LinearModel(self.A, self.B[:, keep], self.C, self.D[:, keep], self.states,
                           [self.inputs[j] for j in keep], self.outputs, self.x0, self.u0[keep], self.y0,
                           self.interval, self.units, self.xdot0, self.dx,
                           None if self.dead_time is None else self.dead_time[keep]), idle

    def response(self, frequencies, input, output):
        """The complex gain from ``input`` to ``output`` at the frequencies (Hz)."""
        j, i = self._index(self.inputs, input, "input"), self._index(self.outputs, output, "output")
        n = len(self.states)
        out = []
        for f in np.atleast_1d(frequencies):
            s = 2j * math.pi * float(f)
            x = np.linalg.solve(s * np.eye(n) - self.A, self.B[:, j]) if n else np.zeros(0)
            out.append(complex(self.C[i] @ x + self.D[i, j]))
        return np.array(out)

    @staticmethod
    def _index(names, name, what):
        if name not in names:
            from .errors import alternatives

            raise CosimError(f"the linear model has no {what} {name!r}; {alternatives(name, names, what + 's')}")
        return names.index(name)

    def save(self, path):
        """A .npz that numpy loads (np.load): A, B, C, D, x0, u0, y0, the names and their units;
        scipy.signal.StateSpace(A, B, C, D) or control.ss(A, B, C, D) take the matrices."""
        from .files import written_beside

        with written_beside(path) as tmp, open(tmp, "xb") as f:
            self._savez(f)
        return path

    def _savez(self, f):
        np.savez(f, A=self.A, B=self.B, C=self.C, D=self.D, x0=self.x0, u0=self.u0, y0=self.y0,
                 states=np.array(self.states, dtype=str), inputs=np.array(self.inputs, dtype=str),
                 outputs=np.array(self.outputs, dtype=str), interval=self.interval,
                 state_units=np.array([self.units.get(k, "") for k in self.states], dtype=str),
                 input_units=np.array([self.units.get(k, "") for k in self.inputs], dtype=str),
                 output_units=np.array([self.units.get(k, "") for k in self.outputs], dtype=str),
                 **({} if self.xdot0 is None else {"xdot0": self.xdot0, "dx": self.dx}),
                 **({} if self.dead_time is None else {"dead_time": self.dead_time}))

    @classmethod
    def load(cls, path):
        z = np.load(path)
        names = {k: [str(x) for x in z[k]] for k in ("states", "inputs", "outputs")}
        units = {}
        for k in ("state", "input", "output"):
            units.update(zip(names[k + "s"], (str(x) for x in z[k + "_units"])))
        return cls(z["A"], z["B"], z["C"], z["D"], names["states"], names["inputs"], names["outputs"], z["x0"],
                   z["u0"], z["y0"], float(z["interval"]), {k: v for k, v in units.items() if v},
                   z["xdot0"] if "xdot0" in z else None, z["dx"] if "dx" in z else None,
                   z["dead_time"] if "dead_time" in z else None)


def _log_near_identity(M):
    """The matrix logarithm of M near the identity, by its series (it converges while the
    distance is below 1; the caller keeps it below 0.5)."""
    X = M - np.eye(len(M))
    out, term = np.zeros_like(X), np.eye(len(M))
    for k in range(1, 200):
        term = term @ X
        add = term / k * (1 if k % 2 else -1)
        out += add
        if np.max(np.abs(add)) <= 1e-17 * max(1.0, np.max(np.abs(out))):
            break
    return out


def linearize(system, states, inputs, outputs=None, interval=None, perturbation=1e-6, scales=None, master=None):
    """The LinearModel of ``system`` about its configuration (its parameter values are the
    operating point).

    states: {"<instance>.<output>": "<instance>.<parameter>"}: each state as an output and the
    parameter that sets its initial value; inputs: {"<instance>.<input>": operating value},
    unconnected inputs, held; outputs: keys (default: the states' outputs). interval: the
    simulated time of each perturbed run (default 10 steps); perturbation: each variable's
    step, relative to max(1, |value|) or to ``scales`` {key: scale}. master: a callable
    (system, inputs, stop_time, variables) -> RunResult (default: the master's run)."""
    from .master import run
    from .reuse import Kept

    outputs = list(outputs) if outputs is not None else list(states)
    if not states:
        raise CosimError("linearization: no states named; name each as its output and the parameter of its initial "
                         "value")
    for key in outputs:
        inst, _, var = key.partition(".")
        system.component(inst).variable(var)
    step = system.step
    interval = 10 * step if interval is None else float(interval)
    k = interval / step
    if not (math.isfinite(k) and k >= 1 and abs(k - round(k)) < 1e-9 * k):
        raise CosimError(f"linearization interval {interval:g} s: a whole number of steps of {step:g} s, at least one")
    scales = dict(scales or {})
    for key in inputs:
        inst, _, var = key.partition(".")
        v = system.component(inst).variable(var)
        if v.causality != "input" or any(c.dst == inst and c.dst_var == var for c in system.connections):
            raise CosimError(f"linearization input {key}: an unconnected input, not a {v.causality}"
                             + (" that is connected" if v.causality == "input" else ""))
    x0 = np.array([float(system.value(p)) for p in states.values()])
    u0 = np.array([float(v) for v in inputs.values()])
    keys = list(dict.fromkeys([*states, *outputs]))
    t0 = system.start_time
    if master is None:
        def master(s, signals, stop, variables):
            return run(s, inputs=signals, stop_time=stop, variables=variables, progress=False)

    def once(params, held):
        s = system.variant()
        for p, value in params.items():
            s.set(p, value)
        r = master(s, {key: [(t0, value)] for key, value in held.items()}, t0 + interval, keys)
        if not r.completed:
            raise CosimError(f"linearization: a perturbed run failed: {r.error}")
        first = np.array([r[key][0] for key in outputs])
        last = np.array([r[key][-1] for key in states])
        return first, last, np.array([r[key] for key in states])

    operating = dict(zip(inputs, u0))
    columns = []
    dx = np.array([perturbation * scales.get(key, max(1.0, abs(x0[j]))) for j, key in enumerate(states)])
    with Kept() as kept, kept.active():  # (the FMUs set up once for every perturbed run)
        y0, x_end, _ = once({}, operating)
        for j, (key, param) in enumerate(states.items()):
            d = dx[j]
            _check_room(system, param, x0[j], d)
            plus, minus = once({param: x0[j] + d}, operating), once({param: x0[j] - d}, operating)
            columns.append(((plus[0] - minus[0]) / (2 * d), (plus[1] - minus[1]) / (2 * d)))
        dead = []
        for j, key in enumerate(inputs):
            d = perturbation * scales.get(key, max(1.0, abs(u0[j])))
            plus = once({}, {**operating, key: u0[j] + d})
            minus = once({}, {**operating, key: u0[j] - d})
            columns.append(((plus[0] - minus[0]) / (2 * d), (plus[1] - minus[1]) / (2 * d)))
            dead.append(_dead_time(plus[2], minus[2], step))
    n, m = len(states), len(inputs)
    first = np.array([c[0] for c in columns]).T.reshape(len(outputs), n + m)
    last = np.array([c[1] for c in columns]).T.reshape(n, n + m)  # (reshape: also for no states or inputs)
    M = np.eye(n + m)
    M[:n] = last
    distance = np.max(np.abs(np.linalg.eigvals(M - np.eye(n + m)))) if n + m else 0.0
    if distance >= 0.5:
        raise CosimError(f"linearization interval {interval:g} s is too long for the system's fastest dynamics "
                         f"(the state moves by {distance:.2g} of a perturbation in it); choose a shorter one")
    L = _log_near_identity(M) / interval
    A = L[:n, :n]
    # B from the map's input columns, each input acting after its dead time (the points at which
    # the states had not yet moved): the columns are W(interval - dead) B, W(s) = int_0^s e^(A r) dr
    B = np.column_stack([np.linalg.solve(_integral_of_exp(A, interval - d), last[:, n + j]) if d < interval
                         else np.zeros(n) for j, d in enumerate(dead)]) if n and m else L[:n, n:]
    units = {}
    for key in [*states, *inputs, *outputs]:
        inst, _, var = key.partition(".")
        units[key] = variable_unit(system.component(inst).variable(var))
    return LinearModel(A, B, first[:, :n], first[:, n:], list(states), list(inputs), outputs, x0, u0,
                       y0, interval, {k: u for k, u in units.items() if u}, (x_end - x0) / interval, dx,
                       np.array(dead))


def _integral_of_exp(A, s):
    """int_0^s e^(A r) dr by its series (A s is small: the caller's interval keeps it below 0.5)."""
    term = np.eye(len(A)) * s
    W = term.copy()
    for k in range(2, 200):
        term = term @ A * (s / k)
        W += term
        if np.max(np.abs(term)) <= 1e-17 * max(1.0, np.max(np.abs(W))):
            break
    return W


def _dead_time(plus, minus, step):
    """The dead time of an input (s): how long the states of its two perturbed runs stay the
    same bits (a drive that samples its command one period later, say); inf for an input that
    moves no state within the interval (one the models do not read, or a longer dead time: its
    B column is zero)."""
    moved = np.nonzero(np.any(plus[:, 1:] != minus[:, 1:], axis=0))[0]
    return float(moved[0] * step) if len(moved) else math.inf


def _check_room(system, param, x, d):
    """The perturbed runs set ``param`` to x - d and x + d: both must lie in its declared range."""
    from .values import declared_range

    inst, _, var = param.partition(".")
    v = system.component(inst).variable(var)
    lo, hi = declared_range(v)
    if not lo <= x - d <= x + d <= hi:
        unit = variable_unit(v)
        raise CosimError(f"linearization: {param} = {x:.6g} {unit} is perturbed by +-{d:.3g} {unit}, which leaves "
                         f"its range [{lo:g}, {hi:g}] {unit}; linearize about a point at least {d:.3g} {unit} "
                         f"inside it")


def sine_response(time, u, y, frequency, periods):
    """The complex gain y/u at ``frequency`` (Hz) from signals sampled at ``time``, over the
    last ``periods`` periods: each signal's phasor at that frequency by a least-squares fit of
    a sine, a cosine, a constant and a slope (so an offset or a slow drift leaks nothing);
    CosimError if the record is shorter or the input does not move at that frequency."""
    time, u, y = (np.asarray(a, dtype=float) for a in (time, u, y))
    T = periods / float(frequency)
    end = time[-1]
    sel = time >= end - T - 1e-12
    if time[0] > end - T + 1e-9 or sel.sum() < 8 * periods:
        raise CosimError(f"sine response at {frequency:g} Hz: the record of {end - time[0]:g} s at "
                         f"{time[1] - time[0]:g} s holds fewer than {periods} periods of 8 samples each")
    t = time[sel]
    w = 2 * math.pi * float(frequency)
    basis = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t), (t - t.mean()) / T])
    (cu, su, *_), (cy, sy, *_) = np.linalg.lstsq(basis, np.column_stack([u[sel], y[sel]]), rcond=None)[0][:2].T
    pu, py = complex(cu, -su), complex(cy, -sy)
    if abs(pu) <= 1e-9 * (np.max(np.abs(u[sel])) + 1e-300):
        raise CosimError(f"sine response at {frequency:g} Hz: the input does not move at that frequency")
    return py / pu
