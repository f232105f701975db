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

from .errors import alternatives
from .files import ResultFile
from .values import EXACT_IN_DOUBLE, FLOAT, as_float, text, typed


@dataclass
class RunResult:
    """What a run returns. ``r["rigid_body.yaw"]`` (or ``r["yaw"]`` where one component has a
    variable of that name) is a column as a numpy array, ``r.time`` the communication points;
    ``r.to_pandas()`` is a DataFrame of the same. ``summary`` is what the run's observers
    summarised (empty without one), ``metrics`` the metrics it was measured by (metrics.py), ``units`` each column's unit from its FMU's
    modelDescription. A result says what it covers: ``end_time`` is the last communication point
    recorded and ``stop_time`` the one the experiment asked for; ``completed`` is True only for a
    run that reached its stop time without a failure, else ``error`` says why it ended where it
    did (the rows up to there are kept, in memory and in ``csv``, as <stem>.partial.csv). A
    run that one of its FMUs ended (FMI 3's terminateSimulation, FMI 2's fmi2Terminated) is
    complete up to the point where it ended: ``ended`` says which FMU ended it and when, and
    ``end_time`` is that point.

    Columns of every FMI type: ``r[name]`` is float64 for Float64 and Float32 columns, int64 or
    uint64 for the integers (exact), bool for Boolean, str for String, bytes for Binary
    (``types`` names each column's type as values.KINDS does). ``data`` holds every column as
    float64: integers exactly up to 2**53, Boolean as 0 / 1, String and Binary as NaN."""

    columns: list                # <instance>.<variable>, as recorded
    time: np.ndarray = None      # s
    data: np.ndarray = None      # rows x columns, when kept in memory
    csv: Path = None
    rows: int = 0
    completed: bool = True
    error: str = None
    summary: dict = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)  # name -> number (metrics.py), where the run asked for them
    wall_time: float = 0.0       # s
    steps: int = 0
    units: dict = field(default_factory=dict)  # column -> unit ('' where the FMU declares none)
    stop_time: float = None      # s, the experiment's
    end_time: float = None       # s, the last point recorded
    ended: str = None            # which FMU ended the simulation, and when
    types: dict = field(default_factory=dict)   # column -> type of its values (values.KINDS)
    values: dict = field(default_factory=dict)  # column -> its exact values, for columns not of floats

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
        raise KeyError(f"no column {name!r}; {alternatives(name, self.columns, 'columns', limit=50)}")

    def __getitem__(self, name):
        if self.data is None:
            raise KeyError(f"{name!r}: the run kept no rows in memory (keep=False); read {self.csv}")
        name = self.column_name(name)
        if name in self.values:
            return self.values[name]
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
        df = pd.DataFrame({c: self[c] for c in self.columns}, index=pd.Index(self.time, name="time"),
                          columns=list(self.columns))
        df.attrs["units"] = {c: self.units.get(c, "") for c in self.columns}
        df.attrs["completed"] = self.completed
        return df

    @classmethod
    def from_csv(cls, path):
        """A results CSV written by a run (``time`` then ``<instance>.<variable>`` columns) as a
        RunResult, for analysis and figures; its units are not in the file and stay unknown. A
        column of numbers is float64 (a Boolean column's 0 / 1 too), or int64 / uint64 where
        every field is an integer too large for a double to hold exactly; true / false are
        Boolean; any other text is a String column (a Binary column reads back as its hex
        text)."""
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"results file not found: {path}")
        with open(path, newline="") as f:
            table = list(csv.reader(f))
        header = table[0] if table else []
        if not header or header[0] != "time":
            raise ValueError(f"{path}: the first column must be 'time' (a wriggle results CSV)")
        rows = table[1:]
        if not rows or any(len(r) != len(header) for r in rows):
            raise ValueError(f"{path}: no rows, or rows of another width than the header's {len(header)} columns")
        out = cls(columns=header[1:], csv=path, rows=len(rows), completed=".partial" not in path.name)
        fields = list(zip(*rows))
        out.time = np.array(fields[0], dtype=np.float64)
        data = np.empty((len(rows), len(header) - 1))
        for j, (name, column) in enumerate(zip(header[1:], fields[1:])):
            values, kind = read_column(column)
            if kind != "float64":
                out.values[name] = values
            out.types[name] = kind
            data[:, j] = values if kind in ("float64", "int64", "uint64", "boolean") else np.nan
        out.data = data
        return out


def read_column(fields):
    """(values, type) of a CSV column's text fields (see RunResult.from_csv)."""
    try:
        values = np.array(fields, dtype=np.float64)
    except ValueError:
        if all(f in ("true", "false") for f in fields):
            return np.array([f == "true" for f in fields]), "boolean"
        return np.array(fields, dtype=object), "string"
    if all(f.lstrip("-").isdigit() for f in fields) and any(abs(x) >= 2 ** 53 for x in values):
        ints = [int(f) for f in fields]
        if all(i >= 0 for i in ints) and max(ints) >= 2 ** 63:
            return np.array(ints, dtype=np.uint64), "uint64"
        return np.array(ints, dtype=np.int64), "int64"
    return values, "float64"


def csv_line(fields):
    """One CSV line (RFC 4180): a field with a comma, a quote or a line break is quoted, so that
    FMI names such as ``roll[1,2]`` keep their column."""
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerow(fields)
    return out.getvalue()


class CsvWriter:
    """time, then <instance>.<variable> columns; %.17g round-trips every double, integers are
    written as they are, Boolean as 0 / 1, Binary as hex (values.text). Written beside
    ``path`` and renamed into place by ``close(completed=True)``; a run that did not complete
    leaves its rows in <stem>.partial.csv (files.ResultFile). ``final`` is where the rows are
    once closed. kinds: each column's kind (default: all Float64); texts: the run's String and
    Binary values by number, for their cells; shown: the path as the user gave it (for messages
    and ``final``), where ``path`` is it resolved."""

    def __init__(self, path, columns, kinds=None, texts=None, shown=None):
        self.path = Path(path)
        self.kinds = list(kinds) if kinds is not None else [0] * len(columns)
        self.floats = all(k in FLOAT for k in self.kinds)
        self.exact = all(k in EXACT_IN_DOUBLE for k in self.kinds)  # as doubles, every value exact
        self.texts = texts
        self.file = ResultFile(self.path, shown=shown)
        self.f = self.file.f
        self.f.write(csv_line(["time"] + list(columns)))
        self.f.flush()

    @property
    def final(self):
        """Where the rows are once closed: the target, or <stem>.partial.csv."""
        return self.file.final

    def write(self, block):
        """Appends a block of rows (time first) and flushes it."""
        if self.floats:
            np.savetxt(self.f, block, fmt="%.17g", delimiter=",")
        elif self.exact:
            values = np.column_stack([block[:, 0]] + [as_float(block[:, j + 1], k) for j, k in enumerate(self.kinds)])
            np.savetxt(self.f, values, fmt="%.17g", delimiter=",")
        else:
            columns = [text(block[:, 0], 0)] + [text(typed(block[:, j + 1], k, self.texts), k)
                                                for j, k in enumerate(self.kinds)]
            csv.writer(self.f, lineterminator="\n").writerows(zip(*columns))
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
