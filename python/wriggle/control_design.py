"""The robot's linear model about hover and its closed loop's frequency response: what a control
designer asks first (Simulink's linmod, Drake's Linearize, a Bode plot).

plant_at_hover() cuts the controller out of a flight system: the plant (wings and body, and a
drive where the system has one) with the inputs the controller fed, held at the values the
controller gives at the start (hover: the weight's thrust, no torque). linearize() gives its
LinearModel with the body's twelve states (orchestrator.linear: perturbed runs through the
master). The stroke-averaged wings are time-invariant; the quasi-steady wings flap at 120 Hz,
so hover is no equilibrium of theirs and they are refused.

response() measures the closed loop's gain from attitude setpoint to attitude by sine dwell:
the controller's own wriggle generator is the sine (wriggle_frequency at each frequency, the
roll and pitch amplitudes the excitation), started after the system's hover, its response read
over whole periods once the loop has settled. The input of a pair is the commanded wriggle
(wriggle:roll, wriggle:pitch: what the paper commands, 10 deg, and the whole loop answers, the
position loop included) or any recorded variable (controller.roll_setpoint: the attitude loop
alone, its setpoint holding the position loop's part too)."""
from __future__ import annotations

import math

import numpy as np

from wriggle.errors import WriggleError
from wriggle.orchestrator.export import without
from wriggle.orchestrator.linear import linearize as _linearize, sine_response
from wriggle.orchestrator.master import Master, run
from wriggle.orchestrator.reuse import Kept

# the body's states: each output and the parameter that sets its initial value
BODY_STATES = {f"rigid_body.{x}": f"rigid_body.{p}" for x, p in (
    ("roll", "roll0"), ("pitch", "pitch0"), ("yaw", "yaw0"), ("omega_x", "omega0_x"), ("omega_y", "omega0_y"),
    ("omega_z", "omega0_z"), ("pos_x", "pos0_x"), ("pos_y", "pos0_y"), ("pos_z", "pos0_z"), ("vel_x", "vel0_x"),
    ("vel_y", "vel0_y"), ("vel_z", "vel0_z"))}
# the closed loop's pairs: the commanded wriggle (the setpoint oscillation the user sets, not a
# recorded variable: wriggle:roll, wriggle:pitch) and the body's angle; the attitude loop's own
# pairs are its setpoints (position loop and wriggle) and the angles
COMMANDED_PAIRS = {"wriggle:roll": "rigid_body.roll", "wriggle:pitch": "rigid_body.pitch"}
ATTITUDE_PAIRS = {"controller.roll_setpoint": "rigid_body.roll", "controller.pitch_setpoint": "rigid_body.pitch"}
COMMANDED = ("wriggle:roll", "wriggle:pitch")
SETTLE_S = 0.5          # s of wriggle before the response is read, at least (estimate: the loops settle within it)
SETTLE_PERIODS = 5
MEASURE_PERIODS = 5


def plant_at_hover(system):
    """(the system without its controller, {input the controller fed: its value at the start})."""
    for name in ("controller", "rigid_body"):
        if name not in system.components:
            raise WriggleError(f"{system.name}: linearize needs a controller and a rigid_body (a flight system); it "
                               f"has {', '.join(system.components)}")
    wings = system.components.get("wing_aero")
    if wings is not None and wings.md.modelName != "WingAeroStrokeAveraged":
        raise WriggleError(f"{system.name}: its wings are {wings.md.modelName}, which flap at the stroke frequency, so "
                           f"hover is no equilibrium of theirs; linearize takes the stroke-averaged wings "
                           f"(--swap wing_aero=WingAeroStrokeAveraged)")
    fed = [k for k in system.connections if k.src == "controller"]
    m = Master(system, stop_time=system.start_time + system.step)
    try:
        m.initialize()
        inputs = {f"{k.dst}.{k.dst_var}": float(m.get(f"controller.{k.src_var}")) for k in fed}
    finally:
        m.close()
    return without(system, ["controller"]), inputs


def linearize(system, outputs=None, interval=None, perturbation=1e-6):
    """The LinearModel of a flight system's plant about hover (plant_at_hover): the body's twelve
    states, the inputs the controller fed; outputs: keys (default the states)."""
    plant, inputs = plant_at_hover(system)
    # (a torque input's scale: the weight's lever arm, 1 mm; its natural scale of 1 N m is a thousand times the body's)
    scales = {k: 1e-6 for k in inputs if ".torque" in k}
    return _linearize(plant, BODY_STATES, inputs, outputs, interval=interval, perturbation=perturbation,
                      scales=scales)


def describe_modes(model):
    """Lines: each mode's eigenvalue, the frequency it oscillates at (|Im lambda| / 2 pi), its
    natural frequency (|lambda| / 2 pi) and damping ratio, the unstable ones marked."""
    lines = [f"{'eigenvalue (1/s)':>28}  {'oscillates (Hz)':>15}  {'natural (Hz)':>12}  {'damping':>8}  "
             f"{'largest in (SI units)':<30}"]
    unstable = model.unstable()
    values, vectors = np.linalg.eig(model.A)
    free = list(range(len(values)))  # (a repeated eigenvalue: each its own eigenvector)
    for lam, f, zeta in model.modes():
        k = free.pop(int(np.argmin(np.abs(values[free] - lam))))
        top = [model.states[j].split(".")[-1] for j in np.argsort(-np.abs(vectors[:, k]))[:3]]
        text = (f"{lam.real:+12.5g} {lam.imag:+12.5g}j  {abs(lam.imag) / (2 * math.pi):15.4g}  {f:12.4g}  "
                f"{zeta:8.3f}  {', '.join(top):<30}")
        lines.append((text + ("  unstable" if any(lam == m[0] for m in unstable) else "")).rstrip())
    return lines


def response(system, frequencies, amplitude, pairs=None, progress=None):
    """[(frequency Hz, {(input, output): complex gain})]: the closed loop's response measured
    by sine dwell, the controller's wriggle at each frequency with roll and pitch setpoint
    amplitudes ``amplitude`` (rad) from the system's wriggle start time."""
    pairs = dict(pairs or COMMANDED_PAIRS)
    for name in ("controller", "rigid_body"):
        if name not in system.components:
            raise WriggleError(f"{system.name}: response drives the controller's wriggle; the system has no {name}")
    flight_mode = system.components["controller"].choices.get("mode", {}).get("flight")
    if int(system.value("controller.mode")) != flight_mode:
        raise WriggleError(f"{system.name}: response drives the wriggle of the controller's flight mode (mode = "
                           f"{flight_mode}); this system's controller is in mode {int(system.value('controller.mode'))}")
    start = float(system.value("controller.wriggle_start_time"))
    delta = float(system.value("controller.wriggle_phase")) + float(system.value("controller.wriggle_phase_offset"))
    keys = list(dict.fromkeys(k for k in [*pairs, *pairs.values()] if k not in COMMANDED))
    out = []
    with Kept() as kept, kept.active():
        for f in frequencies:
            f = float(f)
            if not (math.isfinite(f) and f > 0 and f * system.step < 0.05):
                raise WriggleError(f"response frequency {f:g} Hz: positive and below {0.05 / system.step:g} Hz (20 "
                                   f"steps a period at the system's step)")
            settle = max(SETTLE_PERIODS / f, SETTLE_S)
            stop = start + round((settle + MEASURE_PERIODS / f) / system.step) * system.step
            s = system.variant()
            s.set("controller.wriggle_frequency", f)
            s.set("controller.wriggle_roll_amplitude", amplitude)
            s.set("controller.wriggle_pitch_amplitude", amplitude)
            s.set("controller.wriggle_stop_time", stop + 1.0)
            r = run(s, stop_time=stop, variables=keys, progress=False)
            if not r.completed:
                raise WriggleError(f"response at {f:g} Hz: the run stopped: {r.error}")
            w = 2 * math.pi * f
            signal = {"wriggle:roll": amplitude * np.sin(w * (r.time - start)),
                      "wriggle:pitch": amplitude * np.sin(w * (r.time - start) + delta)}
            gains = {(a, b): sine_response(r.time, signal[a] if a in COMMANDED else r[a], r[b], f, MEASURE_PERIODS)
                     for a, b in pairs.items()}
            out.append((f, gains))
            if progress:
                progress(f, gains)
    return out


def peak(rows, pair):
    """(frequency, gain) of the largest |gain| of a pair over the measured frequencies."""
    f, g = max(((f, gains[pair]) for f, gains in rows), key=lambda fg: abs(fg[1]))
    return f, g


def bode(rows, path, title):
    """A Bode plot (magnitude in dB, phase in deg) of every pair; returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import ScalarFormatter

    freqs = np.array([f for f, _ in rows])
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    for pair in rows[0][1]:
        g = np.array([gains[pair] for _, gains in rows])
        label = f"{pair[0]} -> {pair[1]}" + (" (no response)" if not np.any(g) else "")
        some = g != 0  # (a gain of 0, no response: no point of the curve)
        ax1.semilogx(freqs[some], 20 * np.log10(np.abs(g[some])), "o-", label=label)
        ax2.semilogx(freqs[some], np.degrees(np.unwrap(np.angle(g[some]))), "o-", label=label)
    ax1.set_ylabel("magnitude (dB)")
    ax2.set_ylabel("phase (deg)")
    ax2.set_xlabel("frequency (Hz)")
    ax2.xaxis.set_major_formatter(ScalarFormatter())
    ax2.xaxis.set_minor_formatter(ScalarFormatter())
    ax1.set_title(title)
    ax1.legend(fontsize=8)
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


__all__ = ["ATTITUDE_PAIRS", "BODY_STATES", "COMMANDED_PAIRS", "bode", "describe_modes", "linearize", "peak",
           "plant_at_hover", "response"]
