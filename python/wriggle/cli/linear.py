"""A control designer's commands: ``linearize`` (the plant's linear model about hover) and
``response`` (the closed loop's frequency response, by sine dwell)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from wriggle.errors import WriggleError
from wriggle.orchestrator.units import DEG_PER_RAD, RAD_PER_DEG, parse_quantity
from .common import system_help, apply_options, default_out, degrees, finite, inputs_of, output_file, resolve, \
    system_options


def cmd_linearize(args):
    """wriggle linearize: the plant's A, B, C, D about hover, its modes printed, the model to .npz."""
    from .. import control_design
    from wriggle.orchestrator.files import written_beside

    system = apply_options(resolve(args.system), args)
    out = output_file(Path(args.out) if args.out else default_out("{}-linear.npz", system), inputs_of(system))
    if out.suffix != ".npz":
        raise WriggleError(f"--out {out}: the linear model is written as .npz (numpy's np.load reads it)")
    outputs = [k.strip() for k in args.outputs.split(",")] if args.outputs else None
    model = control_design.linearize(system, outputs=outputs, interval=args.interval)
    model, idle = model.without_idle_inputs()
    if model.at_rest():
        where = "about hover (an equilibrium: over the interval no state moves by more than its perturbation)"
    else:
        name, rate, moved = model.fastest_moving()
        where = (f"about its start state, which is not an equilibrium: there {name} changes at {rate:.4g} "
                 f"{model.units.get(name, '')} per s, {moved:.3g} times its perturbation over the interval; the "
                 f"modes describe the motion about that moving point")
    print(f"{system.name}: the plant (the system without its controller) linearized {where}, by central "
          f"differences over {model.interval * 1e3:g} ms runs through the master")
    print("  operating inputs (the controller's at the start): "
          + ", ".join(f"{k} = {v:.6g} {model.units.get(k, '')}".rstrip() for k, v in zip(model.inputs, model.u0)))
    if idle:
        print(f"  inputs with no effect on the states or outputs, left out: {', '.join(idle)}")
    late = [f"{k} {d * 1e3:g} ms" for k, d in zip(model.inputs, model.dead_time) if d > 0]
    if late:
        print(f"  dead times (an input first moves a state this long after it is set; B is the plant's after "
              f"it: dx/dt = A dx + B du(t - dead time)): {', '.join(late)}")
    print(f"  states: {', '.join(model.states)} (SI units)")
    print(f"  outputs: {', '.join(model.outputs)}")
    if args.matrices:
        for name, M, rows, cols in (("A", model.A, model.states, model.states), ("B", model.B, model.states,
                                                                                 model.inputs)):
            print(f"  {name} (rows: {', '.join(r.split('.')[-1] for r in rows)}; columns: "
                  f"{', '.join(c.split('.')[-1] for c in cols)})")
            for row in M:
                print("    " + " ".join(f"{x:+.4e}" for x in row))
    print("  modes (eigenvalues of A), least stable first:")
    for line in control_design.describe_modes(model):
        print(f"    {line}")
    unstable = model.unstable()
    shown = sorted({round(abs(lam.imag) / (2 * math.pi), 3) for lam, _, _ in unstable})
    print(f"  open loop{' at hover' if model.at_rest() else ''}: {len(unstable)} unstable eigenvalue(s)"
          + (f", oscillating at {', '.join(f'{f:g}' for f in shown)} Hz" if shown else ""))
    with written_beside(out) as tmp:
        model.save(tmp)
    print(f"A, B, C, D with names, units and the operating point -> {out} (np.load; "
          f"scipy.signal.StateSpace(A, B, C, D) or control.ss(A, B, C, D))")
    return 0


def frequencies(text):
    """'LOW:HIGH:N' (N log-spaced, Hz) or a comma-separated list of Hz."""
    try:
        if ":" in text:
            lo, hi, n = text.split(":")
            lo, hi, n = float(lo), float(hi), int(n)
            if not (0 < lo < hi and math.isfinite(hi) and 2 <= n <= 1000):
                raise ValueError
            return list(np.geomspace(lo, hi, n))
        out = [float(x) for x in text.split(",")]
        if not out or not all(math.isfinite(f) and f > 0 for f in out):
            raise ValueError
        return sorted(out)
    except ValueError:
        raise WriggleError(f"--frequencies {text!r}: LOW:HIGH:N (N log-spaced frequencies, Hz, 0 < LOW < HIGH, "
                           f"2 <= N <= 1000) or a comma-separated list of positive Hz") from None


def cmd_response(args):
    """wriggle response: the closed loop's gain and phase from attitude setpoint to attitude, or
    from any input or tunable parameter to any outputs (--input, --output)."""
    from .. import control_design

    system = apply_options(resolve(args.system), args)
    out = Path(args.out) if args.out else default_out("{}-response", system)
    csv_path = output_file(out / "response.csv", inputs_of(system))
    png_path = output_file(out / "bode.png", inputs_of(system))
    if args.input:
        return _response_of_input(args, system, csv_path, png_path)
    pairs = dict(control_design.COMMANDED_PAIRS)
    if args.pair:
        pairs = {}
        for item in args.pair:
            a, sep, b = item.partition("=")
            if not sep or "." not in b or ("." not in a and a not in control_design.COMMANDED):
                raise WriggleError(f"--pair {item!r}: expected <signal>=<instance>.<output>, the signal "
                                   f"{' or '.join(control_design.COMMANDED)} or <instance>.<variable>")
            for key in (a, b):
                if key not in control_design.COMMANDED:
                    inst, _, var = key.partition(".")
                    system.component(inst).variable(var)
            pairs[a] = b
    freqs = frequencies(args.frequencies)
    amplitude = degrees(args.amplitude or "2")
    print(f"{system.name}: the closed loop's response by sine dwell, the controller's wriggle at each frequency, "
          f"{amplitude:g} deg setpoint amplitude on roll and pitch, read over "
          f"{control_design.MEASURE_PERIODS} periods after at least {control_design.SETTLE_S:g} s")
    names = [f"{a} -> {b}" for a, b in pairs.items()]
    print("  " + "; ".join(f"({j + 1}) {n}" for j, n in enumerate(names)))
    print(f"  {'Hz':>7}  " + "  ".join(f"{f'({j + 1}) gain':>14} {'phase (deg)':>11}" for j in range(len(names))))

    def show(f, gains):
        print(f"  {f:7.3f}  " + "  ".join(f"{abs(g):14.4f} {math.degrees(np.angle(g)):+11.1f}" if g != 0 else
                                          f"{'0':>14} {'(none)':>11}" for g in gains.values()), flush=True)

    rows = control_design.response(system, freqs, amplitude * RAD_PER_DEG, pairs, progress=show)
    _write_response(rows, names, csv_path, png_path, f"{system.name}: closed loop, measured by sine dwell")
    return 0


def _peak_line(name, f, g):
    if g == 0:
        return f"  {name}: no response at any measured frequency (gain 0; phase undefined)"
    return (f"  peak of {name}: gain {abs(g):.4g} ({20 * math.log10(abs(g)):+.1f} dB) at {f:.3g} Hz, phase "
            f"{np.angle(g) * DEG_PER_RAD:+.1f} deg")


def _write_response(rows, names, csv_path, png_path, title):
    """The peaks printed, response.csv (gain and phase per pair; a pair with no response: gain 0,
    phase empty) and bode.png."""
    import csv

    from .. import control_design
    from wriggle.orchestrator.files import written_beside

    for pair, name in zip(rows[0][1], names):
        print(_peak_line(name, *control_design.peak(rows, pair)))
    with written_beside(csv_path) as tmp:
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["frequency_Hz"] + [x for n in names for x in (f"{n} gain", f"{n} phase_deg")])
            for f, gains in rows:
                w.writerow([repr(f)] + [x for g in gains.values()
                                        for x in (repr(abs(g)), repr(math.degrees(np.angle(g))) if g != 0 else "")])
    with written_beside(png_path) as tmp:
        control_design.bode(rows, tmp, title)
    print(f"-> {csv_path}, {png_path}")


def _response_of_input(args, system, csv_path, png_path):
    """wriggle response --input X --output Y: a sine added to any input (unconnected, or connected:
    added to what its connection brings), read at any recorded output (the engine's sine_dwell);
    with the connection's source among the outputs, the loop gain broken there."""
    from wriggle.orchestrator import sine_dwell
    from wriggle.orchestrator.units import variable_unit

    if args.pair:
        raise WriggleError("--pair and --input: give the pairs of the controller's wriggle, or an input and outputs")
    outputs = [k.strip() for item in (args.output or []) for k in item.split(",") if k.strip()]
    if not outputs:
        raise WriggleError("--input needs --output <instance>.<variable> (repeat, or comma-separated)")
    inst, _, var = args.input.partition(".")
    unit = variable_unit(system.component(inst).variable(var))
    if args.amplitude is None:
        raise WriggleError(f"--input {args.input}: give --amplitude, in its unit ({unit or 'none'}) or with a unit")
    amplitude = parse_quantity(args.amplitude, unit, "--amplitude")
    freqs = frequencies(args.frequencies)
    names = [f"{args.input} -> {o}" for o in outputs]
    print(f"{system.name}: the response by sine dwell, {amplitude:g} {unit} added to {args.input} at each frequency, "
          f"read over {sine_dwell.PERIODS} periods after at least {sine_dwell.SETTLE_PERIODS} periods and "
          f"{sine_dwell.SETTLE_TIME:g} s")
    print("  " + "; ".join(f"({j + 1}) {n}" for j, n in enumerate(names)))

    def show(f, gains):
        print(f"  {f:7.3f}  " + "  ".join(f"{abs(g):14.4g} {math.degrees(np.angle(g)):+11.1f}" if g != 0 else
                                          f"{'0':>14} {'(none)':>11}" for g in gains.values()), flush=True)

    rows = sine_dwell.response(system, args.input, outputs, freqs, amplitude, progress=show)
    rows = [(f, {(args.input, o): g for o, g in gains.items()}) for f, gains in rows]
    source = sine_dwell.source_of(system, args.input)
    if source in outputs:  # the loop broken at the input: its gain, from its source's response
        loop = f"loop gain broken at {args.input}"
        names.append(loop)
        rows = [(f, {**gains, (args.input, loop): sine_dwell.loop_gain(gains[(args.input, source)])})
                for f, gains in rows]
        print(f"  the loop broken at {args.input} (fed by {source}): L = -G / (1 + G), G the response of {source}")
        for f, gains in rows:
            L = gains[(args.input, loop)]
            print(f"  {f:7.3f}  |L| {abs(L):10.4g}  phase {math.degrees(np.angle(L)):+7.1f} deg")
        crossing = sine_dwell.crossover([(f, g[(args.input, loop)]) for f, g in rows])
        if crossing:
            print(f"  crossover (|L| = 1) at {crossing[0]:.3g} Hz, phase margin {crossing[1]:.1f} deg")
        else:
            print("  |L| does not cross 1 over these frequencies")
    _write_response(rows, names, csv_path, png_path, f"{system.name}: {args.input} to its outputs, by sine dwell")
    return 0


def add(sub):
    """The control designer's commands, on the subparsers ``sub``."""
    p = sub.add_parser("linearize", help="the plant's linear model about hover (A, B, C, D), its modes, to .npz")
    p.add_argument("system", help=system_help() + " (a flight system with stroke-averaged wings)")
    system_options(p)
    p.add_argument("--outputs", help="comma-separated <instance>.<variable> outputs of the model (default: the "
                                     "body's twelve states)")
    p.add_argument("--interval", type=finite, help="s each perturbed run lasts (default: 10 steps)")
    p.add_argument("--matrices", action="store_true", help="also print A and B")
    p.add_argument("--out", help="the .npz to write (default: results/<system>-linear.npz)")
    p.set_defaults(func=cmd_linearize)

    p = sub.add_parser("response", help="the closed loop's frequency response from attitude setpoint to attitude, "
                                        "by sine dwell through the master; a Bode plot")
    p.add_argument("system", help=system_help() + " (a flight system: its controller's wriggle is the sine)")
    system_options(p)
    p.add_argument("--frequencies", default="1:30:24", help="LOW:HIGH:N log-spaced Hz, or a list (default %(default)s)")
    p.add_argument("--amplitude",
                   help="the sine's amplitude: of the wriggle's roll and pitch setpoints in deg (default 2), or with "
                        "--input in that input's unit or with a unit (0.1uN.m)")
    p.add_argument("--input", metavar="INSTANCE.INPUT",
                   help="instead of the controller's wriggle: add the sine to this input of any system (a setpoint, a "
                        "command, a disturbance: unconnected, or connected, where it is added to what the connection "
                        "brings and the loop gain broken there is given) or tunable Real parameter (set every step)")
    p.add_argument("--output", action="append", metavar="INSTANCE.VAR",
                   help="with --input: a recorded variable to read the response at (repeat, or comma-separated)")
    p.add_argument("--pair", action="append", metavar="INSTANCE.VAR=INSTANCE.VAR",
                   help="a signal and the response to it (repeat): the signal wriggle:roll or wriggle:pitch (the "
                        "commanded wriggle, the default pairs with rigid_body.roll and rigid_body.pitch) or a recorded "
                        "variable (controller.roll_setpoint=rigid_body.roll: the attitude loop alone)")
    p.add_argument("--out", help="the folder for response.csv and bode.png (default: results/<system>-response)")
    p.set_defaults(func=cmd_response)
