"""Input files as other FMI tools write them (FMPy's and fmusim's convention): a CSV whose first
column is ``time`` (s) and whose other columns are named by input variables, a value of the
variable's type in each field (numbers, true / false, text, hex for Binary).

The standard's rules for playing them: a continuous Float input is interpolated linearly
between the rows and held at its first and last values outside them; every other input (a
discrete Float, the integers, Boolean, String, Binary) is held from each row's time on. Two rows
of one time are a jump: at that time and after, the later one holds.

``read_input_file(path, system)`` returns {key: Signal}, which Master(inputs=...) plays.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import CosimError, alternatives
from .files import MAX_SIGNAL_TIME, csv_lines

@dataclass
class Signal:
    """The rows of one input: times (s, non-decreasing) and values as text or numbers;
    ``continuous``: interpolated linearly between rows, else held."""
    times: list
    values: list
    continuous: bool = False

    def points(self, origin, step, i0, i_end):
        """[(point, value, ramp)] on the grid origin + i step, from point i0 up to i_end: held,
        each value from the first point at or after its time (ramp None); continuous, one
        record per stretch of points between two rows, its value at its first point and the
        ramp (ta, va, tb, vb, until) by which the loop interpolates the rest up
        to point ``until`` (plan.Input): as many records as rows, however long the run."""
        if not self.continuous:
            return [(max(i0, math.ceil((ti - origin) / step - 1e-9)), v, None) for ti, v in zip(self.times, self.values)]
        t = np.asarray(self.times, dtype=float)
        v = np.asarray(self.values, dtype=float)
        first = max(i0, math.ceil((t[0] - origin) / step - 1e-9))
        last = min(i_end, max(first, math.ceil((t[-1] - origin) / step - 1e-9)))
        out = [(i0, float(v[0]), None)]  # before its first row, an input holds its first value
        previous = None  # the row of the stretch the last chunk ended in
        for a in range(first, last + 1, CHUNK):
            p = np.arange(a, min(a + CHUNK, last + 1))
            tp = origin + p * step
            x, j = interpolate(t, v, tp)
            row = np.where(tp >= t[-1], -1, j)  # the row a stretch begins at (-1: after the last, held)
            starts = np.flatnonzero(np.r_[True, row[1:] != row[:-1]])
            for s, e in zip(starts, np.r_[starts[1:], len(p)] - 1):
                jj = int(row[s])
                if s == 0 and jj == previous:  # the stretch goes on from the last chunk
                    if jj >= 0:
                        point, value, ramp = out[-1]
                        out[-1] = (point, value, ramp[:4] + (float(p[e]),))
                elif jj < 0:
                    out.append((int(p[s]), float(v[-1]), None))
                else:
                    k = jj + 1  # (a row before the last: the points after the last row are held)
                    out.append((int(p[s]), float(x[s]), (float(t[jj]), float(v[jj]), float(t[k]), float(v[k]),
                                                         float(p[e]))))
                previous = jj
        return out


CHUNK = 1 << 16  # grid points interpolated at once, to find where the stretches between rows begin


def interpolate(t, v, tp):
    """The values at the times tp of rows (t, v) interpolated linearly, held at the first and
    last values outside them (the last row of one time wins), and the row each lies after. The
    compiled loop's ramps (schedule.hpp, Input::at) compute the same, operation for operation."""
    j = np.clip(np.searchsorted(t, tp, side="right") - 1, 0, len(t) - 1)  # the last row at or before
    k = np.minimum(j + 1, len(t) - 1)
    span = t[k] - t[j]
    w = np.where(span > 0, (tp - t[j]) / np.where(span > 0, span, 1.0), 0.0)
    w = np.clip(w, 0.0, 1.0)
    x = v[j] + w * (v[k] - v[j])
    x[tp >= t[-1]] = v[-1]
    return x, j


def _key(system, name, path):
    """The <instance>.<input> a column names: itself, or the one component's unconnected input
    of that name."""
    if "." in name and name.partition(".")[0] in system.components:
        inst, _, var = name.partition(".")
        system.component(inst).variable(var, "input")
        return name
    connected = {(k.dst, k.dst_var) for k in system.connections}
    owners = [c.name for c in system.components.values()
              if name in c.variables and c.variables[name].causality == "input" and (c.name, name) not in connected]
    if len(owners) == 1:
        return f"{owners[0]}.{name}"
    if owners:
        raise CosimError(f"{path}: column {name!r} is an input of {', '.join(owners)}; name it <instance>.{name}")
    inputs = [f"{c.name}.{v.name}" if len(system.components) > 1 else v.name
              for c in system.components.values() for v in c.md.modelVariables if v.causality == "input"]
    hint = alternatives(name, inputs, "inputs", limit=len(inputs)) if inputs else "the system has no inputs"
    raise CosimError(f"{path}: column {name!r} is not an input; {hint}")


def read_input_file(path, system):
    """{<instance>.<input>: Signal} from a CSV of time and input columns (see the module's
    docstring); CosimError naming the file, line and column of what is wrong."""
    path = Path(path)
    try:
        lines = csv_lines(path, "input file", "a CSV of time and inputs")
    except ValueError as exc:
        raise CosimError(str(exc)) from None
    if not lines or lines[0][1][0].strip() != "time" or len(lines[0][1]) < 2:
        raise CosimError(f"{path}: expected a header 'time,<input>,...' naming inputs")
    names = [x.strip() for x in lines[0][1][1:]]
    keys = [_key(system, n, path) for n in names]
    if len(set(keys)) != len(keys):
        raise CosimError(f"{path}: an input named twice in the header")
    rows = lines[1:]
    if not rows:
        raise CosimError(f"{path}: no rows after the header")
    times = []
    for k, r in rows:
        if len(r) != len(names) + 1:
            raise CosimError(f"{path}, line {k}: {len(r)} fields, not {len(names) + 1} (the header's)")
        try:
            t = float(r[0])
        except ValueError:
            raise CosimError(f"{path}, line {k}: time {r[0]!r} is not a number") from None
        if not math.isfinite(t) or abs(t) > MAX_SIGNAL_TIME:
            raise CosimError(f"{path}, line {k}: time {r[0]} must be finite and within {MAX_SIGNAL_TIME:g} s")
        if times and t < times[-1]:
            raise CosimError(f"{path}, line {k}: times must not decrease ({t} after {times[-1]})")
        times.append(t)
    out = {}
    for j, key in enumerate(keys):
        inst, _, var = key.partition(".")
        v = system.components[inst].variable(var)
        continuous = v.type in ("Real", "Float32") and v.variability == "continuous"
        # a String's value is its field as written (spaces are characters of it); a number's, stripped
        values = [r[j + 1] if v.type == "String" else r[j + 1].strip() for _, r in rows]
        if continuous:
            try:
                values = [float(x) for x in values]
            except ValueError:
                raise CosimError(f"{path}: column {names[j]}: a value is not a number") from None
            if not all(math.isfinite(x) for x in values):
                raise CosimError(f"{path}: column {names[j]}: values must be finite")
        out[key] = Signal(times, values, continuous)
    return out
