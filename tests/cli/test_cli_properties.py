"""The command line as a property: generated argument vectors for every subcommand (hypothesis,
derandomized so CI sees the same cases) end in success, or in one line on stderr naming the
error, never a traceback; and nothing is written anywhere but the output paths given (or the
default results/ folder) and nothing is left in the temporary folder.

The commands that run for minutes (flight, kinematic, wingbeat, reproduce, calibrate, study,
crosscheck) get vectors with at least one bad element, so they fail in parsing or checking;
the others (run, info, validate, plot, export, sweep, fmus) get any mix, with short stop times.
"""
import contextlib
import io
import os
import tempfile
from pathlib import Path

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from wriggle import cli  # noqa: E402
from wriggle.orchestrator import files as wf  # noqa: E402

CHEAP = ["run", "info", "validate", "plot", "export", "sweep", "fmus"]
SLOW = ["flight", "kinematic", "wingbeat", "reproduce", "calibrate", "study", "crosscheck"]

SYSTEMS = ["stroke-averaged", "kinematics", "flight", "evil.ssp", "nope", "missing.ssp", "garbage.ssp", "folder", "data.csv",
           "../../escape.ssd", "/etc/passwd", ""]
VALUES = ["0.01", "-1", "0", "nan", "inf", "1e400", "abc", "", "1,2", "10deg", "=", "4294967298", "2.5"]
SETS = ["controller.mode=2", "controller.mode=9", "controller.mode=1e20", "rigid_body.m=-1", "rigid_body.m=nan",
        "nosuch.x=1", "controller.nosuch=1", "rigid_body.roll=0.1", "controller.wriggle_frequency=abc", "x", "=",
        "rigid_body.J1=1e-15"]
GRIDS = ["controller.wriggle_frequency=5,10", "controller.wriggle_frequency=1:2:0", "controller.x=1",
         "rigid_body.m=1e9", "bad", "controller.wriggle_phase=0:3.14:2"]
OUTS = ["out/r.csv", "out/r.ssp", "out/r.ssd", "out/r.png", "out/sub/dir/x.csv", "out", "out/r.txt"]


OPTIONS = {
    "--set": SETS, "--stop-time": VALUES, "--start-time": VALUES, "--step": VALUES, "--output-interval": VALUES,
    "--variables": ["rigid_body.yaw", "nosuch.x", "rigid_body.nosuch", "controller.mode", "", "time"],
    "--out": OUTS, "--grid": GRIDS, "--seeds": ["0", "1", "-2", "x"],
    "--swap": ["rigid_body=missing.fmu", "rigid_body=data.csv", "nosuch=x.fmu", "x", "wing_aero=folder"],
    "--max-extract-size": ["1", "10MB", "huge"], "--max-extract-members": ["0", "1", "x"],
    "--max-steps": ["10", "-1", "x"], "--max-runs": ["1", "0"], "--algorithm": ["jacobi", "nope"],
    "--engine": ["python", "kernel", "nope"], "--quiet": None, "--resume": None, "--bogus": None,
}
# the options each command has (the others are drawn too, but rarely)
OWN = {
    "run": ["--set", "--swap", "--stop-time", "--start-time", "--step", "--output-interval", "--variables",
            "--algorithm", "--engine", "--out", "--max-steps", "--max-extract-size", "--max-extract-members"],
    "info": ["--set", "--swap", "--max-extract-size", "--max-extract-members"],
    "validate": ["--max-extract-size", "--max-extract-members"],
    "plot": ["--variables", "--out"],
    "export": ["--set", "--swap", "--max-extract-size"],
    "sweep": ["--set", "--swap", "--grid", "--seeds", "--step", "--out", "--resume", "--max-runs",
              "--max-extract-size"],
    "fmus": [],
}


def option(name):
    values = OPTIONS[name]
    return st.just([name]) if values is None else st.sampled_from(values).map(lambda v: [name, v])


@st.composite
def argv(draw):
    cmd = draw(st.sampled_from(CHEAP * 3 + SLOW))  # the cheap ones run: they are where bugs hide
    args = [cmd]
    if cmd in ("run", "info", "export", "sweep", "crosscheck", "plot", "validate"):
        args.append(draw(st.sampled_from(SYSTEMS + ["evil.ssp", "stroke-averaged"] * 2)))
    if cmd == "export":
        args.append(draw(st.sampled_from(OUTS)))
    own = OWN.get(cmd) or list(OPTIONS)
    names = draw(st.lists(st.one_of(st.sampled_from(own), st.sampled_from(list(OPTIONS))).filter(bool), max_size=4)
                 if own else st.lists(st.sampled_from(list(OPTIONS)), max_size=2))
    for name in names:
        args += draw(option(name))
    if cmd in ("run", "sweep"):
        args += ["--stop-time", "0.01", "--quiet"]  # last wins: short, whatever was drawn
        if cmd == "sweep":
            args += ["--workers", "1"]
    if cmd in SLOW:
        args += draw(st.sampled_from([["--bogus"], ["--out"], ["--frequency", "x"], ["--stop-time", "x"]]))
    return args


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    # the workspace sits three folders deep, so that a write that escapes it is seen
    root = tmp_path_factory.mktemp("cli") / "a" / "b" / "ws"
    root.mkdir(parents=True)
    (root / "garbage.ssp").write_bytes(b"PK\x03\x04 not really a zip")
    (root / "folder").mkdir()
    (root / "data.csv").write_text("time,rigid_body.yaw\n0,0\n0.1,0.01\n")
    # a system whose name would write two folders up if it decided the default output path
    import zipfile

    from wriggle.orchestrator import write_ssp
    from wriggle.systems import shipped

    plain = write_ssp(shipped("stroke-averaged"), root / "folder" / "plain.ssp")
    with zipfile.ZipFile(plain) as zin, zipfile.ZipFile(root / "evil.ssp", "w") as zout:
        for item in zin.infolist():
            data = zin.read(item)
            if item.filename == "SystemStructure.ssd":
                data = data.replace(b'name="stroke-averaged"', b'name="../../evil"')
            zout.writestr(item, data)
    plain.unlink()
    return root


def snapshot(folder):
    return {str(p.relative_to(folder)): p.stat().st_mtime_ns for p in Path(folder).rglob("*") if p.is_file()}


@pytest.mark.slow
@settings(max_examples=120, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(args=argv())
def test_every_command_line_ends_in_success_or_one_line(workspace, args):
    tmp = workspace / "tmp"
    tmp.mkdir(exist_ok=True)
    top = workspace.parents[2]
    before = snapshot(top)
    err, out = io.StringIO(), io.StringIO()
    cwd = os.getcwd()
    old_tmp = tempfile.tempdir
    tempfile.tempdir = str(tmp)
    os.chdir(workspace)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            try:
                code = cli.main(args)
            except SystemExit as exc:  # argparse: --help or a usage error
                code = exc.code
    finally:
        os.chdir(cwd)
        tempfile.tempdir = old_tmp
        wf.LIMITS.extract_bytes, wf.LIMITS.members = wf.Limits().extract_bytes, wf.Limits().members
    text = err.getvalue()
    assert "Traceback" not in text, (args, text)
    lines = [line for line in text.splitlines()
             if line.strip() and not line.lstrip("\r").startswith(("  [", "note:")) and "\r" not in line]
    if code not in (0, None):
        assert len(lines) == 1 and "error" in lines[0], (args, text)
    # nothing written but under out/ and results/, nothing changed among the inputs
    after = snapshot(top)
    new = [p for p in after if p not in before or after[p] != before[p]]
    assert all(p.startswith(("a/b/ws/out/", "a/b/ws/results/")) for p in new), (args, new)
    assert list(tmp.iterdir()) == [], (args, list(tmp.iterdir()))
