"""Reliability: nothing lost on SIGINT/SIGTERM, determinism (twice, and in parallel processes),
and FMU states serialized in one process and continued in another, bit for bit."""
import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path
import time

import numpy as np
import pytest


from conftest import EXERCISE_INPUTS, EXERCISE_PARAMETERS, shipped_fmus


def wriggle_cli(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "wriggle.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupted_run_keeps_every_row_and_says_where(tmp_path, sig, code):
    """The rows stream into a file of the run's own beside --out; an interrupted run leaves
    them in r.partial.csv (never in r.csv, which only a complete run writes), every row whole,
    and removes its temporary folders."""
    out = tmp_path / "r.csv"
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    p = wriggle_cli("run", "flight", "--stop-time", "60", "--out", str(out), "--quiet",
                    env={**os.environ, "TMPDIR": str(tmp)})
    deadline = time.time() + 60
    while time.time() < deadline and sum(f.stat().st_size for f in tmp_path.glob(".r.csv.*.tmp")) < 200_000:
        time.sleep(0.05)
    assert any(tmp.iterdir()), "the run extracts its FMUs into a temporary folder"
    p.send_signal(sig)
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == code, stderr
    err = stderr.strip().splitlines()
    assert len(err) == 1 and f"interrupted by {sig.name} at t = " in err[0] and "Traceback" not in stderr
    partial = tmp_path / "r.partial.csv"
    assert not out.exists() and str(partial) in err[0]
    assert sorted(f.name for f in tmp_path.iterdir()) == ["r.partial.csv", "tmp"]
    assert list(tmp.iterdir()) == []  # the temporary folders are gone
    lines = partial.read_text().splitlines()
    width = len(lines[0].split(","))
    assert all(len(line.split(",")) == width for line in lines[1:])  # no row cut in half
    t = np.array([float(line.split(",", 1)[0]) for line in lines[1:]])
    assert len(t) > 1000 and np.all(np.diff(t) > 0)
    stopped = float(err[0].split("at t = ")[1].split(" s")[0])
    assert t[-1] == pytest.approx(stopped - 1e-4, abs=2e-4)  # every step up to the stop is there
    assert f"{len(t)} rows" in err[0]


@pytest.mark.slow
def test_same_run_twice_and_in_parallel_processes_is_byte_identical(tmp_path):
    runs = [tmp_path / f"r{k}.csv" for k in range(4)]
    args = ["run", "flight", "--stop-time", "0.3", "--quiet"]
    first = wriggle_cli(*args, "--out", str(runs[0]))
    first.communicate(timeout=120)
    second = wriggle_cli(*args, "--out", str(runs[1]))
    second.communicate(timeout=120)
    parallel = [wriggle_cli(*args, "--out", str(r)) for r in runs[2:]]
    for p in parallel:
        p.communicate(timeout=120)
    blobs = [r.read_bytes() for r in runs]
    assert len(blobs[0]) > 100_000
    assert all(b == blobs[0] for b in blobs[1:])


CHILD = textwrap.dedent("""
    import json, sys
    import numpy as np
    sys.path.insert(0, {root!r})
    import wriggle
    from wriggle.orchestrator.fmu import Fmu
    name, blob_path, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
    params, inputs = json.loads(sys.argv[4]), json.loads(sys.argv[5])
    f = Fmu(wriggle.fmu_path(name))
    f.initialize(**params)
    state = f.slave.deSerializeFMUstate(open(blob_path, "rb").read())
    f.slave.setFMUstate(state)
    f.set(**inputs)
    outs = [v.valueReference for v in f.md.modelVariables if v.causality == "output" and v.type == "Real"]
    i0 = int(sys.argv[6])
    rows = []
    for i in range(i0, i0 + n):  # the same communication points as the parent's
        f.slave.doStep(i * 1e-4, 1e-4)
        rows.append(f.slave.getReal(outs))
    np.save(sys.stdout.buffer, np.array(rows))
""")


@pytest.mark.slow
@pytest.mark.parametrize("name", shipped_fmus())
def test_state_serialized_in_one_process_continues_in_another(name, tmp_path, open_fmu):
    f = open_fmu(name)
    f.initialize(**EXERCISE_PARAMETERS.get(name, {}))
    f.set(**EXERCISE_INPUTS.get(name, {}))
    for i in range(123):
        f.slave.doStep(i * 1e-4, 1e-4)
    blob = tmp_path / "state.bin"
    blob.write_bytes(bytes(f.slave.serializeFMUstate(f.slave.getFMUstate())))
    outs = [v.valueReference for v in f.md.modelVariables if v.causality == "output" and v.type == "Real"]
    here = []
    for i in range(123, 323):
        f.slave.doStep(i * 1e-4, 1e-4)
        here.append(f.slave.getReal(outs))
    child = subprocess.run(
        [sys.executable, "-c", CHILD.format(root=os.getcwd()), name, str(blob), "200",
         json.dumps(EXERCISE_PARAMETERS.get(name, {})), json.dumps(EXERCISE_INPUTS.get(name, {})), "123"],
        capture_output=True, timeout=120)
    assert child.returncode == 0, child.stderr.decode()
    import io

    there = np.load(io.BytesIO(child.stdout))
    assert np.array_equal(np.array(here), there)


RESUME = textwrap.dedent("""
    import pickle, sys
    import numpy as np
    sys.path.insert(0, sys.argv[4])
    from oracles import master
    from wriggle.systems import shipped
    t_k, engine = float(sys.argv[1]), sys.argv[2]
    m = master(engine, shipped("flight"), start_time=t_k, stop_time=0.6)
    m.initialize()
    m.restore_state(pickle.load(open(sys.argv[3], "rb")))
    r = m.run(progress=False)
    np.save(sys.stdout.buffer, np.column_stack([r.time, r.data]))
""")


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_flight_saved_at_a_random_point_continues_in_another_process(seed, tmp_path):
    """Save the whole flight system at a random step, continue it in a new process (kernel or
    Python loop), and get the uninterrupted run's rows bit for bit."""
    import pickle
    import random

    from wriggle.orchestrator import Master
    from wriggle.systems import shipped

    rng = random.Random(seed)
    k = rng.randrange(100, 5000)
    t_k = k * 1e-4
    reference = Master(shipped("flight"), stop_time=0.6)
    reference.initialize()
    full = reference.run(progress=False)
    reference.close()
    first = Master(shipped("flight"), stop_time=t_k)
    first.initialize()
    first.run(progress=False)
    blob = tmp_path / "state.pickle"
    blob.write_bytes(pickle.dumps(first.save_state()))
    first.close()
    engine = rng.choice(["kernel", "python"])
    tests = str(Path(__file__).resolve().parents[1])  # (oracles.py)
    child = subprocess.run([sys.executable, "-c", RESUME, repr(t_k), engine, str(blob), tests], capture_output=True,
                           timeout=300)
    assert child.returncode == 0, child.stderr.decode()
    import io

    resumed = np.load(io.BytesIO(child.stdout))
    np.testing.assert_array_equal(resumed[:, 0], full.time[k:])
    assert np.array_equal(resumed[:, 1:], full.data[k:])
