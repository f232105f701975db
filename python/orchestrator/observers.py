"""What watches a run. The master steps; observers see the values it records, and a caller adds
its own without touching the loop (libcosim's observer, in Python).

An observer names the variables it reads (``variables(master)``, called once when the Master is
made), is told when the run starts (``start(master)``), gets every communication point's values
of those variables in blocks (``observe(time, values)``) and, when the run ends, the RunResult
to add to (``finish(result)``: a summary, say). The blocks start at multiples of ``CHUNK``
points from the grid's origin and are at most CHUNK points long, whatever the machine's load,
the master's block size or how a caller splits the run with step_until(): an observer that
sums per block gets the same bits every time.

``Recorder`` is the master's own: the requested columns every ``record_every`` points (grid-
absolute), to a CSV stream and to memory.
"""
from __future__ import annotations

import numpy as np

CHUNK = 4096  # communication points per block an observer sees


class Observer:
    """Watches a run; override what you need (see the module's docstring)."""

    def variables(self, master):
        """The <instance>.<variable> names this observer reads at every communication point."""
        return []

    def start(self, master):
        """The run starts (the FMUs are initialized); ``master`` has its settings."""

    def observe(self, time, values):
        """A block of consecutive communication points: ``time`` (n,) in s, ``values`` (n, k)
        of this observer's variables in their order."""

    def finish(self, result):
        """The run has ended, completed or not (``result.completed``, ``result.error``); add
        what this observer found to ``result``."""


class Feed:
    """Delivers rows of every communication point ([time, columns...]) to observers in blocks
    aligned to multiples of CHUNK points of the grid."""

    def __init__(self, observers, columns):
        self.targets = []
        for obs, names in observers:
            self.targets.append((obs, np.array([1 + columns.index(n) for n in names], dtype=int)))
        self.pending = np.empty((CHUNK, 1 + len(columns)))
        self.n = 0

    def add(self, rows, i_first):
        """Rows of the points i_first, i_first + 1, ..."""
        j = 0
        while j < len(rows):
            i = i_first + j
            take = min(CHUNK - i % CHUNK, len(rows) - j)
            self.pending[self.n:self.n + take] = rows[j:j + take]
            self.n += take
            j += take
            if (i + take) % CHUNK == 0:
                self.flush()

    def flush(self):
        """Delivers the rows held (a block that ends the run, or a whole chunk)."""
        if self.n:
            block = self.pending[:self.n]
            for obs, idx in self.targets:
                obs.observe(block[:, 0], block[:, idx])
            self.n = 0


class Recorder:
    """The requested columns every ``every`` points (grid-absolute, so the same rows whatever
    the start), to ``writer`` (a CsvWriter, or None) and, with ``keep``, to memory."""

    def __init__(self, ncolumns, every, writer=None, keep=True):
        self.ncolumns, self.every, self.writer, self.keep = ncolumns, every, writer, keep
        self.kept, self.rows = [], 0

    def add(self, rows, i_first, decimated=False, last=None):
        """Rows of the points i_first, i_first + 1, ... (``decimated``: only the recorded
        points' rows, already one every ``every`` points and the run's last). ``last``: the
        run's last point, when it is among these rows: recorded whether on the grid or not."""
        if decimated:
            out = rows[:, :1 + self.ncolumns]
        else:
            out = rows[(-i_first) % self.every::self.every, :1 + self.ncolumns]
            j = None if last is None else last - i_first
            if j is not None and 0 <= j < len(rows) and last % self.every:
                out = np.vstack([out, rows[j:j + 1, :1 + self.ncolumns]])
        if not len(out):
            return
        if self.writer:
            self.writer.write(out)
        if self.keep:
            self.kept.append(out.copy())
        self.rows += len(out)

    def arrays(self):
        """(time, data) of the rows kept, or (None, None)."""
        if not self.kept:
            return None, None
        rows = np.vstack(self.kept)
        return rows[:, 0], rows[:, 1:]
