"""Sweeps interrupted, resumed, doubled up on one file, or given arguments that cannot be meant."""
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from wriggle.orchestrator import files as wf
from wriggle.orchestrator import write_ssp
from wriggle.systems import shipped
from wriggle import sweep_rows
from wriggle.orchestrator import sweep as sw

from helpers import cli, one_line_error

pytestmark = pytest.mark.slow  # process pools, signals to them, resumed sweeps


def _group_alive(pgid):
    alive = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()
            if int(fields[2]) == pgid and fields[0] != "Z":
                alive.append(int(d.name))
    return alive


SWEEP = ["sweep", "stroke-averaged", "--grid", "controller.wriggle_frequency=2:20:10", "--stop-time", "60",
         "--workers", "2", "--quiet"]


def _children(pid):
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(d.name))
    return out


@pytest.mark.parametrize("sig,code,target", [(signal.SIGINT, 130, "group"), (signal.SIGTERM, 143, "main"),
                                             (signal.SIGTERM, 143, "group"), (signal.SIGTERM, 143, "workers")])
def test_an_interrupted_sweep_keeps_its_rows_stops_its_workers_and_resumes(tmp_path, sig, code, target):
    """Ten runs of 6e5 steps on two workers; the signal comes after the second row is in the
    partial CSV, to the main process, to its whole process group (a terminal's Ctrl-C, a batch
    system's kill) or to the workers alone (which then return their points unfinished, and
    the queue with them, before the main process knows). Every finished row stays, no process
    of the group is left, nothing stays in the temporary folder, and --resume runs only the
    other points: the final CSV equals the rows of an uninterrupted sweep."""
    out = tmp_path / "s.csv"
    partial = tmp_path / "s.partial.csv"
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = {**os.environ, "TMPDIR": str(tmp)}
    proc = subprocess.Popen([sys.executable, "-m", "wriggle.cli", *SWEEP, "--out", str(out)], text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, start_new_session=True)
    deadline = time.time() + 300
    while time.time() < deadline and (not partial.exists() or len(partial.read_text().splitlines()) < 3):
        time.sleep(0.1)
    if target == "group":
        os.killpg(proc.pid, sig)
    elif target == "main":
        proc.send_signal(sig)
    else:
        workers = [p for p in _children(proc.pid)]
        assert workers
        for w in workers:
            os.kill(w, sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err
    assert "Traceback" not in err
    finished = int(re.search(r"(\d+) of 10 runs finished", err).group(1))
    assert 2 <= finished < 10 and str(partial) in err and "--resume" in err
    time.sleep(0.5)
    assert _group_alive(proc.pid) == []  # no worker left running
    assert list(tmp.iterdir()) == []
    rows = partial.read_text().splitlines()
    assert len(rows) == 1 + finished and not out.exists()
    p = cli("--debug", *SWEEP, "--out", str(out), "--resume", env={"TMPDIR": str(tmp)})
    assert p.returncode == 0, p.stderr
    assert not partial.exists()
    final = out.read_text().splitlines()
    assert len(final) == 11 and [int(r.split(",")[0]) for r in final[1:]] == list(range(10))
    assert set(rows[1:]) <= set(final[1:])  # the resumed rows are kept as they were
    # the numbers of a resumed sweep are those of an uninterrupted one (deterministic runs)
    rows_direct = sw.execute(sweep_rows.sweep(shipped("stroke-averaged"),
                                          grids=[sw.parse_grid("controller.wriggle_frequency=2:20:10")], stop_time=60),
                             engine="pool", workers=2, progress=False, skip=set(range(10)) - {1, 8})
    for k, r in enumerate(rows_direct):
        if r is not None:
            assert final[1 + k].split(",")[-3:-1] == ["ok", ""]  # status, error; then the experiment
            assert final[1 + k].split(",")[2:-3] == [repr(float(r[c])) for c in sweep_rows.SUMMARY]


def _ssp_bytes(name):
    with wf.temporary_folder() as tmp:
        return write_ssp(shipped(name), tmp / "s.ssp").read_bytes()


def test_resume_refuses_another_sweeps_csv(tmp_path):
    out = tmp_path / "s.csv"
    args = ["sweep", "stroke-averaged", "--stop-time", "0.05", "--quiet", "--out", str(out)]
    assert cli(*args, "--grid", "controller.wriggle_frequency=5,10").returncode == 0
    one_line_error(cli(*args, "--grid", "controller.wriggle_frequency=6,10", "--resume"), "not the same sweep")
    one_line_error(cli(*args, "--grid", "controller.wriggle_phase=1,2", "--resume"), "not the same sweep")
    p = cli(*args, "--grid", "controller.wriggle_frequency=5,10", "--resume")  # all done: nothing runs
    assert p.returncode == 0, p.stderr


def test_a_second_sweep_to_the_same_file_is_refused_while_the_first_runs(tmp_path):
    out = tmp_path / "s.csv"
    first = subprocess.Popen([sys.executable, "-m", "wriggle.cli", *SWEEP, "--out", str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline and not (tmp_path / "s.partial.csv").exists():
        time.sleep(0.05)
    second = cli(*SWEEP, "--out", str(out))
    first.send_signal(signal.SIGINT)
    first.communicate(timeout=120)
    one_line_error(second, "another sweep is writing", str(out))


def test_sweep_arguments_that_cannot_be_meant_are_refused(tmp_path):
    base = ["sweep", "stroke-averaged", "--stop-time", "0.05", "--quiet", "--out", str(tmp_path / "s.csv")]
    one_line_error(cli(*base, "--seeds", "0"), "--seeds 0")
    one_line_error(cli(*base, "--seeds", "-3"), "--seeds -3")
    one_line_error(cli(*base, "--grid", "controller.wriggle_frequency=5", "--grid", "controller.wriggle_frequency=6"),
                   "given twice")
    one_line_error(cli(*base, "--grid", "controller.wriggle_frequency=1:2:1000", "--grid",
                       "controller.wriggle_phase=0:1:1000"), "1000000 runs", "--max-runs")
    assert not list(tmp_path.iterdir())


def test_a_sweep_whose_every_run_failed_exits_non_zero(tmp_path):
    """Every point's body (inertia 1e-15 kg m^2) spins out of range mid-run."""
    p = cli("sweep", "kinematics", "--set", "controller.wriggle_start_time=0.01", "--grid", "rigid_body.J1=1e-15",
            "--stop-time", "0.05", "--quiet", "--out", str(tmp_path / "s.csv"))
    assert p.returncode == 1
    assert p.stderr.strip().splitlines()[-1].startswith("wriggle: error: every run of the sweep failed")
    assert (tmp_path / "s.csv").is_file()  # the failures are recorded


def test_an_unreachable_dask_scheduler_fails_within_seconds_naming_it(tmp_path):
    pytest.importorskip("distributed")
    t0 = time.monotonic()
    p = cli("sweep", "stroke-averaged", "--grid", "controller.wriggle_frequency=5", "--dask", "tcp://127.0.0.1:9",
            "--quiet", "--out", str(tmp_path / "s.csv"))
    one_line_error(p, "--dask tcp://127.0.0.1:9", "no Dask scheduler answered")
    assert time.monotonic() - t0 < 60  # 5 s connect timeout, plus start-up on a loaded machine

