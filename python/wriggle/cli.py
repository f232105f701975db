"""The ``wriggle`` command line.

    wriggle flight [--out DIR]      the headline: left and right wriggle turns in closed-loop flight (Fig. 9)
    wriggle kinematic [--out DIR]   the kinematic wriggle study of the paper's Fig. 3
    wriggle wingbeat [--out DIR]    one wingbeat, flat and oval, through the wing models (Figs. 5-6)
    wriggle calibrate               hinge stiffness, Phi_0 and the eq. (6) fit (writes calibration.hpp)
    wriggle fmus                    the FMUs this installation ships, with their paths
    wriggle run SYSTEM [options]    run a system (kinematics, wingbeat, stroke-frequency, stroke-averaged,
                                    flight, flight-test, or an .ssd/.ssp) through the FMI master, CSV out
    wriggle info|validate|export|crosscheck SYSTEM, wriggle plot CSV   (see wriggle CMD --help)

Errors are one line on stderr and a non-zero exit; ``--debug`` shows the traceback.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path


def _cmd_kinematic(args):
    from . import kinematic

    out = Path(args.out)
    print(f"Kinematic wriggle study (paper Fig. 3): the kinematics system through the FMI master, {args.duration} s "
          f"per run, 0.1 ms steps")
    t0 = time.perf_counter()
    rows = kinematic.study(out, duration=args.duration)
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


def _cmd_wingbeat(args):
    from . import wingbeat

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    deg = math.pi / 180
    beats = {}
    print(f"Wingbeats at 120 Hz: the wingbeat system (controller in flapping mode at the hover amplitude, "
          f"WingAeroQuasiSteady) through the FMI master at 0.1 ms")
    print(f"{'kinematics':22s} {'lift':>8s} {'peak psi':>9s} {'roll 1st':>9s} {'pitch 1st':>9s} {'roll-pitch':>10s} "
          f"{'of y F_z':>9s}")
    print(f"{'':22s} {'(mN)':>8s} {'(deg)':>9s} {'(uN m)':>9s} {'(uN m)':>9s} {'(deg)':>10s} {'(deg)':>9s}")
    rows = []
    for Th in args.deviation:
        label = "flat" if Th == 0 else f"oval, deviation {Th:g} deg"
        b = wingbeat.through_master(Th * deg)
        Phi0 = float(b.series["Phi"][-1])
        beats[label] = b
        r, p, rl = (b.first_harmonic(n) for n in ("torque_x", "torque_y", "torque_x_lift"))
        d = wingbeat.phase_difference_deg(r, p) if abs(r) > 1e-12 else float("nan")
        dl = wingbeat.phase_difference_deg(rl, p) if abs(rl) > 1e-12 else float("nan")
        rows.append((Th, b.mean("lift"), b.peak("psi_left"), abs(r), abs(p), d, dl))
        print(f"{label:22s} {b.mean('lift') * 1e3:8.4f} {b.peak('psi_left') / deg:9.2f} {abs(r) * 1e6:9.3f} "
              f"{abs(p) * 1e6:9.3f} {d:10.1f} {dl:9.1f}")
    with open(out / "wingbeat_summary.csv", "w") as f:
        f.write("deviation_deg,mean_lift_N,peak_psi_rad,roll_first_harmonic_Nm,pitch_first_harmonic_Nm,"
                "roll_minus_pitch_phase_deg,roll_of_vertical_forces_minus_pitch_phase_deg\n")
        for row in rows:
            f.write(",".join(repr(float(x)) for x in row) + "\n")
    for label, b in beats.items():
        name = "fig6_flat" if label == "flat" else f"fig5_oval_{label.split()[-2]}deg"
        wingbeat.plot_wingbeats({label: b}, out / f"{name}.png",
                                f"One wingbeat at Phi_0 = {Phi0 / deg:.1f} deg, 120 Hz: {label}")
    print(f"\nwrote {out}/fig5_oval_*.png, {out}/fig6_flat.png and {out}/wingbeat_summary.csv")
    return 0


def _cmd_calibrate(args):
    from . import calibrate

    return calibrate.main(["--source", args.source])


def _flight_table(res):
    deg = 180 / math.pi
    print(f"{'turn':11s} {'yaw rate':>9s} {'roll amp':>9s} {'pitch amp':>9s} {'phase':>6s} {'kinematic':>10s} "
          f"{'ratio':>6s} {'max pos err':>11s}")
    print(f"{'':11s} {'(deg/s)':>9s} {'(deg)':>9s} {'(deg)':>9s} {'(deg)':>6s} {'(deg/s)':>10s} {'':>6s} {'(mm)':>11s}")
    from .flight import lost_control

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


def _cmd_flight(args):
    from . import flight
    from .orchestrator.cli import parse_settings

    out = Path(args.out)
    settings = parse_settings(args.set)
    print(f"Wriggle-steering flight: closed loop through the FMI master, {args.aero} wings, setpoints "
          f"{args.amplitude:g} deg at {args.frequency:g} Hz")
    t0 = time.perf_counter()
    kw = dict(aero=args.aero, F=args.frequency, amplitude=args.amplitude * math.pi / 180, settings=settings)
    configurations = ["flight-test", "defaults"] if args.configuration == "both" else [args.configuration]
    if "flight-test" in configurations and args.aero != "stroke-averaged":
        print("warning: the flight-test configuration was tuned with the stroke-averaged wings")
    wrote = []
    window = None
    for conf in configurations:
        s = flight.system(conf, **kw)
        print(f"\n{s.name}: {s.description}")
        res = flight.turns(conf, out, **kw)
        _flight_table(res)
        window = next(iter(res.values())).summary.get("window")
        stem = s.name.replace("-", "_")
        wrote += [f"fig9_{stem}.png", f"{stem}_left.csv", f"{stem}_right.csv"]
    if window:
        print(f"(yaw rate: slope of yaw over t = {window[0]:g} .. {window[1]:g} s, whole wriggle cycles, reported when "
              f"yaw grows linearly; phase: pitch leads roll; kinematic: eq. (4) with the achieved roll and pitch "
              f"oscillations prescribed and omega_3 = 0; ratio: yaw rate / kinematic)")
    print("paper, flight tests: +131 deg/s left, -139 deg/s right, with about 20 deg roll and 10 deg pitch")
    print(f"the same runs: wriggle run flight-test --set controller.wriggle_phase=-1.5708 (left), =1.5708 (right)")
    print(f"\nwrote {', '.join(f'{out}/{w}' for w in wrote)} ({time.perf_counter() - t0:.1f} s)")
    return 0


def _cmd_reproduce(args):
    from . import reproduce

    out = Path(args.out)
    t0 = time.perf_counter()
    print(f"Reproducing the paper's experiments -> {out}")
    reproduce.reproduce(out, progress=lambda m: print(f"  {m}", flush=True))
    print(f"\n{(out / 'report.md').read_text()}")
    print(f"wrote {out}/report.md and the figures ({time.perf_counter() - t0:.0f} s)")
    return 0


def _cmd_fmus(args):
    from . import available_fmus, fmu_path

    names = available_fmus()
    if not names:
        raise SystemExit("wriggle: no FMUs are installed; build the package with 'pip install .'")
    for name in names:
        print(f"{name:20s} {fmu_path(name)}")
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="wriggle", description=__doc__.split("\n")[0])
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("reproduce", help="every experiment of the paper: figures and report.md")
    p.add_argument("--out", default="results/reproduce", help="output folder (default: %(default)s)")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("flight", help="left and right wriggle turns in closed-loop flight (paper Sec. V, Fig. 9)")
    p.add_argument("--out", default="results/flight", help="output folder (default: %(default)s)")
    p.add_argument("--aero", choices=["stroke-averaged", "quasi-steady"], default="stroke-averaged",
                   help="wing model; quasi-steady also switches the controller to the piezo actuator model")
    p.add_argument("--frequency", type=float, default=10.0, help="wriggle frequency F in Hz (default: %(default)s)")
    p.add_argument("--amplitude", type=float, default=10.0,
                   help="roll and pitch setpoint amplitude in deg (default: %(default)s)")
    p.add_argument("--configuration", choices=["both", "flight-test", "defaults"], default="both",
                   help="flight-test: the shipped system flight-test (yaw damping and the resonant attitude loop "
                        "standing in for the paper's robot); defaults: the shipped system flight (Fuller 2014 "
                        "gains); default: both")
    p.add_argument("--set", action="append", metavar="INSTANCE.VAR=VALUE",
                   help="set a parameter of the system, as in wriggle run")
    p.set_defaults(func=_cmd_flight)

    p = sub.add_parser("kinematic", help="kinematic wriggle study (paper Sec. II, Fig. 3)")
    p.add_argument("--out", default="results/kinematic", help="output folder (default: %(default)s)")
    p.add_argument("--duration", type=float, default=0.5, help="simulated seconds per run (default: %(default)s)")
    p.set_defaults(func=_cmd_kinematic)

    p = sub.add_parser("wingbeat", help="one wingbeat of flat and oval kinematics (paper Figs. 5-6)")
    p.add_argument("--out", default="results/wingbeat", help="output folder (default: %(default)s)")
    p.add_argument("--deviation", type=float, nargs="+", default=[0.0, 7.5, 15.0],
                   help="stroke deviation amplitudes in deg (default: 0 7.5 15)")
    p.set_defaults(func=_cmd_wingbeat)

    p = sub.add_parser("calibrate", help="calibrate the wing models (writes fmus/wing_aero/calibration.hpp)")
    p.add_argument("--source", default="fmus/wing_aero", help="the wing_aero source folder (default: %(default)s)")
    p.set_defaults(func=_cmd_calibrate)

    p = sub.add_parser("fmus", help="list the FMUs this installation ships")
    p.set_defaults(func=_cmd_fmus)

    from .orchestrator.cli import add_commands

    add_commands(sub)

    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print("wriggle: interrupted", file=sys.stderr)
        return 130
    except SystemExit:
        raise
    except Exception as exc:  # one line for the user, the traceback only with --debug
        if args.debug:
            raise
        print(f"wriggle: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
