"""The sweep task of bench/many_runs.py, importable by a worker of any engine: the wriggle summary
row with the time its run spent in the compiled loop (the master's step calls), measured in the
worker that ran it. Importing this module times every Master of the process."""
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
