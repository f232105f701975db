"""Linear models by simulation (orchestrator/linear.py) on a system whose answer is known: a
mass, spring and damper as a Python component stepped by fine RK4, so linearize() must return
its A and B, and about an operating point off zero the slope of its stiffening spring there;
the frequency response of the model and the sine fit of recorded signals against closed forms."""
import math

import numpy as np
import pytest

from wriggle.orchestrator.errors import CosimError
from wriggle.orchestrator.linear import LinearModel, linearize, sine_response
from wriggle.orchestrator.system import System

M, K, C = 2.0, 50.0, 1.5   # kg, N/m, N s/m
A_TRUE = np.array([[0.0, 1.0], [-K / M, -C / M]])
B_TRUE = np.array([[0.0], [1.0 / M]])


class Spring:
    """m x'' + c x' + k x + cubic x^3 = F, stepped by RK4 on 20 substeps (F held over the step)."""

    inputs = {"F": 0.0}
    outputs = {"x": 0.0, "v": 0.0, "energy": 0.0}
    parameters = {"x0": 0.0, "v0": 0.0, "cubic": 0.0}

    def initialize(self, t):
        self.x, self.v = self.x0, self.v0
        self.energy = 0.5 * K * self.x ** 2 + 0.5 * M * self.v ** 2

    def _f(self, x, v):
        return v, (self.F - K * x - self.cubic * x ** 3 - C * v) / M

    def step(self, t, h):
        x, v, d = self.x, self.v, h / 20
        for _ in range(20):
            k1 = self._f(x, v)
            k2 = self._f(x + d / 2 * k1[0], v + d / 2 * k1[1])
            k3 = self._f(x + d / 2 * k2[0], v + d / 2 * k2[1])
            k4 = self._f(x + d * k3[0], v + d * k3[1])
            x += d / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            v += d / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        self.x, self.v = x, v
        self.energy = 0.5 * K * x ** 2 + 0.5 * M * v ** 2


def spring(**settings):
    s = System("spring", step=1e-3, stop_time=1.0)
    s.add("body", Spring)
    for k, v in settings.items():
        s.set(f"body.{k}", v)
    return s


STATES = {"body.x": "body.x0", "body.v": "body.v0"}


def test_linearize_returns_the_a_and_b_of_a_system_stepped_exactly():
    m = linearize(spring(), STATES, {"body.F": 0.0}, outputs=["body.x", "body.energy"])
    assert np.allclose(m.A, A_TRUE, rtol=0, atol=1e-7 * np.abs(A_TRUE).max())
    assert np.allclose(m.B, B_TRUE, rtol=0, atol=1e-7 * np.abs(B_TRUE).max())
    assert np.allclose(m.C, [[1.0, 0.0], [0.0, 0.0]], atol=1e-9) and np.allclose(m.D, 0.0, atol=1e-9)
    assert m.states == ["body.x", "body.v"] and m.inputs == ["body.F"] and m.outputs == ["body.x", "body.energy"]


class Hold:
    """A sample-and-hold between a command and the spring: its output after a step is its input
    at the step's start, so the spring gets a command one step after it is given (a drive that
    samples its command one period later)."""

    inputs = {"u": 0.0}
    outputs = {"y": 0.0}

    def step(self, t, h):
        self.y = self.u


@pytest.mark.parametrize("steps", [5, 10, 20])
def test_an_input_behind_a_dead_time_gives_the_plants_b_and_its_dead_time(steps):
    """The force reaches the spring through Hold, one step late: the model's B is still the
    spring's 1/m (not 1/m (T - h) / T, as a map that ignored the delay would say), at every
    interval, and the input's dead time is the step."""
    s = spring()
    s.add("hold", Hold)
    s.connect("hold", "y", "body", "F")
    m = linearize(s, STATES, {"hold.u": 0.0}, interval=steps * 1e-3)
    assert m.dead_time.tolist() == [1e-3]
    assert np.allclose(m.B, B_TRUE, rtol=0, atol=1e-6 * np.abs(B_TRUE).max())
    assert np.allclose(m.A, A_TRUE, rtol=0, atol=1e-7 * np.abs(A_TRUE).max())
    direct = linearize(spring(), STATES, {"body.F": 0.0}, interval=steps * 1e-3)
    assert direct.dead_time.tolist() == [0.0]


def test_the_operating_point_is_the_systems_configuration():
    """About x0 = 0.3, held there by the force F0 = k x0 + cubic x0^3, a stiffening spring's slope
    is k + 3 cubic x0^2: the model's A says so, and the energy's C is its gradient there."""
    f0 = K * 0.3 + 100.0 * 0.3 ** 3
    m = linearize(spring(x0=0.3, cubic=100.0), STATES, {"body.F": f0}, outputs=["body.energy"])
    k = K + 3 * 100.0 * 0.09
    assert m.A[1, 0] == pytest.approx(-k / M, rel=1e-7) and m.A[1, 1] == pytest.approx(-C / M, rel=1e-6)
    assert m.x0.tolist() == [0.3, 0.0] and m.u0.tolist() == [f0]
    assert m.C[0] == pytest.approx([K * 0.3, 0.0], abs=1e-6)
    assert m.at_rest() and np.abs(m.xdot0).max() < 1e-9  # held there: an equilibrium


def test_a_point_that_is_no_equilibrium_says_how_fast_it_moves():
    """Released at x0 = 0.3 with no force to hold it, the spring accelerates at -k x0 / m: the
    model is about a moving point, and the rate of change at it is the equations' (within the
    interval's first order, 10 steps of 1 ms); the same held still is at rest."""
    m = linearize(spring(x0=0.3), STATES, {"body.F": 0.0})
    assert not m.at_rest()
    name, rate, moved = m.fastest_moving()
    assert name == "body.v" and rate == pytest.approx(-K * 0.3 / M, rel=0.1) and moved > 1e3
    assert m.xdot0[0] == pytest.approx(0.5 * (-K * 0.3 / M) * m.interval, rel=0.1)  # x: v grows from 0
    assert linearize(spring(), STATES, {"body.F": 0.0}).at_rest()


def test_modes_give_frequency_and_damping_and_the_response_is_the_transfer_function():
    m = linearize(spring(), STATES, {"body.F": 0.0}, outputs=["body.x"])
    wn, zeta = math.sqrt(K / M), C / (2 * math.sqrt(K * M))
    (l1, f1, z1), (l2, f2, z2) = m.modes()
    assert f1 == pytest.approx(wn / (2 * math.pi), rel=1e-7) and z1 == pytest.approx(zeta, rel=1e-6)
    assert l1 == pytest.approx(np.conj(l2)) and m.unstable() == []
    f = np.array([0.1, 1.0, 1.1254, 5.0])
    s = 2j * math.pi * f
    assert np.allclose(m.response(f, "body.F", "body.x"), 1 / (M * s ** 2 + C * s + K), rtol=1e-6)


def test_an_unstable_system_shows_its_unstable_modes():
    m = linearize(spring(), STATES, {"body.F": 0.0})
    flipped = LinearModel(-m.A, m.B, m.C, m.D, m.states, m.inputs, m.outputs, m.x0, m.u0, m.y0)
    assert len(flipped.unstable()) == 2 and all(mode[0].real > 0 for mode in flipped.unstable())


def test_a_saved_model_loads_with_its_names_and_units(tmp_path):
    from scipy.signal import StateSpace

    m = linearize(spring(), STATES, {"body.F": 0.0})
    m.units = {"body.x": "m", "body.F": "N"}
    back = LinearModel.load(m.save(tmp_path / "m.npz"))
    for name in ("A", "B", "C", "D", "x0", "u0", "y0", "xdot0", "dx"):
        assert np.array_equal(getattr(back, name), getattr(m, name))
    assert (back.states, back.inputs, back.outputs, back.units) == (m.states, m.inputs, m.outputs, m.units)
    z = np.load(tmp_path / "m.npz")
    ss = StateSpace(z["A"], z["B"], z["C"], z["D"])
    assert np.array_equal(ss.A, m.A) and np.array_equal(ss.B, m.B) and ss.C.shape == (2, 2)


def test_what_cannot_be_linearized_is_refused_in_one_line():
    with pytest.raises(CosimError, match="body.x: an unconnected input, not a output"):
        linearize(spring(), STATES, {"body.x": 0.0})
    with pytest.raises(CosimError, match="a whole number of steps"):
        linearize(spring(), STATES, {"body.F": 0.0}, interval=1.5e-3)
    with pytest.raises(CosimError, match="too long for the system's fastest dynamics"):
        linearize(spring(), STATES, {"body.F": 0.0}, interval=0.5)
    with pytest.raises(CosimError, match="no states named"):
        linearize(spring(), {}, {"body.F": 0.0})


def test_the_sine_fit_recovers_gain_and_phase_through_offsets_drift_and_harmonics():
    """Over a window that is not a whole number of periods: an offset and a drift leak nothing;
    a third harmonic of 1/60 of the fundamental leaks below 1e-3."""
    t = np.arange(0, 2.0 + 1e-12, 1e-3)
    f = 7.0
    u = 0.2 * np.sin(2 * math.pi * f * t) + 0.05
    y = 0.6 * np.sin(2 * math.pi * f * t - 0.7) - 1.0 + 0.3 * t
    g = sine_response(t, u, y, f, periods=5)
    assert abs(g) == pytest.approx(3.0, rel=1e-9) and np.angle(g) == pytest.approx(-0.7, abs=1e-9)
    g = sine_response(t, u, y + 0.01 * np.sin(2 * math.pi * 3 * f * t), f, periods=5)
    assert abs(g) == pytest.approx(3.0, rel=1e-3) and np.angle(g) == pytest.approx(-0.7, abs=1e-3)
    with pytest.raises(CosimError, match="fewer than 50 periods"):
        sine_response(t, u, y, f, periods=50)
    with pytest.raises(CosimError, match="does not move at that frequency"):
        sine_response(t, np.full_like(t, 0.05), y, f, periods=5)


def test_an_output_that_feeds_its_input_through_has_that_d():
    """The stroke-averaged wings alone (an FMU whose loads depend on the stroke amplitude within
    the step): D is the slope of the thrust in Phi, which the model's own class (wriggle._models,
    no co-simulation) gives by a central difference written here; the spring beside them keeps its
own A and feels nothing of the wings."""
    from wriggle import _models
    from wriggle.registry import fmu_path

    s = spring()  # (the states; the wings beside them, unconnected)
    s.add("wing_aero", fmu_path("WingAeroStrokeAveraged"))
    s.set("wing_aero.Phi", 0.6)
    m = linearize(s, STATES, {"wing_aero.Phi": 0.6}, outputs=["wing_aero.force_z", "body.x"])
    w, d = _models.WingAeroStrokeAveraged(), 1e-6
    w.set("Phi", 0.6 + d)
    up = w.get("force_z")
    w.set("Phi", 0.6 - d)
    slope = (up - w.get("force_z")) / (2 * d)
    assert slope > 1e-4  # (the thrust grows with the stroke)
    assert m.D.shape == (2, 1) and m.D[0, 0] == pytest.approx(slope, rel=1e-6) and m.D[1, 0] == 0.0
    assert np.allclose(m.B, 0.0) and np.allclose(m.A, A_TRUE, rtol=1e-3)


def test_the_sine_fit_reads_only_the_last_periods_so_a_transient_before_them_leaks_nothing():
    """A settled response after a large decaying transient at another frequency: the gain is the
    settled one, read over the last periods only."""
    f = 5.0
    t = np.arange(0.0, 3.0, 1e-3)
    u = np.sin(2 * math.pi * f * t)
    y = 0.5 * np.sin(2 * math.pi * f * t - 0.3) + 40.0 * np.exp(-t / 0.1) * np.cos(2 * math.pi * 3.0 * t)
    assert 40.0 * math.exp(-(3.0 - 5 / f) / 0.1) < 1e-6  # (gone before the last five periods)
    g = sine_response(t, u, y, f, 5)
    assert abs(g - 0.5 * np.exp(-0.3j)) < 1e-4
