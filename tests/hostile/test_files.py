"""Files decide nothing outside themselves: system names, paths in archives, extraction limits,
temporary folders, outputs that would overwrite an input or mix two runs."""
import math
import os
import re
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import pytest

import wriggle
from wriggle.orchestrator import files as wf
from wriggle.orchestrator import load, write_ssp
from wriggle.systems import shipped
from wriggle.orchestrator.system import CosimError

from helpers import cli, one_line_error, rewrite_ssp


def all_files(folder):
    return sorted(str(p.relative_to(folder)) for p in Path(folder).rglob("*") if p.is_file())


@pytest.fixture(scope="module")
def flight_ssp(tmp_path_factory):
    return write_ssp(shipped("stroke-averaged"), tmp_path_factory.mktemp("ssp") / "sys.ssp")


@pytest.mark.slow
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


@pytest.mark.slow
@pytest.mark.parametrize("ref", ["../outside.fmu", "/etc/passwd", "file:///etc/passwd", "resources/../../x.fmu"])
def test_component_sources_outside_the_archive_are_refused(tmp_path, flight_ssp, ref):
    ssp = rewrite_ssp(flight_ssp, tmp_path / "bad.ssp",
                      lambda t: t.replace('source="resources/RigidBody.fmu"', f'source="{ref}"', 1))
    with pytest.raises(CosimError, match="component rigid_body: source") as e:
        load(ssp)
    assert ref in str(e.value) and "bad.ssp" in str(e.value)
    one_line_error(cli("info", str(ssp)), "component rigid_body: source", ref)


@pytest.mark.slow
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
    with pytest.raises(CosimError, match="outside the folder of the .ssd"):
        load(bad)


@pytest.mark.slow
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


@pytest.mark.slow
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
    # (signalled once its first FMU's line is out, so that the command is running, however
    # long a loaded machine takes to start it)
    proc = subprocess.Popen([sys.executable, "-m", "wriggle.cli", "validate", str(flight_ssp)], text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env={**os.environ, **env, "PYTHONUNBUFFERED": "1"})
    first = proc.stdout.readline()
    assert first.strip(), proc.stderr.read()
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode in (0, 143), err  # 0 if it had finished
    assert "Traceback" not in err
    assert list(tmp.iterdir()) == []


@pytest.mark.slow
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


@pytest.mark.slow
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



@pytest.mark.parametrize("text, message", [
    ("time,x\n# a comment\n\n0,1\n0.5,2,3\n", "line 5: '0.5,2,3' has 3 fields, not 2"),  # line counted in the file
    ("time,x\n0,1\n0,5\n", "line 3: times must increase"),
    ("time,x\n0,1\n1,0,5\n", "has 3 fields, not 2 (time, value; the decimal separator is a point)"),
    ("time,x\n0,1\n1e308,2\n", "line 3: time 1e+308 s is beyond 1e+09 s"),
    ("time;x\n0;1\n", "expected a header 'time,<name>'"),
    ("time,x\n0\n", "line 2: '0' has 1 fields, not 2"),
])
def test_a_signal_file_is_read_as_written_or_refused_naming_its_line(tmp_path, text, message):
    from wriggle.orchestrator.files import read_signal

    path = tmp_path / "s.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)").replace("+", r"\+")):
        read_signal(path)


def test_a_signal_file_with_a_byte_order_mark_or_comments_reads_as_its_numbers(tmp_path):
    from wriggle.orchestrator.files import read_signal

    path = tmp_path / "s.csv"
    path.write_bytes(b"\xef\xbb\xbftime,heading_deg\r\n# from a spreadsheet\r\n0,0\r\n1.5,90\r\n")
    assert read_signal(path) == [(0.0, 0.0), (1.5, math.pi / 2)]
    path.write_bytes(b"time,x\n\xff\xfe\n")
    with pytest.raises(ValueError, match="not UTF-8 text"):
        read_signal(path)


def test_an_error_that_starts_with_a_line_break_still_shows_its_words(monkeypatch, capsys):
    from wriggle import cli
    from wriggle.cli import error_line

    assert error_line(CosimError("\n\n  the reason\nmore")) == "the reason"
    assert error_line(CosimError("")) == "CosimError"
    # an error none of this tool's says its kind, and that it was not foreseen
    assert error_line(KeyError("controller")).startswith("KeyError: 'controller' (an error this tool did not foresee")
    assert error_line(KeyError("no column 'x'; did you mean y?")) == "no column 'x'; did you mean y?"
    assert error_line(TypeError("")).startswith("TypeError (an error this tool did not foresee")
    assert error_line(ValueError("a stop time of 1.5 s ...")) == "a stop time of 1.5 s ..."  # (messages are raised so)
    assert error_line(RuntimeError("")) == "RuntimeError"

    def boom(args):
        raise CosimError("\nthe reason")
    monkeypatch.setattr(cli.systems, "cmd_run", boom)
    assert cli.main(["run", "flight"]) == 1
    assert capsys.readouterr().err.strip() == "wriggle: error: the reason"


def test_sigterm_inside_a_finalizer_is_sent_again_not_swallowed(monkeypatch):
    """An exception raised in a __del__ is only printed (the traceback a SIGTERM during a zip
    file's closing showed), so there the handler sends the signal again a moment later; outside
    one it raises Terminated at once."""
    import signal as sig

    from wriggle.cli import terminated
    from wriggle.cli.common import Terminated

    sent = []
    monkeypatch.setattr(os, "kill", lambda pid, signum: sent.append((pid, signum)))

    def __del__():  # a finalizer's frame, as the zip file's was
        terminated(sig.SIGTERM, sys._getframe(), resend_after=0.0)

    __del__()  # a raise here would fail the test
    deadline = time.monotonic() + 5
    while not sent and time.monotonic() < deadline:
        time.sleep(0.01)
    assert sent == [(os.getpid(), sig.SIGTERM)]
    with pytest.raises(Terminated, match="SIGTERM"):
        terminated(sig.SIGTERM, sys._getframe())
