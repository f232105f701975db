"""A running system's frequency response by sine dwell: at each frequency a sine is added to one
unconnected input (a setpoint, a command, a disturbance: whatever a loop of one's own leaves
open), held at its value between the communication points, and the complex gain to each
recorded output is fitted over whole periods once the response has settled (linear.py's
sine_response). Any system, any FMUs; nothing is known of what they model."""
from __future__ import annotations

import math

import numpy as np

from .errors import CosimError
from .linear import sine_response

SETTLE_PERIODS = 5   # the response is read after at least this many periods ...
SETTLE_TIME = 0.5    # s ... and at least this long after the sine starts
PERIODS = 5          # periods the gain is fitted over
NO_RESPONSE = 1e-12  # |gain| below this, relative to the output's scale per unit input: no response


def excitable(system, key):
    """The input a sine may be added to: an unconnected input of one of the system's
    components; CosimError naming what it is otherwise."""
    inst, _, var = key.partition(".")
    v = system.component(inst).variable(var)
    if v.causality != "input":
        raise CosimError(f"response input {key}: a {v.causality}, not an input; the sine is added to an unconnected "
                         f"input (a setpoint, a command or a disturbance)")
    src = next((c for c in system.connections if c.dst == inst and c.dst_var == var), None)
    if src is not None:
        raise CosimError(f"response input {key} is connected (from {src.src}.{src.src_var}): add the sine to an "
                         f"unconnected input, or measure from {src.src}.{src.src_var}'s own inputs")
    if v.type not in ("Real", "Float64", "Float32"):
        raise CosimError(f"response input {key}: a {v.type} input; a sine needs a Real one")
    return float(system.value(key))


def response(system, key, outputs, frequencies, amplitude, start=None, progress=None):
    """[(frequency Hz, {output: complex gain, or 0j where the output does not respond})]: the
    sine ``amplitude`` sin(2 pi f (t - start)) added to input ``key``'s value from ``start``
    (default: the system's start time), each output read over PERIODS periods after at least
    SETTLE_PERIODS periods and SETTLE_TIME."""
    from .master import run
    from .reuse import Kept

    u0 = excitable(system, key)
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
            r = run(system, inputs={key: list(zip(t.tolist(), u.tolist()))}, stop_time=t[-1], variables=list(outputs),
                    progress=False)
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
