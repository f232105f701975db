"""``wriggle reproduce``: every experiment of the paper through the FMUs and the master at
0.1 ms, the figures (PNG) and report.md, a table of quantity, paper value, this model, ratio
and the command that produced it. Figures:

- fig3_kinematics.png, fig3d_phase.png: Sec. II, the kinematic model (RigidBody FMU, J = I);
- fig5_oval_7.5deg.png, fig5_oval_15deg.png, fig6_flat.png: one wingbeat (WingAeroQuasiSteady);
- fig7_stroke_frequency.png: wriggling at the flapping frequency at hover, oval deviation
  0/7.5/15 deg (the shipped `stroke-frequency` system: the body driven by the wings' roll and
  pitch torques as in the paper, yaw damped); fig7_stroke_frequency_all_torques.png with every
  torque and no yaw damping, fig7_stroke_frequency_coupled.png with every torque and wings that
  feel the body, fig7_stroke_frequency_body_torque.png with the paper's -k_d w on the body,
  fig7_stroke_frequency_inertia.png with the wings' inertial reaction; fig7_hover_curve.png,
  the wings' yaw couple and the yaw rates over the deviation (wriggle.stroke_frequency);
- fig8_stroke_averaged.png: the `stroke-averaged` system at F = 5, 10, 20 Hz (T0 = 0.5 uN m,
  tau_c = -k_d w on the body), with an independent numpy integration of eqs. (2)-(4), (7), (8)
  under the same wing loads;
- fig9_flight.png, fig9_flight_test.png, fig9_flight_robot.png: left and right turns of the
  `flight` (shipped defaults), `flight-test` and `flight-robot` (the paper's robot as it flew:
  motion capture alone, the wings' mass, the piezo drive) systems;
- fig10_events.png: 12 left and 12 right turns of `flight-test` with the stochastic
  disturbance torque standing in for the tether (TETHER).

Every experiment is a shipped system run by the FMI master, summarised by
wriggle.analysis; each report row names the command that gives its number.
"""
from __future__ import annotations

import math
import shlex
import time
from pathlib import Path

import numpy as np

from wriggle.orchestrator.files import write_text
from .figures import save_figure
from wriggle.orchestrator.units import DEG_PER_RAD

from .analysis import yaw_rate
from .figures import plot_attitude_and_yaw

INERTIA = "wing_aero.wing_inertia"  # 2: the wings' inertial reaction in their loads

# The experiments, by the name `wriggle reproduce --part` takes.
PARTS = {"fig3": "Fig. 3", "fig5": "Figs. 5-6", "fig7": "Fig. 7", "fig8": "Fig. 8", "fig9": "Fig. 9",
         "fig10": "Fig. 10", "heading": "the heading rows"}
PAPER = {"fig7_yaw_15deg": 2.5, "left": 131.0, "right": -139.0, "roll_amp": 20.0, "pitch_amp": 10.0}


# ---------------------------------------------------------------- Fig. 8 and its numpy reference


def numpy_replay(time, loads, h=1e-4, p=None):
    """Eqs. (2)-(4), (7), (8) in Euler angles (numpy, RK4 at h) with the paper's feedback torque
    tau_c = -k_d w, driven by recorded wing forces and torques (rows of force_x..torque_z at
    each communication point, held over the step, as the co-simulation applies them). Returns
    yaw at the recorded times."""
    p = p or dict(m=81e-6, J=np.array([1.42e-9, 1.34e-9, 0.45e-9]), r_w=np.array([0.0, 0.0, 7e-3]), b_w=2e-4, g=9.81,
                  k_d=1.5e-7)

    def rhs(x, f_in, tau_in):
        r, pt, y = x[0:3]
        w, v = x[3:6], x[6:9]
        cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(pt), math.sin(pt), math.cos(y), math.sin(y)
        R = np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                      [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                      [-sp, cp * sr, cp * cr]])
        f_d = -p["b_w"] * (v + np.cross(w, p["r_w"]))
        f = f_in + f_d + R.T @ np.array([0.0, 0.0, -p["m"] * p["g"]])
        tau = tau_in + np.cross(p["r_w"], f_d) - p["k_d"] * w  # the paper's tau_c = -k_d w on every axis
        W = np.array([[1, sr * sp / cp, cr * sp / cp], [0, cr, -sr], [0, sr / cp, cr / cp]])
        return np.concatenate([W @ w, (tau - np.cross(w, p["J"] * w)) / p["J"], f / p["m"] - np.cross(w, v)])

    x = np.zeros(9)
    yaw = np.empty(len(time))
    yaw[0] = 0.0
    for i in range(len(time) - 1):
        f_in, tau_in = loads[i, :3], loads[i, 3:]
        k1 = rhs(x, f_in, tau_in)
        k2 = rhs(x + h / 2 * k1, f_in, tau_in)
        k3 = rhs(x + h / 2 * k2, f_in, tau_in)
        k4 = rhs(x + h * k3, f_in, tau_in)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        yaw[i + 1] = x[2]
    return yaw


def fig8(out, reference=True, stop_time=None):
    """The shipped `stroke-averaged` system (eq. (1) torques through eq. (6), tau_c = -k_d w on
    all three axes of the body) at F = 5, 10, 20 Hz; the yaw rate is the master's summary, and
    an independent numpy integration under the same wing loads is fitted over the same window."""
    from .analysis import run
    from .systems import shipped

    res = {}
    for F in (5.0, 10.0, 20.0):
        s = shipped("stroke-averaged")
        s.set("controller.wriggle_frequency", F)
        _shorten(s, stop_time)
        loads = [f"wing_aero.{q}" for q in ("force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z")]
        r = run(s, progress=False, variables=["rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw"] + loads)
        sm = r.summary
        entry = {"result": r, "summary": sm, "yaw_rate": yaw_rate(sm), "roll_amp": sm["roll_amplitude"],
                 "pitch_amp": sm["pitch_amplitude"], "linear": "mean_yaw_rate" in sm}
        if reference:  # the same torques: those the wings applied in the co-simulation
            from .analysis import summarize

            yaw = numpy_replay(r.time, np.column_stack([r[q] for q in loads]))
            ref = summarize(s, r.time, {"rigid_body.yaw": yaw, "rigid_body.roll": r["rigid_body.roll"],
                                        "rigid_body.pitch": r["rigid_body.pitch"]})
            entry["numpy_yaw_rate"] = yaw_rate(ref)  # the same analysis on the numpy yaw
            entry["numpy_max_yaw_difference"] = float(np.max(np.abs(yaw - r["rigid_body.yaw"])))
        res[F] = entry
    plot_attitude_and_yaw(out / "fig8_stroke_averaged.png", {f"F = {F:g} Hz": v["result"] for F, v in res.items()},
                "Stroke-averaged torques of eq. (1), T0 = 0.5 uN m, feedback torque -k_d w on the body")
    return res


# ---------------------------------------------------------------- Fig. 10

MIN_STOP_TIME = 2.0  # s: the flight wriggle starts at 1 s and its summary window a quarter of it later
TETHER = {"rigid_body.disturbance_torque_std": 1e-7, "rigid_body.disturbance_time_constant": 0.1}


def fig10(out, events=12, stop_time=None):
    """12 left and 12 right turns of the shipped `flight-test` system with the stochastic
    disturbance torque standing in for the tether (TETHER: 0.1 uN m per axis, 0.1 s correlation
    time [est]; seeds 1..events). Returns {label: {mean, std, rates}} of the yaw rates (deg/s)."""
    from . import flight

    undisturbed = flight.turn(_shorten(flight.system("flight-test"), stop_time), math.pi / 2)
    prediction = abs(undisturbed.summary["predicted_yaw_rate"]) * DEG_PER_RAD  # the paper's dashed line
    s0 = _shorten(flight.system("flight-test"), stop_time)
    start = s0.value("controller.wriggle_start_time")
    stop = min(s0.value("controller.wriggle_stop_time"), s0.stop_time)
    curves = {}
    for label, phase in (("left", -math.pi / 2), ("right", math.pi / 2)):
        rows = []
        for seed in range(1, events + 1):
            s = flight.system("flight-test", settings=list(TETHER.items()) + [("rigid_body.disturbance_seed", seed)])
            _shorten(s, stop_time)
            r = flight.turn(s, phase)
            k = (r.time >= start) & (r.time <= stop)
            rows.append((r.time[k] - start, (r["rigid_body.yaw"][k] - r["rigid_body.yaw"][k][0]) * DEG_PER_RAD,
                         yaw_rate(r.summary) * DEG_PER_RAD))
        curves[label] = rows
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(7, 7), sharex=True, constrained_layout=True)
    summary = {}
    for ax, (label, rows) in zip(axes, curves.items()):
        t = rows[0][0]
        Y = np.array([y for _, y, _ in rows])
        for y in Y:
            ax.plot(t, y, color="0.7", lw=0.8)
        ax.plot(t, Y.mean(axis=0), color="tab:blue", lw=2.5, label="mean of the events")
        sign = 1.0 if label == "left" else -1.0
        ax.plot(t, sign * prediction * t, "k--", label=f"kinematic model, undisturbed: {sign * prediction:.1f} deg/s")
        rates = np.array([rate for _, _, rate in rows])
        summary[label] = {"mean": float(rates.mean()), "std": float(rates.std()), "rates": rates.tolist()}
        ax.axhline(0, color="k", lw=0.5)
        ax.set_title(f"{events} {label} turns: {rates.mean():.1f} +- {rates.std():.1f} deg/s", fontsize=10)
        ax.set_ylabel("yaw change (deg)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("time since the wriggle started (s)")
    fig.suptitle("Turns with a stochastic disturbance torque standing in for the tether")
    save_figure(fig, out / "fig10_events.png", dpi=110)
    return summary


# ---------------------------------------------------------------- all of it

def _shorten(s, stop_time):
    """s, ending at stop_time (s) if that is earlier than its own stop time."""
    if stop_time is not None and stop_time < s.stop_time:
        s.stop_time = float(stop_time)
    return s


def _cap(default, stop_time):
    return default if stop_time is None else min(default, stop_time)


def check_stop_time(stop_time):
    """Refuses a stop time that leaves the flight experiments no summary window."""
    if stop_time is not None and not stop_time >= MIN_STOP_TIME:
        raise ValueError(f"a stop time of {stop_time:g} s leaves the flight experiments no summary window (their "
                         f"wriggle starts at 1 s, the window 0.75 s later): give at least {MIN_STOP_TIME:g} s")


def check_parts(parts):
    """Refuses an unknown part, naming the nearest."""
    from wriggle.orchestrator.errors import alternatives

    for p in parts or ():
        if p not in PARTS:
            raise ValueError(f"no part {p!r} of the reproduction; {alternatives(p, PARTS, 'parts', limit=20)}")


def reproduce(out_dir, progress=print, stop_time=None, parts=None, against=None, causes=()):
    """Every experiment of the paper into out_dir: the figures and report.md with each
    number beside the paper's and the command that measures it. ``stop_time`` (s) ends every
    experiment by then at the latest: a quick look, which the report says it is; the flight
    experiments wriggle from 1 s, so it is at least MIN_STOP_TIME. ``parts`` (names of
    PARTS): only those experiments, which the report says too. ``against``: an earlier report.md,
    whose rows that moved the report lists with the cause ``causes`` ([(pattern, cause)]) names."""
    from . import flight, kinematic, stroke_frequency, wingbeat
    from .systems import shipped

    check_stop_time(stop_time)
    check_parts(parts)
    flight_stop = None if stop_time is None else _cap(shipped("flight").stop_time, stop_time)

    def want(part):
        return parts is None or part in parts

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rows = []

    def row(quantity, paper, model, command, unit=""):
        ratio = model / paper if isinstance(paper, (int, float)) and paper and isinstance(model, (int, float)) \
            and math.isfinite(model) else None
        rows.append((quantity, paper, model, ratio, command, unit))

    if want("fig3"):
        progress("Fig. 3: kinematic model")
        k = kinematic.study(out, progress=None)  # 0.5 s and one wingbeat's 0.1 s: below any MIN_STOP_TIME
        for r in k:
            if r["set"] == "b_fixed_rate":
                row(f"Fig. 3b yaw rate at {r['F_Hz']:g} Hz, 1000 deg/s (vs second-order formula)",
                    r["second_order_deg_s"], r["mean_yaw_rate_deg_s"], "wriggle kinematic", "deg/s")
    if want("fig5"):
        progress("Figs. 5-6: one wingbeat")
        for th, name in ((0.0, "fig6_flat"), (7.5, "fig5_oval_7.5deg"), (15.0, "fig5_oval_15deg")):
            b = wingbeat.through_master(th / DEG_PER_RAD)
            wingbeat.plot_wingbeats({f"deviation {th:g} deg": b}, out / f"{name}.png", f"One wingbeat at Phi_0, {th:g} deg")
            if th:
                d = wingbeat.phase_difference_deg(b.first_harmonic("torque_x"), b.first_harmonic("torque_y"))
                row(f"Fig. 5 phase of the roll torque's first harmonic less the pitch torque's, about the CM, deviation "
                    f"{th:g} deg (> 0: roll leads; as `wriggle wingbeat` prints it)", "+-90 (quadrature)", d,
                    "wriggle wingbeat", "deg")
                da = wingbeat.phase_difference_deg(wingbeat.roll_about_roots(b), b.first_harmonic("torque_y"))
                row(f"Fig. 5 the same about the wing roots' midpoint, deviation {th:g} deg", "+-90 (quadrature)", da,
                    "wriggle wingbeat", "deg")
                bi = wingbeat.through_master(th / DEG_PER_RAD, settings=[(INERTIA, 2)])
                di = wingbeat.phase_difference_deg(bi.first_harmonic("torque_x"), bi.first_harmonic("torque_y"))
                row(f"Fig. 5 the same about the CM with the wings' inertial reaction in the loads, deviation {th:g} deg "
                    f"(roll / pitch first harmonics {abs(bi.first_harmonic('torque_x')) * 1e6:.2f} / "
                    f"{abs(bi.first_harmonic('torque_y')) * 1e6:.2f} uN m; aerodynamic alone "
                    f"{abs(b.first_harmonic('torque_x')) * 1e6:.2f} / {abs(b.first_harmonic('torque_y')) * 1e6:.2f})",
                    "+-90 (quadrature)", di, "wriggle reproduce", "deg")
    if want("fig7"):
        progress("Fig. 7: wriggling at the flapping frequency, at hover")
        f7, f7_lines = stroke_frequency.report(out, lambda *a: row(*a), PAPER["fig7_yaw_15deg"], duration=stop_time)
    if want("fig8"):
        progress("Fig. 8: stroke-averaged torques")
        f8 = fig8(out, stop_time=stop_time)
        for F, v in f8.items():
            row(f"Fig. 8 mean yaw rate at {F:g} Hz (vs independent numpy integration under the same wing loads; "
                f"yaw differs by at most {v['numpy_max_yaw_difference']:.1e} rad)", v["numpy_yaw_rate"] * DEG_PER_RAD,
                v["yaw_rate"] * DEG_PER_RAD, f"wriggle run stroke-averaged --set controller.wriggle_frequency={F:g}", "deg/s")
    if want("fig9"):
        progress("Fig. 9: closed-loop turns (the shipped defaults, the flight-test and the robot configurations)")
        for conf, name in (("defaults", "flight"), ("flight-test", "flight-test"), ("robot", "flight-robot")):
            res = flight.turns(conf, out, stop_time=flight_stop)
            if conf == "flight-test":  # the paper's video, as this model flies it
                from . import figures

                r = res["left turn"]
                keep = (r.time >= 0.9) & (r.time <= 4.0)
                r.time, r.data = r.time[keep], r.data[keep]
                figures.animate(r, out / "turn_flight_test_left.gif",
                                title="flight-test: a left turn by wriggle, 10 deg setpoints at 10 Hz (t = 0.9 .. 4 s, "
                                      "slowed)")
            for label, r in res.items():
                s = r.summary
                key = label.split()[0]
                cmd = f"wriggle run {name} --set controller.wriggle_phase={'-' if key == 'left' else ''}90deg"
                if "mean_yaw_rate" not in s:
                    row(f"Fig. 9 {label}, {name}: yaw accelerating (no mean rate) from {s['yaw_rate_start'] * DEG_PER_RAD:.1f} "
                        f"to {s['yaw_rate_end'] * DEG_PER_RAD:.1f} deg/s; the rate at the end", PAPER[key],
                        s["yaw_rate_end"] * DEG_PER_RAD, cmd, "deg/s")
                else:
                    row(f"Fig. 9 {label}, {name}: mean yaw rate", PAPER[key], s["mean_yaw_rate"] * DEG_PER_RAD, cmd, "deg/s")
                row(f"Fig. 9 {label}, {name}: roll amplitude", PAPER["roll_amp"], s["roll_amplitude"] * DEG_PER_RAD, cmd, "deg")
                row(f"Fig. 9 {label}, {name}: pitch amplitude", PAPER["pitch_amp"], s["pitch_amplitude"] * DEG_PER_RAD, cmd, "deg")
                if "mean_yaw_rate" in s:
                    row(f"Fig. 9 {label}, {name}: simulated vs the kinematic model for the achieved amplitudes "
                        f"(phase {s['phase'] * DEG_PER_RAD:+.1f} deg)", s["predicted_yaw_rate"] * DEG_PER_RAD, s["mean_yaw_rate"] * DEG_PER_RAD,
                        cmd, "deg/s")
        progress("Wings that feel the body: their damping, and the closed loop with quasi-steady wings")
        from . import _models
        from .calibrate import DAMPING

        coef = {v["name"]: v["start"] for v in _models.WingAeroStrokeAveraged.variables()}
        for name, load, motion, unit in DAMPING:
            ref = -2e-4 if name in ("dfx_dvx", "dfy_dvy", "dfz_dvz") else "-"  # the paper's b_w, the body's drag
            row(f"wings' damping d {load} / d {motion} at hover (reference: -b_w of the paper's eq. (8) where it "
                f"has one)", ref, coef[name], "wriggle calibrate", unit)
        for conf, name, inertia in (("defaults", "flight", False), ("defaults", "flight", True),
                                    ("flight-test", "flight-test", False), ("flight-test", "flight-test", True)):
            settings = [(INERTIA, 2)] if inertia else []
            what = " and the wings' inertial reaction" if inertia else ""
            for label, r in flight.turns(conf, aero="quasi-steady", stop_time=flight_stop, settings=settings).items():
                s = r.summary
                key = label.split()[0]
                # flight-test runs with its quasi-steady gains (wriggle.flight.system), which no one --swap gives
                cmd = "wriggle reproduce" if conf == "flight-test" else (
                    f"wriggle run {name} --swap wing_aero=WingAeroQuasiSteady --set controller.actuator=piezo "
                    f"--set controller.wriggle_phase={'-' if key == 'left' else ''}90deg"
                    + (f" --set {INERTIA}=included" if inertia else ""))
                if "mean_yaw_rate" in s:
                    row(f"Fig. 9 {label}, {name} with quasi-steady wings that feel the body{what}: mean yaw rate vs the "
                        f"kinematic model for its {s['roll_amplitude'] * DEG_PER_RAD:.2f} / "
                        f"{s['pitch_amplitude'] * DEG_PER_RAD:.2f} deg ({s['max_position_error'] * 1e3:.1f} mm from the "
                        f"start at most)", s["predicted_yaw_rate"] * DEG_PER_RAD, s["mean_yaw_rate"] * DEG_PER_RAD, cmd,
                        "deg/s")
                else:
                    row(f"Fig. 9 {label}, {name} with quasi-steady wings{what}: yaw accelerating from "
                        f"{s['yaw_rate_start'] * DEG_PER_RAD:.1f} to {s['yaw_rate_end'] * DEG_PER_RAD:.1f} deg/s", PAPER[key],
                        s["yaw_rate_end"] * DEG_PER_RAD, cmd, "deg/s")
    if want("fig10"):
        progress("Fig. 10: 12 left and 12 right turns with the disturbance torque (flight-test configuration)")
        f10 = fig10(out, stop_time=stop_time)
        for label, s in f10.items():
            row(f"Fig. 10 mean of 12 {label} turns (spread {s['std']:.1f} deg/s)", PAPER[label], s["mean"],
                "wriggle reproduce", "deg/s")
    if want("heading"):
        progress("Heading: a +90 deg step with the robot's own sensing, and flight-test's with cameras and a gyro")
        heading_rows(row, stop_time)
    sections = list(f7_lines) if want("fig7") else []
    if against is not None:
        from .report_against import section

        sections += section(against, {q: model_text(model, unit) for q, _, model, _, _, unit in rows}, causes)
    write_report(out / "report.md", rows, time.perf_counter() - t0, fig7=f7_findings(f7) if want("fig7") else None,
                 sections=sections, stop_time=stop_time, parts=parts, against=against, causes=causes)
    return rows


def model_text(model, unit):
    """A row's model value as the report's table writes it."""
    return f"{model:.3g} {unit}" if isinstance(model, (int, float)) and math.isfinite(model) else "n/a"


def heading_rows(row, stop_time=None):
    """The +90 deg heading step from hover against the goals of a flight with real sensing
    (settled within 5 deg in 2 s, under 10 deg of overshoot, under 10 mm from the hover point):
    the robot configuration (motion capture alone), and flight-test with cameras and a gyro
    (the catalogue's realistic sensing preset), whose resonance is set by a gain scale."""
    from . import heading
    from . import catalogue

    stop = 5.0 if stop_time is None else min(5.0, stop_time)  # `wriggle heading`'s step runs
    for conf, sensing, what, cmd in (
            ("robot", None, "heading-robot, motion capture alone", "wriggle heading --configuration robot --target 90"),
            ("flight-test", "realistic", "heading, cameras and a gyro", "wriggle heading --sensing realistic --target 90")):
        settings = catalogue.preset("sensing", sensing) if sensing else []
        r, s = heading.step_response(math.pi / 2, aero=None, stop_time=stop, settings=settings, configuration=conf)
        t_step = s.value("controller.wriggle_start_time")
        m = heading.metrics(r.time, r["rigid_body.yaw"], math.pi / 2, t_step, r["rigid_body.pos_x"],
                            r["rigid_body.pos_y"], s.value("rigid_body.pos0_x"), s.value("rigid_body.pos0_y"),
                            pos_z=r["rigid_body.pos_z"], z0=s.value("rigid_body.pos0_z"))
        settle = m.settling_time if math.isfinite(m.settling_time) else float("nan")
        if m.lost:
            row(f"Heading +90 deg step, {what}: LOST CONTROL (over {heading.LOST * 1e3:g} mm from the hover point; "
                f"no step figures)", "goal: hover", max(m.position_excursion, m.height_excursion) * 1e3, cmd, "mm")
        row(f"Heading +90 deg step, {what}: time to stay within 5 deg of the target, of a {stop:g} s run (n/a: not by "
            f"its end{', or lost' if m.lost else ''})", "goal: < 2 s", settle, cmd, "s")
        row(f"Heading +90 deg step, {what}: overshoot", "goal: < 10 deg", m.overshoot * DEG_PER_RAD, cmd, "deg")
        row(f"Heading +90 deg step, {what}: farthest from the hover point, horizontally", "goal: < 10 mm",
            m.position_excursion * 1e3, cmd, "mm")
        row(f"Heading +90 deg step, {what}: farthest from the hover height", "goal: < 10 mm",
            m.height_excursion * 1e3, cmd, "mm")


def f7_findings(records):
    """The Fig. 7 numbers the findings paragraph quotes: the coupled 15 deg run's yaw rate (deg/s),
    the deviations (deg) between which the wings' couple at hover changes sign and the largest
    distance (mm) of a paper-method run from its start."""
    from .hover import THRUST
    from .stroke_frequency import CURVE_DEVIATIONS

    oval = records.get(("coupled", 15.0), {})
    couples = [(th, records[("paper", th)].get("couple")) for th in CURVE_DEVIATIONS
               if records.get(("paper", th), {}).get("completed")]
    flips = [(a, b) for (a, ca), (b, cb) in zip(couples, couples[1:]) if ca * cb < 0]
    far = [v["max_distance"] for (m, _), v in records.items() if m == "paper" and v.get("completed")]
    # the inertia runs' trims against the paper-method ones at the same deviations (fraction of m g)
    gaps = [abs(v["settings"][THRUST] - records[("paper", th)]["settings"][THRUST]) for (m, th), v in records.items()
            if m == "inertia" and v.get("completed") and records.get(("paper", th), {}).get("completed")]
    return {"oval_rate": oval["yaw_rate"] * DEG_PER_RAD if oval.get("completed") else None, "flips": flips,
            "paper_distance": max(far) * 1e3 if far else None, "trim_gap": max(gaps) if gaps else None}


def write_report(path, rows, seconds, fig7=None, sections=(), stop_time=None, parts=None, against=None, causes=()):
    """report.md from the rows, then the ``sections`` lines; fig7: the numbers of f7_findings for
    the findings paragraph; stop_time: the cap every experiment ran under, if any; parts: the
    experiments run, if not all."""
    command = ("wriggle reproduce" + ("" if stop_time is None else f" --stop-time {stop_time:g}")
               + "".join(f" --part {p}" for p in parts or ())
               + ("" if against is None else f" --against {against}")
               + "".join(f" --cause {shlex.quote(f'{p}={c}')}" for p, c in causes))
    shortened = ([] if stop_time is None else
                 [f"**Shortened: every experiment ended by {stop_time:g} s** (`--stop-time`), so its windows are "
                  "shorter than the paper's and the numbers are a quick look, not the reproduction.", ""])
    lines = ["# Reproduction of Fuller, Whitney & Wood (2015)", "",
             f"Written by `{command}` in {seconds:.0f} s; every number below is from that run (0.1 ms steps). "
             "'ratio' is this model over the paper's value (or over the reference named in the row).", "",
             *shortened,
             *([] if parts is None else
               [f"**Partial: only {', '.join(PARTS[p] for p in parts)}** (`--part`); the other experiments did not run.",
                ""]),
             "| quantity | paper / reference | this model | ratio | command |", "|---|---|---|---|---|"]
    for q, paper, model, ratio, cmd, unit in rows:
        pv = f"{paper:.3g} {unit}" if isinstance(paper, (int, float)) else str(paper)
        mv = model_text(model, unit)
        rv = f"{ratio:.3f}" if ratio is not None else "-"
        lines.append(f"| {q} | {pv} | {mv} | {rv} | `{cmd}` |")
    from . import _models

    fig7 = fig7 or {}
    oval = f"{fig7['oval_rate']:+.1f} deg/s" if fig7.get("oval_rate") is not None else "n/a"
    flips = " and ".join(f"{a:g} and {b:g} deg" for a, b in fig7.get("flips", [])) or "nowhere in 0-20 deg"
    far = f"{fig7['paper_distance']:.2f} mm" if fig7.get("paper_distance") is not None else "n/a"
    gap = f"{fig7['trim_gap'] * 100:.1f} %" if fig7.get("trim_gap") is not None else "n/a"
    lines += ["", "Known gaps and findings (see the FMU READMEs and the issue notes): the hover amplitude is "
              f"{_models.calibration['Phi0'] * DEG_PER_RAD:.1f} deg (the robot's is larger: this quasi-steady model is "
              "stronger); the oval roll torque is nearly in phase with the pitch torque about the CM, not in "
              "quadrature (the Fig. 5 rows; fmus/wing_aero/README.md explains it), so less of it turns the body in "
              "Fig. 7. Fig. 7 runs at hover: started on the wingbeat's periodic motion, with the thrust trimmed, the "
              f"paper-method body stays within {far} of its start; there the body-axis yaw rate is "
              "the gyroscopic term of the 120 Hz rocking, and the wriggle-steering part is the heading's rate less "
              "it (the kinematic model's rows beside it). The paper's body model damps nothing about yaw, so with "
              "every wing torque on still-air wings the ovals spin the body (the 'every torque, no yaw damping' "
              "rows). With wings that feel the body the damping comes from the wings (the 'wings' damping' rows, "
              "against the paper's b_w): the flight systems then turn steadily at the kinematic rate with "
              "stroke-averaged wings, below it with quasi-steady wings (the wriggle's own stroke modulation makes a "
              "yaw torque against the turn), and at hover the oval stroke's own mean yaw couple turns the body at "
              f"{oval} at 15 deg deviation, more than the wriggle of Fig. 7; the couple is not monotonic in the "
              f"deviation and changes sign between {flips} (the hover curve below); near that change the turn is a "
              "small difference of large yaw torques, and these runs' rates are not converged in the step "
              "(fmus/wing_aero/README.md). The wings' inertial reaction "
              "(wing_aero.wing_inertia, left out by default; the rows 'with the wings' inertial reaction', whose "
              "mass feels the body while their aerodynamics stay still-air) is larger than their aerodynamic roll "
              "and pitch torques at 120 Hz: with it the Fig. 5 phase moves toward the paper's quadrature and the "
              "Fig. 7 body rocks by about 2 deg, as the paper's did, and its wriggle turns the body faster than the "
              f"paper's; its cycle mean is zero, so its hover trims are the paper method's within {gap} of the "
              "weight. The paper's feedback torque applied to the body (the rows 'the paper's -k_d w on the body') "
              "damps yaw as well, and the Fig. 7 turn is slower. Flight and flight-test are tuned without the "
              "wings' inertia. The Fuller-2014 "
              "attitude gains attenuate the 10 Hz setpoints, so the flight-test configuration lowers the rate gains "
              "(roll more than pitch) to give the robot's resonance; it is tuned for the stroke-averaged wings. The "
              "flight-robot configuration builds that resonance from the robot's own loop instead (the wings' mass, "
              "the piezo drive, motion capture alone with rates from its attitude, one rate gain for both axes): "
              "the Fig. 9 'flight-robot' rows, and the heading rows against the goals of a flight with that sensing.",
              *sections]
    write_text(path, "\n".join(lines) + "\n")
