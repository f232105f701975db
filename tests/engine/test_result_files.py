"""Results by suffix (result_files.py): a .mat read back by DyMat (the Modelica tools' result
reader) and by scipy, a .parquet by pyarrow and pandas, each bit for bit the run's rows with
each column's unit and, in Parquet, its own type and what the run covered; a run that did not
complete writes <stem>.partial<suffix>; any other suffix is refused before the run."""
import math

import numpy as np
import pytest

from wriggle.orchestrator import result_files
from wriggle.orchestrator.errors import CosimError
from wriggle.orchestrator.master import run
from wriggle.orchestrator.system import System

H = 1e-3


class Swing:
    inputs = {}
    outputs = {"angle": 0.0, "rate": 1.0}
    parameters = {"fail_at": 1e9}  # s
    units = {"angle": "rad", "rate": "rad/s"}

    def step(self, t, h):
        if t >= self.fail_at:
            raise RuntimeError("the swing broke")
        self.angle = math.sin(3 * (t + h))
        self.rate = 3 * math.cos(3 * (t + h))


def swing(**settings):
    s = System("swing", stop_time=0.2, step=H)
    s.add("pendulum", Swing)
    for k, v in settings.items():
        s.set(k, v)
    return s


def test_a_mat_file_reads_back_in_dymat_and_scipy_bit_for_bit(tmp_path):
    import DyMat
    import scipy.io

    r = run(swing(), keep=True)
    path = result_files.write(r, tmp_path / "r.mat")
    assert path == tmp_path / "r.mat"
    f = DyMat.DyMatFile(str(path))
    assert sorted(f.names()) == ["pendulum.angle", "pendulum.rate"]
    for c in r.columns:
        assert np.array_equal(f.data(c), r[c])
        assert np.array_equal(f.abscissa(c, valuesOnly=True), r.time)
    assert f.description("pendulum.rate") == "[rad/s]"
    m = scipy.io.loadmat(str(path))
    assert m["data_2"].shape == (1 + len(r.columns), len(r.time))
    assert m["data_1"].tolist() == [[r.time[0], r.time[-1]]]  # the time row, binTrans: one row per variable
    assert "".join(m["Aclass"][3]).strip() == "binTrans"
    assert np.ptp(r["pendulum.angle"]) > 0.5  # (the compared signal moves)


def test_a_parquet_file_keeps_each_columns_type_unit_and_what_the_run_covered(tmp_path):
    import pandas as pd
    import pyarrow.parquet as pq

    r = run(swing(), keep=True)
    path = result_files.write(r, tmp_path / "r.parquet")
    t = pq.read_table(path)
    assert t.column_names == ["time"] + list(r.columns)
    assert np.array_equal(t.column("time").to_numpy(), r.time)
    assert np.array_equal(t.column("pendulum.rate").to_numpy(), r["pendulum.rate"])
    assert t.schema.field("pendulum.rate").metadata[b"unit"] == b"rad/s"
    assert t.schema.metadata[b"wriggle.completed"] == b"true"
    assert float(t.schema.metadata[b"wriggle.end_time"]) == r.end_time == pytest.approx(0.2)
    df = pd.read_parquet(path)
    assert np.array_equal(df["pendulum.angle"].to_numpy(), r["pendulum.angle"])


def test_a_run_that_did_not_complete_writes_the_partial_file_saying_so(tmp_path):
    import pyarrow.parquet as pq

    r = run(swing(**{"pendulum.fail_at": 0.05}), keep=True)
    assert not r.completed
    for suffix in (".mat", ".parquet"):
        path = result_files.write(r, tmp_path / f"r{suffix}")
        assert path == tmp_path / f"r.partial{suffix}" and not (tmp_path / f"r{suffix}").exists()
    meta = pq.read_table(tmp_path / "r.partial.parquet").schema.metadata
    assert meta[b"wriggle.completed"] == b"false" and b"the swing broke" in meta[b"wriggle.error"]
    assert float(meta[b"wriggle.end_time"]) < 0.06


def test_another_suffix_or_a_run_without_rows_is_refused(tmp_path):
    r = run(swing(), keep=False)
    for name, words in (("r.txt", "a run writes .csv, .mat, .parquet"), ("r.csv", "written as the run goes"),
                        ("r.mat", "kept no rows in memory")):
        with pytest.raises(CosimError, match=words):
            result_files.write(r, tmp_path / name)
    assert not list(tmp_path.iterdir())


def test_each_format_reads_back_as_the_run_and_a_modelica_tools_dymola_file_reads_too(tmp_path):
    """read() of what write() wrote is the run's rows bit for bit with their units; a Dymola
    file as Modelica tools write it (binNormal, a negated alias, a parameter in data_1) reads as
    its variables."""
    import scipy.io

    r = run(swing(), keep=True)
    for suffix in (".mat", ".parquet"):
        back = result_files.read(result_files.write(r, tmp_path / f"r{suffix}"))
        assert back.columns == r.columns and np.array_equal(back.time, r.time)
        assert np.array_equal(back.data, r.data) and back.units == {"pendulum.angle": "rad", "pendulum.rate": "rad/s"}
    t = np.linspace(0.0, 1.0, 11)

    def chars(rows):
        n = max(len(x) for x in rows)
        return np.array([list(x.ljust(n)) for x in rows], dtype="U1")

    scipy.io.savemat(str(tmp_path / "om.mat"), {
        "Aclass": chars(["Atrajectory", "1.1", "", "binNormal"]),
        "name": chars(["time", "ball.h", "ball.v", "ball.up", "ball.g"]),
        "description": chars(["Time in [s]", "height [m]", "speed [m/s]", "", "gravity [m/s2]"]),
        "dataInfo": np.array([[0, 1, 0, -1], [2, 2, 0, -1], [2, 3, 0, -1], [2, -3, 0, -1], [1, 2, 0, -1]], dtype=np.int32),
        "data_1": np.array([[0.0, 9.81], [1.0, 9.81]]),
        "data_2": np.column_stack([t, 1 - t * t, -2 * t]),
    }, format="4")
    om = result_files.read(tmp_path / "om.mat")
    assert om.columns == ["ball.h", "ball.v", "ball.up", "ball.g"] and np.array_equal(om.time, t)
    assert np.array_equal(om["ball.up"], 2 * t) and np.all(om["ball.g"] == 9.81)
    assert om.units == {"ball.h": "m", "ball.v": "m/s", "ball.g": "m/s2"}
    for name, words in (("none.mat", "not found"), ("r.txt", ".csv, .mat, .parquet")):
        (tmp_path / "r.txt").write_text("x")
        with pytest.raises(CosimError, match=words):
            result_files.read(tmp_path / name)
