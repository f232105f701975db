"""Set-up once, many runs: FMUs extracted and instantiated once per process and reset between
runs (fmi2Reset / fmi3Reset), for the many short runs of a sweep.

    with Kept() as kept, kept.active():
        for point in points:
            Master(system_for(point)).run()   # every Master made here takes its FMUs from kept

A Master made while a Kept is active takes, for each component, an instance of the same FMU
file under the same instance name that an earlier Master gave back, or instantiates one from
the FMU extracted once. When it closes, its instances are reset and kept for the next Master;
an instance of a run that failed (or whose reset fails) is freed instead, so a run never
starts from an FMU in an error state. After a reset an FMU is as freshly instantiated (the FMI
standard's contract), and the Master sets the start values and initializes it as it does any
instance: a run gives the same bits as on fresh instances (tests/engine/test_reuse.py).
"""
from __future__ import annotations

import contextlib
import contextvars
import os
from pathlib import Path

from .files import NOT_FOR_RUNNING, extract, temporary_folder

_ACTIVE = contextvars.ContextVar("kept_instances", default=None)


def active():
    """The Kept that Masters made now take their FMUs from, or None."""
    return _ACTIVE.get()


class Kept:
    """Extracted FMUs and idle instances of one process, reused run after run."""

    def __init__(self, dir=None):
        self._dir = dir        # where its folder is made (None: the system's temporary directory)
        self._folder = None
        self._real = {}        # an FMU's path as given -> the file it names
        self._extracted = {}   # (FMU file, size, mtime) -> its extracted folder
        self._idle = {}        # (instance name, Model Exchange, FMU file, size, mtime) -> [Instance]
        self.instantiated = 0  # instances made, and reused, so far (what a benchmark reads)
        self.reused = 0

    @contextlib.contextmanager
    def active(self):
        """Masters made inside the block take their FMUs from this Kept."""
        token = _ACTIVE.set(self)
        try:
            yield self
        finally:
            _ACTIVE.reset(token)

    def _file(self, fmu):
        path = self._real.get(str(fmu))
        if path is None:
            path = self._real[str(fmu)] = os.path.realpath(fmu)
        st = os.stat(path)
        return path, st.st_size, st.st_mtime_ns  # (an FMU file rewritten in place is a new one)

    def directory(self, fmu, what):
        """The FMU's extracted folder, extracted on the first call for that file."""
        key = self._file(fmu)
        if key not in self._extracted:
            if self._folder is None:
                self._folder = temporary_folder("wriggle-kept-", dir=self._dir)
            self._extracted[key] = str(extract(key[0], self._folder.path / f"{len(self._extracted)}_{Path(fmu).stem}",
                                               what=what, skip=NOT_FOR_RUNNING))
        return self._extracted[key]

    def take(self, comp, start, make):
        """An idle instance of ``comp``'s FMU under its name, reset and set up for a run from
        ``start`` (s), or ``make(folder)``'s new one."""
        key = (comp.name, comp.model_exchange, *self._file(comp.fmu))
        idle = self._idle.get(key)
        if idle:
            self.reused += 1
            return idle.pop().again(comp, start)
        self.instantiated += 1
        return make(self.directory(comp.fmu, f"{comp.name} ({comp.fmu})"))

    def give(self, inst, clean):
        """Takes an instance back once its Master is done with it: reset and kept if its run was
        clean, freed otherwise (or if the reset fails, or this Kept is closed)."""
        if clean and not inst.failed and self._folder is not None:
            try:
                inst.reset()
            except Exception:
                inst.free()
                return
            key = (inst.comp.name, inst.comp.model_exchange, *self._file(inst.comp.fmu))
            self._idle.setdefault(key, []).append(inst)
        else:
            inst.free()

    def close(self):
        """Frees every idle instance and removes the extracted files."""
        for idle in self._idle.values():
            for inst in idle:
                inst.free()
        self._idle = {}
        self._extracted = {}
        if self._folder is not None:
            self._folder.cleanup()
            self._folder = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

