"""Commands on systems: ``run``, ``info``, ``validate``, ``export``, ``crosscheck`` and ``fmus``."""
from __future__ import annotations

import math

import sys
from pathlib import Path

from wriggle.errors import WriggleError
from wriggle.orchestrator import algorithms
from wriggle.orchestrator.fmu import LOG_LEVELS
from .. import catalogue
from .common import (METRIC_HELP, STEP_HELP, STOP_HELP, system_help, apply_options, default_out, exit_code, extraction_options,
                     finite, fmu_file, input_files, inputs_of, output_file, parse_inputs, resolve, shipped_fmu_names,
                     stop_on_signals, system_options, variables_of)


def cmd_run(args):
    """wriggle run: the system through the master, results to CSV, the summary printed."""
    from wriggle.orchestrator import metrics as mt
    from wriggle.orchestrator import result_files

    from ..analysis import describe, has_wriggle, run

    stop_on_signals()
    system = apply_options(resolve(args.system), args)
    metrics = mt.parse_all(args.metric or [], system)
    out = output_file(Path(args.out) if args.out else default_out("{}.csv", system),
                      inputs_of(system) + input_files(args), suffixes=tuple(result_files.FORMATS))
    streamed = out.suffix.lower() == result_files.STREAMED  # .mat and .parquet: written at the end
    kw = dict(step=args.step, stop_time=args.stop_time, start_time=args.start_time, output_interval=args.output_interval,
              variables=variables_of(args), algorithm=args.algorithm, max_steps=args.max_steps,
              inputs=parse_inputs(args.input, args.input_file, system), log=args.log, metrics=metrics)
    hover_note(args)
    res = run(system, csv=out if streamed else None, keep=not streamed, progress=None if not args.quiet else False, **kw)
    written = res.csv if streamed else result_files.write(res, out)
    print(f"{system.name}: {res.steps} steps of {args.step or system.step:g} s in {res.wall_time:.2f} s, "
          f"{res.rows} rows -> {written}")
    if res.ended:
        print(f"  {res.ended}: the run is complete up to there (t = {res.end_time:g} of {res.stop_time:g} s)")
    for line in describe(res.summary) + mt.describe(metrics, res.metrics):
        print(f"  {line}")
    if not metrics and not has_wriggle(system):
        outputs = [f"{c.name}.{v}" for c in system.components.values() for v in c.ports("output")]
        if outputs:
            print(f"  no wriggle to summarise; --metric says what to measure (e.g. --metric final:{outputs[0]})")
    if not res.completed:
        print(f"wriggle: error: run stopped: {res.error}; the {res.rows} rows up to there are in {written}",
              file=sys.stderr)
        return exit_code(res.error) if res.error.startswith("interrupted") else 1
    return 0


def hover_note(args):
    """A shipped system that carries its hover says when the run's settings leave it."""
    from .. import catalogue

    changed = [*(s.split("=")[0] for s in (args.set or [])), *(s.split("=")[0] for s in (args.swap or [])),
               *(f"--{k.replace('_', '-')}" for k in ("step", "start_time") if getattr(args, k, None) is not None)]
    carried = catalogue.ENTRIES[args.system].carries_hover if args.system in catalogue.ENTRIES else None
    if carried and changed:
        print(f"note: {args.system} carries its hover for its own settings; with {', '.join(changed)} changed the "
              f"body is not trimmed to hover ({carried['retrim']} trims each run)")


def cmd_info(args):
    """wriggle info: the components, ports, connections and parameters of a system."""
    from wriggle.orchestrator.plan import execution_order
    from wriggle.orchestrator.system import DERIVATIONS
    from wriggle.orchestrator.units import variable_unit

    system = apply_options(resolve(args.system), args)
    system.check()
    print(f"system {system.name}: {system.describe()}")
    print(f"  default experiment: {system.start_time:g} .. {system.stop_time:g} s, step {system.step:g} s")
    print(f"  step order (direct feedthrough first): {' -> '.join(execution_order(system))}")
    if system.metrics:
        print(f"  measured by: {', '.join(system.metrics)}")
    if args.system in catalogue.ENTRIES:
        e = catalogue.ENTRIES[args.system]
        print(f"  catalogue: {'a variant' if e.variant else 'a shipped system'}, wiring {e.wiring}, parameter sets "
              f"{', '.join(e.parameters)} (in {catalogue.HOME})")
        print(f"  its runs report: {', '.join(e.metrics) or 'no summary'}; sources: {'; '.join(e.sources)}")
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
            def shown(k, v):
                var = c.variables[k]
                unit = variable_unit(var) if var.type == "Real" else ""
                named = {n: name for name, n in c.choices.get(k, {}).items()}
                return f"{k}={v:g}" + (f" {unit}" if unit else "") + (f" ({named[v]})" if v in named else "") \
                    if isinstance(v, (int, float)) and not isinstance(v, bool) else f"{k}={v!r}"

            print("  parameters set: " + ", ".join(shown(k, v) for k, v in params.items()))
        if args.parameters:
            print_parameters(c, params)
    print(f"\nconnections ({len(system.connections)}):")
    for k in system.connections:
        print(f"  {k}")
    if system.derived:
        print("\nderived values (recomputed when a source is set; a target set by --set is pinned):")
        for name in system.derived:
            d = DERIVATIONS[name]
            off = "" if system.applies(name) else \
                " -- does not apply to these models (a variable it names is missing): derives nothing"
            print(f"  {name}: {', '.join(d.targets)} from {', '.join(d.sources)}{off}")
        if system.pinned:
            print(f"  pinned: {', '.join(sorted(system.pinned))}")
    return 0


def print_parameters(c, params):
    """Every parameter of component c: the value the system gives it (marked *) or its start,
    unit, range, variability and description."""
    from wriggle.orchestrator.units import variable_unit
    from wriggle.orchestrator.values import declared_range

    rows = []
    for var in c.md.modelVariables:
        if var.causality not in ("parameter", "structuralParameter"):
            continue
        value = params.get(var.name, var.start)
        unit = variable_unit(var) if var.type in ("Real", "Float64", "Float32") else ""
        lo, hi = declared_range(var)
        span = "" if (lo, hi) == (-math.inf, math.inf) else f"{lo:.10g} .. {hi:.10g}"
        named = {v: n for n, v in c.choices.get(var.name, {}).items()}
        shown = f"{value:g}" if isinstance(value, float) else str(value)
        try:
            shown += f" ({named[int(value)]})" if int(value) in named else ""
        except (TypeError, ValueError):
            pass
        rows.append((var.name + ("*" if var.name in params else ""), shown, unit, span, var.variability or "",
                     " ".join((var.description or "").split())))
    print(f"  parameters ({len(rows)}; * set by the system, else the FMU's start):")
    widths = [max(len(r[i]) for r in rows) for i in range(5)] if rows else [0] * 5
    for r in rows:
        print("    " + "  ".join(f"{x:<{w}s}" for x, w in zip(r[:5], widths)) + f"  {r[5]}")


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
        from ..registry import available_fmus, fmu_path

        paths = [fmu_path(n) for n in available_fmus()]
    bad = 0
    for p in dict.fromkeys(paths):
        problems = validate_fmu(str(p))
        print(f"{p.name}: {'no problems' if not problems else f'{len(problems)} problem(s)'}")
        for prob in problems:
            print(f"  {prob}")
        bad += bool(problems)
    return 1 if bad else 0


def cmd_export(args):
    """wriggle export: a system as .ssp (FMUs inside), .ssd, or one FMU."""
    from wriggle.orchestrator.ssp import write_ssd, write_ssp

    system = apply_options(resolve(args.system), args)
    out = output_file(args.out, inputs_of(system), option="the output")
    if args.omit and out.suffix.lower() != ".fmu":
        raise WriggleError("--omit: only an exported .fmu leaves components out")
    if out.suffix.lower() == ".ssd":
        write_ssd(system, out, fmu_dir=out.parent / "resources")
    elif out.suffix.lower() == ".ssp":
        write_ssp(system, out)
    elif out.suffix.lower() == ".fmu":
        from wriggle.orchestrator.export import export_fmu

        from fmpy import read_model_description

        export_fmu(system, out, omit=[n.strip() for n in (args.omit or "").split(",") if n.strip()])
        md = read_model_description(str(out))
        inputs = [v.name for v in md.modelVariables if v.causality == "input"]
        print(f"{out}: {len(inputs)} inputs ({', '.join(inputs) or 'none'}), "
              f"{sum(v.causality == 'output' for v in md.modelVariables)} outputs, "
              f"{sum(v.causality == 'parameter' for v in md.modelVariables)} parameters")
    else:
        raise WriggleError(f"{out}: the output must end in .ssp (zipped, FMUs inside), .ssd or .fmu (the whole "
                           "system as one FMI 2.0 FMU)")
    print(f"wrote {out}")
    return 0


def cmd_crosscheck(args):
    """wriggle crosscheck: this master against libcosim, Ecos and fmusim replays."""
    from ..analysis import wriggle_effect
    from wriggle.orchestrator import crosscheck as cc

    if args.fmi_cross_check:
        return fmi_cross_check(args)
    if not args.system:
        raise WriggleError("crosscheck: name a system, or write the FMI Cross-Check layout with --fmi-cross-check DIR")
    system = apply_options(resolve(args.system), args)
    system.check()
    stop = system.stop_time if args.stop_time is None else args.stop_time
    print(f"crosscheck of {system.name} over t = {system.start_time:g} .. {stop:g} s, step {args.step or system.step:g} s"
          + ("" if args.stop_time is not None else " (its default experiment)"))
    engines = [e.strip() for e in args.engines.split(",") if e.strip()]
    unknown = [e for e in engines if e not in ("libcosim", "ecos", "fmusim")]
    if not engines:
        raise WriggleError("--engines: no engine named; choose from libcosim, ecos, fmusim")
    if unknown:
        raise WriggleError(f"--engines: unknown engine(s) {', '.join(unknown)}; choose from libcosim, ecos, fmusim")
    try:
        results = cc.crosscheck(system, stop_time=stop, step=args.step, engines=engines,
                                progress=lambda msg: print(f"  {msg}", file=sys.stderr, flush=True),
                                effect=wriggle_effect(system, stop))
    except cc.CrosscheckError as exc:
        raise WriggleError(str(exc)) from None
    for c in results:
        print()
        print(c.report(all_rows=args.all))
    refused = [c for c in results if c.refusal]
    bad = [c for c in results if not c.refusal and not c.agrees]
    print()
    if not results:
        print(f"agreement: NOT SHOWN (nothing was compared: none of {', '.join(engines)} could run here)")
        return 1
    if refused:
        print(f"agreement: NOT SHOWN ({len(refused)} comparison(s) cannot support it: {refused[0].refusal})")
    elif bad:
        print(f"agreement: NO ({', '.join(c.engine for c in bad)})")
    else:
        print(f"agreement: yes, {len(results)} comparisons, every signal within {cc.RTOL:g} of its range")
    return 0 if not refused and not bad else 1


def fmi_cross_check(args):
    """wriggle crosscheck --fmi-cross-check DIR: the shipped FMUs in the FMI Cross-Check's form."""
    from wriggle import fmi_cross_check_sources
    from wriggle.orchestrator import crosscheck as cc

    if args.system:
        raise WriggleError("--fmi-cross-check writes every shipped FMU; name no system")
    try:
        import scipy  # noqa: F401 - FMPy's cross-check validation needs it
    except ImportError:
        raise WriggleError("--fmi-cross-check: FMPy's cross-check validation needs scipy (pip install scipy, or "
                           "wriggle's [crosscheck] extra)") from None
    root = Path(args.fmi_cross_check)
    if root.exists() and not root.is_dir():
        raise WriggleError(f"--fmi-cross-check {root}: not a folder")
    models, (fmus, results, problems) = fmi_cross_check_sources.write(
        root, fmusim=cc.find_fmusim(), progress=lambda msg: print(f"  {msg}", flush=True))
    passed = sum(v == "passed" for m in models for v in m.results.values())
    ran = sum(1 for m in models for v in m.results.values() if not v.startswith("not run"))
    print(f"{len(models)} FMUs in {root}/fmus, {ran} importer results in {root}/results, {passed} passed FMPy's "
          f"cross-check validation")
    print(f"FMPy's validate_vendor_repo: {len(problems)} problems ({fmus} model and {results} result folders seen; "
          f"it checks those of FMI 1.0 and 2.0)")
    for p in problems:
        print(f"  {p}")
    return 0 if not problems and passed == ran else 1


def cmd_fmus(args):
    """wriggle fmus: the FMUs this installation ships, with the instance names the systems give them."""
    from fmpy import read_model_description

    from ..registry import FMU_DIR
    from ..registry import INSTANCE_OF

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


def add(sub):
    """The commands on systems, on the subparsers ``sub``."""
    p = sub.add_parser("run", help="run a system (shipped name, .ssd/.ssp, or a single FMU), results to CSV")
    p.add_argument("system", help=system_help())
    system_options(p)
    p.add_argument("--stop-time", type=finite, help=STOP_HELP)
    p.add_argument("--start-time", type=finite, help="s (default: the system's)")
    p.add_argument("--step", type=finite, help=STEP_HELP)
    p.add_argument("--output-interval", type=finite, help="s between CSV rows (default: every step)")
    p.add_argument("--variables", help="comma-separated <instance>.<variable> to record (default: every output)")
    p.add_argument("--algorithm", choices=list(algorithms()), default="gauss-seidel",
                   help="; ".join(f"{name}: {about}" for name, about in algorithms().items()) + " (default: gauss-seidel)")
    p.add_argument("--input", action="append", metavar="INSTANCE.VAR=FILE.csv",
                   help="play a signal into an unconnected Real input: a CSV with the header time,<name> (SI units; "
                        "a name ending in _deg is in degrees), held from each time on")
    p.add_argument("--input-file", action="append", metavar="FILE.csv",
                   help="play a CSV of time and input columns (named <instance>.<input>, or the input's name where "
                        "one component has it; FMPy's and fmusim's form): continuous Float inputs interpolated "
                        "linearly, every other input held from each row's time on")
    p.add_argument("--log", choices=list(LOG_LEVELS), default="error",
                   help="the FMUs' log messages: off (their logging off), error (the default: a failure shows the "
                        "failing FMU's last error, a Python traceback included), warning or all (those messages "
                        "and worse, or every one, on stderr as they come, each with its instance)")
    p.add_argument("--max-steps", type=finite, default=1e9,
                   help="refuse a run of more communication steps than this (default %(default)g)")
    p.add_argument("--metric", action="append", metavar="METRIC", help=METRIC_HELP)
    p.add_argument("--out", help="results file (default: results/<system>.csv, from the system's name made safe): .csv "
                                 "(streamed), .mat (the Dymola result format) or .parquet, by its suffix; written "
                                 "beside it and renamed when complete, <stem>.partial<suffix> if the run stops")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("info", help="components, ports, connections and parameters of a system")
    p.add_argument("system", help=system_help())
    p.add_argument("--parameters", action="store_true",
                   help="also list every parameter of each component: value, unit, range, variability, description")
    system_options(p)
    p.set_defaults(func=cmd_info)

    p = sub.add_parser("validate", help="fmpy validation of every FMU of a system (or of FMU files)")
    p.add_argument("target", nargs="*", help="systems or .fmu files (default: every shipped FMU)")
    extraction_options(p)
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("export", help="write a system as .ssp (FMUs inside), .ssd, or one FMU (.fmu)")
    p.add_argument("system", help=system_help())
    p.add_argument("out", help="the file to write: .ssp (zipped, FMUs inside), .ssd (FMUs copied to resources/), or "
                               ".fmu (the whole system as one FMI 2.0 co-simulation FMU, for tools without SSP)")
    system_options(p)
    p.add_argument("--omit", metavar="INSTANCE[,INSTANCE]",
                   help="(.fmu) leave these components out: --omit controller exports the plant, whose inputs "
                        "the controller fed become the FMU's inputs, for a controller of your own")
    p.set_defaults(func=cmd_export)

    p = sub.add_parser("crosscheck", help="compare this master with libcosim, Ecos and per-FMU fmusim replays over "
                                          "the whole experiment")
    p.add_argument("system", nargs="?", help=system_help())
    system_options(p)
    p.add_argument("--stop-time", type=finite, help="s (default: the system's, the whole default experiment)")
    p.add_argument("--step", type=finite, help=STEP_HELP)
    p.add_argument("--fmi-cross-check", metavar="DIR",
                   help="instead: write the shipped FMUs (FMI 2.0 and 3.0) in the FMI Cross-Check's repository layout "
                        "under DIR, with inputs from a shipped closed loop, and the results of this master, FMPy, "
                        "fmusim, libcosim and Ecos on them (passed where FMPy's validation passes)")
    p.add_argument("--engines", default="libcosim,ecos,fmusim",
                   help="the other FMI tools to compare with, comma-separated (default: %(default)s)")
    p.add_argument("--all", action="store_true", help="list every signal, not only the farthest")
    p.set_defaults(func=cmd_crosscheck)

    p = sub.add_parser("fmus", help="list the FMUs this installation ships")
    p.set_defaults(func=cmd_fmus)
