"""The fixed-step co-simulation master on fmpy's FMU classes.

At each communication point t = t0 + i h (from the integer i) the master moves outputs to
inputs, then steps every component from t to t + h, with the same h every step. How the
outputs move is the algorithm's, chosen by name from the compiled loop's one table
(native/algorithm.hpp; ``algorithms()`` lists it):

- ``gauss-seidel`` (default): links in the order of the direct-feedthrough graph (plan.py), so
  every input at t sees its source's output at t; an algebraic loop is refused, naming it.
- ``jacobi``: all connected outputs read first, then all inputs set (libcosim's fixed step).

Each starts from consistent initial values: after initialization one sweep in dependency
order gives every input its source's initial output.

Python loads and instantiates the FMUs and makes the Plan; the compiled loop (schedule.hpp,
through _kernel) executes it for thousands of points per call over the FMUs' own FMI
functions, so the step loop pays no Python per call. What a run records goes to its Recorder
(CSV stream, memory) and to the observers the caller gives (observers.py); a failure mid-run
keeps every row up to it.
"""
from __future__ import annotations

import itertools
import math
import os
import time as _time
from pathlib import Path

import numpy as np

from .errors import MasterError, CosimError
from .failures import CALLS, exception_message, failure_message
from .files import NOT_FOR_RUNNING, extract, temporary_folder
from .fmu import log_shown
from .instances import Instance, algorithms, schedule_arguments
from .model_exchange import MeInstance
from .python_components import PythonInstance
from .observers import Feed, Recorder
from .plan import execution_order, layout, link_additions, plan, resolve_variables
from .results import CsvWriter, Progress, RunResult
from . import reuse, states
from .system import System, check_times
from .units import variable_unit
from .values import FLOAT, KINDS, as_float, coerce, shape, size, typed

RECORD = ("transferred", "after-exchange", "before-inputs")  # when a point's row is read
MAX_STEPS = 10**9  # communication steps per run, unless raised: a mistyped stop time fails at once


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


class _Session:
    """The state of one run between the Master's calls: where it is, what it has recorded."""

    def __init__(self, master, n, recorder, feed, bar, block):
        self.n, self.recorder, self.feed, self.bar = n, recorder, feed, bar
        self.i = master.i0                        # the next communication point to process
        self.buf = np.empty((block, 1 + len(master.columns)))
        self.completed, self.error = True, None
        self.ended = None                         # which FMU ended the simulation, and when
        self.last = None                          # the final point, once recorded (not stepped)
        self.wall = _time.perf_counter()


class Master:
    """The co-simulation master of a System (see the module's docstring for the loop).

        m = Master(shipped("heading"), stop_time=3.0)
        m.step_until(1.5)                      # or m.run() for the whole experiment
        m.set("controller.yaw_setpoint", 1.0)   # an unconnected input or a tunable parameter
        m.step_until(3.0)
        r = m.result()                         # RunResult; m.close() frees the FMUs

    algorithm: a name of algorithms() (gauss-seidel, the default, or jacobi);
    step, start_time, stop_time: s (default: the system's);
    variables: the <instance>.<variable> to record (default: every Real output);
    output_interval: s between rows (a whole number of steps); max_steps: refuse longer runs;
    inputs: {key: [(t, value)]} signals played into unconnected inputs, held from each time on,
    or input_file.Signal; record: transferred, after-exchange or before-inputs (see below);
    added: {key: (t, values)} signals added to connected Float64 inputs, one value per point from
    t (plan.link_additions); observers: what else watches the run (observers.Observer); log: what
    of the FMUs' log messages is kept and shown (fmu.LOG_LEVELS: off, error, warning, all)."""
    def __init__(self, system: System, algorithm="gauss-seidel", step=None, start_time=None, stop_time=None,
                 variables=None, output_interval=None, record="transferred", max_steps=MAX_STEPS,
                 inputs=None, observers=(), log="error", added=None):
        if algorithm not in algorithms():
            raise CosimError(f"unknown algorithm {algorithm!r}; choose one of {', '.join(algorithms())}")
        self._log, self._shown = log, log_shown(log)
        system.check()
        self.system, self._cwd = system, os.getcwd()  # (a relative csv is of this folder, wherever a component goes)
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
            raise CosimError(f"start time {self.start_time} is not on the step grid from {self.origin}")
        self.i0 = int(round(k0))
        self.output_interval = self.step if output_interval is None else float(output_interval)
        if not (math.isfinite(self.output_interval) and self.output_interval > 0):
            raise CosimError(f"output interval must be positive, got {output_interval}")
        k = self.output_interval / self.step
        if abs(k - round(k)) > 1e-9 * k:  # (so k < 1 is refused unless within 1e-9 k of 1: never 0 steps)
            lo, hi = max(1, math.floor(k)), math.ceil(k)
            raise CosimError(f"output interval {self.output_interval:g} s is not a whole multiple of the step "
                             f"{self.step:g} s ({k:.6g} steps); use {lo * self.step:g} s or {hi * self.step:g} s")
        self.record_every = int(round(k))
        if isinstance(max_steps, bool) or not isinstance(max_steps, (int, float)) or not max_steps >= 1 \
                or not math.isfinite(max_steps):
            raise CosimError(f"max_steps must be a finite number of steps, at least 1, got {max_steps!r} "
                             f"(--max-steps)")
        steps = (self.stop_time - self.start_time) / self.step
        if steps > max_steps:
            raise CosimError(f"t = {self.start_time:g} .. {self.stop_time:g} s at steps of {self.step:g} s is "
                             f"{steps:.3g} steps; the limit is {max_steps:.3g} (max_steps, --max-steps raises it)")
        if record not in RECORD:
            raise CosimError(f"record must be one of {', '.join(RECORD)}, got {record!r}")
        # "transferred": the values moved at t (the default); "after-exchange": outputs read after
        # all inputs at t are set (for Jacobi the feedthrough outputs then already see them);
        # "before-inputs": outputs as the step to t left them, before any value of t reaches an
        # input (what FMPy and fmusim record)
        self.record_after = record == "after-exchange"
        self.record_first = record == "before-inputs"
        self.order = execution_order(system)
        self.variables = resolve_variables(system, variables)
        # recorded at every communication point: the requested variables, then what the observers
        # read; rows reach the CSV every record_every points, the observers every point
        self.observers = [(obs, resolve_variables(system, obs.variables(self))) for obs in observers]
        extra = [key for _, names in self.observers for key in names]
        keys = self.variables + [v for v in dict.fromkeys(extra) if v not in self.variables]
        # the recorded columns: the requested variables' values (an array's as name[i]), then
        # what the observers read; kinds say how each column's 8-byte cells are read (values.py)
        self.columns, self.kinds, spans = layout(system, keys)
        self.recorded = sum(size(spans[key][1]) for key in self.variables)
        for obs, names in self.observers:
            odd = [key for key in names if self.kinds[spans[key][0]] not in FLOAT or spans[key][1]]
            if odd:
                raise CosimError(f"{type(obs).__name__} reads {odd[0]}; an observer reads scalar Float variables")
        self.plan = plan(system, keys, inputs, self.origin, self.step, self.i0,
                         int(round((self.stop_time - self.origin) / self.step)))
        self.additions = link_additions(system, self.plan, added or {}, self.origin, self.step)
        self.texts = []  # the run's String and Binary values, by the number their cells hold
        self.instances = {}
        self._tmp = None
        self._kept, self._clean = None, True  # (reuse.Kept: where the instances go back when closed)
        self.schedule = None
        self._session, self._finished = None, False
        self.set_values = {}  # key -> the values set() gave it between steps
        self.units = {}
        for key in self.variables:
            inst, _, var = key.partition(".")
            first, shp = spans[key]
            unit = variable_unit(system.components[inst].variable(var))
            self.units.update((c, unit) for c in self.columns[first:first + size(shp)])

    @property
    def inputs(self):
        """The points at which an input signal changes, in order."""
        return sorted({u.point for u in self.plan.inputs})

    # ---- set-up
    def initialize(self):
        """Extracts and instantiates the FMUs, sets the system's start values and
        initializes them in execution order; then one sweep of the connections gives every input its
        source's initial output. run(), start() and step_until() call it if needed."""
        from ._kernel import Schedule

        kept = self._kept = reuse.active()
        self._tmp = temporary_folder("wriggle-master-") if kept is None else None
        unzipped = {}
        # the input values of the first point: a prefix of the plan's, which are by point from i0 on
        first = list(itertools.takewhile(lambda u: u.point == self.i0, self.plan.inputs))
        try:
            for name in self.order:
                comp = self.system.components[name]
                if comp.python:  # a Python object (python_components.py)
                    inst = PythonInstance(comp, self.start_time)
                elif kept is not None:  # (set-up once per process: reuse.py)
                    inst = kept.take(comp, self.start_time, lambda d: self._instance(comp, d))
                else:
                    key = str(comp.fmu.resolve())
                    if key not in unzipped:
                        unzipped[key] = str(extract(key, self._tmp.path / f"{len(unzipped)}_{comp.fmu.stem}",
                                                    what=f"{name} ({comp.fmu})", skip=NOT_FOR_RUNNING))
                    inst = self._instance(comp, unzipped[key])
                self.instances[name] = inst
                inst.show_from = self._shown  # (a kept instance shows what this run asks)
                inst.set_start_values(self.system.parameters.get(name, {}))
                # a played input's value at the run's first point is its start value too, as other
                # importers set it (in Initialization Mode, the FMU's initial state may depend on it)
                inst.set_start_values({u.key.partition(".")[2]: u.value for u in first if u.instance == name})
                inst.call("fmi2EnterInitializationMode", inst.fmu.enterInitializationMode)
                inst.call("fmi2ExitInitializationMode", inst.fmu.exitInitializationMode)
            self.schedule = Schedule(*self._schedule_arguments())
            for addition in self.additions:
                self.schedule.add_to_link(*addition)
            # consistent initial values: one sweep in dependency order before the first step, so
            # that every input starts from its source's initial output (libcosim does the same)
            who, call = self.schedule.sweep()
            if who >= 0:
                inst = self.instances[self.order[who]]
                raise MasterError(f"{inst.name}: {CALLS[call]} failed on exchanging the initial values: "
                                  f"{inst.last_error() or 'no message'}")
        except Exception:
            self._clean = False
            self.close()
            raise

    def _instance(self, comp, unzipdir):
        """A new running instance of an FMU component, co-simulation or Model Exchange."""
        make = MeInstance if comp.model_exchange else Instance
        return make(comp, unzipdir, self.start_time, self._log)

    def _schedule_arguments(self):
        """The Plan as the compiled loop takes it (instances.schedule_arguments)."""
        return schedule_arguments(self.plan, self.order, self.instances, self.algorithm,
                                  not self.record_after, self.record_first)

    # ---- state: every component's serialized FMU state, for rollback or to continue elsewhere
    def save_state(self):
        """{instance: bytes}: the serialized FMU state of every component (fmi2SerializeFMUstate)."""
        return states.save(self)

    def restore_state(self, blobs):
        """Sets every component to a state from save_state() (possibly of another process); then
        run() continues from this Master's start time, which must be the saved state's time. A
        state belongs to one configuration: if a parameter of the restored FMUs differs from
        this system's, the restore is refused naming it and the FMUs are left as they were."""
        states.restore(self, blobs)

    def close(self):
        """Frees the FMUs and the extracted files; a run still open is ended, its rows kept as
        partial."""
        if self._session is not None:
            self._fail("closed before the end of the run")
            try:
                self.result()
            except Exception:  # pragma: no cover - closing is best effort
                pass
        self.schedule = None
        for inst in self.instances.values():
            if self._kept is not None and not inst.python:  # (a Python object is made afresh every run)
                self._kept.give(inst, self._clean)
            else:
                inst.free()
        self.instances = {}
        if self._tmp:
            self._tmp.cleanup()
            self._tmp = None

    # ---- the run: run() in one call, or start(), step_until(t) ... and result() in a user's loop
    @property
    def time(self):
        """The current communication point (s): where the next step_until() continues from."""
        s = self._session
        return self.origin + s.i * self.step if s else self.start_time

    def start(self, csv=None, keep=True, progress=False, block=2048):
        """Opens a run for step_until(): initializes the FMUs if needed. csv: a path to stream
        the rows to; keep: also keep them in memory for result(); progress: a bar on stderr
        (None: automatic once a call takes over a second); block: rows per call of the compiled
        loop. step_until() calls this with the defaults if it was not called."""
        if self._session is not None or self._finished:
            raise MasterError("this master has already started its run; a Master runs once (restore_state() "
                              "on a new Master continues a saved state)")
        if not (isinstance(block, int) and block >= 1):
            raise CosimError(f"block must be a whole number of rows, at least 1, got {block!r}")
        h, t0 = self.step, self.origin
        n = int(round((self.stop_time - t0) / h))
        if abs(t0 + n * h - self.stop_time) > 1e-9 * max(1.0, abs(self.stop_time)):
            raise CosimError(f"stop time {self.stop_time} is not a whole number of steps of {h} from {t0}")
        if not self.instances:
            self.initialize()
        names, kinds = self.columns[:self.recorded], self.kinds[:self.recorded]
        writer = CsvWriter(os.path.join(self._cwd, csv), names, kinds, self.texts, shown=csv) if csv else None
        recorder = Recorder(self.recorded, self.record_every, writer, keep)
        feed = Feed(self.observers, self.columns) if self.observers else None
        self._session = _Session(self, n, recorder, feed, Progress(n - self.i0, progress), block)
        for obs, _ in self.observers:
            obs.start(self)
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
            raise CosimError(f"step_until({t}): not a communication point of the grid "
                             f"{self.origin:g} + i * {self.step:g} s")
        k = int(round(k))
        if k < s.i or k > s.n:
            raise CosimError(f"step_until({t}): outside t = {self.time:g} .. {self.stop_time:g} s (the current "
                             f"time and the stop time)")
        if not s.completed:
            raise MasterError(f"the run has stopped: {s.error}")
        if s.ended:
            raise MasterError(f"the run has ended: {s.ended}")
        self._advance(k, final=False)
        if not s.completed:
            raise MasterError(s.error)
        if s.ended:  # (result() returns the run, complete up to where the FMU ended it)
            raise MasterError(f"the run has ended: {s.ended}")
        return self

    def result(self):
        """Ends the run begun by start() or step_until(): records the current point (the stop
        time's, after a whole run), closes the CSV (renamed into place if the run completed),
        lets every observer finish and returns the RunResult. The FMUs stay open until close()."""
        s = self._session
        if s is None:
            raise MasterError("no run to return: call run(), or start() / step_until() first")
        if s.completed and s.i <= s.n and not s.ended:
            k = s.i
            self._advance(k, final=True)
            if s.completed and k < s.n and not s.ended:  # a run ended before its stop time is not complete
                self._fail(f"ended by result() at t = {self.origin + k * self.step:.6g} s, before the stop time "
                           f"{self.stop_time:.6g} s")
        try:
            if s.feed:
                s.feed.flush()
        finally:
            csv = None
            if s.recorder.writer:
                s.recorder.writer.close(s.completed)
                csv = s.recorder.writer.final
            if s.bar:
                s.bar.done()
            self._session, self._finished = None, True
        reached = s.last if s.last is not None else min(s.i, s.n)  # the point reached (from the origin)
        steps = reached - self.i0  # the steps this run took
        names = self.columns[:self.recorded]
        result = RunResult(columns=names, csv=Path(csv) if csv is not None else None,
                           rows=s.recorder.rows, completed=s.completed, error=s.error,
                           wall_time=_time.perf_counter() - s.wall, steps=steps, units=self.units,
                           stop_time=self.stop_time, end_time=self.origin + reached * self.step, ended=s.ended,
                           types={c: KINDS[k] for c, k in zip(names, self.kinds)})
        result.time, cells = s.recorder.arrays()
        result.data = cells
        if cells is not None and any(k not in FLOAT for k in self.kinds[:self.recorded]):
            result.data = cells.copy()
            for j, (c, k) in enumerate(zip(names, self.kinds)):
                if k not in FLOAT:
                    result.values[c] = typed(cells[:, j], k, self.texts)
                    result.data[:, j] = as_float(cells[:, j], k)
        for obs, _ in self.observers:
            obs.finish(result)
        return result

    def get(self, key):
        """The current value of ``<instance>.<variable>``, of its type (a list for an FMI 3 array)."""
        inst, var = self._variable(key)
        comp = self.system.components[inst]
        v = comp.variable(var)
        return self.instances[inst].get_value(v, size(shape(comp, v, self.system.parameters.get(inst))))

    def set(self, key, value):
        """Sets an unconnected input or a tunable parameter of a running system; it acts from
        the next step on. (System.set is for values before the run.)"""
        inst, var = self._variable(key)
        v = self.system.components[inst].variable(var)
        if v.causality == "input":
            if any(k.dst == inst and k.dst_var == var for k in self.system.connections):
                raise CosimError(f"{key} is connected; the master sets it from its source at every step")
        elif not (v.causality == "parameter" and v.variability == "tunable"):
            raise CosimError(f"{key} is a {v.variability} {v.causality}; between steps only unconnected inputs "
                             f"and tunable parameters can be set")
        comp = self.system.components[inst]
        value = coerce(v, value, key, comp.choices.get(var), shape_=shape(comp, v, self.system.parameters.get(inst)))
        self.instances[inst].set_start_values({var: value})  # (a state saved after this may hold it:)
        self.set_values.setdefault(key, set()).add(tuple(value) if isinstance(value, list) else value)

    def _variable(self, key):
        if not self.instances:
            raise MasterError(f"{key}: the system is not initialized; call start() or step_until() first")
        inst, _, var = key.partition(".")
        self.system.component(inst).variable(var)  # names what exists if it does not
        return inst, var

    def run(self, csv=None, keep=True, progress=None, block=2048):
        """Runs the system from its start to its stop time. csv: a path to stream results to;
        keep: also return them in memory. progress: None (automatic: a bar on stderr when the
        run takes more than a second), True or False."""
        self.start(csv=csv, keep=keep, progress=progress, block=block)
        s = self._session
        try:
            self._advance(s.n, final=True)
        except BaseException:
            s.completed = False
            self.result()
            raise
        return self.result()

    # ---- the loop
    def _fail(self, error):
        s = self._session
        s.completed, s.error = False, error
        self._clean = False  # (its instances are freed, not kept for another run: reuse.py)

    def _deliver(self, nb, i_first, last=None):
        """The rows the compiled loop wrote for points from i_first on: to the observers and the
        Recorder (``last``: the run's last point, when it is among them)."""
        s = self._session
        first, texts = self.schedule.take_texts()
        if texts:
            assert first == len(self.texts)
            self.texts.extend(texts)
        if nb == 0:
            return
        rows = s.buf[:nb]
        if s.feed:
            s.feed.add(rows, i_first)
            s.recorder.add(rows, i_first, last=last)
        else:  # the loop recorded only every record_every-th point
            s.recorder.add(rows, i_first, decimated=True)

    def _advance(self, k, final):
        """Points from the session's current one up to k: each transferred, recorded and
        stepped; with ``final``, point k too, transferred and recorded but not stepped (the
        run's last). Failures and interrupts end the session's run, as its error."""
        s = self._session
        h, t0 = self.step, self.origin
        every = 1 if s.feed else self.record_every  # without observers, only the rows written
        i = s.i
        try:
            while i < k or (final and i == k):
                i_first = i
                if StopRequest.reason:  # (set while the last block ran, or between two pieces) point i is
                    # transferred and recorded, not stepped, and the run stops there
                    _, nb, failure, _ = self.schedule.run(t0, h, i, i, every, s.buf, 1)
                    self._deliver(nb, i_first, last=i)
                    self._fail(f"{StopRequest.reason} at t = {t0 + i * h:.6g} s")
                    break
                limit = min(len(s.buf), k - i + (1 if final else 0))
                i, nb, failure, ended = self.schedule.run(t0, h, i, k if final else s.n, every, s.buf, limit)
                last = i - 1 if ended or (final and i == k + 1) else None
                self._deliver(nb, i_first, last=last)
                if failure is not None:
                    self._fail(failure_message(self, *failure))
                    break
                if ended:  # point i - 1 was the run's last
                    who, reached = self.schedule.ending()
                    s.ended = f"{self.order[who]} ended the simulation at t = {reached:.6g} s"
                    s.last = i - 1
                    break
                if s.bar:  # the last point processed (after the final point, i is one past it)
                    j = min(i, k)
                    s.bar.update(j - self.i0, t0 + j * h)
            if final and i == k + 1:  # the loop recorded the final point and did not step past it
                s.last = k
        except KeyboardInterrupt:
            self._fail(f"interrupted at t = {t0 + i * h:.6g} s")
        except Exception as exc:  # the progress bar, a caller's observer...
            self._fail(exception_message(self, exc, t0 + i * h))
        finally:
            s.i = i


def run(system, csv=None, keep=True, progress=None, observers=(), metrics=(), **kw):
    """Builds a Master for ``system`` (keyword arguments as Master's), runs it and closes it.
    ``metrics``: what the run is measured by (metrics.py: texts or parsed) besides the system's
    own (``system.metrics``), in result.metrics; a function metric keeps the recorded rows in
    memory for itself."""
    from .metrics import FunctionMetric, Measure, evaluate, parse_all

    metrics = parse_all(list(system.metrics) + list(metrics), system)
    m = Master(system, observers=list(observers) + ([Measure(metrics)] if metrics else []), **kw)
    try:
        m.initialize()
        result = m.run(csv=csv, keep=keep or any(isinstance(x, FunctionMetric) for x in metrics),
                       progress=progress)
    finally:
        m.close()
    evaluate(metrics, result)
    return result
