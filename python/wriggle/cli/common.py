"""What every command of the command line shares: the argument vocabulary (--set, --swap,
--fmi, --stop-time, --step, --out and the extraction limits), how a system is named on the
command line (a shipped name, an .ssd/.ssp file, or one FMU), signals, and exit codes."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from wriggle.errors import WriggleError
from wriggle.orchestrator.errors import CosimError
from wriggle.orchestrator.python_components import is_python_source
from wriggle.orchestrator.units import DEG_PER_RAD, parse_quantity
from ..registry import INSTANCE_OF
from .. import catalogue
from ..systems import shipped


def system_help():
    """The help of a SYSTEM argument, listing the catalogue's systems."""
    variants = [n for n in catalogue.NAMES if n not in catalogue.SHIPPED]
    return (f"a shipped system ({', '.join(catalogue.SHIPPED)}) or a variant ({', '.join(variants)}), an .ssd/.ssp "
            f"file, or a single FMU (a .fmu path or a name that wriggle fmus lists)")


METRIC_HELP = ("what each run is measured by (repeat for several): KIND:INSTANCE.VAR[@T0:T1][,band=B][,target=R], KIND "
               "one of final, mean, rms, peak, min, max, excursion (a+b+c: a distance), settling (band=, s), "
               "overshoot (%%), e.g. rms:rigid_body.roll@1:2 or settling:rigid_body.roll,band=1deg,target=0; or "
               "FILE.py:function, a function of the result returning a number; NAME=... names it")
STEP_HELP = "communication step in s (default: the system's; 1e-4 in the shipped ones)"
SET_HELP = ("set a parameter or start value (repeat for several): SI units, or a number with a unit (10deg, 5deg/s, "
            "2ms, 0.5uN.m), or a named value (controller.mode=torque)")
STOP_HELP = "s (default: the system's)"


def finite(text):
    """An argparse type for a number that must be finite (nan and inf are refused at the edge)."""
    import math

    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return x


def degrees(text):
    """An argparse type for angles given at the user's edge in degrees: 10 or 10deg, or in
    radians with a suffix (0.17rad); returns degrees."""
    text = text.strip()
    try:
        if text and (text[-1].isdigit() or text[-1] == "."):
            return finite(text)
        x = parse_quantity(text, "rad", "angle") * DEG_PER_RAD
        return finite(repr(x))
    except (ValueError, CosimError) as exc:
        raise argparse.ArgumentTypeError(str(exc).replace("angle: ", "")) from None


class Terminated(KeyboardInterrupt):
    """SIGTERM, outside the commands that turn it into a stop request."""


class Parser(argparse.ArgumentParser):
    """Argument errors as one line, naming the command and where its help is."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


# ---------------------------------------------------------------- systems and FMUs by name

def shipped_fmu_names():
    """The names ``wriggle fmus`` lists: RigidBody (FMI 2.0), fmi3/RigidBody (its FMI 3.0 version), ..."""
    from ..registry import available_fmus

    return available_fmus() + [f"fmi3/{n}" for n in available_fmus(3)]


def fmu_file(spec, what):
    """An FMU file from a path or from a name that ``wriggle fmus`` lists; WriggleError naming
    both kinds of choice otherwise."""
    from ..registry import fmu_path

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
    from wriggle.orchestrator.system import Component, System

    comp = Component("x", path)
    md = comp.md
    model = (md.coSimulation or md.modelExchange).modelIdentifier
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
    from wriggle.orchestrator.ssp import load

    if spec in catalogue.NAMES:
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
    raise WriggleError(f"{spec!r} is neither a shipped system ({', '.join(catalogue.NAMES)}), an .ssd/.ssp file nor an FMU "
                       f"(a .fmu path or one of: {', '.join(shipped_fmu_names())})")


def inputs_of(system):
    """The files a command reads for this system: its .ssd/.ssp and its FMUs."""
    return [getattr(system, "source_file", None)] + [c.fmu for c in system.components.values()]


def output_file(out, inputs, option="--out", suffixes=None):
    """``out``, checked before anything runs (files.check_output: not an input, not a folder;
    its suffix one of ``suffixes``, the formats the command writes, if given). That it replaces
    an earlier file is said as the run starts writing (announce_replacing)."""
    from wriggle.orchestrator.files import check_output

    check_output(out, inputs, option)
    if suffixes and Path(out).suffix.lower() not in suffixes:
        what = (f"{suffixes[0]} (a file of another name would hold text of that format)" if len(suffixes) == 1 else
                f"{', '.join(suffixes)}, the format chosen by the suffix")
        raise WriggleError(f"{option} {out}: this command writes {what}, not {Path(out).suffix or 'a file without a suffix'}")
    return Path(out)


def note_replacing(path):
    """The command line's note, as a run starts writing over an earlier file."""
    print(f"note: {path} exists; this run replaces it once it completes", file=sys.stderr, flush=True)


def input_files(args):
    """The files named by --input INSTANCE.VAR=FILE and --input-file FILE, which no output may
    overwrite."""
    return ([Path(item.partition("=")[2]) for item in getattr(args, "input", None) or [] if "=" in item]
            + [Path(item) for item in getattr(args, "input_file", None) or []])


def default_out(pattern, system):
    """A default output path from the system's name, sanitized: a name inside a file never
    decides where anything is written (results/<name>.csv at most)."""
    from wriggle.orchestrator.files import default_name

    return Path("results") / pattern.format(default_name(system.name))


def apply_options(system, args):
    """--fmi, --swap and --set of a command, applied to the system in that order."""
    if getattr(args, "fmi", None) == 3:
        from ..systems import use_fmi_version

        use_fmi_version(system, 3)
    for item in getattr(args, "swap", None) or []:
        inst, sep, path = item.partition("=")
        if not sep or not inst or not path:
            raise WriggleError(f"--swap {item!r}: expected <instance>=<path to FMU> or <instance>=<file.py>:<Class>")
        dropped = system.swap(inst, path if is_python_source(path) else fmu_file(path, f"--swap {item}"))
        if dropped:
            print(f"note: {inst}: its new model lacks the parameters {', '.join(dropped)}; they were dropped",
                  file=sys.stderr)
    for item in getattr(args, "solver", None) or []:
        inst, sep, spec = item.partition("=")
        if not sep or not inst or not spec:
            raise WriggleError(f"--solver {item!r}: expected <instance>=<solver>[,<setting>=<value>...] "
                               f"(dopri5, rosenbrock,rtol=1e-4, euler,step=1e-3)")
        system.use_solver(inst, parse_solver(spec, f"--solver {item}"))
    for key, value in parse_settings(getattr(args, "set", None)):
        system.set(key, value)
    return system


def parse_solver(spec, what):
    """A Solver from NAME[,SETTING=VALUE...] (the settings of model_exchange.Solver)."""
    from wriggle.orchestrator.model_exchange import Solver

    name, *rest = [part.strip() for part in spec.split(",")]
    settings = {"name": name}
    for part in rest:
        key, sep, value = part.partition("=")
        if not sep:
            raise WriggleError(f"{what}: expected SETTING=VALUE after the solver's name, got {part!r}")
        settings[key.strip()] = value.strip()
    return Solver.from_settings(settings, what)


def parse_settings(items):
    """--set items as [(key, value text)]."""
    out = []
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep:
            raise WriggleError(f"--set {item!r}: expected <instance>.<variable>=<value>")
        out.append((key.strip(), value.strip()))
    return out


def parse_inputs(items, files=(), system=None):
    """--input INSTANCE.VAR=FILE.csv items as {key: [(t, value)]}: a CSV of time and value
    (header time,<name>; a name ending in _deg is in degrees, else SI units); and the columns of
    --input-file FILE.csv items (input_file.read_input_file). An input is played from one of
    them."""
    from wriggle.orchestrator.files import read_signal
    from wriggle.orchestrator.input_file import read_input_file

    out = {}
    for path in files or []:
        for key, signal in read_input_file(path, system).items():
            if key in out:
                raise WriggleError(f"--input-file {path}: {key} is played by another input file too")
            out[key] = signal
    for item in items or []:
        key, sep, path = item.partition("=")
        if not sep or "." not in key or not path:
            raise WriggleError(f"--input {item!r}: expected <instance>.<input>=<file.csv>")
        if key.strip() in out:
            raise WriggleError(f"--input {key.strip()}: the input is played by an input file too")
        try:
            out[key.strip()] = read_signal(path)
        except ValueError as exc:
            raise WriggleError(f"--input {key}: {exc}") from None
    return out


def variables_of(args):
    """--variables as a list of names, or None."""
    if not getattr(args, "variables", None):
        return None
    return [v.strip() for v in args.variables.split(",") if v.strip()]


# ---------------------------------------------------------------- signals and exit codes

def stop_on_signals():
    """SIGINT and SIGTERM become a stop request that the master (and a sweep) honours at its
    next block of steps: the rows so far are kept and the exit code says which signal."""
    import signal

    from wriggle.orchestrator.master import StopRequest

    def stop(signum, frame):
        StopRequest.request(f"interrupted by {signal.Signals(signum).name}")

    StopRequest.clear()
    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)


def exit_code(reason):
    """130 for an interrupt (SIGINT), 143 for SIGTERM."""
    return 143 if "SIGTERM" in (reason or "") else 130


# ---------------------------------------------------------------- shared options

def system_options(p, swap=True):
    """--swap and --fmi (unless swap is False), --set and the extraction limits."""
    if swap:
        p.add_argument("--swap", action="append", metavar="INSTANCE=FMU",
                       help="replace a component's FMU: a path, a name that wriggle fmus lists, or a Python "
                            "class as FILE.py:CLASS (--swap wing_aero=WingAeroQuasiSteady, --swap "
                            "rigid_body=fmi3/RigidBody, --swap controller=examples/pd_controller.py:PDController)")
        p.add_argument("--solver", action="append", metavar="INSTANCE=SOLVER",
                       help="run a component through its FMU's Model Exchange interface with this solver: "
                            "dopri5 (adaptive, the default), rosenbrock (stiff models) or euler, with settings "
                            "after commas (--solver ball=dopri5,rtol=1e-9 --solver lag=euler,step=1e-4; rtol, "
                            "atol, event_tolerance, max_step, step)")
        p.add_argument("--fmi", type=int, choices=(2, 3), default=2,
                       help="run the shipped FMUs of the system in this FMI version (default 2; the same "
                            "models and numbers)")
    p.add_argument("--set", action="append", metavar="INSTANCE.VAR=VALUE", help=SET_HELP)
    extraction_options(p)


def extraction_options(p):
    """Adds --max-extract-size and --max-extract-members to a subcommand."""
    from wriggle.orchestrator.files import LIMITS

    p.add_argument("--max-extract-size", metavar="SIZE",
                   help=f"largest uncompressed size of an .ssp or .fmu to extract, in bytes or with a unit "
                        f"(500MB, 4GiB; default {LIMITS.extract_bytes >> 30} GiB)")
    p.add_argument("--max-extract-members", type=int, metavar="N",
                   help=f"most members of an .ssp or .fmu to extract (default {LIMITS.members})")


def apply_limits(args):
    """Applies --max-extract-size and --max-extract-members to files.LIMITS."""
    from wriggle.orchestrator.files import LIMITS, parse_size

    if getattr(args, "max_extract_size", None):
        try:
            LIMITS.extract_bytes = parse_size(args.max_extract_size)
        except ValueError as exc:
            raise WriggleError(f"--max-extract-size: {exc}") from None
    if getattr(args, "max_extract_members", None) is not None:
        if args.max_extract_members < 1:
            raise WriggleError(f"--max-extract-members {args.max_extract_members}: must be at least 1")
        LIMITS.members = args.max_extract_members
