"""Sec. IV-A, Fig. 7: wriggling at the flapping frequency by the oval stroke, at hover.

The shipped ``stroke-frequency`` system (quasi-steady wings, the controller's flapping mode:
the damping -k_d w through the kinematics, no attitude control) in five variants (METHODS):

- ``paper``: the paper's method, the body driven by the wings' roll and pitch torques (those its
  Fig. 5 plots), the wings' yaw torque not connected and yaw damped by the wings' flapping
  counter-torque (rigid_body.yaw_damping);
- ``all``: every wing torque connected, no yaw damping (the paper's body damps nothing about
  yaw);
- ``coupled``: every wing torque connected and the wings feeling the body's motion, which then
  supplies the damping (RigidBody's own b_w and yaw damping zero);
- ``torque``: the paper's body exactly, its feedback torque tau_c = -k_d w on the body's three
  axes (rigid_body.k_d, the controller's damping off) as the paper writes it, and no yaw damping
  of the wings' (rigid_body.yaw_damping zero): the kinematic form above passes the body's
  rocking through the controller's notch into the stroke;
- ``inertia``: the paper's method with the wings' inertial reaction in their loads
  (wing_aero.wing_inertia included): the wings' mass feels the body's motion, their
  aerodynamics stay the paper's still-air model (wing_aero.body_motion_aerodynamics left out).

Every run is at hover (wriggle.hover): it starts on the wingbeat's periodic motion and its
thrust is trimmed so that the body neither climbs nor sinks; the report gives the trims and the
largest distance from the start. The yaw rates, in deg/s at the user's edge only:

- ``yaw_rate``: the heading's (Euler) rate, the summary's;
- ``body_yaw_rate``: the body-axis rate omega_z over the window. With the yaw torque not
  connected (``paper``) it is the gyroscopic term of Euler's eq. (3), (J1 - J2) <w_x w_y> / c
  with c the yaw damping (``gyroscopic``, computed from the recorded rates), not wriggle;
- ``wriggle_part``: the heading's rate less omega_z, what the 120 Hz roll and pitch rocking turns
  by wriggle-steering, beside ``predicted``, the kinematic model for the rocking's achieved
  amplitudes and phase (the summary's);
- ``couple``: the wings' mean yaw torque at the run's stroke with the body held (the
  ``wingbeat`` system, wriggle.wingbeat), and ``couple_rate``, that couple over the wings' yaw
  damping at hover (their flapping counter-torque, fmus/wing_aero/calibration.md): the oval
  stroke's own turn as a linear estimate.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from wriggle.errors import WriggleError
from wriggle.orchestrator.errors import CosimError
from .figures import save_figure
from wriggle.orchestrator.units import DEG_PER_RAD

from . import hover
from .analysis import yaw_rate
from .figures import plot_attitude_and_yaw

METHODS = {"paper": "roll and pitch torques, yaw damped", "all": "every torque, no yaw damping",
           "coupled": "every torque, wings that feel the body",
           "torque": "roll and pitch torques, the paper's -k_d w on the body",
           "inertia": "roll and pitch torques with the wings' inertial reaction, yaw damped"}
INERTIA = "wing_aero.wing_inertia"   # included: the wings' inertial reaction in their loads
FIGURE_DEVIATIONS = (0.0, 7.5, 15.0)                   # deg: the paper's Fig. 7
CURVE_DEVIATIONS = tuple(2.5 * i for i in range(9))    # deg: 0 .. 20
ALL_DURATION = 2.0    # s: with no yaw damping the ovals spin the body up; the rest of the 3 s adds nothing
HOVER_VARIABLES = ("rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw", "rigid_body.omega_x",
                   "rigid_body.omega_y", "rigid_body.omega_z", "rigid_body.pos_z", "wing_aero.torque_z")


def paper_k_d():
    """N m s/rad: the paper's simulation feedback torque tau_c = -k_d w on the body (Sec. IV),
    as the stroke-averaged system's parameter set holds it."""
    from . import catalogue

    return float(dict(catalogue.settings("stroke-averaged.ssv"))["rigid_body.k_d"])


def system(method, deviation, duration=None):
    """The ``stroke-frequency`` system of one METHODS variant at the oval deviation (deg), ending
    at ``duration`` (s) if that is earlier than its own stop time."""
    from .systems import BODY_MOTION, shipped

    if method not in METHODS:
        raise WriggleError(f"unknown Fig. 7 method {method!r}; known: {', '.join(METHODS)}")
    s = shipped("stroke-frequency")
    s.set("controller.deviation_amplitude", deviation / DEG_PER_RAD)
    if method in ("all", "coupled"):
        s.connect("wing_aero", "torque_z", "rigid_body", "torque_z")
        s.set("rigid_body.yaw_damping", 0.0)
    if method == "coupled":
        s.connect_all("rigid_body", "wing_aero", BODY_MOTION)
        s.set("rigid_body.b_w", 0.0)
    if method == "torque":
        s.set("controller.k_d", 0.0)
        s.set("rigid_body.k_d", paper_k_d())
        s.set("rigid_body.yaw_damping", 0.0)
    if method == "inertia":
        s.set(INERTIA, "included")
        s.connect_all("rigid_body", "wing_aero", BODY_MOTION)
        s.set("wing_aero.body_motion_aerodynamics", "left_out")
    if method == "all":
        s.stop_time = min(s.stop_time, ALL_DURATION)
    if duration is not None and duration < s.stop_time:
        s.stop_time = float(duration)
    return s


def _run(s, columns=None):
    from .analysis import run

    if columns is None:
        return run(s, progress=False, variables=list(HOVER_VARIABLES))
    return run(s, progress=False, summary=False, variables=list(columns))


def wings_couple(deviation, thrust):
    """The wings' cycle-mean yaw torque (N m) with the body held, at the oval deviation (deg) and
    the flapping mode's thrust command (fraction of m g): the ``wingbeat`` system."""
    from . import wingbeat

    beat = wingbeat.through_master(deviation / DEG_PER_RAD, settings=[(hover.THRUST, thrust)])
    return beat.mean("torque_z")


def at_hover(method, deviation, duration=None):
    """One variant at one deviation (deg), at hover: a dict of the result, the hover settings,
    the summary and the yaw rates of the module's docstring (rad/s), or, where the hover or the
    run failed, ``completed`` False and the ``error``."""
    from ._models import calibration

    s = system(method, deviation, duration)
    f = float(s.value("controller.flapping_frequency"))
    try:
        settings, r = hover.hover(s, _run, f)
    except CosimError as e:
        return {"completed": False, "error": str(e), "method": method, "deviation": deviation}
    sm = r.summary
    ok = r.completed and bool(np.all(np.isfinite(r.data))) and "window" in sm
    out = {"method": method, "deviation": deviation, "result": r, "summary": sm, "settings": settings,
           "completed": ok, "error": r.error, "system": s}
    if not ok:
        return out
    w = (r.time >= sm["window"][0]) & (r.time < sm["window"][1])
    wx, wy, wz = (r[f"rigid_body.omega_{a}"][w] for a in "xyz")
    J1, J2, c, k_d = (float(s.value(f"rigid_body.{n}")) for n in ("J1", "J2", "yaw_damping", "k_d"))
    c += k_d  # the body's yaw damping: the wings' counter-torque and the paper's feedback torque
    couple = wings_couple(deviation, settings[hover.THRUST])
    out.update(yaw_rate=yaw_rate(sm), accelerating=bool(sm.get("yaw_accelerating")),
               body_yaw_rate=float(np.mean(wz)),
               gyroscopic=(J1 - J2) * float(np.mean(wx * wy)) / c if c > 0 else math.nan,
               predicted=sm.get("predicted_yaw_rate", math.nan),
               roll_amp=sm.get("roll_amplitude", math.nan), pitch_amp=sm.get("pitch_amplitude", math.nan),
               max_distance=sm.get("max_position_error", math.nan),
               couple=couple, couple_rate=couple / calibration["yaw_damping"])
    out["wriggle_part"] = out["yaw_rate"] - out["body_yaw_rate"]
    return out


def command(record):
    """The ``wriggle run`` that repeats a ``paper`` or ``torque`` record (its hover settings
    included), or ``wriggle reproduce`` for the variants that connect more than the shipped
    system."""
    if record["method"] not in ("paper", "torque") or not record.get("settings"):
        return "wriggle reproduce"
    sets = [("controller.deviation_amplitude", record["deviation"] / DEG_PER_RAD), *record["settings"].items()]
    if record["method"] == "torque":
        sets[1:1] = [("controller.k_d", 0.0), ("rigid_body.k_d", paper_k_d()), ("rigid_body.yaw_damping", 0.0)]
    return "wriggle run stroke-frequency " + " ".join(f"--set {k}={v:.9g}" for k, v in sets)


FIGURES = {"paper": "fig7_stroke_frequency.png", "all": "fig7_stroke_frequency_all_torques.png",
           "coupled": "fig7_stroke_frequency_coupled.png", "inertia": "fig7_stroke_frequency_inertia.png",
           "torque": "fig7_stroke_frequency_body_torque.png"}


def fig7(out, method="paper", duration=None, deviations=FIGURE_DEVIATIONS, records=None):
    """Fig. 7 for one variant at the deviations (deg), at hover, with its figure in ``out``:
    {deviation: record} (``at_hover``). ``records`` holds runs already made ({(method,
    deviation): record}), which are reused."""
    res = {}
    for th in deviations:
        key = (method, th)
        res[th] = records[key] if records and key in records else at_hover(method, th, duration)
    runs = {f"deviation {th:g} deg": v["result"] for th, v in res.items() if v.get("completed")}
    if runs:
        plot_attitude_and_yaw(Path(out) / FIGURES[method], runs,
                              f"Wriggling at the flapping frequency at hover (quasi-steady wings, oval deviation): "
                              f"{METHODS[method]}")
    return res


def curve(out, duration=None, deviations=CURVE_DEVIATIONS):
    """The hover values over the deviation (deg), for the ``paper`` and ``coupled`` variants:
    {(method, deviation): record}, and fig7_hover_curve.png in ``out``: the wings' couple with
    the body held, the heading's and the body-axis yaw rates."""
    records = {(m, th): at_hover(m, th, duration) for m in ("paper", "coupled") for th in deviations}
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.2), constrained_layout=True)
    ths = list(deviations)

    def series(method, key, scale):
        return [records[(method, th)].get(key, math.nan) * scale if records[(method, th)].get("completed") else math.nan
                for th in ths]

    a.plot(ths, series("paper", "couple", 1e9), "o-", label="the wings' mean yaw torque, body held (paper trim)")
    a.plot(ths, series("coupled", "couple", 1e9), "s--", label="the same at the coupled run's trim")
    a.axhline(0, color="k", lw=0.5)
    a.set_xlabel("oval deviation (deg)")
    a.set_ylabel("yaw couple (nN m)")
    b.plot(ths, series("coupled", "yaw_rate", DEG_PER_RAD), "s-", label="coupled: heading's yaw rate")
    b.plot(ths, series("coupled", "couple_rate", DEG_PER_RAD), "s:", label="coupled: couple / wings' yaw damping")
    b.plot(ths, series("paper", "yaw_rate", DEG_PER_RAD), "o-", label="paper's method: heading's yaw rate")
    b.plot(ths, series("paper", "body_yaw_rate", DEG_PER_RAD), "o:", label="paper's method: body-axis omega_z")
    b.axhline(0, color="k", lw=0.5)
    b.set_xlabel("oval deviation (deg)")
    b.set_ylabel("yaw rate (deg/s)")
    for ax in (a, b):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("Fig. 7 at hover over the oval deviation (quasi-steady wings)")
    save_figure(fig, Path(out) / "fig7_hover_curve.png", dpi=110)
    return records



def report(out, row, paper_rate, duration=None):
    """Every Fig. 7 run of ``wriggle reproduce``: the curve, the three figures, a report row per
    quantity through ``row(quantity, paper, model, command, unit)`` (paper_rate: the paper's
    yaw rate at 15 deg, deg/s) and the lines of the report's Fig. 7 section (the hover curve
    and the commands that repeat the paper-method runs). Returns (records, lines)."""
    deg = DEG_PER_RAD
    records = curve(out, duration)
    for method in METHODS:
        how = METHODS[method]
        res = fig7(out, method, duration, records=records)
        records.update({(method, th): v for th, v in res.items()})
        for th, v in res.items():
            paper = paper_rate if th == 15.0 else "-"
            cmd = "wriggle reproduce"  # the paper-method runs' own commands follow the curve
            where = f"Fig. 7 at hover, deviation {th:g} deg ({how})"
            if not v.get("completed"):
                row(f"{where}: run failed ({v.get('error')})", paper, math.nan, cmd, "deg/s")
                continue
            note = ""
            if v["accelerating"]:
                sm = v["summary"]
                note = (f", yaw accelerating from {sm['yaw_rate_start'] * deg:.0f} to {sm['yaw_rate_end'] * deg:.0f} "
                        f"deg/s: the rate at the end")
            row(f"{where}: heading's yaw rate{note}", paper, v["yaw_rate"] * deg, cmd, "deg/s")
            if method in ("paper", "inertia", "torque"):
                row(f"{where}: body-axis omega_z, the gyroscopic term of the 120 Hz rocking, not wriggle (reference: "
                    f"(J1 - J2) <w_x w_y> / c from the recorded rates)", v["gyroscopic"] * deg,
                    v["body_yaw_rate"] * deg, cmd, "deg/s")
                row(f"{where}: wriggle-steering part, the heading's rate less omega_z (reference: the kinematic "
                    f"model for the rocking's {v['roll_amp'] * deg:.2f} / {v['pitch_amp'] * deg:.2f} deg)",
                    v["predicted"] * deg, v["wriggle_part"] * deg, cmd, "deg/s")
                row(f"{where}: pitch / roll rocking at 120 Hz (paper: 1-2 deg)", "-", v["pitch_amp"] * deg, cmd,
                    f"deg (roll {v['roll_amp'] * deg:.2f} deg)")
            if method == "coupled":
                row(f"{where}: heading's yaw rate against the linear estimate, the wings' couple with the body held "
                    f"({v['couple'] * 1e9:+.1f} nN m) over their yaw damping", v["couple_rate"] * deg,
                    v["yaw_rate"] * deg, cmd, "deg/s")
            row(f"{where}: largest distance from the start (thrust {v['settings'][hover.THRUST]:.4f} m g)", "-",
                v["max_distance"] * 1e3, cmd, "mm")
    lines = ["", "## Fig. 7 at hover over the oval deviation", "",
             "Each run starts on the wingbeat's periodic motion with its thrust trimmed for hover (wriggle.hover); "
             "the couple is the wings' mean yaw torque at the run's stroke with the body held; yaw rates in deg/s, "
             "the heading's (Euler) rate and the body-axis omega_z. `fig7_hover_curve.png` plots it.", "",
             "| deviation (deg) | couple, paper trim (nN m) | paper: heading / omega_z / wriggle part | "
             "coupled: heading / couple over damping | largest distance paper / coupled (mm) |", "|---|---|---|---|---|"]
    for th in CURVE_DEVIATIONS:
        p, c = records[("paper", th)], records[("coupled", th)]
        if not (p.get("completed") and c.get("completed")):
            lines.append(f"| {th:g} | run failed: {p.get('error') or c.get('error')} | | | |")
            continue
        lines.append(f"| {th:g} | {p['couple'] * 1e9:+.1f} | {p['yaw_rate'] * deg:+.3f} / {p['body_yaw_rate'] * deg:+.3f}"
                     f" / {p['wriggle_part'] * deg:+.3f} | {c['yaw_rate'] * deg:+.2f} / {c['couple_rate'] * deg:+.2f} | "
                     f"{p['max_distance'] * 1e3:.2f} / {c['max_distance'] * 1e3:.2f} |")
    for method, what in (("paper", "The paper-method runs"), ("torque", "With the paper's -k_d w on the body")):
        lines += ["", f"{what} at hover, each as one command:", ""]
        lines += [f"- {th:g} deg: `{command(records[(method, th)])}`" for th in FIGURE_DEVIATIONS
                  if records[(method, th)].get("completed")]
    return records, lines
