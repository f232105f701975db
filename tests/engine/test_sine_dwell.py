"""The frequency response of any system by sine dwell on one of its inputs, unconnected or
connected (orchestrator/sine_dwell.py), against closed forms: a first-order lag stepped exactly
under held inputs, and a loop of two delayed gains broken at a connection, whose loop gain is
known exactly in discrete time; the compiled loop's addition to a connected input, value by
value; an output that does not respond is a gain of 0, and what cannot carry a sine is refused
in one line."""
import math

import numpy as np
import pytest

from helpers import cli
from wriggle.orchestrator import CosimError
from wriggle.orchestrator.master import run
from wriggle.orchestrator.sine_dwell import crossover, loop_gain, response
from wriggle.orchestrator.system import System

TAU, H = 0.05, 1e-3  # s


class Lag:
    """y' = (u - y) / TAU, stepped exactly for an input held over the step."""

    inputs = {"u": 0.0}
    outputs = {"y": 0.0, "still": 1.0}

    def step(self, t, h):
        self.y += (1.0 - math.exp(-h / TAU)) * (self.u - self.y)


class Source:
    outputs = {"level": 2.0}

    def step(self, t, h):
        pass


def lag():
    s = System("lag", step=H, stop_time=1.0)
    s.add("lag", Lag)
    return s


@pytest.mark.parametrize("f", [1.0, 3.0, 8.0])
def test_the_gain_of_a_first_order_lag_is_its_closed_form(f):
    """1 / (1 + i w TAU) within 1 % in gain and 1 deg in phase (the held input's half-step
    delay is 0.18 deg at 1 Hz, 1.4 deg at 8 Hz, so the phase is held to the half-step too)."""
    (got_f, gains), = response(lag(), "lag.u", ["lag.y"], [f], 0.5)
    want = 1.0 / (1.0 + 1j * 2 * math.pi * f * TAU) * np.exp(-1j * 2 * math.pi * f * H / 2)
    assert got_f == f
    assert abs(gains["lag.y"]) == pytest.approx(abs(want), rel=0.01)
    assert math.degrees(np.angle(gains["lag.y"] / want)) == pytest.approx(0.0, abs=1.0)


def test_an_output_that_does_not_respond_is_a_gain_of_zero():
    (_, gains), = response(lag(), "lag.u", ["lag.still", "lag.y"], [5.0], 0.5)
    assert gains["lag.still"] == 0j and abs(gains["lag.y"]) > 0.1


def test_what_cannot_carry_a_sine_is_refused_in_one_line():
    with pytest.raises(CosimError, match="a continuous output, not an input"):
        response(lag(), "lag.y", ["lag.y"], [5.0], 0.5)
    with pytest.raises(CosimError, match="has no variable 'nope'"):
        response(lag(), "lag.u", ["lag.nope"], [5.0], 0.5)
    with pytest.raises(CosimError, match="amplitude 0.0"):
        response(lag(), "lag.u", ["lag.y"], [5.0], 0.0)
    with pytest.raises(CosimError, match="below 50 Hz"):
        response(lag(), "lag.u", ["lag.y"], [80.0], 0.5)


@pytest.mark.slow
def test_the_command_line_measures_any_input_and_writes_its_files_with_a_zero_gain(tmp_path):
    p = cli("response", "heading", "--input", "controller.yaw_setpoint", "--amplitude", "5deg", "--output",
            "rigid_body.yaw,rigid_body.pos_z", "--frequencies", "5", "--out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    assert "controller.yaw_setpoint -> rigid_body.yaw" in p.stdout
    rows = (tmp_path / "response.csv").read_text().splitlines()
    assert rows[0].startswith("frequency_Hz,controller.yaw_setpoint -> rigid_body.yaw gain") and len(rows) == 2
    assert (tmp_path / "bode.png").stat().st_size > 0
    p = cli("response", "flight-test", "--pair", "wriggle:roll=rigid_body.disturbance_x", "--frequencies", "10",
            "--out", str(tmp_path / "zero"))
    assert p.returncode == 0, p.stderr
    assert "no response at any measured frequency (gain 0; phase undefined)" in p.stdout
    assert (tmp_path / "zero" / "response.csv").read_text().splitlines()[1] == "10.0,0.0,"
    assert (tmp_path / "zero" / "bode.png").is_file()


class Gain:
    """y(t + h) = k u(t): a gain delayed by one step (a Python component's outputs are what it
    holds after its step)."""

    inputs = {"u": 0.0}
    outputs = {"y": 0.0}
    parameters = {"k": 1.0}

    def step(self, t, h):
        self.y = self.k * self.u


def loop(k_plant=0.5, k_controller=-0.8):
    """controller -> plant -> controller, each a delayed gain: L(z) = -k_p k_c z^-2 seen at the
    plant's input, broken there."""
    s = System("loop", step=H, stop_time=1.0)
    s.add("controller", Gain)
    s.add("plant", Gain)
    s.set("controller.k", k_controller)
    s.set("plant.k", k_plant)
    s.connect("controller", "y", "plant", "u")
    s.connect("plant", "y", "controller", "u")
    return s


def test_a_signal_added_to_a_connected_input_is_what_the_connection_brings_plus_it_at_each_point():
    s = System("pair", step=H, stop_time=20 * H)
    s.add("src", Source)
    s.add("lag", Lag)
    s.connect("src", "level", "lag", "u")
    added = np.arange(30) * 0.25  # from t = 3 h on; past the table, nothing is added
    r = run(s, variables=["lag.u"], added={"lag.u": (3 * H, added)})
    u = r["lag.u"]
    assert u[0] == u[1] == u[2] == 2.0  # before the signal (and in the initialization sweep)
    assert np.array_equal(u[3:], 2.0 + added[:len(u) - 3])
    plain = run(s, variables=["lag.u"])
    assert np.all(plain["lag.u"] == 2.0)
    for key, table, words in (("lag.y", (0.0, [1.0]), "is an output"), ("src.level", (0.0, [1.0]), "is an output"),
                              ("lag.u", (0.5 * H, [1.0]), "not on the step grid"),
                              ("lag.u", (0.0, [math.nan]), "finite value")):
        with pytest.raises(CosimError, match=words):
            run(s, added={key: table})
    with pytest.raises(CosimError, match="not connected"):
        run(lag(), added={"lag.u": (0.0, [1.0])})


@pytest.mark.parametrize("f", [1.0, 7.0, 30.0])
def test_the_loop_gain_broken_at_a_connection_is_the_loops_own(f):
    """The sine added at the plant's input; the controller's output responds with
    G = -L / (1 + L), so loop_gain(G) = L = -k_p k_c exp(-2 j w h) exactly (the fit is exact for
    a linear system in periodic steady state)."""
    (_, gains), = response(loop(), "plant.u", ["controller.y"], [f], 0.1)
    L = loop_gain(gains["controller.y"])
    expected = 0.4 * np.exp(-2j * 2 * math.pi * f * H)
    assert abs(L - expected) < 1e-6 * abs(expected)


def test_the_crossover_and_phase_margin_are_read_between_measured_points():
    # L = 10 / (j f)^2 e^(-j f / 100): |L| = 1 at f = sqrt(10), phase there -180 - 1.8 deg
    points = [(f, 10 / (1j * f) ** 2 * np.exp(-1j * f / 100)) for f in np.geomspace(1, 10, 41)]
    fc, pm = crossover(points)
    assert fc == pytest.approx(math.sqrt(10), rel=1e-3)
    assert pm == pytest.approx(-math.degrees(math.sqrt(10) / 100), abs=0.05)
    assert crossover([(1.0, 0.5 + 0j), (2.0, 0.2 + 0j)]) is None


class ParameterLag:
    """The lag driven by a parameter: y' = (level - y) / TAU."""

    outputs = {"y": 0.0}
    parameters = {"level": 0.0}

    def step(self, t, h):
        self.y += (1.0 - math.exp(-h / TAU)) * (self.level - self.y)


@pytest.mark.parametrize("f", [1.0, 8.0])
def test_a_sine_on_a_tunable_parameter_is_set_at_every_step_and_gives_the_inputs_answer(f):
    """A Python component's parameters are tunable: the sine set at every step gives the lag's
    closed form with the same half-step of the held value as a played input's, and the same
    bits as the lag driven through its input."""
    s = System("plag", step=H, stop_time=1.0)
    s.add("lag", ParameterLag)
    (_, gains), = response(s, "lag.level", ["lag.y"], [f], 0.5)
    want = 1.0 / (1.0 + 1j * 2 * math.pi * f * TAU) * np.exp(-1j * 2 * math.pi * f * H / 2)
    assert abs(gains["lag.y"]) == pytest.approx(abs(want), rel=0.01)
    assert math.degrees(np.angle(gains["lag.y"] / want)) == pytest.approx(0.0, abs=1.0)
    (_, through_input), = response(lag(), "lag.u", ["lag.y"], [f], 0.5)
    assert gains["lag.y"] == through_input["lag.y"]


def test_a_fixed_parameter_cannot_carry_a_sine():
    from wriggle.registry import fmu_path

    s = System("body", step=1e-4, stop_time=1.0)
    s.add("rigid_body", fmu_path("RigidBody"))
    with pytest.raises(CosimError, match="fixed parameter, not an input"):
        response(s, "rigid_body.J1", ["rigid_body.omega_x"], [2.0], 1e-12)
