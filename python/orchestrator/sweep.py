"""Parameter sweeps and Monte Carlo: the Cartesian product of parameter grids (and random
seeds), each point a full co-simulation through the master, one row of numbers per run in one
CSV. What a run reports is the caller's: a ``task``, a picklable callable
``task(system, stop_time, step) -> {column: number}`` with its ``columns``, which raises
RunFailed for a run that did not complete.

Engines: ``serial``; ``pool`` (default), a local process pool over all cores; ``dask``, a Dask
distributed cluster (``dask="tcp://host:8786"``, or ``dask="local"`` for a LocalCluster). The
system travels to the workers as one zipped SSP with its FMUs inside (bytes), so no worker
needs the project's files or a shared file system; every engine runs the same function on the
same bytes, so the per-run numbers are identical whichever ran them.
"""
from __future__ import annotations

import itertools
import math
import os
import queue
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from .errors import CosimError
from .files import partial_path, temporary_folder  # noqa: F401 (partial_path: the sweep CSV's, re-exported)
from .sweep_csv import EXPERIMENT, TEXT_COLUMNS, SweepCsv, _line, _parse_row, columns_of, write_csv  # noqa: F401
from .workers import die_with


class RunFailed(RuntimeError):
    """A task's run did not complete; the message says why (the master's error)."""


def parse_grid(text, system=None, max_values=None):
    """'inst.var=1,2,3' or 'inst.var=start:stop:count' (count points, both ends included).
    Values may carry a unit (``=-90deg,90deg``, ``=0deg:90deg:7``), converted to the variable's
    SI unit when ``system`` is given (and checked against it). Every value must be finite; a
    count above ``max_values`` is refused before any value is made."""
    from .units import parse_quantity, variable_unit

    key, sep, spec = text.partition("=")
    key = key.strip()
    if not sep or "." not in key or not spec:
        raise CosimError(f"--grid {text!r}: expected <instance>.<variable>=v1,v2,... or =start:stop:count")
    unit = None
    if system is not None:
        inst, _, var = key.partition(".")
        unit = variable_unit(system.component(inst).variable(var))

    def number(v):
        return parse_quantity(v, unit, f"--grid {key}")

    try:
        if ":" in spec:
            a, b, n = spec.split(":")
            n = int(n)
            if n < 1:
                raise ValueError
            if max_values is not None and n > max_values:
                raise CosimError(f"--grid {key}: {n} values, more than the {max_values} runs a sweep may have "
                                 f"(--max-runs)")
            ends = (number(a), number(b))
            if not all(math.isfinite(x) for x in ends):
                raise CosimError(f"--grid {key}: the range {a}:{b} must have finite ends")
            values = list(np.linspace(*ends, n))  # (one point: start)
        else:
            values = [number(v) for v in spec.split(",") if v.strip()]
    except ValueError as exc:
        if isinstance(exc, CosimError):
            raise
        raise CosimError(f"--grid {text!r}: values must be numbers, or start:stop:count with a whole count") from None
    if not values:
        raise CosimError(f"--grid {text!r}: no values")
    bad = [v for v in values if not math.isfinite(v)]
    if bad:
        raise CosimError(f"--grid {key}: the value {bad[0]:g} is not a finite number")
    return key, [float(v) for v in values]


@dataclass
class Sweep:
    system_bytes: bytes                      # the system as shipping.pack gives it: an SSP with its FMUs
    task: object                             # task(system, stop_time, step) -> {column: number}; .columns
    grids: list = field(default_factory=list)  # [(key, [values])]
    seeds: int = 0                           # 0: no seed axis; N: seeds 1..N of seed_key
    seed_key: str = None                     # the <instance>.<variable> that seeds a run's randomness
    fixed: dict = field(default_factory=dict)  # {key: value} applied to every run
    stop_time: float = None
    step: float = None
    explicit: list = None                    # points given directly ([{key: value}]), instead of grids

    def __post_init__(self):
        if self.seeds and not self.seed_key:
            raise CosimError("a sweep with seeds needs the seed_key they set")

    def identity(self):
        """The experiment's identity, 16 hex digits: a hash of the system's SSD and the contents
        of its FMUs (so every parameter, connection and FMU version), the task and its settings,
        the settings of every run, the stop time, the step, the points and this package's
        version. Two sweeps of one identity give the same rows."""
        import hashlib
        import io
        import json
        import zipfile
        from importlib.metadata import PackageNotFoundError, version

        h = hashlib.sha256()
        with zipfile.ZipFile(io.BytesIO(self.system_bytes)) as z:
            for name in sorted(z.namelist()):
                h.update(name.encode() + b"\0" + hashlib.sha256(z.read(name)).digest())
        try:
            package = version("wriggle")
        except PackageNotFoundError:  # pragma: no cover - run from a source tree
            package = "unknown"
        task = self.task
        spec = {"task": f"{type(task).__module__}.{type(task).__qualname__}",
                "task settings": sorted((k, repr(v)) for k, v in getattr(task, "__dict__", {}).items()),
                "columns": list(self.columns), "fixed": sorted((k, repr(v)) for k, v in self.fixed.items()),
                "stop time": repr(self.stop_time), "step": repr(self.step),
                "points": [sorted((k, repr(v)) for k, v in p.items()) for p in self.points()], "version": package}
        h.update(json.dumps(spec).encode())
        return h.hexdigest()[:16]

    @property
    def columns(self):
        """The task's columns: the numbers each run reports."""
        return tuple(self.task.columns)

    def points(self):
        """The runs' parameter values, [{key: value}], in the order of the rows."""
        if self.explicit is not None:
            return [dict(p) for p in self.explicit]
        axes = [values for _, values in self.grids]
        keys = [k for k, _ in self.grids]
        seeds = range(1, self.seeds + 1) if self.seeds else [None]
        out = []
        for combo in itertools.product(*axes) if axes else [()]:
            for seed in seeds:
                p = dict(zip(keys, combo))
                if seed is not None:
                    p[self.seed_key] = seed
                out.append(p)
        return out


# ---------------------------------------------------------------- one run (on any worker)

# What a process keeps between the runs of a sweep (set-up once per worker): the system's bytes
# (a pool worker receives them once, at its start), the system loaded from them, and its FMUs
# extracted and instantiated (reuse.Kept), reset between runs. A point's run gets a copy of the
# loaded system with the point's settings, and nothing else is made per run.
_WORKER = {"data": None, "digest": None, "loaded": None, "dir": None}


def digest(data):
    """The key by which workers know a system's bytes."""
    import hashlib

    return hashlib.sha256(data).hexdigest()


def _worker_init(data=None, key=None, folder=None, parent=None):
    """Pool workers: SIGINT (a Ctrl-C reaching the whole process group) is left to the main
    process, which stops the sweep; SIGTERM stops the run in hand at its next block of steps
    (the master's StopRequest); they die with the process ``parent`` (workers.die_with). The system's
    bytes arrive here, once per worker; what the worker extracts goes under ``folder`` (the
    sweep's, which the main process removes at the end, even if a worker had to be killed), and
    is removed when the worker exits."""
    import multiprocessing.util
    import signal

    from .master import StopRequest

    if parent is not None:
        die_with(parent)
    StopRequest.clear()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, lambda signum, frame: StopRequest.request("interrupted by SIGTERM"))
    _WORKER.update(data=data, digest=key, dir=folder if folder and os.path.isdir(folder) else None)
    multiprocessing.util.Finalize(None, release, exitpriority=10)


def release():
    """Frees what this process keeps for a sweep: the FMU instances and the extracted files."""
    loaded = _WORKER["loaded"]
    _WORKER["loaded"] = None
    if loaded is not None:
        key, folder, system, kept = loaded
        kept.close()
        folder.cleanup()


def _system(data, key):
    """A fresh copy of the sweep's system, loaded once per process; and the process's Kept."""
    from .reuse import Kept
    from .shipping import load

    loaded = _WORKER["loaded"]
    if loaded is None or loaded[0] != key:
        release()
        if data is None:
            data = _WORKER["data"] if _WORKER["digest"] == key else None
            if data is None:  # pragma: no cover - the engines always give the bytes one way
                raise RunFailed("this worker was not given the system")
        folder = temporary_folder("wriggle-sweep-", dir=_WORKER["dir"])
        system = load(data, folder.path)
        loaded = _WORKER["loaded"] = (key, folder, system, Kept(dir=folder.path))
        if _WORKER["dir"] is None and not _WORKER.get("released at exit"):  # (nobody else removes it)
            import atexit

            atexit.register(release)
            _WORKER["released at exit"] = True
    _, _, base, kept = loaded
    return base.variant(), kept


def _empty(columns):
    return {k: math.nan for k in columns}


def run_point(data, params, fixed, stop_time, step, task, setup_key=None):
    """One co-simulation; a row. Never raises: a failure is a row with its error; a run
    stopped by a signal is a row of status "interrupted", which a sweep does not record.
    ``data``: the system's bytes (None: the ones this worker was given at its start). With
    ``setup_key``, their digest, the system is loaded and its FMUs instantiated once per process and
    reset between runs (the same bits); without, the run extracts and instantiates its own,
    removed when it ends."""
    from .master import StopRequest
    from .shipping import load

    if StopRequest.reason:
        return {"status": "interrupted", "error": "", **_empty(task.columns)}
    row = {"status": "ok", "error": ""}
    try:
        if setup_key is not None:
            system, kept = _system(data, setup_key)
            for k, value in {**fixed, **params}.items():
                system.set(k, value)
            with kept.active():
                row.update(task(system, stop_time, step))
        else:
            with temporary_folder("wriggle-sweep-") as folder:
                system = load(data, folder)
                for k, value in {**fixed, **params}.items():
                    system.set(k, value)
                row.update(task(system, stop_time, step))
    except RunFailed as exc:  # a run that stopped has no numbers to report: they would be partial
        if StopRequest.reason:
            return {"status": "interrupted", "error": "", **_empty(task.columns)}
        return {"status": "failed", "error": str(exc), **_empty(task.columns)}
    except Exception as exc:  # recorded, the sweep goes on
        row["status"], row["error"] = "failed", f"{type(exc).__name__}: {exc}".splitlines()[0]
    for k in task.columns:
        row.setdefault(k, math.nan)
    return row


# ---------------------------------------------------------------- engines

class Interrupted(KeyboardInterrupt):
    """A sweep stopped by a signal (StopRequest) or a KeyboardInterrupt: the workers are
    stopped; ``finished`` runs were recorded before it."""

    def __init__(self, reason, finished, total):
        super().__init__(reason)
        self.reason, self.finished, self.total = reason, finished, total


DASK_CONNECT_TIMEOUT = 5.0  # s: an unreachable scheduler fails within this, naming its address


def check_workers(workers):
    """Refuses a number of processes that is not a whole number of at least 1 (None: all cores)."""
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise CosimError(f"--workers {workers}: give a whole number of processes, at least 1")


def local_cluster(workers):
    """A Dask LocalCluster of ``workers`` single-threaded worker processes, set for runs that
    step in compiled code: no statistical profiler in the workers (sampling their threads every
    10 ms slowed a run's stepping by a fifth on 2 cores) and glibc's own malloc trimming (the
    nanny's MALLOC_TRIM_THRESHOLD_ of 64 KiB returns each run's buffers to the system and faults
    them in again, a fifth more CPU for the same run: measured, a heading run 183.5 ms with that
    setting, 151.9 ms without)."""
    import dask
    from distributed import LocalCluster

    environ = {k: v for k, v in dask.config.get("distributed.nanny.pre-spawn-environ", {}).items()
               if k != "MALLOC_TRIM_THRESHOLD_"}
    with dask.config.set({"distributed.worker.profile.enabled": False, "distributed.nanny.pre-spawn-environ": environ}):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)


def execute(sweep, engine="pool", workers=None, dask=None, progress=True, on_row=None, skip=(), setup_once=True):
    """Runs every point (except the indices in ``skip``) and returns the rows in the points'
    order (dicts: the point's parameters, then the summary; None for a skipped point).
    ``setup_once``: each process loads the system and instantiates its FMUs once, and resets
    them between its runs (the same rows, bit for bit); False: every run sets up its own.
    ``on_row(k, row)`` is called as each run finishes, in completion order. A stop request
    (master.StopRequest, set by the command line's SIGINT/SIGTERM handler) or a
    KeyboardInterrupt stops the workers and raises Interrupted; no worker is left running."""
    from .master import StopRequest

    check_workers(workers)
    points = sweep.points()
    todo = [k for k in range(len(points)) if k not in set(skip)]
    processes = max(1, min(workers or os.cpu_count() or 1, len(todo)))  # never more than there are runs
    args = (sweep.fixed, sweep.stop_time, sweep.step, sweep.task)
    bar = _Bar(len(todo), progress)
    rows = [None] * len(points)
    finished = 0
    cut = []  # points whose run was stopped by a signal to the worker (not recorded)
    key = digest(sweep.system_bytes) if setup_once else None

    def record(k, r):
        nonlocal finished
        if r["status"] == "interrupted":
            cut.append(k)
            return
        rows[k] = {**points[k], **r}
        finished += 1
        if on_row is not None:
            on_row(k, rows[k])
        bar.tick()

    def stopped(reason=None):
        bar.done()
        return Interrupted(reason or StopRequest.reason or "interrupted by SIGTERM (to a worker)", finished, len(todo))

    if engine == "serial":
        try:
            for k in todo:
                if StopRequest.reason:
                    raise stopped()
                record(k, run_point(sweep.system_bytes, points[k], *args, setup_key=key))
            if StopRequest.reason and finished < len(todo):
                raise stopped()
        except Interrupted:
            raise
        except KeyboardInterrupt:
            raise stopped("interrupted") from None
        finally:
            release()
    elif engine == "pool":
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

        # the system's bytes go to each worker once, at its start; a run is sent its point only.
        # What the workers extract lies in the sweep's folder, removed here whatever happened to them.
        folder = temporary_folder("wriggle-sweep-")
        ex = ProcessPoolExecutor(max_workers=processes, initializer=_worker_init,
                                 initargs=(sweep.system_bytes if key else None, key, str(folder.path) if key else None,
                                           os.getpid()))
        pending = {}
        try:
            data = None if key else sweep.system_bytes
            pending = {ex.submit(run_point, data, points[k], *args, setup_key=key): k for k in todo}
            while pending:
                done, _ = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                for f in done:
                    record(pending.pop(f), f.result())
                if StopRequest.reason and pending:
                    raise stopped()
            if cut:  # the workers were signalled and returned their points unfinished
                raise stopped()
        except BaseException as exc:
            _stop_pool(ex, pending)
            folder.cleanup()
            if isinstance(exc, KeyboardInterrupt) and not isinstance(exc, Interrupted):
                raise stopped("interrupted") from None
            raise
        ex.shutdown(wait=True)
        folder.cleanup()
    elif engine == "dask":
        try:
            from distributed import Client
        except ImportError:
            raise CosimError("the dask engine needs the distributed package: pip install 'dask[distributed]'") from None

        cluster = None
        if dask in (None, "local"):
            cluster = local_cluster(processes)
            client = Client(cluster)
        else:
            try:
                client = Client(dask, timeout=DASK_CONNECT_TIMEOUT)
            except (OSError, TimeoutError, ValueError) as exc:
                raise CosimError(f"--dask {dask}: no Dask scheduler answered within {DASK_CONNECT_TIMEOUT:g} s "
                                  f"({type(exc).__name__}); is the address right and the scheduler running?") from None
        pending = {}
        try:
            data = client.scatter(sweep.system_bytes, broadcast=True)  # the FMUs travel once per worker
            pending = {client.submit(run_point, data, points[k], *args, setup_key=key, pure=False): k for k in todo}
            # each future says when it is done (a callback into a queue, O(1) a run: waiting on
            # every pending future at each completion cost the client's process, which holds a
            # LocalCluster's scheduler and shares the workers' cores, O(runs^2))
            ready = queue.Queue()
            for f in pending:
                f.add_done_callback(ready.put)
            while pending:
                try:
                    f = ready.get(timeout=0.2)
                except queue.Empty:
                    f = None
                if f is not None:
                    record(pending.pop(f), f.result())
                if StopRequest.reason and pending:
                    raise stopped()
            if cut:
                raise stopped()
        except KeyboardInterrupt as exc:
            client.cancel(list(pending))
            if not isinstance(exc, Interrupted):
                raise stopped("interrupted") from None
            raise
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    else:
        raise CosimError(f"unknown sweep engine {engine!r}; choose serial, pool or dask")
    bar.done()
    return rows


def _stop_pool(ex, pending, grace=10.0):
    """Stops a process pool now: pending runs cancelled, running ones asked to stop (SIGTERM:
    each stops at its next block of steps and removes its files), any still alive after
    ``grace`` seconds killed. Returns when no worker process is left."""
    import signal

    for f in pending:
        f.cancel()
    procs = list((getattr(ex, "_processes", None) or {}).values())
    for p in procs:
        try:
            os.kill(p.pid, signal.SIGTERM)
        except (ProcessLookupError, TypeError):
            pass
    ex.shutdown(wait=False, cancel_futures=True)
    deadline = time.monotonic() + grace
    for p in procs:
        p.join(max(0.0, deadline - time.monotonic()))
        if p.is_alive():
            p.kill()  # SIGKILL cannot be caught: it ends the process, and join returns once it has
            p.join()


def run_to_csv(sweep, out, keys, resume=False, **kw):
    """execute() with the summary streamed to ``out`` (SweepCsv). Returns the rows of every
    point (the resumed ones included); on Interrupted the finished rows are in the partial
    file, whose path the exception carries as ``.partial``."""
    check_workers(kw.get("workers"))  # (before the partial file is made)
    points = sweep.points()
    sink = SweepCsv(out, keys, sweep.columns, points, resume=resume, identity=sweep.identity())
    try:
        rows = execute(sweep, on_row=sink.write, skip=set(sink.done), **kw)
    except Interrupted as exc:
        sink.close()
        exc.partial, exc.resumed = sink.partial, len(sink.done)
        raise
    except BaseException:
        sink.close()
        raise
    for k, r in sink.done.items():
        rows[k] = r
    sink.finish(rows)
    return rows


class _Bar:
    def __init__(self, total, enabled):
        self.total, self.enabled, self.done_n = total, enabled, 0
        self.start = time.perf_counter()

    def tick(self):
        self.done_n += 1
        if not self.enabled:
            return
        el = time.perf_counter() - self.start
        eta = el / self.done_n * (self.total - self.done_n)
        bar = "#" * int(30 * self.done_n / self.total)
        sys.stderr.write(f"\r  [{bar:<30s}] {self.done_n}/{self.total} runs, {el:6.1f} s, about {eta:6.1f} s left ")
        sys.stderr.flush()

    def done(self):
        if self.enabled:
            sys.stderr.write("\n")
