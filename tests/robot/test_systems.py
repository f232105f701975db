"""The shipped systems run from Python and from the command line with the documented columns;
their CSVs read in fmpy; the kinematics system turns at the kinematic rate."""
import math

import numpy as np
import pytest

from wriggle.systems import SHIPPED, shipped
from wriggle.analysis import run
from wriggle.orchestrator.units import RAD_PER_DEG
from helpers import cli


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_system_runs_from_python_with_documented_columns(name, tmp_path):
    s = shipped(name)
    # the instance names (drive: a FlightController in drive mode, under a control law of its own)
    assert set(s.components) <= {"controller", "wing_aero", "rigid_body", "sensors", "drive"}
    out = tmp_path / f"{name}.csv"
    r = run(s, stop_time=0.05, csv=out, progress=False)
    assert r.completed and r.rows == 501
    header = out.read_text().splitlines()[0].split(",")
    assert header[0] == "time"
    assert all(h.partition(".")[0] in s.components and h.partition(".")[2] for h in header[1:])
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape == (501, len(header))
    assert np.all(np.isfinite(data))
    np.testing.assert_allclose(data[:, 0], np.arange(501) * 1e-4, atol=1e-15)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_system_runs_from_the_cli(name, tmp_path):
    out = tmp_path / "r.csv"
    p = cli("run", name, "--stop-time", "0.02", "--out", str(out), "--quiet")
    assert p.returncode == 0, p.stderr
    assert out.is_file() and f"{name}: 200 steps" in p.stdout


def test_results_csv_reads_in_fmpy(tmp_path):
    from fmpy.util import read_csv

    out = tmp_path / "r.csv"
    run(shipped("stroke-averaged"), stop_time=0.01, csv=out, progress=False)
    table = read_csv(str(out))
    assert "rigid_body.roll" in table.dtype.names and len(table) == 101


def test_kinematics_system_turns_at_the_kinematic_rate():
    """Through controller (torque mode) and RigidBody at 0.1 ms: within 0.5 % of the
    second-order rate -(1/2) A^2 (2 pi F) for 1000 deg/s at 120 Hz (1.33 deg amplitude)."""
    r = run(shipped("kinematics"), progress=False)
    W, F = 1000 * RAD_PER_DEG, 120.0
    A = W / (2 * math.pi * F)
    assert r.summary["mean_yaw_rate"] == pytest.approx(-0.5 * A * A * 2 * math.pi * F, rel=0.005)

