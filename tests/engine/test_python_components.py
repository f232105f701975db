"""Python objects as components of the master (python_components.py): stepped in the same
schedule and on the same grid as FMUs, their values exchanged and recorded as FMUs' are, their
failures FMI errors with the object's own message, and the places that need FMUs refusing them
in one line."""
import math
import pickle
import textwrap

import numpy as np
import pytest

from wriggle.orchestrator.errors import CosimError
from wriggle.orchestrator.master import Master, run
from wriggle.orchestrator.python_components import PythonComponent, is_python_source
from wriggle.orchestrator.reuse import Kept
from wriggle.orchestrator.system import System

H = 1e-3


class Counter:
    """Counts its steps; records the times it was stepped at."""

    inputs = {}
    outputs = {"n": 0.0, "t_seen": -1.0}
    parameters = {"increment": 1.0}
    units = {"t_seen": "s"}

    def initialize(self, t):
        self.times = []
        self.t_seen = t

    def step(self, t, h):
        self.times.append((t, h))
        self.n += self.increment
        self.t_seen = t


class Gain:
    """y = k u, computed in the step."""

    inputs = {"u": 0.0}
    outputs = {"y": 0.0}
    parameters = {"k": 2.0}

    def step(self, t, h):
        self.y = self.k * self.u


def chain(**settings):
    s = System("chain", stop_time=10 * H, step=H)
    s.add("count", Counter)
    s.add("gain", Gain)
    s.connect("count", "n", "gain", "u")
    for k, v in settings.items():
        s.set(k, v)
    return s


def test_python_components_step_on_the_grid_and_exchange_like_fmus():
    """The counter's output reaches the gain at the same point it is recorded; the gain's own
    output is what its last step made of it, one step behind (no direct feedthrough); the counter
    is stepped at t = i h from the integer i, with the same h, and a parameter set on the system
    reaches the object."""
    r = run(chain(**{"count.increment": 0.5}), progress=False)
    assert r.completed, r.error
    i = np.arange(11)
    assert np.array_equal(r.time, i * H)
    assert np.array_equal(r["count.n"], 0.5 * i)
    assert np.array_equal(r["gain.y"], np.r_[0.0, 2.0 * 0.5 * i[:-1]])
    assert np.array_equal(r["count.t_seen"], np.r_[0.0, i[:-1] * H])
    assert r.units["count.t_seen"] == "s"


def test_set_and_get_between_steps_reach_the_object():
    m = Master(chain(), stop_time=10 * H)
    try:
        m.step_until(4 * H)
        assert m.get("count.n") == 4.0
        m.set("gain.k", -1.0)
        m.step_until(10 * H)
        r = m.result()
    finally:
        m.close()
    assert r["gain.y"][4] == 2.0 * 3 and r["gain.y"][5] == -4.0  # (the step at 4 h on takes the new k)
    assert m.instances == {}


def test_an_exception_in_step_ends_the_run_with_its_message_and_keeps_the_rows():
    class Fails(Gain):
        def step(self, t, h):
            if t >= 3 * H - 1e-12:
                raise ZeroDivisionError("the model's own words")
            super().step(t, h)

    s = chain()
    s.swap("gain", Fails)
    r = run(s, progress=False)
    assert not r.completed
    assert "gain" in r.error and "ZeroDivisionError: the model's own words" in r.error and "t = 0.003" in r.error
    assert len(r.time) == 4 and r.time[-1] == 3 * H


def test_an_output_that_is_not_a_number_is_an_error_not_a_value():
    class Nan(Gain):
        def step(self, t, h):
            self.y = math.nan if t >= 2 * H - 1e-12 else 1.0

    s = System("nan", stop_time=10 * H, step=H)
    s.add("src", Nan)
    s.add("dst", Gain)
    s.connect("src", "y", "dst", "u")
    r = run(s, progress=False)
    assert not r.completed and "src" in r.error and "y = nan" in r.error and "finite" in r.error
    assert np.all(np.isfinite(r.data))


@pytest.mark.parametrize("body, fragment", [
    ("inputs = [1]\n    def step(self, t, h): pass", "must be a dict"),
    ("inputs = {'u': 'one'}\n    def step(self, t, h): pass", "finite start value"),
    ("inputs = {'u': True}\n    def step(self, t, h): pass", "finite start value"),
    ("inputs = {'u': 0.0}\n    outputs = {'u': 0.0}\n    def step(self, t, h): pass", "both inputs and outputs"),
    ("outputs = {'y': 0.0}\n    units = {'z': 'm'}\n    def step(self, t, h): pass", "z"),
    ("outputs = {'y': 0.0}", "no step(self, t, h) method"),
])
def test_a_malformed_model_is_refused_in_one_line(tmp_path, body, fragment):
    (tmp_path / "m.py").write_text(f"class M:\n    {body}\n")
    s = System("s")
    with pytest.raises(CosimError) as e:
        s.add("m", f"{tmp_path / 'm.py'}:M")
        s.components["m"].md
    assert fragment in str(e.value) and "\n" not in str(e.value)


def test_a_missing_file_or_class_is_named_with_what_there_is(tmp_path):
    (tmp_path / "m.py").write_text(textwrap.dedent("""
        class Controller:
            outputs = {"y": 0.0}
            def step(self, t, h): pass
    """))
    with pytest.raises(CosimError, match="file not found"):
        System("s").add("m", f"{tmp_path / 'none.py'}:Controller").components["m"].md
    with pytest.raises(CosimError, match="no class 'Controler'.*Controller"):
        System("s").add("m", f"{tmp_path / 'm.py'}:Controler").components["m"].md
    (tmp_path / "broken.py").write_text("raise RuntimeError('at import')\n")
    with pytest.raises(CosimError, match="importing .*broken.py failed: RuntimeError: at import"):
        System("s").add("m", f"{tmp_path / 'broken.py'}:X").components["m"].md


def test_a_file_component_imports_the_modules_beside_it_at_load_and_in_its_step(tmp_path):
    """Its folder is on the import path as a script's is: a module beside it imports at the
    top of the file and inside a method run later, with no PYTHONPATH."""
    (tmp_path / "gains_beside.py").write_text("K = 2.5\n")
    (tmp_path / "later_beside.py").write_text("OFFSET = 1.0\n")
    (tmp_path / "ctl.py").write_text(textwrap.dedent("""
        from gains_beside import K
        class Ctl:
            inputs = {"u": 0.0}
            outputs = {"y": 0.0}
            def step(self, t, h):
                from later_beside import OFFSET
                self.y = K * self.u + OFFSET
    """))
    s = System("one", stop_time=2 * H, step=H)
    s.add("c", f"{tmp_path / 'ctl.py'}:Ctl")
    s.set("c.u", 2.0)
    r = run(s, progress=False)
    assert r.completed, r.error
    assert list(r["c.y"]) == [0.0, 6.0, 6.0]


def test_a_source_names_a_python_class_only_in_its_forms():
    assert is_python_source("examples/pd_controller.py:PDController")
    assert is_python_source("package.module:Class") and is_python_source(Gain)
    assert not is_python_source("results/fmus/PD.fmu") and not is_python_source(r"C:\fmus\PD.fmu")
    assert not is_python_source("controller=PD.fmu")


def test_a_file_component_travels_by_name_and_runs_again_where_it_lands(tmp_path):
    (tmp_path / "gain.py").write_text(textwrap.dedent("""
        class Gain:
            inputs = {"u": 0.0}
            outputs = {"y": 1.0}
            parameters = {"k": 3.0}
            def step(self, t, h):
                self.y = self.k * (self.u + 1.0)
    """))
    s = System("one", stop_time=3 * H, step=H)
    s.add("g", f"{tmp_path / 'gain.py'}:Gain")
    assert isinstance(s.components["g"], PythonComponent) and s.components["g"].md.modelName == "Gain"
    again = pickle.loads(pickle.dumps(s))
    assert again.components["g"]._md is None
    r = run(again, progress=False)
    assert r.completed and list(r["g.y"]) == [1.0, 3.0, 3.0, 3.0]


def test_under_set_up_once_a_python_component_is_made_afresh_for_every_run():
    fresh = run(chain(), progress=False)
    with Kept() as kept, kept.active():
        runs = [run(chain(), progress=False) for _ in range(3)]
        assert kept.instantiated == 0
    for r in runs:
        assert r.data.tobytes() == fresh.data.tobytes()


@pytest.mark.parametrize("what", ["ssp", "export", "state"])
def test_what_needs_fmus_refuses_a_python_component_in_one_line(tmp_path, what):
    from wriggle.orchestrator.export import export_fmu
    from wriggle.orchestrator.ssp import write_ssp

    s = chain()
    with pytest.raises(CosimError) as e:
        if what == "ssp":
            write_ssp(s, tmp_path / "s.ssp")
        elif what == "export":
            export_fmu(s, tmp_path / "s.fmu")
        else:
            m = Master(s)
            try:
                m.step_until(H)
                m.save_state()
            finally:
                m.close()
    assert "component count is a Python object" in str(e.value) and "pythonfmu" in str(e.value)
    assert not (tmp_path / "s.ssp").exists() and not (tmp_path / "s.fmu").exists()


class Pair:
    outputs = {"a": 1.0, "b": 2.0, "c": 4.0}

    def step(self, t, h):
        self.a, self.b, self.c = self.a + 1.0, self.b + 10.0, self.c + 100.0


class Digits:
    inputs = {"a": 0.0, "b": 0.0, "c": 0.0}
    outputs = {"sum": 0.0}

    def step(self, t, h):
        self.sum = self.a + self.b + self.c


def test_a_batch_of_values_between_two_components_moves_each_to_its_own_variable():
    """Three outputs of one component into three inputs of another: one link, read and set in
    one batch; each input holds its own source's value at every point."""
    s = System("batch", stop_time=5 * H, step=H)
    s.add("pair", Pair)
    s.add("digits", Digits)
    for name in "abc":
        s.connect("pair", name, "digits", name)
    r = run(s, variables=["digits.a", "digits.b", "digits.c", "pair.a", "pair.b", "pair.c"])
    for name in "abc":
        assert np.array_equal(r[f"digits.{name}"], r[f"pair.{name}"]), name
    assert r["digits.c"][-1] == 4.0 + 5 * 100.0 and r["digits.b"][-1] == 2.0 + 5 * 10.0
