"""Hostile files, interrupted sweeps, crafted states, concurrent runs: one test per class of
attack that once got through (docs/reliability.md, "second round").

- files decide nothing outside themselves: a system's name, a component's or parameter file's
  source, an archive's size and member count;
- temporary folders are removed on success, error and signals;
- nothing finished is lost: sweeps stream their rows, stop their workers and resume; two runs
  writing one file never mix;
- values and states: output intervals, step counts, crafted serialized states, foreign and
  freed instance handles, an unreachable Dask scheduler.
"""
import ctypes
import math
import os
import re
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

import wriggle
from wriggle.orchestrator import files as wf
from wriggle.orchestrator import load, shipped, write_ssp
from wriggle.orchestrator import sweep as sw
from wriggle.orchestrator.system import WriggleError

from conftest import exercised


def cli(*args, cwd=None, env=None, timeout=600):
    return subprocess.run([sys.executable, "-m", "wriggle.cli", *args], capture_output=True, text=True, cwd=cwd,
                          env={**os.environ, **(env or {})}, timeout=timeout)


def one_line_error(p, *fragments):
    assert p.returncode != 0, p.stdout
    err = p.stderr.strip().splitlines()
    assert len(err) == 1 and "error:" in err[0] and "Traceback" not in p.stderr, p.stderr
    for f in fragments:
        assert f in err[0], err[0]
    return err[0]


def all_files(folder):
    return sorted(str(p.relative_to(folder)) for p in Path(folder).rglob("*") if p.is_file())


def rewrite_ssp(src, dst, edit=None, extra=()):
    """A copy of an .ssp with its SystemStructure.ssd passed through edit(text) and extra
    members (name, bytes) added."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item)
            if item.filename == "SystemStructure.ssd" and edit:
                data = edit(data.decode()).encode()
            zout.writestr(item, data)
        for name, data in extra:
            zout.writestr(name, data)
    return dst


@pytest.fixture(scope="module")
def flight_ssp(tmp_path_factory):
    return write_ssp(shipped("stroke-averaged"), tmp_path_factory.mktemp("ssp") / "sys.ssp")


# ---------------------------------------------------------------- files decide nothing outside themselves

@pytest.mark.parametrize("name", ["../../escaped", "/tmp/wriggle-absolute-name", "..", "a/b\\c:d", ""])
def test_a_systems_name_does_not_decide_where_results_go(tmp_path, flight_ssp, name):
    """The default output path comes from the system's name, which a crafted .ssp sets: it is
    sanitized to one file name inside results/, whatever the name says."""
    work = tmp_path / "work"
    work.mkdir()
    ssp = rewrite_ssp(flight_ssp, tmp_path / "crafted.ssp",
                      lambda t: t.replace('name="stroke-averaged"', f'name="{name}"'))
    p = cli("run", str(ssp), "--stop-time", "0.01", "--quiet", cwd=work)
    assert p.returncode == 0, p.stderr
    written = all_files(work)
    assert len(written) == 1 and re.fullmatch(r"results/[A-Za-z0-9._+-]+\.csv", written[0]), written
    assert not Path("/tmp/wriggle-absolute-name.csv").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["crafted.ssp", "work"]
    if name:
        assert wf.default_name(name) == written[0][len("results/"):-len(".csv")]


@pytest.mark.parametrize("ref", ["../outside.fmu", "/etc/passwd", "file:///etc/passwd", "resources/../../x.fmu"])
def test_component_sources_outside_the_archive_are_refused(tmp_path, flight_ssp, ref):
    ssp = rewrite_ssp(flight_ssp, tmp_path / "bad.ssp",
                      lambda t: t.replace('source="resources/RigidBody.fmu"', f'source="{ref}"', 1))
    with pytest.raises(WriggleError, match="component rigid_body: source") as e:
        load(ssp)
    assert ref in str(e.value) and "bad.ssp" in str(e.value)
    one_line_error(cli("info", str(ssp)), "component rigid_body: source", ref)


@pytest.mark.parametrize("ref", ["../params.ssv", "/tmp/params.ssv"])
def test_parameter_files_outside_the_archive_are_refused(tmp_path, flight_ssp, ref):
    (tmp_path / "params.ssv").write_text("<x/>")

    def edit(t):  # the controller's inline parameter set replaced by a reference
        return re.sub(r"<ssd:ParameterValues>.*?</ssd:ParameterValues>", "", t, count=1, flags=re.S) \
            .replace("<ssd:ParameterBinding>", f'<ssd:ParameterBinding source="{ref}">', 1)

    ssp = rewrite_ssp(flight_ssp, tmp_path / "bad.ssp", edit)
    one_line_error(cli("info", str(ssp)), "parameter file", ref, "outside")


def test_an_unpacked_ssd_may_only_refer_inside_its_folder(tmp_path):
    from wriggle.orchestrator import write_ssd

    d = tmp_path / "sys"
    ssd = write_ssd(shipped("stroke-averaged"), d / "s.ssd")
    assert (d / "resources").is_dir()  # FMUs from elsewhere are copied in, not referred to
    assert load(ssd).components["rigid_body"].fmu.parent == (d / "resources").resolve()
    bad = d / "bad.ssd"
    bad.write_text(ssd.read_text().replace('source="resources/RigidBody.fmu"',
                                           f'source="{wriggle.fmu_path("RigidBody")}"'))
    with pytest.raises(WriggleError, match="outside the folder of the .ssd"):
        load(bad)


def test_extraction_is_bounded_in_size_and_members(tmp_path, flight_ssp, monkeypatch):
    """A 300 MB member of zeros deflates to 0.3 MB: with a 100 MB limit the archive is refused
    before anything is inflated (the declared sizes), and --max-extract-size raises the
    limit. 20 000 empty members exceed the default member limit (10 000). A header that
    under-declares its size cannot inflate more than it declares (zipfile stops there), so the
    declared total bounds the bytes written."""
    bomb = tmp_path / "bomb.ssp"
    with zipfile.ZipFile(flight_ssp) as zin, zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as z:
        for item in zin.infolist():
            z.writestr(item, zin.read(item))
        with z.open("resources/zeros.bin", "w", force_zip64=True) as f:
            block = bytes(1 << 20)
            for _ in range(300):
                f.write(block)
    assert bomb.stat().st_size < flight_ssp.stat().st_size + 1_000_000  # the 300 MB deflate to 0.3 MB
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = {"TMPDIR": str(tmp)}
    # refused on the declared sizes, before a byte is inflated (the message names the total)
    one_line_error(cli("info", str(bomb), "--max-extract-size", "100MB", env=env), "bomb.ssp", "would inflate to 3",
                   "MiB", "limit", "--max-extract-size")
    assert list(tmp.iterdir()) == []
    p = cli("info", str(bomb), "--max-extract-size", "1GiB", env=env)
    assert p.returncode == 0, p.stderr
    assert list(tmp.iterdir()) == []
    one_line_error(cli("info", str(bomb), "--max-extract-size", "lots"), "--max-extract-size")

    many = rewrite_ssp(flight_ssp, tmp_path / "many.ssp", extra=[(f"resources/e{i}", b"") for i in range(20000)])
    one_line_error(cli("info", str(many), env=env), "20", "members", "--max-extract-members")
    assert cli("info", str(many), "--max-extract-members", "30000", env=env).returncode == 0
    monkeypatch.setattr(wf.LIMITS, "extract_bytes", 1000)
    with pytest.raises(wf.FileLimitError, match="inflate"):
        wf.extract(flight_ssp, tmp_path / "x")
    assert not (tmp_path / "x").exists()


def test_temporary_folders_are_removed_on_success_error_and_signal(tmp_path, flight_ssp):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = {"TMPDIR": str(tmp)}
    assert cli("run", str(flight_ssp), "--stop-time", "0.01", "--out", str(tmp_path / "a.csv"), env=env).returncode == 0
    assert list(tmp.iterdir()) == []
    one_line_error(cli("run", str(flight_ssp), "--set", "controller.mode=7", "--out", str(tmp_path / "b.csv"), env=env))
    assert list(tmp.iterdir()) == []
    p = cli("sweep", str(flight_ssp), "--grid", "controller.wriggle_frequency=5,10", "--stop-time", "0.05",
            "--out", str(tmp_path / "s.csv"), "--quiet", env=env)
    assert p.returncode == 0, p.stderr
    assert list(tmp.iterdir()) == []  # the pool workers' folders too
    # SIGTERM outside a run (here while the FMUs are validated) is a normal exit that cleans up
    proc = subprocess.Popen([sys.executable, "-m", "wriggle.cli", "validate", str(flight_ssp)], text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env={**os.environ, **env})
    time.sleep(1.5)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode in (0, 143), err  # 0 if it had finished
    assert "Traceback" not in err
    assert list(tmp.iterdir()) == []


# ---------------------------------------------------------------- outputs

def test_out_equal_to_an_input_is_refused(tmp_path, flight_ssp):
    import shutil

    ssp = Path(shutil.copy(flight_ssp, tmp_path / "sys.ssp"))
    before = ssp.read_bytes()
    one_line_error(cli("run", str(ssp), "--stop-time", "0.01", "--out", str(ssp)), "--out", "input")
    one_line_error(cli("sweep", str(ssp), "--grid", "controller.wriggle_frequency=5", "--out", str(ssp)), "input")
    one_line_error(cli("export", str(ssp), str(ssp)), "input")
    fmu = tmp_path / "RigidBody.fmu"
    shutil.copy(wriggle.fmu_path("RigidBody"), fmu)
    one_line_error(cli("run", "stroke-averaged", "--swap", f"rigid_body={fmu}", "--out", str(fmu)), "input")
    assert ssp.read_bytes() == before and fmu.read_bytes() == wriggle.fmu_path("RigidBody").read_bytes()
    csv = tmp_path / "r.csv"
    assert cli("run", str(ssp), "--stop-time", "0.01", "--out", str(csv)).returncode == 0
    one_line_error(cli("plot", str(csv), "--out", str(csv)), "input")


def test_two_runs_writing_one_file_never_mix(tmp_path):
    """Two runs of different systems to the same --out at the same time: the file is one run's
    rows, whole (each writes its own file beside it and renames it when complete)."""
    out = tmp_path / "same.csv"
    args = ["--stop-time", "1", "--out", str(out), "--quiet", "--variables", "rigid_body.yaw,rigid_body.roll"]
    a = subprocess.Popen([sys.executable, "-m", "wriggle.cli", "run", "flight", *args], stderr=subprocess.PIPE)
    b = subprocess.Popen([sys.executable, "-m", "wriggle.cli", "run", "stroke-averaged", *args], stderr=subprocess.PIPE)
    assert a.wait(300) == 0 and b.wait(300) == 0
    got = out.read_text()
    alone = {}
    for name in ("flight", "stroke-averaged"):
        assert cli("run", name, *args[:2], "--out", str(tmp_path / f"{name}.csv"), *args[4:]).returncode == 0
        alone[name] = (tmp_path / f"{name}.csv").read_text()
    assert alone["flight"] != alone["stroke-averaged"]
    assert got in alone.values()
    assert not list(tmp_path.glob(".*.tmp"))


def test_output_interval_off_the_step_grid_and_runs_past_the_step_limit_are_refused():
    one_line_error(cli("run", "flight", "--output-interval", "1.5e-4"), "1.5 steps", "0.0001 s or 0.0002 s")
    one_line_error(cli("run", "flight", "--stop-time", "1e12"), "1e+16 steps", "--max-steps")
    one_line_error(cli("run", "flight", "--stop-time", "2", "--max-steps", "1000"), "limit is 1e+03")


def test_a_communication_step_of_too_many_internal_steps_is_refused(open_fmu):
    f = open_fmu("RigidBody")
    f.initialize(max_step=1e-7)
    with pytest.raises(Exception):
        f.step(1.0)  # 1e7 internal steps
    assert "1000000 per step" in f.last_error() and "smaller communication step" in f.last_error()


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


# ---------------------------------------------------------------- sweeps: nothing finished is lost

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
    rows_direct = sw.execute(sw.Sweep(_ssp_bytes("stroke-averaged"),
                                      grids=[sw.parse_grid("controller.wriggle_frequency=2:20:10")], stop_time=60),
                             engine="pool", workers=2, progress=False, skip=set(range(10)) - {1, 8})
    for k, r in enumerate(rows_direct):
        if r is not None:
            assert final[1 + k].split(",")[2:-2] == [repr(float(r[c])) for c in sw.SUMMARY]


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


# ---------------------------------------------------------------- crafted states and handles

def _fnv1a(data):
    h = 14695981039346656037
    for b in data:
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


HEADER = 32  # magic, format (4 + 4), fingerprint, size, checksum (8 each)


def _reseal(blob):
    """The blob with its checksum recomputed over the (edited) body."""
    body_end = len(blob) - 4  # the glue's mode word follows the runner's bytes
    blob[24:32] = _fnv1a(bytes(blob[HEADER:body_end])).to_bytes(8, "little")
    return bytes(blob)


def test_a_damaged_state_is_refused_by_its_checksum(fmu_name, open_fmu):
    f = exercised(open_fmu, fmu_name, steps=20)
    state = f.slave.getFMUstate()
    blob = bytearray(f.slave.serializeFMUstate(state))
    assert int.from_bytes(blob[24:32], "little") == _fnv1a(bytes(blob[HEADER:-4]))  # the test knows the format
    blob[HEADER + 40] ^= 0x10
    with pytest.raises(Exception):
        f.slave.deSerializeFMUstate(bytes(blob))
    assert "checksum" in f.last_error()
    f.slave.setFMUstate(state)
    f.slave.freeFMUstate(state)


def test_crafted_states_with_a_valid_checksum_never_yield_non_finite_outputs(fmu_name, open_fmu):
    """Every 8-byte slot of the body overwritten with NaN, one at a time, the checksum
    recomputed: each blob is either refused with a message, or accepted and then every Real
    output is finite and the next step either succeeds with finite outputs or is refused.
    A body entirely of NaN, a bad phase word and a two-bit mode word are refused."""
    f = exercised(open_fmu, fmu_name, steps=20)
    state = f.slave.getFMUstate()
    good = bytearray(f.slave.serializeFMUstate(state))
    outs = [v.valueReference for v in f.md.modelVariables if v.causality == "output" and v.type == "Real"]
    nan = np.float64("nan").tobytes()
    refused = accepted = 0
    for off in range(HEADER, len(good) - 4 - 7, 8):
        blob = bytearray(good)
        blob[off:off + 8] = nan
        try:
            s = f.slave.deSerializeFMUstate(_reseal(blob))
        except Exception:
            assert "serialized state refused" in f.last_error(), f.last_error()
            refused += 1
            f.slave.setFMUstate(state)
            continue
        accepted += 1
        f.slave.setFMUstate(s)
        f.slave.freeFMUstate(s)
        assert all(math.isfinite(x) for x in f.slave.getReal(outs)), off
        try:
            f.slave.doStep(20e-4, 1e-4)
            assert all(math.isfinite(x) for x in f.slave.getReal(outs)), off
        except Exception:
            assert f.last_error(), off
        f.slave.setFMUstate(state)
    assert refused > 0  # every model has checked slots
    if fmu_name == "WingAeroQuasiSteady":  # its geometry is derived again on restore, NaN or not
        assert accepted >= 2 * 400
    for blob in (bytearray(good[:HEADER]) + bytearray(nan * ((len(good) - HEADER - 4) // 8)) + good[-4:],):
        with pytest.raises(Exception):
            f.slave.deSerializeFMUstate(_reseal(blob))
        assert "refused" in f.last_error()
        f.slave.setFMUstate(state)
    blob = bytearray(good)
    blob[-4:] = (0b0110).to_bytes(4, "little")  # two modes at once
    with pytest.raises(Exception):
        f.slave.deSerializeFMUstate(bytes(blob))
    assert "invalid mode word" in f.last_error()
    f.slave.setFMUstate(state)
    f.slave.freeFMUstate(state)


def _raw_do_step(fmu, handle):
    fn = fmu.slave.dll.fmi2DoStep
    fn.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    fn.restype = ctypes.c_int
    return fn(handle, 0.0, 1e-4, 1)


def test_handles_of_another_fmu_type_or_freed_ones_are_refused_with_a_message(open_fmu):
    body = open_fmu("RigidBody", instance_name="body")
    wings = open_fmu("WingAeroStrokeAveraged", instance_name="wings")
    body.initialize()
    wings.initialize()
    handle = lambda f: f.slave.component if isinstance(f.slave.component, int) else f.slave.component.value  # noqa
    assert _raw_do_step(body, handle(wings)) == 3  # fmi2Error: the wings' handle given to RigidBody
    assert "is not a live RigidBody instance" in body.last_error()
    assert math.isfinite(wings.get("force_z"))  # the wings were not touched
    # a freed handle: refused, reported through the live instance
    other = open_fmu("RigidBody", instance_name="other")
    freed = handle(other)
    other.close()
    body.log.clear()
    assert _raw_do_step(body, freed) == 3
    assert "is not a live RigidBody instance" in body.last_error()
    free = body.slave.dll.fmi2FreeInstance
    free.argtypes = [ctypes.c_void_p]
    free(freed)  # freeing it again is refused, not a double free
    assert _raw_do_step(body, handle(body)) == 0  # the live instance still works
