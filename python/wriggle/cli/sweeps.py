"""Commands of many runs: ``sweep`` (grids and seeds of any system) and ``study`` (the
shipped studies)."""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from wriggle.errors import WriggleError
from wriggle.orchestrator.units import DEG_PER_RAD
from .common import (METRIC_HELP, STEP_HELP, system_help, apply_options, default_out, degrees, exit_code, finite, inputs_of,
                     output_file, resolve, stop_on_signals, system_options)

MAX_RUNS = 100_000  # runs per sweep unless --max-runs says more


def cmd_sweep(args):
    """wriggle sweep: grids and seeds, one run each, one summary CSV and a figure."""
    from .. import sweep_rows
    from wriggle.orchestrator import sweep as sw

    if args.seeds is not None and args.seeds < 1:
        raise WriggleError(f"--seeds {args.seeds}: give at least 1 seed (leave it out for no seed axis)")
    system = apply_options(resolve(args.system), args)
    system.check()
    sw.check_workers(args.workers)
    grids = [sw.parse_grid(g, system, max_values=args.max_runs) for g in args.grid or []]
    seen = set()
    for key, values in grids:
        if key in seen:
            raise WriggleError(f"--grid {key} is given twice; give each swept variable once, with all its values")
        seen.add(key)
        system.set(key, values[0])  # checks the name and the type now, not on the workers
    seed_key = args.seed_parameter or sweep_rows.SEED_PARAMETER
    if args.seeds and args.seed_parameter is None and "rigid_body" not in system.components:
        raise WriggleError("--seeds needs a rigid_body component (its disturbance_seed), or --seed-parameter "
                           "INSTANCE.VAR naming the parameter that seeds this system's randomness")
    if args.seeds:
        system.variant().set(seed_key, 1)  # (checks the name and that it takes an integer, now)
    if args.seeds and seed_key in seen:
        raise WriggleError(f"--seeds and --grid {seed_key} both set the seed; use one of them")
    npoints = math.prod(len(v) for _, v in grids) * (args.seeds or 1)
    if npoints > args.max_runs:
        raise WriggleError(f"the grid has {npoints} runs, more than {args.max_runs}; --max-runs {npoints} "
                          f"runs it anyway")
    out = output_file(Path(args.out) if args.out else default_out("sweep_{}.csv", system), inputs_of(system),
                      suffixes=(".csv",))
    sweep = sweep_rows.sweep(system, grids=grids, seeds=args.seeds or 0, stop_time=args.stop_time, step=args.step,
                             metrics=args.metric or [], seed_key=seed_key)
    if not sweep.columns:
        raise WriggleError(f"{system.name} does not wriggle, and no --metric says what to measure: give one or more, "
                           f"e.g. --metric rms:<instance>.<variable>@T0:T1")
    engine = "dask" if args.dask else ("serial" if args.workers == 1 else "pool")
    keys = [k for k, _ in grids] + ([seed_key] if args.seeds else [])
    print(f"sweep of {system.name}: {npoints} runs on {engine}"
          + (f" ({args.dask})" if args.dask else f" ({args.workers or 'all'} workers)"), flush=True)
    stop_on_signals()
    t0 = time.perf_counter()
    try:
        rows = sw.run_to_csv(sweep, out, keys, resume=args.resume, engine=engine, workers=args.workers,
                             dask=args.dask, progress=not args.quiet)
    except sw.Interrupted as exc:
        left = exc.total - exc.finished
        print(f"wriggle: sweep {exc.reason}: {exc.finished} of {exc.total} runs finished"
              + (f" (and {exc.resumed} from before)" if exc.resumed else "")
              + f"; their rows are in {exc.partial}; the same command with --resume runs the other {left}",
              file=sys.stderr)
        return exit_code(exc.reason)
    from .. import figures

    wriggle = sweep.task.wriggle
    named = [m for m in sweep.columns if m not in sweep_rows.SUMMARY]
    figures.sweep_figure(rows, keys, out.with_suffix(".png"), axis=figures.sweep_axes(system, keys),
                         quantity="mean_yaw_rate_deg_s" if wriggle else named[0],
                         second="max_position_error_mm" if wriggle else (named[1] if len(named) > 1 else None),
                         seed_key=seed_key,
                         title=f"wriggle sweep of {system.name}" + (f", {args.seeds} seeds per point" if args.seeds else ""))
    failed = [r for r in rows if r["status"] != "ok"]
    print(f"{npoints} runs in {time.perf_counter() - t0:.1f} s, {len(failed)} failed -> {out}, {out.with_suffix('.png')}")
    for r in failed[:5]:
        print(f"  failed: {', '.join(f'{k}={r[k]:g}' for k in keys)}: {r['error']}")
    if failed and len(failed) == len(rows):
        print(f"wriggle: error: every run of the sweep failed; the first: {failed[0]['error']}", file=sys.stderr)
        return 1
    return 0


def cmd_study(args):
    """wriggle study: the shipped studies (phase, frequency, amplitude, heading)."""
    from .. import studies

    out = Path(args.out or f"results/study_{args.name}")
    metrics = args.metric or []
    print(f"study {args.name} -> {out}", flush=True)
    stop_on_signals()
    if args.name == "frequency":
        res = studies.frequency(out, amplitude=args.amplitude / DEG_PER_RAD, max_position_error=args.max_position_error,
                                workers=args.workers, progress=not args.quiet, metrics=metrics)
        print(f"{'F (Hz)':>7s} {'yaw rate (deg/s)':>17s} {'position error (mm)':>20s}")
        for f, y, e, acc in zip(res["frequencies"], res["yaw_rates_deg_s"], res["position_errors_mm"],
                                res["accelerating"]):
            print(f"{f:7g} {y:17.2f} {e:20.2f}" + ("  yaw accelerating: the rate at the window's end" if acc else ""))
        rec = res["recommended"]
        if rec:
            print(f"recommended for |setpoints| = {args.amplitude:g} deg and a position error within "
                  f"{args.max_position_error:g} mm: wriggle_frequency = {rec['wriggle_frequency']:g} Hz "
                  f"({rec['yaw_rate_deg_s']:.1f} deg/s, {rec['position_error_mm']:.1f} mm)")
        else:
            print(f"no frequency keeps the position error within {args.max_position_error:g} mm")
    elif args.name == "heading":
        sensing = ("ideal", "realistic") if args.sensing == "both" else (args.sensing,)
        res = studies.heading(out, seeds=args.seeds or 8, workers=args.workers, dask=args.dask,
                              progress=not args.quiet, sensing=sensing, metrics=metrics)
        print(f"{'sensing':>9s} {'std':>6s} {'tau':>5s} {'runs':>4s} {'hold':>5s} {'lost':>5s} {'max err':>8s} "
              f"{'rms err':>13s} {'open-loop turn':>16s}")
        print(f"{'':>9s} {'(nN m)':>6s} {'(s)':>5s} {'':>4s} {'':>5s} {'':>5s} {'(deg)':>8s} {'(deg)':>13s} "
              f"{'(deg, 0.5-5 s)':>16s}")
        for t in res["table"]:
            print(f"{t['sensing']:>9s} {t['std_Nm'] * 1e9:6g} {t['tau_s']:5g} {t['runs']:4d} {t['hold_fraction']:5.2f} "
                  f"{t['lost_fraction']:5.2f} {t['max_error_deg_median']:8.2f} {t['rms_error_deg_mean']:6.2f} +- "
                  f"{t['rms_error_deg_sd']:4.2f} {t['open_loop_turn_deg_mean']:8.1f} +- {t['open_loop_turn_deg_sd']:5.1f}")
        print(f"(hold: fraction of runs within +-{studies.HOLD_LIMIT:g} deg of the +90 deg step from 3 s; lost: "
              f"fraction whose centre of mass went more than {studies.LOST_LIMIT:g} mm from its start, whose heading "
              f"errors are those of a robot that lost its hover; max err: median over seeds of the largest error from "
              f"3 s; rms err: mean +- sd over seeds; realistic sensing: the catalogue's realistic preset)")
        for (kind, tau), sd in res["largest_rejected"].items():
            print(f"{kind} sensing, tau = {tau:g} s: largest disturbance held by 90 % of runs: "
                  + ("none on this grid" if sd is None else f"{sd * 1e9:g} nN m"))
        for kind, e in res["calm_rms_error_deg"].items():
            print(f"{kind} sensing without disturbance: rms heading error {e:.2f} deg after settling")
        if res["latency"]:
            print(f"\nrealistic sensing without disturbance, by motion-capture latency ({studies.LATENCY_SEEDS} noise "
                  f"seeds each):")
            print(f"{'latency':>8s} {'hold':>5s} {'rms err':>8s} {'position err':>13s}")
            print(f"{'(ms)':>8s} {'':>5s} {'(deg)':>8s} {'(mm)':>13s}")
            for t in res["latency"]:
                print(f"{t['latency_s'] * 1e3:8.2f} {t['hold_fraction']:5.2f} {t['rms_error_deg_mean']:8.2f} "
                      f"{t['max_position_error_mm_mean']:13.2f}")
    elif args.name == "phase":
        res = studies.phase(out, workers=args.workers, progress=not args.quiet, metrics=metrics)
        print(f"yaw rate = {res['amplitude_deg_s']:.3f} sin(delta) deg/s; largest deviation "
              f"{100 * res['worst_relative_deviation']:.3f} % of the amplitude")
    else:
        res = studies.amplitude(out, workers=args.workers, progress=not args.quiet, metrics=metrics)
        print(f"{res['runs']} runs, {res['failed']} failed")
    if args.name == "heading":
        print(f"wrote {out}/heading_closed_<sensing>.csv, {out}/heading_open_loop.csv, {out}/heading_table.csv "
              f"and {out}/heading.png")
    else:
        print(f"wrote {out}/{args.name}.csv and {out}/{args.name}.png")
    return 0


def add(sub):
    """The commands of many runs, on the subparsers ``sub``."""
    p = sub.add_parser("sweep", help="parameter grids x random seeds, each a full run, one summary CSV")
    p.add_argument("system", help=system_help())
    system_options(p)
    p.add_argument("--grid", action="append", metavar="INSTANCE.VAR=V1,V2|START:STOP:COUNT",
                   help="a swept axis (repeat for a Cartesian product); values may carry a unit: "
                        "controller.wriggle_phase=-90deg,90deg or =0deg:180deg:7")
    p.add_argument("--seeds", type=int, help="random seeds 1..N per point (N >= 1) of the disturbance torque, or of "
                                             "--seed-parameter")
    p.add_argument("--seed-parameter", metavar="INSTANCE.VAR",
                   help="the integer parameter that --seeds sets (default: rigid_body.disturbance_seed)")
    p.add_argument("--metric", action="append", metavar="METRIC",
                   help=METRIC_HELP + "; each is a column of the CSV (a wriggling "
                        "system's runs report the wriggle summary too)")
    p.add_argument("--stop-time", type=finite, help="s (default: the system's)")
    p.add_argument("--step", type=finite, help=STEP_HELP)
    p.add_argument("--workers", type=int, help="processes (default: all cores; 1: serial)")
    p.add_argument("--dask", metavar="SCHEDULER", help="run on a Dask cluster at SCHEDULER, or 'local' for a LocalCluster")
    p.add_argument("--out", help="summary CSV (default: results/sweep_<system>.csv); rows stream to "
                                 "<stem>.partial.csv as runs finish")
    p.add_argument("--resume", action="store_true",
                   help="keep the rows already in the partial (or finished) CSV and run only the other points")
    p.add_argument("--max-runs", type=int, default=MAX_RUNS,
                   help="refuse a grid of more runs than this (default %(default)s)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("study", help="the shipped studies: phase, frequency (with a recommendation), amplitude, "
                                     "heading (regulation against the tether disturbance)")
    p.add_argument("name", choices=["phase", "frequency", "amplitude", "heading"],
                   help="phase: yaw rate against the wriggle phase (kinematic); frequency: closed-loop yaw rate and "
                        "position error against F; amplitude: yaw rate over roll x pitch amplitudes; heading: "
                        "heading regulation against the tether disturbance, ideal and realistic sensing")
    p.add_argument("--seeds", type=int, help="heading study: seeds per grid point (default 8)")
    p.add_argument("--metric", action="append", metavar="METRIC",
                   help="a column added to the study's CSVs, as sweep's --metric (e.g. rms:rigid_body.roll@1:2)")
    p.add_argument("--dask", metavar="SCHEDULER", help="heading study: run on a Dask cluster, or 'local'")
    p.add_argument("--sensing", choices=["ideal", "realistic", "both"], default="both",
                   help="heading study: the controller's sensing (default %(default)s)")
    p.add_argument("--amplitude", type=degrees, default=10.0,
                   help="frequency study: setpoint amplitude in deg (default: %(default)s)")
    p.add_argument("--max-position-error", type=finite, default=10.0,
                   help="frequency study: tolerated position error in mm (default %(default)s)")
    p.add_argument("--workers", type=int, help="processes (default: all cores; 1: serial)")
    p.add_argument("--out", help="output folder (default: results/study_<name>)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_study)
