"""The fixed-step co-simulation master on fmpy's FMU classes.

At each communication point t the master moves outputs to inputs, then steps every component
from t to t + h:

- ``gauss-seidel`` (default): the coupling is swept in the order of the direct-feedthrough
  graph (an output that depends on an input, per each FMU's ModelStructure): a component's
  inputs are set only after the components it depends on within the step have their inputs
  set, so every input at t sees its source's output at t. A cycle in that graph is an
  algebraic loop and is refused, naming it.
- ``jacobi``: all connected outputs are read first, then all inputs set (what libcosim's fixed
  step algorithm does).

Both start from consistent initial values: after initialization one sweep in dependency
order gives every input its source's initial output.

In the step loop values move in batches: one fmi2GetReal per (source, destination) pair into a
preallocated ctypes buffer, one fmi2SetReal from the same buffer, no lookups by name and no
allocation per step. Results stream to CSV through a bounded buffer; a failure mid-run keeps
every row up to it.
"""
from __future__ import annotations

import ctypes
import math
import time as _time
from pathlib import Path

import numpy as np

from .files import NOT_FOR_RUNNING, extract, temporary_folder
from .fmu import Fmu

from .results import CsvWriter, Progress, RunResult
from .system import System, WriggleError, check_times, variable_unit

ALGORITHMS = ("gauss-seidel", "jacobi")
MAX_STEPS = 10**9  # communication steps per run, unless raised: a mistyped stop time fails at once
ENGINES = ("kernel", "python")


class StopRequest:
    """Set by a signal handler (the CLI installs one for SIGINT and SIGTERM): the run stops at
    the next communication point, writes every row so far and says why. A flag rather than an
    exception, so that no CSV row is ever cut in half."""

    reason = None

    @classmethod
    def request(cls, reason):
        cls.reason = reason

    @classmethod
    def clear(cls):
        cls.reason = None


class MasterError(RuntimeError):
    """A component failed during the run (the message names it, the time and its log)."""


class _Link:
    """Outputs of one source component to inputs of one destination, as ctypes buffers."""

    def __init__(self, src, dst, src_vrs, dst_vrs):
        n = len(src_vrs)
        self.src, self.dst, self.n = src, dst, n
        self.src_vr = (ctypes.c_uint * n)(*src_vrs)
        self.dst_vr = (ctypes.c_uint * n)(*dst_vrs)
        self.buf = (ctypes.c_double * n)()


class _Instance(Fmu):
    """A component of the running system: the one FMU handle (fmu.Fmu) on the master's shared
    extracted copy, with its FMI function pointers at hand for the step loop."""

    def __init__(self, comp, unzipdir, start):
        super().__init__(comp.fmu, instance_name=comp.name, unzipdir=unzipdir, md=comp.md, log_limit=20)
        self.comp = comp
        # no stop time is declared to the FMUs: a saved state may be continued past this run's end
        self.call("fmi2SetupExperiment", self.slave.setupExperiment, None, start)
        self.fmu = self.slave
        self.c = self.slave.component
        self.do_step = self.slave.fmi2DoStep
        self.get_real = self.slave.fmi2GetReal
        self.set_real = self.slave.fmi2SetReal

    def call(self, what, fn, *args):
        try:
            return fn(*args)
        except Exception as exc:
            raise MasterError(f"{self.name}: {what} failed: {self.last_error() or exc}") from None

    def set_start_values(self, values):
        for name, value in values.items():
            v = self.comp.variable(name)
            vr = [v.valueReference]
            if v.type == "Real":
                self.call(f"setting {name}", self.slave.setReal, vr, [float(value)])
            elif v.type == "Boolean":
                self.call(f"setting {name}", self.slave.setBoolean, vr, [bool(value)])
            else:
                self.call(f"setting {name}", self.slave.setInteger, vr, [int(value)])

    def free(self):
        self.close(terminate=True)


class _Session:
    """The state of one run between the Master's calls: where it is, what it has recorded."""

    def __init__(self, master, n, writer, stats, keep, bar, block):
        self.n, self.writer, self.stats, self.keep, self.bar = n, writer, stats, keep, bar
        self.i = master.i0                        # the next communication point to process
        self.buf = np.empty((block, 1 + len(master.columns)))
        self.nb, self.i_first = 0, master.i0      # rows buffered (python engine), the first's point
        self.kept, self.rows = [], 0
        self.completed, self.error = True, None
        self.last = None                          # the final point, once recorded (not stepped)
        self.wall = _time.perf_counter()
        self.changes = list(master.inputs)  # points where a signal changes (from i0 on, in order)


def execution_order(system):
    """Components in an order in which every direct-feedthrough dependency within a step
    comes first; raises WriggleError naming an algebraic loop."""
    names = list(system.components)
    feeds = {}  # dst -> set of src whose outputs reach dst's outputs within the step
    for k in system.connections:
        # dst's input is current at t only if its source's output is: when that output depends
        # directly on the source's inputs, the source's inputs must be set first
        if output_depends_on_inputs(system.components[k.src], k.src_var):
            feeds.setdefault(k.dst, {})[k.src] = k
    order, state = [], {}

    def visit(n, path):
        if state.get(n) == "done":
            return
        if state.get(n) == "active":
            loop = path[path.index(n):] + [n]
            hops = " -> ".join(f"{feeds[b][a].src}.{feeds[b][a].src_var} => {b}" for a, b in zip(loop, loop[1:]))
            raise WriggleError(f"algebraic loop: {hops} (every component on it has direct feedthrough)")
        state[n] = "active"
        for src in feeds.get(n, {}):
            visit(src, path + [n])
        state[n] = "done"
        order.append(n)

    for n in names:
        visit(n, [])
    return order


def output_depends_on_inputs(comp, output_name):
    """Whether the output has direct feedthrough from any input (ModelStructure/Outputs; an
    output whose dependencies are not declared depends on everything)."""
    for unknown in comp.md.outputs:
        if unknown.variable.name != output_name:
            continue
        deps = unknown.dependencies
        if deps is None:
            return True
        return any(d.causality == "input" for d in deps)
    return False


class Master:
    """The co-simulation master of a System (see the module's docstring for the loop).

        m = Master(shipped("heading"), stop_time=3.0)
        m.step_until(1.5)                      # or m.run() for the whole experiment
        m.set("controller.yaw_setpoint", 1.0)   # an unconnected input or a tunable parameter
        m.step_until(3.0)
        r = m.result()                         # RunResult; m.close() frees the FMUs

    algorithm: gauss-seidel or jacobi; step, start_time, stop_time: s (default: the system's);
    variables: the <instance>.<variable> to record (default: every Real output);
    output_interval: s between rows (a whole number of steps); engine: kernel (the compiled loop)
    or python (the reference); max_steps: refuse longer runs; inputs: {key: [(t, value)]} signals
    played into unconnected Real inputs, held from each time on."""
    def __init__(self, system: System, algorithm="gauss-seidel", step=None, start_time=None, stop_time=None,
                 variables=None, output_interval=None, record="transferred", engine="kernel", max_steps=MAX_STEPS,
                 inputs=None):
        if algorithm not in ALGORITHMS:
            raise WriggleError(f"unknown algorithm {algorithm!r}; choose one of {', '.join(ALGORITHMS)}")
        if engine not in ENGINES:
            raise WriggleError(f"unknown engine {engine!r}; choose one of {', '.join(ENGINES)}")
        # "kernel": the step loop in C++ (wriggle.orchestrator._kernel) over the FMUs' function pointers;
        # "python": the same loop in Python, the reference (both give identical results)
        self.engine = engine
        system.check()
        self.system = system
        self.algorithm = algorithm
        self.step = system.step if step is None else float(step)
        self.start_time = system.start_time if start_time is None else float(start_time)
        self.stop_time = system.stop_time if stop_time is None else float(stop_time)
        check_times(self.start_time, self.stop_time, self.step)
        # Communication points lie on one grid, origin + i h, with the origin at the system's
        # start time: a run that starts later (after restore_state) uses the same points, so it
        # continues bit for bit.
        self.origin = system.start_time
        k0 = (self.start_time - self.origin) / self.step
        if abs(k0 - round(k0)) > 1e-6:
            raise WriggleError(f"start time {self.start_time} is not on the step grid from {self.origin}")
        self.i0 = int(round(k0))
        self.output_interval = self.step if output_interval is None else float(output_interval)
        if not (math.isfinite(self.output_interval) and self.output_interval > 0):
            raise WriggleError(f"output interval must be positive, got {output_interval}")
        k = self.output_interval / self.step
        if abs(k - round(k)) > 1e-9 * k:  # (so k < 1 is refused unless within 1e-9 k of 1: never 0 steps)
            lo, hi = max(1, math.floor(k)), math.ceil(k)
            raise WriggleError(f"output interval {self.output_interval:g} s is not a whole multiple of the step "
                              f"{self.step:g} s ({k:.6g} steps); use {lo * self.step:g} s or {hi * self.step:g} s")
        self.record_every = int(round(k))
        steps = (self.stop_time - self.start_time) / self.step
        if steps > max_steps:
            raise WriggleError(f"t = {self.start_time:g} .. {self.stop_time:g} s at steps of {self.step:g} s is "
                              f"{steps:.3g} steps; the limit is {max_steps:.3g} (max_steps, --max-steps raises it)")
        if record not in ("transferred", "after-exchange"):
            raise WriggleError(f"record must be 'transferred' or 'after-exchange', got {record!r}")
        # "transferred": the values moved at t (the default); "after-exchange": outputs read after
        # all inputs at t are set (for Jacobi the feedthrough outputs then already see them)
        self.record_after = record == "after-exchange"
        self.order = execution_order(system)
        self.variables = self._resolve_variables(variables)
        # recorded at every communication point: the requested variables, then what the
        # summary needs; rows reach the CSV every record_every points, the summary every point
        from .analysis import summary_variables

        self.columns = self.variables + [v for v in summary_variables(system) if v not in self.variables]
        self.inputs = self._resolve_inputs(inputs or {})
        self.instances = {}
        self._tmp = None
        self._session, self._finished = None, False
        self.units = {key: _unit(system, key) for key in self.variables}

    def _resolve_inputs(self, inputs):
        """{"<instance>.<input>": [(t, value), ...]}: signals the master plays into unconnected Real
        inputs, held from each time on (zero-order hold; a value applies from the first
        communication point at or after its time). Returns {point index: [(instance, vr, value)]}."""
        out = {}
        for key, table in inputs.items():
            inst, _, var = key.partition(".")
            v = self.system.component(inst).variable(var, "input")
            if v.causality != "input" or v.type != "Real":
                raise WriggleError(f"--input {key}: a signal can drive a Real input; {key} is a {v.causality} of type "
                                  f"{v.type}")
            if any(k.dst == inst and k.dst_var == var for k in self.system.connections):
                raise WriggleError(f"--input {key}: the input is connected; a signal drives only unconnected inputs")
            times = [float(t) for t, _ in table]
            if not table or any(not math.isfinite(t) for t in times) or times != sorted(times):
                raise WriggleError(f"--input {key}: the times must be finite and increasing")
            for t, value in table:
                value = float(value)
                if not math.isfinite(value):
                    raise WriggleError(f"--input {key}: value {value} at t = {t} is not finite")
                i = max(self.i0, math.ceil((float(t) - self.origin) / self.step - 1e-9))
                out.setdefault(i, {})[key] = (key, inst, v.valueReference, value)  # the latest entry for a point wins
        return {i: list(d.values()) for i, d in sorted(out.items())}

    def _play_inputs(self, i):
        for key, inst, vr, value in self.inputs.get(i, ()):
            self.instances[inst].call(f"setting {key} = {value:g}", self.instances[inst].slave.setReal, [vr], [value])

    def _resolve_variables(self, variables):
        if variables is None:  # every Real output of every component
            return [f"{c.name}.{v.name}" for c in self.system.components.values() for v in c.md.modelVariables
                    if v.causality == "output" and v.type == "Real"]
        out = []
        for key in variables:
            if "." not in key:  # a short name: the one component whose output it is
                owners = [c.name for c in self.system.components.values()
                          if key in c.variables and c.variables[key].causality == "output"]
                if len(owners) != 1:
                    raise WriggleError(f"--variables {key}: " + (f"ambiguous, an output of {', '.join(owners)}; write "
                                                                 f"{owners[0]}.{key} or {owners[1]}.{key}" if owners else
                                                                 "no component has an output of that name; write "
                                                                 "<instance>.<variable>"))
                key = f"{owners[0]}.{key}"
            inst, _, var = key.partition(".")
            v = self.system.component(inst).variable(var)
            if v.type != "Real":
                raise WriggleError(f"{key} is of type {v.type}; only Real variables are recorded")
            out.append(key)
        return out

    # ---- set-up
    def initialize(self):
        """Extracts and instantiates the FMUs, sets the system's start values and
        initializes them in execution order; then one sweep of the connections gives every input its
        source's initial output. run(), start() and step_until() call it if needed."""
        self._tmp = temporary_folder("wriggle-master-")
        unzipped = {}
        try:
            for name in self.order:
                comp = self.system.components[name]
                key = str(comp.fmu.resolve())
                if key not in unzipped:
                    unzipped[key] = str(extract(key, self._tmp.path / f"{len(unzipped)}_{comp.fmu.stem}",
                                                what=f"{name} ({comp.fmu})", skip=NOT_FOR_RUNNING))
                inst = _Instance(comp, unzipped[key], self.start_time)
                self.instances[name] = inst
                inst.set_start_values(self.system.parameters.get(name, {}))
                inst.call("fmi2EnterInitializationMode", inst.fmu.enterInitializationMode)
                inst.call("fmi2ExitInitializationMode", inst.fmu.exitInitializationMode)
        except Exception:
            self.close()
            raise
        # links grouped by (src, dst), destinations in execution order
        groups = {}
        for k in self.system.connections:
            src, dst = self.system.components[k.src], self.system.components[k.dst]
            g = groups.setdefault((k.src, k.dst), ([], []))
            g[0].append(src.variable(k.src_var).valueReference)
            g[1].append(dst.variable(k.dst_var).valueReference)
        rank = {n: i for i, n in enumerate(self.order)}
        self.links = [_Link(self.instances[s], self.instances[d], a, b)
                      for (s, d), (a, b) in sorted(groups.items(), key=lambda kv: rank[kv[0][1]])]
        # recording: one batched get per component
        self.rec = []
        for name in self.order:
            idx = [j for j, key in enumerate(self.columns) if key.partition(".")[0] == name]
            if idx:
                comp = self.system.components[name]
                vrs = [comp.variable(self.columns[j].partition(".")[2]).valueReference for j in idx]
                n = len(vrs)
                self.rec.append((self.instances[name], (ctypes.c_uint * n)(*vrs), n, (ctypes.c_double * n)(),
                                 np.array(idx)))
        if self.engine == "kernel":
            self.schedule = self._make_schedule()
        # consistent initial values: one sweep in dependency order before the first step, so
        # that every input starts from its source's initial output (libcosim does the same)
        for L in self.links:
            L.src.get_real(L.src.c, L.src_vr, L.n, L.buf)
            L.dst.set_real(L.dst.c, L.dst_vr, L.n, L.buf)

    def _make_schedule(self):
        from . import _kernel

        def address(inst, name):
            return ctypes.cast(getattr(inst.fmu.dll, name), ctypes.c_void_p).value

        index = {name: k for k, name in enumerate(self.order)}
        names = {2: ("fmi2DoStep", "fmi2GetReal", "fmi2SetReal"), 3: ("fmi3DoStep", "fmi3GetFloat64", "fmi3SetFloat64")}
        comps = [(*(address(i, f) for f in names[i.version]), i.c, i.version)  # (fmpy's handles are ints)
                 for i in (self.instances[n] for n in self.order)]
        links = [(index[L.src.name], index[L.dst.name], list(L.src_vr), list(L.dst_vr)) for L in self.links]
        rec = [(index[inst.name], list(vr), [int(j) + 1 for j in idx]) for inst, vr, n, buf, idx in self.rec]
        return _kernel.Schedule(comps, links, rec, self.algorithm == "jacobi", not self.record_after)

    # ---- state: every component's serialized FMU state, for rollback or to continue elsewhere
    def save_state(self):
        """{instance: bytes}: the serialized FMU state of every component (fmi2SerializeFMUstate)."""
        out = {}
        for name, inst in self.instances.items():
            state = inst.call("fmi2GetFMUstate", inst.fmu.getFMUstate)
            try:
                out[name] = bytes(inst.call("fmi2SerializeFMUstate", inst.fmu.serializeFMUstate, state))
            finally:
                inst.fmu.freeFMUstate(state)
        return out

    def restore_state(self, blobs):
        """Sets every component to a state from save_state() (possibly of another process); then
        run() continues from this Master's start time, which must be the saved state's time."""
        missing = set(self.instances) - set(blobs)
        if missing:
            raise WriggleError(f"saved state lacks the component(s) {', '.join(sorted(missing))}")
        for name, inst in self.instances.items():
            state = inst.call("fmi2DeSerializeFMUstate", inst.fmu.deSerializeFMUstate, blobs[name])
            try:
                inst.call("fmi2SetFMUstate", inst.fmu.setFMUstate, state)
            finally:
                inst.fmu.freeFMUstate(state)

    def close(self):
        """Frees the FMUs and the extracted files; a run still open is ended, its rows kept as
        partial."""
        if self._session is not None:
            self._fail("closed before the end of the run")
            try:
                self.result()
            except Exception:  # pragma: no cover - closing is best effort
                pass
        for inst in self.instances.values():
            inst.free()
        self.instances = {}
        if self._tmp:
            self._tmp.cleanup()
            self._tmp = None

    # ---- the loop
    def _transfer(self):
        if self.algorithm == "gauss-seidel":
            for L in self.links:
                L.src.get_real(L.src.c, L.src_vr, L.n, L.buf)
                L.dst.set_real(L.dst.c, L.dst_vr, L.n, L.buf)
        else:
            for L in self.links:
                L.src.get_real(L.src.c, L.src_vr, L.n, L.buf)
            for L in self.links:
                L.dst.set_real(L.dst.c, L.dst_vr, L.n, L.buf)

    def _record(self, row):
        for inst, vr, n, buf, idx in self.rec:
            inst.get_real(inst.c, vr, n, buf)
            row[idx] = np.frombuffer(buf, dtype=np.float64, count=n)

    # ---- the loop: run() in one call, or start(), step_until(t) ... and result() in a user's loop
    @property
    def time(self):
        """The current communication point (s): where the next step_until() continues from."""
        s = self._session
        return self.origin + s.i * self.step if s else self.start_time

    def start(self, csv=None, keep=True, progress=False, block=2048, summary=True):
        """Opens a run for step_until(): initializes the FMUs if needed. csv: a path to stream
        the rows to; keep: also keep them in memory for result(); progress: a bar on stderr
        (None: automatic once a call takes over a second); summary: compute result().summary.
        step_until() calls this with the defaults if it was not called."""
        if self._session is not None or self._finished:
            raise MasterError("this master has already started its run; a Master runs once (restore_state() "
                              "on a new Master continues a saved state)")
        h, t0 = self.step, self.origin
        n = int(round((self.stop_time - t0) / h))
        if abs(t0 + n * h - self.stop_time) > 1e-9 * max(1.0, abs(self.stop_time)):
            raise WriggleError(f"stop time {self.stop_time} is not a whole number of steps of {h} from {t0}")
        from .analysis import Summary

        if not self.instances:
            self.initialize()
        self._session = _Session(self, n, CsvWriter(csv, self.variables) if csv else None,
                                 Summary(self.system, self.columns, self.stop_time, h) if summary else None,
                                 keep, Progress(n - self.i0, progress), block)
        return self

    def step_until(self, t):
        """Advances the co-simulation to the communication point t (on the step grid, at most
        the stop time): every point from the current time up to t is transferred, recorded and
        stepped. Between calls, get() reads outputs and set() changes unconnected inputs or
        tunable parameters; they act from the step at t on. Calls that change nothing give
        the rows of one run(), bit for bit. Raises MasterError if a component fails (the rows
        so far stay; result() returns them)."""
        if self._session is None:
            self.start()
        s = self._session
        k = (float(t) - self.origin) / self.step
        if not math.isfinite(k) or abs(k - round(k)) > 1e-6:
            raise WriggleError(f"step_until({t}): not a communication point of the grid "
                               f"{self.origin:g} + i * {self.step:g} s")
        k = int(round(k))
        if k < s.i or k > s.n:
            raise WriggleError(f"step_until({t}): outside t = {self.time:g} .. {self.stop_time:g} s (the current "
                               f"time and the stop time)")
        if not s.completed:
            raise MasterError(f"the run has stopped: {s.error}")
        self._advance(k, final=False)
        if not s.completed:
            raise MasterError(s.error)
        return self

    def result(self):
        """Ends the run begun by start() or step_until(): records the current point (the stop
        time's, after a whole run), closes the CSV (renamed into place if the run completed)
        and returns the RunResult. The FMUs stay open until close()."""
        s = self._session
        if s is None:
            raise MasterError("no run to return: call run(), or start() / step_until() first")
        if s.completed and s.i <= s.n:
            self._advance(s.i, final=True)
        try:
            if s.nb:
                s.rows += self._flush(s.buf, s.nb, s.i_first, s.writer, s.stats, s.kept, s.keep)
        finally:
            csv = None
            if s.writer:
                s.writer.close(s.completed)
                csv = s.writer.final
            if s.bar:
                s.bar.done()
            self._session, self._finished = None, True
        steps = s.last if s.last is not None else min(s.i, s.n)  # the point reached: steps from the origin
        return self._result(csv, s.rows, s.completed, s.error, s.wall, steps, s.kept, s.stats)

    def get(self, key):
        """The current value of ``<instance>.<variable>`` (Real, Integer or Boolean)."""
        inst, var = self._variable(key)
        v = self.system.components[inst].variable(var)
        fmu = self.instances[inst]
        getter = {"Real": fmu.slave.getReal, "Boolean": fmu.slave.getBoolean}.get(v.type, fmu.slave.getInteger)
        value = fmu.call(f"reading {var}", getter, [v.valueReference])[0]
        return bool(value) if v.type == "Boolean" else value  # (fmpy gives an fmi2Boolean as an int)

    def set(self, key, value):
        """Sets an unconnected input or a tunable parameter of a running system; it acts from
        the next step on. (System.set is for values before the run.)"""
        inst, var = self._variable(key)
        v = self.system.components[inst].variable(var)
        if v.causality == "input":
            if any(k.dst == inst and k.dst_var == var for k in self.system.connections):
                raise WriggleError(f"{key} is connected; the master sets it from its source at every step")
        elif not (v.causality == "parameter" and v.variability == "tunable"):
            raise WriggleError(f"{key} is a {v.variability} {v.causality}; between steps only unconnected inputs "
                               f"and tunable parameters can be set")
        fmu = self.instances[inst]
        fmu.set_start_values({var: value})

    def _variable(self, key):
        if not self.instances:
            raise MasterError(f"{key}: the system is not initialized; call start() or step_until() first")
        inst, _, var = key.partition(".")
        self.system.component(inst).variable(var)  # names what exists if it does not
        return inst, var

    def run(self, csv=None, keep=True, progress=None, block=2048, summary=True):
        """Runs the system from its start to its stop time. csv: a path to stream results to;
        keep: also return them in memory. progress: None (automatic: a bar on stderr when the
        run takes more than a second), True or False."""
        self.start(csv=csv, keep=keep, progress=progress, block=block, summary=summary)
        s = self._session
        try:
            self._advance(s.n, final=True)
        except BaseException:
            s.completed = False
            self.result()
            raise
        return self.result()

    def _result(self, csv, rows, completed, error, wall, steps, kept, stats):
        result = RunResult(columns=list(self.variables), csv=Path(csv) if csv is not None else None, rows=rows,
                           completed=completed, error=error, wall_time=_time.perf_counter() - wall, steps=steps,
                           units=self.units)
        if kept:  # (filled only when keep)
            allrows = np.vstack(kept)
            result.time, result.data = allrows[:, 0], allrows[:, 1:]
        if stats:
            result.summary = stats.result()
        return result

    def _advance(self, k, final):
        """Points from the session's current one up to k: each transferred, recorded and
        stepped; with ``final``, point k too, transferred and recorded but not stepped (the
        run's last). Failures and interrupts end the session's run, as its error."""
        (self._advance_kernel if self.engine == "kernel" else self._advance_python)(k, final)

    def _fail(self, error):
        s = self._session
        s.completed, s.error = False, error

    def _advance_python(self, k, final):
        s = self._session
        h, t0 = self.step, self.origin
        insts = [self.instances[name] for name in self.order]
        # The recorded values at t are the values transferred at t: read after the sweep in
        # Gauss-Seidel (each source's inputs are set first), before the exchange in Jacobi.
        jacobi = self.algorithm == "jacobi" and not self.record_after
        i = s.i
        try:
            while i < k or (final and i == k):
                t = t0 + i * h
                if self.inputs:
                    self._play_inputs(i)
                if not jacobi:
                    self._transfer()
                if s.stats or i % self.record_every == 0:  # without a summary, only the rows written
                    if s.nb == 0:
                        s.i_first = i
                    row = s.buf[s.nb]
                    row[0] = t
                    self._record(row[1:])
                    s.nb += 1
                    if s.nb == len(s.buf):
                        s.rows += self._flush(s.buf, s.nb, s.i_first, s.writer, s.stats, s.kept, s.keep)
                        s.nb = 0
                if jacobi:
                    self._transfer()
                if i == k:  # the final point: recorded, not stepped
                    s.last = k
                    i += 1
                    break
                if StopRequest.reason:
                    self._fail(f"{StopRequest.reason} at t = {t:.6g} s")
                    break
                # every step is [t0 + i h, t0 + i h + h] with the same h: the points are computed
                # from the integer i, never accumulated, and the FMUs see one step size
                for inst in insts:
                    inst.do_step(inst.c, t, h, 1)  # (fmpy raises on a status above fmi2Warning)
                i += 1
                if s.bar:
                    s.bar.update(i - self.i0, t0 + i * h)
        except KeyboardInterrupt:  # (t: the point the run reached, as the compiled loop reports it)
            self._fail(f"interrupted at t = {t0 + i * h:.6g} s")
        except Exception as exc:
            self._failed(insts, exc, t0 + i * h)
        finally:
            s.i = i

    def _failed(self, insts, exc, t):
        """Ends the run on an exception raised in the loop (an FMI call fmpy refused, an input
        an FMU refused, the progress bar...): blamed on the component that logged an error, if
        any, else on the master. A call the master made between steps names itself."""
        if isinstance(exc, MasterError):  # "<instance>: <what> failed: <the FMU's message>"
            self._fail(f"at t = {t:.6g} s, {exc}")
            return
        culprit = next((x for x in insts if x.last_error()), None)
        detail = culprit.last_error() if culprit else str(exc)
        who = culprit.name if culprit else "master"
        self._fail(f"{who} failed at t = {t:.6g} s: {detail}")

    def _advance_kernel(self, k, final):
        s = self._session
        h, t0 = self.step, self.origin
        insts = [self.instances[name] for name in self.order]
        i = s.i
        try:
            while i < k or (final and i == k):
                i_first = i
                every = 1 if s.stats else self.record_every  # without a summary, only the rows written
                if self.inputs:
                    self._play_inputs(i)
                    s.changes = [c for c in s.changes if c > i]
                if StopRequest.reason:  # (set while the last block ran, or between two pieces) as the Python
                    # loop does, point i is transferred and recorded, not stepped, and the run stops there
                    _, nb, _, _, _ = self.schedule.run(t0, h, i, i, every, s.buf, 1)
                    s.rows += self._flush(s.buf, nb, i_first, s.writer, s.stats, s.kept, s.keep)
                    self._fail(f"{StopRequest.reason} at t = {t0 + i * h:.6g} s")
                    break
                # the kernel stops before the next point where a signal changes, and before k
                # (or after it, when it is the final point: the kernel's n)
                limit = min(len(s.buf), k - i + (1 if final else 0))
                if s.changes:
                    limit = min(limit, s.changes[0] - i)
                i, nb, who, status, t_fail = self.schedule.run(t0, h, i, k if final else s.n, every, s.buf, limit)
                # (every > 1 only without a summary: _flush then writes every row the kernel
                # recorded, each on the grid-absolute multiples, and needs no i_first)
                s.rows += self._flush(s.buf, nb, i_first, s.writer, s.stats, s.kept, s.keep)
                if who >= 0:
                    inst = insts[who]
                    self._fail(f"{inst.name} failed at t = {t_fail:.6g} s: "
                               f"{inst.last_error() or f'fmi2 status {status}'}")
                    break
                if s.bar:  # the last point processed (after the final point, i is one past it)
                    j = min(i, k)
                    s.bar.update(j - self.i0, t0 + j * h)
            if final and i == k + 1:  # the kernel recorded the final point and did not step past it
                s.last = k
        except KeyboardInterrupt:
            self._fail(f"interrupted at t = {t0 + i * h:.6g} s")
        except Exception as exc:  # as in the Python loop
            self._failed(insts, exc, t0 + i * h)
        finally:
            s.i = i

    def _flush(self, buf, nb, i_first, writer, stats, kept, keep):
        """Rows of communication points i_first .. i_first + nb - 1: all to the summary, every
        record_every-th (grid-absolute, so the same rows whatever the start) with the requested
        columns to the CSV and memory. Returns how many rows were written."""
        if nb == 0:
            return 0
        block = buf[:nb]
        if stats:
            stats.add(block)
            first = (-i_first) % self.record_every
            out = block[first::self.record_every, :1 + len(self.variables)]
        else:  # recorded every record_every points already
            out = block[:, :1 + len(self.variables)]
        if writer and len(out):
            writer.write(out)
        if keep and len(out):
            kept.append(out.copy())
        return len(out)


def _unit(system, key):
    """The unit of a recorded variable, from its FMU's modelDescription ('' if it has none)."""
    inst, _, var = key.partition(".")
    return variable_unit(system.components[inst].variable(var))


def run(system, csv=None, keep=True, progress=None, summary=True, **kw):
    """Builds a Master for ``system`` (keyword arguments as Master's), runs it and closes it."""
    m = Master(system, **kw)
    try:
        m.initialize()
        return m.run(csv=csv, keep=keep, progress=progress, summary=summary)
    finally:
        m.close()
