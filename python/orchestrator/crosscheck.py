"""Cross-tool validation of a system over its whole default experiment.

1. libcosim (the Open Simulation Platform's engine) runs the SSP this project exports, with
   the same step; this master runs it with the Jacobi scheme, which is libcosim's. Every
   connected output is compared at every step. Ecos (ecospy), where it loads, likewise; it
   reads values after the exchange, so this master records them there for the comparison.
2. Each component alone under fmusim, the Modelica Association's reference FMU simulator
   (built from the vendored sources by ``../shared/tools/fmusim/build.sh``), driven by the
   inputs recorded in this master's Jacobi run, must reproduce its recorded outputs. (Jacobi
   records a step's outputs before the new inputs reach them, which is when fmusim samples.)
   A Model Exchange component is replayed through fmusim's Model Exchange interface with its
   euler solver, one step per communication step, which is what it must run here too.

Agreement means every compared signal within ``RTOL`` = 1e-9 of its range over the window.
Why 1e-9: the engines run the same binaries on the same time grid; what may differ is how
each computes t and h (integer nanoseconds in libcosim, t0 + k h in fmusim, accumulated in
Ecos), which the FMUs absorb to within ~1e-16 relative per step (tests/fmi/test_time_grid.py).
Over 1e4-1e5 steps of a stable run that stays below 1e-12; any modelling or coupling
difference (a one-step delay of a 10 Hz signal is 6e-3 of its range) is far above 1e-9.

A comparison is evidence only if it looks where the effect is: the compared signals must vary
in the window, and where the caller names the effect under test (``Effect``: when it happens
and which signals show it), the window must reach it and those signals must move during it.
``Comparison.refusal`` says why a window cannot support a claim of agreement; such a
comparison never "agrees".

A replayed component that is unstable on its own (the rigid body hovers only under the
controller's feedback) amplifies differences of one ulp exponentially; the report gives the
difference at each quarter of the window, so such growth is seen as growth, not as
disagreement of the tools, and the tolerance is not widened for it."""
from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .master import run
from .other_engines import ecos_available, ecos_rows, libcosim_rows
from .python_components import refuse
from .ssp import write_ssp

RTOL = 1e-9
NOISE = 1e-15  # absolute: differences this small are rounding of quantities that are zero exactly


class CrosscheckError(RuntimeError):
    """A reference tool is missing or failed."""


def connected_outputs(system):
    seen, out = set(), []
    for k in system.connections:
        key = f"{k.src}.{k.src_var}"
        if key not in seen and system.components[k.src].variable(k.src_var).type == "Real":
            seen.add(key)
            out.append(key)
    return out


@dataclass(frozen=True)
class Effect:
    """What a comparison must see to be evidence: the effect ``name`` happens over
    ``start`` .. ``stop`` (s) and shows in the signals whose variable names are ``signals``."""
    name: str
    start: float
    stop: float
    signals: tuple = ()


@dataclass
class Comparison:
    """One engine's run against this master's, signal by signal."""
    engine: str
    window: tuple
    time: np.ndarray = field(repr=False)
    columns: list = field(default_factory=list)
    ours: np.ndarray = field(default=None, repr=False)
    theirs: np.ndarray = field(default=None, repr=False)
    refusal: str = None
    effect: Effect = None

    def __post_init__(self):
        d = np.abs(self.ours - self.theirs)
        self.max_abs = d.max(axis=0) if len(d) else np.zeros(len(self.columns))
        self.span = (self.theirs.max(axis=0) - self.theirs.min(axis=0)) if len(d) else np.zeros(len(self.columns))
        with np.errstate(divide="ignore", invalid="ignore"):
            self.rel = np.where(self.span > 0, self.max_abs / np.where(self.span > 0, self.span, 1), 0.0)
        self.rel = np.where((self.span == 0) & (self.max_abs > NOISE), np.inf, self.rel)
        self.ok = (self.max_abs <= NOISE) | (self.rel <= RTOL)
        if self.refusal is None:
            self.refusal = self._refusal()

    def _refusal(self):
        if not len(self.time):
            return "nothing was compared"
        varying = self.span > 0
        if not varying.any():
            return "every compared signal is constant over the window"
        e = self.effect
        if e is not None:
            if self.window[1] <= e.start:
                return (f"the window {self.window[0]:g} .. {self.window[1]:g} s ends before {e.name} starts at "
                        f"{e.start:g} s")
            k = (self.time >= e.start) & (self.time <= e.stop)
            shown = [j for j, c in enumerate(self.columns) if c.split(".")[-1] in e.signals]
            if shown and not any(k.any() and np.ptp(self.theirs[k, j]) > 0 for j in shown):
                return f"{', '.join(e.signals)} are constant during {e.name}"
        return None

    @property
    def agrees(self):
        return self.refusal is None and bool(self.ok.all())

    @property
    def worst(self):
        rel = np.where(self.max_abs > NOISE, self.rel, 0.0)
        return float(rel.max()) if len(rel) else 0.0

    def growth(self, parts=4):
        """(t, largest relative difference up to t) at each of `parts` equal parts of the window."""
        out = []
        n = len(self.time)
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.abs(self.ours - self.theirs) / np.where(self.span > 0, self.span, np.inf)
        for q in range(1, parts + 1):
            m = max(1, (n * q) // parts)
            out.append((float(self.time[m - 1]), float(np.max(rel[:m])) if rel.size else 0.0))
        return out

    def report(self, all_rows=False):
        lines = [f"{self.engine}, t = {self.window[0]:g} .. {self.window[1]:g} s, {len(self.time)} points",
                 f"  {'signal':34s} {'range':>11s} {'max abs diff':>13s} {'/ range':>10s}"]
        order = np.argsort(-np.where(self.max_abs > NOISE, self.rel, 0.0))
        shown = order if all_rows else order[:8]
        for j in shown:
            mark = "" if self.ok[j] else "   <-- beyond 1e-9"
            if self.span[j] == 0:
                mark += "   (constant)"
            lines.append(f"  {self.columns[j]:34s} {self.span[j]:11.3e} {self.max_abs[j]:13.3e} {self.rel[j]:10.2e}{mark}")
        if not all_rows and len(order) > len(shown):
            lines.append(f"  ... {len(order) - len(shown)} more signals, each closer")
        varying = int(np.count_nonzero(self.span > 0))
        lines.append(f"  {varying} of {len(self.columns)} signals vary over the window")
        lines.append("  largest difference / range up to t: " +
                     ", ".join(f"{t:g} s: {r:.1e}" for t, r in self.growth()))
        if self.refusal:
            lines.append(f"  NOT EVIDENCE: {self.refusal}")
        else:
            lines.append(f"  {'agrees' if self.agrees else 'DISAGREES'}: largest difference {self.worst:.2e} of a "
                         f"signal's range (tolerance {RTOL:g})")
        return "\n".join(lines)


def _ours(system, stop_time, step, variables, record="transferred"):
    res = run(system, stop_time=stop_time, step=step, algorithm="jacobi", variables=variables, progress=False,
              record=record)
    if not res.completed:
        raise CrosscheckError(f"this master's run failed: {res.error}")
    return res


def against_libcosim(system, stop_time=None, step=None, effect=None):
    step = step or system.step
    stop_time = system.stop_time if stop_time is None else stop_time
    cols = connected_outputs(system)
    ours = _ours(system, stop_time, step, cols)
    theirs = libcosim_rows(system, stop_time, step, cols)
    return Comparison("libcosim on the exported SSP (this master: Jacobi)", (system.start_time, stop_time),
                      ours.time[1:], cols, ours.data[1:], theirs, effect=effect)


def against_ecos(system, stop_time=None, step=None, effect=None):
    step = step or system.step
    stop_time = system.stop_time if stop_time is None else stop_time
    cols = connected_outputs(system)
    ours = _ours(system, stop_time, step, cols, record="after-exchange")
    return Comparison("Ecos on the exported SSP (this master: Jacobi, read after the exchange)",
                      (system.start_time, stop_time), ours.time[1:], cols, ours.data[1:],
                      ecos_rows(system, stop_time, step, cols), effect=effect)


# ---------------------------------------------------------------- fmusim

def find_fmusim():
    """The fmusim binary: $WRIGGLE_FMUSIM, build/fmusim/fmusim of the source tree, or fmusim on
    PATH; None if there is none."""
    env = os.environ.get("WRIGGLE_FMUSIM")
    if env:
        return env if Path(env).is_file() else None
    here = Path(__file__).resolve()
    for root in [Path.cwd(), *here.parents]:
        p = root / "build" / "fmusim" / "fmusim"
        if p.is_file():
            return str(p)
    return shutil.which("fmusim")


def _value_text(v):
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, int):
        return str(v)
    return repr(float(v))


# fmusim looks up each input by a linear search from the first row at every step, so one run
# over n steps costs O(n^2); the replay runs in chunks of this many steps, each continuing
# from the previous one's serialized FMU state (fmusim's --initial/--final-fmu-state-file,
# which exercises fmi2SerializeFMUstate and fmi2DeSerializeFMUstate in another importer too; a
# replay in one chunk needs no state, for an FMU that cannot save one).
CHUNK = 2000


def _fmusim_chunk(fmusim, comp, tmp, tag, t_a, n, step, inputs, values, start_values, outs, state_in, state_out):
    """One fmusim run of comp over n steps from t_a; returns its output rows after t_a."""
    # the time column as fmusim computes its communication points, t_a + k h, so that every
    # input is read at a row's time exactly (no interpolation between rows)
    times = t_a + np.arange(n + 1, dtype=np.float64) * step
    out_csv = Path(tmp) / f"{tag}_out.csv"
    me = not comp.python and comp.model_exchange  # (fmusim's euler: one step per output interval, as ours)
    cmd = [fmusim, "--interface-type", "me" if me else "cs", *(["--solver", "euler"] if me else []),
           "--start-time", repr(t_a), "--stop-time", repr(float(times[-1])),
           "--output-interval", repr(step), "--output-file", str(out_csv)]
    if state_out is not None:  # (another chunk follows; the last one saves no state)
        cmd += ["--final-fmu-state-file", str(state_out)]
    if inputs:
        path = Path(tmp) / f"{tag}_in.csv"
        np.savetxt(path, np.column_stack([times, values]), fmt="%.17g", delimiter=",", comments="",
                   header=",".join(["time"] + inputs))
        cmd += ["--input-file", str(path)]
    if state_in is None:
        for name, value in start_values.items():
            cmd += ["--start-value", name, _value_text(value)]
    else:  # parameters are in the state; fixed parameters cannot be set after initialization
        cmd += ["--initial-fmu-state-file", str(state_in)]
    for o in outs:
        cmd += ["--output-variable", o]
    cmd.append(str(comp.fmu))
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        msg = (p.stderr or p.stdout).strip().splitlines()
        raise CrosscheckError(f"fmusim failed on {comp.name} from t = {t_a:g} s: {msg[-1] if msg else p.returncode}")
    with open(out_csv) as f:
        header = [h.strip().strip('"') for h in f.readline().split(",")]
    rows = np.loadtxt(out_csv, delimiter=",", skiprows=1, ndmin=2)
    if me and len(rows) > 1:  # (fmusim writes a row before each event too: the one after it is kept)
        rows = rows[np.append(rows[1:, 0] != rows[:-1, 0], True)]
    if len(rows) != n + 1:
        raise CrosscheckError(f"fmusim gave {len(rows)} rows for {comp.name} from t = {t_a:g} s, expected {n + 1}")
    return rows, header


def replay_fmusim(system, stop_time=None, step=None, fmusim=None, chunk=CHUNK, effect=None):
    """Each component alone under fmusim with the inputs recorded in this master's Jacobi
    run; one Comparison per component (its Real outputs)."""
    fmusim = fmusim or find_fmusim()
    if not fmusim:
        raise CrosscheckError("fmusim not found: build it with ../shared/tools/fmusim/build.sh (writes "
                              "build/fmusim/fmusim) or set WRIGGLE_FMUSIM")
    step = step or system.step
    stop_time = system.stop_time if stop_time is None else stop_time
    everything = [f"{c.name}.{v.name}" for c in system.components.values() for v in c.md.modelVariables
                  if v.causality == "output" and v.type == "Real"]
    for comp in system.components.values():
        solver = comp.solver
        if not comp.python and comp.model_exchange and not (solver and solver.name == "euler" and solver.step == step):
            raise CrosscheckError(f"{comp.name} is a Model Exchange component: fmusim replays it with its euler "
                                  f"solver at the communication step, so give it Solver('euler', step={step:g}) for "
                                  f"the replay (it runs {solver.label() if solver else 'dopri5'})")
    res = _ours(system, stop_time, step, everything)
    # (fmusim reads a Model Exchange FMU's outputs after setting the inputs of their time, which
    # this master's rows show when read after the exchange, from the same run)
    after = (_ours(system, stop_time, step, everything, record="after-exchange")
             if any(not c.python and c.model_exchange for c in system.components.values()) else None)
    n_total = len(res.time) - 1
    out = []
    with tempfile.TemporaryDirectory(prefix="wriggle-fmusim-") as tmp:
        for comp in system.components.values():
            ins = [k for k in system.connections if k.dst == comp.name]
            outs = [v.name for v in comp.md.modelVariables if v.causality == "output" and v.type == "Real"]
            u = np.column_stack([res[f"{k.src}.{k.src_var}"] for k in ins]) if ins else None
            params = system.parameters.get(comp.name, {})
            pieces, state, a = [], None, 0
            while a < n_total:
                n = min(chunk, n_total - a)
                t_a = system.start_time + a * step
                state_out = Path(tmp) / f"{comp.name}_{a}.state" if a + n < n_total else None
                rows, header = _fmusim_chunk(fmusim, comp, tmp, f"{comp.name}_{a}", t_a, n, step,
                                             [k.dst_var for k in ins], u[a:a + n + 1] if ins else None,
                                             params, outs, state, state_out)
                pieces.append(rows if a == 0 else rows[1:])
                state, a = state_out, a + n
            theirs = np.vstack(pieces)
            if np.max(np.abs(theirs[:, 0] - res.time)) > 1e-9 * max(1.0, abs(stop_time)):
                raise CrosscheckError(f"fmusim's time points for {comp.name} are not this master's")
            cols = [f"{comp.name}.{o}" for o in outs]
            mine = np.column_stack([(after if comp.model_exchange else res)[c] for c in cols])
            them = np.column_stack([theirs[:, header.index(o)] for o in outs])
            out.append(Comparison(f"{comp.name} alone under fmusim, inputs as recorded",
                                  (system.start_time, stop_time), res.time, cols, mine, them, effect=effect))
    return out


def crosscheck(system, stop_time=None, step=None, engines=("libcosim", "ecos", "fmusim"), progress=None, effect=None):
    """Every available engine against this master; a list of Comparisons, each refused as
    evidence unless it sees ``effect`` (an Effect, or None). Ecos is skipped (with a note
    through progress) where ecospy does not load."""
    refuse(system, "a cross-check with other FMI tools")
    out = []
    say = progress or (lambda msg: None)
    me = [c.name for c in system.components.values() if c.model_exchange]
    if me and ("libcosim" in engines or "ecos" in engines):
        say(f"libcosim and Ecos: not run ({', '.join(me)} {'is' if len(me) == 1 else 'are'} Model Exchange, which "
            f"they do not import)")
        engines = [e for e in engines if e not in ("libcosim", "ecos")]
    if "libcosim" in engines:
        say("libcosim ...")
        out.append(against_libcosim(system, stop_time, step, effect))
    if "ecos" in engines:
        if ecos_available():
            say("Ecos ...")
            out.append(against_ecos(system, stop_time, step, effect))
        else:
            say("Ecos: not available (pip install ecospy; it needs Debian's libtbb12)")
    if "fmusim" in engines:
        say("fmusim, component by component ...")
        out += replay_fmusim(system, stop_time, step, effect=effect)
    return out
