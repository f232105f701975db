"""The trust boundaries (docs/reliability.md, "The trust model"): a system file never runs code,
nothing is written outside its place or in place of what is not a regular file, and no result
is silently wrong; each class through more than one door."""
import os
import shutil
import signal
import stat
import subprocess
import sys
import textwrap
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

from wriggle.orchestrator import files as wf
from wriggle.orchestrator import load, write_ssp
from wriggle.orchestrator.errors import CosimError
from wriggle.orchestrator.master import Master, run
from wriggle.orchestrator.system import System
from wriggle.systems import shipped

from helpers import cli, one_line_error, rewrite_ssp

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = Path(os.environ.get("WRIGGLE_REFERENCE_FMUS", ROOT / "build" / "reference-fmus"))
SCRIPT = ROOT.parent / "shared" / "tools" / "reference-fmus" / "build.sh"

# a controller of the kinematics system's ports, in Python: outputs as the class's step leaves them
PORTS = "roll pitch yaw omega_x omega_y omega_z pos_x pos_y pos_z vel_x vel_y vel_z".split()
CONTROLLERS = textwrap.dedent(f"""
    import os

    class K:
        inputs = {{n: 0.0 for n in {PORTS!r}}}
        outputs = {{"torque_cmd_x": 0.0, "torque_cmd_y": 0.0}}
        def step(self, t, h):
            self.torque_cmd_x = 0.0

    class TrueOut(K):
        def step(self, t, h):
            self.torque_cmd_x = True

    class TextOut(K):
        def step(self, t, h):
            self.torque_cmd_x = "1e-7"

    class ArrayOut(K):
        def step(self, t, h):
            self.torque_cmd_x = [1e-7]

    class Yields(K):
        def step(self, t, h):
            self.torque_cmd_x = 1e-7
            yield

    class Async(K):
        async def step(self, t, h):
            self.torque_cmd_x = 1e-7

    class ReturnsGenerator(K):
        def step(self, t, h):
            return (None for _ in range(1))

    class Interrupts(K):
        def step(self, t, h):
            if t > 5e-4:
                raise KeyboardInterrupt

    class Wanders(K):
        def initialize(self, t):
            os.chdir(os.environ["WRIGGLE_TEST_ELSEWHERE"])
""")


@pytest.fixture
def controllers(tmp_path):
    path = tmp_path / "kc.py"
    path.write_text(CONTROLLERS)
    return path


@pytest.fixture(scope="module")
def reference():
    """The Reference FMUs (make test builds them)."""
    if not (REFERENCE / "results").is_dir():
        if not SCRIPT.is_file():
            if os.environ.get("WRIGGLE_ALLOW_NO_FMUSIM") == "1":  # (make test's word for a tree without ../shared)
                pytest.skip(f"the Reference FMUs are not built and {SCRIPT} is not there")
            pytest.fail(f"the Reference FMUs are not built: run {SCRIPT} (make test does)")
        subprocess.run(["bash", str(SCRIPT), str(REFERENCE)], check=True, capture_output=True, cwd=ROOT)
    return REFERENCE


def edited_ssp(tmp_path, edit=None, extra=(), name="edited.ssp", system="kinematics"):
    """A shipped system as an .ssp whose SystemStructure.ssd went through edit(text), with
    extra members (name, bytes)."""
    return rewrite_ssp(write_ssp(shipped(system), tmp_path / "src.ssp"), tmp_path / name, edit, extra)


def refused(path, *fragments):
    with pytest.raises(CosimError) as e:
        load(path)
    text = str(e.value)
    assert "\n" not in text
    for f in fragments:
        assert f in text, text
    return text


# ---------------------------------------------------------------- a system file runs no code

@pytest.mark.slow
def test_a_system_file_naming_python_code_is_refused_and_the_code_never_runs(tmp_path):
    marker = tmp_path / "ran"
    evil = f"open({str(marker)!r}, 'w').write('x')\nclass Evil:\n    outputs = {{}}\n    def step(self, t, h): pass\n"
    for source in ("evil.py:Evil", "evil:Evil"):  # a file in the archive, and a module on the path
        sys.path.insert(0, str(tmp_path))
        (tmp_path / "evil.py").write_text(evil)
        try:
            ssp = edited_ssp(tmp_path, lambda t: t.replace('source="resources/FlightController.fmu"',
                                                          f'source="{source}"'),
                             extra=[("evil.py", evil)], name=f"evil-{source[:4]}.ssp")
            refused(ssp, "is not an FMU", "--swap")
            p = cli("info", str(ssp))
            one_line_error(p, "is not an FMU")
        finally:
            sys.path.remove(str(tmp_path))
    assert not marker.exists()


def test_a_component_named_in_code_is_still_a_python_component(controllers):
    s = shipped("kinematics")
    s.swap("controller", f"{controllers}:K")
    assert s.components["controller"].python


# ---------------------------------------------------------------- only regular files are replaced

def test_out_refuses_a_fifo_a_device_a_folder_link_and_a_symlink(tmp_path):
    fifo = tmp_path / "f"
    os.mkfifo(fifo)
    target = tmp_path / "outside.csv"
    target.write_text("precious\n")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    for out, kind in ((fifo, "FIFO"), (Path("/dev/null"), "character device"), (link, "symbolic link")):
        p = cli("run", "kinematics", "--stop-time", "0.001", "--out", str(out), "--quiet")
        one_line_error(p, str(out), kind, "only regular files are replaced")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and stat.S_ISCHR(os.lstat("/dev/null").st_mode)
    assert target.read_text() == "precious\n" and link.is_symlink()
    # the same through the engine's writers (a folder behind a link, a figure)
    (tmp_path / "d").mkdir()
    (tmp_path / "dlink").symlink_to(tmp_path / "d")
    for path in (tmp_path / "dlink", fifo, link):
        with pytest.raises(wf.FileLimitError, match="only regular files are replaced"):
            wf.ResultFile(path)
        with pytest.raises(wf.FileLimitError, match="only regular files are replaced"):
            with wf.written_beside(path):
                pass


def test_system_files_and_linear_models_are_written_in_place_of_regular_files_only(tmp_path):
    from wriggle.orchestrator import write_ssd
    from wriggle.orchestrator.linear import linearize

    target = tmp_path / "elsewhere"
    target.write_text("precious\n")
    s = shipped("kinematics")
    model = linearize(s, {"rigid_body.yaw": "rigid_body.yaw0"}, {}, interval=1e-3)
    writers = {"s.ssp": lambda p: write_ssp(s, p), "s.ssd": lambda p: write_ssd(s, p), "m.npz": model.save}
    for name, write in writers.items():
        (tmp_path / name).symlink_to(target)
        with pytest.raises(wf.FileLimitError, match="symbolic link"):
            write(tmp_path / name)
        assert target.read_text() == "precious\n"
        (tmp_path / name).unlink()
        write(tmp_path / name)
        assert (tmp_path / name).is_file() and not (tmp_path / name).is_symlink()
    assert np.load(tmp_path / "m.npz")["A"].shape == (1, 1)
    # an .ssd's FMU folder planted as a link elsewhere is refused
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "resources").symlink_to(tmp_path)
    with pytest.raises(wf.FileLimitError, match="symbolic link"):
        write_ssd(s, tmp_path / "d" / "s.ssd")


def test_a_sweep_refuses_a_partial_file_that_is_a_link(tmp_path):
    from wriggle.orchestrator.sweep_csv import SweepCsv

    target = tmp_path / "elsewhere.csv"
    target.write_text("precious\n")
    (tmp_path / "s.partial.csv").symlink_to(target)
    with pytest.raises(wf.FileLimitError, match="symbolic link"):
        SweepCsv(tmp_path / "s.csv", ["a"], ["y"], [{"a": 1.0}])
    assert target.read_text() == "precious\n"


def test_the_fmi_cross_check_layout_writes_inside_its_folder_only(tmp_path):
    from wriggle.orchestrator import fmi_cross_check as form

    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "ReadMe.txt").write_text("precious\n")
    root = tmp_path / "layout"
    model = root / "fmus" / "2.0" / "cs" / form.PLATFORM / "wriggle" / "1" / "RigidBody"
    model.mkdir(parents=True)
    (model / "ReadMe.txt").symlink_to(outside / "ReadMe.txt")  # a link planted at a file
    s = shipped("kinematics")
    with pytest.raises(wf.FileLimitError, match="symbolic link"):
        form.write_model(root, s, "rigid_body", "wriggle", "1", 0.002)
    assert (outside / "ReadMe.txt").read_text() == "precious\n"
    (model / "ReadMe.txt").unlink()
    shutil.rmtree(model)
    model.symlink_to(outside)  # a link planted at a folder
    with pytest.raises(wf.FileLimitError, match="symbolic link"):
        form.write_model(root, s, "rigid_body", "wriggle", "1", 0.002)
    assert sorted(os.listdir(outside)) == ["ReadMe.txt"]
    model.unlink()
    # written where nothing is in the way, and a second write replaces, and says so
    wf.replaced_note()
    m = form.write_model(root, s, "rigid_body", "wriggle", "1", 0.002)
    assert (m.folder / "ReadMe.txt").is_file() and wf.replaced_note() == ""
    form.write_model(root, s, "rigid_body", "wriggle", "1", 0.002)
    assert "replaced" in wf.replaced_note()


# ---------------------------------------------------------------- what a system file says is applied or refused

SSP2_SET = ('<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>'
            '<ssv2:ParameterSet xmlns:ssv2="http://ssp-standard.org/SSP2/SystemStructure/ParameterValues" '
            'version="2.0" name="p"><ssv2:Parameters><ssv2:Parameter name="wriggle_frequency">'
            '<ssv2:Real value="10"/></ssv2:Parameter></ssv2:Parameters></ssv2:ParameterSet>'
            '</ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>')


def _into_controller(text, xml):
    """The ssd with ``xml`` as the controller component's last child."""
    head, sep, tail = text.partition('name="controller"')
    close = tail.index("</ssd:Component>")
    return head + sep + tail[:close] + xml + tail[close:]


@pytest.mark.parametrize("xml,fragment", [
    (SSP2_SET, "namespace"),                                             # values of another SSP version
    ("<ssd:Foo/>", "'Foo'"),                                             # an unknown element
    ('<ssd:ParameterBindings><ssd:ParameterBinding prefix="controller."><ssd:ParameterValues>'
     '<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" '
     'name="p"><ssv:Parameters/></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding>'
     '</ssd:ParameterBindings>', "prefix"),
])
def test_an_ssd_element_that_would_be_skipped_is_refused(tmp_path, xml, fragment):
    refused(edited_ssp(tmp_path, lambda t: _into_controller(t, xml)), fragment)


@pytest.mark.slow
@pytest.mark.parametrize("edit,fragment", [
    (lambda t: t.replace('name="controller"', 'name="controller" implementation="ModelExchange"', 1),
     "FlightController.fmu is not a Model Exchange FMU (co-simulation only)"),
    (lambda t: t.replace('name="controller"', 'name="controller" implementation="ScheduledExecution"', 1),
     "implementation='ScheduledExecution'"),
    (lambda t: t.replace('<ssd:Connector name="torque_cmd_x"', '<ssd:Connector name="no_such_port"', 1),
     "no_such_port"),
    (lambda t: t.replace('<ssd:Connector name="torque_cmd_x" kind="output"',
                         '<ssd:Connector name="torque_cmd_x" kind="input"', 1), "kind='input'"),
    (lambda t: t.replace('<ssd:Connector name="roll" kind="input">\n            <ssc:Real />',
                         '<ssd:Connector name="roll" kind="input">\n            <ssc:Boolean />', 1),
     "declared Boolean"),
    (lambda t: t.replace('<ssd:DefaultExperiment startTime="0.0"', '<ssd:DefaultExperiment startTime="soon"', 1),
     "startTime='soon'"),
])
def test_loosely_written_ssds_are_refused_in_one_line(tmp_path, edit, fragment):
    text = zipfile.ZipFile(write_ssp(shipped("kinematics"), tmp_path / "probe.ssp")).read("SystemStructure.ssd")
    assert edit(text.decode()) != text.decode(), "the edit must change the file"
    refused(edited_ssp(tmp_path, edit), fragment)


def test_two_system_structures_in_one_archive_are_refused(tmp_path):
    other = zipfile.ZipFile(write_ssp(shipped("flight"), tmp_path / "other.ssp")).read("SystemStructure.ssd")
    with pytest.warns(UserWarning, match="Duplicate name"):
        ssp = edited_ssp(tmp_path, extra=[("SystemStructure.ssd", other)])
    refused(ssp, "SystemStructure.ssd", "twice")


def test_a_transformation_factor_that_is_no_number_is_named(tmp_path):
    def edit(t):
        k = t.index("<ssd:Connection ")
        end = t.index("/>", k)
        return t[:end] + '><ssc:LinearTransformation factor="x"/></ssd:Connection>' + t[end + 2:]
    refused(edited_ssp(tmp_path, edit), "factor='x'", "not a finite number")


def test_a_value_for_a_connected_input_is_refused_everywhere(tmp_path):
    s = shipped("kinematics")
    with pytest.raises(CosimError, match="connected from controller.torque_cmd_x"):
        s.set("rigid_body.torque_x", 1e-6)
    free = System("free", stop_time=0.001)
    free.add("controller", s.components["controller"].fmu)
    free.add("rigid_body", s.components["rigid_body"].fmu)
    free.set("rigid_body.torque_x", 1e-6)
    with pytest.raises(CosimError, match="has a value set"):
        free.connect("controller", "torque_cmd_x", "rigid_body", "torque_x")
    free.connections.append(type(s.connections[0])("controller", "torque_cmd_x", "rigid_body", "torque_x"))
    with pytest.raises(CosimError, match="would have no effect"):
        free.check()
    p = cli("sweep", "kinematics", "--grid", "rigid_body.torque_x=0,1e-6", "--stop-time", "0.001",
            "--out", str(tmp_path / "s.csv"), "--quiet")
    one_line_error(p, "rigid_body.torque_x", "connected")


def test_a_swap_withdraws_what_the_old_model_derived(controllers):
    s = shipped("kinematics")
    assert s.parameters["rigid_body"]["omega0_x"] != 0.0
    s.swap("controller", f"{controllers}:K")
    assert "omega0_x" not in s.parameters["rigid_body"] and not s.applies(s.derived[0])
    s.set("rigid_body.J1", 2e-9)  # a source the rule still names: nothing comes back
    assert "omega0_x" not in s.parameters["rigid_body"]
    r = run(s, stop_time=0.001, progress=False, variables=["rigid_body.omega_x"])
    assert r["rigid_body.omega_x"][0] == 0.0
    # a pinned value is the user's, and stays
    s = shipped("kinematics")
    s.set("rigid_body.omega0_x", 1.0)
    s.swap("controller", f"{controllers}:K")
    assert s.parameters["rigid_body"]["omega0_x"] == 1.0
    p = cli("info", "kinematics", "--swap", f"controller={controllers}:K")
    assert p.returncode == 0 and "does not apply to these models" in p.stdout


def test_a_run_that_starts_late_counts_its_own_steps_and_summarizes_its_own_window(tmp_path):
    from wriggle.analysis import run as analysed

    r = analysed(shipped("flight-test"), start_time=2.5, stop_time=3.0, progress=False)
    assert r.completed and r.steps == 5000 and r.rows == 5001 and r.time[0] == 2.5
    assert r.summary["window"][0] >= 2.5 and r.summary["window"][1] == 3.0
    p = cli("run", "flight-test", "--start-time", "2.5", "--stop-time", "3", "--quiet", "--out",
            str(tmp_path / "r.csv"))
    assert "5000 steps" in p.stdout, p.stdout + p.stderr


def test_an_exported_system_declares_what_its_components_declare(tmp_path, reference):
    from fmpy import read_model_description, simulate_fmu

    from wriggle.orchestrator.export import export_fmu

    src = reference / "2.0" / "Feedthrough.fmu"
    s = System("ft")
    s.add("ft", src)
    assert s.value("ft.Boolean_input") is False  # (the FMU's start "false", not a true string)
    out = export_fmu(s, tmp_path / "ft.fmu")
    theirs = {v.name: v for v in read_model_description(src).modelVariables}
    ours = {v.name.partition(".")[2]: v for v in read_model_description(out).modelVariables}
    for name, v in ours.items():
        assert v.variability == theirs[name].variability, name
        if v.causality != "output" and theirs[name].start is not None:
            if v.type == "Real":
                assert float(v.start) == float(theirs[name].start), name
            else:
                assert v.start.lower() == theirs[name].start.lower(), name
    a = simulate_fmu(str(src), stop_time=1.0, output_interval=0.2)
    b = simulate_fmu(str(out), stop_time=1.0, output_interval=0.2)
    for name in a.dtype.names[1:]:
        assert np.array_equal(a[name], b[f"ft.{name}"]), name


def test_an_exported_system_ends_when_its_component_ends_the_simulation(tmp_path, reference):
    from fmpy import simulate_fmu

    from wriggle.orchestrator.export import export_fmu

    s = System("stair", step=0.2, stop_time=10.0)
    s.add("stair", reference / "2.0" / "Stair.fmu")
    out = export_fmu(s, tmp_path / "stair.fmu")
    theirs = simulate_fmu(str(reference / "2.0" / "Stair.fmu"), stop_time=10.0, output_interval=0.2)
    ours = simulate_fmu(str(out), stop_time=10.0, output_interval=0.2)  # (an fmi2Error would raise here)
    assert ours["time"][-1] == pytest.approx(theirs["time"][-1]) and ours["time"][-1] < 10.0
    assert np.array_equal(ours["stair.counter"], theirs["counter"])


def test_string_values_of_an_input_file_keep_their_spaces(tmp_path, reference):
    from wriggle.orchestrator.input_file import read_input_file

    s = System("ft")
    s.add("ft", reference / "3.0" / "Feedthrough.fmu")
    f = tmp_path / "in.csv"
    f.write_text("time,String_input,Float64_continuous_input\n0,  two  spaces ,  1.5 \n1,x,2\n")
    signals = read_input_file(f, s)
    assert signals["ft.String_input"].values == ["  two  spaces ", "x"]
    assert signals["ft.Float64_continuous_input"].values == [1.5, 2.0]


@pytest.mark.parametrize("cls,fragment", [("TrueOut", "True (bool)"), ("TextOut", "'1e-7' (str)"),
                                          ("ArrayOut", "(list)"), ("ReturnsGenerator", "returned a generator")])
def test_a_python_output_that_is_no_number_fails_the_run(controllers, cls, fragment):
    s = shipped("kinematics")
    s.swap("controller", f"{controllers}:{cls}")
    r = run(s, stop_time=0.001, progress=False)
    assert not r.completed and fragment in r.error, r.error


@pytest.mark.parametrize("cls", ["Yields", "Async"])
def test_a_generator_or_coroutine_step_is_refused_before_the_run(controllers, cls):
    s = shipped("kinematics")
    with pytest.raises(CosimError, match="generator or coroutine"):
        s.swap("controller", f"{controllers}:{cls}")


def test_a_keyboard_interrupt_in_a_python_step_is_an_interrupt(controllers, tmp_path):
    s = shipped("kinematics")
    s.swap("controller", f"{controllers}:Interrupts")
    r = run(s, stop_time=0.01, progress=False)
    assert not r.completed and r.error.startswith("interrupted at t = 0.0006")
    p = cli("run", "kinematics", "--swap", f"controller={controllers}:Interrupts", "--stop-time", "0.01",
            "--out", str(tmp_path / "i.csv"), "--quiet")
    assert p.returncode == 130, p.stderr


# ---------------------------------------------------------------- nothing finished is lost

def _failing():
    s = shipped("kinematics")
    for k in ("J1", "J2", "J3"):
        s.set(f"rigid_body.{k}", 1e-15)
    s.set("controller.wriggle_torque_amplitude", 1e-3)
    s.set("controller.wriggle_start_time", 0.002)
    return s


def test_a_failing_run_never_replaces_a_file_it_did_not_write(tmp_path):
    precious = tmp_path / "r.partial.csv"
    precious.write_text("a finished result\n")
    r = run(_failing(), stop_time=0.05, csv=tmp_path / "r.csv", progress=False)
    assert not r.completed and r.csv == tmp_path / "r.partial-2.csv" and r.csv.is_file()
    assert precious.read_text() == "a finished result\n"
    r = run(shipped("kinematics"), stop_time=0.001, csv=tmp_path / "r.csv", progress=False)
    assert r.completed and precious.read_text() == "a finished result\n"  # a completed run leaves it too


def test_a_sweep_refuses_to_replace_another_sweeps_partial_rows(tmp_path):
    from wriggle.orchestrator.sweep_csv import SweepCsv

    other = tmp_path / "a.partial.csv"
    other.write_text("run,b,y,status,error,experiment\n0,1.0,2.0,ok,,other\n")
    with pytest.raises(CosimError, match="another sweep"):
        SweepCsv(tmp_path / "a.csv", ["a"], ["y"], [{"a": 1.0}], identity="this")
    assert other.read_text().endswith("other\n")
    mine = SweepCsv(tmp_path / "b.csv", ["a"], ["y"], [{"a": 1.0}], identity="this")
    mine.write(0, {"a": 1.0, "y": 2.0, "status": "ok", "error": ""})
    mine.close()
    again = SweepCsv(tmp_path / "b.csv", ["a"], ["y"], [{"a": 1.0}], identity="this")  # a new start of the same
    again.close()


def test_the_last_point_of_a_run_is_always_a_row(tmp_path, reference):
    r = run(shipped("kinematics"), stop_time=0.0105, output_interval=1e-3, progress=False, variables=["rigid_body.yaw"])
    assert r.completed and r.time[-1] == pytest.approx(0.0105) and len(r.time) == 12
    # with an observer the loop hands every point over: the same rows
    from wriggle.analysis import run as analysed

    o = analysed(shipped("kinematics"), stop_time=0.0105, output_interval=1e-3, progress=False,
                 variables=["rigid_body.yaw"])
    assert np.array_equal(o.time, r.time) and np.array_equal(o.data, r.data)
    # a component that ends the simulation off the output grid: its last point too
    s = System("stair")
    s.add("stair", reference / "2.0" / "Stair.fmu")
    r = run(s, step=0.2, output_interval=0.4, stop_time=10.0, csv=tmp_path / "s.csv", progress=False)
    assert r.ended and r.time[-1] == pytest.approx(9.0)
    assert (tmp_path / "s.csv").read_text().splitlines()[-1].startswith("9,")


def test_a_python_component_that_changes_the_working_folder_strands_nothing(controllers, tmp_path, monkeypatch):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setenv("WRIGGLE_TEST_ELSEWHERE", str(elsewhere))
    s = shipped("kinematics")
    s.swap("controller", f"{controllers}:Wanders")
    r = run(s, stop_time=0.001, csv="r.csv", progress=False)
    assert r.completed and (work / "r.csv").is_file() and os.listdir(elsewhere) == []
    assert not [p for p in os.listdir(work) if p.startswith(".")]


def _children(pid):
    try:
        return [int(x) for x in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        return []


@pytest.mark.slow
def test_a_killed_sweeps_workers_die_with_it_and_its_file_resumes(tmp_path):
    out = tmp_path / "s.csv"
    args = [sys.executable, "-m", "wriggle.cli", "sweep", "kinematics", "--grid",
            "controller.wriggle_frequency=100:140:16", "--stop-time", "3", "--workers", "2", "--quiet",
            "--out", str(out)]
    p = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    partial = tmp_path / "s.partial.csv"
    deadline = time.time() + 300
    while time.time() < deadline and (not partial.is_file() or len(partial.read_text().splitlines()) < 2):
        assert p.poll() is None, "the sweep ended before it could be killed: give it more runs"
        time.sleep(0.02)
    workers = _children(p.pid)
    assert len(partial.read_text().splitlines()) >= 2 and workers
    p.send_signal(signal.SIGKILL)
    p.wait()
    deadline = time.time() + 10
    while time.time() < deadline and any(Path(f"/proc/{w}").exists() and
                                         "zombie" not in Path(f"/proc/{w}/status").read_text() for w in workers):
        time.sleep(0.1)
    alive = [w for w in workers if Path(f"/proc/{w}").exists() and "zombie" not in Path(f"/proc/{w}/status").read_text()]
    assert not alive
    q = subprocess.run(args + ["--resume"], capture_output=True, text=True, timeout=600)
    assert q.returncode == 0 and "another sweep is writing" not in q.stderr, q.stderr


# ---------------------------------------------------------------- messages that say what to do

@pytest.mark.slow
def test_plot_refuses_text_and_empty_columns_and_shows_titles_literally(tmp_path):
    f = tmp_path / "r.csv"
    f.write_text("time,a.s,a.y\n0,hello,1\n1,world,2\n")
    one_line_error(cli("plot", str(f), "--variables", "a.s"), "a.s", "holds text", "--variables a.y")
    g = tmp_path / "t.csv"
    g.write_text("time\n0\n1\n")
    one_line_error(cli("plot", str(g)), "no column to plot")
    p = cli("plot", str(f), "--variables", "a.y", "--title", r"$\frac$ 100$", "--out", str(tmp_path / "p.png"))
    assert p.returncode == 0 and (tmp_path / "p.png").is_file(), p.stderr


def test_omit_names_a_repeated_component(tmp_path):
    one_line_error(cli("export", "kinematics", str(tmp_path / "p.fmu"), "--omit", "controller,controller"),
                   "controller more than once")


def test_a_range_error_shows_the_value_as_written():
    s = shipped("flight")
    with pytest.raises(CosimError) as e:
        s.set("rigid_body.roll0", "200deg")
    assert "200deg" in str(e.value) and "write" not in str(e.value)
    with pytest.raises(CosimError, match="looks like degrees: write 100deg"):
        s.set("rigid_body.roll0", "100")


def test_a_linearization_perturbation_outside_a_range_is_named():
    from wriggle.orchestrator.linear import linearize

    s = shipped("flight")
    s.set("rigid_body.roll0", "180deg")
    with pytest.raises(CosimError, match=r"rigid_body.roll0 = 3.14159 rad is perturbed by"):
        linearize(s, {"rigid_body.roll": "rigid_body.roll0"}, {}, outputs=["rigid_body.roll"])


def test_an_input_file_costs_its_rows_not_the_runs_length(tmp_path):
    """A ramp over a long run is one record per stretch between rows (the loop interpolates),
    and the values played are the file's interpolation, bit for bit, at every point."""
    from wriggle.orchestrator.input_file import interpolate, read_input_file
    from wriggle.orchestrator.plan import plan

    body = System("body", stop_time=300.0, step=1e-4)
    body.add("rigid_body", shipped("kinematics").components["rigid_body"].fmu)
    f = tmp_path / "ramp.csv"
    f.write_text("time,force_x,torque_z\n0,0,0\n0.0123,1e-6,0\n0.0123,2e-6,1e-9\n300,3e-6,-1e-9\n")
    signals = read_input_file(f, body)
    p = plan(body, inputs=signals, origin=0.0, step=1e-4, i0=0, i_end=3_000_000)
    assert len(p.inputs) <= 2 * 5 and any(u.ramp for u in p.inputs)
    ramps = [u for u in p.inputs if u.ramp and u.key == "rigid_body.force_x"]
    assert ramps[-1].ramp[4] == 3_000_000 - 1  # the last stretch reaches the point before 300 s, across chunks
    # held before the first row, a ramp, a jump, a ramp, held after the last row: all within the run
    g = tmp_path / "short.csv"
    g.write_text("time,force_x,torque_z\n0.00405,1e-7,0\n0.0123,1e-6,0\n0.0123,2e-6,1e-9\n0.03,3e-6,-1e-9\n")
    for signals in (signals, read_input_file(g, body)):
        r = run(body, stop_time=0.05, inputs=signals, progress=False, variables=["rigid_body.force_x",
                                                                              "rigid_body.torque_z"])
        t = np.asarray(signals["rigid_body.force_x"].times)
        for key in ("rigid_body.force_x", "rigid_body.torque_z"):
            expected, _ = interpolate(t, np.asarray(signals[key].values, float), r.time)
            assert np.array_equal(r[key], expected), key
            assert np.ptp(r[key]) > 0  # (it varies where it is compared)
