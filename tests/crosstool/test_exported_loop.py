"""The exported plant (`wriggle export SYSTEM plant.fmu --omit controller`) closed by a
controller FMU, as a user's own tool would run it: libcosim stepping the two FMUs, and each
replayed alone under fmusim with the other's recorded outputs, agree with this master (all
three Jacobi, as libcosim steps); and this master's loop is the shipped closed loop's, the
body bit for bit (Gauss-Seidel, the exchange the exported plant makes inside its step). The controller is the
shipped FlightController (so the loop must be the shipped one) and examples/pd_controller.py
built by pythonfmu (a controller of one's own at the command level).

fmusim is built by ../shared/tools/fmusim/build.sh; without it these tests fail, unless
WRIGGLE_ALLOW_NO_FMUSIM=1 is set, where they skip."""
import os
from pathlib import Path

import numpy as np
import pytest

from wriggle.analysis import wriggle_effect
from wriggle.orchestrator import crosscheck as cc
from wriggle.orchestrator.export import export_fmu
from wriggle.orchestrator.master import run
from wriggle.registry import fmu_path
from wriggle.systems import shipped

from helpers import closed_by

pytestmark = pytest.mark.slow  # two engines over the loop's wriggle

ROOT = Path(__file__).resolve().parents[2]
STOP = 1.3  # s: hover, then the first 0.3 s of the wriggle


def need_fmusim():
    if cc.find_fmusim() is None:
        if os.environ.get("WRIGGLE_ALLOW_NO_FMUSIM") == "1":
            pytest.skip("fmusim not built (../shared/tools/fmusim/build.sh)")
        pytest.fail("fmusim not found: run ../shared/tools/fmusim/build.sh (make test does) or set WRIGGLE_FMUSIM")


def check(loop, effect):
    """libcosim on the loop, and each FMU alone under fmusim (one chunk: the exported plant keeps
    no FMU state), against this master; each comparison must see the effect."""
    results = [cc.against_libcosim(loop, stop_time=STOP, effect=effect)]
    results += cc.replay_fmusim(loop, stop_time=STOP, chunk=10 ** 9, effect=effect)
    assert [c.engine.split()[0] for c in results] == ["libcosim", "controller", "plant"]
    for c in results:
        assert c.refusal is None, f"{c.engine}: {c.refusal}"
        assert c.agrees, c.report()
    return results


def test_the_exported_plant_with_the_shipped_controller_is_the_shipped_loop_under_libcosim_and_fmusim(tmp_path):
    need_fmusim()
    s = shipped("flight")
    loop = closed_by(s, fmu_path("FlightController"), export_fmu(s, tmp_path / "plant.fmu", omit=["controller"]))
    effect = wriggle_effect(s, STOP)
    results = check(loop, effect)
    body = ["rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw", "rigid_body.pos_x"]
    # (Gauss-Seidel: the plant exchanges inside its step as the shipped system does between its
    # components; under Jacobi the two differ by that, 0.3 % of the roll at 1.3 s)
    a = run(loop, stop_time=STOP, variables=[f"plant.{k}" for k in body], progress=False)
    b = run(s, stop_time=STOP, variables=body, progress=False)
    for k in body:
        assert np.array_equal(a[f"plant.{k}"], b[k]), k
    roll = results[0].columns.index("plant.rigid_body.roll")
    assert np.ptp(results[0].theirs[results[0].time >= effect.start, roll]) > 0.05  # (the wriggle, 10 deg)


def test_a_pythonfmu_controller_closes_the_exported_command_level_plant_under_libcosim_and_fmusim(tmp_path,
                                                                                                 monkeypatch):
    """examples/pd_controller.py built by pythonfmu, closing the plant of flight-commands (the
    drive, the wings and the body) from 10 deg of roll: libcosim and fmusim run the FMU that
    this master runs, and the loop rights the body. A pythonfmu FMU runs on the Python it was
    built with: an importer that is no Python process (fmusim) is given its libpython to load
    and its packages' folder."""
    need_fmusim()
    import sysconfig

    import pythonfmu
    from pythonfmu.builder import FmuBuilder

    libpython = Path(sysconfig.get_config_var("LIBDIR")) / str(sysconfig.get_config_var("LDLIBRARY"))
    if not sysconfig.get_config_var("Py_ENABLE_SHARED") or not libpython.is_file():
        pytest.skip(f"this Python has no shared libpython for fmusim to load ({libpython})")
    monkeypatch.setenv("LD_PRELOAD", str(libpython))
    monkeypatch.setenv("PYTHONPATH", str(Path(pythonfmu.__file__).resolve().parents[1]))

    from wriggle.orchestrator.crosscheck import Effect
    from wriggle.orchestrator.units import RAD_PER_DEG

    examples = ROOT / "examples"
    controller = FmuBuilder.build_FMU(examples / "pd_controller_fmu.py", project_files=[examples / "pd_controller.py"],
                                      dest=tmp_path)
    s = shipped("flight-commands")
    s.set("rigid_body.roll0", 10 * RAD_PER_DEG)
    loop = closed_by(s, controller, export_fmu(s, tmp_path / "plant.fmu", omit=["controller"]))
    results = check(loop, Effect("the recovery from 10 deg of roll", 0.0, STOP, ("roll",)))
    roll = results[0].columns.index("plant.rigid_body.roll")
    assert abs(results[0].theirs[-1, roll]) < 1 * RAD_PER_DEG < np.ptp(results[0].theirs[:, roll])
