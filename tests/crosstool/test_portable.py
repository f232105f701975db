"""The FMUs beyond this machine: what the shipped binaries need of a Linux system, the Windows
binaries stepped under wine, and the binaries an importer builds from the FMUs' sources/.

Every comparison runs a shipped system with the wriggle started early (at 0.05 s), so that
roll, pitch, yaw and the wing forces move in the compared window (asserted), through
tests/crosstool/harness.cpp: a master on the FMI 2.0 C API alone, scripted from the
orchestrator's own Master (its execution order, its links in transfer order, its start
values). The harness is first held to the orchestrator: with the shipped linux64 binaries it
gives the master's numbers bit for bit, so a difference elsewhere is the binaries', not the
harness's.
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import wriggle
from wriggle.orchestrator import Master
from wriggle.systems import shipped

pytestmark = pytest.mark.slow  # wine, and binaries rebuilt from sources

HERE = Path(__file__).parent
HARNESS = HERE / "harness.cpp"
FMI_HEADERS = Path(__import__("fmpy").__file__).parent / "c-code"
# the systems that hold every shipped FMU between them (heading: the stroke-averaged wings and
# the sensors; heading-quasi-steady: the blade-element wings)
SYSTEMS = ["heading", "heading-quasi-steady"]
STOP = 0.25  # s: 2500 steps of 0.1 ms, the wriggle running from 0.05 s
EVERY = 10
OUTPUTS = ["rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw", "rigid_body.omega_z", "rigid_body.pos_x",
           "rigid_body.pos_z", "wing_aero.force_z", "wing_aero.torque_x", "wing_aero.torque_y", "controller.Phi"]
# glibc 2.17 is the manylinux2014 baseline (RHEL 7, Ubuntu 14.04 and later)
MAX_GLIBC = (2, 17)
LINUX_LIBS = {"libc.so.6", "libm.so.6", "libpthread.so.0", "libdl.so.2", "librt.so.1", "ld-linux-x86-64.so.2"}


# the zig the build used when make says so (the copy kept outside the clone), else the venv's ziglang
ZIG = [os.environ["WRIGGLE_ZIG_EXECUTABLE"]] if os.environ.get("WRIGGLE_ZIG_EXECUTABLE") else [sys.executable, "-m",
                                                                                               "ziglang"]


def zig():
    p = subprocess.run([*ZIG, "version"], capture_output=True, text=True)
    return p.returncode == 0


def wine():
    return shutil.which("wine") or shutil.which("wine64") or next(
        (p for p in ("/usr/lib/wine/wine64", "/usr/lib/wine/wine") if os.path.exists(p)), None)


def need_wine():
    w = wine()
    if w is None:
        if os.environ.get("CI"):
            pytest.fail("wine is not installed; .ci/run installs Debian's wine64 for this test")
        pytest.skip("wine is not installed (apt-get install wine64): the win64 binaries are not run")
    return w


def extracted(name, tmp, version=2):
    import zipfile

    d = tmp / f"{name}-fmi{version}"
    if not d.exists():
        with zipfile.ZipFile(wriggle.fmu_path(name, version)) as z:
            z.extractall(d)
    return d


# (FMI version, Linux binary folder, Windows binary folder): FMI 2's platform names, FMI 3's tuples
LAYOUTS = [(2, "linux64", "win64"), (3, "x86_64-linux", "x86_64-windows")]
BINARIES = [(v, lin, win, name) for v, lin, win in LAYOUTS for name in wriggle.available_fmus(v)]


# ---------------------------------------------------------------- what the binaries need

def elf_requirements(path):
    """(required symbol versions {'GLIBC_2.14', ...}, NEEDED libraries, exported function names)."""
    from elftools.elf.elffile import ELFFile
    from elftools.elf.gnuversions import GNUVerNeedSection

    with open(path, "rb") as f:
        elf = ELFFile(f)
        versions, needed, exported = set(), set(), set()
        for sec in elf.iter_sections():
            if isinstance(sec, GNUVerNeedSection):
                for verneed, auxes in sec.iter_versions():
                    needed.add(verneed.name)
                    versions.update(a.name for a in auxes)
        dyn = elf.get_section_by_name(".dynsym")
        for sym in dyn.iter_symbols():
            if sym["st_shndx"] != "SHN_UNDEF" and sym["st_info"]["type"] == "STT_FUNC":
                exported.add(sym.name)
        for tag in elf.get_section_by_name(".dynamic").iter_tags():
            if tag.entry.d_tag == "DT_NEEDED":
                needed.add(tag.needed)
    return versions, needed, exported


def linux_problems(path, prefix="fmi2"):
    """What keeps the library from loading on a glibc 2.17 system with no C++ runtime."""
    versions, needed, exported = elf_requirements(path)
    out = []
    for v in sorted(versions):
        lib, _, number = v.partition("_")
        if lib != "GLIBC":
            out.append(f"needs {v}")  # GLIBCXX_*, CXXABI_*, GCC_*: a C++ runtime of some version
        elif tuple(int(x) for x in number.split(".")[:2]) > MAX_GLIBC:
            out.append(f"needs {v}")
    out += [f"needs {lib}" for lib in sorted({n for n in needed if n.endswith(".so") or ".so." in n} - LINUX_LIBS)]
    out += [f"exports {s}" for s in sorted(exported) if not s.startswith(prefix)]
    return out


ENTRY_POINTS = {2: {"fmi2Instantiate", "fmi2DoStep", "fmi2GetFMUstate", "fmi2SerializeFMUstate"},
                3: {"fmi3InstantiateCoSimulation", "fmi3DoStep", "fmi3GetFMUState", "fmi3SerializeFMUState"}}


@pytest.mark.parametrize("version,linux,windows,name", BINARIES)
def test_linux_binaries_need_at_most_glibc_2_17_and_no_cpp_runtime(version, linux, windows, name, tmp_path):
    lib = extracted(name, tmp_path, version) / "binaries" / linux / f"{name}.so"
    assert linux_problems(lib, f"fmi{version}") == []
    _, _, exported = elf_requirements(lib)
    assert ENTRY_POINTS[version] <= exported


def test_the_symbol_check_sees_a_library_built_for_this_machine(tmp_path):
    """The check above, on a library of this machine's compiler with its C++ runtime: it names
    the libstdc++ and the glibc it needs (this Debian's is 2.36), so it can fail."""
    src = tmp_path / "x.cpp"
    src.write_text('#include <string>\n#include <stdexcept>\nextern "C" int fmi2X(const char* s) {\n'
                   '  try { return static_cast<int>(std::stoi(std::string(s))); } catch (...) { return -1; } }\n'
                   'extern "C" int helper() { return 1; }\n')
    lib = tmp_path / "x.so"
    subprocess.run([shutil.which("c++") or "g++", "-shared", "-fPIC", "-O2", str(src), "-o", str(lib)], check=True)
    problems = linux_problems(lib)
    assert any(p.startswith("needs GLIBCXX_") for p in problems), problems
    assert "needs libstdc++.so.6" in problems and "exports helper" in problems


@pytest.mark.parametrize("version,linux,windows,name", BINARIES)
def test_windows_binaries_export_fmi_and_need_only_the_system_runtime(version, linux, windows, name, tmp_path):
    import pefile

    dll = extracted(name, tmp_path, version) / "binaries" / windows / f"{name}.dll"
    pe = pefile.PE(str(dll))
    assert pe.FILE_HEADER.Machine == 0x8664  # x86_64
    exported = {e.name.decode() for e in pe.DIRECTORY_ENTRY_EXPORT.symbols if e.name}
    assert ENTRY_POINTS[version] <= exported
    assert all(s.startswith(f"fmi{version}") for s in exported), exported
    imported = {e.dll.decode().lower() for e in pe.DIRECTORY_ENTRY_IMPORT}
    # KERNEL32 and the Universal C Runtime (part of Windows 10 and later): no MinGW or MSVC runtime
    assert all(d == "kernel32.dll" or d.startswith("api-ms-win-crt-") for d in imported), imported


# ---------------------------------------------------------------- the harness

@pytest.fixture(scope="module")
def harness_linux(tmp_path_factory):
    exe = tmp_path_factory.mktemp("harness") / "harness"
    subprocess.run([shutil.which("c++") or "g++", "-std=c++17", "-O2", f"-I{FMI_HEADERS}", str(HARNESS), "-o", str(exe),
                    "-ldl"], check=True)
    return exe


@pytest.fixture(scope="module")
def harness_windows(tmp_path_factory):
    if not zig():
        pytest.fail("the Zig toolchain (pip install ziglang) builds the win64 harness and the FMUs' binaries")
    exe = tmp_path_factory.mktemp("harness") / "harness.exe"
    subprocess.run([*ZIG, "c++", "-target", "x86_64-windows-gnu", "-std=c++17", "-O2",
                    f"-I{FMI_HEADERS}", str(HARNESS), "-o", str(exe)], check=True)
    return exe


def system_for(name):
    s = shipped(name)
    s.set("controller.wriggle_start_time", 0.05)
    return s


def script(system, library, resources, path):
    """The harness's script of ``system``, from the orchestrator's Master: ``library(fmu_name,
    version)`` is the binary to load, ``resources(fmu_name, version)`` its resource URI (FMI 2)
    or path (FMI 3)."""
    m = Master(system, stop_time=STOP, variables=OUTPUTS)  # its plan: order and links, no FMU loaded
    try:
        lines = []
        for name in m.order:
            comp = system.components[name]
            fmu = comp.fmu.stem
            version = 3 if str(comp.md.fmiVersion).startswith("3") else 2
            word = "fmu" if version == 2 else "fmu3"
            lines.append(f"{word} {name} {library(fmu, version)} {comp.md.guid} {resources(fmu, version)}")
            for var, value in system.parameters.get(name, {}).items():
                v = comp.variable(var)
                kind = {"Real": "real", "Boolean": "boolean"}.get(v.type, "integer")
                if version == 3 and v.type == "Enumeration":
                    kind = "int64"
                lines.append(f"{kind} {name} {v.valueReference} {float(value)!r}")
        for L in m.plan.links:
            for a, b in zip(L.src_vr, L.dst_vr):
                lines.append(f"link {L.src} {a} {L.dst} {b}")
        for key in OUTPUTS:
            inst, _, var = key.partition(".")
            lines.append(f"output {inst} {system.components[inst].variable(var).valueReference}")
        lines.append(f"run {system.step!r} {round(STOP / system.step)} {EVERY}")
    finally:
        m.close()
    path.write_text("\n".join(lines) + "\n")
    return path


def reference(system):
    """The orchestrator's run of the same system: the rows the harness prints."""
    from wriggle.analysis import run

    r = run(system, stop_time=STOP, variables=OUTPUTS, output_interval=EVERY * system.step, progress=False)
    return np.column_stack([r.time] + [r[k] for k in OUTPUTS])


def harness_rows(cmd, env=None):
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    if p.returncode != 0 and not p.stdout and not p.stderr:
        # the harness writes rows or its message; a failure that wrote nothing at all is the
        # process not starting (seen once under wine on a loaded machine): one more try
        p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:] or f"exit {p.returncode}, no output"
    return np.array([[float(x) for x in line.split()] for line in p.stdout.splitlines() if line.strip()])


def moving(ref):
    """The compared signals vary in the window: roll, pitch, yaw and the wings' lift."""
    span = np.ptp(ref[:, 1:], axis=0)
    assert span[0] > 1e-3 and span[1] > 1e-3 and span[2] > 1e-4, span  # rad
    assert span[6] > 1e-4, span  # N: the lift follows the stroke
    return span


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", SYSTEMS)
def test_the_harness_steps_like_the_master(name, version, harness_linux, tmp_path):
    s = system_for(name)
    ref = reference(s)
    moving(ref)
    if version == 3:  # the FMI 3 binaries, through the harness's FMI 3 calls: the FMI 2 master's numbers
        from wriggle.systems import use_fmi_version

        use_fmi_version(s, 3)
    d = tmp_path / "fmus"
    sc = script(s, lambda f, v: extracted(f, d, v) / "binaries" / LINUX[v] / f"{f}.so",
                lambda f, v: _resources(extracted(f, d, v) / "resources", v), tmp_path / "s.txt")
    np.testing.assert_array_equal(harness_rows([str(harness_linux), str(sc)]), ref)


LINUX = {2: "linux64", 3: "x86_64-linux"}
WINDOWS = {2: "win64", 3: "x86_64-windows"}


def _resources(d, version, windows=False):
    if windows:
        return "file:///" + windows_path(d).replace("\\", "/") if version == 2 else windows_path(d) + "\\"
    return d.as_uri() if version == 2 else str(d) + "/"


def windows_path(p):
    return "Z:" + str(Path(p).resolve()).replace("/", "\\")


@pytest.fixture(scope="module")
def wine_env(tmp_path_factory):
    """wine and an environment with a prefix of this module's (made once: wineboot takes a while)."""
    w = need_wine()
    env = {**os.environ, "WINEPREFIX": str(tmp_path_factory.mktemp("wine")), "WINEDEBUG": "-all",
           "WINEDLLOVERRIDES": "mscoree,mshtml="}  # no Mono or Gecko installers
    env.pop("DISPLAY", None)
    return w, env


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", SYSTEMS)
def test_windows_binaries_step_under_wine_like_linux(name, version, harness_windows, wine_env, tmp_path):
    w, env = wine_env
    s = system_for(name)
    ref = reference(s)
    span = moving(ref)
    if version == 3:
        from wriggle.systems import use_fmi_version

        use_fmi_version(s, 3)
    d = tmp_path / "fmus"
    sc = script(s, lambda f, v: windows_path(extracted(f, d, v) / "binaries" / WINDOWS[v] / f"{f}.dll"),
                lambda f, v: _resources(extracted(f, d, v) / "resources", v, windows=True), tmp_path / "s.txt")
    rows = harness_rows([w, str(harness_windows), windows_path(sc)], env=env)
    assert rows.shape == ref.shape
    np.testing.assert_array_equal(rows[:, 0], ref[:, 0])
    # The same sources, compiled for another ABI and linked to another C runtime's libm (the
    # UCRT's sin, cos, atan2, exp), whose last bits may differ from glibc's; nothing else
    # differs (no FMA, baseline SSE2 both). Relative to each signal's span over the window; wine
    # 8.0 gave 3e-14 (heading) and 7e-14 (heading-quasi-steady): 1e-11 leaves a hundredfold for
    # another runtime's rounding, and is far below any modelling change (a flipped sign or a
    # dropped term moves these signals by percents).
    err = np.max(np.abs(rows[:, 1:] - ref[:, 1:]), axis=0) / span
    print(f"{name} (FMI {version}): largest difference under wine, relative to the span: {err.max():.3g}")
    assert err.max() < 1e-11, dict(zip(OUTPUTS, err))


# ---------------------------------------------------------------- built from sources/

@pytest.fixture(scope="module")
def built_from_sources(tmp_path_factory):
    """Every shipped FMU with its binaries removed and rebuilt from its sources/ alone, by fmpy's
    build_platform_binary (CMake and this machine's compiler, the files of CoSimulation/SourceFiles,
    sources/ as the only include path): {fmu name: extracted folder}."""
    from concurrent.futures import ThreadPoolExecutor

    from fmpy.build import build_platform_binary

    root = tmp_path_factory.mktemp("from_sources")
    os.environ["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"  # the venv's cmake
    if not shutil.which("cmake"):
        pytest.fail("cmake is not installed (the venv's, from PyPI, is what make install puts there)")

    def build(name):
        d = extracted(name, root)
        shutil.rmtree(d / "binaries")
        (root / f"build_{name}").mkdir()
        build_platform_binary(d, build_dir=root / f"build_{name}")
        assert (d / "binaries" / "linux64" / f"{name}.so").is_file(), name
        return name, d

    with ThreadPoolExecutor(2) as pool:
        return dict(pool.map(build, wriggle.available_fmus()))


@pytest.mark.parametrize("name", SYSTEMS)
def test_binaries_built_from_sources_give_the_shipped_numbers(name, built_from_sources, harness_linux, tmp_path):
    """An importer's own build (GCC here; the shipped ones are Zig's clang) steps bit for bit
    like the shipped binaries: the same sources, IEEE arithmetic without contraction (no FMA on
    baseline x86_64), the same glibc libm."""
    s = system_for(name)
    ref = reference(s)
    moving(ref)
    sc = script(s, lambda f, v: built_from_sources[f] / "binaries" / "linux64" / f"{f}.so",
                lambda f, v: (built_from_sources[f] / "resources").as_uri(), tmp_path / "s.txt")
    np.testing.assert_array_equal(harness_rows([str(harness_linux), str(sc)]), ref)


def test_an_exported_system_steps_under_wine_like_its_ssp_run(harness_windows, wine_env, tmp_path):
    """wriggle export's FMU (its win64 binary loading the components' win64 DLLs from its
    resources) as the harness's one component under wine: the SSP run's numbers, to the
    tolerance of the test above."""
    import zipfile

    from wriggle.analysis import run
    from wriggle.orchestrator.export import export_fmu

    w, env = wine_env
    s = system_for("heading")
    robot = export_fmu(s, tmp_path / "robot.fmu")
    d = tmp_path / "robot"
    with zipfile.ZipFile(robot) as z:
        z.extractall(d)
    md = __import__("fmpy").read_model_description(str(robot))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    r = run(s, stop_time=STOP, variables=OUTPUTS, output_interval=EVERY * s.step, progress=False)
    ref = np.column_stack([r.time] + [r[k] for k in OUTPUTS])
    span = moving(ref)
    uri = "file:///" + windows_path(d / "resources").replace("\\", "/")
    lines = [f"fmu robot {windows_path(d / 'binaries' / 'win64' / 'robot.dll')} {md.guid} {uri}"]
    lines += [f"output robot {vr[k]}" for k in OUTPUTS]
    lines.append(f"run {s.step!r} {round(STOP / s.step)} {EVERY}")
    sc = tmp_path / "s.txt"
    sc.write_text("\n".join(lines) + "\n")
    rows = harness_rows([w, str(harness_windows), windows_path(sc)], env=env)
    assert rows.shape == ref.shape
    err = np.max(np.abs(rows[:, 1:] - ref[:, 1:]), axis=0) / span
    print(f"exported heading system under wine: largest difference relative to the span {err.max():.3g}")
    assert err.max() < 1e-11, dict(zip(OUTPUTS, err))
