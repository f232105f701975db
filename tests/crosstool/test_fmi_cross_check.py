"""Our FMUs in the FMI Cross-Check's form (``wriggle crosscheck --fmi-cross-check DIR``): the
layout FMPy's validate_vendor_repo accepts with no problem, each FMU with inputs from a shipped
closed loop that move, and the importers' results marked passed exactly where FMPy's
cross-check validation passes; a result that is off is not passed."""
import os

import numpy as np
import pytest

from wriggle import fmi_cross_check_sources
from wriggle.orchestrator import fmi_cross_check as form
from wriggle.orchestrator import crosscheck as cc

from helpers import cli

pytestmark = pytest.mark.slow  # every shipped FMU through five importers


@pytest.fixture(scope="module")
def layout(tmp_path_factory):
    fmusim = cc.find_fmusim()
    if fmusim is None and os.environ.get("WRIGGLE_ALLOW_NO_FMUSIM") != "1":
        pytest.fail("fmusim not found: run ../shared/tools/fmusim/build.sh (make test does) or set WRIGGLE_FMUSIM")
    root = tmp_path_factory.mktemp("xc")
    models, validation = fmi_cross_check_sources.write(root, fmusim=fmusim, progress=lambda msg: None)
    return root, models, validation, fmusim


def test_the_layout_validates_with_no_problem_and_holds_every_shipped_fmu_of_both_versions(layout):
    root, models, (fmus, results, problems), fmusim = layout
    assert problems == []
    names = {m.name for m in models}
    assert {"RigidBody", "FlightController", "Sensors"} <= names and len(names) >= 4
    assert sorted({m.fmi_version for m in models}) == ["2.0", "3.0"]
    assert fmus == len(models) and results >= 2 * fmus  # (of which FMPy checks the FMI 2.0 ones)
    for m in models:
        for suffix in (".fmu", "_ref.csv", "_ref.opt"):
            assert (m.folder / f"{m.name}{suffix}").is_file()
        assert (m.folder / "ReadMe.txt").read_text().strip()
        ref = np.loadtxt(m.folder / f"{m.name}_ref.csv", delimiter=",", skiprows=1)
        assert np.ptp(ref[:, 1:], axis=0).max() > 0, m.name  # the reference moves
        if m.inputs:
            u = np.loadtxt(m.folder / f"{m.name}_in.csv", delimiter=",", skiprows=1)
            assert np.ptp(u[:, 1:], axis=0).max() > 0, m.name  # and so do its inputs


def test_every_importer_that_runs_passes_and_passed_marks_exactly_the_validated(layout):
    root, models, _, fmusim = layout
    for m in models:
        expected = {"wriggle", "FMPy"} | ({"fmusim"} if fmusim else set())
        if m.fmi_version == "2.0":
            expected |= {"libcosim"} | ({"Ecos"} if cc.ecos_available() else set())
        ran = {k for k, v in m.results.items() if not v.startswith("not run")}
        assert expected <= ran, (m.name, m.results)
        for importer in ran:
            assert m.results[importer] == "passed", (m.fmi_version, m.name, importer, m.results[importer])
            # stricter than FMPy's band: the same binary on the same grid, to 1e-9 of each range
            assert m.deviation[importer] <= 1e-9, (m.fmi_version, m.name, importer, m.deviation[importer])
            folder = next((root / "results" / m.fmi_version / "cs" / form.PLATFORM / importer).glob(f"*/*/*/{m.name}"))
            assert (folder / "passed").is_file() and (folder / f"{m.name}_out.csv").is_file()


def test_a_result_off_its_reference_fails_the_validation(layout, tmp_path):
    """The checks can fail: the rigid body's reference with its outputs scaled by 1.5, or
    delayed by a tenth of the window, is not passed by FMPy's validation (a band of 0.2 % of
    each range, more than 10 % of the samples outside it); one off by 1e-6 of its range still is,
    and the stricter measure sees it."""
    _, models, _, _ = layout
    m = next(x for x in models if x.name == "RigidBody" and x.fmi_version == "2.0")
    ref = m.folder / f"{m.name}_ref.csv"
    header = ref.read_text().splitlines()[0]
    data = np.loadtxt(ref, delimiter=",", skiprows=1)
    j = header.split(",").index("omega_y")
    assert np.ptp(data[:, j]) > 0
    lag = len(data) // 10
    for name, bad in (("scaled", data.copy()), ("delayed", data.copy()), ("nudged", data.copy())):
        if name == "scaled":
            bad[:, 1:] *= 1.5
        elif name == "delayed":
            bad[lag:, 1:] = data[:-lag, 1:]
        else:
            bad[:, j] += 1e-6 * np.ptp(data[:, j])
        out = tmp_path / f"{name}.csv"
        np.savetxt(out, bad, delimiter=",", header=header, comments="", fmt="%.17g")
        assert (form.validate(m, out) is None) == (name == "nudged"), name
        assert form.deviation(m, out) > 5e-7, name


def test_the_command_writes_the_layout_and_says_what_passed(tmp_path):
    p = cli("crosscheck", "--fmi-cross-check", str(tmp_path / "xc"))
    assert p.returncode == 0, p.stderr
    assert "0 problems" in p.stdout and "passed FMPy's cross-check validation" in p.stdout
