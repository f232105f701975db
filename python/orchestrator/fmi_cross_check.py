"""FMUs in the FMI Cross-Check's form: the repository layout of the standard's cross-check rules
(https://github.com/modelica/fmi-cross-check), for one component of a system at a time, and the
results of the importers that run them.

    fmus/<FMI version>/cs/<platform>/<tool>/<tool version>/<Model>/
        <Model>.fmu       the FMU
        <Model>_in.csv    its inputs as they were in a closed loop of the system, every step
        <Model>_ref.csv   its outputs when run alone from its own start values on those inputs
                          (this master, the reference of the check)
        <Model>_ref.opt   StepSize, StartTime, StopTime, RelTol
        ReadMe.txt        where the inputs come from, how the reference was made
    results/<FMI version>/cs/<platform>/<importer>/<importer version>/<tool>/<tool version>/<Model>/
        <Model>_out.csv   the importer's result on the same inputs
        ReadMe.txt        how it was run
        passed            only where FMPy's cross-check validation (validate_result) passes

Column names are the FMU's variable names. The importers: this master, FMPy, fmusim (where it
is built) for both FMI versions, and libcosim and Ecos (where installed) for FMI 2.0 (they
load FMI 2.0 only). A missing importer is named in the returned report, never faked.
"""
from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import CosimError
from .files import check_replaceable, folder_inside, write_text, written_beside
from .input_file import read_input_file
from .master import run
from .other_engines import ecos_available, ecos_rows, libcosim_rows
from .results import csv_line
from .system import System

PLATFORM = "linux64"
START_ROW = dict.fromkeys(("libcosim", "Ecos"), " (the row at the start time is the FMU's initial outputs as wriggle "
                                               "read them: the engine's rows start after its first step)")
REL_TOL = 1e-6


@dataclass
class Model:
    """One FMU written in the layout: where, and what its files hold."""
    folder: Path
    name: str
    fmi_version: str
    inputs: list
    outputs: list
    start: float
    stop: float
    step: float
    results: dict = field(default_factory=dict)  # importer -> "passed" or why not
    deviation: dict = field(default_factory=dict)  # importer -> largest |result - reference| / range of a column


def _write_csv(path, time, columns, names):
    with written_beside(path) as tmp, open(tmp, "x", newline="") as f:
        f.write(csv_line(["time"] + list(names)))
        np.savetxt(f, np.column_stack([time] + list(columns)), fmt="%.17g", delimiter=",")


def write_model(root, system, instance, tool, tool_version, stop_time, step=None, why=""):
    """Writes the layout's model folder for the component ``instance`` of ``system``: its
    inputs (every Real input, connected or not) recorded over the closed loop from the
    system's start to ``stop_time`` (an FMU without inputs gets no _in.csv) and its reference
    from this master running the FMU alone on them. Returns the Model."""
    comp = system.component(instance)
    md = comp.md
    version = "3.0" if str(md.fmiVersion).startswith("3") else "2.0"
    name = md.modelName if md.modelName.isidentifier() else comp.fmu.stem
    step = step or system.step
    start = system.start_time
    folder = folder_inside(root, "fmus", version, "cs", PLATFORM, tool, tool_version, name)
    with written_beside(folder / f"{name}.fmu") as tmp:
        shutil.copyfile(comp.fmu, tmp)
    inputs = [v.name for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    alone = System(name=name)
    alone.add(instance, comp.fmu)
    signals = None
    if inputs:
        loop = run(system, stop_time=stop_time, step=step, variables=[f"{instance}.{v}" for v in inputs],
                   progress=False)
        if not loop.completed:
            raise CosimError(f"{system.name}: the closed loop recording {instance}'s inputs failed: {loop.error}")
        _write_csv(folder / f"{name}_in.csv", loop.time, loop.data.T, inputs)
        signals = read_input_file(folder / f"{name}_in.csv", alone)
    ref = run(alone, stop_time=stop_time, step=step, variables=[f"{instance}.{v}" for v in outputs],
              inputs=signals, progress=False, record="before-inputs")
    if not ref.completed:
        raise CosimError(f"{name} alone on its recorded inputs failed: {ref.error}")
    _write_csv(folder / f"{name}_ref.csv", ref.time, ref.data.T, outputs)
    write_text(folder / f"{name}_ref.opt", f"StepSize,{step!r}\nStartTime,{start!r}\nStopTime,{stop_time!r}\n"
                                            f"RelTol,{REL_TOL!r}\n")
    write_text(folder / "ReadMe.txt",
        f"{name} (FMI {version} co-simulation), exported by {tool} {tool_version}.\n\n"
        f"{name}_in.csv: its inputs as the system '{system.name}' fed them in closed loop, every {step:g} s from "
        f"t = {start:g} to {stop_time:g} s{why}.\n"
        f"{name}_ref.csv: its outputs when run alone from its own start values on those inputs, by {tool}'s "
        f"co-simulation master, with a communication step of {step:g} s: at each communication point the "
        f"outputs are read, then the inputs set to the row of that time (the first row also as start "
        f"values), then the FMU steps.\n")
    return Model(folder, name, version, inputs, outputs, start, stop_time, step)


def _read(path):
    from fmpy.cross_check.validate_vendor_repo import read_csv

    return read_csv(str(path))


def validate(model, out_csv):
    """None where FMPy's cross-check validation of a result against the model's reference
    passes, else its words."""
    from fmpy.cross_check import validate_result

    try:
        result = _read(out_csv)
    except Exception as exc:  # the importer's file does not read as the rules say
        return f"{out_csv.name} does not read as a cross-check result: {exc}"
    return validate_result(result=result, reference=_read(model.folder / f"{model.name}_ref.csv"),
                           t_start=model.start, t_stop=model.stop)


def deviation(model, out_csv):
    """The largest difference of a result from the model's reference over the rows of both,
    relative to each column's range (a stricter measure than FMPy's band: the importers run
    the same binary on the same grid)."""
    def table(path):
        with open(path) as f:
            header = [h.strip().strip('"') for h in f.readline().split(",")]
        return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)

    hr, ref = table(model.folder / f"{model.name}_ref.csv")
    ho, out = table(out_csv)
    if len(out) != len(ref) or np.max(np.abs(out[:, 0] - ref[:, 0])) > 1e-9 * model.step:
        return float("inf")
    worst = 0.0
    for j, name in enumerate(hr[1:], start=1):
        if name not in ho:
            return float("inf")
        span = max(float(np.ptp(ref[:, j])), 1e-300)
        worst = max(worst, float(np.max(np.abs(out[:, ho.index(name)] - ref[:, j]))) / span)
    return worst


def _times(model):
    n = int(round((model.stop - model.start) / model.step))
    return model.start + np.arange(n + 1) * model.step


def _inputs(model):
    path = model.folder / f"{model.name}_in.csv"
    return np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)[:, 1:] if model.inputs else None


def run_ours(model, out):
    s = System(name=model.name)
    s.add("fmu", model.folder / f"{model.name}.fmu")
    signals = read_input_file(model.folder / f"{model.name}_in.csv", s) if model.inputs else None
    r = run(s, stop_time=model.stop, step=model.step, start_time=model.start,
            variables=[f"fmu.{v}" for v in model.outputs], inputs=signals, progress=False, record="before-inputs")
    if not r.completed:
        raise CosimError(r.error)
    _write_csv(out, r.time, r.data.T, model.outputs)


def run_fmpy(model, out):
    from fmpy import simulate_fmu
    from fmpy.util import read_csv

    signals = read_csv(str(model.folder / f"{model.name}_in.csv")) if model.inputs else None
    r = simulate_fmu(str(model.folder / f"{model.name}.fmu"), fmi_type="CoSimulation", start_time=model.start,
                     stop_time=model.stop, step_size=model.step, output_interval=model.step, input=signals,
                     output=model.outputs)
    _write_csv(out, r["time"], [r[v] for v in model.outputs], model.outputs)


def run_fmusim(model, out, fmusim):
    cmd = [fmusim, "--interface-type", "cs", "--start-time", repr(model.start), "--stop-time", repr(model.stop),
           "--output-interval", repr(model.step), "--output-file", str(out)]
    if model.inputs:
        cmd += ["--input-file", str(model.folder / f"{model.name}_in.csv")]
    for v in model.outputs:
        cmd += ["--output-variable", v]
    cmd.append(str(model.folder / f"{model.name}.fmu"))
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        lines = (p.stderr or p.stdout).strip().splitlines()
        raise CosimError(f"fmusim failed: {lines[-1] if lines else p.returncode}")


def run_stepwise(model, out, engine):
    """libcosim or Ecos on the FMU alone: each input set to its row before each step, the
    outputs read after it. Their rows start after the first step (libcosim's observer), or
    before the first inputs reach the FMU (Ecos), so the row at the start is the FMU's initial
    outputs as this master read them, from its start values and the first row of inputs (the
    result's ReadMe.txt says so)."""
    s = System(name=model.name)
    s.add("fmu", model.folder / f"{model.name}.fmu")
    s.step, s.start_time, s.stop_time = model.step, model.start, model.stop
    u = _inputs(model)
    times = _times(model)
    keys = [f"fmu.{v}" for v in model.outputs]
    played = {f"fmu.{v}": u[:, j] for j, v in enumerate(model.inputs)} if model.inputs else None
    rows = (libcosim_rows if engine == "libcosim" else ecos_rows)(s, model.stop, model.step, keys, played)
    first = np.loadtxt(model.folder / f"{model.name}_ref.csv", delimiter=",", skiprows=1, ndmin=2)[0, 1:]
    _write_csv(out, times, np.vstack([first, rows]).T, model.outputs)


def fmusim_version(fmusim):
    """fmusim's version, as ``fmusim --version`` prints it."""
    p = subprocess.run([fmusim, "--version"], capture_output=True, text=True)
    words = (p.stdout or p.stderr).split()
    return words[1] if len(words) > 1 else "unknown"


def importers(our_version, fmusim=None):
    """{importer: (version, runner(model, out) or why it cannot run, FMI versions)}; this master
    is ``wriggle`` at ``our_version``."""
    from importlib.metadata import version

    import fmpy


    out = {"wriggle": (our_version, run_ours, ("2.0", "3.0")), "FMPy": (fmpy.__version__, run_fmpy, ("2.0", "3.0"))}
    out["fmusim"] = ((fmusim_version(fmusim), lambda m, o: run_fmusim(m, o, fmusim), ("2.0", "3.0")) if fmusim
                     else ("", "fmusim is not built (../shared/tools/fmusim/build.sh)", ("2.0", "3.0")))
    try:
        out["libcosim"] = (version("libcosimpy"), lambda m, o: run_stepwise(m, o, "libcosim"), ("2.0",))
    except Exception:
        out["libcosim"] = ("", "libcosimpy is not installed", ("2.0",))
    if ecos_available():
        out["Ecos"] = (version("ecospy"), lambda m, o: run_stepwise(m, o, "ecos"), ("2.0",))
    else:
        out["Ecos"] = ("", "ecospy is not installed or does not load", ("2.0",))
    return out


def run_importers(root, model, tool, tool_version, fmusim=None):
    """Each importer on the model: results/... with _out.csv, ReadMe.txt and, where FMPy's
    validation passes, passed. Fills model.results: importer -> "passed" or why not."""
    for name, (version, runner, versions) in importers(tool_version, fmusim).items():
        if model.fmi_version not in versions:
            continue
        if isinstance(runner, str):
            model.results[name] = f"not run: {runner}"
            continue
        folder = folder_inside(root, "results", model.fmi_version, "cs", PLATFORM, name, version, tool, tool_version,
                               model.name)
        out = folder / f"{model.name}_out.csv"
        check_replaceable(folder / "passed")
        (folder / "passed").unlink(missing_ok=True)
        try:
            with written_beside(out) as tmp:  # (the importer writes a file of this process's own, then it moves in)
                runner(model, tmp)
        except Exception as exc:
            model.results[name] = f"failed: {exc}"
            write_text(folder / "ReadMe.txt", f"{name} {version} failed on {model.name}: {exc}\n")
            continue
        problem = validate(model, out)
        model.deviation[name] = deviation(model, out)
        write_text(folder / "ReadMe.txt",
            f"{model.name} run by {name} {version}: co-simulation from t = {model.start:g} to {model.stop:g} s, "
            f"communication step {model.step:g} s, {model.name}_in.csv played, every output recorded at every "
            f"step{START_ROW.get(name, '')}.\nFMPy's cross-check validation: {problem or 'passed'}.\nLargest difference from the "
            f"reference, relative to the range of its column: {model.deviation[name]:.3g}.\n")
        if problem is None:
            write_text(folder / "passed", "")
        model.results[name] = problem or "passed"
    return model


def validate_layout(root):
    """(FMUs, results, problems) of FMPy's validate_vendor_repo on the layout (it checks the
    FMI 1.0 and 2.0 folders)."""
    from fmpy.cross_check.validate_vendor_repo import validate_repo

    return validate_repo(str(root))
