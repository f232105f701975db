"""A run's results in the file format its name's suffix says, each readable by its own library:

- ``.csv``: ``time`` then ``<instance>.<variable>``, SI units, written as the run goes
  (results.CsvWriter; FMPy's read_csv and pandas read it);
- ``.mat``: the Dymola result format (MATLAB 4, ``Aclass`` = Atrajectory 1.1 binTrans; ``name``,
  ``description`` with each column's unit in brackets, ``dataInfo``, ``data_1`` holding the time
  span, ``data_2`` every recorded column), which Modelica tools, DyMat, OMPython and
  ``scipy.io.loadmat`` read; values as float64 (integers exact up to 2**53, Booleans 0 / 1);
- ``.parquet``: one column per variable of its own type (float64, int64, uint64, bool, string,
  binary), each field's unit in its metadata (``unit``), and what the run covers in the file's
  (``wriggle.completed``, ``wriggle.stop_time``, ``wriggle.end_time``, ``wriggle.error``); pyarrow
  writes it (pip install pyarrow), pandas and pyarrow read it.

The .mat and .parquet files are written when the run ends, from the rows it kept in memory, by
a file beside the target renamed into place; a run that did not complete writes
``<stem>.partial<suffix>`` instead, as the CSV does. Any other suffix is refused before the run.

``read`` takes any of the three back as a RunResult, a Dymola result written by a Modelica tool
(OpenModelica, Dymola: binTrans or binNormal, aliases by a negative column, constants in
``data_1``) included.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .errors import CosimError
from .files import partial_path, written_beside

FORMATS = {".csv": "CSV", ".mat": "Dymola result (MATLAB 4)", ".parquet": "Parquet"}
STREAMED = ".csv"  # the format written as the run goes; the others at its end


def check_suffix(path, option="--out"):
    """The suffix of ``path`` if this engine writes it; CosimError naming the formats otherwise."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise CosimError(f"{option} {path}: a run writes {', '.join(FORMATS)} ("
                         + "; ".join(f"{k}: {v}" for k, v in FORMATS.items())
                         + f"), chosen by the suffix, not {Path(path).suffix or 'a file without a suffix'}")
    return suffix


def write(result, path):
    """Writes ``result`` (a RunResult with its rows in memory) to ``path`` in the format of its
    suffix (.mat or .parquet), or to <stem>.partial<suffix> if the run did not complete;
    returns the path written."""
    suffix = check_suffix(path)
    if suffix == STREAMED:
        raise CosimError(f"{path}: a CSV is written as the run goes (Master.run(csv=...)), not afterwards")
    if result.data is None:
        raise CosimError(f"{path}: the run kept no rows in memory (keep=False); a {FORMATS[suffix]} file is written "
                         f"from them")
    target = Path(path) if result.completed else partial_path(path)
    with written_beside(target) as tmp:
        (_write_mat if suffix == ".mat" else _write_parquet)(result, tmp)
    return target


def _chars(strings):
    """A MATLAB 4 text matrix of ``strings``, one per column (binTrans), blank-padded."""
    n = max(1, max(len(s) for s in strings))
    a = np.array([list(s.ljust(n)) for s in strings], dtype="U1")
    return np.ascontiguousarray(a.T)


def _write_mat(result, path):
    import scipy.io

    names = ["Time"] + list(result.columns)
    units = ["s"] + [result.units.get(c, "") for c in result.columns]
    descriptions = [f"[{u}]" if u else "" for u in units]
    t = np.asarray(result.time, dtype=float)
    info = np.array([[0, 1, 0, -1]] + [[2, k + 2, 0, -1] for k in range(len(result.columns))], dtype=np.int32)
    span = [float(t[0]), float(t[-1])] if len(t) else [0.0, 0.0]
    aclass = np.array([list(s.ljust(11)) for s in ("Atrajectory", "1.1", "", "binTrans")], dtype="U1")
    scipy.io.savemat(str(path), {
        "Aclass": aclass,
        "name": _chars(names),
        "description": _chars(descriptions),
        "dataInfo": np.ascontiguousarray(info.T),
        "data_1": np.array([span]),  # the time row of the constants' block, at its two points
        "data_2": np.ascontiguousarray(np.column_stack([t, result.data]).T),
    }, format="4")


def _write_parquet(result, path):
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise CosimError(f"{path}: writing Parquet needs pyarrow (pip install pyarrow)") from None
    fields, arrays = [pa.field("time", pa.float64(), metadata={"unit": "s"})], [pa.array(result.time, pa.float64())]
    for c in result.columns:
        values = result[c]
        arrays.append(pa.array(values))
        fields.append(pa.field(c, arrays[-1].type, metadata={"unit": result.units.get(c, "")}))
    covers = {"wriggle.completed": json.dumps(bool(result.completed)),
              "wriggle.stop_time": json.dumps(result.stop_time), "wriggle.end_time": json.dumps(result.end_time),
              "wriggle.error": json.dumps(result.error)}
    pq.write_table(pa.Table.from_arrays(arrays, schema=pa.schema(fields, metadata=covers)), str(path))


def read(path):
    """A results file (.csv, .mat in the Dymola result format, .parquet) as a RunResult with its
    rows in memory (units where the file has them); CosimError naming what is wrong."""
    from .results import RunResult

    path = Path(path)
    if not path.is_file():
        raise CosimError(f"results file not found: {path}")
    suffix = check_suffix(path, "results file")
    if suffix == ".csv":
        try:
            return RunResult.from_csv(path)
        except ValueError as exc:
            raise CosimError(str(exc)) from None
    out = RunResult(columns=[], csv=path, completed=".partial" not in path.name)
    time, columns = (_read_mat if suffix == ".mat" else _read_parquet)(path, out)
    out.columns, out.time, out.rows = list(columns), np.asarray(time, dtype=float), len(time)
    out.data = np.column_stack([np.asarray(v, dtype=float) if np.asarray(v).dtype.kind in "biuf" else
                                np.full(len(time), np.nan) for v in columns.values()]) if columns else \
        np.empty((len(time), 0))
    for name, v in columns.items():
        v = np.asarray(v)
        if v.dtype.kind not in "f":
            out.values[name] = v
    out.end_time = float(out.time[-1]) if len(out.time) else None
    return out


def _text_rows(a, transposed):
    a = np.asarray(a)
    rows = a.T if transposed else a
    return ["".join(str(c) for c in row).rstrip() for row in rows]


def _read_mat(path, out):
    import scipy.io

    try:
        m = scipy.io.loadmat(str(path), chars_as_strings=False)
        info = _text_rows(m["Aclass"], False)
        transposed = info[3] == "binTrans" if len(info) > 3 else True
        names = _text_rows(m["name"], transposed)
        descriptions = _text_rows(m["description"], transposed)
        data_info = np.asarray(m["dataInfo"]).T if transposed else np.asarray(m["dataInfo"])
        blocks = {k: (np.asarray(m[f"data_{k}"]) if transposed else np.asarray(m[f"data_{k}"]).T)
                  for k in (1, 2) if f"data_{k}" in m}
    except (KeyError, IndexError, ValueError, TypeError) as exc:
        raise CosimError(f"{path}: not a result in the Dymola format (Aclass, name, dataInfo, data_1, data_2): "
                         f"{type(exc).__name__}: {exc}") from None
    if 2 not in blocks:
        raise CosimError(f"{path}: the Dymola result has no data_2 (the trajectories)")
    time = blocks[2][0]
    columns = {}
    for name, description, (block, column, *_) in zip(names, descriptions, data_info):
        if int(block) == 0 or column == 0:  # the abscissa, time
            continue
        values = blocks[int(block) if int(block) in blocks else 2][abs(int(column)) - 1]
        if int(block) == 1:  # a constant over the run: its first value at every time
            values = np.full(len(time), values[0])
        columns[name] = np.sign(column) * values
        unit = description[description.rfind("[") + 1:-1] if description.endswith("]") and "[" in description else ""
        if unit:
            out.units[name] = unit
    return time, columns


def _read_parquet(path, out):
    try:
        import pyarrow.parquet as pq
    except ImportError:
        raise CosimError(f"{path}: reading Parquet needs pyarrow (pip install pyarrow)") from None
    try:
        table = pq.read_table(str(path))
    except Exception as exc:
        raise CosimError(f"{path}: not a Parquet file: {type(exc).__name__}: {exc}") from None
    if "time" not in table.column_names:
        raise CosimError(f"{path}: no 'time' column; a results file has time, then <instance>.<variable> columns")
    meta = table.schema.metadata or {}
    if b"wriggle.completed" in meta:
        out.completed = json.loads(meta[b"wriggle.completed"])
        out.error = json.loads(meta.get(b"wriggle.error", b"null"))
    columns = {}
    for field in table.schema:
        if field.name == "time":
            continue
        columns[field.name] = table.column(field.name).to_numpy(zero_copy_only=False)
        unit = (field.metadata or {}).get(b"unit", b"").decode()
        if unit:
            out.units[field.name] = unit
    return table.column("time").to_numpy(), columns
