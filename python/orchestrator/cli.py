"""The orchestrator's commands of the ``wriggle`` CLI: run, info, validate, plot, export,
crosscheck, sweep, study. A SYSTEM is a shipped name (kinematics, wingbeat, stroke-frequency,
stroke-averaged, flight, flight-test) or a path to an .ssd or .ssp file."""
from __future__ import annotations

import math
import sys
from pathlib import Path

from .system import SHIPPED, SystemError, shipped

DEG = 180 / math.pi


def resolve(spec):
    from .ssp import load

    if spec in SHIPPED:
        return shipped(spec)
    p = Path(spec)
    if p.suffix.lower() in (".ssd", ".ssp") or p.exists():
        return load(p)
    raise SystemError(f"{spec!r} is neither a shipped system ({', '.join(SHIPPED)}) nor an .ssd/.ssp file")


def _apply_options(system, args):
    for item in getattr(args, "swap", None) or []:
        inst, sep, path = item.partition("=")
        if not sep or not inst or not path:
            raise SystemError(f"--swap {item!r}: expected <instance>=<path to FMU>")
        if not Path(path).is_file():
            raise SystemError(f"--swap {item!r}: FMU file not found: {path}")
        dropped = system.swap(inst, path)
        if dropped:
            print(f"note: {inst}: the new FMU lacks the parameters {', '.join(dropped)}; they were dropped",
                  file=sys.stderr)
    for key, value in parse_settings(getattr(args, "set", None)):
        system.set(key, value)
    return system


def parse_settings(items):
    """--set items as [(key, value text)]."""
    out = []
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep:
            raise SystemError(f"--set {item!r}: expected <instance>.<variable>=<value>")
        out.append((key.strip(), value.strip()))
    return out


def _variables(args):
    if not getattr(args, "variables", None):
        return None
    return [v.strip() for v in args.variables.split(",") if v.strip()]


def cmd_run(args):
    import signal

    from .master import StopRequest, run

    def stop(signum, frame):
        StopRequest.request(f"interrupted by {signal.Signals(signum).name}")

    StopRequest.clear()
    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)

    system = _apply_options(resolve(args.system), args)
    out = Path(args.out or f"results/{system.name}.csv")
    kw = dict(step=args.step, stop_time=args.stop_time, start_time=args.start_time, output_interval=args.output_interval,
              variables=_variables(args), algorithm=args.algorithm, engine=args.engine)
    res = run(system, csv=out, keep=False, progress=None if not args.quiet else False, **kw)
    print(f"{system.name}: {res.steps} steps of {args.step or system.step:g} s in {res.wall_time:.2f} s, "
          f"{res.rows} rows -> {out}")
    from .analysis import describe

    for line in describe(res.summary):
        print(f"  {line}")
    if not res.completed:
        print(f"wriggle: error: run stopped: {res.error}; {res.rows} rows up to there are in {out}", file=sys.stderr)
        if res.error.startswith("interrupted by SIGTERM"):
            return 143
        return 130 if res.error.startswith("interrupted") else 1
    return 0


def cmd_info(args):
    from .master import execution_order

    system = _apply_options(resolve(args.system), args)
    system.check()
    print(f"system {system.name}: {system.description}")
    print(f"  default experiment: {system.start_time:g} .. {system.stop_time:g} s, step {system.step:g} s")
    print(f"  step order (direct feedthrough first): {' -> '.join(execution_order(system))}")
    for c in system.components.values():
        md = c.md
        print(f"\ncomponent {c.name}: {c.fmu.name} ({md.modelName} {md.version or ''}, GUID {md.guid})")
        ins, outs = c.ports("input"), c.ports("output")
        print(f"  inputs ({len(ins)}): {', '.join(ins)}")
        print(f"  outputs ({len(outs)}): {', '.join(outs)}")
        params = system.parameters.get(c.name) or {}
        if params:
            print("  parameters set: " + ", ".join(f"{k}={v!r}" for k, v in params.items()))
    print(f"\nconnections ({len(system.connections)}):")
    for k in system.connections:
        print(f"  {k}")
    if system.derived:
        from .system import DERIVATIONS

        print("\nderived values (recomputed when a source is set; a target set by --set is pinned):")
        for name in system.derived:
            d = DERIVATIONS[name]
            print(f"  {name}: {', '.join(d.targets)} from {', '.join(d.sources)}")
        if system.pinned:
            print(f"  pinned: {', '.join(sorted(system.pinned))}")
    return 0


def cmd_validate(args):
    from fmpy.validation import validate_fmu

    paths = []
    for spec in args.target:
        if spec.lower().endswith(".fmu"):
            if not Path(spec).is_file():
                raise SystemError(f"FMU file not found: {spec}")
            paths.append(Path(spec))
        else:
            system = resolve(spec)
            system.check()
            paths += [c.fmu for c in system.components.values()]
    if not args.target:
        from wriggle import available_fmus, fmu_path

        paths = [fmu_path(n) for n in available_fmus()]
    bad = 0
    for p in dict.fromkeys(paths):
        problems = validate_fmu(str(p))
        print(f"{p.name}: {'no problems' if not problems else f'{len(problems)} problem(s)'}")
        for prob in problems:
            print(f"  {prob}")
        bad += bool(problems)
    return 1 if bad else 0


def cmd_plot(args):
    import numpy as np

    csv = Path(args.csv)
    if not csv.is_file():
        raise SystemError(f"results file not found: {csv}")
    with open(csv) as f:
        header = f.readline().strip().split(",")
    if not header or header[0] != "time":
        raise SystemError(f"{csv}: the first column must be 'time' (a wriggle results CSV)")
    data = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
    names = _variables(args) or [h for h in header[1:] if h.startswith("rigid_body.")][:6] or header[1:7]
    missing = [n for n in names if n not in header]
    if missing:
        raise SystemError(f"{csv} has no column(s) {', '.join(missing)}; it has: {', '.join(header[1:])}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(names), 1, figsize=(9, 1.9 * len(names) + 0.8), sharex=True, squeeze=False,
                             constrained_layout=True)
    for ax, name in zip(axes[:, 0], names):
        y = data[:, header.index(name)]
        unit = _unit_label(name)
        if unit == "deg":
            y = y * DEG
        ax.plot(data[:, 0], y)
        ax.set_ylabel(f"{name}\n({unit})" if unit else name, fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle(csv.name)
    out = Path(args.out or csv.with_suffix(".png"))
    fig.savefig(out, dpi=110)
    plt.close(fig)
    print(f"wrote {out}")
    return 0


def _unit_label(name):
    var = name.split(".")[-1]
    if var in ("roll", "pitch", "yaw") or var.startswith(("phi_", "theta_", "psi_", "Phi")):
        return "deg"
    if var.startswith(("pos_",)):
        return "m"
    if var.startswith(("vel_",)):
        return "m/s"
    if var.startswith("omega_"):
        return "rad/s"
    if var.startswith("torque"):
        return "N m"
    if var.startswith(("force", "lift", "thrust")):
        return "N"
    return ""


def cmd_export(args):
    from .ssp import write_ssd, write_ssp

    system = _apply_options(resolve(args.system), args)
    out = Path(args.out)
    if out.suffix.lower() == ".ssd":
        write_ssd(system, out, fmu_dir=out.parent / "resources")
    elif out.suffix.lower() == ".ssp":
        write_ssp(system, out)
    else:
        raise SystemError(f"{out}: the output must end in .ssp (zipped, FMUs inside) or .ssd")
    print(f"wrote {out}")
    return 0


def cmd_crosscheck(args):
    from . import crosscheck as cc

    system = _apply_options(resolve(args.system), args)
    system.check()
    stop = system.stop_time if args.stop_time is None else args.stop_time
    print(f"crosscheck of {system.name} over t = {system.start_time:g} .. {stop:g} s, step {args.step or system.step:g} s"
          + ("" if args.stop_time is not None else " (its default experiment)"))
    engines = [e.strip() for e in args.engines.split(",") if e.strip()]
    unknown = [e for e in engines if e not in ("libcosim", "ecos", "fmusim")]
    if unknown:
        raise SystemError(f"--engines: unknown engine(s) {', '.join(unknown)}; choose from libcosim, ecos, fmusim")
    try:
        results = cc.crosscheck(system, stop_time=stop, step=args.step, engines=engines,
                                progress=lambda msg: print(f"  {msg}", file=sys.stderr, flush=True))
    except cc.CrosscheckError as exc:
        raise SystemError(str(exc)) from None
    for c in results:
        print()
        print(c.report(all_rows=args.all))
    refused = [c for c in results if c.refusal]
    bad = [c for c in results if not c.refusal and not c.agrees]
    print()
    if refused:
        print(f"agreement: NOT SHOWN ({len(refused)} comparison(s) cannot support it: {refused[0].refusal})")
    elif bad:
        print(f"agreement: NO ({', '.join(c.engine for c in bad)})")
    else:
        print(f"agreement: yes, {len(results)} comparisons, every signal within {cc.RTOL:g} of its range")
    return 0 if not refused and not bad else 1


def cmd_sweep(args):
    from . import sweep as sw
    from .ssp import write_ssp

    system = _apply_options(resolve(args.system), args)
    system.check()
    grids = [sw.parse_grid(g) for g in args.grid or []]
    for key, values in grids:
        inst, _, var = key.partition(".")
        system.set(key, values[0])  # checks the name and the type now, not on the workers
    if args.seeds and "rigid_body" not in system.components:
        raise SystemError("--seeds needs a rigid_body component (its disturbance_seed)")
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        data = write_ssp(system, Path(tmp) / "system.ssp").read_bytes()
    sweep = sw.Sweep(data, grids=grids, seeds=args.seeds, stop_time=args.stop_time, step=args.step)
    npoints = len(sweep.points())
    engine = "dask" if args.dask else ("serial" if args.workers == 1 else "pool")
    print(f"sweep of {system.name}: {npoints} runs on {engine}"
          + (f" ({args.dask})" if args.dask else f" ({args.workers or 'all'} workers)"))
    import time

    t0 = time.perf_counter()
    rows = sw.execute(sweep, engine=engine, workers=args.workers, dask=args.dask, progress=not args.quiet)
    keys = [k for k, _ in grids] + ([sw.SEED_PARAMETER] if args.seeds else [])
    out = Path(args.out or f"results/sweep_{system.name}.csv")
    sw.write_csv(rows, out, keys)
    sw.plot(rows, keys, out.with_suffix(".png"))
    failed = [r for r in rows if r["status"] != "ok"]
    print(f"{npoints} runs in {time.perf_counter() - t0:.1f} s, {len(failed)} failed -> {out}, {out.with_suffix('.png')}")
    for r in failed[:5]:
        print(f"  failed: {', '.join(f'{k}={r[k]:g}' for k in keys)}: {r['error']}", file=sys.stderr)
    return 0


def cmd_study(args):
    from . import studies

    out = Path(args.out or f"results/study_{args.name}")
    print(f"study {args.name} -> {out}")
    if args.name == "frequency":
        res = studies.frequency(out, amplitude=args.amplitude / DEG, max_position_error=args.max_position_error,
                                workers=args.workers, progress=not args.quiet)
        print(f"{'F (Hz)':>7s} {'yaw rate (deg/s)':>17s} {'position error (mm)':>20s}")
        for f, y, e in zip(res["frequencies"], res["yaw_rates_deg_s"], res["position_errors_mm"]):
            print(f"{f:7g} {y:17.2f} {e:20.2f}")
        rec = res["recommended"]
        if rec:
            print(f"recommended for |setpoints| = {args.amplitude:g} deg and a position error within "
                  f"{args.max_position_error:g} mm: wriggle_frequency = {rec['wriggle_frequency']:g} Hz "
                  f"({rec['yaw_rate_deg_s']:.1f} deg/s, {rec['position_error_mm']:.1f} mm)")
        else:
            print(f"no frequency keeps the position error within {args.max_position_error:g} mm")
    elif args.name == "phase":
        res = studies.phase(out, workers=args.workers, progress=not args.quiet)
        print(f"yaw rate = {res['amplitude_deg_s']:.3f} sin(delta) deg/s; largest deviation "
              f"{100 * res['worst_relative_deviation']:.2f} % of the amplitude")
    else:
        res = studies.amplitude(out, workers=args.workers, progress=not args.quiet)
        print(f"{res['runs']} runs, {res['failed']} failed")
    print(f"wrote {out}/{args.name}.csv and {out}/{args.name}.png")
    return 0


def add_commands(sub):
    def system_options(p, swap=True):
        if swap:
            p.add_argument("--swap", action="append", metavar="INSTANCE=FMU", help="replace a component's FMU")
        p.add_argument("--set", action="append", metavar="INSTANCE.VAR=VALUE", help="set a parameter or start value")

    p = sub.add_parser("run", help="run a system (shipped name or .ssd/.ssp), results to CSV")
    p.add_argument("system")
    system_options(p)
    p.add_argument("--stop-time", type=float, help="s (default: the system's)")
    p.add_argument("--start-time", type=float, help="s (default: the system's)")
    p.add_argument("--step", type=float, help="communication step in s (default: the system's, 1e-4)")
    p.add_argument("--output-interval", type=float, help="s between CSV rows (default: every step)")
    p.add_argument("--variables", help="comma-separated <instance>.<variable> to record (default: every output)")
    p.add_argument("--algorithm", choices=["gauss-seidel", "jacobi"], default="gauss-seidel")
    p.add_argument("--engine", choices=["kernel", "python"], default="kernel",
                   help="kernel: the step loop in C++ over the FMUs' function pointers (default); python: the same "
                        "loop in Python, the reference")
    p.add_argument("--out", help="results CSV (default: results/<system>.csv)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("info", help="components, ports, connections and parameters of a system")
    p.add_argument("system")
    system_options(p)
    p.set_defaults(func=cmd_info)

    p = sub.add_parser("validate", help="fmpy validation of every FMU of a system (or of FMU files)")
    p.add_argument("target", nargs="*", help="systems or .fmu files (default: every shipped FMU)")
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("plot", help="PNG of a results CSV")
    p.add_argument("csv")
    p.add_argument("--variables", help="comma-separated columns (default: the first rigid_body ones)")
    p.add_argument("--out", help="PNG path (default: next to the CSV)")
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser("export", help="write a system as .ssp (FMUs inside) or .ssd")
    p.add_argument("system")
    p.add_argument("out")
    system_options(p)
    p.set_defaults(func=cmd_export)

    p = sub.add_parser("sweep", help="parameter grids x random seeds, each a full run, one summary CSV")
    p.add_argument("system")
    system_options(p)
    p.add_argument("--grid", action="append", metavar="INSTANCE.VAR=V1,V2|START:STOP:COUNT",
                   help="a swept axis (repeat for a Cartesian product)")
    p.add_argument("--seeds", type=int, default=0, help="random seeds of the disturbance torque per point")
    p.add_argument("--stop-time", type=float, help="s (default: the system's)")
    p.add_argument("--step", type=float, help="communication step (default: the system's)")
    p.add_argument("--workers", type=int, help="processes (default: all cores; 1: serial)")
    p.add_argument("--dask", metavar="SCHEDULER", help="run on a Dask cluster at SCHEDULER, or 'local' for a LocalCluster")
    p.add_argument("--out", help="summary CSV (default: results/sweep_<system>.csv)")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("study", help="the shipped studies: phase, frequency (with a recommendation), amplitude")
    p.add_argument("name", choices=["phase", "frequency", "amplitude"])
    p.add_argument("--amplitude", type=float, default=10.0, help="frequency study: setpoint amplitude in deg")
    p.add_argument("--max-position-error", type=float, default=10.0,
                   help="frequency study: tolerated position error in mm (default %(default)s)")
    p.add_argument("--workers", type=int)
    p.add_argument("--out", help="output folder (default: results/study_<name>)")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_study)

    p = sub.add_parser("crosscheck", help="compare this master with libcosim, Ecos and per-FMU fmusim replays over "
                                          "the whole experiment")
    p.add_argument("system")
    system_options(p)
    p.add_argument("--stop-time", type=float, help="s (default: the system's, the whole default experiment)")
    p.add_argument("--step", type=float, default=None, help="communication step (default: the system's)")
    p.add_argument("--engines", default="libcosim,ecos,fmusim", help="comma-separated (default: %(default)s)")
    p.add_argument("--all", action="store_true", help="list every signal, not only the farthest")
    p.set_defaults(func=cmd_crosscheck)
