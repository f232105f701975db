"""docs/adding-an-fmu.md, followed as written: its model, table, folder CMakeLists.txt and
registry entry, taken from the page's code blocks, built with cmake/WriggleFmu.cmake into FMI
2.0 and 3.0 FMUs that fmpy simulates, against the explicit Euler solution of tau y' = u - y."""
import json
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "adding-an-fmu.md"

pytestmark = pytest.mark.slow


def _blocks(language):
    return re.findall(rf"```{language}\n(.*?)```", PAGE.read_text(), re.S)


def _tool(name):
    here = Path(sys.executable).parent / name
    return str(here) if here.exists() else shutil.which(name)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    if not _tool("cmake"):
        pytest.fail("cmake is needed to build the page's example (pip install cmake)")
    src = tmp_path_factory.mktemp("project")
    sources = {}
    for block in _blocks("cpp"):
        first = block.splitlines()[0]
        assert first.startswith("// fmus/"), f"a C++ block of the page does not name its file: {first}"
        sources[first[3:].strip()] = block
    assert sorted(sources) == ["fmus/lag/lag.hpp", "fmus/lag/variables.cpp"]
    for rel, text in sources.items():
        (src / rel).parent.mkdir(parents=True, exist_ok=True)
        (src / rel).write_text(text)
    (cmake_block,) = _blocks("cmake")
    (src / "fmus/lag/CMakeLists.txt").write_text(cmake_block)
    (src / "fmus/lag/README.md").write_text(
        "# Lag\n\ntau y' = u - y.\n\n<!-- BEGIN variables Lag -->\n<!-- END variables Lag -->\n")
    (entry_block,) = _blocks("json")
    entry = json.loads(entry_block)
    (src / "fmus/registry.json").write_text(json.dumps({"fmus": [entry]}))
    (src / "CMakeLists.txt").write_text(f"""cmake_minimum_required(VERSION 3.20)
project(lag LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
include({ROOT.as_posix()}/cmake/WriggleDependencies.cmake)
include({ROOT.as_posix()}/cmake/WriggleFmu.cmake)
wriggle_read_registry(${{CMAKE_SOURCE_DIR}}/fmus/registry.json)
foreach(folder ${{WRIGGLE_FMU_FOLDERS}})
  add_subdirectory(fmus/${{folder}})
endforeach()
""")
    build = src / "build"
    generator = ["-G", "Ninja"] if _tool("ninja") else []
    for cmd in ([_tool("cmake"), "-S", str(src), "-B", str(build), *generator, "-DWRIGGLE_ZIG=OFF",
                 f"-DPython_EXECUTABLE={sys.executable}", f"-DWRIGGLE_PYTHON={sys.executable}"]
                + ([f"-DCMAKE_MAKE_PROGRAM={_tool('ninja')}"] if generator else []),
                [_tool("cmake"), "--build", str(build)]):
        p = subprocess.run(cmd, capture_output=True, text=True)
        assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    return build, entry


@pytest.mark.parametrize("version", [2, 3])
def test_the_pages_example_builds_into_an_fmu_that_simulates_the_lag(built, version):
    import fmpy
    build, entry = built
    fmu = build / "fmus" / ("fmi3" if version == 3 else "") / "Lag.fmu"
    assert fmu.is_file(), sorted(p.relative_to(build).as_posix() for p in build.rglob("*.fmu"))
    md = fmpy.read_model_description(str(fmu))
    assert md.fmiVersion.startswith(str(version)) and md.coSimulation.modelIdentifier == "Lag"
    u = entry["exercise"]["inputs"]["u"]
    tau, stop = 0.1, 0.3
    r = fmpy.simulate_fmu(str(fmu), stop_time=stop, output_interval=1e-3, start_values={"u": u},
                          output=["y"])
    # explicit Euler at internal steps of 1e-4 s from y0 = 0: y_n = u (1 - (1 - h/tau)^n)
    n = np.rint(r["time"] / 1e-4)
    expected = u * (1 - (1 - 1e-4 / tau) ** n)
    assert np.ptp(r["y"]) > 0.9 * u  # the lag rises through most of its step in the window
    np.testing.assert_allclose(r["y"], expected, rtol=1e-9, atol=1e-12)


def test_the_pages_output_declares_that_it_depends_on_no_input(built):
    """y is the state: no feedthrough from u, so an empty dependency list."""
    build, _ = built
    with zipfile.ZipFile(build / "fmus" / "Lag.fmu") as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    names = {str(i + 1): v.get("name") for i, v in enumerate(root.find("ModelVariables"))}
    (out,) = root.find("ModelStructure/Outputs")
    assert names[out.get("index")] == "y" and out.get("dependencies") == ""
