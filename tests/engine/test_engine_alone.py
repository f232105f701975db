"""The engine installs and runs alone: its own distribution (python/orchestrator/pyproject.toml)
built into a wheel and installed into a bare venv, with none of the robot's files, FMUs,
registry or catalogue there, runs Reference FMU systems (FMUs no one here wrote) to their
reference results bit for bit on its compiled loop, and exports one as a system FMU."""
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = Path(os.environ.get("WRIGGLE_REFERENCE_FMUS", ROOT / "build" / "reference-fmus"))

SCRIPT = textwrap.dedent('''
    import csv, importlib.util, sys
    from pathlib import Path
    import numpy as np
    import wriggle.orchestrator as engine
    from wriggle.orchestrator import CosimError, run
    from wriggle.orchestrator.export import export_fmu
    from wriggle.orchestrator.system import System

    import wriggle
    assert getattr(wriggle, "__file__", None) is None, wriggle.__file__  # a namespace: no robot package
    for robot in ("wriggle.catalogue", "wriggle.systems", "wriggle.registry", "wriggle.cli"):
        assert importlib.util.find_spec(robot) is None, robot
    assert importlib.util.find_spec("wriggle.orchestrator._kernel") is not None
    reference = Path(sys.argv[1])
    for version, model, moving in (("2.0", "Dahlquist", "x"), ("3.0", "BouncingBall", "h"), ("2.0", "VanDerPol", "x0")):
        with open(reference / "results" / f"{model}_out.csv", newline="") as f:
            rows = list(csv.reader(f))
        t_ref = np.array([float(r[0]) for r in rows[1:]])
        s = System(name=model)
        inst = model.lower()
        s.add(inst, reference / version / f"{model}.fmu")
        step = t_ref[1] - t_ref[0]
        r = run(s, step=step, stop_time=round(t_ref[-1] / step) * step)
        assert r.completed and len(r.time) == len(t_ref), r.error
        compared = 0
        for j, name in enumerate(rows[0][1:], start=1):
            if f"{inst}.{name}" in r.columns:
                want = np.array([1.0 if x[j] == "true" else 0.0 if x[j] == "false" else float(x[j]) for x in rows[1:]])
                assert np.array_equal(np.asarray(r[f"{inst}.{name}"], dtype=float), want), (model, name)
                compared += 1
        assert compared >= 1 and np.ptp(r[f"{inst}.{moving}"]) > 0
        print(f"{version} {model}: {compared} columns bit for bit")
    try:
        s.set("vanderpol.nosuch", 1.0)
    except CosimError as exc:
        print("error:", exc)
    out = export_fmu(s, Path(sys.argv[2]) / "vdp_system.fmu")
    print("exported", out.name, out.stat().st_size > 0)
''')


@pytest.mark.slow
def test_the_engine_installs_alone_into_a_bare_venv_and_runs_reference_fmus(tmp_path):
    if not (REFERENCE / "results").is_dir():
        if os.environ.get("WRIGGLE_ALLOW_NO_FMUSIM") == "1":
            pytest.skip("the Reference FMUs are not built (../shared is not there)")
        pytest.fail(f"the Reference FMUs are not built in {REFERENCE}: make test builds them")
    wheels = tmp_path / "wheels"
    # the build requirements are this venv's (the tests' own), so no index is needed to build
    subprocess.run([sys.executable, "-m", "pip", "wheel", str(ROOT / "python" / "orchestrator"), "--no-build-isolation",
                    "--no-deps", "-q", "-w", str(wheels), f"--config-settings=build-dir={tmp_path / 'build'}"],
                   check=True, capture_output=True, text=True)
    (wheel,) = wheels.glob("wriggle_orchestrator-*.whl")
    bare = tmp_path / "bare"
    subprocess.run([sys.executable, "-m", "venv", str(bare)], check=True)
    py = bare / "bin" / "python"
    p = subprocess.run([str(py), "-m", "pip", "install", "-q", str(wheel)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr[-2000:]
    installed = subprocess.run([str(py), "-m", "pip", "list", "--format=freeze"], capture_output=True, text=True).stdout
    assert "wriggle-orchestrator==" in installed and "matplotlib" not in installed
    (tmp_path / "alone.py").write_text(SCRIPT)
    p = subprocess.run([str(py), str(tmp_path / "alone.py"), str(REFERENCE), str(tmp_path)], capture_output=True,
                       text=True, cwd=tmp_path, env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"})
    assert p.returncode == 0, p.stderr[-3000:]
    assert "2.0 Dahlquist:" in p.stdout and "3.0 BouncingBall:" in p.stdout and "2.0 VanDerPol:" in p.stdout
    assert "error: vanderpol (VanDerPol.fmu) has no variable 'nosuch'" in p.stdout and "wriggle " not in p.stdout
    assert "exported vdp_system.fmu True" in p.stdout
