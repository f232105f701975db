"""The paper's experiments as commands: ``flight`` (the headline), ``heading``, ``kinematic``,
``wingbeat``, ``reproduce`` and ``calibrate``. Each runs its experiment module and prints."""
from __future__ import annotations

import math
import time
from pathlib import Path

from wriggle.errors import WriggleError
from wriggle.orchestrator.units import DEG_PER_RAD, RAD_PER_DEG
from .common import SET_HELP, degrees, finite, parse_settings, stop_on_signals
from .. import catalogue


def cmd_kinematic(args):
    """wriggle kinematic: the kinematic study of Sec. II / Fig. 3."""
    from .. import kinematic

    out = Path(args.out)
    print(f"Kinematic wriggle study (paper Fig. 3): the kinematics system through the FMI master, {args.stop_time:g} s "
          f"per run, 0.1 ms steps")
    t0 = time.perf_counter()
    rows = kinematic.study(out, duration=args.stop_time)
    print()
    print(f"{'set':17s} {'case':9s} {'F':>5s} {'A_roll':>7s} {'A_pitch':>7s} {'delta':>6s} "
          f"{'yaw rate':>10s} {'2nd order':>10s} {'ratio':>7s}")
    print(f"{'':17s} {'':9s} {'(Hz)':>5s} {'(deg)':>7s} {'(deg)':>7s} {'(deg)':>6s} "
          f"{'(deg/s)':>10s} {'(deg/s)':>10s} {'':>7s}")
    for r in rows:
        ratio = "" if math.isnan(r["ratio"]) else f"{r['ratio']:7.4f}"
        print(f"{r['set']:17s} {r['case']:9s} {r['F_Hz']:5.0f} {r['A_roll_deg']:7.3f} {r['A_pitch_deg']:7.3f} "
              f"{r['delta_deg']:6.0f} {r['mean_yaw_rate_deg_s']:10.3f} {r['second_order_deg_s']:10.3f} {ratio:>7s}")
    print(f"\nwrote {out}/summary.csv, {out}/fig3_kinematics.png, {out}/fig3d_phase.png "
          f"and the time series ({time.perf_counter() - t0:.1f} s)")
    return 0


def cmd_wingbeat(args):
    """wriggle wingbeat: one wingbeat, flat and oval (Figs. 5-6)."""
    from .. import wingbeat
    from ..systems import shipped

    out = Path(args.out)
    print("Wingbeats at 120 Hz: the wingbeat system (controller in flapping mode at the hover amplitude, "
          "WingAeroQuasiSteady) through the FMI master at 0.1 ms")
    system = shipped("wingbeat")
    names = {v: k for k, v in system.components["wing_aero"].choices["wing_inertia"].items()}
    inertia = names[int(system.value("wing_aero.wing_inertia"))]
    print(f"torques: {'the aerodynamic loads alone' if inertia == 'left_out' else 'aerodynamic plus the inertial reaction'}"
          f" (wing_aero.wing_inertia = {inertia}; the reaction of the wings' mass is wing_aero.inertial_torque_*)")
    print(f"{'kinematics':22s} {'lift':>8s} {'peak psi':>9s} {'roll 1st':>9s} {'pitch 1st':>9s} {'roll-pitch':>10s} "
          f"{'of y F_z':>9s} {'at roots':>9s}")
    print(f"{'':22s} {'(mN)':>8s} {'(deg)':>9s} {'(uN m)':>9s} {'(uN m)':>9s} {'(deg)':>10s} {'(deg)':>9s} "
          f"{'(deg)':>9s}")
    for r in wingbeat.study(out, args.deviation, stop_time=args.stop_time):
        print(f"{r['label']:22s} {r['mean_lift_N'] * 1e3:8.4f} {r['peak_psi_rad'] / RAD_PER_DEG:9.2f} "
              f"{r['roll_first_harmonic_Nm'] * 1e6:9.3f} {r['pitch_first_harmonic_Nm'] * 1e6:9.3f} "
              f"{r['roll_minus_pitch_phase_deg']:10.1f} {r['roll_of_vertical_forces_minus_pitch_phase_deg']:9.1f} "
              f"{r['roll_about_roots_minus_pitch_phase_deg']:9.1f}")
    print("(roll-pitch: phase of the roll fundamental about the CM minus the pitch one; of y F_z: of the wings' "
          "vertical forces only; at roots: roll about the wing roots' midpoint, without the sideways force's "
          "moment root_z F_y)")
    print(f"\nwrote {out}/fig5_oval_*.png, {out}/fig6_flat.png and {out}/wingbeat_summary.csv")
    return 0


def cmd_calibrate(args):
    """wriggle calibrate: the wing calibration (calibrate.py)."""
    from .. import calibrate

    argv = ["--out", args.out] + (["--write-source", args.write_source] if args.write_source else [])
    return calibrate.main(argv)


def flight_table(res):
    """The table of a configuration's turns: yaw rate, amplitudes, phase, the kinematic
    prediction and the position error."""
    from ..flight import lost_control

    deg = DEG_PER_RAD
    print(f"{'turn':11s} {'yaw rate':>9s} {'roll amp':>9s} {'pitch amp':>9s} {'phase':>6s} {'kinematic':>10s} "
          f"{'ratio':>6s} {'max pos err':>11s}")
    print(f"{'':11s} {'(deg/s)':>9s} {'(deg)':>9s} {'(deg)':>9s} {'(deg)':>6s} {'(deg/s)':>10s} {'':>6s} {'(mm)':>11s}")
    for label, r in res.items():
        s = r.summary
        if "mean_yaw_rate" in s:
            rate = f"{s['mean_yaw_rate'] * deg:9.2f}"
            ratio = f"{s['mean_yaw_rate'] / s['predicted_yaw_rate']:6.3f}" if s.get("predicted_yaw_rate") else ""
        else:
            rate, ratio = f"{'spin-up':>9s}", ""
        amps = (f"{s['roll_amplitude'] * deg:9.2f} {s['pitch_amplitude'] * deg:9.2f} {s['phase'] * deg:6.1f} "
                f"{s['predicted_yaw_rate'] * deg:10.2f}") if "roll_amplitude" in s else f"{'':37s}"
        line = f"{label:11s} {rate} {amps} {ratio:>6s} {s.get('max_position_error', math.nan) * 1e3:11.2f}"
        if s.get("yaw_accelerating"):
            line += (f"  yaw accelerating: {s['yaw_rate_start'] * deg:+.1f} -> {s['yaw_rate_end'] * deg:+.1f} deg/s, "
                     f"no mean rate")
        if lost_control(r):
            line += "  lost control (over 0.1 m from the hover point)" if r.completed else f"  failed: {r.error}"
        print(line)


def cmd_flight(args):
    """wriggle flight: left and right turns of the flight-test and default configurations (Fig. 9)."""
    from .. import flight

    out = Path(args.out)
    wings = f"{args.aero} wings" if args.aero else "each configuration's own wings"
    print(f"Wriggle-steering flight: closed loop through the FMI master, {wings}, setpoints "
          f"{args.amplitude:g} deg at {args.frequency:g} Hz")
    t0 = time.perf_counter()
    kw = dict(aero=args.aero, F=args.frequency, amplitude=args.amplitude * RAD_PER_DEG,
              settings=parse_settings(args.set), stop_time=args.stop_time)
    configurations = ["flight-test", "defaults"] if args.configuration == "both" else [args.configuration]
    try:
        for conf in configurations:
            catalogue.select("flight", conf, args.aero)
    except ValueError as exc:
        raise WriggleError(f"--configuration {args.configuration} --aero {args.aero}: {exc}") from None
    for conf in configurations:
        variant = catalogue.select("flight", conf, args.aero)
        if variant.variant:
            print(f"{conf} with {args.aero} wings: the variant {variant.name} "
                  f"(parameter sets {', '.join(variant.parameters)})")
    done, wrote = flight.experiment(out, configurations, animate=args.animate, **kw)
    for s, res in done:
        print(f"\n{s.name}: {s.describe()}")
        flight_table(res)
    window = next(iter(done[-1][1].values())).summary.get("window")
    if window:
        print(f"(yaw rate: slope of yaw over t = {window[0]:g} .. {window[1]:g} s, whole wriggle cycles, reported when "
              f"yaw grows linearly; phase: pitch leads roll; kinematic: eq. (4) with the achieved roll and pitch "
              f"oscillations prescribed and omega_3 = 0; ratio: yaw rate / kinematic)")
    print("paper, flight tests: +131 deg/s left, -139 deg/s right, with about 20 deg roll and 10 deg pitch")
    name = done[0][0].name
    print(f"the same runs: wriggle run {name} --set controller.wriggle_phase=-90deg (left), =90deg (right)"
          + ("" if name != "flight-test" or args.aero != "quasi-steady" else " with the settings above"))
    print(f"\nwrote {', '.join(f'{out}/{w}' for w in wrote)} ({time.perf_counter() - t0:.1f} s)")
    return 0


def cmd_heading(args):
    """wriggle heading: step responses of the heading loop from hover, or a mission."""
    from .. import heading as hd

    settings = parse_settings(args.set)
    if args.sensing is not None:  # else the configuration's own (flight-test: ideal; robot: motion capture)
        settings = catalogue.preset("sensing", args.sensing) + settings
    stop_on_signals()
    s = hd.system(args.aero, settings, args.configuration)
    t_step = s.value("controller.wriggle_start_time")
    print(f"Heading regulation: the {s.name} system through the FMI master, heading loop on from "
          f"{t_step:g} s (hover before), full wriggle {s.value('controller.wriggle_roll_amplitude') * DEG_PER_RAD:g} / "
          f"{s.value('controller.wriggle_pitch_amplitude') * DEG_PER_RAD:g} deg at "
          f"{s.value('controller.wriggle_frequency'):g} Hz = {s.value('controller.heading_rate_max') * DEG_PER_RAD:.1f} deg/s")
    s, runs, rows, wrote = hd.experiment(args.out, targets=args.target or [90.0], schedule=args.schedule,
                                         aero=args.aero, settings=settings, stop_time=args.stop_time,
                                         animate=args.animate, configuration=args.configuration)
    print(f"{'from t':>7s} {'target':>7s} {'step':>7s} {'rise':>6s} {'10-90':>6s} {'settle':>7s} {'over':>6s} "
          f"{'error':>6s} {'excursion':>9s} {'height':>7s}")
    print(f"{'(s)':>7s} {'(deg)':>7s} {'(deg)':>7s} {'(s)':>6s} {'(s)':>6s} {'(s)':>7s} {'(deg)':>6s} {'(deg)':>6s} "
          f"{'(mm)':>9s} {'(mm)':>7s}")
    for row in rows:
        if row["lost"]:  # the body left the hover point: no figures of a step
            print(f"{row['time_s']:7.2f} {row['target_deg']:7.1f} {row['step_deg']:7.1f} {'lost control':>43s} "
                  f"{row['position_excursion_mm']:9.2f} {row['height_excursion_mm']:7.2f}")
            continue
        settle = "never" if math.isnan(row["settling_time_s"]) else f"{row['settling_time_s']:.3f}"
        print(f"{row['time_s']:7.2f} {row['target_deg']:7.1f} {row['step_deg']:7.1f} {row['rise_time_s']:6.3f} "
              f"{row['rise_10_90_s']:6.3f} {settle:>7s} {row['overshoot_deg']:6.2f} {row['steady_error_deg']:6.2f} "
              f"{row['position_excursion_mm']:9.2f} {row['height_excursion_mm']:7.2f}")
    print(f"(rise: from the step to 90 % of it; settle: to within {hd.SETTLE_BAND * DEG_PER_RAD:g} deg for good; "
          f"over: beyond the target; error: mean over the last 0.5 s; excursion: largest horizontal distance from "
          f"hover; height: largest distance from the hover height; lost control: over "
          f"{hd.LOST * 1e3:g} mm from hover, no step figures)")
    print(f"\nwrote {', '.join(str(w) for w in wrote)} and the time series")
    return 0


def cmd_reproduce(args):
    """wriggle reproduce: every experiment of the paper, its figures and report.md."""
    from .. import reproduce
    from .. import report_against as reproduce_against

    reproduce.check_stop_time(args.stop_time)
    parts = list(dict.fromkeys(args.part)) if args.part else None
    reproduce.check_parts(parts)
    out = Path(args.out)
    t0 = time.perf_counter()
    print(f"Reproducing the paper's experiments -> {out}" + (f" (only {', '.join(parts)})" if parts else ""))
    causes = reproduce_against.parse_causes(args.cause)
    if causes and args.against is None:
        raise WriggleError("--cause names the cause of rows that moved against an earlier report: give it --against "
                           "REPORT.md")
    if args.against is not None:
        reproduce_against.read_rows(args.against)  # a wrong file is refused before the runs
    reproduce.reproduce(out, progress=lambda m: print(f"  {m}", flush=True), stop_time=args.stop_time, parts=parts,
                        against=args.against, causes=causes)
    print(f"\n{(out / 'report.md').read_text()}")
    print(f"wrote {out}/report.md and the figures ({time.perf_counter() - t0:.0f} s)")
    return 0


def add(sub):
    """The paper's experiments, on the subparsers ``sub``."""
    p = sub.add_parser("reproduce", help="every experiment of the paper: figures and report.md")
    p.add_argument("--out", default="results/reproduce", help="output folder (default: %(default)s)")
    p.add_argument("--stop-time", type=finite, default=None,
                   help="end every experiment by this time in s at the latest (at least 2): a quick look, which "
                        "the report says it is (default: each experiment's own)")
    p.add_argument("--part", action="append", metavar="PART",
                   help="run only this experiment (repeat for several): fig3, fig5 (Figs. 5-6), fig7, fig8, fig9, "
                        "fig10 or heading; the report says which ran (default: all)")
    p.add_argument("--against", metavar="REPORT.md", default=None,
                   help="an earlier report.md: the report lists its rows that moved against it, there and here")
    p.add_argument("--cause", action="append", metavar="PATTERN=CAUSE",
                   help="with --against: the cause of the moved rows whose quantity contains PATTERN (repeat; the "
                        "first that matches names it)")
    p.set_defaults(func=cmd_reproduce)

    p = sub.add_parser("flight", help="left and right wriggle turns in closed-loop flight (paper Sec. V, Fig. 9)")
    p.add_argument("--out", default="results/flight", help="output folder (default: %(default)s)")
    p.add_argument("--aero", choices=catalogue.choices("flight", "aero"),
                   help="wing model; quasi-steady also switches the controller to the piezo actuator model "
                        "(default: the configuration's own, stroke-averaged but for robot)")
    p.add_argument("--frequency", type=finite, default=10.0, help="wriggle frequency F in Hz (default: %(default)s)")
    p.add_argument("--amplitude", type=degrees, default=10.0,
                   help="roll and pitch setpoint amplitude in deg, or with a unit (0.2rad) (default: %(default)s)")
    p.add_argument("--configuration", choices=["both", *catalogue.choices("flight", "configuration")], default="both",
                   help="flight-test: the shipped system flight-test (yaw damping and the resonant attitude loop "
                        "standing in for the paper's robot); defaults: the shipped system flight (Fuller 2014 "
                        "gains); robot: flight-robot (the paper's robot as it flew: motion capture alone, the "
                        "wings' mass, the piezo drive); both: flight-test and defaults (the default)")
    p.add_argument("--stop-time", type=finite, help="s: each turn's run ends here (default: the system's, 4.5)")
    p.add_argument("--set", action="append", metavar="INSTANCE.VAR=VALUE", help=SET_HELP)
    p.add_argument("--animate", action="store_true",
                   help="also write turn_<system>_left.gif: the first configuration's left turn, animated")
    p.set_defaults(func=cmd_flight)

    p = sub.add_parser("heading", help="heading regulation by wriggle: step responses or a mission of headings")
    p.add_argument("--target", type=degrees, action="append", metavar="DEG",
                   help="a heading step from hover, in deg (repeat for several; default 90)")
    p.add_argument("--schedule", metavar="FILE.csv",
                   help="a mission instead: CSV time,heading_deg (or time,yaw_setpoint in rad), held from each time")
    p.add_argument("--configuration", choices=catalogue.choices("heading", "configuration"), default="flight-test",
                   help="flight-test: the heading systems of the flight-test configuration; robot: heading-robot "
                        "(the paper's robot as it flew: motion capture alone, the wings' mass, the piezo drive) "
                        "(default %(default)s)")
    p.add_argument("--aero", choices=catalogue.choices("heading", "aero"),
                   help="wing model: the heading or the heading-quasi-steady system (default stroke-averaged; "
                        "robot: quasi-steady only)")
    p.add_argument("--sensing", choices=list(catalogue.PRESETS["sensing"]),
                   help="the controller reads the body's state (ideal), motion capture and a gyro with latency, "
                        "noise and bias drift (realistic), or motion capture alone, the rates from its attitude "
                        "(motion-capture); the catalogue's sensing presets (default: the "
                        "configuration's own, ideal for flight-test, motion-capture for robot)")
    p.add_argument("--stop-time", type=finite, help="s (default: 5 for steps, the schedule's last time + 3)")
    p.add_argument("--set", action="append", metavar="INSTANCE.VAR=VALUE", help=SET_HELP)
    p.add_argument("--out", default="results/heading", help="output folder (default: %(default)s)")
    p.add_argument("--animate", action="store_true", help="also write heading.gif: the first run, animated")
    p.set_defaults(func=cmd_heading)

    p = sub.add_parser("kinematic", help="kinematic wriggle study (paper Sec. II, Fig. 3)")
    p.add_argument("--out", default="results/kinematic", help="output folder (default: %(default)s)")
    p.add_argument("--stop-time", type=finite, default=0.5,
                   help="s: simulated time per run, whole wriggle cycles (default: %(default)s)")
    p.set_defaults(func=cmd_kinematic)

    p = sub.add_parser("wingbeat", help="one wingbeat of flat and oval kinematics (paper Figs. 5-6)")
    p.add_argument("--out", default="results/wingbeat", help="output folder (default: %(default)s)")
    p.add_argument("--deviation", type=finite, nargs="+", default=[0.0, 7.5, 15.0],
                   help="stroke deviation amplitudes in deg (default: 0 7.5 15)")
    p.add_argument("--stop-time", type=finite,
                   help="s: each run's length; its last 3 wingbeats are averaged (default: 12 wingbeats, 0.1 s)")
    p.set_defaults(func=cmd_wingbeat)

    p = sub.add_parser("calibrate", help="calibrate the wing models: the fit, its header and report in --out")
    p.add_argument("--out", default="results/calibration",
                   help="output folder for calibration.hpp and calibration.md (default: %(default)s)")
    p.add_argument("--write-source", metavar="FOLDER",
                   help="also replace the calibration in a source tree's wing_aero folder (fmus/wing_aero); then "
                        "rebuild the package")
    p.set_defaults(func=cmd_calibrate)
