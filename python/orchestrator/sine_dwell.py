"""A running system's frequency response by sine dwell: at each frequency a sine is added to one
input, held at its value between the communication points, and the complex gain to each
recorded output is fitted over whole periods once the response has settled (linear.py's
sine_response). The input may be unconnected (a setpoint, a command or a disturbance that the
system leaves open: the sine is added to its value), connected (a command between two
components: the sine is added to what its connection brings, the loop broken for the
measurement's signal only) or a tunable Real parameter (set at every step). Any system, any FMUs; nothing is known of what they model.

At a connected input u fed by an output c, the response to c is -L / (1 + L) for the loop gain
L seen when the loop is broken there (c = -L (c + sine)); ``loop_gain`` turns one into the
other."""
from __future__ import annotations

import math

import numpy as np

from .errors import CosimError
from .linear import sine_response

SETTLE_PERIODS = 5   # the response is read after at least this many periods ...
SETTLE_TIME = 0.5    # s ... and at least this long after the sine starts
PERIODS = 5          # periods the gain is fitted over
NO_RESPONSE = 1e-12  # |gain| below this, relative to the output's scale per unit input: no response


def source_of(system, key):
    """'<instance>.<output>' whose connection feeds input ``key``, or None if it is unconnected."""
    inst, _, var = key.partition(".")
    src = next((c for c in system.connections if c.dst == inst and c.dst_var == var), None)
    return None if src is None else f"{src.src}.{src.src_var}"


def excitable(system, key):
    """The value a sine is added to at input ``key``: its own (an unconnected input's or a
    tunable parameter's) or 0.0 (a connected input's: the sine is added to what the connection
    brings); CosimError naming what it is otherwise."""
    inst, _, var = key.partition(".")
    v = system.component(inst).variable(var)
    if v.causality == "parameter" and v.variability == "tunable" and v.type in ("Real", "Float64", "Float32"):
        return float(system.value(key))
    if v.causality != "input":
        raise CosimError(f"response input {key}: a{'n' if v.variability[0] in 'aeiou' else ''} {v.variability} "
                         f"{v.causality}, not an input; the sine is added to an input (a setpoint, a command or a "
                         f"disturbance) or a tunable Real parameter")
    if v.type not in ("Real", "Float64", "Float32"):
        raise CosimError(f"response input {key}: a {v.type} input; a sine needs a Real one")
    if source_of(system, key) is not None:
        if v.type == "Float32":
            raise CosimError(f"response input {key}: a connected Float32 input; a sine is added to a Float64 one")
        return 0.0
    return float(system.value(key))


def loop_gain(g):
    """The loop gain L at a broken connection from the response g = -L / (1 + L) of its source
    to the sine added there (inf where g = -1)."""
    return -g / (1.0 + g) if g != -1 else complex(math.inf)


def crossover(points):
    """(frequency Hz, phase margin deg) where |L| crosses 1 first, interpolated linearly in log
    frequency and log |L| between measured points [(f, L)]; None if it does not cross."""
    for (fa, la), (fb, lb) in zip(points, points[1:]):
        a, b = abs(la), abs(lb)
        if a > 0 and b > 0 and (a - 1.0) * (b - 1.0) <= 0 and a != b:
            w = math.log(a) / (math.log(a) - math.log(b))
            f = math.exp(math.log(fa) + w * (math.log(fb) - math.log(fa)))
            pa, pb = np.angle(la), np.angle(la) + np.angle(lb / la)  # (unwrapped between the two)
            phase = math.degrees(pa + w * (pb - pa))
            return f, (phase % 360.0) - 180.0  # 180 deg + the phase of L, wrapped into (-360, 0]
    return None


def _set_at_each_step(system, key, t, u, outputs):
    """A run with the tunable parameter ``key`` set to u[i] at each point t[i] (held over the
    step from it, as a played input is), the outputs recorded."""
    from .errors import MasterError
    from .master import Master

    m = Master(system, stop_time=t[-1], variables=list(outputs))
    try:
        m.start(keep=True, progress=False)
        try:
            for i in range(len(t) - 1):
                m.set(key, float(u[i]))
                m.step_until(t[i + 1])
        except MasterError:
            pass  # (the result says where and why the run stopped)
        return m.result()
    finally:
        m.close()


def response(system, key, outputs, frequencies, amplitude, start=None, progress=None):
    """[(frequency Hz, {output: complex gain, or 0j where the output does not respond})]: the
    sine ``amplitude`` sin(2 pi f (t - start)) added to input ``key`` (to its value, or to what its
    connection brings: ``excitable``) from ``start``
    (default: the system's start time), each output read over PERIODS periods after at least
    SETTLE_PERIODS periods and SETTLE_TIME."""
    from .master import run
    from .reuse import Kept

    u0 = excitable(system, key)
    connected = source_of(system, key) is not None
    tunable = system.component(key.partition(".")[0]).variable(key.partition(".")[2]).causality == "parameter"
    amplitude = float(amplitude)
    if not (math.isfinite(amplitude) and amplitude != 0):
        raise CosimError(f"response amplitude {amplitude!r}: a finite, non-zero value in {key}'s unit")
    for out in outputs:
        inst, _, var = out.partition(".")
        system.component(inst).variable(var)
    h = system.step
    start = system.start_time if start is None else float(start)
    rows = []
    with Kept() as kept, kept.active():  # (the FMUs set up once for every frequency)
        for f in frequencies:
            f = float(f)
            if not (math.isfinite(f) and f > 0 and f * h < 0.05):
                raise CosimError(f"response frequency {f:g} Hz: positive and below {0.05 / h:g} Hz (20 steps a period "
                                 f"at the system's step)")
            n = round((start - system.start_time + max(SETTLE_PERIODS / f, SETTLE_TIME) + PERIODS / f) / h)
            t = system.start_time + np.arange(n + 1) * h
            u = u0 + np.where(t >= start - 1e-12, amplitude * np.sin(2 * math.pi * f * (t - start)), 0.0)
            if tunable:
                r = _set_at_each_step(system, key, t, u, outputs)
            else:
                signal = {"added": {key: (t[0], u)}} if connected else {"inputs": {key: list(zip(t.tolist(), u.tolist()))}}
                r = run(system, stop_time=t[-1], variables=list(outputs), progress=False, **signal)
            if not r.completed:
                raise CosimError(f"response at {f:g} Hz: the run stopped: {r.error}")
            gains = {}
            for out in outputs:
                y = np.asarray(r[out], dtype=float)
                g = sine_response(r.time, u[:len(r.time)], y, f, PERIODS)
                scale = max(np.max(np.abs(y)), 1e-300) / abs(amplitude)
                gains[out] = g if abs(g) > NO_RESPONSE * scale else 0j
            rows.append((f, gains))
            if progress:
                progress(f, gains)
    return rows
