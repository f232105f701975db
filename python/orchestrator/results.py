"""Results of a run: what run() returns (RunResult), the CSV stream it writes (CsvWriter:
``time`` then ``<instance>.<variable>`` columns, SI units, %.17g so every double round-trips,
flushed block by block so that a failure or an interrupt keeps every row so far), and the
progress bar of long runs. The summary is wriggle.orchestrator.analysis."""
from __future__ import annotations

import sys
import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .files import ResultFile


@dataclass
class RunResult:
    columns: list
    time: np.ndarray = None
    data: np.ndarray = None      # rows x columns, when kept in memory
    csv: Path = None
    rows: int = 0
    completed: bool = True
    error: str = None
    summary: dict = field(default_factory=dict)
    wall_time: float = 0.0
    steps: int = 0

    def __getitem__(self, name):
        return self.data[:, self.columns.index(name)]


class CsvWriter:
    """time, then <instance>.<variable> columns; %.17g round-trips every double. Written
    beside ``path`` and renamed into place by ``close(completed=True)``; a run that did not
    complete leaves its rows in <stem>.partial.csv (files.ResultFile). ``final`` is where the
    rows are once closed."""

    def __init__(self, path, columns):
        self.path = Path(path)
        self.file = ResultFile(self.path)
        self.f = self.file.f
        self.f.write(",".join(["time"] + list(columns)) + "\n")
        self.f.flush()

    @property
    def final(self):
        return self.file.final

    def write(self, block):
        np.savetxt(self.f, block, fmt="%.17g", delimiter=",")
        self.f.flush()

    def close(self, completed=True):
        return self.file.commit() if completed else self.file.abandon()


class Progress:
    """A one-line progress bar on stderr, shown once a run has taken more than a second."""

    def __init__(self, total, enabled):
        self.total, self.enabled = max(1, total), enabled
        self.start = _time.perf_counter()
        self.last = 0.0
        self.shown = False

    def __bool__(self):
        return self.enabled is not False

    def update(self, i, t):
        now = _time.perf_counter()
        if now - self.last < 0.25:
            return
        self.last = now
        elapsed = now - self.start
        if not self.shown and (self.enabled is None and elapsed < 1.0):
            return
        self.shown = True
        frac = i / self.total
        eta = elapsed * (1 - frac) / frac if frac > 0 else 0.0
        bar = "#" * int(30 * frac)
        sys.stderr.write(f"\r  [{bar:<30s}] {100 * frac:5.1f} %  t = {t:8.4f} s  {eta:6.1f} s left ")
        sys.stderr.flush()

    def done(self):
        if self.shown:
            sys.stderr.write("\n")
            sys.stderr.flush()
