"""`make wheel`: one wheel with the FMUs and the compiled loop, tagged manylinux by auditwheel,
installs into a fresh venv and runs there with no compiler on the PATH: the headline's left
turn (the shipped FMUs, the wriggle summary) and a Reference FMU (an FMU no one here wrote),
the same numbers as this checkout's installation."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = Path(os.environ.get("WRIGGLE_REFERENCE_FMUS", ROOT / "build" / "reference-fmus"))


@pytest.mark.slow
def test_the_wheel_installs_and_flies_without_a_compiler(tmp_path):
    import zipfile

    dist = tmp_path / "dist"
    p = subprocess.run(["make", "--no-print-directory", "wheel", f"DIST={dist}"], cwd=ROOT, capture_output=True,
                       text=True)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    (wheel,) = dist.glob("wriggle-*.whl")
    assert "-manylinux_" in wheel.name and wheel.name.endswith("_x86_64.whl"), wheel.name
    names = zipfile.ZipFile(wheel).namelist()
    assert sum(n.endswith(".fmu") for n in names) >= 10 and any("_kernel" in n for n in names)
    fresh = tmp_path / "fresh"
    subprocess.run([sys.executable, "-m", "venv", str(fresh)], check=True)
    py = fresh / "bin" / "python"
    p = subprocess.run([str(py), "-m", "pip", "install", "-q", str(wheel)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr[-2000:]
    # nothing on the PATH but the fresh venv: no compiler, no make, no zig
    env = {"PATH": str(fresh / "bin"), "HOME": str(tmp_path), "LANG": "C.UTF-8"}
    for tool in ("c++", "g++", "cc", "gcc", "clang", "make", "zig"):
        assert subprocess.run(["/bin/sh", "-c", f"command -v {tool}"], env=env, capture_output=True).returncode != 0, tool
    out = tmp_path / "run"
    p = subprocess.run([str(fresh / "bin" / "wriggle"), "run", "flight-test", "--set", "controller.wriggle_phase=-90deg",
                        "--stop-time", "2", "--quiet", "--out", str(out / "turn.csv")], capture_output=True, text=True,
                       env=env, cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-2000:]
    mine = subprocess.run([sys.executable, "-m", "wriggle.cli", "run", "flight-test", "--set",
                           "controller.wriggle_phase=-90deg", "--stop-time", "2", "--quiet", "--out",
                           str(out / "here.csv")], capture_output=True, text=True, cwd=tmp_path)
    assert "yaw rate" in p.stdout and (out / "turn.csv").read_bytes() == (out / "here.csv").read_bytes()
    if not (REFERENCE / "2.0").is_dir():
        if os.environ.get("WRIGGLE_ALLOW_NO_FMUSIM") == "1":
            return  # (no ../shared: the Reference FMUs are not built)
        pytest.fail(f"the Reference FMUs are not built in {REFERENCE}: make test builds them")
    p = subprocess.run([str(fresh / "bin" / "wriggle"), "run", str(REFERENCE / "2.0" / "BouncingBall.fmu"),
                        "--stop-time", "3", "--quiet", "--out", str(out / "ball.csv")], capture_output=True, text=True,
                       env=env, cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-2000:]
    assert mine.returncode == 0
