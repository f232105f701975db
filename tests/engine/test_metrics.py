"""Metrics (metrics.py): each kind against its definition on signals whose answer is known in
closed form, the parser's one-line errors, the observer over a run's every step, function
metrics, and a sweep of Python components measured by them, shipped to its workers
(shipping.py) with the same bits on the pool as in this process."""
import math
import textwrap

import numpy as np
import pytest

from wriggle.orchestrator import metrics as mt
from wriggle.orchestrator import sweep as sw
from wriggle.orchestrator.errors import CosimError
from wriggle.orchestrator.master import run
from wriggle.orchestrator.measured import Measured
from wriggle.orchestrator.shipping import pack
from wriggle.orchestrator.system import System

H = 1e-3


class Step:
    """A second-order step response toward 1 (rad): y = 1 - exp(-z w t) (cos wd t + ...)."""

    inputs = {}
    outputs = {"y": 0.0, "x": 3.0, "z": 4.0}
    parameters = {"zeta": 0.3, "wn": 20.0}
    units = {"y": "rad", "x": "m", "z": "m", "wn": "rad/s"}

    def step(self, t, h):
        t = t + h
        wd = self.wn * math.sqrt(1 - self.zeta ** 2)
        e = math.exp(-self.zeta * self.wn * t)
        self.y = 1 - e * (math.cos(wd * t) + self.zeta / math.sqrt(1 - self.zeta ** 2) * math.sin(wd * t))
        self.x = 3.0 + t
        self.z = 4.0 - 2.0 * t


def system():
    s = System("step", stop_time=1.0, step=H)
    s.add("plant", Step)
    return s


def value(text, t, *columns):
    return mt.parse(text, system()).value(np.asarray(t, float), np.column_stack(columns))


def test_each_kind_is_its_definition_over_its_window():
    t = np.linspace(0.0, 2.0, 2001)
    y = np.sin(2 * np.pi * t) + 0.5
    assert value("final:plant.y", t, y) == y[-1]
    assert value("mean:plant.y@0.5:1.5", t, y) == pytest.approx(0.5, abs=1e-3)  # one whole period
    assert value("rms:plant.y@0:1", t, y) == pytest.approx(math.sqrt(0.5 + 0.25), rel=1e-3)
    assert value("peak:plant.y", t, y) == pytest.approx(1.5, abs=1e-6)
    assert value("min:plant.y", t, y) == pytest.approx(-0.5, abs=1e-6)
    assert value("max:plant.y@1.2:2", t, y) == pytest.approx(1.5, abs=1e-5)
    assert value("max:plant.y@0.3:0.7", t, y) < 1.5  # the window, not the run: the peak at 0.25 is outside
    assert value("final:plant.y@:0.25", t, y) == pytest.approx(1.5, abs=1e-9)


def test_excursion_is_a_distance_from_the_start_or_from_a_target():
    t = np.linspace(0.0, 1.0, 11)
    x, z = 3.0 + t, 4.0 - 2.0 * t
    assert value("excursion:plant.x+plant.z", t, x, z) == pytest.approx(math.sqrt(1 + 4))
    assert value("excursion:plant.x+plant.z,target=0", t, x, z) == pytest.approx(5.0)   # |(3, 4)| at t = 0
    assert value("excursion:plant.x+plant.z,target=3/4", t, x, z) == pytest.approx(math.sqrt(5))
    assert value("excursion:plant.x+plant.z,target=3000mm/4000mm", t, x, z) == pytest.approx(math.sqrt(5))
    assert value("excursion:plant.x@0.5:1", t, x) == pytest.approx(0.5)


def test_settling_and_overshoot_of_a_known_step_response():
    """y = 1 - exp(-zeta wn t)(...): overshoot exp(-pi zeta / sqrt(1 - zeta^2)); settling to a
    band: the last time |y - 1| leaves it, found on a fine grid."""
    zeta, wn = 0.3, 20.0
    t = np.arange(0, 2.0 + 1e-12, 1e-5)
    wd = wn * math.sqrt(1 - zeta ** 2)
    y = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * t))
    assert value("overshoot:plant.y,target=1", t, y) == pytest.approx(100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2)),
                                                                     rel=1e-6)
    last_out = t[np.flatnonzero(np.abs(y - 1) > 0.02)[-1]]
    assert value("settling:plant.y,band=0.02,target=1", t, y) == pytest.approx(last_out + 1e-5, abs=1e-9)
    assert value("settling:plant.y,band=2%,target=1", t, y) == pytest.approx(last_out + 1e-5, abs=1e-9)
    assert value("settling:plant.y,band=2%", t, y) == value("settling:plant.y,band=0.02,target=" + repr(float(y[-1])), t, y)
    # within the band from the start: 0; outside it at the end: never settled
    assert value("settling:plant.y,band=5,target=1", t, y) == 0.0
    assert math.isnan(value("settling:plant.y,band=0.02,target=2", t, y))
    # from above, the overshoot is below the target
    assert value("overshoot:plant.y,target=1", t, 2 - y) == pytest.approx(value("overshoot:plant.y,target=1", t, y))
    assert value("overshoot:plant.y,target=1", t, np.minimum(y, 1.0)) == 0.0
    # settling is timed from the window's start
    assert value("settling:plant.y@0.5:,band=0.02,target=1", t, y) == pytest.approx(last_out + 1e-5 - 0.5, abs=1e-9)


@pytest.mark.parametrize("text, words", [
    ("median:plant.y", ("unknown kind 'median'", "mean")),
    ("rms:plant.yy", ("plant has no variable 'yy'", "did you mean y")),
    ("rms:plnt.y", ("unknown variable 'plnt.y'", "plant")),
    ("settling:plant.y", ("settling needs its band",)),
    ("settling:plant.y,band=1mm", ("in mm, but",)),
    ("settling:plant.y,band=-1", ("positive",)),
    ("rms:plant.y,band=1", ("band= is for settling",)),
    ("rms:plant.y,target=1", ("target= is for",)),
    ("rms:plant.y+plant.x", ("only excursion takes several",)),
    ("excursion:plant.y+plant.x", ("different units",)),
    ("rms:plant.y@2:1", ("ends before it starts",)),
    ("rms:plant.y@2", ("@T0:T1",)),
    ("rms:plant.y,tol=3", ("unknown option",)),
    ("plant.y", ("write KIND:INSTANCE.VARIABLE",)),
])
def test_a_wrong_metric_is_one_line_naming_what_would_be_right(text, words):
    with pytest.raises(CosimError) as e:
        mt.parse(text, system())
    message = str(e.value)
    assert "\n" not in message
    for w in words:
        assert w in message, message


def test_names_default_to_kind_and_variable_and_must_differ():
    s = system()
    assert mt.parse("rms:plant.y", s).name == "rms_plant.y"
    assert mt.parse("tilt=peak:plant.y", s).name == "tilt"
    assert mt.parse("settling:plant.y,band=1deg", s).band == pytest.approx(math.pi / 180)
    assert mt.parse("settling:plant.y,band=1deg", s).unit == "s"
    assert mt.parse("overshoot:plant.y", s).unit == "%"
    assert mt.parse("rms:plant.y@1ms:0.5", s).t0 == pytest.approx(1e-3)
    with pytest.raises(CosimError, match="two metrics are named 'a'"):
        mt.parse_all(["a=rms:plant.y", "a=peak:plant.y"], s)


def test_a_run_is_measured_at_every_step_and_a_short_run_leaves_later_windows_empty():
    r = run(system(), keep=True, metrics=["final:plant.x", "mean:plant.z@0.2:0.4", "settling:plant.y,band=2%,target=1"])
    assert r.metrics["final_plant.x"] == pytest.approx(4.0)
    # every step (recorded or not): the mean of a line over a window is its middle
    assert r.metrics["mean_plant.z"] == pytest.approx(4.0 - 2 * 0.3, abs=1e-12)
    expected = mt.parse("settling:plant.y,band=2%,target=1", system()).value(r.time, r["plant.y"][:, None])
    assert r.metrics["settling_plant.y"] == expected > 0
    # recorded every 10 steps, measured at every one: the same numbers
    coarse = run(system(), keep=True, output_interval=10 * H, variables=["plant.x"],
                 metrics=["final:plant.x", "mean:plant.z@0.2:0.4", "settling:plant.y,band=2%,target=1"])
    assert coarse.metrics == r.metrics
    short = run(system(), keep=True, stop_time=0.3, metrics=["late=mean:plant.z@0.2:0.4", "early=mean:plant.z@0.1:0.2"])
    assert math.isnan(short.metrics["late"])  # a window the run did not reach the end of
    assert short.metrics["early"] == pytest.approx(4.0 - 2 * 0.15, abs=1e-12)


def test_a_function_metric_reads_the_result_and_a_wrong_one_says_what(tmp_path):
    f = tmp_path / "judge.py"
    f.write_text(textwrap.dedent("""
        import numpy as np
        def top(r):
            return float(np.max(r["plant.y"]))
        def text(r):
            return "high"
        def broken(r):
            raise ValueError("no signal")
    """))
    r = run(system(), keep=False, metrics=[f"{f}:top", f"best={f}:top"])
    assert r.metrics["top"] == r.metrics["best"] > 1.0  # the overshoot's peak
    for name, words in (("text", "not a number"), ("broken", "ValueError: no signal"), ("tpo", "did you mean top")):
        with pytest.raises(CosimError, match=words):
            run(system(), metrics=[f"{f}:{name}"])


def _sweep(metrics, grids, s=None):
    s = s or system()
    return sw.Sweep(pack(s), Measured(mt.parse_all(metrics, s)), grids=grids)


def test_a_sweep_of_python_components_ships_their_source_and_gives_the_same_bits_on_workers(tmp_path):
    f = tmp_path / "judge.py"
    f.write_text("def final_y(r):\n    return float(r['plant.y'][-1])\n")
    metrics = ["overshoot:plant.y,target=1", "settling:plant.y,band=2%,target=1", f"{f}:final_y"]
    grids = [("plant.zeta", [0.2, 0.4, 0.6])]
    base = system()
    base.set("plant.wn", 30.0)  # a setting of the Python component, which travels with it
    serial = sw.execute(_sweep(metrics, grids, base), engine="serial", progress=False)
    pool = sw.execute(_sweep(metrics, grids, base), engine="pool", workers=2, progress=False)
    assert [r["status"] for r in pool] == ["ok"] * 3, pool
    assert serial == pool
    # each row is the run's own: the overshoot falls with the damping, as exp(-pi zeta / sqrt(1 - zeta^2))
    for row, zeta in zip(pool, (0.2, 0.4, 0.6)):
        s = system()
        s.set("plant.wn", 30.0)
        s.set("plant.zeta", zeta)
        one = run(s, metrics=metrics)
        assert {k: row[k] for k in one.metrics} == one.metrics
        assert row["overshoot_plant.y"] == pytest.approx(100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2)),
                                                         rel=0.05)


def test_the_shipped_bytes_hold_the_class_source_and_its_settings():
    import io
    import json
    import zipfile

    s = system()
    s.set("plant.wn", 30.0)
    with zipfile.ZipFile(io.BytesIO(pack(s))) as z:
        manifest = json.loads(z.read("python/manifest.json"))
    (entry,) = manifest["components"]
    assert entry["instance"] == "plant" and entry["class"] == "Step" and "class Step" in entry["code"]
    assert entry["parameters"] == {"wn": 30.0}
    # a setting changes the bytes' identity, so a resumed sweep never mixes the two
    assert _sweep(["final:plant.y"], []).identity() != sw.Sweep(pack(s), Measured(mt.parse_all(["final:plant.y"], s))).identity()


def body():
    """The shipped RigidBody alone, starting rolled and spinning (an FMU, so the system has a file)."""
    from wriggle.registry import fmu_path

    s = System("body", stop_time=0.05, step=1e-4)
    s.add("rigid_body", fmu_path("RigidBody"))
    s.set("rigid_body.omega0_x", 2.0)
    return s


def test_a_system_declares_its_metrics_and_its_file_carries_them_but_never_a_function(tmp_path):
    """System.metrics are reported by every run of it (with any given beside them, each once);
    an SSP file carries them (its annotation) and reads them back checked; a file that declares
    a function, or a metric over a variable the system lacks, is refused in one line."""
    from wriggle.orchestrator.ssp import load, write_ssd

    s = body()
    s.metrics = ["top=max:rigid_body.roll"]
    r = run(s, metrics=["top=max:rigid_body.roll", "final:rigid_body.roll"])
    assert list(r.metrics) == ["top", "final_rigid_body.roll"]
    assert 0.05 < r.metrics["top"] < 0.1  # 2 rad/s for 0.05 s, slowed by the body's damping
    path = tmp_path / "s.ssd"
    write_ssd(s, path)
    back = load(path)
    assert back.metrics == ["top=max:rigid_body.roll"]
    assert run(back).metrics == {"top": r.metrics["top"]}
    text = path.read_text()
    for bad, words in (("top=max:rigid_body.rol", "no variable 'rol'"), ("judge.py:f", "names a Python function")):
        path.write_text(text.replace("top=max:rigid_body.roll", bad))
        with pytest.raises(CosimError, match=words) as e:
            load(path)
        assert "\n" not in str(e.value)
