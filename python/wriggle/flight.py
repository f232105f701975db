"""The headline experiment: a hovering robot turned by wriggle-steering (paper Sec. V, Fig. 9).

Closed loop (controller in flight mode, wing aerodynamics, rigid body) at 0.1 ms steps. The
robot hovers, then from ``start`` to ``stop`` its roll and pitch setpoints oscillate at F with
the given amplitudes, pitch leading roll by +delta (right turn) or -delta (left turn). The
summary gives, over the wriggle window after one settling second: the mean yaw rate, the
achieved roll and pitch amplitudes and phase, the kinematic (second-order) prediction for
those achieved amplitudes, the mean body yaw rate omega_z (the part of the turn the
kinematic formula leaves out: with J1 != J2 the roll-pitch rate correlation accelerates yaw
through eq. (3), undamped) and the largest position error.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from . import system
from .signals import harmonic

DEG = 180.0 / math.pi
RECORD = ["rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw", "rigid_body.omega_z", "rigid_body.pos_x",
          "rigid_body.pos_y",
          "rigid_body.pos_z", "controller.roll_setpoint", "controller.pitch_setpoint", "controller.torque_cmd_x",
          "controller.torque_cmd_y", "controller.thrust_cmd", "controller.saturated"]
AERO = {"stroke-averaged": "WingAeroStrokeAveraged", "quasi-steady": "WingAeroQuasiSteady"}


def flight_test_parameters():
    """The configuration that stands in for the paper's flight tests (Sec. V, Figs. 9-10), each
    choice an estimate documented here:
    - the wings' flapping counter-torque as yaw damping (calibration.md; the paper's body model
      has none, and without it every small yaw torque runs away);
    - attitude rate gains lowered so that the loop has the robot's resonance near 10 Hz, roll
      more than pitch ("roll oscillated about twice as much as pitch because of a resonance of
      the feedback loop"): 10 deg setpoints then give about 20 deg of roll and 10 of pitch."""
    from . import _models

    return {"rigid_body.yaw_damping": _models.calibration["yaw_damping"],
            "controller.kd_attitude": 7e-8, "controller.roll_rate_gain_scale": 0.43}


def exact_kinematic_rate(A1, A2, F, phase):
    """The kinematic model's yaw rate (RigidBody with J = I, eq. (1)) for attitude amplitudes
    A1, A2 (rad) at F with pitch leading roll by phase: the paper's prediction line, beyond
    second order."""
    from . import kinematic

    w = 2 * math.pi * F
    return kinematic.run(F, A1 * w, A2 * w, delta=phase, duration=1.0, engine="model").mean_yaw_rate


def summarize(r, F, t0, t1, exact=False):
    k = (r.time >= t0) & (r.time <= t1)
    t = r.time[k]
    R = harmonic(t, r["rigid_body.roll"][k], F)
    P = harmonic(t, r["rigid_body.pitch"][k], F)
    A1, A2 = abs(R), abs(P)
    phase = float(np.angle(P / R)) if A1 > 0 and A2 > 0 else 0.0  # pitch leads roll by this
    pos = np.sqrt(r["rigid_body.pos_x"] ** 2 + r["rigid_body.pos_y"] ** 2 + r["rigid_body.pos_z"] ** 2)
    return {
        "mean_yaw_rate": system.mean_rate(r.time, r["rigid_body.yaw"], t0, t1),
        "roll_amplitude": A1,
        "pitch_amplitude": A2,
        "phase": phase,
        "predicted_yaw_rate": -0.5 * A1 * A2 * 2 * math.pi * F * math.sin(phase),
        # body yaw rate: with J1 != J2, eq. (3) turns the roll-pitch rate correlation into yaw
        # acceleration, (J1 - J2) w_x w_y / J3, which nothing damps; the kinematic formula omits it
        "mean_omega_z": float(np.mean(r["rigid_body.omega_z"][k])),
        "max_position_error": float(np.max(pos)),
        "saturated_fraction": float(np.mean(r["controller.saturated"][k])),
        "exact_predicted_yaw_rate": exact_kinematic_rate(A1, A2, F, phase) if exact else None,
    }


def run_turn(delta, F=10.0, roll_amplitude=10 / DEG, pitch_amplitude=10 / DEG, start=1.0, stop=4.0, aero="stroke-averaged",
             step=1e-4, parameters=None, engine="model", exact=False):
    p = {"controller.mode": 3, "controller.wriggle_frequency": F, "controller.wriggle_phase": delta,
         "controller.wriggle_roll_amplitude": roll_amplitude, "controller.wriggle_pitch_amplitude": pitch_amplitude,
         "controller.wriggle_start_time": start, "controller.wriggle_stop_time": stop}
    if aero == "quasi-steady":
        p["controller.actuator"] = 2
    p.update(parameters or {})
    r = system.run(p, aero=AERO[aero], stop_time=stop + 0.5, step=step, record=RECORD, record_every=10, engine=engine)
    return r, summarize(r, F, start + 1.0, stop, exact=exact)


def write_csv(path, r):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time"] + r.columns)
        for i in range(len(r.time)):
            w.writerow([repr(float(r.time[i]))] + [repr(float(x)) for x in r.data[i]])


def plot(turns, path, F, start, stop, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(turns), figsize=(6.5 * len(turns), 6.5), sharex=True, squeeze=False,
                             constrained_layout=True)
    for col, (label, (r, s)) in enumerate(turns.items()):
        top, bottom = axes[0, col], axes[1, col]
        top.plot(r.time, r["rigid_body.roll"] * DEG, color="tab:red", label="roll theta_e1")
        top.plot(r.time, r["rigid_body.pitch"] * DEG, color="tab:green", label="pitch theta_e2")
        top.axvspan(start, stop, color="0.9", zorder=0)
        top.set_ylabel("attitude (deg)")
        top.set_title(f"{label}: roll {s['roll_amplitude'] * DEG:.1f} deg, pitch {s['pitch_amplitude'] * DEG:.1f} deg "
                      f"at {F:g} Hz", fontsize=10)
        top.legend(fontsize=8, loc="upper left")
        top.grid(alpha=0.3)
        yaw = r["rigid_body.yaw"] * DEG
        bottom.plot(r.time, yaw, "k", label=f"yaw theta_e3: {s['mean_yaw_rate'] * DEG:.1f} deg/s")
        k0 = np.argmin(np.abs(r.time - start))
        tt = np.linspace(start, stop, 50)
        pred = s["exact_predicted_yaw_rate"] if s.get("exact_predicted_yaw_rate") is not None else s["predicted_yaw_rate"]
        bottom.plot(tt, yaw[k0] + pred * DEG * (tt - start), "--", color="tab:blue",
                    label=f"kinematic model for these amplitudes: {pred * DEG:.1f} deg/s")
        bottom.axvspan(start, stop, color="0.9", zorder=0)
        bottom.set_xlabel("time (s)")
        bottom.set_ylabel("yaw (deg)")
        bottom.legend(fontsize=8, loc="best")
        bottom.grid(alpha=0.3)
    fig.suptitle(title)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def phase_correction(params, F=10.0, amplitude=10 / DEG, start=1.0, stop=4.0, aero="stroke-averaged"):
    """The two attitude loops lag by different amounts at F, so the achieved phase is not the
    commanded one. A probe turn commanded at +90 deg measures the difference; returns
    (achieved minus commanded, undone; the probe's summary, with the exact kinematic rate)."""
    _, probe = run_turn(math.pi / 2, F, amplitude, amplitude, start, stop, aero=aero, parameters=params, exact=True)
    return math.pi / 2 - probe["phase"], probe


def flight_test(out_dir=None, F=10.0, amplitude=10 / DEG, start=1.0, stop=4.0, progress=print,
                aero="stroke-averaged"):
    """Left and right turns in the flight-test configuration, the commanded phase chosen so
    that roll leads or lags pitch by 90 deg as measured on the robot (the two loops lag by
    different amounts at 10 Hz). Returns {label: (result, summary)}."""
    params = flight_test_parameters()
    correction, _ = phase_correction(params, F, amplitude, start, stop, aero)
    turns = {}
    for label, target in (("left turn", -math.pi / 2), ("right turn", math.pi / 2)):
        if progress:
            progress(f"  flight test, {label}: achieved phase target {target * DEG:+.0f} deg")
        delta = target + correction  # the loops add the same phase difference to either sign
        turns[label] = run_turn(delta, F, amplitude, amplitude, start, stop, aero=aero, parameters=params,
                                exact=True)
    if out_dir is not None:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        for label, (r, s) in turns.items():
            write_csv(out_dir / f"flight_test_{label.split()[0]}.csv", r)
        plot(turns, out_dir / "fig9_flight_test.png", F, start, stop,
             f"Flight-test configuration (yaw damping, resonant attitude loop, {aero} aerodynamics): setpoints "
             f"{amplitude * DEG:g} deg at {F:g} Hz")
    return turns


def study(out_dir, aero="stroke-averaged", F=10.0, amplitude=10 / DEG, start=1.0, stop=4.0, progress=print):
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    turns = {}
    for label, delta in (("left turn", -math.pi / 2), ("right turn", math.pi / 2)):
        if progress:
            progress(f"  {label}: delta = {delta * DEG:+.0f} deg, {stop + 0.5:g} s at 0.1 ms ({aero})")
        r, s = run_turn(delta, F, amplitude, amplitude, start, stop, aero=aero)
        turns[label] = (r, s)
        write_csv(out_dir / f"flight_{label.split()[0]}.csv", r)
    plot(turns, out_dir / "fig9_flight.png", F, start, stop,
         f"Wriggle-steering in closed-loop flight ({aero} aerodynamics): setpoints {amplitude * DEG:g} deg at {F:g} Hz")
    return {label: s for label, (r, s) in turns.items()}
