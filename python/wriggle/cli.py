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

from .orchestrator.system import SHIPPED, WriggleError, shipped

DEG = 180 / math.pi


def degrees(text):
    """An argparse type for angles given at the user's edge in degrees: 10 or 10deg, or in
    radians with a suffix (0.17rad); returns degrees."""
    from .orchestrator.system import parse_quantity

    text = text.strip()
    try:
        if text and (text[-1].isdigit() or text[-1] == "."):
            return float(text)
        return parse_quantity(text, "rad", "angle") * DEG
    except (ValueError, WriggleError) as exc:
        raise argparse.ArgumentTypeError(str(exc).replace("angle: ", "")) from None


class Terminated(KeyboardInterrupt):
    """SIGTERM, outside the commands that turn it into a stop request."""


class Parser(argparse.ArgumentParser):
    """Argument errors as one line, naming the command and where its help is."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


# ---------------------------------------------------------------- systems: run, info, validate, plot, export,
# crosscheck, sweep, study

# the instance name a single FMU runs under: the shipped systems' names for the shipped models
INSTANCE_OF = {"RigidBody": "rigid_body", "WingAeroQuasiSteady": "wing_aero", "WingAeroStrokeAveraged": "wing_aero",
               "FlightController": "controller", "Sensors": "sensors"}


def shipped_fmu_names():
    """The names ``wriggle fmus`` lists: RigidBody (FMI 2.0), fmi3/RigidBody (its FMI 3.0 version), ..."""
    from . import available_fmus

    return available_fmus() + [f"fmi3/{n}" for n in available_fmus(3)]


def fmu_file(spec, what):
    """An FMU file from a path or from a name that ``wriggle fmus`` lists; WriggleError naming
    both kinds of choice otherwise."""
    from . import fmu_path

    if Path(spec).is_file():
        return Path(spec)
    name = spec[:-4] if spec.lower().endswith(".fmu") else spec
    if name in shipped_fmu_names():
        version, _, model = name.rpartition("/")
        return fmu_path(model, 3 if version == "fmi3" else 2)
    raise WriggleError(f"{what}: FMU file not found: {spec} (give a path, or one of the shipped FMUs: "
                       f"{', '.join(shipped_fmu_names())})")


def single_fmu_system(path):
    """One FMU as a system of one component, named as in the shipped systems (rigid_body, ...),
    with the FMU's default experiment; its inputs stay at their start values."""
    from .orchestrator.system import Component, System

    comp = Component("x", path)
    md = comp.md
    model = md.coSimulation.modelIdentifier
    inst = INSTANCE_OF.get(model) or "".join(ch if ch.isalnum() else "_" for ch in model).lower().strip("_") or "fmu"
    de = md.defaultExperiment
    system = System(name=Path(path).stem, description=f"the FMU {Path(path).name} alone, inputs at their start values")
    system.add(inst, path)
    if de is not None:
        start = float(de.startTime) if de.startTime is not None else 0.0
        system.start_time = start
        if de.stopTime is not None:
            system.stop_time = float(de.stopTime)
        if de.stepSize is not None:
            system.step = float(de.stepSize)
    return system


def resolve(spec):
    """A system from a shipped name, an .ssd/.ssp file, or a single FMU (a path or a name from
    ``wriggle fmus``) as a one-component system."""
    from .orchestrator.ssp import load

    if spec in SHIPPED:
        return shipped(spec)
    p = Path(spec)
    if p.suffix.lower() == ".fmu" or (spec in shipped_fmu_names() and not p.exists()):
        system = single_fmu_system(fmu_file(spec, "run"))
        system.source_file = system.components[next(iter(system.components))].fmu
        return system
    if p.suffix.lower() in (".ssd", ".ssp") or p.exists():
        system = load(p)
        system.source_file = p
        return system
    raise WriggleError(f"{spec!r} is neither a shipped system ({', '.join(SHIPPED)}), an .ssd/.ssp file nor an FMU "
                       f"(a .fmu path or one of: {', '.join(shipped_fmu_names())})")


def inputs_of(system):
    """The files a command reads for this system: its .ssd/.ssp and its FMUs."""
    return [getattr(system, "source_file", None)] + [c.fmu for c in system.components.values()]


def default_out(pattern, system):
    """A default output path from the system's name, sanitized: a name inside a file never
    decides where anything is written (results/<name>.csv at most)."""
    from .orchestrator.files import default_name

    return Path("results") / pattern.format(default_name(system.name))


def _apply_options(system, args):
    if getattr(args, "fmi", None) == 3:
        from .orchestrator.system import use_fmi_version

        use_fmi_version(system, 3)
    for item in getattr(args, "swap", None) or []:
        inst, sep, path = item.partition("=")
        if not sep or not inst or not path:
            raise WriggleError(f"--swap {item!r}: expected <instance>=<path to FMU>")
        dropped = system.swap(inst, fmu_file(path, f"--swap {item}"))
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
            raise WriggleError(f"--set {item!r}: expected <instance>.<variable>=<value>")
        out.append((key.strip(), value.strip()))
    return out


def parse_inputs(items):
    """--input INSTANCE.VAR=FILE.csv items as {key: [(t, value)]}: a CSV of time and value
    (header time,<name>; a name ending in _deg is in degrees, else SI units)."""
    from .orchestrator.files import read_signal

    out = {}
    for item in items or []:
        key, sep, path = item.partition("=")
        if not sep or "." not in key or not path:
            raise WriggleError(f"--input {item!r}: expected <instance>.<input>=<file.csv>")
        try:
            out[key.strip()] = read_signal(path)
        except ValueError as exc:
            raise WriggleError(f"--input {key}: {exc}") from None
    return out


def _variables(args):
    if not getattr(args, "variables", None):
        return None
    return [v.strip() for v in args.variables.split(",") if v.strip()]


def _stop_on_signals():
    """SIGINT and SIGTERM become a stop request that the master (and a sweep) honours at its
    next block of steps: the rows so far are kept and the exit code says which signal."""
    import signal

    from .orchestrator.master import StopRequest

    def stop(signum, frame):
        StopRequest.request(f"interrupted by {signal.Signals(signum).name}")

    StopRequest.clear()
    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)


def _exit_code(reason):
    return 143 if "SIGTERM" in (reason or "") else 130


def cmd_run(args):
    """wriggle run: the system through the master, results to CSV, the summary printed."""
    from .orchestrator.files import check_output
    from .orchestrator.master import run

    _stop_on_signals()
    system = _apply_options(resolve(args.system), args)
    out = Path(args.out) if args.out else default_out("{}.csv", system)
    check_output(out, inputs_of(system))
    kw = dict(step=args.step, stop_time=args.stop_time, start_time=args.start_time, output_interval=args.output_interval,
              variables=_variables(args), algorithm=args.algorithm, engine=args.engine, max_steps=args.max_steps,
              inputs=parse_inputs(args.input))
    res = run(system, csv=out, keep=False, progress=None if not args.quiet else False, **kw)
    print(f"{system.name}: {res.steps} steps of {args.step or system.step:g} s in {res.wall_time:.2f} s, "
          f"{res.rows} rows -> {res.csv}")
    from .orchestrator.analysis import describe

    for line in describe(res.summary):
        print(f"  {line}")
    if not res.completed:
        print(f"wriggle: error: run stopped: {res.error}; the {res.rows} rows up to there are in {res.csv}",
              file=sys.stderr)
        return _exit_code(res.error) if res.error.startswith("interrupted") else 1
    return 0


def cmd_info(args):
    """wriggle info: the components, ports, connections and parameters of a system."""
    from .orchestrator.master import execution_order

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
        for var, named in c.choices.items():
            print(f"  {var} takes the names: " + ", ".join(f"{n} ({v})" for n, v in named.items()))
        params = system.parameters.get(c.name) or {}
        if params:
            from .orchestrator.system import variable_unit

            def shown(k, v):
                var = c.variables[k]
                unit = variable_unit(var) if var.type == "Real" else ""
                named = {n: name for name, n in c.choices.get(k, {}).items()}
                return f"{k}={v:g}" + (f" {unit}" if unit else "") + (f" ({named[v]})" if v in named else "") \
                    if isinstance(v, (int, float)) and not isinstance(v, bool) else f"{k}={v!r}"

            print("  parameters set: " + ", ".join(shown(k, v) for k, v in params.items()))
    print(f"\nconnections ({len(system.connections)}):")
    for k in system.connections:
        print(f"  {k}")
    if system.derived:
        from .orchestrator.system import DERIVATIONS

        print("\nderived values (recomputed when a source is set; a target set by --set is pinned):")
        for name in system.derived:
            d = DERIVATIONS[name]
            print(f"  {name}: {', '.join(d.targets)} from {', '.join(d.sources)}")
        if system.pinned:
            print(f"  pinned: {', '.join(sorted(system.pinned))}")
    return 0


def cmd_validate(args):
    """wriggle validate: fmpy's validation of the FMUs of systems, or of FMU files."""
    from fmpy.validation import validate_fmu

    paths = []
    for spec in args.target:
        if spec.lower().endswith(".fmu"):
            if not Path(spec).is_file():
                raise WriggleError(f"FMU file not found: {spec}")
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


def _read_results(path):
    from .orchestrator.results import RunResult

    try:
        return RunResult.from_csv(path)
    except (FileNotFoundError, ValueError) as exc:
        raise WriggleError(str(exc)) from None


def _columns(result, args, default):
    """--variables as full column names (short names resolved), or the default ones present."""
    names = _variables(args)
    if not names:
        names = [c for c in default if c in result.columns] or result.columns[:6]
    out = []
    for n in names:
        try:
            out.append(result.column_name(n))
        except KeyError as exc:
            raise WriggleError(f"{result.csv}: {exc.args[0]}") from None
    return out


def cmd_plot(args):
    """wriggle plot: a figure of columns of a results CSV, in degrees, deg/s, uN m, mN and mm."""
    from . import figures
    from .orchestrator.files import check_output

    csv = Path(args.csv)
    result = _read_results(csv)
    names = _columns(result, args, figures.DEFAULT_PLOT)
    out = Path(args.out or csv.with_suffix(".png"))
    check_output(out, [csv])
    if out.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise WriggleError(f"--out {out}: a figure file ends in .png, .pdf or .svg")
    figures.plot_columns(result, names, out, args.title or f"{csv.name}: t = {result.time[0]:g} .. "
                                                         f"{result.time[-1]:g} s, {len(result.time)} rows")
    print(f"wrote {out}")
    return 0


def cmd_animate(args):
    """wriggle animate: the robot turning, beside its attitude and yaw, from a results CSV."""
    from . import figures
    from .orchestrator.files import check_output

    csv = Path(args.csv)
    result = _read_results(csv)
    out = Path(args.out or csv.with_suffix(".gif"))
    check_output(out, [csv])
    if args.start_time is not None or args.stop_time is not None:
        lo = -math.inf if args.start_time is None else args.start_time
        hi = math.inf if args.stop_time is None else args.stop_time
        keep = (result.time >= lo - 1e-12) & (result.time <= hi + 1e-12)
        if keep.sum() < 2:
            raise WriggleError(f"--start-time/--stop-time: fewer than two rows of {csv} lie in {lo:g} .. {hi:g} s")
        result.time, result.data = result.time[keep], result.data[keep]
    if args.duration <= 0 or args.fps < 1:
        raise WriggleError("--duration must be positive and --fps at least 1")
    try:
        figures.animate(result, out, title=args.title or csv.name, fps=args.fps, duration=args.duration)
    except ValueError as exc:
        raise WriggleError(str(exc)) from None
    print(f"wrote {out} ({out.stat().st_size / 1024:.0f} KiB, {args.duration:g} s at {args.fps} frames/s for "
          f"t = {result.time[0]:g} .. {result.time[-1]:g} s)")
    return 0


def cmd_export(args):
    """wriggle export: a system as .ssp (FMUs inside), .ssd, or one FMU."""
    from .orchestrator.ssp import write_ssd, write_ssp

    from .orchestrator.files import check_output

    system = _apply_options(resolve(args.system), args)
    out = Path(args.out)
    check_output(out, inputs_of(system), option="the output")
    if args.omit and out.suffix.lower() != ".fmu":
        raise WriggleError("--omit: only an exported .fmu leaves components out")
    if out.suffix.lower() == ".ssd":
        write_ssd(system, out, fmu_dir=out.parent / "resources")
    elif out.suffix.lower() == ".ssp":
        write_ssp(system, out)
    elif out.suffix.lower() == ".fmu":
        from .orchestrator.export import export_fmu

        export_fmu(system, out, omit=[n.strip() for n in (args.omit or "").split(",") if n.strip()])
    else:
        raise WriggleError(f"{out}: the output must end in .ssp (zipped, FMUs inside), .ssd or .fmu (the whole "
                           "system as one FMI 2.0 FMU)")
    print(f"wrote {out}")
    return 0


def cmd_crosscheck(args):
    """wriggle crosscheck: this master against libcosim, Ecos and fmusim replays."""
    from .orchestrator import crosscheck as cc

    system = _apply_options(resolve(args.system), args)
    system.check()
    stop = system.stop_time if args.stop_time is None else args.stop_time
    print(f"crosscheck of {system.name} over t = {system.start_time:g} .. {stop:g} s, step {args.step or system.step:g} s"
          + ("" if args.stop_time is not None else " (its default experiment)"))
    engines = [e.strip() for e in args.engines.split(",") if e.strip()]
    unknown = [e for e in engines if e not in ("libcosim", "ecos", "fmusim")]
    if unknown:
        raise WriggleError(f"--engines: unknown engine(s) {', '.join(unknown)}; choose from libcosim, ecos, fmusim")
    try:
        results = cc.crosscheck(system, stop_time=stop, step=args.step, engines=engines,
                                progress=lambda msg: print(f"  {msg}", file=sys.stderr, flush=True))
    except cc.CrosscheckError as exc:
        raise WriggleError(str(exc)) from None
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


SYSTEM_HELP = ("a shipped system (" + ", ".join(SHIPPED) + "), an .ssd/.ssp file, or a single FMU (a .fmu path or a "
               "name that wriggle fmus lists)")
STEP_HELP = "communication step in s (default: the system's; 1e-4 in the shipped ones)"
SET_HELP = ("set a parameter or start value (repeat for several): SI units, or a number with a unit (10deg, 5deg/s, "
            "2ms, 0.5uN.m), or a named value (controller.mode=torque)")

MAX_RUNS = 100_000  # runs per sweep unless --max-runs says more


def cmd_sweep(args):
    """wriggle sweep: grids and seeds, one run each, one summary CSV and a figure."""
    from .orchestrator import sweep as sw
    from .orchestrator.files import check_output, temporary_folder
    from .orchestrator.ssp import write_ssp

    if args.seeds is not None and args.seeds < 1:
        raise WriggleError(f"--seeds {args.seeds}: give at least 1 seed (leave it out for no seed axis)")
    system = _apply_options(resolve(args.system), args)
    system.check()
    grids = [sw.parse_grid(g, system) for g in args.grid or []]
    seen = set()
    for key, values in grids:
        if key in seen:
            raise WriggleError(f"--grid {key} is given twice; give each swept variable once, with all its values")
        seen.add(key)
        system.set(key, values[0])  # checks the name and the type now, not on the workers
    if args.seeds and "rigid_body" not in system.components:
        raise WriggleError("--seeds needs a rigid_body component (its disturbance_seed)")
    if args.seeds and sw.SEED_PARAMETER in seen:
        raise WriggleError(f"--seeds and --grid {sw.SEED_PARAMETER} both set the seed; use one of them")
    npoints = math.prod(len(v) for _, v in grids) * (args.seeds or 1)
    if npoints > args.max_runs:
        raise WriggleError(f"the grid has {npoints} runs, more than {args.max_runs}; --max-runs {npoints} "
                          f"runs it anyway")
    out = Path(args.out) if args.out else default_out("sweep_{}.csv", system)
    check_output(out, inputs_of(system))
    with temporary_folder() as tmp:
        data = write_ssp(system, tmp / "system.ssp").read_bytes()
    sweep = sw.Sweep(data, grids=grids, seeds=args.seeds or 0, stop_time=args.stop_time, step=args.step)
    engine = "dask" if args.dask else ("serial" if args.workers == 1 else "pool")
    keys = [k for k, _ in grids] + ([sw.SEED_PARAMETER] if args.seeds else [])
    print(f"sweep of {system.name}: {npoints} runs on {engine}"
          + (f" ({args.dask})" if args.dask else f" ({args.workers or 'all'} workers)"), flush=True)
    _stop_on_signals()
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
        return _exit_code(exc.reason)
    from . import figures

    figures.sweep_figure(rows, keys, out.with_suffix(".png"), axis=figures.sweep_axes(system, keys),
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
    from .orchestrator import studies

    out = Path(args.out or f"results/study_{args.name}")
    print(f"study {args.name} -> {out}", flush=True)
    _stop_on_signals()
    if args.name == "frequency":
        res = studies.frequency(out, amplitude=args.amplitude / DEG, max_position_error=args.max_position_error,
                                workers=args.workers, progress=not args.quiet)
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
                              progress=not args.quiet, sensing=sensing)
        print(f"{'sensing':>9s} {'std':>6s} {'tau':>5s} {'runs':>4s} {'hold':>5s} {'max err':>8s} {'rms err':>13s} "
              f"{'open-loop turn':>16s}")
        print(f"{'':>9s} {'(nN m)':>6s} {'(s)':>5s} {'':>4s} {'':>5s} {'(deg)':>8s} {'(deg)':>13s} "
              f"{'(deg, 0.5-5 s)':>16s}")
        for t in res["table"]:
            print(f"{t['sensing']:>9s} {t['std_Nm'] * 1e9:6g} {t['tau_s']:5g} {t['runs']:4d} {t['hold_fraction']:5.2f} "
                  f"{t['max_error_deg_median']:8.2f} {t['rms_error_deg_mean']:6.2f} +- {t['rms_error_deg_sd']:4.2f} "
                  f"{t['open_loop_turn_deg_mean']:8.1f} +- {t['open_loop_turn_deg_sd']:5.1f}")
        print(f"(hold: fraction of runs within +-{studies.HOLD_LIMIT:g} deg of the +90 deg step from 3 s; max err: "
              f"median over seeds of the largest error from 3 s; rms err: mean +- sd over seeds; realistic sensing: "
              f"wriggle.orchestrator.system.REALISTIC_SENSING)")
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
        res = studies.phase(out, workers=args.workers, progress=not args.quiet)
        print(f"yaw rate = {res['amplitude_deg_s']:.3f} sin(delta) deg/s; largest deviation "
              f"{100 * res['worst_relative_deviation']:.3f} % of the amplitude")
    else:
        res = studies.amplitude(out, workers=args.workers, progress=not args.quiet)
        print(f"{res['runs']} runs, {res['failed']} failed")
    if args.name == "heading":
        print(f"wrote {out}/heading_closed_<sensing>.csv, {out}/heading_open_loop.csv, {out}/heading_table.csv "
              f"and {out}/heading.png")
    else:
        print(f"wrote {out}/{args.name}.csv and {out}/{args.name}.png")
    return 0


def extraction_options(p):
    """Adds --max-extract-size and --max-extract-members to a subcommand."""
    from .orchestrator.files import LIMITS

    p.add_argument("--max-extract-size", metavar="SIZE",
                   help=f"largest uncompressed size of an .ssp or .fmu to extract, in bytes or with a unit "
                        f"(500MB, 4GiB; default {LIMITS.extract_bytes >> 30} GiB)")
    p.add_argument("--max-extract-members", type=int, metavar="N",
                   help=f"most members of an .ssp or .fmu to extract (default {LIMITS.members})")


def apply_limits(args):
    """Applies --max-extract-size and --max-extract-members to files.LIMITS."""
    from .orchestrator.files import LIMITS, parse_size

    if getattr(args, "max_extract_size", None):
        try:
            LIMITS.extract_bytes = parse_size(args.max_extract_size)
        except ValueError as exc:
            raise WriggleError(f"--max-extract-size: {exc}") from None
    if getattr(args, "max_extract_members", None) is not None:
        if args.max_extract_members < 1:
            raise WriggleError(f"--max-extract-members {args.max_extract_members}: must be at least 1")
        LIMITS.members = args.max_extract_members


def add_commands(sub):
    """Adds the system subcommands (run, info, validate, plot, export, sweep, study, crosscheck, animate)."""
    def system_options(p, swap=True):
        if swap:
            p.add_argument("--swap", action="append", metavar="INSTANCE=FMU",
                           help="replace a component's FMU: a path, or a name that wriggle fmus lists "
                                "(--swap wing_aero=WingAeroQuasiSteady, --swap rigid_body=fmi3/RigidBody)")
            p.add_argument("--fmi", type=int, choices=(2, 3), default=2,
                           help="run the shipped FMUs of the system in this FMI version (default 2; the same "
                                "models and numbers)")
        p.add_argument("--set", action="append", metavar="INSTANCE.VAR=VALUE", help=SET_HELP)
        extraction_options(p)

    p = sub.add_parser("run", help="run a system (shipped name, .ssd/.ssp, or a single FMU), results to CSV")
    p.add_argument("system", help=SYSTEM_HELP)
    system_options(p)
    p.add_argument("--stop-time", type=float, help="s (default: the system's)")
    p.add_argument("--start-time", type=float, help="s (default: the system's)")
    p.add_argument("--step", type=float, help=STEP_HELP)
    p.add_argument("--output-interval", type=float, help="s between CSV rows (default: every step)")
    p.add_argument("--variables", help="comma-separated <instance>.<variable> to record (default: every output)")
    p.add_argument("--algorithm", choices=["gauss-seidel", "jacobi"], default="gauss-seidel",
                   help="gauss-seidel: inputs set in the order of the direct-feedthrough graph (default); jacobi: "
                        "every output read before any input is set, as libcosim does")
    p.add_argument("--engine", choices=["kernel", "python"], default="kernel",
                   help="kernel: the step loop in C++ over the FMUs' function pointers (default); python: the same "
                        "loop in Python, the reference")
    p.add_argument("--input", action="append", metavar="INSTANCE.VAR=FILE.csv",
                   help="play a signal into an unconnected Real input: a CSV with the header time,<name> (SI units; "
                        "a name ending in _deg is in degrees), held from each time on")
    p.add_argument("--max-steps", type=float, default=1e9,
                   help="refuse a run of more communication steps than this (default %(default)g)")
    p.add_argument("--out", help="results CSV (default: results/<system>.csv, from the system's name made safe; "
                                 "written beside it and renamed when complete, <stem>.partial.csv if the run stops)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("info", help="components, ports, connections and parameters of a system")
    p.add_argument("system", help=SYSTEM_HELP)
    system_options(p)
    p.set_defaults(func=cmd_info)

    p = sub.add_parser("validate", help="fmpy validation of every FMU of a system (or of FMU files)")
    p.add_argument("target", nargs="*", help="systems or .fmu files (default: every shipped FMU)")
    extraction_options(p)
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("plot", help="PNG of a results CSV")
    p.add_argument("csv", help="a results CSV (time, then <instance>.<variable> columns)")
    p.add_argument("--variables", help="comma-separated columns, full or short names (yaw for rigid_body.yaw where "
                                       "unambiguous; default: the body's attitude, yaw rate and position)")
    p.add_argument("--out", help="figure path, .png, .pdf or .svg (default: next to the CSV, .png)")
    p.add_argument("--title", help="the figure's title (default: the file, its time span and rows)")
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser("animate", help="an animation of the robot turning, from a results CSV (.gif, or .mp4 "
                                       "with ffmpeg)")
    p.add_argument("csv", help="a results CSV with rigid_body.roll, .pitch and .yaw (the quaternion and the "
                               "controller's Phi, Phi_delta, Phi_m are drawn where present)")
    p.add_argument("--out", help="the animation, .gif or .mp4 (default: next to the CSV, .gif)")
    p.add_argument("--start-time", type=float, help="s: the first time shown (default: the file's first)")
    p.add_argument("--stop-time", type=float, help="s: the last time shown (default: the file's last)")
    p.add_argument("--duration", type=float, default=8.0,
                   help="s of animation; the run is slowed or sped up to fit (default: %(default)s)")
    p.add_argument("--fps", type=int, default=10, help="frames per second (default: %(default)s)")
    p.add_argument("--title", help="the title (default: the file's name)")
    p.set_defaults(func=cmd_animate)

    p = sub.add_parser("export", help="write a system as .ssp (FMUs inside), .ssd, or one FMU (.fmu)")
    p.add_argument("system", help=SYSTEM_HELP)
    p.add_argument("out", help="the file to write: .ssp (zipped, FMUs inside), .ssd (FMUs copied to resources/), or "
                               ".fmu (the whole system as one FMI 2.0 co-simulation FMU, for tools without SSP)")
    system_options(p)
    p.add_argument("--omit", metavar="INSTANCE[,INSTANCE]",
                   help="(.fmu) leave these components out: --omit controller exports the plant, whose inputs "
                        "the controller fed become the FMU's inputs, for a controller of your own")
    p.set_defaults(func=cmd_export)

    p = sub.add_parser("sweep", help="parameter grids x random seeds, each a full run, one summary CSV")
    p.add_argument("system", help=SYSTEM_HELP)
    system_options(p)
    p.add_argument("--grid", action="append", metavar="INSTANCE.VAR=V1,V2|START:STOP:COUNT",
                   help="a swept axis (repeat for a Cartesian product); values may carry a unit: "
                        "controller.wriggle_phase=-90deg,90deg or =0deg:180deg:7")
    p.add_argument("--seeds", type=int, help="random seeds 1..N of the disturbance torque per point (N >= 1)")
    p.add_argument("--stop-time", type=float, help="s (default: the system's)")
    p.add_argument("--step", type=float, help=STEP_HELP)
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
    p.add_argument("--dask", metavar="SCHEDULER", help="heading study: run on a Dask cluster, or 'local'")
    p.add_argument("--sensing", choices=["ideal", "realistic", "both"], default="both",
                   help="heading study: the controller's sensing (default %(default)s)")
    p.add_argument("--amplitude", type=degrees, default=10.0,
                   help="frequency study: setpoint amplitude in deg (default: %(default)s)")
    p.add_argument("--max-position-error", type=float, default=10.0,
                   help="frequency study: tolerated position error in mm (default %(default)s)")
    p.add_argument("--workers", type=int, help="processes (default: all cores; 1: serial)")
    p.add_argument("--out", help="output folder (default: results/study_<name>)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_study)

    p = sub.add_parser("crosscheck", help="compare this master with libcosim, Ecos and per-FMU fmusim replays over "
                                          "the whole experiment")
    p.add_argument("system", help=SYSTEM_HELP)
    system_options(p)
    p.add_argument("--stop-time", type=float, help="s (default: the system's, the whole default experiment)")
    p.add_argument("--step", type=float, help=STEP_HELP)
    p.add_argument("--engines", default="libcosim,ecos,fmusim",
                   help="the other FMI tools to compare with, comma-separated (default: %(default)s)")
    p.add_argument("--all", action="store_true", help="list every signal, not only the farthest")
    p.set_defaults(func=cmd_crosscheck)


# ---------------------------------------------------------------- experiments

def _cmd_kinematic(args):
    from . import kinematic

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


def _cmd_wingbeat(args):
    from . import wingbeat

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    deg = math.pi / 180
    beats = {}
    print("Wingbeats at 120 Hz: the wingbeat system (controller in flapping mode at the hover amplitude, "
          "WingAeroQuasiSteady) through the FMI master at 0.1 ms")
    print(f"{'kinematics':22s} {'lift':>8s} {'peak psi':>9s} {'roll 1st':>9s} {'pitch 1st':>9s} {'roll-pitch':>10s} "
          f"{'of y F_z':>9s} {'at roots':>9s}")
    print(f"{'':22s} {'(mN)':>8s} {'(deg)':>9s} {'(uN m)':>9s} {'(uN m)':>9s} {'(deg)':>10s} {'(deg)':>9s} "
          f"{'(deg)':>9s}")
    rows = []
    for Th in args.deviation:
        label = "flat" if Th == 0 else f"oval, deviation {Th:g} deg"
        b = wingbeat.through_master(Th * deg)
        Phi0 = float(b.series["Phi"][-1])
        beats[label] = b
        r, p, rl = (b.first_harmonic(n) for n in ("torque_x", "torque_y", "torque_x_lift"))
        d = wingbeat.phase_difference_deg(r, p) if abs(r) > 1e-12 else float("nan")
        dl = wingbeat.phase_difference_deg(rl, p) if abs(rl) > 1e-12 else float("nan")
        ra = wingbeat.roll_about_roots(b)
        da = wingbeat.phase_difference_deg(ra, p) if abs(ra) > 1e-12 else float("nan")
        rows.append((Th, b.mean("lift"), b.peak("psi_left"), abs(r), abs(p), d, dl, da))
        print(f"{label:22s} {b.mean('lift') * 1e3:8.4f} {b.peak('psi_left') / deg:9.2f} {abs(r) * 1e6:9.3f} "
              f"{abs(p) * 1e6:9.3f} {d:10.1f} {dl:9.1f} {da:9.1f}")
    print("(roll-pitch: phase of the roll fundamental about the CM minus the pitch one; of y F_z: of the wings' "
          "vertical forces only; at roots: roll about the wing roots' midpoint, without the sideways force's "
          "moment root_z F_y)")
    from .orchestrator.files import ResultFile

    with ResultFile(out / "wingbeat_summary.csv") as summary:
        f = summary.f
        f.write("deviation_deg,mean_lift_N,peak_psi_rad,roll_first_harmonic_Nm,pitch_first_harmonic_Nm,"
                "roll_minus_pitch_phase_deg,roll_of_vertical_forces_minus_pitch_phase_deg,"
                "roll_about_roots_minus_pitch_phase_deg\n")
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

    out = Path(args.out)
    settings = parse_settings(args.set)
    print(f"Wriggle-steering flight: closed loop through the FMI master, {args.aero} wings, setpoints "
          f"{args.amplitude:g} deg at {args.frequency:g} Hz")
    t0 = time.perf_counter()
    kw = dict(aero=args.aero, F=args.frequency, amplitude=args.amplitude * math.pi / 180, settings=settings)
    configurations = ["flight-test", "defaults"] if args.configuration == "both" else [args.configuration]
    if "flight-test" in configurations and args.aero != "stroke-averaged":
        from .orchestrator.system import FLIGHT_TEST_QS_SETTINGS

        gains = ", ".join(f"{k} = {v:.4g}" for k, v in FLIGHT_TEST_QS_SETTINGS.items())
        print(f"flight-test with quasi-steady wings and the piezo drive takes its own gains (SI units): {gains} "
              "(wriggle.orchestrator.system.FLIGHT_TEST_QS_SETTINGS)")
    wrote = []
    window = None
    animated = None
    for conf in configurations:
        s = flight.system(conf, **kw)
        print(f"\n{s.name}: {s.description}")
        res = flight.turns(conf, out, **kw)
        _flight_table(res)
        if args.animate and animated is None:
            from . import figures

            stem = s.name.replace("-", "_")
            r = res["left turn"]
            a0, a1 = s.value("controller.wriggle_start_time") - 0.1, min(s.value("controller.wriggle_stop_time"),
                                                                          s.stop_time)
            keep = (r.time >= a0) & (r.time <= a1)
            r.time, r.data = r.time[keep], r.data[keep]
            animated = figures.animate(r, out / f"turn_{stem}_left.gif",
                                       title=f"{s.name}: left turn by wriggle, {args.frequency:g} Hz "
                                             f"(t = {a0:g} .. {a1:g} s, slowed)")
            wrote.append(animated.name)
        window = next(iter(res.values())).summary.get("window")
        stem = s.name.replace("-", "_")
        wrote += [f"fig9_{stem}.png", f"{stem}_left.csv", f"{stem}_right.csv"]
    if window:
        print(f"(yaw rate: slope of yaw over t = {window[0]:g} .. {window[1]:g} s, whole wriggle cycles, reported when "
              f"yaw grows linearly; phase: pitch leads roll; kinematic: eq. (4) with the achieved roll and pitch "
              f"oscillations prescribed and omega_3 = 0; ratio: yaw rate / kinematic)")
    print("paper, flight tests: +131 deg/s left, -139 deg/s right, with about 20 deg roll and 10 deg pitch")
    print("the same runs: wriggle run flight-test --set controller.wriggle_phase=-90deg (left), =90deg (right)")
    print(f"\nwrote {', '.join(f'{out}/{w}' for w in wrote)} ({time.perf_counter() - t0:.1f} s)")
    return 0


def _cmd_heading(args):
    from . import heading as hd
    from .orchestrator.files import ResultFile

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    settings = parse_settings(args.set)
    if args.sensing == "realistic":
        from .orchestrator.system import REALISTIC_SENSING

        settings = list(REALISTIC_SENSING.items()) + settings
    _stop_on_signals()
    s = hd.system(args.aero, settings)
    t_step = s.value("controller.wriggle_start_time")
    print(f"Heading regulation: the {s.name} system through the FMI master, heading loop on from "
          f"{t_step:g} s (hover before), full wriggle {s.value('controller.wriggle_roll_amplitude') * DEG:g} / "
          f"{s.value('controller.wriggle_pitch_amplitude') * DEG:g} deg at {s.value('controller.wriggle_frequency'):g} Hz "
          f"= {s.value('controller.heading_rate_max') * DEG:.1f} deg/s")
    runs, rows = [], []
    if args.schedule:
        try:
            schedule = hd.read_schedule(args.schedule)
        except ValueError as exc:
            raise WriggleError(f"--schedule: {exc}") from None
        stop = args.stop_time or max(schedule[-1][0] + 3.0, 4.0)
        r, s = hd.step_response(None, args.aero, stop, settings, out / "heading_schedule.csv", schedule=schedule)
        if not r.completed:
            raise WriggleError(f"the run stopped: {r.error}")
        runs.append((f"schedule {Path(args.schedule).name}", r, None))
        for tk, target, m in hd.schedule_metrics(r, schedule, s):
            rows.append({"time_s": tk, "target_deg": target * DEG, **m.row()})
    else:
        for target in args.target or [90.0]:
            stop = args.stop_time or 5.0
            csv = out / f"heading_{target:+g}deg.csv".replace("+", "p").replace("-", "m")
            r, s = hd.step_response(target / DEG, args.aero, stop, settings, csv)
            if not r.completed:
                raise WriggleError(f"the step to {target:g} deg stopped: {r.error}")
            m = hd.metrics(r.time, r["rigid_body.yaw"], target / DEG, t_step, r["rigid_body.pos_x"],
                           r["rigid_body.pos_y"], s.value("rigid_body.pos0_x"), s.value("rigid_body.pos0_y"))
            runs.append((f"step to {target:+g} deg: settles in {m.settling_time:.2f} s, overshoot "
                         f"{m.overshoot * DEG:.1f} deg", r, t_step))
            rows.append({"time_s": t_step, "target_deg": target, **m.row()})
    print(f"{'from t':>7s} {'target':>7s} {'step':>7s} {'rise':>6s} {'10-90':>6s} {'settle':>7s} {'over':>6s} "
          f"{'error':>6s} {'excursion':>9s}")
    print(f"{'(s)':>7s} {'(deg)':>7s} {'(deg)':>7s} {'(s)':>6s} {'(s)':>6s} {'(s)':>7s} {'(deg)':>6s} {'(deg)':>6s} "
          f"{'(mm)':>9s}")
    for row in rows:
        settle = "never" if math.isnan(row["settling_time_s"]) else f"{row['settling_time_s']:.3f}"
        print(f"{row['time_s']:7.2f} {row['target_deg']:7.1f} {row['step_deg']:7.1f} {row['rise_time_s']:6.3f} "
              f"{row['rise_10_90_s']:6.3f} {settle:>7s} {row['overshoot_deg']:6.2f} {row['steady_error_deg']:6.2f} "
              f"{row['position_excursion_mm']:9.2f}")
    print(f"(rise: from the step to 90 % of it; settle: to within {hd.SETTLE_BAND * DEG:g} deg for good; over: "
          f"beyond the target; error: mean over the last 0.5 s; excursion: largest horizontal distance from hover)")
    with ResultFile(out / "heading_summary.csv") as f:
        w = __import__("csv").DictWriter(f.f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    if args.animate:
        from . import figures

        label, r, _ = runs[0]
        wrote = figures.animate(r, out / "heading.gif", title=f"{s.name}: {label}")
        print(f"wrote {wrote}")
    name = "heading_schedule.png" if args.schedule else "heading_steps.png"
    hd.plot(runs, out / name, f"Heading regulation by wriggle: the {s.name} system ({args.aero} wings),\n"
                              f"heading loop from {t_step:g} s, full wriggle "
                              f"{s.value('controller.heading_rate_max') * DEG:.0f} deg/s", t_on=t_step)
    print(f"\nwrote {out}/{name}, {out}/heading_summary.csv and the time series")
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
    from fmpy import read_model_description

    from . import FMU_DIR

    names = shipped_fmu_names()
    if not names:
        raise SystemExit("wriggle: no FMUs are installed; build the package with 'pip install .'")
    width = max(len(n) for n in names)
    print(f"{'FMU':{width}s}  {'FMI':3s}  {'instance':10s}  description")
    for name in names:
        md = read_model_description(str(fmu_file(name, "fmus")), validate=False)
        model = name.rpartition("/")[2]
        print(f"{name:{width}s}  {md.fmiVersion:3s}  {INSTANCE_OF.get(model, ''):10s}  {md.description}")
    print(f"(files in {FMU_DIR}; a name here works wherever an FMU is asked for: wriggle run {names[0]}, "
          f"--swap rigid_body=fmi3/RigidBody; --fmi 3 runs a system on the FMI 3.0 versions)")
    return 0


def build_parser():
    """The argument parser of the wriggle command, every subcommand with its arguments."""
    parser = Parser(prog="wriggle", description=__doc__.split("\n")[0])
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    from . import __version__

    parser.add_argument("--version", action="version", version=f"wriggle {__version__} (FMI 2.0 and 3.0 co-simulation)",
                        help="print the version and exit")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)

    p = sub.add_parser("reproduce", help="every experiment of the paper: figures and report.md")
    p.add_argument("--out", default="results/reproduce", help="output folder (default: %(default)s)")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("flight", help="left and right wriggle turns in closed-loop flight (paper Sec. V, Fig. 9)")
    p.add_argument("--out", default="results/flight", help="output folder (default: %(default)s)")
    p.add_argument("--aero", choices=["stroke-averaged", "quasi-steady"], default="stroke-averaged",
                   help="wing model; quasi-steady also switches the controller to the piezo actuator model")
    p.add_argument("--frequency", type=float, default=10.0, help="wriggle frequency F in Hz (default: %(default)s)")
    p.add_argument("--amplitude", type=degrees, default=10.0,
                   help="roll and pitch setpoint amplitude in deg, or with a unit (0.2rad) (default: %(default)s)")
    p.add_argument("--configuration", choices=["both", "flight-test", "defaults"], default="both",
                   help="flight-test: the shipped system flight-test (yaw damping and the resonant attitude loop "
                        "standing in for the paper's robot); defaults: the shipped system flight (Fuller 2014 "
                        "gains); default: both")
    p.add_argument("--set", action="append", metavar="INSTANCE.VAR=VALUE", help=SET_HELP)
    p.add_argument("--animate", action="store_true",
                   help="also write turn_<system>_left.gif: the first configuration's left turn, animated")
    p.set_defaults(func=_cmd_flight)

    p = sub.add_parser("heading", help="heading regulation by wriggle: step responses or a mission of headings")
    p.add_argument("--target", type=degrees, action="append", metavar="DEG",
                   help="a heading step from hover, in deg (repeat for several; default 90)")
    p.add_argument("--schedule", metavar="FILE.csv",
                   help="a mission instead: CSV time,heading_deg (or time,yaw_setpoint in rad), held from each time")
    p.add_argument("--aero", choices=["stroke-averaged", "quasi-steady"], default="stroke-averaged",
                   help="wing model: the heading or the heading-quasi-steady system (default %(default)s)")
    p.add_argument("--sensing", choices=["ideal", "realistic"], default="ideal",
                   help="the controller reads the body's state (ideal) or motion capture and a gyro with latency, "
                        "noise and bias drift (realistic: wriggle.orchestrator.system.REALISTIC_SENSING)")
    p.add_argument("--stop-time", type=float, help="s (default: 5 for steps, the schedule's last time + 3)")
    p.add_argument("--set", action="append", metavar="INSTANCE.VAR=VALUE", help=SET_HELP)
    p.add_argument("--out", default="results/heading", help="output folder (default: %(default)s)")
    p.add_argument("--animate", action="store_true", help="also write heading.gif: the first run, animated")
    p.set_defaults(func=_cmd_heading)

    p = sub.add_parser("kinematic", help="kinematic wriggle study (paper Sec. II, Fig. 3)")
    p.add_argument("--out", default="results/kinematic", help="output folder (default: %(default)s)")
    p.add_argument("--stop-time", type=float, default=0.5,
                   help="s: simulated time per run, whole wriggle cycles (default: %(default)s)")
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

    add_commands(sub)

    return parser


def main(argv=None):
    """The wriggle command: parses argv (default sys.argv[1:]) and returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    import signal

    def terminated(signum, frame):  # a normal exit, so that temporary folders are removed
        raise Terminated("interrupted by SIGTERM")

    saved = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    signal.signal(signal.SIGTERM, terminated)
    try:
        apply_limits(args)
        return args.func(args)
    except KeyboardInterrupt as exc:
        reason = getattr(exc, "reason", None) or (str(exc) if isinstance(exc, Terminated) else "interrupted")
        partial = getattr(exc, "partial", None)
        print(f"wriggle: {reason}" + (f"; the finished runs' rows are in {partial}" if partial else ""),
              file=sys.stderr)
        return _exit_code(reason)
    except BrokenPipeError:  # wriggle ... | head: the reader has gone; nothing to say
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except SystemExit:
        raise
    except Exception as exc:  # one line for the user, the traceback only with --debug
        if args.debug:
            raise
        print(f"wriggle: error: {exc}".splitlines()[0], file=sys.stderr)
        return 1
    finally:  # main() called from Python (tests, notebooks) leaves the caller's handlers as they were
        from .orchestrator.files import replaced_note

        note = replaced_note()
        if note:
            print(note, file=sys.stderr)
        for sig, handler in saved.items():
            signal.signal(sig, handler)


if __name__ == "__main__":
    sys.exit(main())
