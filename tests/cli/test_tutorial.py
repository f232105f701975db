"""docs/your-own-controller.md, run: every `wriggle` line of its sh blocks (as written), its
`pythonfmu build`, its `python examples/...` script and its python blocks, in a folder holding a
copy of examples/; the numbers it quotes are the ones the commands print, and the plain FMPy
loop's rows are the master's bit for bit. Its cmake lines build examples/cpp_controller from
the checkout (its CMake reads the project's functions there) into the folder."""
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "your-own-controller.md"


def tool(name):
    here = Path(sys.executable).parent / name
    return str(here) if here.exists() else shutil.which(name)


def sh_lines():
    text = PAGE.read_text()
    out = []
    for block in re.findall(r"```sh\n(.*?)```", text, re.S):
        for line in block.replace("\\\n", " ").splitlines():
            line = line.split(" #")[0].strip()
            if line:
                out.append(shlex.split(line))
    return out


def test_the_tutorial_covers_each_study_of_ones_own_controller():
    cmds = {a[1] for a in sh_lines() if a[0] == "wriggle"}
    assert {"run", "sweep", "linearize", "response", "export"} <= cmds
    assert any("--seeds" in a for a in sh_lines())
    assert any(a[:2] == ["python", "examples/fmpy_plant_loop.py"] for a in sh_lines())


@pytest.mark.slow
def test_every_command_of_the_tutorial_runs_and_prints_what_it_quotes(tmp_path, monkeypatch, capsys):
    from helpers import cli
    from wriggle import analysis, systems
    from wriggle.orchestrator.results import RunResult

    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    text = PAGE.read_text()
    printed = {}
    for args in sh_lines():
        if args[0] == "wriggle":  # (each in its own process: a pythonfmu FMU loaded here would stay loaded)
            p = cli(*args[1:], cwd=tmp_path)
            assert p.returncode == 0, f"{' '.join(args)}: exit {p.returncode}\n{p.stderr[-2000:]}"
            printed.setdefault(args[1], []).append(p.stdout)
        elif args[0] == "pythonfmu":
            exe = Path(sys.executable).with_name("pythonfmu")
            p = subprocess.run([str(exe), *args[1:]], capture_output=True, text=True)
            assert p.returncode == 0, p.stderr
        elif args[0] == "python":
            p = subprocess.run([sys.executable, *args[1:]], capture_output=True, text=True)
            assert p.returncode == 0, p.stderr
            assert p.stdout.split(" -> ")[0].strip() in text, p.stdout  # the line the page quotes
        elif args[0] == "cmake":  # the C++ controller, built from the checkout's examples (its CMake needs the checkout)
            cmd = [tool("cmake")] + [str(ROOT / a) if a == "examples/cpp_controller" else
                                     f"-DPython_EXECUTABLE={sys.executable}" if a.startswith("-DPython_EXECUTABLE=")
                                     else a for a in args[1:]]
            if "Ninja" in cmd:
                cmd.append(f"-DCMAKE_MAKE_PROGRAM={tool('ninja')}")
            p = subprocess.run(cmd, capture_output=True, text=True)
            assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
        else:
            pytest.fail(f"the tutorial has a command this test does not know: {args}")
    for block in re.findall(r"```python\n(.*?)```", text, re.S):
        exec(compile(block, str(PAGE), "exec"), {"__name__": "tutorial"})
        quoted = capsys.readouterr().out
        for line in quoted.splitlines():
            assert line in text, line
    # what the page quotes of the runs
    runs = "".join(printed["run"])
    for line in ("settling_rigid_body.roll = 0.4645 s", "overshoot_rigid_body.roll = 41.7533 %", "drift = 0.00619941 m",
                 "no wriggle to summarise"):
        assert line in runs and line in text, line
    assert "crossover (|L| = 1) at 22.2 Hz, phase margin 87.1 deg" in "".join(printed["response"])
    sweep = Path("results/sweep_flight-commands.csv").read_text().splitlines()
    for row in sweep[1:]:
        assert ",".join(row.split(",")[:4]) in text, row
    mc = [float(r.split(",")[2]) for r in Path("results/mc.csv").read_text().splitlines()[1:]]
    assert len(mc) == 8 and round(min(mc), 4) == 0.0027 and round(max(mc), 4) == 0.0052
    # the plain FMPy loop's rows are the master's run of the Python component
    s = systems.shipped("flight-commands")
    s.swap("controller", "examples/pd_controller.py:PDController")
    s.set("rigid_body.roll0", np.radians(10))
    r = analysis.run(s, stop_time=2.0, progress=False)
    loop = RunResult.from_csv("results/fmpy_plant_loop.csv")
    assert np.ptp(r["rigid_body.roll"]) > 0.1
    for c in ("rigid_body.roll", "rigid_body.pitch", "rigid_body.pos_z", "drive.Phi", "wing_aero.force_z"):
        assert np.array_equal(loop[c], r[c]), c
