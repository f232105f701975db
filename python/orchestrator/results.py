"""Results of a run: what run() returns (RunResult), the CSV stream it writes (CsvWriter:
``time`` then ``<instance>.<variable>`` columns, SI units, %.17g so every double round-trips,
flushed block by block so that a failure or an interrupt keeps every row so far), and the
progress bar of long runs. What observers find (a summary, say) they add to the RunResult."""
from __future__ import annotations

import csv
import io
import sys
import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .files import ResultFile


@dataclass
class RunResult:
    """What a run returns. ``r["rigid_body.yaw"]`` (or ``r["yaw"]`` where one component has a
    variable of that name) is a column as a numpy array, ``r.time`` the communication points;
    ``r.to_pandas()`` is a DataFrame of the same. ``summary`` is what the run's observers
    summarised (empty without one), ``units`` each column's unit from its FMU's
    modelDescription. A result says what it covers: ``end_time`` is the last communication point
    recorded and ``stop_time`` the one the experiment asked for; ``completed`` is True only for a
    run that reached its stop time without a failure, else ``error`` says why it ended where it
    did (the rows up to there are kept, in memory and in ``csv``, as <stem>.partial.csv)."""

    columns: list                # <instance>.<variable>, as recorded
    time: np.ndarray = None      # s
    data: np.ndarray = None      # rows x columns, when kept in memory
    csv: Path = None
    rows: int = 0
    completed: bool = True
    error: str = None
    summary: dict = field(default_factory=dict)
    wall_time: float = 0.0       # s
    steps: int = 0
    units: dict = field(default_factory=dict)  # column -> unit ('' where the FMU declares none)
    stop_time: float = None      # s, the experiment's
    end_time: float = None       # s, the last point recorded

    def column_name(self, name):
        """The full column name of ``name``: itself, or the one ``<instance>.<name>`` column;
        KeyError naming the candidates otherwise."""
        if name in self.columns or name == "time":
            return name
        matches = [c for c in self.columns if c.partition(".")[2] == name]
        if len(matches) == 1:
            return matches[0]
        if matches:
            raise KeyError(f"{name!r} is ambiguous: {', '.join(matches)}")
        raise KeyError(f"no column {name!r}; the columns are: {', '.join(self.columns)}")

    def __getitem__(self, name):
        if self.data is None:
            raise KeyError(f"{name!r}: the run kept no rows in memory (keep=False); read {self.csv}")
        name = self.column_name(name)
        return self.time if name == "time" else self.data[:, self.columns.index(name)]

    def __contains__(self, name):
        try:
            self.column_name(name)
            return True
        except KeyError:
            return False

    def to_pandas(self):
        """A pandas DataFrame indexed by time (s), one column per ``<instance>.<variable>``, SI
        units as recorded; ``df.attrs["units"]`` maps each column to its unit. pandas is an
        optional dependency (pip install pandas)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("RunResult.to_pandas() needs pandas: pip install pandas") from None
        if self.data is None:
            raise ValueError(f"the run kept no rows in memory (keep=False); pandas.read_csv({str(self.csv)!r}) "
                             f"reads its CSV")
        df = pd.DataFrame(self.data, index=pd.Index(self.time, name="time"), columns=list(self.columns))
        df.attrs["units"] = {c: self.units.get(c, "") for c in self.columns}
        df.attrs["completed"] = self.completed
        return df

    @classmethod
    def from_csv(cls, path):
        """A results CSV written by a run (``time`` then ``<instance>.<variable>`` columns) as a
        RunResult, for analysis and figures; its units are not in the file and stay unknown."""
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"results file not found: {path}")
        with open(path, newline="") as f:
            header = next(csv.reader([f.readline()]), [])
        if not header or header[0] != "time":
            raise ValueError(f"{path}: the first column must be 'time' (a wriggle results CSV)")
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        if data.shape[0] == 0 or data.shape[1] != len(header):
            raise ValueError(f"{path}: no rows, or rows of another width than the header's {len(header)} columns")
        return cls(columns=header[1:], time=data[:, 0], data=data[:, 1:], csv=path, rows=len(data),
                   completed=".partial" not in path.name)


def csv_line(fields):
    """One CSV line (RFC 4180): a field with a comma, a quote or a line break is quoted, so that
    FMI names such as ``roll[1,2]`` keep their column."""
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerow(fields)
    return out.getvalue()


class CsvWriter:
    """time, then <instance>.<variable> columns; %.17g round-trips every double. Written
    beside ``path`` and renamed into place by ``close(completed=True)``; a run that did not
    complete leaves its rows in <stem>.partial.csv (files.ResultFile). ``final`` is where the
    rows are once closed."""

    def __init__(self, path, columns):
        self.path = Path(path)
        self.file = ResultFile(self.path)
        self.f = self.file.f
        self.f.write(csv_line(["time"] + list(columns)))
        self.f.flush()

    @property
    def final(self):
        """Where the rows are once closed: the target, or <stem>.partial.csv."""
        return self.file.final

    def write(self, block):
        """Appends a block of rows (time first) and flushes it."""
        np.savetxt(self.f, block, fmt="%.17g", delimiter=",")
        self.f.flush()

    def close(self, completed=True):
        """Renames the file into place (completed) or keeps it as partial; returns the path."""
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
        """Point i of the run at time t (s): redraws the bar, at most four times a second."""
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
        """Ends the bar's line, if it was shown."""
        if self.shown:
            sys.stderr.write("\n")
            sys.stderr.flush()
