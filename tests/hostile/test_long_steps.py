"""Communication steps too long to take, and SIGINT within a long one."""
import signal
import subprocess
import sys
import time

import pytest




def test_a_communication_step_of_too_many_internal_steps_is_refused(open_fmu):
    f = open_fmu("RigidBody")
    f.initialize(max_step=1e-7)
    with pytest.raises(Exception):
        f.step(1.0)  # 1e7 internal steps
    assert "1000000 per step" in f.last_error() and "smaller communication step" in f.last_error()


@pytest.mark.slow
def test_sigint_is_honoured_within_long_communication_steps(tmp_path):
    """Communication steps of 0.1 s with the body at 1e-7 s internal steps (1e6 internal steps
    each, the most a step may take, a fraction of a second of work): SIGINT still ends the run
    soon, with the rows so far. (The bound is generous, for a shared machine: the whole run
    would take minutes.)"""
    out = tmp_path / "r.csv"
    proc = subprocess.Popen([sys.executable, "-m", "wriggle.cli", "run", "stroke-averaged", "--step", "0.1",
                             "--set", "rigid_body.max_step=1e-7", "--stop-time", "100", "--out", str(out), "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(3)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    waited = time.monotonic() - t0
    assert proc.returncode == 130, err
    assert "interrupted by SIGINT" in err and waited < 30
    assert (tmp_path / "r.partial.csv").is_file()

