"""The ``wriggle`` command line.

    wriggle kinematic [--out DIR]   the kinematic wriggle study of the paper's Fig. 3
    wriggle fmus                    the FMUs this installation ships, with their paths
    wriggle validate [FMU ...]      fmpy's validation of shipped FMUs (or given files)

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
    print(f"Kinematic wriggle study (paper Fig. 3) through the RigidBody FMU, {args.duration} s per run, "
          f"0.1 ms steps")
    t0 = time.perf_counter()
    rows = kinematic.study(out, duration=args.duration, engine=args.engine)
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


def _cmd_fmus(args):
    from . import available_fmus, fmu_path

    names = available_fmus()
    if not names:
        raise SystemExit("wriggle: no FMUs are installed; build the package with 'pip install .'")
    for name in names:
        print(f"{name:20s} {fmu_path(name)}")
    return 0


def _cmd_validate(args):
    from fmpy.validation import validate_fmu

    from . import available_fmus, fmu_path

    paths = [Path(p) for p in args.fmu] or [fmu_path(n) for n in available_fmus()]
    bad = 0
    for p in paths:
        if not p.is_file():
            raise FileNotFoundError(f"no FMU file {p}")
        problems = validate_fmu(str(p))
        print(f"{p.name}: {'no problems' if not problems else f'{len(problems)} problem(s)'}")
        for prob in problems:
            print(f"  {prob}")
        bad += bool(problems)
    return 1 if bad else 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="wriggle", description=__doc__.split("\n")[0])
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("kinematic", help="kinematic wriggle study (paper Sec. II, Fig. 3)")
    p.add_argument("--out", default="results/kinematic", help="output folder (default: %(default)s)")
    p.add_argument("--duration", type=float, default=0.5, help="simulated seconds per run (default: %(default)s)")
    p.add_argument("--engine", choices=["fmu", "model"], default="fmu",
                   help="fmu: the RigidBody FMU through fmpy; model: the same C++ class through wriggle._models")
    p.set_defaults(func=_cmd_kinematic)

    p = sub.add_parser("fmus", help="list the FMUs this installation ships")
    p.set_defaults(func=_cmd_fmus)

    p = sub.add_parser("validate", help="validate FMUs with fmpy")
    p.add_argument("fmu", nargs="*", help="FMU files (default: every shipped FMU)")
    p.set_defaults(func=_cmd_validate)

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
