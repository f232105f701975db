"""The sweep task of bench/many_runs.py and bench/python_sweep.py, importable by a worker of any
engine: the summary row with the time its run spent in the compiled loop (the master's step
calls), measured in the worker that ran it; and the wall time of a whole sweep. Importing this
module times every Master of the process."""
import time

from wriggle import sweep_rows
from wriggle.orchestrator.master import Master

_STEPPING = [0.0]
_advance = Master._advance


def _timed_advance(self, k, final):
    t = time.perf_counter()
    try:
        return _advance(self, k, final)
    finally:
        _STEPPING[0] += time.perf_counter() - t


if getattr(Master._advance, "__name__", "") != "_timed_advance":
    Master._advance = _timed_advance


class TimedRow(sweep_rows.SummaryRow):
    """The sweep's task (SummaryRow's settings: the wriggle summary and metrics), with the time
    its run spent stepping (measured in the worker)."""

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        self.columns = self.columns + ("stepping_s",)

    def __call__(self, system, stop_time, step):
        _STEPPING[0] = 0.0
        row = super().__call__(system, stop_time, step)
        row["stepping_s"] = _STEPPING[0]
        return row


def timed_sweep(sweep, engine, workers, setup_once=True, dask="local"):
    """(wall time s, rows) of a sweep on ``engine`` with ``workers`` (1 for serial); every run
    must succeed."""
    from wriggle.orchestrator import sweep as sw

    kw = dict(dask=dask) if engine == "dask" else {}
    t = time.perf_counter()
    rows = sw.execute(sweep, engine=engine, workers=1 if engine == "serial" else workers, progress=False,
                      setup_once=setup_once, **kw)
    wall = time.perf_counter() - t
    assert all(r["status"] == "ok" for r in rows), [r["error"] for r in rows if r["status"] != "ok"][:1]
    return wall, rows
