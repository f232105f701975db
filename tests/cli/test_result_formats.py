"""`wriggle run --out` by suffix: .mat and .parquet hold the same numbers as the .csv (read by
their own libraries); another suffix is refused before anything runs."""
import numpy as np

from helpers import cli, one_line_error


def test_run_writes_mat_and_parquet_with_the_csvs_numbers(tmp_path):
    import DyMat
    import pyarrow.parquet as pq

    from wriggle.orchestrator.results import RunResult

    for name in ("r.csv", "r.mat", "r.parquet"):
        p = cli("run", "kinematics", "--stop-time", "0.05", "--quiet", "--out", str(tmp_path / name))
        assert p.returncode == 0, p.stderr
        assert f"-> {tmp_path / name}" in p.stdout
    ref = RunResult.from_csv(tmp_path / "r.csv")
    mat = DyMat.DyMatFile(str(tmp_path / "r.mat"))
    table = pq.read_table(tmp_path / "r.parquet")
    assert table.column_names == ["time"] + list(ref.columns)
    assert np.ptp(ref["rigid_body.yaw"]) > 0
    for c in ref.columns:
        assert np.array_equal(mat.data(c), ref[c]), c  # the CSV's shortest round-trip text is exact
        assert np.array_equal(table.column(c).to_numpy(), ref[c]), c


def test_a_results_file_of_another_suffix_is_refused_before_the_run(tmp_path):
    one_line_error(cli("run", "kinematics", "--out", str(tmp_path / "r.txt")), "--out", ".csv, .mat, .parquet", ".txt")
    assert not list(tmp_path.iterdir())
