"""Hover for the open-loop flapping systems (Fig. 7): a start on the wingbeat's own periodic
motion and the thrust command for which the body neither climbs nor sinks, so that the body
stays where it started, as the paper's Fig. 7 body does (its lateral motions "near zero").

The start. From rest, the passive pitch's transient and the body's rocking at the flapping
frequency (whose rate at t = 0 is not zero) kick the body by degrees in the first wingbeats;
without attitude control the kick stays, the tilted lift carries the body sideways, and the
body's slow pendulum-like mode (about 1.4 Hz, growing) takes it up. ``periodic_start`` sets the
wings' initial pitch and pitch rate to those of the settled wingbeat, and the body's initial
attitude, roll and pitch rates and velocity so that its motion over the first wingbeats has
zero mean.

The thrust. Eq. (6) gives the weight as the cycle-mean lift in the body frame, but the wingbeat
rocks the body in pitch (about 0.9 deg at 120 Hz with the quasi-steady wings) in step with the
wings' fore-aft force, and the world-vertical part of that force does not average out: at the
weight's stroke amplitude the body climbs. ``trim`` sets the flapping mode's thrust command
``controller.flapping_thrust`` (a fraction of m g, inverted through eq. (6) for the stroke
amplitude) by a secant iteration on the height at the end of the run.
"""
from __future__ import annotations

import math

import numpy as np

from wriggle.errors import WriggleError

THRUST = "controller.flapping_thrust"
HEIGHT = "rigid_body.pos_z"
WING_START = {"wing_aero.psi0_left": "wing_aero.psi_left", "wing_aero.dpsi0_left": "wing_aero.dpsi_left",
              "wing_aero.psi0_right": "wing_aero.psi_right", "wing_aero.dpsi0_right": "wing_aero.dpsi_right"}
BODY_START = {"rigid_body.roll0": "rigid_body.roll", "rigid_body.pitch0": "rigid_body.pitch",
              "rigid_body.omega0_x": "rigid_body.omega_x", "rigid_body.omega0_y": "rigid_body.omega_y",
              "rigid_body.vel0_x": "rigid_body.vel_x", "rigid_body.vel0_y": "rigid_body.vel_y",
              "rigid_body.vel0_z": "rigid_body.vel_z"}
START_COLUMNS = (*WING_START.values(), *BODY_START.values())
YAW_START, YAW_RATE = "rigid_body.omega0_z", "rigid_body.omega_z"  # the yaw rate the run settles to
SETTLE = 0.1             # s: after the start's wingbeats
SETTLE_WINGBEATS = 12    # the passive pitch settles in about 9
MEAN_WINGBEATS = 3       # the body's means over the first this many (0.025 s at 120 Hz: whole steps of 0.1 ms)
START_STEPS = (1e-4, 1e-4, 1e-2, 1e-2, 1e-4, 1e-4, 1e-4)  # finite differences of BODY_START: rad, rad/s, m/s
NEWTON_ITERATIONS = 2
END = 0.05               # s: the height at the end is its mean over this (six wingbeats at 120 Hz)
TOLERANCE = 2e-4         # m: the height at the end of the run
MAX_RUNS = 8
HEIGHT_PER_THRUST = 10.0 / 9.0  # m per unit of flapping_thrust per s^2 of run, first guess only (b_w = 2e-4 N s/m)


def _whole_steps(system, span):
    n = round(span / system.step)
    if n < 1 or abs(n * system.step - span) > 1e-9 * span:
        raise WriggleError(f"a periodic start needs whole wingbeats in whole steps: {span:g} s is not a whole number "
                           f"of steps of {system.step:g} s")
    return n * system.step


def periodic_start(system, run, flapping_frequency):
    """Sets the wings' and the body's initial state in ``system`` (WING_START, BODY_START) so that
    the run starts on the wingbeat's periodic motion, and returns it ({parameter: value}). The
    wings: their pitch and pitch rate after SETTLE_WINGBEATS whole wingbeats (the phase of
    t = 0), twice. The body: Newton's method on the means of its attitude, rates and velocity
    over the first MEAN_WINGBEATS wingbeats, to zero, the Jacobian by finite differences.
    ``run``: system -> result with the START_COLUMNS. Both spans must be whole numbers of the
    system's steps at the flapping frequency (else WriggleError)."""
    period = 1.0 / flapping_frequency
    settle, span = (_whole_steps(system, n * period) for n in (SETTLE_WINGBEATS, MEAN_WINGBEATS))
    stop = system.stop_time
    start = {k: 0.0 for k in (*WING_START, *BODY_START)}

    def go(t_end, body=None):
        if body is not None:
            start.update(zip(BODY_START, (float(v) for v in body)))
        for k, v in start.items():
            system.set(k, v)
        system.stop_time = system.start_time + t_end
        r = run(system)
        if not r.completed:
            raise WriggleError(f"periodic start of {system.name}: a run of {t_end:g} s failed: {r.error}")
        return r

    def means(body):
        r = go(span, body)
        return np.array([np.mean(r[v][:-1]) for v in BODY_START.values()])

    try:
        for _ in range(2):
            r = go(settle)
            start.update({k: float(r[v][-1]) for k, v in WING_START.items()})
        x = np.zeros(len(BODY_START))
        m = means(x)
        for _ in range(NEWTON_ITERATIONS):
            J = np.empty((len(x), len(x)))
            for j, h in enumerate(START_STEPS):
                e = np.zeros(len(x))
                e[j] = h
                J[:, j] = (means(x + e) - m) / h
            x = x - np.linalg.solve(J, m)
            m = means(x)
    finally:
        system.stop_time = stop
    return dict(start)


def height_at_end(time, z):
    """The height's mean over the run's last END s (the wingbeat's ripple cancels)."""
    time = np.asarray(time, dtype=float)
    return float(np.mean(np.asarray(z)[time >= time[-1] - END]))


def trim(system, run, start=1.0, tolerance=TOLERANCE, progress=None):
    """Sets ``controller.flapping_thrust`` in ``system`` so that the height at the end of the run
    is within ``tolerance`` (m) of the start and returns (thrust, result, history): the thrust,
    the result of the run with it (``run``: system -> result with ``time``, ``completed``,
    ``error`` and HEIGHT) and the (thrust, height) of every run made, from ``start``. Raises WriggleError if a
    run fails or MAX_RUNS runs do not meet the tolerance."""
    history = []
    x = start
    while True:
        system.set(THRUST, x)
        r = run(system)
        if not r.completed:
            raise WriggleError(f"hover trim of {system.name}: the run at {THRUST} = {x:.6g} failed: {r.error}")
        z = height_at_end(r.time, r[HEIGHT])
        history.append((x, z))
        if progress:
            progress(f"  {THRUST} = {x:.6f}: height at the end {z * 1e3:+.3f} mm")
        if abs(z) < tolerance:
            return x, r, history
        if len(history) >= MAX_RUNS:
            raise WriggleError(f"hover trim of {system.name}: no {THRUST} within {tolerance * 1e3:g} mm of hover in "
                               f"{MAX_RUNS} runs (last {x:.6g}: {z * 1e3:+.3g} mm)")
        if len(history) == 1:
            slope = HEIGHT_PER_THRUST * (system.stop_time - system.start_time) ** 2
        else:
            (xa, za), (xb, zb) = history[-2:]
            slope = (zb - za) / (xb - xa) if xb != xa and zb != za else slope
        x = x - z / slope
        if not (math.isfinite(x) and x > 0):
            raise WriggleError(f"hover trim of {system.name}: the secant left the positive thrusts ({x:g})")


def hover(system, run, flapping_frequency, progress=None):
    """The periodic start, then the thrust trim, each with the other's latest setting, twice
    (the start depends a little on the thrust, the climb on the start); after each, the body's
    initial yaw rate is set to the mean it settled to after SETTLE (the oval's couple turns a
    body whose wings feel it steadily). ``run``: (system, columns) -> result, the columns None
    for the trim's runs, which need HEIGHT and YAW_RATE. Returns (settings, result): every
    parameter set ({key: value}) and the final run's result."""
    settings = {THRUST: 1.0}
    system.set(THRUST, 1.0)  # from the weight's thrust and rest, whatever the system carries
    system.set(YAW_START, 0.0)
    for _ in range(2):
        settings.update(periodic_start(system, lambda s: run(s, columns=START_COLUMNS), flapping_frequency))
        settings[THRUST], result, _ = trim(system, lambda s: run(s, columns=None), start=settings[THRUST],
                                           progress=progress)
        # the body starts turning at the rate it settles to (the wings' yaw couple against their damping)
        settled = result.time >= SETTLE
        settings[YAW_START] = float(np.mean(result[YAW_RATE][settled]))
        system.set(YAW_START, settings[YAW_START])
    return settings, result


def of_shipped(name, progress=None):
    """(settings, result): the hover of a shipped flapping-mode system at its own settings, found
    from rest (hover sets every start and the thrust it trims anew)."""
    from .analysis import run as run_system
    from .systems import shipped

    system = shipped(name)
    def run(s, columns=None):
        if columns is None:
            return run_system(s, progress=False, summary=False, variables=[HEIGHT, YAW_RATE])
        return run_system(s, progress=False, summary=False, variables=list(columns))

    return hover(system, run, float(system.value("controller.flapping_frequency")), progress=progress)


def write_carried(name, progress=None):
    """Trims a system that carries its hover (its catalogue entry's carries_hover) and writes
    the hover into the parameter set file the entry names; returns the file's path."""
    from wriggle.orchestrator.ssp import write_parameter_set

    from . import catalogue

    carried = catalogue.entry(name).carries_hover
    if not carried:
        raise WriggleError(f"the system {name} carries no hover (its catalogue entry has no carries_hover)")
    settings, _ = of_shipped(name, progress=progress)
    return write_parameter_set(catalogue.path(carried["parameters"]), settings, f"{name}-hover",
                               f"the {name} system's hover at its own settings (wriggle.hover.hover: the wings' "
                               f"pitch and the body's start on the periodic wingbeat, the thrust for which the body "
                               f"neither climbs nor sinks), written by python -m wriggle.hover {name}")


if __name__ == "__main__":
    import sys

    print(f"wrote {write_carried(sys.argv[1] if len(sys.argv) > 1 else 'stroke-frequency', progress=print)}")
