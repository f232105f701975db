"""The headline experiment: a hovering robot turned by wriggle-steering (paper Sec. V, Fig. 9),
as the shipped systems ``flight-test`` (the configuration standing in for the paper's flight
tests) and ``flight`` (the shipped defaults), run by the FMI master (wriggle.orchestrator).

A turn is one run of such a system with ``controller.wriggle_phase`` = +90 deg (right) or
-90 deg (left); its summary is wriggle.analysis's: the mean yaw
rate over the wriggle window when yaw grows linearly (else the spin-up), the achieved roll
and pitch amplitudes and phase, the kinematic prediction for those, the largest position
error. ``wriggle run flight-test --set controller.wriggle_phase=-90deg`` gives the same
numbers as the left turn here.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .figures import save_figure
from wriggle.orchestrator.units import DEG_PER_RAD
RECORD = ["rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw", "rigid_body.omega_z", "rigid_body.pos_x",
          "rigid_body.pos_y", "rigid_body.pos_z", "controller.roll_setpoint", "controller.pitch_setpoint",
          "controller.torque_cmd_x", "controller.torque_cmd_y", "controller.thrust_cmd",
          # what wriggle animate draws: the attitude as a quaternion, the wings' stroke parameters
          "rigid_body.q_w", "rigid_body.q_x", "rigid_body.q_y", "rigid_body.q_z", "controller.Phi",
          "controller.Phi_delta", "controller.Phi_m"]
TITLES = {"flight-test": "Flight-test configuration", "defaults": "Shipped defaults",
          "robot": "Robot configuration (motion capture alone, the wings' mass, piezo drive)"}
TURNS = (("left turn", -math.pi / 2), ("right turn", math.pi / 2))
LOST = 0.1  # m from the hover point: the run has lost control


def configurations():
    """The flight configurations the catalogue has (--configuration), in its order."""
    from . import catalogue

    return catalogue.choices("flight", "configuration")


def system(configuration="flight-test", aero=None, F=None, amplitude=None, settings=(), stop_time=None):
    """The catalogue's flight system of a configuration and wing model (aero None: the
    configuration's shipped system; "quasi-steady": its variant with the quasi-steady wings and
    the piezo drive), the user's settings (``[(key, value)]``) applied last, and its stop time,
    if given."""
    from . import catalogue
    from .systems import shipped

    s = shipped(catalogue.select("flight", configuration, aero).name)
    if F is not None:
        s.set("controller.wriggle_frequency", F)
    if amplitude is not None:
        s.set("controller.wriggle_roll_amplitude", amplitude)
        s.set("controller.wriggle_pitch_amplitude", amplitude)
    for key, value in settings:
        s.set(key, value)
    if stop_time is not None:
        s.stop_time = float(stop_time)
    return s


def turn(s, phase, csv=None, progress=False):
    """One turn of system s at the commanded phase (rad), on a variant of s (s stays as it is): the
    master's RunResult (rows every 1 ms; the summary is computed from every 0.1 ms step)."""
    from .analysis import run

    s = s.variant()
    s.set("controller.wriggle_phase", phase)
    return run(s, csv=csv, variables=RECORD, output_interval=1e-3, progress=progress)


def turns(configuration="flight-test", out_dir=None, progress=None, system_=None, **kw):
    """Left and right turns of a configuration, both from one build of its system (``system_``
    if given); {label: RunResult}. With out_dir, one CSV per turn (``<system>_left.csv``,
    ``<system>_right.csv``) and the Fig. 9 plot."""
    s = system_ if system_ is not None else system(configuration, **kw)
    res = {}
    for label, phase in TURNS:
        if progress:
            progress(f"  {s.name}, {label}: wriggle_phase {phase * DEG_PER_RAD:+.0f} deg, {s.stop_time:g} s at "
                     f"{s.step * 1e3:g} ms")
        csv = None
        if out_dir is not None:
            Path(out_dir).mkdir(parents=True, exist_ok=True)
            csv = Path(out_dir) / f"{s.name.replace('-', '_')}_{label.split()[0]}.csv"
        res[label] = turn(s, phase, csv=csv)
    if out_dir is not None:
        plot(res, Path(out_dir) / f"fig9_{s.name.replace('-', '_')}.png", s,
             f"{TITLES.get(configuration, configuration)} ({aero_of(s)} wings): setpoints "
             f"{s.value('controller.wriggle_roll_amplitude') * DEG_PER_RAD:g} deg at "
             f"{s.value('controller.wriggle_frequency'):g} Hz")
    return res


def experiment(out_dir, configurations=("flight-test", "defaults"), animate=False, progress=None, **kw):
    """The headline: left and right turns of each configuration (``turns``), their CSVs and
    Fig. 9 in out_dir; with ``animate``, the first configuration's left turn from just before
    the wriggle to its end as turn_<system>_left.gif. Returns ([(system, {label: RunResult})],
    the names of the files written)."""
    from . import figures

    out = Path(out_dir)
    done, wrote = [], []
    for conf in configurations:
        s = system(conf, **kw)
        res = turns(conf, out, progress=progress, system_=s)
        stem = s.name.replace("-", "_")
        if animate and not done:
            r = res["left turn"]
            a0 = s.value("controller.wriggle_start_time") - 0.1
            a1 = min(s.value("controller.wriggle_stop_time"), s.stop_time)
            keep = (r.time >= a0) & (r.time <= a1)
            r.time, r.data = r.time[keep], r.data[keep]
            gif = figures.animate(r, out / f"turn_{stem}_left.gif",
                                  title=f"{s.name}: left turn by wriggle, {s.value('controller.wriggle_frequency'):g} "
                                        f"Hz (t = {a0:g} .. {a1:g} s, slowed)")
            wrote.append(gif.name)
        wrote += [f"fig9_{stem}.png", f"{stem}_left.csv", f"{stem}_right.csv"]
        done.append((s, res))
    return done, wrote


def aero_of(s):
    """The wing model of a flight system: stroke-averaged or quasi-steady."""
    return "quasi-steady" if s.component("wing_aero").fmu.stem == "WingAeroQuasiSteady" else "stroke-averaged"


def lost_control(r):
    """True if the run stopped or the body left the hover point by more than LOST (m)."""
    return r.summary.get("max_position_error", 0.0) > LOST or not r.completed


def plot(res, path, s, title):
    """Fig. 9 of the paper for the turns in res: attitude, yaw and position against time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    start = s.value("controller.wriggle_start_time")
    stop = min(s.value("controller.wriggle_stop_time"), s.stop_time)
    fig, axes = plt.subplots(2, len(res), figsize=(6.5 * len(res), 6.5), sharex=True, squeeze=False,
                             constrained_layout=True)
    for col, (label, r) in enumerate(res.items()):
        sm = r.summary
        top, bottom = axes[0, col], axes[1, col]
        top.plot(r.time, r["rigid_body.roll"] * DEG_PER_RAD, color="tab:red", label="roll theta_e1")
        top.plot(r.time, r["rigid_body.pitch"] * DEG_PER_RAD, color="tab:green", label="pitch theta_e2")
        top.axvspan(start, stop, color="0.9", zorder=0)
        top.set_ylabel("attitude (deg)")
        if "roll_amplitude" in sm:
            top.set_title(f"{label}: roll {sm['roll_amplitude'] * DEG_PER_RAD:.1f} deg, pitch {sm['pitch_amplitude'] * DEG_PER_RAD:.1f} "
                          f"deg, pitch leading by {sm['phase'] * DEG_PER_RAD:+.0f} deg", fontsize=10)
        top.legend(fontsize=8, loc="upper left")
        top.grid(alpha=0.3)
        yaw = r["rigid_body.yaw"] * DEG_PER_RAD
        if "mean_yaw_rate" in sm:
            text = f"yaw theta_e3: {sm['mean_yaw_rate'] * DEG_PER_RAD:+.1f} deg/s"
        elif sm.get("yaw_accelerating"):
            text = (f"yaw theta_e3: spinning up, {sm['yaw_rate_start'] * DEG_PER_RAD:+.1f} to "
                    f"{sm['yaw_rate_end'] * DEG_PER_RAD:+.1f} deg/s")
        else:
            text = "yaw theta_e3"
        bottom.plot(r.time, yaw, "k", label=text)
        if "predicted_yaw_rate" in sm:
            k0 = int(np.argmin(np.abs(r.time - start)))
            tt = np.linspace(start, stop, 50)
            pred = sm["predicted_yaw_rate"]
            bottom.plot(tt, yaw[k0] + pred * DEG_PER_RAD * (tt - start), "--", color="tab:blue",
                        label=f"kinematic model for these amplitudes: {pred * DEG_PER_RAD:+.1f} deg/s")
        w0, w1 = sm.get("window", (start, stop))
        bottom.axvspan(w0, w1, color="0.85", zorder=0, label="summary window")
        bottom.set_xlabel("time (s)")
        bottom.set_ylabel("yaw (deg)")
        bottom.legend(fontsize=8, loc="best")
        bottom.grid(alpha=0.3)
    fig.suptitle(title)
    save_figure(fig, path, dpi=120)
