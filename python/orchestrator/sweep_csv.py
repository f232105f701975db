"""A sweep's summary CSV: one row per run (run, the swept keys, the task's numbers, status,
error and the experiment's identity), every number as repr(float) so that it reads back exactly;
streamed to <stem>.partial.csv as runs finish and resumable, for the same experiment only."""
from __future__ import annotations

import csv
import os
from pathlib import Path

from .errors import CosimError
from .files import ResultFile, announce_replacing, check_replaceable, partial_path

TEXT_COLUMNS = ("status", "error")
EXPERIMENT = "experiment"  # the last column: Sweep.identity() of the experiment that made the row


def columns_of(keys, numbers):
    """The summary CSV's columns for these swept keys and a task's numbers: run, the keys, the
    numbers, status, error, experiment."""
    return ["run"] + list(keys) + list(numbers) + list(TEXT_COLUMNS) + [EXPERIMENT]


def _line(k, r, columns, identity):
    """Run k's CSV fields: every number as repr(float) (exact when read back), then the texts
    and the experiment's identity."""
    return [k] + [r[c] if c in TEXT_COLUMNS else repr(float(r[c])) for c in columns[1:-1]] + [identity]


def write_csv(rows, path, keys, numbers, identity=""):
    """The summary CSV of finished rows (in the points' order), written atomically."""
    columns = columns_of(keys, numbers)
    with ResultFile(path) as out:
        w = csv.writer(out.f)
        w.writerow(columns)
        for k, r in enumerate(rows):
            if r is not None:
                w.writerow(_line(k, r, columns, identity))
    return Path(path)


def _parse_row(rec):
    """A row as _line wrote it, back: the numbers (every column but run and the texts) exactly."""
    return {c: v if c in TEXT_COLUMNS else float(v) for c, v in rec.items() if c not in ("run", EXPERIMENT)}


class SweepCsv:
    """The summary CSV of a sweep as it runs: one row per finished run, flushed, in
    <stem>.partial.csv beside ``out`` (locked, so a second sweep to the same file is refused
    while this one runs); ``finish()`` writes ``out`` in the points' order and removes the
    partial file; after an interrupt the partial file stays. ``resume``: the rows already in
    the partial file (or in ``out``) are kept and their points are not run again, if they are
    of the same experiment (``identity``, Sweep.identity()); rows of another are refused."""

    def __init__(self, out, keys, numbers, points, resume=False, identity=""):
        import fcntl

        self.identity = identity
        self.out, self.partial = Path(out), partial_path(out)
        if not resume:
            announce_replacing(self.out)
        self.keys, self.numbers = list(keys), list(numbers)
        self.columns = columns_of(keys, numbers)
        self.out.parent.mkdir(parents=True, exist_ok=True)
        check_replaceable(self.partial)
        existed = self.partial.exists()
        fd = os.open(self.partial, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise CosimError(f"another sweep is writing {self.out} (its rows go to {self.partial}); wait for it "
                              f"to finish or choose another --out") from None
        self.f = os.fdopen(fd, "r+", newline="")
        self.done = {}
        if not resume and existed:
            try:
                self._check_own()
            except BaseException:
                self.f.close()
                raise
        if resume:
            try:
                self.done = self._read(points)
            except BaseException:  # refused: the files stay as they were, no partial file is left
                self.f.close()
                if not existed:
                    self.partial.unlink(missing_ok=True)
                raise
        self.f.seek(0)
        self.f.truncate()
        self._w = csv.writer(self.f)
        self._w.writerow(self.columns)
        for k in sorted(self.done):
            self._w.writerow(_line(k, self.done[k], self.columns, self.identity))
        self.f.flush()

    def _check_own(self):
        """Without --resume, a partial file already there is replaced only if it holds rows of
        this same experiment (a new start of it); the rows of another sweep, or a file that is no
        sweep's, are refused: they are the only copy of what that run finished."""
        text = self.f.read()
        self.f.seek(0)
        if not text.strip():
            return
        lines = list(csv.reader(text.splitlines()))
        ours = lines[0] == self.columns and all(len(r) != len(self.columns) or r[-1] == self.identity
                                                for r in lines[1:])
        if not ours:
            raise CosimError(f"{self.partial} holds the rows of an unfinished run of another sweep, or is no "
                              f"sweep's file; it is the only copy of them: give another --out, or move it away")
        announce_replacing(self.partial)

    def _read(self, points):
        text = self.f.read()
        source = self.partial
        if not text.strip() and self.out.is_file():
            text, source = self.out.read_text(), self.out
        if not text.strip():
            return {}
        if not text.endswith("\n"):  # a line cut by a kill: dropped, its point runs again
            text = text[:text.rfind("\n") + 1]
        lines = list(csv.reader(text.splitlines()))
        if not lines or lines[0] != self.columns:
            raise CosimError(f"--resume: {source} has the columns {','.join(lines[0]) if lines else '(none)'}; this "
                              f"sweep writes {','.join(self.columns)}: not the same sweep")
        done = {}
        for rec in lines[1:]:
            if len(rec) != len(self.columns):
                continue
            d = dict(zip(self.columns, rec))
            try:
                k = int(d["run"])
                row = _parse_row(d)
            except ValueError:
                raise CosimError(f"--resume: {source}: row {rec[:2]} is not a sweep row") from None
            if not 0 <= k < len(points) or any(row[key] != float(points[k][key]) for key in self.keys):
                raise CosimError(f"--resume: {source}: run {k} has other parameter values than this sweep's point "
                                  f"{k}: not the same sweep (the same --grid and --seeds as the first run?)")
            done[k] = ({**points[k], **row}, d[EXPERIMENT])
        other = next((e for _, e in done.values() if e != self.identity), None)
        if other is not None:
            raise CosimError(f"--resume: {source} holds rows of another experiment (identity {other}, this sweep's "
                              f"is {self.identity}): another system, --set, --stop-time, --step or FMU version; run "
                              f"it without --resume, or give another --out")
        return {k: row for k, (row, _) in done.items()}

    def write(self, k, row):
        """Appends run k's row to the partial file and flushes it."""
        self._w.writerow(_line(k, row, self.columns, self.identity))
        self.f.flush()

    def finish(self, rows):
        """Writes the complete CSV in the points' order and removes the partial file."""
        final = write_csv(rows, self.out, self.keys, self.numbers, self.identity)
        self.f.close()
        self.partial.unlink(missing_ok=True)
        return final

    def close(self):
        """Closes the partial file (its rows stay)."""
        if not self.f.closed:
            self.f.close()
