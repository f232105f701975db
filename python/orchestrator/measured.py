"""The engine's own task for a sweep (sweep.Sweep): a run measured by metrics (metrics.py), one
column per metric."""
from __future__ import annotations

from .master import run
from .metrics import FunctionMetric
from .sweep import RunFailed


class Measured:
    """A sweep's task (sweep.Sweep): one run of the system, measured by ``metrics`` (parsed),
    a column each by its name. A function metric reads what a run records by default (every
    output at every step); the named ones read their variables at every step."""

    def __init__(self, metrics):
        self.metrics = tuple(metrics)
        self.columns = tuple(m.name for m in self.metrics)

    def __call__(self, system, stop_time, step):
        functions = any(isinstance(m, FunctionMetric) for m in self.metrics)
        r = run(system, stop_time=stop_time, step=step, variables=None if functions else [], keep=False,
                progress=False, metrics=self.metrics)
        if not r.completed:
            raise RunFailed(r.error)
        return dict(r.metrics)
